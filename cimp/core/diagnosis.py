"""Why a solve did not succeed: the worst-violated constraint blocks, active bounds, a hint.

The hint is the one the worst-violated constraint block carries (each plugin writes its
own when it adds the block, see :meth:`~cimp.core.nlp.NLPBuilder.constraint`); this module
names no solver and no plugin block."""

from __future__ import annotations

import numpy as np


def diagnose(nlp, result, *, top: int = 5) -> dict:
    """Name what is wrong with the final iterate of a solve.

    Returns a dict with ``status``, ``worst_constraints`` (name with knot, violation
    in scaled units), ``violation_by_block`` (max per constraint block),
    ``active_bounds`` (variable blocks with entries at a finite, non-fixed bound,
    with a count and an example), and a plain-language ``hint``.
    """
    g = np.asarray(result.g, float)
    if not np.all(np.isfinite(g)):
        bad = [nlp.locate_constraint(i) for i in np.flatnonzero(~np.isfinite(g))[:top]]
        return {
            "status": result.status.value,
            "raw_status": result.raw_status,
            "worst_constraints": [{"name": n, "violation": None} for n in bad],
            "violation_by_block": {},
            "active_bounds": [],
            "hint": "constraint values are NaN/inf at the last iterate: check the inputs (NaN in a "
            "parameter or guess) and the model (a singular posture).",
        }
    viol = nlp.constraint_violation(g)
    order = np.argsort(-viol)[:top]
    worst = [
        {"name": nlp.locate_constraint(int(i)), "violation": float(viol[i])}
        for i in order
        if viol[i] > 0
    ]
    hints = [
        b.hint
        for b in (nlp.constraint_block(int(i)) for i in order if viol[i] > 0)
        if b is not None and b.hint
    ]
    by_block = {name: float(viol[b.rows].max()) for name, b in nlp.con_blocks.items() if b.size}
    by_block = dict(sorted(by_block.items(), key=lambda kv: -kv[1]))
    x = np.asarray(result.x, float)
    tol = 1e-6 * np.maximum(1.0, np.abs(x))
    free = nlp.lbx < nlp.ubx
    at_lb = free & np.isfinite(nlp.lbx) & (x - nlp.lbx <= tol) & (nlp.lbx != 0)
    at_ub = free & np.isfinite(nlp.ubx) & (nlp.ubx - x <= tol)
    active = []
    for name, b in nlp.var_blocks.items():
        idx = np.flatnonzero((at_lb | at_ub)[b.rows])
        if idx.size:
            active.append(
                {
                    "block": name,
                    "count": int(idx.size),
                    "example": b.locate(int(idx[0])),
                    "side": "upper" if at_ub[b.rows][idx[0]] else "lower",
                }
            )
    return {
        "status": result.status.value,
        "raw_status": result.raw_status,
        "worst_constraints": worst,
        "violation_by_block": by_block,
        "active_bounds": active,
        "hint": _hint(nlp, hints, result),
    }


def _hint(nlp, hints, result) -> str:
    n_knots = max((b.shape[0] for b in nlp.var_blocks.values()), default=0)
    if n_knots <= 3:
        return (
            f"the horizon has only {n_knots} knots: too short to move and come to rest; "
            "increase task.params.N (the default is 50)."
        )
    if hints:  # the hint of the worst-violated block that carries one
        return hints[0]
    if result.status.value == "max_iter":
        return (
            "the iteration limit was reached while still improving: "
            "raise the solver's iteration limit."
        )
    if result.status.value == "infeasible":
        return (
            "the solver found the constraints locally infeasible: "
            "the goal or limits may be impossible."
        )
    return "see the worst-violated constraints and active bounds above."


def format_diagnosis(d: dict) -> str:
    """Readable text of :func:`diagnose`'s output."""
    lines = [f"solve ended with {d['status']} ({d['raw_status']})"]
    if d["worst_constraints"]:
        lines.append("worst-violated constraints:")
        for w in d["worst_constraints"]:
            v = "nan" if w["violation"] is None else f"{w['violation']:.3e}"
            lines.append(f"  {w['name']:<40} {v}")
    if d["active_bounds"]:
        lines.append("active bounds:")
        for a in d["active_bounds"]:
            lines.append(
                f"  {a['block']:<28} {a['count']:>4} at {a['side']} bound (e.g. {a['example']})"
            )
    lines.append(f"hint: {d['hint']}")
    return "\n".join(lines)

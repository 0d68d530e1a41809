"""``cimp robustness``: a seeded Monte Carlo study of a preset over documented perturbations.

Perturbations (uniform, drawn with ``numpy.random.default_rng(seed)``, values rounded to
4 decimals so every sample is an exact, shareable ``--set``):

* a **step** terrain (``kind: step``): the step height ``terrain.params.height`` in
  [0.05, 0.17] m, its edge ``terrain.params.edge_x`` in [0.10, 0.20] m, the goal
  ``task.params.goal_height`` = height + [0.67, 0.72] m but at least 1 cm above the
  highest trunk height standing on the ground
  (:func:`~cimp.tasks.jump.max_stance_trunk_height`), so that the goal is kept only by
  standing on the step top, and the friction ``robot.params.friction`` in [0.6, 1.0];
* a **flat** terrain (jumps): the goal ``task.params.goal_height`` in [0.78, 0.90] m, the
  friction in [0.6, 1.0], and joints weaker than modelled: every actuated joint's effort
  limit scaled by [0.85, 1.0] (``robot.params.effort_limits``).

and on both, the **initial posture** ``task.params.initial_state``: every actuated joint
offset from the nominal posture by [-0.1, 0.1] rad (clipped to its limits), the base
height then set so that the lowest contact point stands on the ground; a posture whose
contact points do not all touch the ground (a quadruped whose legs moved differently) is
not used and the sample keeps the nominal start. The posture offsets come from a second
generator (``default_rng([seed, 1])``), so the other values of a sample are those of the
same seed without posture perturbation. A payload is not a config parameter of the
shipped robots, so it is not perturbed. Every sample runs from its standing start (no
contact schedule, no foothold hint) with the preset's own recipe. Reported with 95 %
Wilson intervals: the success rate (solved), the check pass rate, and for step terrains
the foothold discovery rate (solved, the final stance on ``box0.top``); the outcome in
each quarter of every perturbation's range; every failure with the ``cimp plan`` command
that reproduces it; ``robustness.png`` shows the outcome over the perturbation space.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from cimp.core.files import write_text_atomic

#: perturbation ranges per terrain kind: key -> (low, high); "goal_offset" is added to
#: the step height
STEP_SPACE = {
    "terrain.params.height": (0.05, 0.17),
    "terrain.params.edge_x": (0.10, 0.20),
    "goal_offset": (0.67, 0.72),
    "robot.params.friction": (0.6, 1.0),
}
FLAT_SPACE = {
    "task.params.goal_height": (0.78, 0.90),
    "robot.params.friction": (0.6, 1.0),
    "effort_scale": (0.85, 1.0),
}


#: each actuated joint's offset from the nominal posture (rad), drawn in [-r, r]
POSTURE_RANGE = 0.1


def perturbed_posture(robot, offsets, ground: float = 0.0):
    """The nominal posture with ``offsets`` (rad, in the order of the actuated joints)
    added and clipped to the joint limits, the base height set so that the lowest contact
    point is at ``ground``; ``None`` when the contact points are then not all within 1 mm
    of the ground."""
    model = robot.model
    q = robot.nominal_q.copy()
    for joint, dq in zip(robot.meta.actuated_joints, offsets):
        i = model.joints[model.getJointId(joint)].idx_q
        q[i] = float(np.clip(q[i] + dq, model.lowerPositionLimit[i], model.upperPositionLimit[i]))
    heights = [robot.frame_position(q, f)[2] for f in robot.contact_frames]
    q[robot.meta.base_height_index] -= min(heights) - ground
    if max(heights) - min(heights) > 1e-3:
        return None
    return q


def _posture(setup, rng) -> dict:
    robot = setup.robot
    offsets = rng.uniform(-POSTURE_RANGE, POSTURE_RANGE, len(robot.meta.actuated_joints))
    ground = float(getattr(setup.terrain.config, "ground_height", 0.0))
    q = perturbed_posture(robot, offsets, ground)
    if q is None:
        return {}
    return {"task.params.initial_state": {"q": [float(x) for x in q]}}


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval (95 % by default) of a binomial rate."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def draw_samples(config, n: int, seed: int) -> tuple[str, list[dict[str, object]]]:
    """``(space, points)``: the perturbation space name and ``n`` seeded samples, each a
    mapping of config key -> value (ready for ``--set``)."""
    setup = config
    kind = setup.config.terrain.kind
    rng = np.random.default_rng(seed)
    posture_rng = np.random.default_rng([seed, 1])
    out = []
    if kind == "step":
        from cimp.tasks.jump import max_stance_trunk_height

        floor = max_stance_trunk_height(setup.robot) + 0.01
        for _ in range(n):
            d = {k: round(float(rng.uniform(*r)), 4) for k, r in STEP_SPACE.items()}
            goal = max(d["terrain.params.height"] + d.pop("goal_offset"), floor)
            d["task.params.goal_height"] = round(goal, 4)
            d.update(_posture(setup, posture_rng))
            out.append(d)
        return "step", out
    if kind == "flat":
        robot = setup.robot
        limits = dict(zip(robot.meta.actuated_joints, robot.limits()["tau_max"]))
        for _ in range(n):
            d = {k: round(float(rng.uniform(*r)), 4) for k, r in FLAT_SPACE.items()}
            scale = d.pop("effort_scale")
            d["robot.params.effort_limits"] = {
                j: round(float(v) * scale, 4) for j, v in limits.items()
            }
            d.update(_posture(setup, posture_rng))
            out.append(d)
        return "flat", out
    from cimp.core.errors import ConfigError

    raise ConfigError(
        "terrain.kind",
        "robustness studies perturb step or flat terrains",
        value=kind,
        choices=["step", "flat"],
    )


def _set_value(v) -> str:
    import yaml

    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {x!r}" for k, x in v.items()) + "}"
    return repr(v) if isinstance(v, float) else yaml.safe_dump(v, default_flow_style=True).strip()


def run_study(
    source,
    out,
    *,
    samples: int = 100,
    seed: int = 0,
    workers: int = 2,
    scheduler=None,
    overrides=(),
    progress=True,
) -> dict:
    """Run the study into ``out`` (see the module docstring); return the report."""
    from cimp.core.config import load
    from cimp.sweep.engine import run_sweep
    from cimp.sweep.jobs import resolve_jobs

    base = load(source, list(overrides))
    space, points = draw_samples(base, samples, seed)
    point_sets = [[f"{k}={_set_value(v)}" for k, v in p.items()] for p in points]
    jobs = resolve_jobs(source, list(overrides), point_sets)
    rows = run_sweep(jobs, out, workers=workers, scheduler=scheduler, progress=progress)
    report = summarize(source, space, points, rows, seed=seed, overrides=list(overrides))
    out = Path(out)
    write_text_atomic(out / "robustness.json", json.dumps(report, indent=1, default=str))
    write_text_atomic(out / "robustness.md", report["text"] + "\n")
    plot(space, points, rows, out / "robustness.png")
    return report


def _discovered(row) -> bool:
    """A step sample's foothold was discovered: solved (an unconverged iterate standing on
    the top counts for nothing) and ending in stance on the step top."""
    return bool(row.get("ok")) and row.get("final_surface") == "box0.top"


def outcome_by_range(space, points, rows) -> dict | None:
    """Where in the perturbation space the study failed: for each scalar perturbation of
    the space, the samples of each quarter of its range and how many of them succeeded
    (on steps: ended on the step top; otherwise: solved and checked)."""
    if not points:
        return None
    space_ranges = STEP_SPACE if space == "step" else FLAT_SPACE
    ranges = {k: r for k, r in space_ranges.items() if "." in k}  # config keys, not draws
    if space == "step":
        goals = [p["task.params.goal_height"] for p in points]
        ranges["task.params.goal_height"] = (min(goals), max(goals))

    def ok(r):
        if space == "step":
            return _discovered(r)
        return bool(r.get("ok") and r.get("check"))

    keys = {}
    for key, (low, high) in ranges.items():
        edges = np.linspace(low, high, 5)
        bins = []
        for i in range(4):
            inside = [
                ok(r)
                for p, r in zip(points, rows)
                if key in p and (edges[i] <= p[key] < edges[i + 1] or (i == 3 and p[key] == high))
            ]
            bins.append(
                {
                    "low": float(edges[i]),
                    "high": float(edges[i + 1]),
                    "count": sum(inside),
                    "n": len(inside),
                }
            )
        keys[key] = bins
    outcome = "solved, on the step top" if space == "step" else "solved and checked"
    return {"outcome": outcome, "keys": keys}


def summarize(source, space, points, rows, *, seed, overrides) -> dict:
    """Rates with Wilson intervals and the failures with their reproducing commands."""
    n = len(rows)
    solved = sum(1 for r in rows if r.get("status") in ("success", "acceptable"))
    checked = sum(1 for r in rows if r.get("check"))
    rates = {"success": (solved, n), "check": (checked, n)}
    if space == "step":
        rates["discovery"] = (sum(1 for r in rows if _discovered(r)), n)
    failures = []
    for r, p in zip(rows, points):
        failed = not (r.get("ok") and (space != "step" or r.get("final_surface") == "box0.top"))
        if failed:
            sets = " ".join(f"--set '{k}={_set_value(v)}'" for k, v in p.items())
            base = " ".join(f"--set '{o}'" for o in overrides)
            failures.append(
                {
                    "index": r["index"],
                    "point": p,
                    "status": r.get("status"),
                    "check": r.get("check"),
                    "final_surface": r.get("final_surface"),
                    "error": r.get("error"),
                    "command": " ".join(
                        w
                        for w in (
                            "cimp plan",
                            str(source),
                            base,
                            sets,
                            f"--out out/robustness-{r['index']}",
                        )
                        if w
                    ),
                }
            )
    table = {
        k: {"count": c, "n": m, "rate": c / m if m else None, "wilson95": wilson(c, m)}
        for k, (c, m) in rates.items()
    }
    lines = [
        f"# Robustness of {source} ({n} samples, seed {seed}, perturbation space '{space}')",
        "",
        "| rate | count | value | 95 % Wilson interval |",
        "|---|---|---|---|",
    ]
    for k, t in table.items():
        lo, hi = t["wilson95"]
        lines.append(
            f"| {k} | {t['count']}/{t['n']} | {100 * (t['rate'] or 0):.1f} % | "
            f"{100 * lo:.1f} - {100 * hi:.1f} % |"
        )
    by_range = outcome_by_range(space, points, rows)
    if by_range:
        lines += [
            "",
            f"Outcome ({by_range['outcome']}) by perturbation, in quarters of each range:",
            "",
            "| perturbation | " + " | ".join(f"quarter {i + 1}" for i in range(4)) + " |",
            "|---|---|---|---|---|",
        ]
        for key, bins in by_range["keys"].items():
            cells = [f"{b['low']:.3g}-{b['high']:.3g}: {b['count']}/{b['n']}" for b in bins]
            lines.append(f"| {key} | " + " | ".join(cells) + " |")
    lines += ["", f"{len(failures)} failures" + (":" if failures else ".")]
    for f in failures:
        lines.append(
            f"- #{f['index']} {f['status']}, check {f['check']}, final {f['final_surface']}: "
            f"`{f['command']}`"
        )
    return {
        "source": str(source),
        "space": space,
        "seed": seed,
        "samples": n,
        "rates": table,
        "failures": failures,
        "by_range": by_range,
        "points": points,
        "text": "\n".join(lines),
    }


def plot(space, points, rows, path) -> Path:
    """Outcome over the two main perturbation axes (step: height vs edge; flat: goal vs
    friction)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xk, yk = (
        ("terrain.params.edge_x", "terrain.params.height")
        if space == "step"
        else ("task.params.goal_height", "robot.params.friction")
    )
    fig, ax = plt.subplots(figsize=(6.0, 4.5), constrained_layout=True)
    for label, colour, marker, pick in (
        (
            "success",
            "C2",
            "o",
            lambda r: r.get("ok") and (space != "step" or r.get("final_surface") == "box0.top"),
        ),
        (
            "solved, not on the top" if space == "step" else "solved, check failed",
            "C1",
            "s",
            lambda r: (
                r.get("status") in ("success", "acceptable")
                and not (r.get("ok") and (space != "step" or r.get("final_surface") == "box0.top"))
            ),
        ),
        ("not solved", "C3", "x", lambda r: r.get("status") not in ("success", "acceptable")),
    ):
        sel = [p for p, r in zip(points, rows) if pick(r)]
        if sel:
            ax.scatter(
                [p[xk] for p in sel],
                [p[yk] for p in sel],
                c=colour,
                marker=marker,
                label=f"{label} ({len(sel)})",
            )
    ax.set_xlabel(xk)
    ax.set_ylabel(yk)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{len(rows)} samples")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)

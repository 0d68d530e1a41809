"""Where the time of a warm closed-loop replan goes, and what the barrier parameter of the
warm start does to its iterations.

For the replan problems of ``cimp mpc`` (:class:`cimp.mpc.loop.HorizonPlanners`: the task
over ``N - k`` intervals from a moving start) it shifts the nominal plan's primal-dual
optimum onto the horizon of knot ``k`` (:func:`cimp.mpc.shift.shift_iterate`) and replans
from the plan's own state at knot ``k`` (the shifted point is then the optimum: Bellman)
and from that state with every actuated joint moved by ``--perturb`` rad. Per IPOPT
setting it reports the median wall time of :meth:`cimp.Planner.replan`, the median solve
time and the iterations, over ``--repeats`` replans (the first, which may build the
solver, is left out). ``max_iter 1`` gives the cost of a replan before its iterations.

Usage: ``python benchmarks/replan_warm.py [--repeats 7] [--out FILE]``
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

#: the IPOPT settings compared (``params`` of the replans' ``ipopt`` solver)
VARIANTS = {
    "default (warm_dual_mu_init 1e-6)": {"max_iter": 100},
    "max_iter 1": {"max_iter": 1},
    "warm_dual_mu_init 1e-9": {"max_iter": 100, "warm_dual_mu_init": 1e-9},
    "tol 1e-4, acceptable_iter 1": {
        "max_iter": 100,
        "tol": 1e-4,
        "acceptable_tol": 1e-3,
        "options": {"acceptable_iter": 1},
    },
}

#: the problems: (name, preset, overrides, knot k)
CASES = [
    ("hyl-jump, N = 42", "hyl-jump", [], 8),
    ("hyl-step10-midpoint, N = 42", "hyl-step10-midpoint", [], 8),
]


def replans(data: dict, params: dict, k: int, perturb: float, repeats: int) -> dict:
    """Median wall / solve time (ms) and the iterations of ``repeats`` replans."""
    from cimp.core.errors import SolveFailed
    from cimp.mpc.loop import planners_for
    from cimp.mpc.shift import shift_iterate
    from cimp.planner import Solution

    hp = planners_for(data, {"kind": "ipopt", "params": params})
    nominal = hp.nominal()
    src = hp.nominal_planner().last_problem.nlp
    p = hp.get(nominal.N - k)
    dst = p.last_problem.nlp
    act = p.robot.actuated_v_indices
    rows = []
    for _ in range(repeats + 1):
        it = nominal.iterate
        x, lx, lg = shift_iterate(src, it["x"], it["lam_x"], it["lam_g"], dst, k)
        q0 = nominal.q[k].copy()
        q0[[i + (p.robot.nq - p.robot.nv) for i in act]] += perturb
        v0 = nominal.v[k]
        p.forget()
        p.remember(Solution(dict(p.task.parameters()), q0, v0, x, lx, lg, dst.signature()))
        t0 = time.perf_counter()
        try:
            s = p.replan(initial_state=(q0, v0)).solver[-1]
        except SolveFailed as exc:
            s = exc.plan.solver[-1]
        rows.append((time.perf_counter() - t0, s["solve_time"], int(s["iterations"]), s["status"]))
    rows = rows[1:]
    return {
        "wall_ms": 1e3 * float(np.median([r[0] for r in rows])),
        "solve_ms": 1e3 * float(np.median([r[1] for r in rows])),
        "iterations": sorted({r[2] for r in rows}),
        "status": sorted({r[3] for r in rows}),
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--perturb", type=float, default=0.003, help="rad on every actuated joint")
    ap.add_argument("--out", default=None, help="JSON file for the results")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be >= 1")

    from cimp.core.config import apply_overrides, load_raw
    from cimp.mpc.commands import machine

    out = {"repeats": args.repeats, "perturb": args.perturb, "machine": machine(), "rows": []}
    for name, preset, overrides, k in CASES:
        data = apply_overrides(load_raw(preset), overrides)
        for vname, params in VARIANTS.items():
            for perturb in (0.0, args.perturb):
                r = replans(data, params, k, perturb, args.repeats)
                row = {"problem": name, "setting": vname, "perturb": perturb, **r}
                out["rows"].append(row)
                print(
                    f"{name} | {vname} | perturb {perturb:g} rad | wall {r['wall_ms']:.1f} ms | "
                    f"solve {r['solve_ms']:.1f} ms | iterations {r['iterations']} | "
                    f"{', '.join(r['status'])}",
                    flush=True,
                )
    if args.out:
        with open(args.out, "w") as f:
            json.dump(out, f, indent=1)
    return out


if __name__ == "__main__":
    main()

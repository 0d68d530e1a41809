r"""Foothold discovery on a step: does a recipe, from the standing guess, end on the step top?

For each step height and goal height the step preset (``hyl-step10``; the step height
overridden by ``terrain.params.height``) is planned with the given recipe by
:func:`cimp.run.plan`, with no schedule, no foothold hint and no per-goal guess.
A goal counts as discovered when the run succeeds (IPOPT status success or acceptable),
the final contact interval is on the surface ``box0.top`` and the independent check
passes (a ``friction`` row below ``--friction-tol`` N is tolerated: a known false
positive on tiny flight-phase forces near the box face).

Default goals: 8 per step height, strictly between the highest trunk height standing
on the ground (0.762 m) and the highest stance on the step top (foot on the top
``edge_margin`` inside the edge, knee at its -0.349 rad limit: 0.8495 m on 10 cm,
0.8995 m on 15 cm). Printed per run: goal, status, final surface, check, iterations
per phase, solve time, cost; then the discovery count and the median solve time.

Usage::

    PYTHONPATH=. python benchmarks/discovery.py --recipe hierarchical
    PYTHONPATH=. python benchmarks/discovery.py --recipe single --steps 0.10
    PYTHONPATH=. python benchmarks/discovery.py --recipe hierarchical \
        --set recipe.params.smoothing=0.1
    PYTHONPATH=. python benchmarks/discovery.py --recipe discovery --jobs 2 --json out.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

DEFAULT_GOALS = {
    0.10: [round(0.775 + 0.01 * i, 3) for i in range(8)],  # 0.775 .. 0.845 (top stance 0.8495)
    0.15: [round(0.80 + 0.01 * i, 3) for i in range(8)],  # 0.80 .. 0.87 (top stance 0.8995)
}


OK_STATUS = ("success", "acceptable")
"""Solver statuses that count as a solved plan (IPOPT's ``Solved_To_Acceptable_Level`` included)."""


def top_stance_height(step: float, edge_x: float = 0.125, margin: float = 0.005) -> float:
    """Highest trunk height with the foot on the step top ``margin`` inside the edge
    (knee at its upper limit, hip solved for the foot x), from pinocchio kinematics."""
    from cimp.core.config import build

    robot = build("robots", {"kind": "hyl"}, "robot")
    lim = robot.limits()
    q = robot.nominal_q.copy()
    best = -np.inf
    for kfe in np.linspace(lim["q_lower"][2], lim["q_upper"][2], 60):
        for hfe in np.linspace(lim["q_lower"][1], lim["q_upper"][1], 800):
            q[0], q[1], q[2] = 0.0, hfe, kfe
            p = robot.frame_position(q, "foot")
            if p[0] >= edge_x + margin:
                best = max(best, robot.trunk_height(q) - p[2] + step)
    return float(best)


def run_one(args):
    step, goal, recipe, overrides, friction_tol, out = args
    from cimp.core.config import load
    from cimp.run import plan

    sets = [
        f"terrain.params.height={step}",
        f"task.params.goal_height={goal}",
        f"recipe.kind={recipe}",
        *overrides,
    ]
    cfg = load("hyl-step10", sets)
    res = plan(
        cfg, f"{out}/step{int(round(step * 100))}_goal{goal:.3f}" if out else None, plot=False
    )
    s = res.summary
    chk = s.get("check", {})
    failed = [k for k, v in chk.get("quantities", {}).items() if not v["passed"]]
    tolerated = [
        k for k in failed if k == "friction" and chk["quantities"][k]["value"] < friction_tol
    ]
    check_ok = bool(chk) and len(failed) == len(tolerated)
    ff = s.get("final_foothold") or {}
    phases = s.get("phases", [])
    iters = "/".join(str(p["iterations"]) for p in phases)
    return {
        "step": step,
        "goal": goal,
        "status": s.get("status"),
        "surface": ff.get("surface"),
        "foothold_x": (ff.get("foothold") or [np.nan])[0],
        "check": check_ok,
        "check_failed": failed,
        "iterations": iters,
        "iterations_total": s.get("iterations"),
        "solve_time": s.get("solve_time"),
        "cost": s.get("cost"),
        "apex": s.get("metrics", {}).get("apex_trunk_height"),
        "final_trunk": s.get("metrics", {}).get("final_trunk_height"),
        "worst": {k: chk["quantities"][k]["value"] for k in failed},
        "discovered": s.get("status") in OK_STATUS and ff.get("surface") == "box0.top" and check_ok,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--recipe", default="hierarchical")
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="extra config override (repeatable), e.g. recipe.params.smoothing=0.1",
    )
    ap.add_argument("--steps", type=float, nargs="+", default=[0.10, 0.15])
    ap.add_argument("--goals", type=float, nargs="+", default=None, help="goals (all step heights)")
    ap.add_argument("--jobs", type=int, default=1, help="parallel processes")
    ap.add_argument("--friction-tol", type=float, default=1.0e-3)
    ap.add_argument("--out", default=None, help="directory for the plan files of every run")
    ap.add_argument("--json", default=None, help="write the rows as JSON")
    ap.add_argument(
        "--top-stance", action="store_true", help="print the highest stance on each step top"
    )
    a = ap.parse_args(argv)

    if a.top_stance:
        for st in a.steps:
            print(
                f"highest stance on the {st * 100:.0f} cm step top: {top_stance_height(st):.4f} m"
            )
    jobs = [
        (st, g, a.recipe, a.set, a.friction_tol, a.out)
        for st in a.steps
        for g in (a.goals or DEFAULT_GOALS.get(round(st, 2), DEFAULT_GOALS[0.10]))
    ]
    if a.jobs > 1:
        with ProcessPoolExecutor(a.jobs) as ex:
            rows = list(ex.map(run_one, jobs))
    else:
        rows = [run_one(j) for j in jobs]

    print(f"recipe {a.recipe} {' '.join(a.set)}")
    hdr = (
        f"{'step':>5} {'goal':>6} {'status':>10} {'final surface':>14} {'x':>7} {'check':>6} "
        f"{'iterations':>14} {'time s':>7} {'cost':>8} {'apex':>6}"
    )
    print(hdr)
    for r in rows:
        print(
            f"{r['step']:5.2f} {r['goal']:6.3f} {str(r['status']):>10} {str(r['surface']):>14} "
            f"{r['foothold_x']:7.3f} {'pass' if r['check'] else 'FAIL':>6} {r['iterations']:>14} "
            f"{r['solve_time']:7.2f} {r['cost']:8.4f} {r['apex']:6.3f}"
            + (
                ""
                if r["check"]
                else "  (" + ", ".join(f"{k} {v:.1e}" for k, v in r["worst"].items()) + ")"
            )
        )
    for st in a.steps:
        sub = [r for r in rows if r["step"] == st]
        n = sum(r["discovered"] for r in sub)
        med_t = statistics.median(r["solve_time"] for r in sub)
        med_i = statistics.median(r["iterations_total"] for r in sub)
        print(
            f"step {st:.2f}: discovered {n}/{len(sub)}; median solve {med_t:.2f} s, "
            f"median iterations {med_i:.0f}"
        )
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())

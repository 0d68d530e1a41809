"""Library replans of the HyL jump at IPOPT's offline tolerance and at the closed loop's.

Builds a motion library of ``hyl-jump`` (N = 50, goals 0.80-0.90 m every 0.01 m) and
replans every entry's goal leave-one-out (from the nearest other entry, 0.01 m away), as
``cimp bench speed`` does, with two planners side by side in one process: IPOPT ``tol``
1e-8 (the default) and 1e-5 (the replans of ``cimp mpc``, ``cimp.mpc.loop.REPLAN_SOLVER``).
The first of ``--rounds`` rounds is left out (it builds the solvers); every recorded plan
is checked (``Planner.check``) and its apex compared with the library entry's.

    PYTHONPATH=. python benchmarks/library_tol.py [--rounds 3]
        [--out benchmarks/results/library_tol.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

TOLS = (1e-8, 1e-5)
GOALS = [round(0.80 + 0.01 * i, 10) for i in range(11)]


def main(argv=None) -> dict:
    from cimp.bench.machine import machine_info
    from cimp.library import Library, build
    from cimp.planner import Planner

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    base = ["task.params.N=50"]
    with tempfile.TemporaryDirectory() as tmp:
        lib = build("hyl-jump", {"goal_height": GOALS}, tmp, overrides=base)
        planners = {
            t: Planner(
                "hyl-jump",
                overrides=[
                    *base,
                    "recipe.params.solver.kind=ipopt",
                    f"recipe.params.solver.params.tol={t}",
                ],
            )
            for t in TOLS
        }
        rows = {t: [] for t in TOLS}
        for rnd in range(args.rounds):
            for t, planner in planners.items():  # interleaved: the same load for both
                for i, entry in enumerate(lib.entries):
                    others = [e for j, e in enumerate(lib.entries) if j != i]
                    planner.library = Library({**lib.meta, "entries": others}, lib.arrays, lib.path)
                    planner.forget()
                    t0 = time.perf_counter()
                    plan = planner.replan(goal_height=entry["task_params"]["goal_height"])
                    wall = time.perf_counter() - t0
                    if rnd == 0:
                        continue
                    s = plan.solver[-1]
                    rows[t].append(
                        {
                            "goal": entry["task_params"]["goal_height"],
                            "status": s["status"],
                            "iterations": s["iterations"],
                            "solve_time": s["solve_time"],
                            "wall_time": wall,
                            "check": planner.check(plan).passed,
                            "apex_error": plan.metrics["apex_trunk_height"]
                            - entry["metrics"]["apex_trunk_height"],
                        }
                    )
    summary = {}
    for t, rs in rows.items():
        solve = sorted(r["solve_time"] for r in rs)
        summary[str(t)] = {
            "n": len(rs),
            "iterations_median": statistics.median(r["iterations"] for r in rs),
            "solve_median": statistics.median(solve),
            "solve_p90": solve[int(0.9 * (len(solve) - 1))],
            "wall_median": statistics.median(r["wall_time"] for r in rs),
            "checks_passed": sum(r["check"] for r in rs),
            "apex_error_max": max(abs(r["apex_error"]) for r in rs),
        }
        v = summary[str(t)]
        print(
            f"tol {t:g}: {v['n']} replans, {v['iterations_median']:g} iterations (median), "
            f"solve {1e3 * v['solve_median']:.1f} ms median / {1e3 * v['solve_p90']:.1f} ms "
            f"p90, wall {1e3 * v['wall_median']:.1f} ms; check {v['checks_passed']}/{v['n']}; "
            f"apex within {100 * v['apex_error_max']:.2f} cm of the entry's",
            flush=True,
        )
    result = {"machine": machine_info(), "goals": GOALS, "summary": summary, "rows": rows}
    result["rows"] = {str(t): rs for t, rs in rows.items()}
    if args.out:
        args.out.write_text(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()

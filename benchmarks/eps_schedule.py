"""The HyL jump planned cold with one tight relaxation solve and with relaxation schedules.

For each horizon N and each goal height (Table I's eight and 0.85) the ``hyl-jump`` preset
with cimp's LDLᵀ (``linear_solver: ldl``) is planned from the standing guess with each
relaxation schedule of ``SCHEDULES`` (``recipe.params.eps``): the preset's single solve at
eps = 1e-4, and schedules that first solve a looser relaxation and then tighten it, each
solve warm-started primal-dual from the one before. For every plan: the IPOPT iterations
(summed over the solves; deterministic for given library versions), the cost, the apex,
the independent check and the solve time (one solve, on a shared machine: only a guide;
``cimp bench speed`` times the schedule against the single solve side by side).

    PYTHONPATH=. python benchmarks/eps_schedule.py --out benchmarks/results/eps_schedule.json
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from cimp.bench.machine import machine_info

#: name -> relaxation schedule (``recipe.params.eps``)
SCHEDULES = {
    "1e-4": "[1.0e-4]",
    "3e-3, 1e-4": "[3.0e-3, 1.0e-4]",
    "1e-2, 1e-4": "[1.0e-2, 1.0e-4]",
    "1e-2, 1e-3, 1e-4": "[1.0e-2, 1.0e-3, 1.0e-4]",
}
GOALS = (0.78, 0.80, 0.82, 0.84, 0.85, 0.86, 0.88, 0.90, 0.92)


def run(sizes=(25, 50, 100), goals=GOALS, log=print) -> dict:
    """Plan every (N, schedule, goal); the rows and a per-(N, schedule) summary."""
    from cimp.core.errors import SolveFailed
    from cimp.planner import Planner

    rows = []
    for N in sizes:
        planners = {
            name: Planner(
                "hyl-jump",
                overrides=[
                    f"task.params.N={N}",
                    "recipe.params.solver.params.linear_solver=ldl",
                    f"recipe.params.eps={eps}",
                ],
            )
            for name, eps in SCHEDULES.items()
        }
        for goal in goals:
            for name, planner in planners.items():
                planner.forget()
                try:
                    plan = planner.plan(goal_height=goal)
                    ok, passed = True, planner.check(plan).passed
                except SolveFailed as exc:
                    if exc.plan is None:  # nothing solved: no figures to record
                        rows.append({"N": N, "schedule": name, "goal": goal, "ok": False})
                        log(f"N={N} goal {goal:.2f} [{name}]: failed with no iterate ({exc})")
                        continue
                    plan, ok, passed = exc.plan, False, False
                if "apex_trunk_height" not in plan.metrics:  # a failed cold plan's iterate
                    task = planner.task_for({"goal_height": goal})
                    plan.metrics.update(task.metrics(planner.robot, plan))
                row = {
                    "N": N,
                    "schedule": name,
                    "goal": goal,
                    "ok": ok,
                    "check": passed,
                    "iterations": sum(s["iterations"] for s in plan.solver),
                    "solves": len(plan.solver),
                    "solve_time": sum(s["solve_time"] for s in plan.solver),
                    "cost": plan.metrics["cost"],
                    "apex": plan.metrics["apex_trunk_height"],
                    "apex_time": plan.metrics["apex_time"],
                }
                rows.append(row)
                log(
                    f"N={N} goal {goal:.2f} [{name}]: {row['iterations']} it, cost "
                    f"{row['cost']:.5f}, apex {row['apex']:.4f} m, check "
                    f"{'PASS' if passed else 'FAIL'}"
                )
    summary = []
    for N in sizes:
        base = {r["goal"]: r for r in rows if r["N"] == N and r["schedule"] == "1e-4"}
        for name in SCHEDULES:
            sub = [r for r in rows if r["N"] == N and r["schedule"] == name and "cost" in r]
            summary.append(
                {
                    "N": N,
                    "schedule": name,
                    "iterations": sum(r["iterations"] for r in sub),
                    "passed": sum(r["ok"] and r["check"] for r in sub),
                    "plans": sum(r["N"] == N and r["schedule"] == name for r in rows),
                    "fewer_iterations": sum(
                        r["iterations"] < base[r["goal"]].get("iterations", math.inf) for r in sub
                    ),
                    "cost_not_higher": sum(
                        r["cost"] <= base[r["goal"]].get("cost", math.inf) * (1 + 1e-6) for r in sub
                    ),
                    "max_iterations": max((r["iterations"] for r in sub), default=0),
                }
            )
    return {"machine": machine_info(), "schedules": SCHEDULES, "rows": rows, "summary": summary}


def table(result: dict) -> str:
    """Per N and schedule: iterations over all goals, plans passing the check, goals with
    fewer iterations and with a cost no higher than the single solve's."""
    lines = [
        "| N | eps schedule | iterations, all goals | most in one plan | plans passing "
        "the check | fewer iterations than 1e-4 alone | cost not higher |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in result["summary"]:
        lines.append(
            f"| {s['N']} | {s['schedule']} | {s['iterations']} | {s['max_iterations']} "
            f"| {s['passed']}/{s['plans']} | {s['fewer_iterations']}/{s['plans']} "
            f"| {s['cost_not_higher']}/{s['plans']} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="JSON file for the results")
    ap.add_argument("--sizes", type=int, nargs="+", default=[25, 50, 100])
    args = ap.parse_args(argv)
    result = run(tuple(args.sizes))
    print(table(result))
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

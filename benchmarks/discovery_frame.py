"""The discovery recipe on Table I's step tasks with the exploring ramp's contact force in
its own frame (``force_frame: surface``, the default) and in the vertical frame of the
exact ground and box top (``force_frame: vertical``), IPOPT with MUMPS and with cimp's
LDLᵀ; ``single`` alongside as the reference of Table I's time reduction.

For every task, goal and variant: final surface, cost, iterations per phase and solve time
(median over ``--repeats``; each variant's NLPs built once, goals and repeats re-solve
them, as ``cimp bench table1`` does).

    PYTHONPATH=. python benchmarks/discovery_frame.py --repeats 3 \\
        --out benchmarks/results/discovery_frame.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from cimp.analysis.sequence import contact_sequence
from cimp.bench.machine import machine_info
from cimp.bench.table1 import TASKS
from cimp.core.errors import SolveFailed
from cimp.planner import Planner

#: (recipe, force frame of the exploring ramp)
VARIANTS = (("single", None), ("discovery", "surface"), ("discovery", "vertical"))


def _recipe(kind: str, frame: str | None, linear_solver: str) -> str:
    params = f"solver: {{kind: ipopt, params: {{linear_solver: {linear_solver}}}}}"
    if frame is not None:
        params += f", stages: [{{force_frame: {frame}}}]"
    return f"recipe={{kind: {kind}, params: {{{params}}}}}"


def run_variant(task: str, kind: str, frame, linear_solver: str, repeats: int) -> list[dict]:
    preset, goals = TASKS[task]
    pl = Planner(preset, overrides=[_recipe(kind, frame, linear_solver)])
    rows = []
    for goal in goals:
        times, plan, error = [], None, None
        for _ in range(repeats):
            pl.forget()
            t = time.perf_counter()
            try:
                plan = pl.plan(goal_height=goal)
            except SolveFailed as exc:
                plan, error = exc.plan, str(exc)
            times.append(time.perf_counter() - t)
        seq = contact_sequence(plan, force_tol=0.01 * pl.robot.weight)
        final = [i for i in seq if i.mode == "stance" and i.end == plan.N]
        rows.append(
            {
                "goal": goal,
                "ok": error is None,
                "surface": final[-1].surface if final else None,
                "cost": plan.metrics.get("cost"),
                "iterations": [s["iterations"] for s in plan.solver],
                "solve_time": sum(s["solve_time"] for s in plan.solver),  # the last repeat
                "wall_times": times,
            }
        )
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    out = {"machine": machine_info(), "repeats": a.repeats, "variants": []}
    for linear_solver in ("mumps", "ldl"):
        for task in ("step10", "step15"):
            for kind, frame in VARIANTS:
                rows = run_variant(task, kind, frame, linear_solver, a.repeats)
                v = {
                    "task": task,
                    "recipe": kind,
                    "force_frame": frame,
                    "linear_solver": linear_solver,
                    "rows": rows,
                    "on_top": sum(r["surface"] == "box0.top" for r in rows),
                    "median_wall": statistics.median(
                        statistics.median(r["wall_times"]) for r in rows
                    ),
                    "iterations": [sum(x) for x in zip(*(r["iterations"] for r in rows))],
                }
                out["variants"].append(v)
                print(
                    f"{linear_solver:<6} {task} {kind:<9} {frame or '':<8} on top {v['on_top']}/8 "
                    f"median {v['median_wall']:.3f} s, iterations {v['iterations']}",
                    flush=True,
                )
                Path(a.out).write_text(json.dumps(out, indent=1, default=str))


if __name__ == "__main__":
    main()

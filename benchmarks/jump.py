"""Benchmark of the HyL jump: NLP size, build and solve times, and plan quality per goal height.

For each goal height the config (``hyl-jump`` by default) is planned once with
:func:`cimp.run.plan` (NLP and solver build times, the plan, the independent
check). The solve is then repeated ``--repeats`` times:

* single-phase pipelines with the ``standing`` warm start: the NLP is transcribed
  and the solver built once, and the same standing guess is re-solved on it (so the
  repeats time the solver only);
* any other pipeline (e.g. ``hyl-jump-polish``): :func:`plan` is called again and its
  per-phase ``solve_time`` fields are summed.

The reported solve time is the median over the repeats.

Usage::

    PYTHONPATH=. python benchmarks/jump.py --out benchmarks/results/jump.json
    PYTHONPATH=. python benchmarks/jump.py --solver sqpmethod --goals 0.85
    PYTHONPATH=. python benchmarks/jump.py --config hyl-jump-polish
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

DEFAULT_GOALS = [0.80, 0.83, 0.85, 0.90]


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def ipopt_version() -> str:
    """IPOPT's version from its banner (a tiny solve in a subprocess, whose stdout is read)."""
    import casadi

    code = (
        "import casadi as ca; x = ca.SX.sym('x'); "
        "f = ca.nlpsol('f', 'ipopt', {'x': x, 'f': x**2}, "
        "{'ipopt': {'print_level': 5, 'max_iter': 1}}); "
        "f(x0=1)"
    )
    try:
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=60
        ).stdout
        m = re.search(
            r"Ipopt version ([0-9][0-9.]*)(?:, running with linear solver ([^\n]+?)\.?\n)?", out
        )
        if m:
            return m.group(1) + (f" ({m.group(2)})" if m.group(2) else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return f"bundled with casadi {casadi.__version__}"


def machine() -> dict:
    import casadi
    import pinocchio

    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "cpu_count": os.cpu_count(),
        "cpu_model": cpu_model(),
        "casadi": casadi.__version__,
        "pinocchio": pinocchio.__version__,
        "ipopt": ipopt_version(),
    }


def overrides(goal: float, solver: str | None) -> list[str]:
    out = [f"task.params.goal_height={goal}"]
    if solver:
        out.append(f"recipe.params.solver={{kind: {solver}}}")
    return out


def motion_figures(robot, plan, summary) -> dict:
    """Take-off, countermovement, final rest of the final plan."""
    seq = summary["contact_sequence"]
    foot = robot.contact_frames[0]
    flights = [i for i in seq if i["frame"] == foot and i["mode"] == "flight"]
    takeoff = flights[0]["start"] if flights else None
    q = np.asarray(plan.q, float)
    v = np.asarray(plan.v, float)
    h = robot.meta.base_height_index if hasattr(robot, "meta") else 0
    depth = None
    if takeoff is not None and takeoff > 0:
        depth = float(q[0, h] - q[:takeoff, h].min())
    last = [i for i in seq if i["frame"] == foot][-1] if seq else None
    final_speed = float(np.abs(v[-1]).max())
    ends_at_rest = bool(
        last is not None
        and last["mode"] == "stance"
        and last["end"] == plan.N
        and final_speed < 1e-3
    )
    return {
        "takeoff_knot": takeoff,
        "takeoff_time": float(plan.t[takeoff]) if takeoff is not None else None,
        "landing_knot": (flights[0]["end"] + 1) if flights else None,
        "countermovement_depth": depth,
        "countermovement": bool(depth is not None and depth > 1e-4),
        "final_max_abs_velocity": final_speed,
        "ends_in_stance_at_rest": ends_at_rest,
    }


def resolve_times(config, repeats: int) -> tuple[list[float], list[int], str]:
    """Solve times and iteration counts of ``repeats`` solves (see the module docstring)."""
    from cimp.run import plan
    from cimp.warmstarts.builtin import Standing

    robot, terrain, task, pipeline = config.robot, config.terrain, config.task, config.pipeline
    phases = pipeline.phases
    if len(phases) == 1 and isinstance(phases[0].warmstart, Standing):
        ph = phases[0]
        problem = ph.transcription.transcribe(
            robot, task, ph.terrain or terrain, ph.dynamics, ph.contact, ph.relaxation
        )
        nlp = problem.nlp
        solver_data = ph.solver.create_data(nlp)
        times, iters = [], []
        for r in range(repeats + 1):  # the first solve builds the solver and is not counted
            guess = ph.warmstart.guess(problem, [], robot, task)
            x0, lx, lg, level = guess.x0, guess.lam_x0, guess.lam_g0, guess.level
            t = n = 0
            for eps in ph.relaxation.schedule():
                res = ph.solver.solve(
                    nlp,
                    x0=x0,
                    p=problem.params(task, eps=eps),
                    lam_x0=lx,
                    lam_g0=lg,
                    warm=level,
                    data=solver_data,
                )
                t, n = t + res.solve_time, n + res.iterations
                if not res.status.ok:
                    break
                x0, lx, lg = res.x, res.lam_x, res.lam_g
                from cimp.core.solver import WarmStart

                level = WarmStart.PRIMAL_DUAL
            if r > 0:
                times.append(t)
                iters.append(n)
        return times, iters, "re-solve on one NLP (built once)"
    times, iters = [], []
    data = pipeline.create_data()
    for _ in range(repeats):
        s = plan(config, None, log=None, plot=False, check=False, data=data).summary
        times.append(sum(p["solve_time"] for p in s["phases"]))
        iters.append(sum(p["iterations"] for p in s["phases"]))
    return times, iters, "plan() per repeat"


def bench_goal(config_name: str, goal: float, solver: str | None, repeats: int) -> dict:
    from cimp.core.config import load
    from cimp.run import plan

    config = load(config_name, overrides(goal, solver))
    robot = config.robot
    t0 = time.perf_counter()
    out = plan(config, None, log=None, plot=False)
    wall = time.perf_counter() - t0
    s = out.summary
    phases = s["phases"]
    first = phases[0]
    chk = s.get("check") or {}
    qty = chk.get("quantities", {})
    times, iters, method = resolve_times(config, repeats) if repeats > 0 else ([], [], "none")
    row = {
        "goal": goal,
        "status": s["status"],
        "raw_status": phases[-1]["raw_status"] if phases else None,
        "ok": out.ok,
        "phases": [
            {
                k: p.get(k)
                for k in (
                    "phase",
                    "solver",
                    "eps",
                    "status",
                    "raw_status",
                    "iterations",
                    "solve_time",
                    "build_time",
                    "nlp_build_time",
                )
            }
            for p in phases
        ],
        "nlp_variables": first["nlp_variables"],
        "nlp_constraints": first["nlp_constraints"],
        "nlp_build_time": sum(p["nlp_build_time"] for p in phases),
        "solver_build_time": sum(p["build_time"] for p in phases),
        "iterations": s["iterations"],
        "solve_time_first": s["solve_time"],
        "solve_times": times,
        "repeat_iterations": iters,
        "repeat_method": method,
        "solve_time_median": statistics.median(times) if times else s["solve_time"],
        "plan_wall_time": wall,
        "cost": s["cost"],
        "apex_trunk_height": s["metrics"]["apex_trunk_height"],
        "apex_time": s["metrics"]["apex_time"],
        "max_stance_trunk_height": s["metrics"]["max_stance_trunk_height"],
        "flight": s["flight"],
        "contact_sequence": [(i["mode"], i["start"], i["end"]) for i in s["contact_sequence"]],
        "check_passed": chk.get("passed"),
        "check_failed": [k for k, q in qty.items() if not q["passed"]],
        "dynamics_residual": qty.get("dynamics", {}).get("value"),
        "penetration": qty.get("penetration", {}).get("value"),
        "complementarity": qty.get("complementarity", {}).get("value"),
        "complementarity_limit": qty.get("complementarity", {}).get("limit"),
        "error": s.get("error"),
    }
    row.update(motion_figures(robot, out.plan, s))
    return row


def _f(x, fmt):
    return "—" if x is None else format(x, fmt)


def table(rows: list[dict]) -> str:
    head = [
        "goal (m)",
        "status",
        "vars",
        "cons",
        "NLP build (s)",
        "solver build (s)",
        "iters",
        "solve median (s)",
        "apex (m)",
        "flight",
        "take-off knot",
        "countermove (m)",
        "ends at rest",
        "check",
        "dyn resid (N, N m)",
        "penetration (m)",
        "compl (N m) / limit",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        cells = [
            f"{r['goal']:.2f}",
            r["status"],
            str(r["nlp_variables"]),
            str(r["nlp_constraints"]),
            _f(r["nlp_build_time"], ".2f"),
            _f(r["solver_build_time"], ".2f"),
            str(r["iterations"]),
            _f(r["solve_time_median"], ".3f"),
            _f(r["apex_trunk_height"], ".4f"),
            "yes" if r["flight"] else "no",
            _f(r["takeoff_knot"], "d"),
            _f(r["countermovement_depth"], ".4f"),
            "yes" if r["ends_in_stance_at_rest"] else "no",
            "PASS" if r["check_passed"] else "FAIL " + ",".join(r["check_failed"]),
            _f(r["dynamics_residual"], ".1e"),
            _f(r["penetration"], ".1e"),
            f"{_f(r['complementarity'], '.2e')} / {_f(r['complementarity_limit'], '.2e')}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument(
        "--goals", type=float, nargs="+", default=DEFAULT_GOALS, help="goal trunk heights (m)"
    )
    ap.add_argument(
        "--repeats", type=int, default=5, help="timed solves per goal (median reported)"
    )
    ap.add_argument("--out", type=Path, help="write the results as JSON to this file")
    ap.add_argument(
        "--solver",
        default=None,
        help="solver kind of the single recipe (e.g. ipopt, sqpmethod); default: the config's",
    )
    ap.add_argument(
        "--config", default="hyl-jump", help="preset name or config file (default hyl-jump)"
    )
    args = ap.parse_args(argv)

    info = machine()
    rows = []
    for g in args.goals:
        row = bench_goal(args.config, g, args.solver, args.repeats)
        rows.append(row)
        print(
            f"goal {g:.2f}: {row['status']}, {row['iterations']} it, "
            f"median solve {row['solve_time_median']:.3f} s,"
            f" apex {row['apex_trunk_height']:.4f} m, "
            f"check {'PASS' if row['check_passed'] else 'FAIL'}",
            file=sys.stderr,
            flush=True,
        )
    md = table(rows)
    print(md)
    print()
    print(
        f"machine: {info['platform']}, {info['cpu_model']}, {info['cpu_count']} CPUs; "
        f"casadi {info['casadi']}, "
        f"pinocchio {info['pinocchio']}, IPOPT {info['ipopt']}"
    )
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        result = {
            "config": args.config,
            "solver": args.solver or "config default",
            "repeats": args.repeats,
            "goals": args.goals,
            "machine": info,
            "results": rows,
            "table": md,
        }
        args.out.write_text(json.dumps(result, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""fatrop (then a warm IPOPT polish) against IPOPT alone on the HyL jump, side by side.

For each horizon N one :class:`cimp.Planner` of ``hyl-jump`` (IPOPT, block layout) and
one of ``hyl-jump-fatrop`` (fatrop on the stage-wise layout, then IPOPT warm from
fatrop's iterate to the check's tolerances) are built, then planned cold from the
standing guess ``--repeats`` times, alternating, so both see the same machine load.
Each row records the solve times (the sum over phases), iterations per phase, the cost
and the independent check; the ratio is of medians measured in the same run.

Usage::

    PYTHONPATH=. python benchmarks/fatrop_jump.py --repeats 7 \
        --out benchmarks/results/fatrop_jump.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path


def main(argv=None) -> int:
    from cimp.bench.machine import cpu_counters, cpu_share, machine_info
    from cimp.planner import Planner

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="*", default=[25, 50, 100])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    cpu0 = cpu_counters()
    rows = []
    for N in args.sizes:
        planners = {
            name: Planner(name, overrides=[f"task.params.N={N}"])
            for name in ("hyl-jump", "hyl-jump-fatrop")
        }
        runs = {name: [] for name in planners}
        for _ in range(args.repeats):
            for name, planner in planners.items():
                plan = planner.plan()
                runs[name].append(
                    {
                        "solve_time": sum(s["solve_time"] for s in plan.solver),
                        "iterations": [s["iterations"] for s in plan.solver],
                        "status": [s["status"] for s in plan.solver],
                        "cost": plan.metrics["cost"],
                        "check": planner.check(plan).passed,
                    }
                )
        row = {"N": N}
        for name, rs in runs.items():
            row[name] = {
                "median_solve_s": statistics.median(r["solve_time"] for r in rs),
                "iterations": rs[0]["iterations"],
                "status": rs[0]["status"],
                "cost": rs[0]["cost"],
                "checks_passed": sum(r["check"] for r in rs),
                "runs": rs,
            }
        row["speedup"] = (
            row["hyl-jump"]["median_solve_s"] / row["hyl-jump-fatrop"]["median_solve_s"]
        )
        rows.append(row)
        a, b = row["hyl-jump"], row["hyl-jump-fatrop"]
        print(
            f"N = {N}: ipopt {a['median_solve_s']:.3f} s {a['iterations']} cost {a['cost']:.6f}"
            f" | fatrop+polish {b['median_solve_s']:.3f} s {b['iterations']} cost "
            f"{b['cost']:.6f} | x{row['speedup']:.2f}; checks {a['checks_passed']}/"
            f"{args.repeats}, {b['checks_passed']}/{args.repeats}",
            flush=True,
        )
    out = {
        "machine": machine_info(),
        "cpu_share": cpu_share(cpu0),
        "repeats": args.repeats,
        "rows": rows,
    }
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(out, indent=1))
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

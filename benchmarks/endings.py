"""Does every shipped preset end carrying its weight steadily?

Plans each preset (default: all of ``cimp presets``) with :func:`cimp.run.plan` and
records ``final_support_min`` / ``final_support_max`` (the total vertical contact force
over the last 5 knots, in body weights; :func:`cimp.tasks.jump.final_support`), the
status, the check and the wall time. ``--set`` applies an override to every preset (e.g.
``task.params.terminal_weight=0.1``, the former default, to see the drop it causes).

Usage::

    PYTHONPATH=. python benchmarks/endings.py --out benchmarks/results/endings.json
    PYTHONPATH=. python benchmarks/endings.py --presets hyl-jump \
        --set task.params.terminal_weight=0.1
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def main(argv=None) -> int:
    from cimp.bench.machine import machine_info
    from cimp.core.config import load, presets
    from cimp.run import plan
    from cimp.tasks.jump import final_support

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="*", default=None, help="default: every preset")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    rows = []
    for name in args.presets or presets():
        t0 = time.perf_counter()
        s = load(name, args.set)
        result = plan(s, log=None, plot=False)
        row = {"preset": name, "ok": result.ok, "wall_time": time.perf_counter() - t0}
        if result.plan is not None:
            lo, hi = final_support(s.robot, result.plan)
            row.update(
                final_support_min=lo,
                final_support_max=hi,
                steady=bool(0.9 <= lo and hi <= 1.1),
                status=result.summary.get("status"),
                check=result.summary.get("check", {}).get("passed"),
            )
        rows.append(row)
        print(json.dumps(row), flush=True)
    out = {"machine": machine_info(), "overrides": args.set, "rows": rows}
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

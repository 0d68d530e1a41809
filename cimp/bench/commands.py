"""``cimp bench table1``, ``cimp bench speed`` and ``cimp bench closed-loop``. Exit status 0
once the results are written (failed solves are rows of the results, not errors), 2 when
the arguments are refused."""

from __future__ import annotations

import argparse
import math


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def add_parsers(sub) -> None:
    """Register the ``bench`` subcommand (``table1``, ``speed``, ``closed-loop``,
    ``compare``)."""
    b = sub.add_parser("bench", help="run a benchmark")
    bsub = b.add_subparsers(dest="bench", required=True)
    t = bsub.add_parser("table1", help="the paper's Table I: hierarchical vs single over 8 goals")
    t.add_argument("--out", required=True, help="directory for table1.json, table1.md, table1.png")
    t.add_argument("--repeats", type=int, default=3, help="repeats per goal (times are medians)")
    t.add_argument("--quick", action="store_true", help="3 goals per task, for a smoke run")
    t.add_argument("--tasks", nargs="+", default=None, help="subset of: jump step10 step15")
    t.add_argument("--recipes", nargs="+", default=None, help="recipes besides single")
    t.add_argument(
        "--workers",
        type=int,
        default=1,
        help="Dask worker processes (one thread each); 1 runs here, in order",
    )
    t.add_argument(
        "--scheduler", default=None, metavar="tcp://HOST:PORT", help="an existing Dask cluster"
    )
    t.add_argument(
        "--linear-solver",
        choices=["mumps", "ldl"],
        default="ldl",
        help="IPOPT's linear solver in every recipe (default ldl: cimp's, docs/speed.md; "
        "mumps: the recipes' own default)",
    )
    t.add_argument(
        "--force-frame",
        choices=["surface", "vertical"],
        default="vertical",
        help="frame of the contact force on discovery's exploring ramp (default vertical; "
        "surface: the recipe's own default; docs/benchmarks.md)",
    )
    t.add_argument(
        "--warm-mu-init",
        type=_positive_float,
        default=1.0e-6,
        metavar="MU",
        help="IPOPT's mu_init of primal warm starts, the full phase after a centroidal one "
        "(default 1e-6; the recipes' own: 1e-4)",
    )
    t.set_defaults(fn=_cmd_table1)
    sp = bsub.add_parser("speed", help="cold/warm solve times, library replans, overhead")
    sp.add_argument("--out", required=True, help="directory for speed.json, speed.md, speed.png")
    sp.add_argument("--repeats", type=int, default=20, help="solves per series (>= 20 for p90)")
    sp.add_argument("--sizes", type=int, nargs="+", default=[25, 50, 100], help="horizons N")
    sp.add_argument(
        "--compiled-sizes",
        type=int,
        nargs="*",
        default=None,
        help="horizons with compiled functions, among --sizes (default: 25 and 50 where "
        "benchmarked; the first compile of each takes minutes)",
    )
    sp.add_argument(
        "--reference-repeats", type=int, default=5, help="cold solves of the two references"
    )
    sp.add_argument("--no-library", action="store_true", help="skip the library replans")
    sp.add_argument("--no-wall", action="store_true", help="skip the `cimp plan` wall time")
    sp.set_defaults(fn=_cmd_speed)
    cl = bsub.add_parser(
        "closed-loop", help="open loop vs closed-loop replanning in MuJoCo over seeded samples"
    )
    cl.add_argument("--out", required=True, help="directory for closed-loop.json and .md")
    cl.add_argument("--samples", type=int, default=10, help="samples per scenario")
    cl.add_argument("--seed", type=int, default=0, help="seed of the disturbance draws")
    cl.add_argument("--scenarios", nargs="+", default=None, help="subset of the scenarios")
    cl.add_argument(
        "--ideal", action="store_true", help="also run every sample with zero replan latency"
    )
    cl.add_argument(
        "--compare",
        metavar="OLD",
        help="a stored closed-loop.json (or its folder) to compare the new run with; "
        "writes compare.md",
    )
    cl.set_defaults(fn=_cmd_closed_loop)
    cmp = bsub.add_parser(
        "compare", help="what changed between two closed-loop.json results (counts, latency)"
    )
    cmp.add_argument("old", help="the earlier closed-loop.json or its folder")
    cmp.add_argument("new", help="the later closed-loop.json or its folder")
    cmp.set_defaults(fn=_cmd_compare)


def _read_closed_loop(path: str, what: str) -> dict:
    """A ``closed-loop.json`` given as the file or its folder; a clear error otherwise."""
    import json
    from pathlib import Path

    from cimp.core.errors import ConfigError

    p = Path(path)
    if p.is_dir():
        p = p / "closed-loop.json"
    if not p.is_file():
        raise ConfigError(what, "no closed-loop.json there", value=str(path))
    try:
        data = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(what, f"cannot be read as JSON: {exc}", value=str(p)) from None
    if not isinstance(data, dict) or "rows" not in data or "samples" not in data:
        raise ConfigError(what, "is not a closed-loop.json (no 'rows'/'samples')", value=str(p))
    return data


def _cmd_compare(args) -> int:
    from cimp.mpc.bench import compare, compare_table

    old = _read_closed_loop(args.old, "OLD")
    new = _read_closed_loop(args.new, "NEW")
    print(compare_table(compare(old, new)), end="")
    return 0


def _cmd_speed(args) -> int:
    from cimp.bench.speed import main
    from cimp.core.errors import ConfigError
    from cimp.run import check_out

    # refused before anything is solved or written
    if args.repeats < 1:
        raise ConfigError("--repeats", "must be >= 1", value=args.repeats)
    if args.reference_repeats < 0:
        raise ConfigError("--reference-repeats", "must be >= 0", value=args.reference_repeats)
    for n in args.sizes:
        if n < 1:
            raise ConfigError("--sizes", "every horizon N must be >= 1", value=n)
    if args.compiled_sizes is None:
        args.compiled_sizes = [n for n in (25, 50) if n in args.sizes]
    for n in args.compiled_sizes:
        if n not in args.sizes:
            raise ConfigError(
                "--compiled-sizes",
                "must be among --sizes",
                value=n,
                choices=[str(m) for m in args.sizes],
            )
    check_out(args.out, replace=False)
    main(
        args.out,
        sizes=args.sizes,
        repeats=args.repeats,
        compiled_sizes=args.compiled_sizes,
        reference_repeats=args.reference_repeats,
        library=not args.no_library,
        wall=not args.no_wall,
        log=lambda s: print(s, flush=True),
    )
    return 0


def _cmd_closed_loop(args) -> int:
    from cimp.core.errors import ConfigError
    from cimp.mpc.bench import main
    from cimp.mpc.scenarios import get
    from cimp.run import check_out
    from cimp.sim import require_mujoco

    if args.samples < 1:
        raise ConfigError("--samples", "must be >= 1", value=args.samples)
    for name in args.scenarios or []:
        get(name)
    require_mujoco()
    old = _read_closed_loop(args.compare, "--compare") if args.compare else None
    check_out(args.out, replace=False)
    result = main(
        args.out,
        samples=args.samples,
        seed=args.seed,
        scenarios=args.scenarios,
        ideal=args.ideal,
        log=lambda s: print(s, flush=True),
    )
    if old is not None:
        from pathlib import Path

        from cimp.mpc.bench import compare, compare_table

        text = compare_table(compare(old, result))
        (Path(args.out) / "compare.md").write_text(text)
        print(f"against {args.compare}:\n{text}", end="")
    return 0


def _cmd_table1(args) -> int:
    from cimp.bench.table1 import TASKS, Setting, main
    from cimp.core.errors import ConfigError
    from cimp.run import check_out

    if args.repeats < 1:
        raise ConfigError("--repeats", "must be >= 1", value=args.repeats)
    if args.workers < 1:
        raise ConfigError("--workers", "must be >= 1", value=args.workers)
    bad = [t for t in args.tasks or [] if t not in TASKS]
    if bad:
        raise ConfigError("--tasks", f"unknown task(s) {', '.join(bad)}", choices=TASKS)
    check_out(args.out, replace=False)
    main(
        args.out,
        repeats=args.repeats,
        quick=args.quick,
        tasks=args.tasks,
        recipes=args.recipes,
        log=lambda s: print(s, flush=True),
        workers=args.workers,
        scheduler=args.scheduler,
        setting=Setting(args.linear_solver, args.force_frame, args.warm_mu_init),
    )
    return 0

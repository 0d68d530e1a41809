"""``cimp bench table1``, ``cimp bench speed`` and ``cimp bench closed-loop``. Exit status 0
once the results are written (failed solves are rows of the results, not errors), 2 when
the arguments are refused."""

from __future__ import annotations


def add_parsers(sub) -> None:
    """Register the ``bench`` subcommand (``table1``, ``speed``, ``closed-loop``)."""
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
    t.set_defaults(fn=_cmd_table1)
    sp = bsub.add_parser("speed", help="cold/warm solve times, library replans, overhead")
    sp.add_argument("--out", required=True, help="directory for speed.json, speed.md, speed.png")
    sp.add_argument("--repeats", type=int, default=20, help="solves per series (>= 20 for p90)")
    sp.add_argument("--sizes", type=int, nargs="+", default=[25, 50, 100], help="horizons N")
    sp.add_argument(
        "--compiled-sizes",
        type=int,
        nargs="*",
        default=[25, 50],
        help="horizons with compiled functions (the first compile of each takes minutes)",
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
    cl.set_defaults(fn=_cmd_closed_loop)


def _cmd_speed(args) -> int:
    from cimp.bench.speed import main
    from cimp.core.errors import ConfigError

    if args.repeats < 1:
        raise ConfigError("--repeats", "must be >= 1", value=args.repeats)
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
    check_out(args.out, replace=False)
    main(
        args.out,
        samples=args.samples,
        seed=args.seed,
        scenarios=args.scenarios,
        ideal=args.ideal,
        log=lambda s: print(s, flush=True),
    )
    return 0


def _cmd_table1(args) -> int:
    from cimp.bench.table1 import TASKS, main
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
    )
    return 0

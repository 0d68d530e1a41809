"""``cimp sweep`` and ``cimp robustness``: grids and Monte Carlo studies on Dask."""

from __future__ import annotations

import sys


def _engine_args(p) -> None:
    p.add_argument(
        "--workers",
        type=int,
        default=2,
        help="worker processes of the local Dask cluster (one thread each); 0 runs serially here",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="use an existing Dask cluster instead of a local one",
    )
    p.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a config entry (repeatable)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress line")


def add_parsers(sub) -> None:
    """Register the ``sweep`` and ``robustness`` subcommands."""
    s = sub.add_parser("sweep", help="plan a grid of configs on Dask (resumable)")
    s.add_argument("config", help="config file or preset")
    s.add_argument(
        "--grid",
        action="append",
        metavar="KEY=VALUES",
        required=True,
        help="a swept key: a,b,c or start:stop:step (repeatable; the product is planned)",
    )
    s.add_argument("--zip", action="store_true", help="pair the --grid axes entry by entry instead")
    s.add_argument("--repeats", type=int, default=1, help="plan every point this many times")
    s.add_argument("--out", required=True, help="sweep folder (jobs/, results.csv, results.jsonl)")
    _engine_args(s)
    s.set_defaults(fn=_cmd_sweep)

    r = sub.add_parser("robustness", help="Monte Carlo robustness study of a preset")
    r.add_argument("config", help="config file or preset (a step or jump task)")
    r.add_argument("--samples", type=int, default=100, help="number of random samples")
    r.add_argument("--seed", type=int, default=0, help="random seed (the study is reproducible)")
    r.add_argument("--out", required=True, help="study folder")
    _engine_args(r)
    r.set_defaults(fn=_cmd_robustness)


def _cmd_sweep(args) -> int:
    from cimp.core.errors import ConfigError
    from cimp.sweep.engine import run_sweep, summary_table
    from cimp.sweep.grid import expand, parse_axis
    from cimp.sweep.jobs import resolve_jobs

    if args.repeats < 1:
        raise ConfigError("--repeats", "must be >= 1", value=args.repeats)
    if args.workers < 0:
        raise ConfigError("--workers", "must be >= 0", value=args.workers)
    points = expand([parse_axis(g) for g in args.grid], zip_axes=args.zip)
    jobs = resolve_jobs(args.config, list(args.set or []), points, repeats=args.repeats)
    print(f"sweep of {args.config}: {len(jobs)} jobs into {args.out}", file=sys.stderr, flush=True)
    rows = run_sweep(
        jobs,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.no_progress,
    )
    print(summary_table(rows))
    print(f"wrote {args.out}/results.csv and results.jsonl")
    return 0 if all(r.get("status") not in ("internal_error", "worker_died") for r in rows) else 4


def _cmd_robustness(args) -> int:
    from cimp.core.errors import ConfigError
    from cimp.sweep.robustness import run_study

    if args.samples < 1:
        raise ConfigError("--samples", "must be >= 1", value=args.samples)
    report = run_study(
        args.config,
        args.out,
        samples=args.samples,
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        overrides=list(args.set or []),
        progress=not args.no_progress,
    )
    print(report["text"])
    return 0

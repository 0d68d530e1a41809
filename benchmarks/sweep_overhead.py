"""Per-job overhead of the sweep engine, measured on trivial jobs.

Two figures, on a local Dask cluster of ``--workers`` single-threaded processes:

1. the engine's round trip per job: ``--jobs`` no-op tasks submitted and gathered the way
   ``cimp.sweep.engine`` submits jobs (one future per job, ``as_completed``), wall time
   divided by the number of jobs (the cluster's start-up reported apart);
2. cimp's job wrapper: for a small sweep of short plans (HyL jump, N = 20), the job time
   minus the plan's own wall time (building the config, running the check, writing the
   job folder and its row).

Usage: ``python benchmarks/sweep_overhead.py [--workers 2] [--jobs 200]
[--out benchmarks/results/sweep_overhead.json]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path


def _noop(i):
    return i


def engine_round_trip(workers: int, jobs: int) -> dict:
    from distributed import as_completed

    from cimp.sweep.cluster import local_cluster

    t0 = time.perf_counter()
    with local_cluster(workers, dashboard=False) as client:
        start = time.perf_counter() - t0
        t1 = time.perf_counter()
        futures = [client.submit(_noop, i, pure=False) for i in range(jobs)]
        for f in as_completed(futures):
            f.result()
        wall = time.perf_counter() - t1
    return {"cluster_start_s": start, "jobs": jobs, "wall_s": wall, "per_job_ms": 1e3 * wall / jobs}


def wrapper_overhead(workers: int) -> dict:
    from cimp.sweep.engine import run_sweep
    from cimp.sweep.grid import expand, parse_axis
    from cimp.sweep.jobs import resolve_jobs

    jobs = resolve_jobs(
        "hyl-jump",
        ["task.params.N=20"],
        expand([parse_axis("task.params.goal_height=0.78:0.90:0.02")]),
    )
    rows = run_sweep(jobs, tempfile.mkdtemp(), workers=workers, progress=False)
    over = [r["job_time"] - r["wall_time"] for r in rows if r.get("wall_time") is not None]
    return {
        "jobs": len(rows),
        "median_job_s": statistics.median(r["job_time"] for r in rows),
        "median_plan_wall_s": statistics.median(r["wall_time"] for r in rows),
        "median_wrapper_overhead_s": statistics.median(over),
    }


def main() -> None:
    from cimp.bench.machine import machine_info

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=200)
    ap.add_argument("--out", default="benchmarks/results/sweep_overhead.json")
    a = ap.parse_args()
    res = {
        "machine": machine_info(),
        "workers": a.workers,
        "engine": engine_round_trip(a.workers, a.jobs),
        "wrapper": wrapper_overhead(a.workers),
    }
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=1))
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()

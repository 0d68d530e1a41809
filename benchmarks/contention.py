"""Two different Table I cells solved alone and at once: in plain processes and in Dask.

Each of two processes builds one Table I cell (``step10`` / ``single`` at 0.805 and
``step15`` / ``single`` at 0.84, NLPs built once) and then, ``--rounds`` times, solves
its cell **alone** (the other process waits) and **together** (both at once). The same is
done in the two workers of a cimp Dask cluster (:func:`cimp.sweep.cluster.local_cluster`,
each cell pinned to one worker). The ratio together / alone of each cell's median is how
much the two slow each other; comparing the two settings tells the cores' share of the
slowdown a two-worker sweep sees from Dask's.

Usage: ``python benchmarks/contention.py [--rounds 4] [--dask-settings JSON] [--out FILE]``
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import time

CELLS = [("step10", "single", 0.805), ("step15", "single", 0.84)]


def _solve(cell) -> float:
    from cimp.bench import table1

    t = time.perf_counter()
    table1.cell(*cell, 1)
    return time.perf_counter() - t


def _plain_worker(idx, cell, rounds, barrier, queue) -> None:
    _solve(cell)  # build
    times = {"alone": [], "together": []}
    for _ in range(rounds):
        for turn in range(len(CELLS)):
            barrier.wait()
            if turn == idx:
                times["alone"].append(_solve(cell))
            barrier.wait()
        barrier.wait()
        times["together"].append(_solve(cell))
        barrier.wait()
    queue.put((idx, times))


def plain(rounds: int) -> list[dict]:
    """Alone / together solve times of each cell in two spawned processes."""
    ctx = mp.get_context("spawn")
    barrier, queue = ctx.Barrier(len(CELLS)), ctx.Queue()
    procs = [
        ctx.Process(target=_plain_worker, args=(i, c, rounds, barrier, queue))
        for i, c in enumerate(CELLS)
    ]
    for p in procs:
        p.start()
    results = dict(queue.get() for _ in procs)
    for p in procs:
        p.join()
    return [results[i] for i in range(len(CELLS))]


def _series(cell, n) -> list[float]:
    return [_solve(cell) for _ in range(n)]


def dask(rounds: int, settings: dict) -> list[dict]:
    """The same in the two workers of a cimp cluster: together first, then each alone."""
    from cimp.sweep.cluster import local_cluster

    with local_cluster(len(CELLS), dashboard=False, settings=settings) as client:
        workers = sorted(client.scheduler_info()["workers"])
        builds = [client.submit(_solve, c, workers=[w], pure=False) for c, w in zip(CELLS, workers)]
        [f.result() for f in builds]
        together = [
            client.submit(_series, c, rounds, workers=[w], pure=False)
            for c, w in zip(CELLS, workers)
        ]
        together = [f.result() for f in together]
        alone = [
            client.submit(_series, c, rounds, workers=[w], pure=False).result()
            for c, w in zip(CELLS, workers)
        ]
    return [{"alone": a, "together": t} for a, t in zip(alone, together)]


def _summary(runs: list[dict]) -> list[dict]:
    out = []
    for cell, times in zip(CELLS, runs):
        alone, together = statistics.median(times["alone"]), statistics.median(times["together"])
        out.append(
            {
                "cell": list(cell),
                "alone_s": alone,
                "together_s": together,
                "inflation": together / alone,
                "times": times,
            }
        )
    return out


def main() -> dict:
    from cimp.bench.machine import cpu_counters, cpu_share, machine_info

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--dask-settings", default="{}", help="Dask configuration (JSON)")
    ap.add_argument("--out", help="write the results to this JSON file")
    args = ap.parse_args()
    cpu0 = cpu_counters()
    result = {
        "command": "python benchmarks/contention.py --rounds "
        f"{args.rounds} --dask-settings '{args.dask_settings}'",
        "machine": machine_info(),
        "plain": _summary(plain(args.rounds)),
        "dask": _summary(dask(args.rounds, json.loads(args.dask_settings))),
    }
    result["cpu_share"] = cpu_share(cpu0)
    for kind in ("plain", "dask"):
        for row in result[kind]:
            print(
                f"{kind:<6} {row['cell'][0]:<7} alone {row['alone_s']:.3f} s  "
                f"together {row['together_s']:.3f} s  x{row['inflation']:.2f}"
            )
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(result, fh, indent=1)
    return result


if __name__ == "__main__":
    main()

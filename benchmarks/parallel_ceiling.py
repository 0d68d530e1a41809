"""How much faster two processes can be than one on this machine: the parallel ceiling.

Two plain worker processes (no Dask), each with the NLP of one Table I cell built
(``step10`` / ``single``, re-solved at goal 0.805). Every round times the same solve
alone (one process solves, the other waits) and together (both solve at once, released by
a barrier), ``--rounds`` rounds alternating, so the machine's drift hits both alike. A
second, solver-free load (a pure-Python loop of fixed length) shows whether the slowdown
belongs to the solver or to the cores.

The ceiling of any two-worker speed-up is ``2 / inflation`` with ``inflation`` the median
together / alone time ratio.

Usage: ``python benchmarks/parallel_ceiling.py [--rounds 7] [--out FILE]``
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import time


def _spin() -> float:
    t = time.perf_counter()
    x = 0
    for i in range(3_000_000):
        x += i * i % 7
    return time.perf_counter() - t


def _solve() -> float:
    from cimp.bench import table1

    return table1.cell("step10", "single", 0.805, 1)["solve_time"]


def _worker(index, barrier, orders, results):
    from cimp.bench import table1

    table1.cell("step10", "single", 0.775, 1)  # build the NLP once
    barrier.wait()
    while True:
        order = orders.get()
        if order is None:
            return
        load, together = order
        barrier.wait()
        if together or index == 0:
            results.put((index, load, together, _solve() if load == "solve" else _spin()))
        barrier.wait()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--out", default=None)
    a = p.parse_args()
    from cimp.bench.machine import cpu_counters, cpu_share, machine_info

    cpu0 = cpu_counters()
    ctx = mp.get_context("spawn")
    barrier = ctx.Barrier(2)
    queues = [ctx.Queue(), ctx.Queue()]
    results = ctx.Queue()
    procs = [ctx.Process(target=_worker, args=(i, barrier, queues[i], results)) for i in range(2)]
    for pr in procs:
        pr.start()
    times: dict = {}
    n = 0
    for _ in range(a.rounds):
        for load in ("solve", "spin"):
            for together in (False, True):
                for q in queues:
                    q.put((load, together))
                for _ in range(2 if together else 1):
                    _, ld, tg, t = results.get()
                    times.setdefault(f"{ld}-{'together' if tg else 'alone'}", []).append(t)
                    n += 1
    for q in queues:
        q.put(None)
    for pr in procs:
        pr.join()
    out = {
        "command": f"python benchmarks/parallel_ceiling.py --rounds {a.rounds}",
        "machine": machine_info(),
        "times_s": times,
        "median_s": {k: statistics.median(v) for k, v in times.items()},
        "cpu_share": cpu_share(cpu0),
    }
    m = out["median_s"]
    out["inflation"] = {
        load: m[f"{load}-together"] / m[f"{load}-alone"] for load in ("solve", "spin")
    }
    out["ceiling_2_workers"] = {load: 2 / r for load, r in out["inflation"].items()}
    for load in ("solve", "spin"):
        print(
            f"{load:<6} alone {m[f'{load}-alone']:.3f} s  together {m[f'{load}-together']:.3f} s"
            f"  inflation x{out['inflation'][load]:.2f}"
            f"  ceiling {out['ceiling_2_workers'][load]:.2f}x"
        )
    if a.out:
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()

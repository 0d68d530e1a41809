"""The same HyL solve in a plain process and in Dask workers, side by side.

Measures IPOPT's solve time of one Table I cell (``step10`` / ``single`` at goal 0.805,
NLP built once per process, then re-solved) in four processes, none of them this one
(which hosts the clusters' schedulers): one solve each per round, ``--repeats`` rounds,
so that the machine's drift hits all alike:

1. ``process``: a plain spawned process; ``process-trim``: the same with
   ``MALLOC_TRIM_THRESHOLD_=65536`` set (the variable alone, no Dask);
2. ``dask-default``: a one-worker ``LocalCluster`` with Dask's default worker environment
   (its nanny sets ``MALLOC_TRIM_THRESHOLD_=65536``);
3. ``cimp-cluster``: :func:`cimp.sweep.cluster.local_cluster`, which starts workers
   without that variable.

Usage: ``python benchmarks/worker_env.py [--repeats 7] [--out FILE]``
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import time
from contextlib import ExitStack

TRIM = "MALLOC_TRIM_THRESHOLD_"


def _build() -> None:
    from cimp.bench import table1

    table1.cell("step10", "single", 0.775, 1)


def solve_once() -> dict:
    """One solve of the cell (built by :func:`_build` in this process before)."""
    import os

    from cimp.bench import table1

    row = table1.cell("step10", "single", 0.805, 1)
    return {
        "solve_s": row["solve_time"],
        "iterations": row["iterations"],
        "malloc_trim_threshold": os.environ.get("MALLOC_TRIM_THRESHOLD_"),
    }


def _serve(orders, results):
    """A plain worker process: build the cell, then solve it once per order."""
    _build()
    results.put(None)
    while orders.get() is not None:
        results.put(solve_once())


class PlainProcess:
    """A spawned process (no Dask) that solves on request; ``env`` is set before it starts
    (glibc reads ``MALLOC_TRIM_THRESHOLD_`` at process start)."""

    def __init__(self, env: dict):
        import multiprocessing as mp

        from cimp.sweep.cluster import kept_environment

        ctx = mp.get_context("spawn")
        self.orders, self.results = ctx.Queue(), ctx.Queue()
        with kept_environment():
            os.environ.pop(TRIM, None)
            os.environ.update(env)
            self.proc = ctx.Process(target=_serve, args=(self.orders, self.results))
            self.proc.start()
        self.results.get()  # built

    def solve(self) -> dict:
        self.orders.put(True)
        return self.results.get()

    def close(self) -> None:
        self.orders.put(None)
        self.proc.join()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--out", default=None)
    a = p.parse_args()
    from distributed import Client, LocalCluster

    from cimp.bench.machine import cpu_counters, cpu_share, machine_info
    from cimp.sweep.cluster import kept_environment, local_cluster

    cpu0 = cpu_counters()
    t0 = time.perf_counter()
    with ExitStack() as stack:
        plain = PlainProcess({})
        trim = PlainProcess({TRIM: "65536"})
        stack.callback(plain.close)
        stack.callback(trim.close)
        with kept_environment():  # the nanny writes its worker environment into ours
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=1,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
            )
        default = stack.enter_context(Client(cluster))
        ours = stack.enter_context(local_cluster(1, dashboard=False))
        places = {
            "process": plain.solve,
            "process-trim": trim.solve,
            "dask-default": lambda: default.submit(solve_once, pure=False).result(),
            "cimp-cluster": lambda: ours.submit(solve_once, pure=False).result(),
        }
        default.submit(_build, pure=False).result()
        ours.submit(_build, pure=False).result()
        samples = {name: [] for name in places}
        for _ in range(a.repeats):  # one solve per place per round: drift hits all alike
            for name, run in places.items():
                samples[name].append(run())
    runs = {}
    for name, rows in samples.items():
        times = [r["solve_s"] for r in rows]
        runs[name] = {
            "solve_s": times,
            "median_s": statistics.median(times),
            "iterations": sorted({tuple(r["iterations"]) for r in rows}),
            "malloc_trim_threshold": rows[0]["malloc_trim_threshold"],
        }
    base = runs["process"]["median_s"]
    for name, r in runs.items():
        r["ratio_to_process"] = r["median_s"] / base
        print(
            f"{name:<13} median solve {r['median_s']:.3f} s  x{r['ratio_to_process']:.2f}  "
            f"iterations {r['iterations']}  "
            f"MALLOC_TRIM_THRESHOLD_={r['malloc_trim_threshold']}"
        )
    out = {
        "command": f"python benchmarks/worker_env.py --repeats {a.repeats}",
        "machine": machine_info(),
        "cell": ["step10", "single", 0.805],
        "repeats": a.repeats,
        "runs": runs,
        "wall_s": time.perf_counter() - t0,
        "cpu_share": cpu_share(cpu0),
    }
    if a.out:
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()

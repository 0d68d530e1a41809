"""How much faster two processes can be than one on this machine: the parallel ceiling.

Two plain worker processes (no Dask), each with the NLP of one Table I cell built
(``step10`` / ``single``, re-solved at goal 0.805). Every round times the same solve
alone (one process solves, the other waits) and together (both solve at once, released by
a barrier), ``--rounds`` rounds alternating, so the machine's drift hits both alike. A
second, solver-free load (a pure-Python loop of fixed length) shows whether the slowdown
belongs to the solver or to the cores.

The ceiling of any two-worker speed-up is ``2 / inflation`` with ``inflation`` the median
together / alone time ratio.

``--table1`` measures the whole ``cimp bench table1 --quick --repeats 1`` workload (one
job per task and recipe, longest first, as the benchmark submits them) four ways,
``--table1-rounds`` times in rotation: serially in one process, on a plain two-process
pool (``multiprocessing``, no Dask), on a two-worker cimp Dask cluster that keeps Dask's
bookkeeping, and on one as shipped (quieted); it reports each one's wall time, the summed
job and solve times, and the speed-ups.

Usage: ``python benchmarks/parallel_ceiling.py [--rounds 7] [--table1] [--table1-rounds 1]
[--out FILE]``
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


def _table1_groups():
    from cimp.bench import table1

    return table1.longest_first([(t, r) for t in table1.TASKS for r in table1.RECIPES])


def _table1_job(pair):
    from cimp.bench import table1

    t = time.perf_counter()
    rows = table1.group(*pair, table1.TASKS[pair[0]][1][::3], 1)
    return {
        "pair": list(pair),
        "solve_s": sum(r["solve_time"] for r in rows),
        "job_s": time.perf_counter() - t,
        "iterations": [r["iterations"] for r in rows],
    }


def table1_workload(rounds: int = 1) -> dict:
    """The Table I quick workload serially, on a 2-process pool and on 2-worker cimp
    Dask clusters (``cimp-dask``: with Dask's own bookkeeping,
    :func:`~cimp.sweep.cluster.default_bookkeeping`; ``cimp-dask-quiet``: as shipped, with
    :data:`~cimp.sweep.cluster.QUIET_SETTINGS`), ``rounds`` times in rotation (see the
    module docstring); each setting's figures are medians over the rounds."""
    from cimp.sweep.cluster import default_bookkeeping, local_cluster

    pairs = _table1_groups()
    hows = ("serial", "process-pool", "cimp-dask", "cimp-dask-quiet")
    runs: dict = {how: [] for how in hows}
    for _ in range(rounds):
        for how in hows:
            t = time.perf_counter()
            if how == "serial":
                jobs = [_table1_job(p) for p in pairs]
            elif how == "process-pool":
                with mp.get_context("spawn").Pool(2) as pool:
                    jobs = list(pool.imap(_table1_job, pairs, chunksize=1))
            else:
                kept = None if how.endswith("quiet") else default_bookkeeping()
                with local_cluster(2, dashboard=False, settings=kept) as client:
                    jobs = client.gather(client.map(_table1_job, pairs, pure=False))
            runs[how].append(
                {
                    "wall_s": time.perf_counter() - t,
                    "summed_job_s": sum(j["job_s"] for j in jobs),
                    "summed_solve_s": sum(j["solve_s"] for j in jobs),
                    "jobs": jobs,
                }
            )
            print(f"  {how:<15} wall {runs[how][-1]['wall_s']:.1f} s", flush=True)
    out = {}
    for how, rs in runs.items():
        out[how] = {
            key: statistics.median(r[key] for r in rs)
            for key in ("wall_s", "summed_job_s", "summed_solve_s")
        }
        out[how]["rounds"] = rs
    base = out["serial"]
    for how in hows[1:]:
        r = out[how]
        r["speedup"] = base["wall_s"] / r["wall_s"]
        r["job_inflation"] = r["summed_job_s"] / base["summed_job_s"]
        r["speedups_per_round"] = [
            s["wall_s"] / d["wall_s"] for s, d in zip(runs["serial"], r["rounds"])
        ]
        r["same_iterations"] = all(
            [j["iterations"] for j in d["jobs"]] == [j["iterations"] for j in s["jobs"]]
            for s, d in zip(runs["serial"], r["rounds"])
        )
    return out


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
    p.add_argument("--table1", action="store_true", help="also the Table I workload")
    p.add_argument("--table1-rounds", type=int, default=1, help="rounds of the workload")
    p.add_argument("--out", default=None)
    a = p.parse_args()
    if a.rounds < 1 or a.table1_rounds < 1:
        p.error("--rounds and --table1-rounds must be at least 1")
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
        "command": "python benchmarks/parallel_ceiling.py "
        f"--rounds {a.rounds}"
        + (f" --table1 --table1-rounds {a.table1_rounds}" if a.table1 else ""),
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
    if a.table1:
        cpu1 = cpu_counters()
        out["table1"] = table1_workload(a.table1_rounds)
        out["table1"]["cpu_share"] = cpu_share(cpu1)
        for how, r in out["table1"].items():
            if how == "cpu_share":
                continue
            extra = (
                f"  speed-up {r['speedup']:.2f}x  job time x{r['job_inflation']:.2f}"
                if "speedup" in r
                else ""
            )
            wall, jobs = r["wall_s"], r["summed_job_s"]
            print(f"table1 {how:<13} wall {wall:.1f} s  jobs {jobs:.1f} s{extra}")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()

"""CPU an idle two-worker cimp cluster spends on Dask's own bookkeeping.

Starts a local cluster (:func:`cimp.sweep.cluster.local_cluster`), lets it settle, and
measures, with psutil over ``--seconds``, the CPU time of the driver process (scheduler,
nannies, client) and of each worker process, as a percentage of one core. This is done
once with cimp's settings and once with Dask's defaults for the quieted keys
(:data:`cimp.sweep.cluster.QUIET_SETTINGS`: profiler, event-loop tick, system monitor,
memory check), then once for each quieted key alone. casadi releases Python's lock while
IPOPT runs, so this background work runs beside the solves; when every core solves, it
comes out of them.

Usage: ``python benchmarks/dask_idle.py [--seconds 30] [--out FILE]``
"""

from __future__ import annotations

import argparse
import json
import time


def idle_cpu(settings: dict, seconds: float) -> dict:
    """Percent of one core used by the driver and by each worker over ``seconds``."""
    import psutil

    from cimp.sweep.cluster import local_cluster

    with local_cluster(2, dashboard=False, settings=settings):
        me = psutil.Process()
        time.sleep(3.0)  # start-up done
        workers = [
            p
            for p in me.children(recursive=True)
            if "resource_tracker" not in " ".join(p.cmdline())
        ]
        procs = {"driver": me, **{f"worker{i}": p for i, p in enumerate(workers)}}
        before = {k: p.cpu_times() for k, p in procs.items()}
        time.sleep(seconds)
        out = {}
        for k, p in procs.items():
            a, b = before[k], p.cpu_times()
            out[k] = 100.0 * (b.user + b.system - a.user - a.system) / seconds
    out["total"] = sum(out.values())
    return out


def main() -> None:
    from cimp.bench.machine import machine_info
    from cimp.sweep.cluster import QUIET_SETTINGS, default_bookkeeping

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=30.0)
    p.add_argument("--out", default=None)
    a = p.parse_args()
    defaults = default_bookkeeping()
    runs = {"cimp (quieted)": {}, "Dask defaults": defaults}
    for key, value in QUIET_SETTINGS.items():
        runs[f"defaults but {key}"] = {**defaults, key: value}
    out = {
        "command": f"python benchmarks/dask_idle.py --seconds {a.seconds:g}",
        "machine": machine_info(),
        "unit": "percent of one core",
        "runs": {},
    }
    for name, settings in runs.items():
        out["runs"][name] = {"settings": settings, "cpu": idle_cpu(settings, a.seconds)}
        cpu = out["runs"][name]["cpu"]
        print(f"{name:<55} " + "  ".join(f"{k} {v:.2f}" for k, v in cpu.items()), flush=True)
    if a.out:
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1, default=str)
            f.write("\n")


if __name__ == "__main__":
    main()

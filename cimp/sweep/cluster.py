"""The Dask set-up every cimp sweep shares: the local cluster and the worker environment.

Dask's nanny starts each worker process with ``MALLOC_TRIM_THRESHOLD_=65536`` (its
``distributed.nanny.pre-spawn-environ`` default, meant to return memory of pandas-style
workloads to the system). glibc then trims its heap at almost every ``free``, and the many
small allocations of an IPOPT solve become system calls and page faults: the same HyL
solve runs 20-35 % slower in such a worker than in a plain process (measured:
``python benchmarks/worker_env.py``). cimp's local clusters start their workers without
that variable (:data:`DASK_SETTINGS`); :func:`warn_slow_workers` names the fix when a
given cluster's workers have it or run Dask's profiler (below); docs/sweeps.md shows the
worker configuration.

Dask's servers also wake up often for bookkeeping: a worker samples its threads' stacks
100 times a second for the dashboard's profile, every server (scheduler, nanny, worker)
ticks its event loop 50 times a second to detect blocking, the system monitor samples
twice a second and a nanny polls its worker's memory ten times a second. An idle
two-worker local cluster used 10-13 % of one core this way, about a third in each worker
and the rest in the driver (``python benchmarks/dask_idle.py``); casadi releases Python's
lock while IPOPT runs, so when both cores solve, that time and its interruptions come out
of the solves. cimp's clusters switch the profiler off and slow the others
(:data:`QUIET_SETTINGS`: idle about 2 % of a core);
on the quick Table I workload, jobs then took x1.12 of their serial time instead of x1.42
(``python benchmarks/parallel_ceiling.py --table1 --table1-rounds 3``).

A nanny also writes its worker environment into the ``os.environ`` of the process that
starts it (a local cluster's driver), where every later cluster of that process would
inherit it: :func:`local_cluster` restores the driver's environment after start-up.
"""

from __future__ import annotations

import os
from contextlib import contextmanager

#: the glibc variable Dask's nanny sets in every worker by default
TRIM_VARIABLE = "MALLOC_TRIM_THRESHOLD_"

#: Dask's periodic bookkeeping switched off or slowed in cimp's clusters (see the module
#: docstring): no statistical profiler (the dashboard's profile page stays empty),
#: event-loop ticks every second (blocked-loop warnings are coarser), the system monitor
#: every 5 s and the nanny's memory check every second (a worker over its memory limit is
#: stopped up to a second later)
QUIET_SETTINGS = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}

#: Dask configuration of cimp's clusters: workers are started without
#: ``MALLOC_TRIM_THRESHOLD_`` (see the module docstring), and the scheduler sends a
#: worker its next job of a batch (``client.map``) only when it is free
#: (``worker-saturation`` 1.0; Dask's 1.1 gives a single-threaded worker two jobs at once,
#: so a long job can wait behind another while a second worker idles at the end of a sweep
#: of few, uneven jobs such as Table I's); Dask's bookkeeping is quieted
#: (:data:`QUIET_SETTINGS`)
DASK_SETTINGS = {
    f"distributed.nanny.pre-spawn-environ.{TRIM_VARIABLE}": None,
    "distributed.scheduler.worker-saturation": 1.0,
    **QUIET_SETTINGS,
}


def default_bookkeeping() -> dict:
    """The keys of :data:`QUIET_SETTINGS` as this process's Dask configuration has them
    (Dask's defaults unless a configuration file sets them): passed as ``settings`` to
    :func:`local_cluster`, a cluster that keeps Dask's bookkeeping (for comparisons)."""
    import dask
    import distributed  # noqa: F401  (registers its configuration defaults)

    return {key: dask.config.get(key) for key in QUIET_SETTINGS}


@contextmanager
def kept_environment():
    """Restore this process's ``os.environ`` on exit (what a nanny started inside wrote
    into it included)."""
    saved = dict(os.environ)
    try:
        yield
    finally:
        for key in set(os.environ) - set(saved):
            del os.environ[key]
        os.environ.update(saved)


@contextmanager
def local_cluster(workers: int, *, dashboard: bool = True, settings: dict | None = None):
    """A :class:`distributed.LocalCluster` of ``workers`` single-threaded worker processes
    on the loopback interface, and a client of it: ``with local_cluster(2) as client``.

    ``settings`` adds Dask configuration (e.g. ``allowed-failures``) to
    :data:`DASK_SETTINGS` while the cluster starts and runs."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({**DASK_SETTINGS, **(settings or {})}), kept_environment():
        cluster = LocalCluster(
            n_workers=max(1, workers),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0" if dashboard else None,
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()


def _worker_settings() -> dict:
    """What a worker runs with, of what slows its solves (run on each worker)."""
    import dask

    return {
        "trim": os.environ.get(TRIM_VARIABLE),
        "profiler": bool(dask.config.get("distributed.worker.profile.enabled", True)),
    }


def warn_slow_workers(client, log=print) -> list[str]:
    """Log one warning if workers of ``client``'s cluster run with
    ``MALLOC_TRIM_THRESHOLD_`` set or with Dask's statistical profiler on; return the
    addresses of those workers."""
    try:
        found = client.run(_worker_settings)
    except Exception:  # a cluster that cannot run functions on its workers: nothing to say
        return []
    trim = sorted(a for a, v in found.items() if v["trim"] is not None)
    profiler = sorted(a for a, v in found.items() if v["profiler"])
    reasons = []
    if trim:
        reasons.append(
            f"{len(trim)} of {len(found)} run with {TRIM_VARIABLE} set (Dask's nanny "
            "default), which slows IPOPT solves by 20-35 %"
        )
    if profiler:
        reasons.append(
            f"{len(profiler)} of {len(found)} run Dask's statistical profiler (100 samples "
            "a second beside every solve)"
        )
    if reasons:
        log(
            f"warning: workers: {'; '.join(reasons)}; start them with the worker "
            "configuration of docs/sweeps.md ('Several machines')"
        )
    return sorted(set(trim) | set(profiler))

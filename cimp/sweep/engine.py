"""Run sweep jobs on Dask distributed (or serially), resumably, with progress.

:func:`run_sweep` skips the jobs whose folder ``jobs/<key>`` already holds a row, runs the
rest on a Dask cluster — a :class:`distributed.LocalCluster` of ``workers`` single-threaded
worker processes on this machine (loopback only), or the existing cluster at
``scheduler`` — and writes the results table (``results.csv`` for pandas or a spreadsheet,
``results.jsonl`` with every field) in job order, so a serial run, a cluster run and a
resumed run give the same table except for the timing and worker columns.

Fault isolation: a job whose solver fails returns a row (never an exception), so nothing
is retried for it; a job whose worker process dies is rescheduled by the scheduler on
another worker, at most ``allowed_failures`` times (Dask's
``distributed.scheduler.allowed-failures``), then recorded as ``worker_died``. Killing the
driver loses at most the jobs running at that moment: finished ones are on disk.
"""

from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

from cimp.sweep.jobs import Job, finished_rows, run_job

#: how many times a job whose worker died is rescheduled before it is recorded as failed
ALLOWED_FAILURES = 2


class Progress:
    """A one-line progress display: done / failed / running counts and an ETA.

    On a terminal the line is redrawn in place; otherwise a line is printed every
    ``every`` seconds and at the end.
    """

    def __init__(self, total: int, *, workers: int, stream=None, every: float = 10.0):
        self.total, self.workers = total, max(1, workers)
        self.stream = stream if stream is not None else sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.done = self.failed = self.skipped = 0
        self.t0 = time.perf_counter()
        self.every, self._last = every, 0.0
        self.durations: list[float] = []

    def line(self) -> str:
        """The current progress line."""
        finished = self.done + self.failed
        remaining = self.total - finished - self.skipped
        running = min(remaining, self.workers)
        width = 24
        frac = (finished + self.skipped) / self.total if self.total else 1.0
        bar = "#" * int(round(width * frac)) + "." * (width - int(round(width * frac)))
        eta = ""
        if self.durations and remaining:
            mean = sum(self.durations) / len(self.durations)
            eta = f", ETA {mean * remaining / self.workers:.0f} s"
        return (
            f"[{bar}] {finished + self.skipped}/{self.total}: {self.done} done, "
            f"{self.failed} failed, {running} running, {self.skipped} skipped{eta}"
        )

    def update(self, row: dict | None = None, *, skipped: int = 0, final: bool = False) -> None:
        """Count a finished row (or skipped jobs) and redraw."""
        self.skipped += skipped
        if row is not None:
            if row.get("ok"):
                self.done += 1
            else:
                self.failed += 1
            if row.get("job_time") is not None:
                self.durations.append(float(row["job_time"]))
        now = time.perf_counter()
        if self.tty:
            print("\r" + self.line(), end="\n" if final else "", file=self.stream, flush=True)
        elif final or now - self._last >= self.every:
            print(self.line(), file=self.stream, flush=True)
            self._last = now


def _died(job: Job, exc: BaseException) -> dict:
    return {
        "index": job.index,
        "key": job.key,
        "repeat": job.repeat,
        "point": list(job.point),
        "status": "worker_died",
        "ok": False,
        "error": f"{type(exc).__name__}: {exc}".splitlines()[0],
    }


def _lock(root: Path):
    """Hold ``root/.sweep.lock`` for this driver; refuse a second driver on the same folder."""
    import fcntl

    from cimp.core.errors import CimpError

    fh = (root / ".sweep.lock").open("w")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.close()
        raise CimpError(
            f"{root}: another sweep is running into this folder; wait for it or use another --out"
        ) from None
    return fh


def _remove_stale(root: Path) -> None:
    """Delete the temporary folders of jobs that a killed run left unfinished."""
    import shutil

    for tmp in (root / "jobs").glob(".*"):
        if tmp.is_dir():
            shutil.rmtree(tmp, ignore_errors=True)


def run_sweep(
    jobs: list[Job],
    root: str | Path,
    *,
    workers: int = 2,
    scheduler: str | None = None,
    client=None,
    progress: bool = True,
    stream=None,
    log=None,
) -> list[dict]:
    """Run ``jobs`` into ``root`` (see the module docstring); return their rows in job order.

    ``workers = 0`` runs the jobs serially in this process (no Dask needed); ``client`` is
    an existing :class:`distributed.Client` to submit to (then ``workers`` and
    ``scheduler`` are not used). One driver at a time per folder (a lock refuses a second).
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    lock = _lock(root)
    try:
        _remove_stale(root)
        return _sweep(jobs, root, workers, scheduler, client, progress, stream, log)
    finally:
        lock.close()


def _sweep(jobs, root, workers, scheduler, client, progress, stream, log) -> list[dict]:
    log = log or (lambda s: print(s, file=stream or sys.stderr, flush=True))
    (root / "sweep.json").write_text(
        json.dumps(
            {
                "jobs": [
                    {"index": j.index, "key": j.key, "point": list(j.point), "repeat": j.repeat}
                    for j in jobs
                ]
            },
            indent=1,
        )
    )
    done = finished_rows(root)
    todo = [j for j in jobs if j.key not in done]
    rows = {j.key: done[j.key] for j in jobs if j.key in done}
    bar = Progress(len(jobs), workers=workers or 1, stream=stream) if progress else None
    if bar:
        bar.update(skipped=len(jobs) - len(todo))
    if todo and workers == 0 and scheduler is None and client is None:
        for job in todo:
            rows[job.key] = run_job(job, root)
            if bar:
                bar.update(rows[job.key])
    elif todo:
        rows.update(_run_dask(todo, root, workers, scheduler, client, bar, log))
    if bar:
        bar.update(final=True)
    ordered = [rows[j.key] for j in jobs if j.key in rows]
    write_table(ordered, root)
    return ordered


def _run_dask(todo, root, workers, scheduler, given, bar, log) -> dict:
    from contextlib import ExitStack

    import dask
    from distributed import Client, as_completed

    from cimp.sweep.cluster import local_cluster, warn_slow_workers

    with (
        dask.config.set(
            {
                "distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                "distributed.worker.daemon": False,
            }
        ),
        ExitStack() as stack,
    ):
        if given is not None:
            client = given
        elif scheduler is None:
            client = stack.enter_context(local_cluster(workers))
        else:
            client = stack.enter_context(Client(scheduler))
            warn_slow_workers(client, log)
        link = getattr(client, "dashboard_link", None)
        if link:
            log(f"Dask dashboard: {link}")
        # one batch (client.map): Dask queues a batch at the scheduler and hands a worker
        # its next job when it is free, in this order; jobs submitted one by one would go
        # to the workers at once, two each
        batch = client.map(
            run_job,
            todo,
            [str(root)] * len(todo),
            key=[f"cimp-job-{job.key}" for job in todo],
            pure=False,
        )
        futures = dict(zip(batch, todo))
        rows = {}
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # the worker died more than ALLOWED_FAILURES times
                row = _died(job, exc)
            rows[job.key] = row
            if bar:
                bar.update(row)
        return rows


#: columns of results.csv, in order (task metrics follow as ``metrics.<name>``)
COLUMNS = [
    "index",
    "key",
    "repeat",
    "point",
    "status",
    "ok",
    "check",
    "iterations",
    "iterations_total",
    "cost",
    "flight",
    "final_surface",
    "final_foothold_x",
    "solve_time",
    "build_time",
    "wall_time",
    "job_time",
    "worker",
    "cimp_version",
    "casadi_version",
    "error",
]


def write_table(rows: list[dict], root: str | Path) -> Path:
    """Write ``results.csv`` and ``results.jsonl`` (rows in the given order); return the
    CSV path."""
    root = Path(root)
    metric_cols = sorted({k for r in rows for k in r if k.startswith("metrics.")})
    cols = COLUMNS + metric_cols
    path = root / "results.csv"
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(
                {
                    c: (";".join(map(str, r[c])) if isinstance(r.get(c), list) else r.get(c))
                    for c in cols
                }
            )
    tmp.replace(path)
    jl = root / "results.jsonl"
    jl.with_suffix(".jsonl.tmp").write_text(
        "".join(json.dumps(r, default=str, sort_keys=True) + "\n" for r in rows)
    )
    jl.with_suffix(".jsonl.tmp").replace(jl)
    return path


def summary_table(rows: list[dict], *, limit: int = 30) -> str:
    """A readable text table of the rows (the first ``limit``) and the counts by status."""
    head = ("#", "point", "status", "check", "iterations", "cost")
    body = []
    for r in rows[:limit]:
        cost = r.get("cost")
        body.append(
            (
                str(r["index"]),
                " ".join(r.get("point") or []) or "-",
                str(r.get("status")),
                "-" if r.get("check") is None else ("PASS" if r["check"] else "FAIL"),
                str(r.get("iterations_total", "-")),
                "-" if cost is None else f"{cost:.6g}",
            )
        )
    widths = [max(len(x[i]) for x in [head, *body]) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(x, widths)).rstrip() for x in [head, *body]]
    if len(rows) > limit:
        lines.append(f"... {len(rows) - limit} more rows in results.csv")
    counts: dict[str, int] = {}
    for r in rows:
        counts[str(r.get("status"))] = counts.get(str(r.get("status")), 0) + 1
    ok = sum(1 for r in rows if r.get("ok"))
    lines.append(
        f"{len(rows)} jobs: {ok} ok (solved and passing the check); "
        + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
    )
    return "\n".join(lines)

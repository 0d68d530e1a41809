"""Sweep jobs: one fully resolved config each, keyed by its hash, run into its own folder.

A :class:`Job` is a config (the file or preset with every override applied, validated)
and a repeat index. Its key is the sha256 of the canonical JSON of that config, the
repeat index and the cimp version, so a re-run of a sweep finds the jobs it already
finished whatever order or machine ran them. :func:`run_job` plans one job into a
temporary folder under the sweep's ``jobs/`` folder, writes its result row
(``row.json``) last and renames the folder to ``jobs/<key>``: a job folder exists only
complete. A solver failure, a failed check and even a config the plugins refuse are
recorded rows (``status``, ``error``), never exceptions, so the engine retries only what
died with a worker.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

#: the row of a job, ``jobs/<key>/row.json``
ROW = "row.json"
#: columns of a row that measure time or place (they differ between identical runs)
VOLATILE = ("solve_time", "build_time", "wall_time", "job_time", "worker", "started", "finished")


def cimp_version() -> str:
    """The installed cimp version (``0+unknown`` from a bare source tree)."""
    from importlib import metadata

    try:
        return metadata.version("cimp")
    except metadata.PackageNotFoundError:
        return "0+unknown"


@dataclass(frozen=True)
class Job:
    """One sweep job: ``config`` is the validated config as plain data, ``point`` the
    grid overrides that made it (``key=value`` strings), ``repeat`` its repeat index."""

    index: int
    config: dict
    point: tuple[str, ...] = ()
    repeat: int = 0
    key: str = field(default="", compare=False)

    @staticmethod
    def make(index: int, config: dict, point=(), repeat: int = 0) -> Job:
        """A job with its key computed."""
        blob = json.dumps(
            {"config": config, "repeat": repeat, "cimp": cimp_version()},
            sort_keys=True,
            separators=(",", ":"),
            default=str,
        )
        key = hashlib.sha256(blob.encode()).hexdigest()[:20]
        return Job(index, config, tuple(point), repeat, key)


def resolve_jobs(
    source, base_overrides: list[str], points: list[list[str]], *, repeats: int = 1
) -> list[Job]:
    """The jobs of a sweep: every grid point (after ``base_overrides``), ``repeats`` times,
    each validated up front (a bad key or value fails here, before anything runs; so do two
    points that resolve to the same config, which would share one job)."""
    from cimp.core.config import apply_overrides, load_raw, parse
    from cimp.core.errors import ConfigError

    raw = load_raw(source)
    jobs = []
    first: dict[str, list[str]] = {}  # job key of repeat 0 -> its point
    for point in points:
        data = apply_overrides(raw, list(base_overrides) + list(point))
        setup = parse(data, source=str(source))
        config = setup.config.model_dump(mode="json", exclude_none=True)
        for r in range(repeats):
            jobs.append(Job.make(len(jobs), config, point, r))
        key = Job.make(0, config, point, 0).key
        if key in first:  # one job folder and one row for two points: refused
            raise ConfigError(
                "--grid",
                f"the points {' '.join(first[key]) or '(none)'} and {' '.join(point)} give the "
                "same config; use --repeats to plan a point more than once",
            )
        first[key] = list(point)
    return jobs


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().name)
    except (ImportError, ValueError):
        return f"local-{os.getpid()}"


def _flat_metrics(metrics: dict) -> dict:
    return {
        f"metrics.{k}": v
        for k, v in metrics.items()
        if isinstance(v, (int, float, str, bool)) or v is None
    }


def run_job(job: Job, root: str | Path) -> dict:
    """Plan ``job`` into ``root/jobs/<key>`` (atomically) and return its row."""
    from cimp.core.config import parse
    from cimp.core.errors import CimpError
    from cimp.run import plan

    root = Path(root)
    jobs_dir = root / "jobs"
    jobs_dir.mkdir(parents=True, exist_ok=True)
    final = jobs_dir / job.key
    if (final / ROW).is_file():  # finished by an earlier run (or a retried worker)
        return json.loads((final / ROW).read_text())
    tmp = Path(tempfile.mkdtemp(prefix=f".{job.key}.", dir=jobs_dir))
    t0 = time.time()
    row = {
        "index": job.index,
        "key": job.key,
        "repeat": job.repeat,
        "point": list(job.point),
        "worker": _worker_name(),
        "started": t0,
        "cimp_version": cimp_version(),
    }
    try:
        import casadi

        row["casadi_version"] = casadi.__version__
        result = plan(
            parse(job.config, source=f"job {job.key}"), tmp / "result", log=None, plot=False
        )
        s = result.summary
        phases = s.get("phases", [])
        row.update(
            {
                "status": s.get("status"),
                "ok": bool(result.ok),
                "error": result.error,
                "iterations": [p["iterations"] for p in phases],
                "phases": [p["phase"] for p in phases],
                "iterations_total": s.get("iterations"),
                "solve_time": s.get("solve_time"),
                "build_time": s.get("build_time"),
                "wall_time": s.get("wall_time"),
                "cost": s.get("cost"),
                "check": (s.get("check") or {}).get("passed"),
                "check_failed": [
                    k
                    for k, q in (s.get("check") or {}).get("quantities", {}).items()
                    if not q["passed"]
                ],
                "flight": s.get("flight"),
                "final_surface": (s.get("final_foothold") or {}).get("surface"),
                "final_foothold_x": ((s.get("final_foothold") or {}).get("foothold") or [None])[0],
                **_flat_metrics(s.get("metrics", {})),
            }
        )
    except CimpError as exc:  # refused by a plugin: a recorded row, not a crash
        row.update({"status": "refused", "ok": False, "error": str(exc)})
    except Exception as exc:  # a bug: recorded with its traceback, never retried
        row.update(
            {
                "status": "internal_error",
                "ok": False,
                "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(),
            }
        )
    row["finished"] = time.time()
    row["job_time"] = row["finished"] - t0
    (tmp / "config.json").write_text(json.dumps(job.config, indent=1, sort_keys=True))
    (tmp / ROW).write_text(json.dumps(row, indent=1, default=str))
    try:
        os.replace(tmp, final)
    except OSError:  # another process finished the same job first: keep its result
        shutil.rmtree(tmp, ignore_errors=True)
        return json.loads((final / ROW).read_text())
    return row


def finished_rows(root: str | Path) -> dict[str, dict]:
    """Rows of the finished jobs under ``root/jobs`` by key (unfinished temporary folders
    are ignored)."""
    out = {}
    for path in sorted((Path(root) / "jobs").glob(f"*/{ROW}")):
        if path.parent.name.startswith("."):
            continue
        try:
            row = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        out[row["key"]] = row
    return out

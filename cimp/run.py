"""Run a config end to end: plan, check, summarize and write the files (``plan.json``,
``model.urdf``, ``summary.json``, ``plot.png``).

This is what ``cimp plan`` does, as a function for scripts and benchmarks. It sits above
``cimp.core`` (it uses the independent check and the plotting of :mod:`cimp.analysis`),
and nothing in ``cimp.core`` imports it.

Outputs are atomic (:class:`ResultFolder`): ``--out`` is checked and locked before the
solve, the files are written into a temporary folder beside it, and that folder replaces
``--out`` as a whole only once complete, so an interrupted run leaves the previous
complete result or nothing, never a mix. ``summary.json`` lists every other file of the
result with its sha256 (:func:`verify_files` checks them). ``plan.json`` holds no
timings, so two runs of one config write byte-identical plans.

Testing hook: with the environment variable ``CIMP_FAULT_AFTER=<name>`` the process
exits at once (``os._exit(9)``, as a kill would) right after the step ``<name>``: a file
of the result (``model.urdf``, ``plan.json``, ``phase0_centroidal.json``, ``plot.png``,
``summary.json``), ``lock`` (the lock taken, before the solve), ``aside`` (the previous
result renamed aside, where no atomic exchange exists) or ``swap`` (the new result in
place, the previous one not yet deleted). It exists for the kill tests only.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import json
import os
import secrets
import shutil
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from cimp.core.config import PlanConfig, setup
from cimp.core.errors import CimpError, ConfigError, SolveFailed
from cimp.core.pipeline import PlanSetup, RunResult

#: keys of a phase's solver statistics that are timings: kept in ``summary.json``, left
#: out of ``plan.json`` so that identical runs give identical plans
TIMING_KEYS = ("solve_time", "build_time", "nlp_build_time")

#: files a result folder may be recognised by (a folder holding none is not replaced);
#: ``library.json`` marks a motion library (:mod:`cimp.library`)
RESULT_MARKERS = ("summary.json", "plan.json", "library.json")


class OutputBusyError(ConfigError):
    """Another run holds the lock of the same ``--out`` folder."""


class DamagedResultError(CimpError):
    """A result folder's files do not match the sha256 list of its ``summary.json``."""


def write_model(robot, path: Path) -> Path:
    """Write the exact URDF used (limits overridden by the robot's config included)."""
    tree = ET.parse(robot.urdf_path())
    overrides = {
        "effort": robot.config.effort_limits or {},
        "velocity": robot.config.velocity_limits or {},
    }
    for joint in tree.getroot().iter("joint"):
        limit = joint.find("limit")
        for attr, table in overrides.items():
            if joint.get("name") in table and limit is not None:
                limit.set(attr, repr(float(table[joint.get("name")])))
    tree.write(path, encoding="unicode", xml_declaration=True)
    return path


def summarize(robot, task, plans, *, check=None, wall_time=None) -> dict:
    """Key figures of a pipeline run (the ``summary.json`` content): solver figures, the
    discovered contact sequence, the check, and the task's own ``metrics``."""
    from cimp.analysis.sequence import contact_sequence

    plan = plans[-1]
    seq = plan.contact_sequence or contact_sequence(plan, force_tol=0.01 * robot.weight)
    final = [i for i in seq if i.mode == "stance" and i.end == plan.N]
    phases = [s for p in plans for s in p.solver]
    out = {
        "robot": robot.name,
        "task": plan.task,
        "status": phases[-1]["status"] if phases else "unknown",
        "phases": phases,
        "iterations": sum(s["iterations"] for s in phases),
        "solve_time": sum(s["solve_time"] for s in phases),
        "build_time": sum(s["nlp_build_time"] + s["build_time"] for s in phases),
        "cost": plan.metrics.get("cost"),
        "cost_terms": plan.metrics.get("cost_terms", {}),
        "metrics": task.metrics(robot, plan),
        "flight": any(i.mode == "flight" for i in seq),
        "contact_sequence": [i.to_dict() for i in seq],
        "final_foothold": final[-1].to_dict() if final else None,
        "eps": plan.eps,
    }
    if "diagnosis" in plan.metrics:
        out["diagnosis"] = plan.metrics["diagnosis"]
    if check is not None:
        out["check"] = check.to_dict()
    if wall_time is not None:
        out["wall_time"] = wall_time
    return out


def plan_json(plan) -> str:
    """The ``plan.json`` text of ``plan``: its solver statistics without timings
    (:data:`TIMING_KEYS`), so that it depends on the inputs only."""
    d = plan.to_dict()
    d["solver"] = [{k: v for k, v in s.items() if k not in TIMING_KEYS} for s in d["solver"]]
    return json.dumps(d, indent=1)


def plan(
    config: PlanSetup | PlanConfig,
    out: str | Path | None = None,
    *,
    log=None,
    plot: bool = True,
    check: bool = True,
    data=None,
) -> RunResult:
    """Plan ``config`` (a :class:`~cimp.core.pipeline.PlanSetup` from
    :func:`cimp.core.config.load`, or a validated :class:`~cimp.core.config.PlanConfig`);
    write the files to ``out`` if given. Never loses a computed plan: on a failed phase
    the last iterate is written, with the diagnosis in the summary (``result``:
    ``solve_failed``). ``data`` is the pipeline's workspace
    (:meth:`~cimp.core.pipeline.Pipeline.create_data`) to reuse between calls.

    ``out`` is checked and locked before the solve (:class:`ResultFolder`; a bad path
    raises :class:`~cimp.core.errors.ConfigError`, a folder another run is writing
    :class:`OutputBusyError`) and replaced atomically once every file is written."""
    s = config if isinstance(config, PlanSetup) else setup(config)
    folder = ResultFolder(out) if out is not None else None
    try:
        return _plan(s, folder, log=log, plot=plot, check=check, data=data)
    finally:
        if folder is not None:
            folder.release()


def _plan(s: PlanSetup, folder, *, log, plot, check, data) -> RunResult:
    from cimp.analysis.sequence import contact_sequence

    robot, terrain, task = s.robot, s.terrain, s.task
    t0 = time.perf_counter()
    error = None
    try:
        result = s.pipeline.run(robot, task, terrain, data=data, log=log)
    except SolveFailed as exc:
        result, error = RunResult(exc.plans), str(exc)
    wall = time.perf_counter() - t0
    plans = result.plans
    final = plans[-1]
    final.terrain = terrain.geometry()
    final.contact_sequence = contact_sequence(final, force_tol=0.01 * robot.weight)
    job = None
    if folder is not None and plot:
        from cimp.analysis.plot_worker import plot_async

        # drawn by `cimp plan`'s plot worker while the check runs (else when waited for)
        job = plot_async(final, folder.tmp / "plot.png", task=task, robot=robot)
    try:
        return _finish(s, folder, result, error, wall, check=check, job=job)
    finally:
        if job is not None:
            job.cancel()  # nothing to do once waited for


def _finish(s: PlanSetup, folder, result, error, wall, *, check, job) -> RunResult:
    """Check the final plan, summarize the run and write its files (the plot from
    ``job``)."""
    from cimp.analysis.check import check_plan

    robot, task = s.robot, s.task
    plans = result.plans
    final = plans[-1]
    report = None
    if folder is not None:
        folder.add("model.urdf", lambda p: write_model(robot, p))
    if check:
        import tempfile

        if folder is not None:
            report = check_plan(final, folder.tmp / "model.urdf")
        else:
            with tempfile.TemporaryDirectory() as tmp:
                report = check_plan(final, write_model(robot, Path(tmp) / "model.urdf"))
    summary = summarize(robot, task, plans, check=report, wall_time=wall)
    final.metrics.update(summary["metrics"])
    ok = error is None and (report is None or report.passed)
    summary["ok"] = ok
    summary["result"] = "ok" if ok else ("solve_failed" if error else "check_failed")
    # notes speak of a plan: none for a failed solve's last iterate or a failed check
    summary["notes"] = task.notes(robot, final, summary["metrics"]) if ok else []
    if error:
        summary["error"] = error
    elif report is not None and not report.passed:
        summary["error"] = check_failure(report)
    files = {}
    if folder is not None:
        folder.add("plan.json", lambda p: p.write_text(plan_json(final)))
        for i, p in enumerate(plans[:-1]):
            name = f"phase{i}_{p.solver[0]['phase'] if p.solver else i}.json"
            folder.add(name, lambda path, p=p: path.write_text(plan_json(p)))
        if job is not None:
            folder.add("plot.png", lambda p: job.wait())
        summary["files"] = dict(folder.files)
        folder.add(
            "summary.json",
            lambda p: p.write_text(json.dumps(summary, indent=1, default=json_default)),
        )
        folder.commit()
        keys = {"model.urdf": "model", "plan.json": "plan", "summary.json": "summary"}
        keys["plot.png"] = "plot"
        files = {keys.get(n, n): folder.path / n for n in folder.files}
    result.summary, result.ok, result.error, result.files = summary, ok, summary.get("error"), files
    return result


def check_failure(report) -> str:
    """The summary's ``error`` of a plan that failed the independent check."""
    return "the plan failed the independent check: " + ", ".join(report.failed())


def json_default(o):
    """``json.dumps`` ``default`` for cimp's result files: numpy arrays and scalars, paths."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o))


# -- atomic result folders -----------------------------------------------------------------


def _fault(step: str) -> None:
    """The testing hook of the module docstring: exit at once after ``step``."""
    if os.environ.get("CIMP_FAULT_AFTER") == step:
        os._exit(9)


def sha256(path: Path) -> str:
    """Hex sha256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def check_out(out, *, replace: bool = True, library: bool = False) -> Path:
    """The absolute folder ``--out`` names, refused with a one-line
    :class:`~cimp.core.errors.ConfigError` before anything is solved when it is empty, a
    file, under a file or the file system root; with ``replace`` (a result folder, which a
    run replaces as a whole) also when it holds the current folder or is an existing folder
    that holds no cimp result, so cimp never replaces a folder it did not write; and,
    unless ``library`` (``cimp library build``), when it is a motion library (it holds
    ``library.json``), which a plan's result would replace."""
    raw = str(out)
    if not raw.strip():
        raise ConfigError("--out", "is empty; give the folder to write the result to", value=raw)
    path = Path(os.path.abspath(Path(raw).expanduser())).resolve()
    if path == path.parent:
        raise ConfigError("--out", "is the file system root; give a folder below it", value=raw)
    for anc in [path, *path.parents]:
        if anc.exists():
            if anc != path and not anc.is_dir():
                raise ConfigError("--out", f"lies under {anc}, which is a file", value=raw)
            break
    if path.exists() and not path.is_dir():
        raise ConfigError("--out", "is a file; give a folder", value=raw)
    if not replace:
        return path
    cwd = Path.cwd().resolve()
    if cwd == path or path in cwd.parents:
        raise ConfigError(
            "--out", "holds the current folder, which a result replaces as a whole", value=raw
        )
    if path.is_dir():
        try:
            entries = [e.name for e in path.iterdir()]
        except OSError as exc:
            raise ConfigError("--out", f"cannot be listed: {exc.strerror}", value=raw) from None
        if "library.json" in entries and not library:
            raise ConfigError(
                "--out",
                "is a motion library (it holds library.json), which a result would replace "
                "as a whole; give another folder",
                value=raw,
            )
        if entries and not any(m in entries for m in RESULT_MARKERS):
            raise ConfigError(
                "--out",
                f"is a folder with {len(entries)} entries but no cimp result (no summary.json "
                "or plan.json); a result replaces its folder as a whole, so give a new or empty "
                "folder, or one a previous run wrote",
                value=raw,
            )
    return path


class ResultFolder:
    """A result folder written atomically (see the module docstring).

    Construction checks the path (:func:`check_out`; ``library``: the folder of a motion
    library, which may replace a library), creates its parent, takes the lock
    ``.<name>.lock`` beside it (``fcntl.flock``, non-blocking: a second run into the same
    folder is refused with :class:`OutputBusyError`), removes what interrupted runs left
    (``.<name>.tmp-*``, ``.<name>.old-*``) and makes the temporary folder
    ``.<name>.tmp-<pid>-<random>``. :meth:`add` writes one file there and records its
    sha256 in :attr:`files`; :meth:`commit` puts the folder in place of ``path`` (an atomic
    exchange where the system has one, else the previous result is renamed aside first)
    and deletes the previous result; :meth:`release` drops the lock and, without a commit,
    the temporary folder.
    """

    def __init__(self, out, *, library: bool = False):
        import fcntl

        self.path = check_out(out, library=library)
        parent = self.path.parent
        name = self.path.name
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(
                "--out", f"cannot create {parent}: {exc.strerror}", value=str(out)
            ) from None
        self.lock_path = parent / f".{name}.lock"
        self._fd = None
        while self._fd is None:
            try:
                fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise ConfigError(
                    "--out", f"cannot write in {parent}: {exc.strerror}", value=str(out)
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
                os.close(fd)
                raise OutputBusyError(
                    "--out",
                    f"another cimp run (pid {holder}) is writing this folder (lock "
                    f"{self.lock_path}); wait for it to finish or choose another folder",
                    value=str(out),
                ) from None
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.lock_path))
            except FileNotFoundError:
                same = False
            if same:  # not a lock file a finishing run just removed
                self._fd = fd
            else:
                os.close(fd)
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, f"{os.getpid()}\n".encode(), 0)
        for entry in parent.iterdir():
            if entry.name.startswith((f".{name}.tmp-", f".{name}.old-")) and entry.is_dir():
                shutil.rmtree(entry, ignore_errors=True)
        self.tmp = parent / f".{name}.tmp-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            self.tmp.mkdir()
        except OSError as exc:
            self.release()
            raise ConfigError(
                "--out", f"cannot write in {parent}: {exc.strerror}", value=str(out)
            ) from None
        #: name -> sha256 of every file written so far
        self.files: dict[str, str] = {}
        self.committed = False
        _fault("lock")

    def add(self, name: str, write) -> Path:
        """Write the file ``name`` of the result with ``write(path)``, sync it to disk and
        record its sha256."""
        path = self.tmp / name
        write(path)
        _fsync(path)
        self.files[name] = sha256(path)
        _fault(name)
        return path

    def commit(self) -> None:
        """Put the complete temporary folder in place of :attr:`path`."""
        _fsync(self.tmp)
        old = None
        if self.path.exists():
            if _exchange(self.tmp, self.path):
                old = self.tmp
            else:
                old = (
                    self.path.parent / f".{self.path.name}.old-{os.getpid()}-{secrets.token_hex(4)}"
                )
                os.rename(self.path, old)
                _fault("aside")
                os.rename(self.tmp, self.path)
        else:
            os.rename(self.tmp, self.path)
        _fsync(self.path.parent)
        self.committed = True
        _fault("swap")
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def release(self) -> None:
        """Drop the lock; without a commit, delete the temporary folder."""
        if self._fd is None:
            return
        if not self.committed and getattr(self, "tmp", None) is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
        with contextlib.suppress(OSError):
            os.unlink(self.lock_path)
        os.close(self._fd)
        self._fd = None


def _exchange(a: Path, b: Path) -> bool:
    """Atomically exchange two paths (Linux ``renameat2(RENAME_EXCHANGE)``); False where
    the system or the file system has no such call."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def verify_files(path: str | Path) -> dict | None:
    """Check a result folder (or the folder of a ``plan.json``) against the sha256 list of
    its ``summary.json``; return that list, or None when there is no summary or it lists no
    files (results written before the list existed). A missing or changed file raises
    :class:`DamagedResultError`; files the list does not name (``sim.json``) are ignored."""
    path = Path(path)
    folder = path if path.is_dir() else path.parent
    summary = folder / "summary.json"
    if not summary.is_file():
        return None
    try:
        data = json.loads(summary.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as exc:
        raise DamagedResultError(
            f"{folder}: damaged result: summary.json is not valid JSON ({exc})"
        ) from None
    files = data.get("files") if isinstance(data, dict) else None
    if files is None:
        return None
    if not isinstance(files, dict):
        raise DamagedResultError(f"{folder}: damaged result: summary.json 'files' is not a mapping")
    for name, digest in files.items():
        if not isinstance(name, str) or Path(name).name != name or name in ("", ".", ".."):
            raise DamagedResultError(
                f"{folder}: damaged result: summary.json lists {name!r}, not a file of the folder"
            )
        f = folder / name
        if not f.is_file():
            raise DamagedResultError(
                f"{folder}: damaged result: {name} is missing (summary.json lists it)"
            )
        if sha256(f) != digest:
            raise DamagedResultError(
                f"{folder}: damaged result: {name} does not match its sha256 in summary.json "
                "(changed or truncated after the run)"
            )
    return files

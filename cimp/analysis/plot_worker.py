"""The plot worker of ``cimp plan``: a second Python process that imports matplotlib
while ``cimp plan`` reads its config, builds and solves, then draws the plan's
``plot.png`` (:func:`cimp.analysis.plotting.figure`) once the solve is done.

This module imports neither numpy nor matplotlib, so that ``cimp plan`` can start the
worker first thing; :mod:`cimp.analysis.plotting` re-exports its functions.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cimp.core.plan import Plan


def _import_matplotlib() -> None:
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib.figure import Figure  # noqa: F401


class PlotWorker:
    """A second Python process that draws one plan's ``plot.png`` for ``cimp plan``.

    Started before the config is read (:func:`prefetch`), it imports matplotlib on the
    other core while this process reads the config, transcribes and solves; :meth:`submit`
    then hands it the plan and it draws while this process checks the plan and writes the
    other files. A thread
    cannot do this: casadi releases Python's lock on every call, so an import running in
    a thread of the same process slows the transcription down several times over.

    The worker's stdin carries one line, a JSON list of further modules to import (sent
    by :meth:`preload` once the parent knows its robot, task and terrain, or empty by
    :meth:`submit`), then the request (plan, path, task, robot) as a pickle, both from
    this process only; the worker exits at the end of its input, so a parent that
    dies leaves no process behind. Anything that goes wrong in the worker (it could not
    start, it died, it raised) is reported by :meth:`PlotJob.wait`, which then draws the
    plot in this process instead: a plot is never lost to the worker.
    """

    def __init__(self, modules=()):
        import subprocess

        from cimp.core.processes import python_command

        self.proc = subprocess.Popen(
            python_command("cimp.analysis.plot_worker", "_worker_main", *modules),
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,  # the worker prints nothing; its errors: stderr
            stderr=subprocess.PIPE,
        )
        self.used = False
        self.preloaded = False
        #: the thread writing the request (:meth:`submit`), if any
        self.writer = None

    def preload(self, modules) -> None:
        """Have the worker import ``modules`` (names) before the plan arrives, so that
        unpickling the plan imports nothing on the critical path. Once per worker, before
        :meth:`submit`; a worker that cannot be reached is left to fail in
        :meth:`PlotJob.wait` (which then draws here)."""
        import json

        if self.preloaded or self.proc.stdin is None:
            return
        self.preloaded = True
        try:
            self.proc.stdin.write((json.dumps(list(modules)) + "\n").encode())
            self.proc.stdin.flush()
        except OSError:
            pass

    def submit(self, plan: Plan, path, *, task=None, robot=None) -> PlotJob:
        """Send the plan to the worker (once per worker); returns the job to wait for at
        once. The request is pickled here and written by a thread: a request larger than
        the pipe's buffer would otherwise hold this process until the worker reads it
        (after its imports), or for ever if the worker hangs before it does; a hung
        worker is killed by :meth:`PlotJob.wait`'s timeout, which ends the write."""
        import pickle
        import threading

        if self.used:  # drawn in this process
            return PlotJob(plan, path, task=task, robot=robot)
        job = PlotJob(plan, path, task=task, robot=robot, worker=self)
        self.used = True
        try:
            self.preload([])
            request = pickle.dumps((plan, str(path), task, robot))
        except Exception as exc:  # noqa: BLE001 - any object's __reduce__ may raise anything
            job.error = f"could not hand the plan to the plot worker: {exc}"
            self._close_input()
            if self.proc.poll() is None:
                self.proc.kill()
            return job
        stdin, self.proc.stdin = self.proc.stdin, None  # the writer's from here on
        if stdin is not None:
            self.writer = threading.Thread(
                target=_write_and_close, args=(stdin, request), daemon=True
            )
            self.writer.start()
        return job

    def _close_input(self) -> None:
        # the end of the worker's input; dropped from the Popen so communicate() skips it
        stdin, self.proc.stdin = self.proc.stdin, None
        if stdin is not None:
            try:
                stdin.close()
            except OSError:
                pass

    def abandon(self) -> None:
        """End the worker's input without waiting for it: it exits by itself once its
        imports are done (a config refused at once then costs no wait for matplotlib).
        The worker is kept in a module list and reaped by a later :func:`prefetch`."""
        self._close_input()
        if self.proc.stderr is not None:  # nobody reads it: a full pipe would hold the worker
            self.proc.stderr.close()
            self.proc.stderr = None
        if self.proc.poll() is None:
            _ORPHANS.append(self)
        else:
            self.close()

    def close(self) -> None:
        """Stop the worker if it is still running (it exits at the end of its input)."""
        self._close_input()
        try:
            self.proc.wait(timeout=10)
        except Exception:  # noqa: BLE001 - a stuck worker is killed
            self.proc.kill()
            self.proc.wait()
        for stream in (self.proc.stdout, self.proc.stderr):
            if stream is not None:
                stream.close()
        if self.writer is not None:  # its pipe is broken or written by now
            self.writer.join(timeout=10)


def _write_and_close(stream, data: bytes) -> None:
    """Write ``data`` to the worker's stdin and close it; a worker that died or was
    killed (a broken pipe) is reported by :meth:`PlotJob.wait`, not here."""
    try:
        stream.write(data)
    except OSError:
        pass
    finally:
        try:
            stream.close()
        except OSError:
            pass


class PlotJob:
    """One plot being drawn by a :class:`PlotWorker` (or, failing that, to be drawn here)."""

    def __init__(self, plan, path, *, task=None, robot=None, worker=None):
        self.plan, self.path, self.task, self.robot = plan, Path(path), task, robot
        self.worker = worker
        self.error: str | None = None if worker is not None else "no plot worker"
        #: whether the worker drew the plot (False: it was drawn in this process)
        self.by_worker = False

    def wait(self, timeout: float = 300.0) -> Path:
        """The plot's path once it is written: the worker's, else drawn in this process
        (with one line on stderr saying why the worker did not)."""
        import subprocess
        import sys

        w = self.worker
        if w is not None and w.used:
            try:
                _, err = w.proc.communicate(timeout=None if self.error else timeout)
            except subprocess.TimeoutExpired:
                w.proc.kill()
                _, err = w.proc.communicate()
                self.error = f"the plot worker took more than {timeout:g} s"
            else:
                if self.error is None and w.proc.returncode == 0 and self.path.is_file():
                    self.by_worker = True
                    return self.path
                lines = (err or b"").decode(errors="replace").strip().splitlines()
                self.error = (
                    self.error or f"the plot worker failed (exit {w.proc.returncode})"
                ) + (f": {lines[-1]}" if lines else "")
            print(f"cimp: {self.error}; drawing the plot here", file=sys.stderr)
        if w is not None:
            w.close()
        from cimp.analysis.plotting import plot_plan

        return plot_plan(self.plan, self.path, task=self.task, robot=self.robot)

    def cancel(self) -> None:
        """Stop the worker if it is still drawing (a run that failed before the plot)."""
        w = self.worker
        if w is not None and w.proc.poll() is None:
            w.proc.kill()
        if w is not None:
            w.close()


_WORKER: PlotWorker | None = None
#: workers left to exit by themselves (:meth:`PlotWorker.abandon`), reaped by prefetch
_ORPHANS: list[PlotWorker] = []


def _reap() -> None:
    for w in [w for w in _ORPHANS if w.proc.poll() is not None]:
        _ORPHANS.remove(w)
        w.close()


def prefetch(modules=()) -> PlotWorker | None:
    """Start the :class:`PlotWorker` that the next :func:`plot_async` of this process
    uses (abandoning one left unused); it imports ``modules`` (names) while it waits, and
    those of :func:`preload` (the plan's pickle needs them). ``cimp plan`` calls it before
    it reads its config, then preloads the modules of its robot, task and terrain.
    ``None`` (one line on stderr) if no process can start."""
    global _WORKER
    import sys

    _reap()
    if _WORKER is not None:
        _WORKER.abandon()
    try:
        _WORKER = PlotWorker(modules)
    except OSError as exc:  # no process could start: the plot is drawn after the solve
        _WORKER = None
        print(f"cimp: cannot start the plot worker ({exc}); drawing the plot here", file=sys.stderr)
    return _WORKER


def preload(modules) -> None:
    """Send ``modules`` to the worker :func:`prefetch` started, if any
    (:meth:`PlotWorker.preload`)."""
    if _WORKER is not None:
        _WORKER.preload(modules)


def plot_async(plan: Plan, path, *, task=None, robot=None) -> PlotJob:
    """Start drawing ``plan`` into ``path``: on the worker :func:`prefetch` started, if any
    (it takes the plan now, so later changes to ``plan`` are not drawn), else in this
    process when the job is waited for. ``PlotJob.wait()`` returns the path."""
    global _WORKER
    worker, _WORKER = _WORKER, None
    if worker is None:
        return PlotJob(plan, path, task=task, robot=robot)
    return worker.submit(plan, path, task=task, robot=robot)


def discard_worker() -> None:
    """Let a worker :func:`prefetch` started that no plot used exit by itself
    (:meth:`PlotWorker.abandon`: its input ends, nothing waits for it)."""
    global _WORKER
    if _WORKER is not None:
        _WORKER.abandon()
        _WORKER = None


def _worker_main() -> int:
    """The :class:`PlotWorker` process: import matplotlib, then the modules named on
    stdin's first line, then draw the one plan that follows it (a pickle from the parent
    ``cimp`` process); exit quietly at the end of an input without a plan."""
    import importlib
    import json
    import pickle
    import sys

    from cimp.analysis.plotting import DPI, _warm_up, figure

    _import_matplotlib()
    for name in ["cimp.core.plan", *sys.argv[1:]]:
        importlib.import_module(name)
    _warm_up()
    line = sys.stdin.buffer.readline()
    if not line:
        return 0
    for name in json.loads(line):
        importlib.import_module(name)
    try:
        plan, path, task, robot = pickle.load(sys.stdin.buffer)
    except EOFError:
        return 0
    fig = figure(plan, task=task, robot=robot)
    # into the parent's result folder only: if it is gone (the parent died and a later run
    # cleaned up), opening the file fails rather than creating the folder again
    fig.savefig(path, dpi=DPI)
    # the PNG is closed: exit without the interpreter's teardown, which the parent would
    # wait for (a few tenths of a second with matplotlib, casadi and pinocchio loaded)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    raise SystemExit(_worker_main())

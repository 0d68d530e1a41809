"""Figure of a plan: the task's own panel, contact heights over the terrain and normal forces."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from cimp.analysis.sequence import contact_sequence
from cimp.core.geometry import terrain_distance, terrain_height
from cimp.core.plan import Plan


def _import_matplotlib() -> None:
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib.figure import Figure  # noqa: F401


class PlotWorker:
    """A second Python process that draws one plan's ``plot.png`` for ``cimp plan``.

    Started before the build (:func:`prefetch`), it imports matplotlib on the other core
    while this process transcribes and solves; :meth:`submit` then hands it the plan and
    it draws while this process checks the plan and writes the other files. A thread
    cannot do this: casadi releases Python's lock on every call, so an import running in
    a thread of the same process slows the transcription down several times over.

    The request (plan, task, robot, path) travels as a pickle over the worker's stdin,
    from this process only; the worker exits at the end of its input, so a parent that
    dies leaves no process behind. Anything that goes wrong in the worker (it could not
    start, it died, it raised) is reported by :meth:`PlotJob.wait`, which then draws the
    plot in this process instead: a plot is never lost to the worker.
    """

    def __init__(self, modules=()):
        import subprocess

        from cimp.core.processes import python_command

        self.proc = subprocess.Popen(
            python_command("cimp.analysis.plotting", "_worker_main", *modules),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        self.used = False

    def submit(self, plan: Plan, path, *, task=None, robot=None) -> PlotJob:
        """Send the plan to the worker (once per worker); returns the job to wait for."""
        import pickle

        if self.used:  # drawn in this process
            return PlotJob(plan, path, task=task, robot=robot)
        job = PlotJob(plan, path, task=task, robot=robot, worker=self)
        self.used = True
        try:
            pickle.dump((plan, str(path), task, robot), self.proc.stdin)
            self._close_input()
        except (OSError, pickle.PicklingError, TypeError, AttributeError) as exc:
            job.error = f"could not hand the plan to the plot worker: {exc}"
            self._close_input()
            if self.proc.poll() is None:
                self.proc.kill()
        return job

    def _close_input(self) -> None:
        # the end of the worker's input; dropped from the Popen so communicate() skips it
        stdin, self.proc.stdin = self.proc.stdin, None
        if stdin is not None:
            try:
                stdin.close()
            except OSError:
                pass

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
        return plot_plan(self.plan, self.path, task=self.task, robot=self.robot)

    def cancel(self) -> None:
        """Stop the worker if it is still drawing (a run that failed before the plot)."""
        w = self.worker
        if w is not None and w.proc.poll() is None:
            w.proc.kill()
        if w is not None:
            w.close()


_WORKER: PlotWorker | None = None


def prefetch(modules=()) -> PlotWorker | None:
    """Start the :class:`PlotWorker` that the next :func:`plot_async` of this process
    uses (closing one left unused). ``cimp plan`` calls it before the build, with the
    modules of its robot, task and terrain, which the worker imports while it waits (the
    plan's pickle needs them). ``None`` (one line on stderr) if no process can start."""
    global _WORKER
    import sys

    if _WORKER is not None:
        _WORKER.close()
    try:
        _WORKER = PlotWorker(modules)
    except OSError as exc:  # no process could start: the plot is drawn after the solve
        _WORKER = None
        print(f"cimp: cannot start the plot worker ({exc}); drawing the plot here", file=sys.stderr)
    return _WORKER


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
    """Stop a worker :func:`prefetch` started that no plot used."""
    global _WORKER
    if _WORKER is not None:
        _WORKER.close()
        _WORKER = None


def plot_plan(plan: Plan, path, *, task=None, robot=None) -> Path:
    """Save a PNG of a plan over time and return its path.

    Panels: the task's own panel when it draws one (:meth:`~cimp.core.task.Task.plot`
    with ``robot``, e.g. the jump's trunk height and goal); the height of every contact
    frame with the terrain height under it (:func:`~cimp.core.geometry.terrain_height`);
    the normal contact force in N (projection on the nearest terrain face's normal).
    Stance intervals (``plan.contact_sequence``, or
    :func:`~cimp.analysis.sequence.contact_sequence` when empty) are shaded, each knot
    widened by h/2 on both sides; a robot with several contact frames gets a footfall
    (gait) diagram instead, one bar per frame over its stance intervals.
    """
    path = Path(path)
    fig = figure(plan, task=task, robot=robot)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def figure(plan: Plan, *, task=None, robot=None):
    """The matplotlib ``Figure`` (on an Agg canvas) that :func:`plot_plan` saves."""
    # a bare Figure on the Agg canvas with fixed margins: pyplot's import and the
    # constrained layout cost about 0.2 s of the plot's 1.1 s, and `cimp plan` waits for it
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = np.asarray(plan.t, float)
    footfall = len(plan.contacts) > 1
    rows, ratios = (4, [3, 3, 3, 1.2]) if footfall else (3, [1, 1, 1])
    fig = Figure(figsize=(7.0, 7.5 + footfall * 1.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, gridspec_kw={"height_ratios": ratios})
    fig.subplots_adjust(left=0.12, right=0.97, top=0.955, bottom=0.065, hspace=0.1)
    ax_task, ax_foot, ax_force = axes[:3]
    ax_gait = axes[3] if footfall else None
    axes = [ax_task, ax_foot, ax_force]
    if task is None or robot is None or not task.plot(ax_task, robot, plan):
        fig.delaxes(ax_task)
        axes = [ax_foot, ax_force]
    for i, (frame, track) in enumerate(plan.contacts.items()):
        pos, force = np.asarray(track.position, float), np.asarray(track.force, float)
        ax_foot.plot(t, pos[:, 2], color=f"C{i + 1}", lw=2, label=frame)
        ground = [terrain_height(plan.terrain, p[0], p[1]) for p in pos]
        ax_foot.plot(
            t,
            ground,
            color="0.35",
            lw=1.2,
            drawstyle="steps-mid",
            label=(("terrain" if i == 0 else None) if footfall else f"terrain under {frame}"),
        )
        ax_foot.fill_between(
            t, ground, min(np.min(ground), np.min(pos[:, 2])) - 0.01, step="mid", color="0.85"
        )
        normal = [f @ terrain_distance(plan.terrain, p)[2] for p, f in zip(pos, force)]
        ax_force.plot(t, normal, color=f"C{i + 1}", lw=2, marker=".", label=frame)
    intervals = plan.contact_sequence or contact_sequence(plan)
    half = 0.5 * plan.h
    if ax_gait is not None:
        _footfall(ax_gait, plan, intervals, half)
    for k, interval in enumerate(iv for iv in intervals if iv.mode == "stance" and not footfall):
        for ax in axes:
            ax.axvspan(
                max(interval.t_start - half, t[0]),
                min(interval.t_end + half, t[-1]),
                color="C2",
                alpha=0.15,
                lw=0,
                label="stance" if k == 0 and ax is ax_force else None,
            )
    ax_foot.set_ylabel("contact height [m]")
    ax_force.set_ylabel("normal force [N]")
    (ax_gait or ax_force).set_xlabel("time [s]")
    axes[0].set_title(f"{plan.robot}: {plan.dynamics} dynamics, N = {plan.N}, h = {plan.h:g} s")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    ax_force.set_xlim(t[0], t[-1])
    if ax_gait is not None:
        ax_gait.grid(alpha=0.3, axis="x")
    return fig


#: the resolution of ``plot.png``
DPI = 120


def _footfall(ax, plan: Plan, intervals, half: float) -> None:
    """Footfall (gait) diagram: one row per contact frame, a bar over each stance interval
    (each knot widened by ``half`` on both sides), labelled with its surface."""
    t = np.asarray(plan.t, float)
    frames = list(plan.contacts)
    for row, frame in enumerate(frames):
        spans = [
            (max(iv.t_start - half, t[0]), min(iv.t_end + half, t[-1]))
            for iv in intervals
            if iv.frame == frame and iv.mode == "stance"
        ]
        ax.broken_barh(
            [(a, b - a) for a, b in spans], (row - 0.4, 0.8), color=f"C{row + 1}", alpha=0.8
        )
    ax.set_yticks(range(len(frames)), [f.removesuffix("_foot") for f in frames])
    ax.set_ylim(len(frames) - 0.5, -0.5)
    ax.set_ylabel("stance")


def _warm_up() -> None:
    """Draw a throw-away figure with the artists :func:`plot_plan` uses: the first
    figure of a process loads the fonts and fills matplotlib's caches (about as long as
    the plot itself), which the worker does while its parent still solves."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2.0, 2.0))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1, sharex=True)
    t = np.linspace(0.0, 1.0, 5)
    axes[0].plot(t, t, lw=2, marker=".", label="a")
    axes[0].fill_between(t, t, 0.0, step="mid", color="0.85")
    axes[0].axvspan(0.2, 0.4, alpha=0.15, lw=0, label="b")
    axes[1].broken_barh([(0.1, 0.3)], (-0.4, 0.8))
    axes[1].set_yticks([0], ["c"])
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title("warm-up")
    axes[1].set_xlabel("time [s]")
    fig.savefig(io.BytesIO(), format="png", dpi=30)


def _worker_main() -> int:
    """The :class:`PlotWorker` process: import matplotlib, then draw the one plan that
    arrives on stdin (a pickle from the parent ``cimp`` process); exit quietly at the end
    of an empty input."""
    import importlib
    import pickle
    import sys

    _import_matplotlib()
    for name in ["cimp.core.plan", *sys.argv[1:]]:
        importlib.import_module(name)
    _warm_up()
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

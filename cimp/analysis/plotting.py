"""Figure of a plan: the task's own panel, contact heights over the terrain and normal forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cimp.analysis.plot_worker import (  # noqa: F401 - the plot worker, re-exported here
    PlotJob,
    PlotWorker,
    discard_worker,
    plot_async,
    prefetch,
    preload,
)
from cimp.analysis.sequence import contact_sequence
from cimp.core.geometry import terrain_distance, terrain_height
from cimp.core.plan import Plan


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

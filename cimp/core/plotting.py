"""Figure of a plan: trunk height, foot height over the terrain and normal force."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cimp.core.check import terrain_distance, terrain_height
from cimp.core.plan import Plan
from cimp.core.sequence import contact_sequence


def trunk_heights(plan: Plan, model_path=None, *, trunk_frame: str | None = None) -> np.ndarray:
    """Height in m (world z) of the trunk frame at every knot, (N+1,).

    With a model (URDF path or ``pinocchio.Model``) the height comes from pinocchio's
    forward kinematics of ``trunk_frame`` (default: the first body attached to the first
    joint); without one, ``q[:, 0]`` (HyL's slider coordinate is the trunk height).
    """
    if model_path is None:
        return np.asarray(plan.q, float)[:, 0].copy()
    import pinocchio as pin

    model = model_path if isinstance(model_path, pin.Model) else pin.buildModelFromUrdf(str(model_path))
    data = model.createData()
    if trunk_frame is None:
        fid = next(i for i, f in enumerate(model.frames) if f.parentJoint == 1 and f.type == pin.FrameType.BODY)
    else:
        fid = model.getFrameId(trunk_frame)
    heights = []
    for q in np.asarray(plan.q, float):
        pin.framesForwardKinematics(model, data, q)
        heights.append(data.oMf[fid].translation[2])
    return np.array(heights)


def plot_plan(plan: Plan, path, *, goal: float | None = None, model_path=None,
              trunk_frame: str | None = None) -> Path:
    """Save a three-panel PNG of a plan over time and return its path.

    Panels: trunk height (:func:`trunk_heights`, with ``goal`` in m as a dashed line);
    height of every contact frame with the terrain height under it
    (:func:`~cimp.core.check.terrain_height`); normal contact force in N (projection on the
    nearest terrain face's normal). Stance intervals (``plan.contact_sequence``, or
    :func:`~cimp.core.sequence.contact_sequence` when empty) are shaded, each knot
    widened by h/2 on both sides.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(plan.t, float)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7.0, 7.5), constrained_layout=True)
    ax_trunk, ax_foot, ax_force = axes
    ax_trunk.plot(t, trunk_heights(plan, model_path, trunk_frame=trunk_frame), color="C0", lw=2, label="trunk")
    if goal is not None:
        ax_trunk.axhline(goal, color="k", ls="--", lw=1.2, label=f"goal {goal:.3f} m")
    for i, (frame, track) in enumerate(plan.contacts.items()):
        pos, force = np.asarray(track.position, float), np.asarray(track.force, float)
        ax_foot.plot(t, pos[:, 2], color=f"C{i + 1}", lw=2, label=frame)
        ground = [terrain_height(plan.terrain, p[0], p[1]) for p in pos]
        ax_foot.plot(t, ground, color="0.35", lw=1.2, drawstyle="steps-mid", label=f"terrain under {frame}")
        ax_foot.fill_between(t, ground, min(np.min(ground), np.min(pos[:, 2])) - 0.01, step="mid", color="0.85")
        normal = [f @ terrain_distance(plan.terrain, p)[2] for p, f in zip(pos, force)]
        ax_force.plot(t, normal, color=f"C{i + 1}", lw=2, marker=".", label=frame)
    intervals = plan.contact_sequence or contact_sequence(plan)
    half = 0.5 * plan.h
    for k, interval in enumerate(iv for iv in intervals if iv.mode == "stance"):
        for ax in axes:
            ax.axvspan(max(interval.t_start - half, t[0]), min(interval.t_end + half, t[-1]), color="C2",
                       alpha=0.15, lw=0, label="stance" if k == 0 and ax is ax_force else None)
    ax_trunk.set_ylabel("trunk height [m]")
    ax_foot.set_ylabel("contact height [m]")
    ax_force.set_ylabel("normal force [N]")
    ax_force.set_xlabel("time [s]")
    ax_trunk.set_title(f"{plan.robot}: {plan.dynamics} dynamics, N = {plan.N}, h = {plan.h:g} s")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    ax_force.set_xlim(t[0], t[-1])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

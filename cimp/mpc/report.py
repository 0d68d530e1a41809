"""Files of a closed-loop run (``cimp mpc``): the executed trajectories, every replan,
``mpc.png`` (planned vs executed, replans overlaid), ``mpc.gif`` and ``summary.json``."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from cimp.core.files import write_text_atomic
from cimp.run import json_default


def write_json(data, path: Path) -> Path:
    """``data`` as indented JSON at ``path``."""
    write_text_atomic(path, json.dumps(data, indent=1, default=json_default))
    return path


def write_trajectory(res, path: Path) -> Path:
    """The executed trajectory (every MuJoCo step) as ``.npz``: ``t``, ``q``, ``v``,
    ``tau``, ``q_ref``, ``v_ref`` and per contact frame ``force_<frame>``,
    ``position_<frame>`` (world frame)."""
    arrays = {k: getattr(res, k) for k in ("t", "q", "v", "tau", "q_ref", "v_ref")}
    for f, c in res.contacts.items():
        arrays[f"force_{f}"] = c["force"]
        arrays[f"position_{f}"] = c["position"]
    np.savez_compressed(path, **arrays)
    return path


def replans_json(result) -> dict:
    """The ``replans.json`` content: the loop options, the statistics and every replan."""
    return {
        "summary": result.summary(),
        "build_time": result.build_time,
        "replans": [asdict(r) for r in result.replans],
    }


def _trunk(model, plan, qs):
    from cimp.sim.report import _trunk_heights

    return _trunk_heights(model, plan, np.asarray(qs))


def plot(nominal, model, result, open_loop, path: Path, *, title: str = "") -> Path:
    """``mpc.png``: trunk height and the actuated joints, planned (nominal and every
    applied replan from its start) vs executed (closed and open loop); replans as spans
    from their start to their application."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = result.sim
    names = list(nominal.joint_names)
    act = [names.index(j) for j in nominal.actuated_joints]
    fig, axes = plt.subplots(1 + len(act), 1, figsize=(9, 3 + 2.2 * len(act)), sharex=True)
    ax = axes[0]
    ax.plot(nominal.t, _trunk(model, nominal, nominal.q), "C0o-", ms=2, lw=1, label="nominal plan")
    for i, (t0, p) in enumerate(result.applied[1:]):
        ax.plot(
            t0 + p.t,
            _trunk(model, p, p.q),
            "-",
            color="C2",
            lw=0.6,
            alpha=0.6,
            label="replans (from their start)" if i == 0 else None,
        )
    ax.plot(res.t, _trunk(model, nominal, res.q), "C3-", lw=1.8, label="closed loop (executed)")
    if open_loop is not None:
        ax.plot(
            open_loop.t,
            _trunk(model, nominal, open_loop.q),
            "k--",
            lw=1.2,
            label="open loop (executed)",
        )
    ax.set_ylabel("trunk height (m)")
    ax.set_title(title, fontsize=9)
    for j, a in zip(act, axes[1:]):
        a.plot(nominal.t, nominal.q[:, j], "C0o-", ms=2, lw=1, label="nominal plan")
        for t0, p in result.applied[1:]:
            a.plot(t0 + p.t, p.q[:, j], "-", color="C2", lw=0.6, alpha=0.6)
        a.plot(res.t, res.q[:, j], "C3-", lw=1.5, label="closed loop")
        if open_loop is not None:
            a.plot(open_loop.t, open_loop.q[:, j], "k--", lw=1, label="open loop")
        a.set_ylabel(f"{names[j]} (rad)")
    for a in axes:
        for i, r in enumerate(result.replans):
            a.axvspan(
                r.t_start,
                r.t_apply,
                color="C1" if r.applied else "C7",
                alpha=0.15,
                lw=0,
                label=("replan: start to application" if i == 0 and a is axes[0] else None),
            )
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animate(nominal, model, result, open_loop, path: Path, terrain: dict, fps: int = 25) -> Path:
    """``mpc.gif``: stick figures of the open-loop (left) and closed-loop (right) runs on
    the true terrain (solid) with the mapped boxes outlined."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Rectangle

    from cimp.sim.report import _fk_points

    frames = list(nominal.contacts)
    runs = [("open loop", open_loop), ("closed loop", result.sim)]
    runs = [(n, r) for n, r in runs if r is not None]
    t_end = max(r.t[-1] for _, r in runs)
    times = np.arange(0.0, t_end + 1e-9, 1.0 / fps)
    pts = []
    for _, r in runs:
        idx = np.clip(np.searchsorted(r.t, times), 0, len(r.t) - 1)
        pts.append(_fk_points(model, r.q[idx], frames))
    allpts = np.concatenate([p.reshape(-1, 2) for p in pts])
    lo, hi = allpts.min(0), allpts.max(0)
    pad = 0.15
    fig, axes = plt.subplots(1, len(runs), figsize=(3.6 * len(runs), 4.5), squeeze=False)
    lines, texts = [], []
    g = terrain.get("ground_height", 0.0)
    for ax, (title, _) in zip(axes[0], runs):
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(min(lo[1], g) - 0.05, hi[1] + pad)
        ax.set_aspect("equal")
        ax.axhline(g, color="0.4", lw=2)
        for b in terrain.get("boxes", []):
            ax.add_patch(
                Rectangle(
                    (b["min"][0], b["min"][2]),
                    b["max"][0] - b["min"][0],
                    b["max"][2] - b["min"][2],
                    color="0.7",
                )
            )
        for b in nominal.terrain.get("boxes", []):
            ax.add_patch(
                Rectangle(
                    (b["min"][0], b["min"][2]),
                    b["max"][0] - b["min"][0],
                    b["max"][2] - b["min"][2],
                    fill=False,
                    ls="--",
                    ec="k",
                    lw=0.8,
                )
            )
        ax.set_title(title)
        (ln,) = ax.plot([], [], "o-", color="k" if title == "open loop" else "C3", lw=3, ms=5)
        lines.append(ln)
        texts.append(ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=8))
    n_chain = model.njoints - 1

    def draw(i):
        for ln, tx, p in zip(lines, texts, pts):
            chain = np.concatenate([p[i][:n_chain], p[i][n_chain : n_chain + 1]])
            ln.set_data(chain[:, 0], chain[:, 1])
            tx.set_text(f"t = {times[i]:.2f} s")
        return lines + texts

    anim = FuncAnimation(fig, draw, frames=len(times), blit=True)
    anim.save(str(path), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path

"""Files of a simulation: ``sim.json`` (metrics), ``sim.png`` (plan vs simulation) and
``sim.gif`` (stick figures of the plan and the simulation side by side)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cimp.run import json_default


def write_json(res, path: Path) -> Path:
    """Write the simulation metrics ``sim.json`` to ``path``; return the path."""
    path.write_text(json.dumps(res.metrics, indent=1, default=json_default))
    return path


def _trunk_frame(plan):
    from cimp.sim.simulate import _robot_meta

    meta = _robot_meta(plan)
    return meta.trunk_frame if meta is not None else None


def _fk_points(model, qs, frames):
    """World x-z of every joint origin (chain order) and of ``frames``, per configuration."""
    import pinocchio as pin

    data = model.createData()
    fids = [model.getFrameId(f) for f in frames]
    out = []
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        pts = [data.oMi[j].translation for j in range(1, model.njoints)]
        pts += [data.oMf[f].translation for f in fids]
        out.append(np.array(pts)[:, [0, 2]])
    return np.array(out)


def _trunk_heights(model, plan, qs):
    import pinocchio as pin

    frame = _trunk_frame(plan)
    if frame is None or not model.existFrame(frame):
        return np.asarray(qs)[:, 0]
    data, fid = model.createData(), model.getFrameId(frame)
    z = []
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        z.append(data.oMf[fid].translation[2])
    return np.array(z)


def plot(plan, model, res, path: Path) -> Path:
    """Planned vs simulated trunk height, foot x and z, contact normal force."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cimp.core.interpolate import resample

    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    m = res.metrics
    z_sim = _trunk_heights(model, plan, res.q)
    z_knots = _trunk_heights(model, plan, plan.q)
    ax = axes[0]
    if plan.root_joint is None:  # the interpolations need nq == nv
        cont = resample(plan, 1e-3, res.options.reference, t_end=res.t[-1])
        z_ref = _trunk_heights(model, plan, cont["q"])
        ax.plot(cont["t"], z_ref, "C0-", lw=1, label=f"plan ({res.options.reference})")
    ax.plot(plan.t, z_knots, "C0o", ms=3, label="plan knots")
    ax.plot(res.t, z_sim, "C3-", lw=1.5, label="simulation")
    ax.axhline(
        m["final_trunk_height"]["threshold"], color="k", ls=":", lw=0.8, label="standing threshold"
    )
    ax.set_ylabel("trunk height (m)")
    ax.set_title(
        f"apex: plan {m['apex']['planned']:.3f} m, simulation {m['apex']['simulated']:.3f} m; "
        f"{'standing' if m['standing'] else 'NOT standing'} at the end"
    )
    ax.legend(fontsize=7, loc="best")
    for f, c in plan.contacts.items():
        for i, (axis, label) in enumerate(((0, "x"), (2, "z"))):
            ax = axes[1 + i]
            ax.plot(plan.t, c.position[:, axis], "C0o-", ms=3, lw=1, label=f"{f} plan")
            ax.plot(
                res.t, res.contacts[f]["position"][:, axis], "C3-", lw=1.5, label=f"{f} simulation"
            )
            ax.set_ylabel(f"foot {label} (m)")
            ax.legend(fontsize=7, loc="best")
        ax = axes[3]
        ax.step(
            plan.t,
            c.force[:, 2],
            "C0-",
            where="pre",
            lw=1,
            label=f"{f} plan (acts on (t[k-1], t[k]])",
        )
        ax.plot(res.t, res.contacts[f]["force"][:, 2], "C3-", lw=1, label=f"{f} simulation")
        ax.set_ylabel("normal force (N)")
        ax.legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animate(plan, model, res, path: Path, fps: int = 25) -> Path:
    """Stick figures in the x-z plane: the plan (left) and the simulation (right)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Rectangle

    from cimp.core.interpolate import resample

    frames = list(plan.contacts)
    times = np.arange(res.t[0], res.t[-1] + 1e-9, 1.0 / fps)
    cont = resample(plan, 1e-3, res.options.reference, t_end=res.t[-1])
    idx_plan = np.clip(np.searchsorted(cont["t"], times), 0, len(cont["t"]) - 1)
    idx_sim = np.clip(np.searchsorted(res.t, times), 0, len(res.t) - 1)
    P = _fk_points(model, cont["q"][idx_plan], frames)
    S = _fk_points(model, res.q[idx_sim], frames)
    allpts = np.concatenate([P.reshape(-1, 2), S.reshape(-1, 2)])
    lo, hi = allpts.min(0), allpts.max(0)
    pad = 0.15
    fig, axes = plt.subplots(1, 2, figsize=(7, 4.5))
    lines, texts = [], []
    g = plan.terrain.get("ground_height", 0.0)
    for ax, title in zip(axes, ("plan", "simulation")):
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(min(lo[1], g) - 0.05, hi[1] + pad)
        ax.set_aspect("equal")
        ax.axhline(g, color="0.4", lw=2)
        for b in plan.terrain.get("boxes", []):
            ax.add_patch(
                Rectangle(
                    (b["min"][0], b["min"][2]),
                    b["max"][0] - b["min"][0],
                    b["max"][2] - b["min"][2],
                    color="0.7",
                )
            )
        ax.set_title(title)
        (ln,) = ax.plot([], [], "o-", color="C0" if title == "plan" else "C3", lw=3, ms=5)
        lines.append(ln)
        texts.append(ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=8))
    n_chain = model.njoints - 1

    def draw(i):
        for ln, tx, pts in zip(lines, texts, (P[i], S[i])):
            chain = np.concatenate([pts[:n_chain], pts[n_chain : n_chain + 1]]) if frames else pts
            ln.set_data(chain[:, 0], chain[:, 1])
            tx.set_text(f"t = {times[i]:.2f} s")
        return lines + texts

    anim = FuncAnimation(fig, draw, frames=len(times), blit=True)
    anim.save(str(path), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def write_all(plan, model_path, res, out: Path, *, gif: bool = True) -> dict:
    """Write ``sim.json``, ``sim.png`` and (unless ``gif`` is false) ``sim.gif`` to ``out``."""
    import pinocchio as pin

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if plan.root_joint == "free_flyer":
        model = pin.buildModelFromUrdf(str(model_path), pin.JointModelFreeFlyer())
        gif = False  # the stick-figure animation draws one planar leg chain
    else:
        model = pin.buildModelFromUrdf(str(model_path))
    files = {
        "json": write_json(res, out / "sim.json"),
        "plot": plot(plan, model, res, out / "sim.png"),
    }
    (out / "sim.xml").write_text(res.mjcf)
    files["mjcf"] = out / "sim.xml"
    if gif:
        files["gif"] = animate(plan, model, res, out / "sim.gif")
    return files

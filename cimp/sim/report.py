"""Files of a simulation: ``sim.json`` (metrics), ``sim.png`` (plan vs simulation) and
``sim.gif`` (stick figures of the plan and the simulation side by side: in the x-z plane for
a robot on a fixed base, in an oblique 3D view for a floating base)."""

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
    return tree_points(model, qs, frames)[:, :, [0, 2]]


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


#: the oblique camera of :func:`animate_3d`: azimuth and elevation (rad)
VIEW = (np.deg2rad(-60.0), np.deg2rad(20.0))


def _camera(azimuth: float, elevation: float) -> np.ndarray:
    """(2, 3) projection onto the screen's right and up axes of a camera looking from
    ``azimuth`` (about z, from +x) and ``elevation`` (above the ground plane)."""
    ca_, sa = np.cos(azimuth), np.sin(azimuth)
    ce, se = np.cos(elevation), np.sin(elevation)
    right = np.array([-sa, ca_, 0.0])
    up = np.array([-se * ca_, -se * sa, ce])
    return np.stack([right, up])


def tree_segments(model, frames) -> list[tuple[int, int]]:
    """The links of the kinematic tree as index pairs into :func:`tree_points`' rows: each
    joint to its parent joint, each frame of ``frames`` to its parent joint; a root body
    that carries three or more joints (a trunk with its hips) is drawn as its outline
    instead, its child joints in angular order about their centroid, closed."""
    import pinocchio as pin

    nj = model.njoints - 1  # row j - 1 is joint j (the universe has no row)
    children = [j for j in range(2, model.njoints) if model.parents[j] == 1]
    ring = len(children) >= 3
    segs = [
        (model.parents[j] - 1, j - 1)
        for j in range(2, model.njoints)
        if model.parents[j] > 1 or (model.parents[j] == 1 and not ring)
    ]
    for i, f in enumerate(frames):
        segs.append((model.frames[model.getFrameId(f)].parentJoint - 1, nj + i))
    if ring:
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        pts = np.array([data.oMi[j].translation[:2] for j in children])
        order = np.argsort(np.arctan2(*(pts - pts.mean(0)).T[::-1]))
        outline = [children[i] - 1 for i in order]
        segs += list(zip(outline, outline[1:] + outline[:1]))
    return segs


def tree_points(model, qs, frames) -> np.ndarray:
    """(len(qs), njoints - 1 + len(frames), 3): world positions of every joint origin, then
    of ``frames``, per configuration."""
    import pinocchio as pin

    data = model.createData()
    fids = [model.getFrameId(f) for f in frames]
    out = []
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        pts = [data.oMi[j].translation for j in range(1, model.njoints)]
        pts += [data.oMf[f].translation for f in fids]
        out.append(np.array(pts))
    return np.array(out)


def knot_configurations(model, plan, times) -> np.ndarray:
    """The plan's configurations at ``times``: on the manifold (pinocchio's ``interpolate``)
    between the knots around each time, the last knot after the plan's end."""
    import pinocchio as pin

    t = np.asarray(plan.t)
    out = []
    for s in times:
        k = int(np.clip(np.searchsorted(t, s, side="right") - 1, 0, len(t) - 1))
        if k == len(t) - 1:
            out.append(np.asarray(plan.q[k]))
            continue
        a = float(np.clip((s - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0))
        out.append(pin.interpolate(model, plan.q[k], plan.q[k + 1], a))
    return np.array(out)


def _box_edges(b) -> list[np.ndarray]:
    lo, hi = np.asarray(b["min"], float), np.asarray(b["max"], float)
    c = np.array([[hi[i] if (n >> i) & 1 else lo[i] for i in range(3)] for n in range(8)])
    return [c[[a, a | (1 << i)]] for a in range(8) for i in range(3) if not (a >> i) & 1]


def animate_3d(plan, model, res, path: Path, fps: int = 25, view=VIEW) -> Path:
    """Stick figures of a floating-base robot in an oblique 3D view (camera ``view``:
    azimuth, elevation): the plan (left, its knots interpolated on the manifold) and the
    simulation (right), with the ground's grid, the terrain's boxes and each foot's contact
    (filled while its planned normal force, or the simulated one, exceeds 1 N)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.collections import LineCollection

    frames = list(plan.contacts)
    times = np.arange(res.t[0], res.t[-1] + 1e-9, 1.0 / fps)
    idx_sim = np.clip(np.searchsorted(res.t, times), 0, len(res.t) - 1)
    cam = _camera(*view)
    W = tree_points(model, knot_configurations(model, plan, times), frames)
    P = W @ cam.T
    S = tree_points(model, res.q[idx_sim], frames) @ cam.T
    k_plan = np.clip(np.searchsorted(plan.t, times, side="left"), 0, len(plan.t) - 1)
    on_plan = np.stack([plan.contacts[f].force[k_plan, 2] > 1.0 for f in frames], 1)
    on_sim = np.stack([res.contacts[f]["force"][idx_sim, 2] > 1.0 for f in frames], 1)
    segs = tree_segments(model, frames)
    nj = model.njoints - 1

    g = plan.terrain.get("ground_height", 0.0)
    lo, hi = W.reshape(-1, 3).min(0), W.reshape(-1, 3).max(0)
    mid, half = (lo + hi) / 2, max(hi[0] - lo[0], hi[1] - lo[1], 0.4) * 0.75
    ticks = np.linspace(-half, half, 5)
    grid = []  # ground lines along x and along y under the motion
    for s in ticks:
        grid.append(np.array([[mid[0] - half, mid[1] + s, g], [mid[0] + half, mid[1] + s, g]]))
        grid.append(np.array([[mid[0] + s, mid[1] - half, g], [mid[0] + s, mid[1] + half, g]]))
    boxes = [e for b in plan.terrain.get("boxes", []) for e in _box_edges(b)]
    fixed = [seg @ cam.T for seg in grid] + [e @ cam.T for e in boxes]
    allpts = np.concatenate([P.reshape(-1, 2), S.reshape(-1, 2)] + fixed)
    lo, hi = allpts.min(0), allpts.max(0)
    pad = 0.05
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.6))
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.08, top=0.92, wspace=0.02)
    artists = []
    for ax, title, color in zip(axes, ("plan", "simulation"), ("C0", "C3")):
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.add_collection(LineCollection(fixed[: len(grid)], colors="0.8", lw=0.8))
        ax.add_collection(LineCollection(fixed[len(grid) :], colors="0.35", lw=1.2))
        ax.set_title(title)
        links = LineCollection([], colors=color, lw=2.5)
        ax.add_collection(links)
        (joints,) = ax.plot([], [], "o", color=color, ms=3)
        (stance,) = ax.plot([], [], "o", color="k", ms=7, mfc="k")
        (swing,) = ax.plot([], [], "o", color="k", ms=7, mfc="none")
        text = ax.text(0.02, 0.0, "", transform=ax.transAxes, va="bottom", fontsize=8)
        artists.append((links, joints, stance, swing, text))

    def draw(i):
        out = []
        for (links, joints, stance, swing, text), pts, on in zip(
            artists, (P[i], S[i]), (on_plan[i], on_sim[i])
        ):
            links.set_segments([pts[[a, b]] for a, b in segs])
            joints.set_data(pts[:nj, 0], pts[:nj, 1])
            feet = pts[nj:]
            stance.set_data(feet[on, 0], feet[on, 1])
            swing.set_data(feet[~on, 0], feet[~on, 1])
            text.set_text(f"t = {times[i]:.2f} s  (filled: foot in contact)")
            out += [links, joints, stance, swing, text]
        return out

    anim = FuncAnimation(fig, draw, frames=len(times), blit=True)
    anim.save(str(path), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def write_all(plan, model_path, res, out: Path, *, gif: bool = True) -> dict:
    """Write ``sim.json``, ``sim.png`` and (unless ``gif`` is false) ``sim.gif`` to ``out``."""
    import pinocchio as pin

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    free = plan.root_joint == "free_flyer"
    if free:
        model = pin.buildModelFromUrdf(str(model_path), pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(str(model_path))
    files = {
        "json": write_json(res, out / "sim.json"),
        "plot": plot(plan, model, res, out / "sim.png"),
    }
    (out / "sim.xml").write_text(res.mjcf)
    files["mjcf"] = out / "sim.xml"
    if gif:
        draw = animate_3d if free else animate
        files["gif"] = draw(plan, model, res, out / "sim.gif")
    return files

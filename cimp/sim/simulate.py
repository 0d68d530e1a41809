"""Execute a plan in MuJoCo with the paper's controller and measure how it went.

Controller (the paper's, on the HyL rig): at every control tick ``t_c`` (period 4 ms),

    tau = ff * tau_plan(t_c + T/2) + Kp (q_ref(t_c) - q) + Kd (v_ref(t_c) - v),

clipped to the effort limits and held until the next tick, on the actuated joints only
(the slider is passive). ``q_ref``, ``v_ref`` come from the continuous plan
(:mod:`cimp.core.interpolate`, ``reference`` selects the interpolation); the planned
torque is piecewise constant on ``(t[k-1], t[k]]`` and is read at the middle of the
control period it will act over. After the plan's last knot the reference holds the
final configuration (zero velocity) and torque for ``settle`` seconds.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from cimp.sim import require_mujoco


@dataclass
class SimOptions:
    """Simulation and controller settings (SI units)."""

    timestep: float = 1e-3
    """MuJoCo integration step (s)."""
    control_period: float = 4e-3
    """Controller period (s): 250 Hz as on the rig; a multiple of ``timestep``."""
    gains: dict | None = None
    """Joint -> (P, D); default the robot's ``pd_gains`` metadata (HyL: hfe 300/10, kfe 200/6)."""
    gain_scale: float = 1.0
    """Factor on every P and D gain (0 switches the feedback off)."""
    ff_scale: float = 1.0
    """Factor on the planned feed-forward torques (0 switches them off)."""
    reference: str = "trapezoid"
    """Interpolation of the PD reference: ``trapezoid`` (default: the motion the planned
    accelerations produce, consistent with the feed-forward), ``hermite`` (through the knots)
    or ``hermite_mean``; see :mod:`cimp.core.interpolate` and ``docs/simulation.md``."""
    settle: float = 0.5
    """Time simulated after the plan's last knot, holding its final reference (s)."""
    foot_radius: float = 1e-3
    """Radius of the simulated foot sphere (m); the terrain is eroded by it (see
    :mod:`cimp.sim.mjcf`)."""
    friction: float | None = None
    """Coulomb friction; default the plan's (HyL 0.8)."""
    solref: tuple = (0.004, 1.0)
    """MuJoCo contact and joint-limit softness: time constant (s), damping ratio."""
    integrator: str = "implicitfast"
    stand_margin: float = 0.10
    """Standing: the final trunk height is at least the plan's final height minus this (m)."""
    surface_tol: float = 0.01
    """Standing: the foot is within this distance (m) of the intended surface."""
    force_tol: float | None = None
    """Normal force (N) above which the foot is in stance; default 1 % of the robot's weight."""
    min_event: float = 0.01
    """Stance or flight runs shorter than this (s) are contact chatter, not liftoffs or
    touchdowns."""


@dataclass
class SimResult:
    """Time series recorded at every MuJoCo step and the metrics of :func:`evaluate`."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    v_ref: np.ndarray
    contacts: dict  # frame -> {"force": (M, 3) world, "position": (M, 3)}
    options: SimOptions
    mjcf: str
    metrics: dict = field(default_factory=dict)


def _robot_meta(plan):
    """The robot's metadata (pd gains, trunk frame) from the registry, or None."""
    try:
        from cimp.core.config import build

        return build("robots", {"kind": plan.robot}, "robot").meta
    except Exception:
        return None


def resolve_gains(plan, options: SimOptions) -> dict:
    """PD gains ``{joint: (P, D)}`` of the actuated joints: ``options.gains`` or else the robot
    metadata's, scaled by ``options.gain_scale``."""
    gains = options.gains
    if gains is None:
        meta = _robot_meta(plan)
        gains = dict(meta.pd_gains) if meta is not None else {}
    missing = [j for j in plan.actuated_joints if j not in gains]
    if missing:
        raise ValueError(
            f"no PD gains for {', '.join(missing)}: give SimOptions.gains (joint -> (P, D))"
        )
    return {
        j: (float(gains[j][0]) * options.gain_scale, float(gains[j][1]) * options.gain_scale)
        for j in plan.actuated_joints
    }


def simulate(plan, model_path, options: SimOptions | None = None) -> SimResult:
    """Run ``plan`` (a :class:`~cimp.core.plan.Plan`) on the model of ``model_path`` (URDF)."""
    import pinocchio as pin

    from cimp.core.interpolate import _piecewise_index, _positions
    from cimp.sim.mjcf import build_mjcf

    mujoco = require_mujoco()
    opt = options or SimOptions()
    free = plan.root_joint == "free_flyer"
    model = (
        pin.buildModelFromUrdf(str(model_path), pin.JointModelFreeFlyer())
        if free
        else pin.buildModelFromUrdf(str(model_path))
    )
    # A free-flying base: MuJoCo's freejoint stores the quaternion w first and the base's
    # linear velocity in the world frame; the PD references are those of the joints alone.
    ref_plan = _joint_plan(plan) if free else plan
    base_q, base_v = (7, 6) if free else (0, 0)
    frames = list(plan.contacts)
    friction = opt.friction if opt.friction is not None else (plan.friction or 0.8)
    xml = build_mjcf(
        model,
        plan.terrain,
        frames,
        foot_radius=opt.foot_radius,
        friction=friction,
        timestep=opt.timestep,
        integrator=opt.integrator,
        solref=tuple(opt.solref),
        name=plan.robot,
    )
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    if m.nq != plan.q.shape[1]:
        raise ValueError(f"model has nq = {m.nq}, plan {plan.q.shape[1]}")
    gains = resolve_gains(plan, opt)
    act_v = [model.joints[model.getJointId(j)].idx_v for j in plan.actuated_joints]
    act_q = [model.joints[model.getJointId(j)].idx_q for j in plan.actuated_joints]
    ref_q = [i - base_q for i in act_q]
    ref_v = [i - base_v for i in act_v]
    act_id = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, j) for j in plan.actuated_joints]
    kp = np.array([gains[j][0] for j in plan.actuated_joints])
    kd = np.array([gains[j][1] for j in plan.actuated_joints])
    lim = np.array([m.actuator_ctrlrange[a] for a in act_id])
    geom = {f: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f) for f in frames}
    site = {f: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f) for f in frames}

    n_ctrl = max(1, int(round(opt.control_period / opt.timestep)))
    T = n_ctrl * opt.timestep
    t_end = plan.t[-1] + opt.settle
    steps = int(round((t_end - plan.t[0]) / opt.timestep))
    d.qpos[:] = _to_mujoco_q(plan.q[0]) if free else plan.q[0]
    v0 = plan.v[0] if not plan.initial_equilibrium else np.zeros(model.nv)
    d.qvel[:] = _to_mujoco_v(plan.q[0], v0) if free else v0
    d.time = plan.t[0]
    mujoco.mj_forward(m, d)

    M = steps + 1
    nref = ref_plan.q.shape[1]
    rec = {
        "q": np.zeros((M, model.nq)),
        "v": np.zeros((M, model.nv)),
        "q_ref": np.zeros((M, nref)),
        "v_ref": np.zeros((M, ref_plan.v.shape[1])),
    }
    rec_tau = np.zeros((M, len(act_v)))
    rec_t = np.zeros(M)
    rec_f = {f: np.zeros((M, 3)) for f in frames}
    rec_p = {f: np.zeros((M, 3)) for f in frames}
    wrench = np.zeros(6)
    ctrl = np.zeros(len(act_v))
    qr = vr = None

    def contact_forces():
        out = {f: np.zeros(3) for f in frames}
        for i in range(d.ncon):
            c = d.contact[i]
            for f, g in geom.items():
                if g in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(m, d, i, wrench)
                    frame = np.array(c.frame).reshape(3, 3)
                    fw = frame.T @ wrench[:3]  # force on geom2 from geom1, world frame
                    out[f] += fw if c.geom2 == g else -fw
        return out

    for i in range(M):
        if i % n_ctrl == 0:
            tc = d.time
            qr, vr = _positions(ref_plan, np.array([tc]), opt.reference)
            qr, vr = qr[0], vr[0]
            k = int(_piecewise_index(plan, tc + 0.5 * T))
            ff = plan.tau[k] if np.all(np.isfinite(plan.tau[k])) else np.zeros(len(act_v))
            q, v = d.qpos.copy(), d.qvel.copy()
            ctrl = opt.ff_scale * ff + kp * (qr[ref_q] - q[act_q]) + kd * (vr[ref_v] - v[act_v])
            ctrl = np.clip(ctrl, lim[:, 0], lim[:, 1])
            d.ctrl[act_id] = ctrl
        rec_t[i] = d.time
        if free:
            rec["q"][i] = _from_mujoco_q(d.qpos)
            rec["v"][i] = _from_mujoco_v(d.qpos, d.qvel)
        else:
            rec["q"][i], rec["v"][i] = d.qpos, d.qvel
        rec["q_ref"][i], rec["v_ref"][i] = qr, vr
        rec_tau[i] = ctrl
        for f, fw in contact_forces().items():
            rec_f[f][i] = fw
            rec_p[f][i] = d.site_xpos[site[f]]
        if i < M - 1:
            mujoco.mj_step(m, d)
            if not np.all(np.isfinite(d.qpos)):
                raise RuntimeError(f"the simulation diverged at t = {d.time:.4f} s")

    res = SimResult(
        rec_t,
        rec["q"],
        rec["v"],
        rec_tau,
        rec["q_ref"],
        rec["v_ref"],
        {f: {"force": rec_f[f], "position": rec_p[f]} for f in frames},
        opt,
        xml,
    )
    res.metrics = evaluate(plan, model, res, gains)
    return res


def _joint_plan(plan):
    """The plan's joint coordinates alone (``q[:, 7:]``, ``v[:, 6:]``) for the PD reference
    of a free-flying robot (the interpolations assume ``q`` and ``v`` of one size)."""
    from dataclasses import replace

    return replace(plan, q=np.asarray(plan.q)[:, 7:], v=np.asarray(plan.v)[:, 6:], root_joint=None)


def _to_mujoco_q(q):
    """pinocchio free-flyer configuration (quaternion x, y, z, w) -> MuJoCo qpos (w first)."""
    q = np.asarray(q, float)
    return np.concatenate([q[:3], [q[6]], q[3:6], q[7:]])


def _from_mujoco_q(qpos):
    """MuJoCo qpos of a freejoint robot -> pinocchio configuration."""
    qpos = np.asarray(qpos, float)
    return np.concatenate([qpos[:3], qpos[4:7], [qpos[3]], qpos[7:]])


def _base_rotation(q_pin):
    import pinocchio as pin

    x, y, z, w = q_pin[3:7]
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def _to_mujoco_v(q_pin, v):
    """pinocchio velocity (base twist in the base frame) -> MuJoCo qvel (linear part in
    the world frame, angular in the base frame)."""
    v = np.asarray(v, float).copy()
    v[:3] = _base_rotation(np.asarray(q_pin, float)) @ v[:3]
    return v


def _from_mujoco_v(qpos, qvel):
    """MuJoCo qvel of a freejoint robot -> pinocchio velocity."""
    v = np.asarray(qvel, float).copy()
    v[:3] = _base_rotation(_from_mujoco_q(qpos)).T @ v[:3]
    return v


def _intervals(on: np.ndarray, t: np.ndarray, min_duration: float = 0.0) -> tuple[list, list]:
    """Liftoff and touchdown times of a boolean stance signal, after removing stance and
    flight runs shorter than ``min_duration`` (contact chatter)."""
    on = on.copy()
    for value in (False, True):  # drop short flights, then short stances
        i = 0
        while i < len(on):
            j = i
            while j < len(on) and on[j] == on[i]:
                j += 1
            if on[i] == value and 0 < i and j < len(on) and t[j - 1] - t[i] < min_duration:
                on[i:j] = not value
            i = j
    d = np.diff(on.astype(int))
    lift = [float(t[i]) for i in np.nonzero(d == -1)[0]]
    down = [float(t[i + 1]) for i in np.nonzero(d == 1)[0]]
    return lift, down


def planned_events(plan) -> dict:
    """Planned liftoff and touchdown times per frame from the plan's contact sequence.

    With backward Euler the force of knot k acts on ``(t[k-1], t[k]]``: a flight over knots
    ``a..b`` lifts off at ``t[a-1]`` and touches down at ``t[b]``.
    """
    from cimp.analysis.sequence import contact_sequence

    seq = plan.contact_sequence or contact_sequence(plan)
    out = {}
    for i in seq:
        e = out.setdefault(i.frame, {"liftoff": [], "touchdown": []})
        if i.mode == "flight":
            if i.start > 0:
                e["liftoff"].append(float(plan.t[i.start - 1]))
            if i.end < plan.N:
                e["touchdown"].append(float(plan.t[i.end]))
    return out


def evaluate(plan, model, res: SimResult, gains: dict) -> dict:
    """Metrics of a simulation against its plan.

    The result is the ``sim.json`` content, see docs/simulation.md.
    """
    import pinocchio as pin

    from cimp.analysis.sequence import contact_sequence
    from cimp.core.geometry import terrain_distance

    opt = res.options
    meta = _robot_meta(plan)
    trunk_frame = meta.trunk_frame if meta is not None else None
    data = model.createData()
    weight = float(sum(i.mass for i in model.inertias) * np.linalg.norm(model.gravity.linear))
    force_tol = opt.force_tol if opt.force_tol is not None else 0.01 * weight

    def trunk(qs):
        if trunk_frame is None or not model.existFrame(trunk_frame):
            return qs[:, 0]
        fid = model.getFrameId(trunk_frame)
        out = []
        for q in qs:
            pin.framesForwardKinematics(model, data, q)
            out.append(data.oMf[fid].translation[2])
        return np.array(out)

    z_plan, z_sim = trunk(plan.q), trunk(res.q)
    in_plan = res.t <= plan.t[-1] + 1e-9
    names = list(plan.joint_names)
    err = (res.q[:, 7:] if plan.root_joint == "free_flyer" else res.q) - res.q_ref
    rms = {n: float(np.sqrt(np.mean(err[in_plan, i] ** 2))) for i, n in enumerate(names)}
    max_err = {n: float(np.max(np.abs(err[in_plan, i]))) for i, n in enumerate(names)}
    vlim = np.array(model.velocityLimit)
    vel = {}
    for n in plan.actuated_joints:
        iv = model.joints[model.getJointId(n)].idx_v
        i_peak = int(np.argmax(np.abs(res.v[:, iv])))
        peak = float(abs(res.v[i_peak, iv]))
        vel[n] = {
            "max_abs": peak,
            "time": float(res.t[i_peak]),
            "limit": float(vlim[iv]),
            "ratio": peak / float(vlim[iv]) if vlim[iv] > 0 else None,
            "planned_max_abs": float(np.max(np.abs(plan.v[:, iv]))),
        }
    eff = np.array(model.effortLimit)
    sat = {
        n: float(
            np.mean(np.abs(res.tau[:, j]) >= 0.999 * eff[model.joints[model.getJointId(n)].idx_v])
        )
        for j, n in enumerate(plan.actuated_joints)
    }

    seq = plan.contact_sequence or contact_sequence(plan, force_tol=force_tol)
    planned = planned_events(plan)
    events, final_foot, standing_parts = {}, {}, {}
    tail = res.t >= res.t[-1] - 0.1
    for f, c in res.contacts.items():
        fn = c["force"][:, 2]
        on = fn > force_tol
        lift, down = _intervals(on, res.t, opt.min_event)
        p_lift = planned.get(f, {}).get("liftoff", [])
        p_down = planned.get(f, {}).get("touchdown", [])
        events[f] = {
            "liftoff": lift,
            "touchdown": down,
            "planned_liftoff": p_lift,
            "planned_touchdown": p_down,
            "liftoff_error": (lift[0] - p_lift[0]) if lift and p_lift else None,
            "touchdown_error": (down[0] - p_down[0]) if down and p_down else None,
        }
        p_end = c["position"][-1]
        d_end, surf, _ = terrain_distance(plan.terrain, p_end)
        finals = [i for i in seq if i.frame == f and i.mode == "stance" and i.end == plan.N]
        intended = finals[-1].surface if finals else None
        mean_fn = float(np.mean(fn[tail]))
        on_surface = bool(
            intended is not None
            and surf == intended
            and abs(d_end) <= opt.surface_tol
            and mean_fn > force_tol
        )
        final_foot[f] = {
            "position": p_end.tolist(),
            "surface": surf,
            "distance": float(d_end),
            "intended_surface": intended,
            "normal_force": mean_fn,
            "on_intended_surface": on_surface,
            "planned_position": plan.contacts[f].position[-1].tolist(),
        }
        standing_parts[f] = on_surface
    final_height = float(np.mean(z_sim[tail]))
    threshold = float(z_plan[-1] - opt.stand_margin)
    standing = bool(final_height >= threshold and all(standing_parts.values()))
    i_apex = int(np.argmax(z_sim))
    return {
        "options": {**asdict(opt), "gains": gains},
        "duration": float(res.t[-1] - res.t[0]),
        "apex": {
            "planned": float(z_plan.max()),
            "planned_time": float(plan.t[int(np.argmax(z_plan))]),
            "simulated": float(z_sim[i_apex]),
            "simulated_time": float(res.t[i_apex]),
            "error": float(z_sim[i_apex] - z_plan.max()),
        },
        "events": events,
        "final_foothold": final_foot,
        "tracking_rms": rms,
        "tracking_max": max_err,
        "velocity": vel,
        "torque_saturation_fraction": sat,
        "final_trunk_height": {
            "simulated": final_height,
            "planned": float(z_plan[-1]),
            "threshold": threshold,
        },
        "standing": standing,
        "weight": weight,
        "force_tol": force_tol,
    }

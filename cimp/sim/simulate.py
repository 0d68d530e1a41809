"""Execute a plan in MuJoCo with the paper's controller and measure how it went.

Controller (the paper's, on the HyL rig): at every control tick ``t_c`` (period 4 ms),

    tau = ff * tau_plan(t_c + T/2) + Kp (q_ref(t_c) - q) + Kd (v_ref(t_c) - v),

clipped to the effort limits and held until the next tick, on the actuated joints only
(the slider is passive). ``q_ref``, ``v_ref`` come from the continuous plan
(:mod:`cimp.core.interpolate`, ``reference`` selects the interpolation); the planned
torque is piecewise constant on ``(t[k-1], t[k]]`` and is read at the middle of the
control period it will act over. After the plan's last knot the reference holds the
final configuration (zero velocity) and torque for ``settle`` seconds.

A free-flying robot's trunk has no motor: joint PD alone leaves its position and
orientation to drift from the plan's. With trunk gains ``(Kp, Kd, Kp_R, Kd_R)`` (from
:class:`SimOptions` or the robot metadata's ``trunk_gains``) the controller adds, on every
tick, the joint torques ``-sum_i J_i^T f_i`` of the feet in contact (measured force above
1 % of the weight; ``J_i`` the translational Jacobian of foot ``i`` in the world frame,
actuated columns), where the forces ``f_i`` are the least-norm distribution (damped least
squares) of the trunk wrench

    F = m (Kp (p_ref - p) + Kd (pdot_ref - pdot)),
    M = I_G (Kp_R log(R_ref R^T) + Kd_R (w_ref - w)),

``p``, ``R`` the base position and rotation, ``w`` its world angular velocity, ``m`` the
robot's mass, ``I_G`` its centroidal rotational inertia and the moments taken about the
centre of mass. The trunk reference is the plan's base through its knots: the position
linear, the rotation geodesic between knots, the velocities those of that path. (A virtual
model of the trunk, as on HyQ's own controllers; the distribution ignores the friction
cone.)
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
    trunk_gains: tuple | None = None
    """Free-flying robots: ``(Kp, Kd, Kp_R, Kd_R)`` (1/s^2, 1/s, 1/s^2, 1/s) of the trunk
    feedback (module docstring); default the robot metadata's ``trunk_gains`` (HyQ: 100,
    20, 100, 20), none for a robot without them. Ignored for a robot on its own base joints."""
    trunk_gain_scale: float = 1.0
    """Factor on the trunk gains (0 switches the trunk feedback off)."""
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

    def __post_init__(self):
        from cimp.core.errors import ConfigError

        def number(name, low, strict):
            value = getattr(self, name)
            try:
                x = float(value)
            except (TypeError, ValueError):
                x = float("nan")
            if not np.isfinite(x) or (x <= low if strict else x < low):
                raise ConfigError(
                    name, f"must be a number {'>' if strict else '>='} {low}", value=value
                )

        for name in ("timestep", "control_period"):
            number(name, 0.0, True)
        for name in ("gain_scale", "ff_scale", "trunk_gain_scale", "settle", "foot_radius"):
            number(name, 0.0, False)
        if self.control_period < self.timestep:
            raise ConfigError(
                "control_period",
                f"must be at least the timestep ({self.timestep} s)",
                value=self.control_period,
            )
        if self.trunk_gains is not None:
            _trunk_gain_vector(self.trunk_gains)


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


def resolve_trunk_gains(plan, options: SimOptions) -> np.ndarray | None:
    """``(Kp, Kd, Kp_R, Kd_R)`` of the trunk feedback for ``plan``, scaled by
    ``options.trunk_gain_scale``, or None when it is off (not a free-flying robot, no gains,
    or a zero scale)."""
    if plan.root_joint != "free_flyer" or options.trunk_gain_scale == 0:
        return None
    gains = options.trunk_gains
    if gains is None:
        meta = _robot_meta(plan)
        gains = getattr(meta, "trunk_gains", None) if meta is not None else None
    if gains is None:
        return None
    return _trunk_gain_vector(gains) * float(options.trunk_gain_scale)


def _trunk_gain_vector(gains) -> np.ndarray:
    """``gains`` as a (4,) array, or a :class:`~cimp.core.errors.ConfigError` unless they
    are four non-negative numbers."""
    from cimp.core.errors import ConfigError

    try:
        g = np.asarray(gains, float).reshape(-1)
    except (TypeError, ValueError):
        g = np.full(1, np.nan)
    if g.shape != (4,) or not np.all(np.isfinite(g)) or np.any(g < 0):
        raise ConfigError(
            "trunk_gains", "must be four non-negative numbers (Kp, Kd, Kp_R, Kd_R)", value=gains
        )
    return g


@dataclass
class World:
    """How the simulated world differs from the model the plan was made for (nothing by
    default): what a closed-loop controller must cope with and the planner does not know.

    The planner's own model (URDF, terrain map) is untouched; only MuJoCo's copy changes.
    """

    terrain: dict | None = None
    """The real terrain geometry ``{ground_height, boxes}``; default the plan's."""
    trunk_mass_scale: float = 1.0
    """Factor on the mass and inertia of the body carrying the trunk frame (a payload)."""
    effort_scale: float = 1.0
    """Factor on the actuators' torque limits (joints weaker than modelled)."""
    pushes: list = field(default_factory=list)
    """External forces on the trunk body: ``(t_start, duration, (fx, fy, fz))`` each, in
    s and N (world frame, applied at the body's centre of mass)."""


class Executor:
    """A MuJoCo simulation of the paper's controller that can be stepped and re-targeted.

    Builds the MuJoCo model once from ``model_path`` (URDF) and the plan's terrain (or
    ``world.terrain``), starts at the plan's knot 0 and tracks a *reference plan*; the
    reference may be replaced at any time (:meth:`set_reference`), which is how a
    closed-loop planner applies a new plan. :func:`simulate` is ``Executor(...)`` run to the
    plan's end plus ``settle``.

    The control law is the module's: at every control tick ``t_c``, ``tau = ff *
    tau_ref(t_c - t_offset + T/2) + Kp (q_ref - q) + Kd (v_ref - v)`` with the reference
    read at ``t_c - t_offset``, clipped to the (world's) effort limits.
    """

    def __init__(self, plan, model_path, options: SimOptions | None = None, world=None):
        import pinocchio as pin

        from cimp.sim.mjcf import build_mjcf

        mujoco = self._mujoco = require_mujoco()
        self.options = opt = options or SimOptions()
        self.world = world or World()
        self.plan = plan
        self.free = free = plan.root_joint == "free_flyer"
        self.model = model = (
            pin.buildModelFromUrdf(str(model_path), pin.JointModelFreeFlyer())
            if free
            else pin.buildModelFromUrdf(str(model_path))
        )
        # A free-flying base: MuJoCo's freejoint stores the quaternion w first and the base's
        # linear velocity in the world frame; the PD references are those of the joints alone.
        self._base_q, self._base_v = (7, 6) if free else (0, 0)
        self.frames = frames = list(plan.contacts)
        friction = opt.friction if opt.friction is not None else (plan.friction or 0.8)
        terrain = self.world.terrain if self.world.terrain is not None else plan.terrain
        self.xml = build_mjcf(
            model,
            terrain,
            frames,
            foot_radius=opt.foot_radius,
            friction=friction,
            timestep=opt.timestep,
            integrator=opt.integrator,
            solref=tuple(opt.solref),
            name=plan.robot,
        )
        self.m = m = mujoco.MjModel.from_xml_string(self.xml)
        self.d = d = mujoco.MjData(m)
        if m.nq != plan.q.shape[1]:
            raise ValueError(f"model has nq = {m.nq}, plan {plan.q.shape[1]}")
        self.gains = gains = resolve_gains(plan, opt)
        self._act_v = [model.joints[model.getJointId(j)].idx_v for j in plan.actuated_joints]
        self._act_q = [model.joints[model.getJointId(j)].idx_q for j in plan.actuated_joints]
        self._ref_q = [i - self._base_q for i in self._act_q]
        self._ref_v = [i - self._base_v for i in self._act_v]
        self._act_id = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, j) for j in plan.actuated_joints
        ]
        self._kp = np.array([gains[j][0] for j in plan.actuated_joints])
        self._kd = np.array([gains[j][1] for j in plan.actuated_joints])
        #: (Kp, Kd, Kp_R, Kd_R) of the trunk feedback, or None (see the module docstring)
        self.trunk_gains = resolve_trunk_gains(plan, opt) if free else None
        if self.trunk_gains is not None:
            self._pdata = model.createData()
            self._foot_ids = [model.getFrameId(f) for f in frames]
            self._mass = float(sum(i.mass for i in model.inertias))
            self._stance_tol = 0.01 * self._mass * float(np.linalg.norm(model.gravity.linear))
        #: (n_actuated, 2) torque bounds of the simulated actuators (scaled by the world)
        self.effort_limits = self.world.effort_scale * np.array(
            [m.actuator_ctrlrange[a] for a in self._act_id]
        )
        self._geom = {f: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f) for f in frames}
        self._site = {f: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f) for f in frames}
        self._trunk_body = self._find_trunk_body()
        if self.world.trunk_mass_scale != 1.0:
            b = self._trunk_body
            m.body_mass[b] *= self.world.trunk_mass_scale
            m.body_inertia[b] *= self.world.trunk_mass_scale

        self._n_ctrl = max(1, int(round(opt.control_period / opt.timestep)))
        self._T = self._n_ctrl * opt.timestep
        d.qpos[:] = _to_mujoco_q(plan.q[0]) if free else plan.q[0]
        v0 = plan.v[0] if not plan.initial_equilibrium else np.zeros(model.nv)
        d.qvel[:] = _to_mujoco_v(plan.q[0], v0) if free else v0
        d.time = plan.t[0]
        mujoco.mj_forward(m, d)
        self.t0 = float(plan.t[0])
        self.steps = 0  # MuJoCo steps taken
        self._rec: list[tuple] = []
        self._recorded_step = -1
        self._wrench = np.zeros(6)
        self._ctrl = np.zeros(len(self._act_v))
        self._qr = self._vr = None
        self.set_reference(plan, 0.0)

    def _find_trunk_body(self) -> int:
        """MuJoCo body id of the body carrying the robot's trunk frame (else the first)."""
        meta = _robot_meta(self.plan)
        frame = meta.trunk_frame if meta is not None else None
        if frame is not None and self.model.existFrame(frame):
            joint = self.model.frames[self.model.getFrameId(frame)].parentJoint
            name = self.model.names[joint]
            b = self._mujoco.mj_name2id(self.m, self._mujoco.mjtObj.mjOBJ_BODY, name)
            if b >= 0:
                return b
        return 1

    # -- reference ------------------------------------------------------------------------
    def set_reference(self, plan, t_offset: float = 0.0) -> None:
        """Track ``plan`` from now on, its time 0 at simulation time ``t_offset``; takes
        effect at the next control tick."""
        self.reference = plan
        self.t_offset = float(t_offset)
        self._ref_plan = _joint_plan(plan) if self.free else plan

    # -- stepping -------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulation time (s)."""
        return float(self.d.time)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q, v)`` now, in pinocchio coordinates."""
        d = self.d
        if self.free:
            return _from_mujoco_q(d.qpos), _from_mujoco_v(d.qpos, d.qvel)
        return d.qpos.copy(), d.qvel.copy()

    def _control(self, forces: dict) -> None:
        """Set the actuators for the next control period; ``forces``: the measured contact
        forces now (:meth:`_contact_forces`), which the trunk feedback needs."""
        from cimp.core.interpolate import _piecewise_index, _positions

        d, opt, plan = self.d, self.options, self.reference
        tc = d.time - self.t_offset
        qr, vr = _positions(self._ref_plan, np.array([tc]), opt.reference)
        self._qr, self._vr = qr, vr = qr[0], vr[0]
        k = int(_piecewise_index(plan, tc + 0.5 * self._T))
        ff = plan.tau[k] if np.all(np.isfinite(plan.tau[k])) else np.zeros(len(self._act_v))
        q, v = d.qpos.copy(), d.qvel.copy()
        ctrl = (
            opt.ff_scale * ff
            + self._kp * (qr[self._ref_q] - q[self._act_q])
            + self._kd * (vr[self._ref_v] - v[self._act_v])
        )
        if self.trunk_gains is not None:
            ctrl = ctrl + self._trunk_torques(tc, forces)
        self._ctrl = np.clip(ctrl, self.effort_limits[:, 0], self.effort_limits[:, 1])
        d.ctrl[self._act_id] = self._ctrl

    def _base_reference(self, tc: float):
        """The reference plan's base at plan time ``tc``: world position, rotation, linear
        and angular velocity (world frame) of the path through its knots (module
        docstring); held at the ends."""
        import pinocchio as pin

        plan = self.reference
        t = np.asarray(plan.t, float)
        q = np.asarray(plan.q, float)
        if tc <= t[0] or tc >= t[-1]:
            k = 0 if tc <= t[0] else len(t) - 1
            return q[k, :3], _base_rotation(q[k]), np.zeros(3), np.zeros(3)
        k = int(np.clip(np.searchsorted(t, tc), 1, len(t) - 1))
        h = t[k] - t[k - 1]
        a = (tc - t[k - 1]) / h
        R0, R1 = _base_rotation(q[k - 1]), _base_rotation(q[k])
        w_body = pin.log3(R0.T @ R1)
        return (
            (1 - a) * q[k - 1, :3] + a * q[k, :3],
            R0 @ pin.exp3(a * w_body),
            (q[k, :3] - q[k - 1, :3]) / h,
            R0 @ w_body / h,
        )

    def _trunk_torques(self, tc: float, forces: dict) -> np.ndarray:
        """Joint torques of the trunk feedback at plan time ``tc`` with the measured contact
        ``forces`` (module docstring)."""
        import pinocchio as pin

        kp, kd, kr, kw = self.trunk_gains
        model, data = self.model, self._pdata
        q, v = self.state()
        stance = [i for i, f in enumerate(self.frames) if forces[f][2] > self._stance_tol]
        if not stance:
            return np.zeros(len(self._act_v))
        p_ref, R_ref, pd_ref, w_ref = self._base_reference(tc)
        R = _base_rotation(q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.ccrba(model, data, q, v)  # data.Ig about the centre of mass data.com[0]
        com = data.com[0]
        force = self._mass * (kp * (p_ref - q[:3]) + kd * (pd_ref - R @ v[:3]))
        moment = data.Ig.inertia @ (kr * pin.log3(R_ref @ R.T) + kw * (w_ref - R @ v[3:6]))
        G = np.zeros((6, 3 * len(stance)))
        jacobians = []
        for j, i in enumerate(stance):
            fid = self._foot_ids[i]
            G[:3, 3 * j : 3 * j + 3] = np.eye(3)
            G[3:, 3 * j : 3 * j + 3] = pin.skew(data.oMf[fid].translation - com)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            jacobians.append(J[:, self._act_v])
        wrench = np.concatenate([force, moment])
        f = G.T @ np.linalg.solve(G @ G.T + 1e-3 * np.eye(6), wrench)
        tau = np.zeros(len(self._act_v))
        for j, J in enumerate(jacobians):
            tau -= J.T @ f[3 * j : 3 * j + 3]
        return tau

    def _contact_forces(self) -> dict:
        mujoco, m, d = self._mujoco, self.m, self.d
        out = {f: np.zeros(3) for f in self.frames}
        for i in range(d.ncon):
            c = d.contact[i]
            for f, g in self._geom.items():
                if g in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(m, d, i, self._wrench)
                    frame = np.array(c.frame).reshape(3, 3)
                    fw = frame.T @ self._wrench[:3]  # force on geom2 from geom1, world frame
                    out[f] += fw if c.geom2 == g else -fw
        return out

    def _sample(self) -> None:
        """Control (on a control tick) and record the current step, once per step."""
        if self._recorded_step == self.steps:
            return
        forces = self._contact_forces()
        if self.steps % self._n_ctrl == 0:
            self._control(forces)
        q, v = self.state()
        self._rec.append(
            (
                float(self.d.time),
                q,
                v,
                self._ctrl.copy(),
                np.array(self._qr),
                np.array(self._vr),
                {f: (forces[f], self.d.site_xpos[self._site[f]].copy()) for f in self.frames},
            )
        )
        self._recorded_step = self.steps

    def _push(self) -> None:
        d, b = self.d, self._trunk_body
        d.xfrc_applied[b, :] = 0.0
        t = d.time
        for t_start, duration, force in self.world.pushes:
            if t_start - 1e-9 <= t < t_start + duration - 1e-9:
                d.xfrc_applied[b, :3] += np.asarray(force, float)

    def step_until(self, t: float) -> None:
        """Simulate until time ``t`` (s; to the nearest MuJoCo step), recording every step."""
        target = int(round((t - self.t0) / self.options.timestep))
        while self.steps < target:
            self._sample()
            if self.world.pushes:
                self._push()
            self._mujoco.mj_step(self.m, self.d)
            self.steps += 1
            if not np.all(np.isfinite(self.d.qpos)):
                raise RuntimeError(f"the simulation diverged at t = {self.d.time:.4f} s")

    def result(self) -> SimResult:
        """The recording so far (the current step included) as a :class:`SimResult`
        (``metrics`` empty: see :func:`evaluate`)."""
        self._sample()
        rec = self._rec
        t = np.array([r[0] for r in rec])
        stack = lambda i: np.array([r[i] for r in rec])
        contacts = {
            f: {
                "force": np.array([r[6][f][0] for r in rec]),
                "position": np.array([r[6][f][1] for r in rec]),
            }
            for f in self.frames
        }
        return SimResult(
            t, stack(1), stack(2), stack(3), stack(4), stack(5), contacts, self.options, self.xml
        )


def simulate(plan, model_path, options: SimOptions | None = None, world=None) -> SimResult:
    """Run ``plan`` (a :class:`~cimp.core.plan.Plan`) on the model of ``model_path`` (URDF)
    until its last knot plus ``options.settle``; ``world`` (:class:`World`) may change the
    simulated world (the metrics then judge the footholds on ``world.terrain``)."""
    ex = Executor(plan, model_path, options, world)
    ex.step_until(plan.t[-1] + ex.options.settle)
    res = ex.result()
    judged = plan
    if ex.world.terrain is not None:
        from dataclasses import replace

        judged = replace(plan, terrain=ex.world.terrain)
    res.metrics = evaluate(judged, ex.model, res, ex.gains)
    res.metrics["options"]["trunk_gains_used"] = (
        None if ex.trunk_gains is None else ex.trunk_gains.tolist()
    )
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

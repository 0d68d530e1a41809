"""Time-optimal stand-up with toppra: how fast the robot can rise, foot held, from its
nominal posture to its highest stance posture.

What is modelled
----------------
* Path: the placo IK path (:class:`~cimp.baseline.kinematics.TrunkHeightIK`) sampled at
  ``samples`` evenly spaced trunk heights from the nominal posture's to the target's,
  every contact point held where it stands in the nominal posture; the joint-space
  path ``q(s)`` (all coordinates, the base included) is the cubic spline through the
  samples with the trunk height as path parameter ``s``. The target is the highest
  posture with the feet at those positions (:func:`kinematic_limit` with ``foot_x``
  the nominal contact x), so the path ends on a joint limit.
* Velocity: ``|v_j| <= v_max_j`` on the actuated joints (``Robot.limits()``); the base
  coordinate is unconstrained (its speed follows from the path).
* Dynamics: the full rigid-body dynamics along the path with a vertical contact force
  ``f = (0, 0, f_z)`` per foot (one contact frame), i.e. the exact model of a foot
  fixed to the ground that pushes straight up (no horizontal force, so friction is
  never active). Pinocchio's RNEA gives ``w = M(q) a + C(q, v) v + g(q)``; the base row
  is balanced by the contact, ``f_z = w_base / dz_foot/dq_base`` (= ``w_base`` for a
  vertical base translation), and the torques are ``tau = w_act - J_z,act^T f_z``.
  Both are linear in ``(a, v v^T)``, as toppra's second-order constraints need. The
  constraints are ``|tau_j| <= tau_max_j`` and ``f_z >= 0`` (the foot never pulls).
  A horizontal foot force (which the robot's rail would take) could lower the
  torques, so the time is that of the vertical-force model, an upper bound on the
  time with friction forces allowed.
* Boundary: at rest at both ends. toppra's reachability analysis on ``gridpoints``
  (collocation) gives the time-optimal parameterisation ``s(t)``; its duration is
  returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cimp.core.errors import ModelError


@dataclass
class StandUp:
    """Result of :func:`time_optimal_stand_up`.

    Attributes
    ----------
    duration : float
        Time-optimal duration (s).
    velocity_bound : float
        Lower bound from the velocity limits alone: ``max_j (path length of q_j) / v_max_j`` (s).
    start_height, end_height : float
        Trunk heights (m) at the ends of the path.
    path_length : ndarray (nu,)
        Total variation of every actuated joint along the path (rad).
    t, q, tau, f_z : ndarrays
        The time-optimal trajectory sampled at the gridpoints: times, postures,
        joint torques and vertical contact force.
    peak_torque, peak_velocity : ndarray (nu,)
        Largest ``|tau_j|`` and ``|v_j|`` over the samples.
    """

    duration: float
    velocity_bound: float
    start_height: float
    end_height: float
    path_length: np.ndarray
    t: np.ndarray
    q: np.ndarray
    tau: np.ndarray
    f_z: np.ndarray
    peak_torque: np.ndarray
    peak_velocity: np.ndarray

    def to_dict(self) -> dict:
        """JSON-friendly dictionary of the stand-up result."""
        return {
            "duration": self.duration,
            "velocity_bound": self.velocity_bound,
            "start_height": self.start_height,
            "end_height": self.end_height,
            "path_length": self.path_length.tolist(),
            "peak_torque": self.peak_torque.tolist(),
            "peak_velocity": self.peak_velocity.tolist(),
        }


def stance_path(robot, end_height: float | None = None, *, samples: int = 61):
    """``(heights, Q)``: the placo IK path from the nominal posture, feet held where they
    stand, up to ``end_height`` (default: the highest posture with the feet there)."""
    from cimp.baseline.kinematics import TrunkHeightIK, kinematic_limit

    q0 = robot.nominal_q
    feet = {f: robot.frame_position(q0, f) for f in robot.contact_frames}
    z0 = robot.trunk_height(q0)
    if end_height is None:
        xs = {round(float(p[0]), 12) for p in feet.values()}
        top = kinematic_limit(
            robot,
            surface_height=min(p[2] for p in feet.values()),
            foot_x=xs.pop() if len(xs) == 1 else None,
        )
        end_height = top.trunk_height
    heights = np.linspace(z0, end_height, samples)
    ik = TrunkHeightIK(robot, feet, q0)
    Q = []
    for z in heights:
        q, err = ik.solve(float(z))
        if err > 1e-6:
            raise ModelError(
                f"the feet cannot stay put with the trunk at {z:.4f} m (error {err:.2e} m)"
            )
        Q.append(q)
    Q = np.array(Q)
    Q[0] = q0
    return heights, Q


def time_optimal_stand_up(
    robot, *, end_height: float | None = None, samples: int = 61, gridpoints: int = 401
) -> StandUp:
    """Time-optimal rise along :func:`stance_path` under the joint velocity limits, the
    torque limits and a unilateral vertical contact force (see the module docstring)."""
    import pinocchio as pin
    import toppra
    import toppra.algorithm as algo
    from toppra import constraint

    if len(robot.contact_frames) != 1:
        raise ModelError("time_optimal_stand_up models one contact frame")
    heights, Q = stance_path(robot, end_height, samples=samples)
    s = heights - heights[0]
    path = toppra.SplineInterpolator(s, Q)
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.contact_frames[0])
    base = robot.meta.base_height_index
    act = robot.actuated_v_indices
    lim = robot.limits()
    nv = robot.nv

    def split(q, v, a):
        w = pin.rnea(model, data, q, v, a)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[2]
        fz = w[base] / J[base]
        return w[act] - J[act] * fz, fz

    def inv_dyn(q, v, a):
        tau, fz = split(q, v, a)
        out = np.zeros(nv)
        out[act] = tau
        out[base] = fz
        return out

    big = 1.0e9
    tau_lim = np.tile([-big, big], (nv, 1))
    tau_lim[act, 0], tau_lim[act, 1] = -lim["tau_max"], lim["tau_max"]
    tau_lim[base] = [0.0, big]
    vmax = np.where(np.isfinite(lim["v_max"]), lim["v_max"], big)
    vlim = np.stack([-vmax, vmax], axis=1)
    cons = [
        constraint.JointVelocityConstraint(vlim),
        constraint.JointTorqueConstraint(
            inv_dyn,
            tau_lim,
            np.zeros(nv),
            discretization_scheme=constraint.DiscretizationType.Collocation,
        ),
    ]
    grid = np.linspace(0.0, s[-1], gridpoints)
    inst = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise ModelError("toppra found no feasible parameterisation of the stand-up path")
    T = float(traj.duration)
    t = np.linspace(0.0, T, gridpoints)
    q, v, a = traj(t), traj(t, 1), traj(t, 2)
    tau, fz = zip(*(split(q[i], v[i], a[i]) for i in range(len(t))))
    tau, fz = np.array(tau), np.array(fz)
    dense = path(np.linspace(0.0, s[-1], 2001))
    length = np.abs(np.diff(dense[:, act], axis=0)).sum(axis=0)
    vb = float(np.max(length / lim["v_max"][act]))
    return StandUp(
        T,
        vb,
        float(heights[0]),
        float(heights[-1]),
        length,
        t,
        q,
        tau,
        fz,
        np.abs(tau).max(axis=0),
        np.abs(v[:, act]).max(axis=0),
    )

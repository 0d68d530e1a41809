"""Kinematic baselines with placo: the highest trunk height a stance posture reaches,
and inverse kinematics of the trunk height with the feet held.

Both use placo's :class:`KinematicsSolver` on the robot's URDF, with the floating base
of placo's model masked (cimp's robots carry their base as ordinary joints, e.g. HyL's
prismatic ``slider``) and placo's joint-limit constraints left on (its default). They
support robots whose joints are all 1-DoF and whose base-height coordinate
(``meta.base_height_index``) is a vertical translation, as HyL's is.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cimp.core.errors import ModelError

#: weight of a held contact point relative to the trunk-height task (soft tasks)
FOOT_WEIGHT = 1.0e6
#: trust radii (rad or m per solver step) of the successive stages of :func:`kinematic_limit`
TRUST_RADII = (0.02, 5.0e-3, 1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6)


@dataclass
class KinematicLimit:
    """Result of :func:`kinematic_limit`.

    Attributes
    ----------
    trunk_height : float
        Highest trunk-frame height (m) with the contact points on the surface.
    q : ndarray (nq,)
        The posture (pinocchio order), base height set so the contacts are exactly at
        ``surface_height``.
    foot : dict
        Contact frame -> world position (3,) at ``q``.
    surface_height, foot_x : float, float or None
        The problem solved (``foot_x`` None: the contact x was free).
    iterations : int
        placo solver steps taken.
    at_limits : list of str
        Joints at a position limit in ``q`` (within 1e-6).
    """

    trunk_height: float
    q: np.ndarray
    foot: dict
    surface_height: float
    foot_x: float | None
    iterations: int
    at_limits: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """JSON-friendly dictionary of the limit."""
        return {
            "trunk_height": self.trunk_height,
            "q": [float(x) for x in self.q],
            "foot": {k: [float(x) for x in v] for k, v in self.foot.items()},
            "surface_height": self.surface_height,
            "foot_x": self.foot_x,
            "iterations": self.iterations,
            "at_limits": list(self.at_limits),
        }


class PlacoModel:
    """placo's view of a cimp :class:`~cimp.core.robot.Robot`: a RobotWrapper and the map
    between cimp's ``q`` (pinocchio order) and placo's joints."""

    def __init__(self, robot):
        import placo

        self.robot = robot
        model = robot.model
        self.joints = list(model.names)[1:]
        for name, j in zip(self.joints, list(model.joints)[1:]):
            if j.nq != 1:
                raise ModelError(f"cimp.baseline needs 1-DoF joints; {name!r} has nq = {j.nq}")
        self.idx_q = [model.joints[model.getJointId(n)].idx_q for n in self.joints]
        self.wrapper = placo.RobotWrapper(str(robot.urdf_path()), placo.Flags.ignore_collisions)
        lim = robot.limits()
        # the robot's (possibly overridden) position limits, not only the URDF's
        for n, i in zip(self.joints, self.idx_q):
            lo, hi = lim["q_lower"][i], lim["q_upper"][i]
            if np.isfinite(lo) and np.isfinite(hi):
                self.wrapper.set_joint_limits(n, float(lo), float(hi))
        self.base = robot.meta.base_height_index
        self.trunk = robot.meta.trunk_frame

    def set_q(self, q) -> None:
        """Set the configuration ``q`` (nq,) of the placo robot and update its kinematics."""
        for n, i in zip(self.joints, self.idx_q):
            self.wrapper.set_joint(n, float(q[i]))
        self.wrapper.update_kinematics()

    def get_q(self) -> np.ndarray:
        """The configuration ``q`` (nq,) of the placo robot."""
        q = np.zeros(self.robot.nq)
        for n, i in zip(self.joints, self.idx_q):
            q[i] = self.wrapper.get_joint(n)
        return q

    def frame(self, name: str) -> np.ndarray:
        """World position (3,) of frame ``name`` at the current configuration."""
        return np.array(self.wrapper.get_T_world_frame(name)[:3, 3])

    def solver(self, trust_radius: float | None):
        """A fresh KinematicsSolver (floating base masked, joint limits on); with
        ``trust_radius`` every joint moves at most that much per step."""
        import placo

        s = placo.KinematicsSolver(self.wrapper)
        s.mask_fbase(True)
        s.enable_joint_limits(True)
        if trust_radius is not None:
            s.enable_velocity_limits(True)
            s.dt = 1.0
            self.set_trust_radius(trust_radius)
        return s

    def set_trust_radius(self, r: float) -> None:
        """Limit the step of each placo solve to ``r`` (rad or m)."""
        for n in self.joints:
            self.wrapper.set_velocity_limit(n, float(r))


def _contact_targets(robot, pm: PlacoModel, surface_height, foot_x):
    out = {}
    for f in robot.contact_frames:
        p = pm.frame(f)
        p[2] = surface_height
        if foot_x is not None:
            p[0] = foot_x
        out[f] = p
    return out


def kinematic_limit(
    robot,
    *,
    surface_height: float = 0.0,
    foot_x: float | None = None,
    q_start=None,
    tol: float = 1.0e-10,
    max_steps: int = 600,
) -> KinematicLimit:
    """Highest trunk height with every contact point on a horizontal surface, within the
    joint position limits, found with placo.

    The QP of each placo step pulls the trunk frame up (a soft position task on its
    height, target far above reach, weight 1) while holding every contact point on
    the surface (a soft position task, weight :data:`FOOT_WEIGHT`; on the world ``z``
    axis, and on ``x`` too when ``foot_x`` is given), under placo's joint-limit
    constraints. A trust region (placo's velocity limits with ``dt = 1``) bounds every
    step; it shrinks through :data:`TRUST_RADII` whenever the trunk height stops
    changing by more than ``tol``. The result's base height is then shifted so the
    contacts sit exactly on the surface (the base-height coordinate is a vertical
    translation, so this is exact); the remaining contact error is the horizontal one
    (about 2e-6 m on HyL's step tops, set by :data:`FOOT_WEIGHT`).

    Parameters
    ----------
    robot : Robot
    surface_height : float
        Height of the surface the contacts stand on (0: the ground; a step's top).
    foot_x : float, optional
        World x of the contact points (e.g. just inside a step's edge); None leaves it free.
    q_start : array, optional
        Starting posture (default: the robot's nominal posture).
    """
    pm = PlacoModel(robot)
    q0 = np.array(robot.nominal_q if q_start is None else q_start, float)
    pm.set_q(q0)
    targets = _contact_targets(robot, pm, surface_height, foot_x)
    solver = pm.solver(TRUST_RADII[0])
    for f, p in targets.items():
        t = solver.add_position_task(f, p)
        t.configure(f, "soft", FOOT_WEIGHT)
        t.mask.set_axises("z" if foot_x is None else "xz")
    up = solver.add_position_task(pm.trunk, pm.frame(pm.trunk) + np.array([0.0, 0.0, 10.0]))
    up.configure("trunk_up", "soft", 1.0)
    up.mask.set_axises("z")
    steps = 0
    for radius in TRUST_RADII:
        pm.set_trust_radius(radius)
        last = pm.frame(pm.trunk)[2]
        for _ in range(max_steps):
            solver.solve(True)
            pm.wrapper.update_kinematics()
            steps += 1
            z = pm.frame(pm.trunk)[2]
            if abs(z - last) < tol:
                break
            last = z
    q = pm.get_q()
    lowest = min(pm.frame(f)[2] for f in targets)
    q[pm.base] -= lowest - surface_height
    feet = {f: robot.frame_position(q, f) for f in targets}
    lim = robot.limits()
    at = [
        n
        for n, i in zip(pm.joints, pm.idx_q)
        if abs(q[i] - lim["q_lower"][i]) < 1e-6 or abs(q[i] - lim["q_upper"][i]) < 1e-6
    ]
    return KinematicLimit(robot.trunk_height(q), q, feet, surface_height, foot_x, steps, at)


class TrunkHeightIK:
    """Postures with the trunk at given heights and the contact points held at fixed
    world positions (placo, both tasks hard, joint limits on).

    :meth:`solve` starts from the last solution (or ``q_start``), so a sequence of
    nearby heights is a continuous path. A height the contacts cannot follow (beyond
    reach or against a joint limit) leaves a contact error, reported by :meth:`solve`.
    """

    def __init__(self, robot, feet: dict, q_start=None):
        self.robot = robot
        self.pm = PlacoModel(robot)
        self.pm.set_q(robot.nominal_q if q_start is None else q_start)
        self.feet = {f: np.asarray(p, float) for f, p in feet.items()}
        self.solver = self.pm.solver(None)
        axes = "".join(a for a in robot.meta.contact_axes if a in "xyz") or "xyz"
        for f, p in self.feet.items():
            t = self.solver.add_position_task(f, p)
            t.configure(f, "soft", FOOT_WEIGHT)
            t.mask.set_axises(axes)
        self.trunk_task = self.solver.add_position_task(self.pm.trunk, self.pm.frame(self.pm.trunk))
        self.trunk_task.configure("trunk", "hard", 1.0)
        self.trunk_task.mask.set_axises("z")

    def solve(self, height: float, *, steps: int = 50, tol: float = 1.0e-12):
        """``(q, error)``: the posture with the trunk at ``height`` and the largest contact
        position error (m)."""
        target = self.pm.frame(self.pm.trunk)
        target[2] = height
        self.trunk_task.target_world = target
        q_prev = self.pm.get_q()
        for _ in range(steps):
            self.solver.solve(True)
            self.pm.wrapper.update_kinematics()
            q = self.pm.get_q()
            if np.abs(q - q_prev).max() < tol:
                break
            q_prev = q
        err = max(float(np.linalg.norm(self.pm.frame(f) - p)) for f, p in self.feet.items())
        return self.pm.get_q(), err

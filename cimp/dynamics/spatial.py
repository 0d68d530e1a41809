"""Rigid-body algorithms as casadi SX expressions, built from a pinocchio ``Model``.

:class:`SymbolicModel` reads the kinematic tree, the joint placements and the body
inertias of a :class:`pinocchio.Model` once and then builds, on request, symbolic
expressions of the kinematics and dynamics (RNEA, CRBA, Jacobians, centroidal
quantities, configuration-space integration). The results agree with pinocchio's own
algorithms to rounding error; :func:`cimp.testing.check_symbolic_model` verifies this.

Conventions
-----------
* A placement ``(R, p)`` is a rotation ``R`` (3x3) and a translation ``p`` (3,) that
  map coordinates in a child frame to its parent (or the world): ``x = R @ x_c + p``.
* Spatial motion vectors are ``[linear; angular]`` (6,), spatial forces
  ``[force; torque]`` (6,), as in pinocchio. :meth:`SymbolicModel.rnea` runs in the
  joint frames, as pinocchio does: body inertias stay constants and a joint's
  transform is one axis rotation after a constant placement, which keeps the graph
  and, above all, its second derivatives small (the NLP's Lagrangian Hessian differentiates
  one RNEA per knot twice). The other algorithms express every spatial quantity in the
  world frame at the world origin, so forces of a subtree add up without transforms;
  :meth:`SymbolicModel.rnea_world` is inverse dynamics derived that way, kept as a
  second derivation for the tests.
* Joints: revolute and prismatic about/along a constant axis (aligned with x, y or z
  or unaligned), and the free-flyer, whose configuration is
  ``[x, y, z, qx, qy, qz, qw]`` (position and unit quaternion of the base in the
  world) and whose velocity is ``[linear; angular]`` expressed in the base frame.
  Fixed joints are merged by pinocchio into frames and inertias.
* Gravity is ``model.gravity``. Frame Jacobians are LOCAL_WORLD_ALIGNED: they map
  ``v`` to the velocity of the frame origin and the angular velocity of the frame,
  both in world axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from cimp.core.errors import ModelError

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
REVOLUTE_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
PRISMATIC_JOINTS = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
FREE_FLYER_JOINTS = ("JointModelFreeFlyer",)
SUPPORTED_JOINTS = REVOLUTE_JOINTS + PRISMATIC_JOINTS + FREE_FLYER_JOINTS

# Below this rotation angle (rad) the exp/log maps use their Taylor series, which
# are exact to ~1e-17 there; the closed forms would lose digits or divide by zero.
_SMALL_ANGLE = 1e-2


class UnsupportedJointError(ModelError, NotImplementedError):
    """The model contains a joint type that :class:`SymbolicModel` cannot handle."""


class UnknownFrameError(ModelError, LookupError):
    """A frame name is not in the model."""


# --------------------------------------------------------------------------------------
# Spatial algebra helpers. Placements are tuples (R, p); motions and forces are (6, k).
# --------------------------------------------------------------------------------------


def skew(w):
    """Cross-product matrix of a 3-vector: ``skew(w) @ x == cross(w, x)``."""
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]),
        ca.horzcat(w[2], 0, -w[0]),
        ca.horzcat(-w[1], w[0], 0),
    )


def compose(a, b):
    """Placement product ``a * b`` (``b`` expressed in ``a``'s frame)."""
    (ra, pa), (rb, pb) = a, b
    return ra @ rb, ra @ pb + pa


def act_motion(placement, m):
    """Express motion vectors ``m`` (6, k) given in the child frame in the parent frame."""
    r, p = placement
    w = r @ m[3:, :]
    return ca.vertcat(r @ m[:3, :] + skew(p) @ w, w)


def act_force(placement, f):
    """Express force vectors ``f`` (6, k) given in the child frame in the parent frame."""
    r, p = placement
    lin = r @ f[:3, :]
    return ca.vertcat(lin, r @ f[3:, :] + skew(p) @ lin)


def motion_cross(v, m):
    """Spatial cross product ``v x m`` of a motion ``v`` (6,) with motions ``m`` (6, k)."""
    lin, ang = skew(v[:3]), skew(v[3:])
    return ca.vertcat(ang @ m[:3, :] + lin @ m[3:, :], ang @ m[3:, :])


def force_cross(v, f):
    """Dual cross product ``v x* f`` of a motion ``v`` (6,) with forces ``f`` (6, k)."""
    lin, ang = skew(v[:3]), skew(v[3:])
    return ca.vertcat(ang @ f[:3, :], ang @ f[3:, :] + lin @ f[:3, :])


def spatial_inertia(mass, com, inertia_com):
    """6x6 spatial inertia about the origin of a body of ``mass`` with centre of mass
    ``com`` (3,) and rotational inertia ``inertia_com`` (3x3) about the centre of mass,
    all in the same frame."""
    c = skew(com)
    return ca.vertcat(
        ca.horzcat(mass * ca.DM.eye(3), -mass * c),
        ca.horzcat(mass * c, inertia_com - mass * (c @ c)),
    )


def axis_rotation(axis, angle):
    """Rotation matrix (3x3) of ``angle`` about the unit ``axis`` (numpy (3,))."""
    c, s = ca.cos(angle), ca.sin(angle)
    for k, unit in enumerate(_AXES.values()):
        if np.array_equal(axis, unit):  # exact pattern for the aligned axes
            i, j = (k + 1) % 3, (k + 2) % 3
            r = ca.SX.eye(3)
            r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
            return r
    a = ca.DM(axis)
    return c * ca.DM.eye(3) + s * skew(a) + (1 - c) * (a @ a.T)


def quat_to_rot(quat):
    """Rotation matrix of a unit quaternion ``[x, y, z, w]`` (Eigen's formula)."""
    x, y, z, w = quat[0], quat[1], quat[2], quat[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        ca.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        ca.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def quat_mul(a, b):
    """Hamilton product ``a * b`` of quaternions ``[x, y, z, w]``."""
    va, vb = a[:3], b[:3]
    return ca.vertcat(a[3] * vb + b[3] * va + ca.cross(va, vb), a[3] * b[3] - ca.dot(va, vb))


def quat_conj(quat):
    """Conjugate of a quaternion ``[x, y, z, w]``."""
    return ca.vertcat(-quat[:3], quat[3])


def _branch(small, x, series, closed_form):
    """``series(x)`` where ``small`` holds, else ``closed_form(x)``.

    The closed form is fed a harmless value (1) where ``small`` holds, so neither it
    nor its derivatives are evaluated at the singular point: both branches, and
    forward and reverse derivatives of any order, stay finite.
    """
    return ca.if_else(small, series(x), closed_form(ca.if_else(small, 1.0, x)))


def _angle_branch(t2, series, closed_form):
    """:func:`_branch` on the squared rotation angle ``t2``."""
    return _branch(t2 < _SMALL_ANGLE**2, t2, series, closed_form)


def quat_exp(w):
    """Unit quaternion ``[x, y, z, w]`` of the rotation vector ``w`` (3,)."""
    t2 = ca.dot(w, w)
    sinc_half = _angle_branch(
        t2, lambda x: 0.5 - x / 48 + x**2 / 3840, lambda x: ca.sin(ca.sqrt(x) / 2) / ca.sqrt(x)
    )
    cos_half = _angle_branch(t2, lambda x: 1 - x / 8 + x**2 / 384, lambda x: ca.cos(ca.sqrt(x) / 2))
    return ca.vertcat(sinc_half * w, cos_half)


def se3_exp(nu):
    """Exponential of a twist ``nu = [v; w]`` (6,): returns the quaternion of the
    rotation and the translation ``V(w) @ v``."""
    v, w = nu[:3], nu[3:]
    t2 = ca.dot(w, w)
    # (1 - cos t) / t^2 and (t - sin t) / t^3
    a = _angle_branch(
        t2, lambda x: 0.5 - x / 24 + x**2 / 720, lambda x: 2 * ca.sin(ca.sqrt(x) / 2) ** 2 / x
    )
    b = _angle_branch(
        t2,
        lambda x: 1 / 6 - x / 120 + x**2 / 5040,
        lambda x: (ca.sqrt(x) - ca.sin(ca.sqrt(x))) / (x * ca.sqrt(x)),
    )
    wxv = ca.cross(w, v)
    return quat_exp(w), v + a * wxv + b * ca.cross(w, wxv)


def se3_log(quat, trans):
    """Logarithm ``[v; w]`` (6,) of the placement given by a unit quaternion and a
    translation; the rotation angle is taken in ``[0, pi]``."""
    sign = ca.if_else(quat[3] < 0, -1, 1)
    qv, qw = sign * quat[:3], sign * quat[3]
    s2 = ca.dot(qv, qv)
    x2 = s2 / qw**2  # tan(t/2)^2, with t the rotation angle
    # t / sin(t/2) = 2 atan2(s, qw) / s, with s = |qv|
    ratio = _branch(
        x2 < _SMALL_ANGLE**2,
        s2,
        lambda _: 2 / qw * (1 - x2 / 3 + x2**2 / 5 - x2**3 / 7),
        lambda y: 2 * ca.atan2(ca.sqrt(y), qw) / ca.sqrt(y),
    )
    w = ratio * qv
    t2 = ratio**2 * s2
    # (1 - (t/2) cot(t/2)) / t^2
    beta = _angle_branch(
        t2,
        lambda x: 1 / 12 + x / 720 + x**2 / 30240,
        lambda x: 1 / x - ca.cos(ca.sqrt(x) / 2) / (2 * ca.sqrt(x) * ca.sin(ca.sqrt(x) / 2)),
    )
    wxp = ca.cross(w, trans)
    return ca.vertcat(trans - 0.5 * wxp + beta * ca.cross(w, wxp), w)


# Motions and forces as (linear, angular) pairs of 3-vectors, for the joint-frame RNEA:
# no 6-vector stacking, and constant operands stay numbers the graph folds away.


def _add(a, b):
    """Sum of two ``(lin, ang)`` pairs."""
    return a[0] + b[0], a[1] + b[1]


def _motion_inverse(placement, m):
    """A motion ``(lin, ang)`` given in the parent frame, expressed in the child frame of
    ``placement = (R, p)``: ``(R^T (lin - p x ang), R^T ang)``."""
    r, p = placement
    lin, ang = m
    return r.T @ (lin - ca.cross(p, ang)), r.T @ ang


def _force_act(placement, f):
    """A force ``(lin, ang)`` given in the child frame of ``placement = (R, p)``, expressed
    in the parent frame: ``(R lin, R ang + p x R lin)``."""
    r, p = placement
    lin = r @ f[0]
    return lin, r @ f[1] + ca.cross(p, lin)


def _motion_cross(v, m):
    """Spatial cross product ``v x m`` of two motions ``(lin, ang)``."""
    return ca.cross(v[1], m[0]) + ca.cross(v[0], m[1]), ca.cross(v[1], m[1])


def _force_cross(v, f):
    """Dual cross product ``v x* f`` of a motion and a force ``(lin, ang)``."""
    return ca.cross(v[1], f[0]), ca.cross(v[1], f[1]) + ca.cross(v[0], f[0])


def _inertia_times(inertia, m):
    """A body's spatial inertia ``(mass, com, I_com)`` (its own frame) applied to a motion
    ``(lin, ang)``: the momentum ``(mass (lin - com x ang), I_com ang + com x lin')``."""
    mass, com, rot = inertia
    lin = mass * (m[0] - ca.cross(com, m[1]))
    return lin, rot @ m[1] + ca.cross(com, lin)


def _joint_motion(joint, qd):
    """``S qd`` of a joint as a motion ``(lin, ang)`` in its child frame."""
    if joint.kind == "free_flyer":
        return qd[:3], qd[3:6]
    e = ca.DM(joint.axis) * qd[0]
    zero = ca.SX.zeros(3)
    return (zero, e) if joint.kind == "revolute" else (e, zero)


def _joint_force(joint, f):
    """``S^T f`` of a joint, as a list of its ``nv`` entries."""
    if joint.kind == "free_flyer":
        return [f[0][k] for k in range(3)] + [f[1][k] for k in range(3)]
    e = ca.DM(joint.axis)
    return [ca.dot(e, f[1] if joint.kind == "revolute" else f[0])]


# --------------------------------------------------------------------------------------
# The model
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Joint:
    """What the algorithms need of one joint of the tree (numeric constants)."""

    name: str
    kind: str  # "revolute", "prismatic" or "free_flyer"
    axis: np.ndarray | None
    parent: int
    placement: tuple  # (R DM 3x3, p DM 3) of the joint frame in the parent joint frame
    qs: slice
    vs: slice
    subspace: ca.DM  # (6, nv) motion subspace in the joint's child frame
    mass: float
    lever: ca.DM  # (3,) centre of mass in the joint frame
    inertia: ca.DM  # (3, 3) rotational inertia about the centre of mass, joint axes

    def transform(self, qj):
        """Placement of the joint's child frame in the joint frame, for ``q[self.qs]``."""
        if self.kind == "revolute":
            return axis_rotation(self.axis, qj[0]), ca.SX.zeros(3)
        if self.kind == "prismatic":
            return ca.SX.eye(3), ca.DM(self.axis) * qj[0]
        return quat_to_rot(qj[3:7]), qj[:3]


def _parse_joint(model: pin.Model, i: int) -> _Joint:
    jm = model.joints[i]
    short = jm.shortname()
    name = model.names[i]
    if short in REVOLUTE_JOINTS or short in PRISMATIC_JOINTS:
        kind = "revolute" if short in REVOLUTE_JOINTS else "prismatic"
        if short.endswith("Unaligned"):
            axis = np.asarray(jm.extract().axis, dtype=float).reshape(3)
            axis = axis / np.linalg.norm(axis)
        else:
            axis = np.array(_AXES[short[-1]])
        subspace = np.concatenate(
            [np.zeros(3), axis] if kind == "revolute" else [axis, np.zeros(3)]
        )
        subspace = ca.DM(subspace)
    elif short in FREE_FLYER_JOINTS:
        kind, axis, subspace = "free_flyer", None, ca.DM.eye(6)
    else:
        raise UnsupportedJointError(
            f"joint {name!r} (id {i}) has type {short}, which cimp's symbolic dynamics does not "
            f"support; supported joint types: {', '.join(SUPPORTED_JOINTS)}"
        )
    placement = model.jointPlacements[i]
    inertia = model.inertias[i]
    return _Joint(
        name=name,
        kind=kind,
        axis=axis,
        parent=int(model.parents[i]),
        placement=(ca.DM(placement.rotation), ca.DM(placement.translation)),
        qs=slice(jm.idx_q, jm.idx_q + jm.nq),
        vs=slice(jm.idx_v, jm.idx_v + jm.nv),
        subspace=subspace,
        mass=float(inertia.mass),
        lever=ca.DM(inertia.lever),
        inertia=ca.DM(inertia.inertia),
    )


def _vector(x, n: int, what: str):
    """``x`` as a casadi column (n, 1); numbers become SX constants."""
    if isinstance(x, ca.MX):
        raise TypeError(
            f"{what}: SymbolicModel builds SX expressions; build them from SX symbols, wrap "
            "them in a casadi.Function and call that Function with MX arguments"
        )
    if not isinstance(x, ca.SX):
        x = ca.SX(ca.DM(np.asarray(x, dtype=float).reshape(-1)))
    if x.shape == (1, n) and n != 1:
        x = x.T
    if x.shape != (n, 1):
        raise ValueError(f"{what} must have {n} entries, got shape {x.shape}")
    return x


class SymbolicModel:
    """Casadi SX rigid-body algorithms built once from a pinocchio Model.

    Parameters
    ----------
    model : pinocchio.Model
        Kinematic tree whose joints are all of the types in ``SUPPORTED_JOINTS``.

    Attributes
    ----------
    model : pinocchio.Model
        The model the expressions are built from.
    nq, nv : int
        Sizes of the configuration and velocity vectors.

    Raises
    ------
    UnsupportedJointError
        (a ``NotImplementedError``) naming the first joint of an unsupported type.

    Notes
    -----
    Every method builds new expressions from its inputs, which may be casadi SX or
    numbers (array-likes, converted to SX constants). Wrap the results in a
    ``casadi.Function`` to evaluate them repeatedly or to call them with MX.
    """

    def __init__(self, model: pin.Model):
        self.model = model
        self.nq = int(model.nq)
        self.nv = int(model.nv)
        self._joints = [None] + [_parse_joint(model, i) for i in range(1, model.njoints)]
        self._gravity = ca.DM(np.asarray(model.gravity.vector, dtype=float))
        self._total_mass = sum(j.mass for j in self._joints[1:])
        #: mass of the subtree below each joint (index 0: the whole robot)
        self._subtree_mass = [0.0] + [j.mass for j in self._joints[1:]]
        for i in range(len(self._joints) - 1, 0, -1):
            self._subtree_mass[self._joints[i].parent] += self._subtree_mass[i]

    # ----------------------------------------------------------------- kinematics

    def forward_kinematics(self, q):
        """World placements of all joints.

        Parameters
        ----------
        q : (nq,) configuration.

        Returns
        -------
        list of (R, p)
            ``R`` (3x3 SX) and ``p`` (3, SX) of each joint frame in the world, indexed
            by joint id; entry 0 is the universe (identity).
        """
        q = _vector(q, self.nq, "q")
        placements = [(ca.SX.eye(3), ca.SX.zeros(3))]
        for joint in self._joints[1:]:
            local = compose(joint.placement, joint.transform(q[joint.qs]))
            placements.append(compose(placements[joint.parent], local))
        return placements

    def _frame(self, frame_name: str):
        if not self.model.existFrame(frame_name):
            names = ", ".join(f.name for f in self.model.frames)
            raise UnknownFrameError(
                f"frame {frame_name!r} is not in model {self.model.name!r}; frames: {names}"
            )
        return self.model.frames[self.model.getFrameId(frame_name)]

    def _frame_placement(self, placements, frame):
        m = frame.placement
        return compose(placements[frame.parentJoint], (ca.DM(m.rotation), ca.DM(m.translation)))

    def _subspaces(self, placements):
        """World motion subspaces (6, nv_i) of the joints, indexed by joint id."""
        return [None] + [
            act_motion(placements[i], j.subspace) for i, j in enumerate(self._joints) if i > 0
        ]

    def _inertias(self, placements):
        """World spatial inertias (6x6, about the world origin), indexed by joint id."""
        out = [None]
        for i, joint in enumerate(self._joints[1:], start=1):
            r, p = placements[i]
            out.append(spatial_inertia(joint.mass, r @ joint.lever + p, r @ joint.inertia @ r.T))
        return out

    def frame_placement(self, q, frame_name: str):
        """World placement ``(R (3x3), p (3,))`` of frame ``frame_name`` at ``q`` (nq,)."""
        return self._frame_placement(self.forward_kinematics(q), self._frame(frame_name))

    def frame_jacobian(self, q, frame_name: str):
        """LOCAL_WORLD_ALIGNED Jacobian (6, nv) of a frame at ``q`` (nq,).

        Rows are the linear velocity of the frame origin and the angular velocity of
        the frame, both in world axes, as ``pinocchio.getFrameJacobian(...,
        pinocchio.LOCAL_WORLD_ALIGNED)``.
        """
        frame = self._frame(frame_name)
        placements = self.forward_kinematics(q)
        subspaces = self._subspaces(placements)
        jac = ca.SX.zeros(6, self.nv)
        i = frame.parentJoint
        while i > 0:
            jac[:, self._joints[i].vs] = subspaces[i]
            i = self._joints[i].parent
        _, p = self._frame_placement(placements, frame)
        return ca.densify(ca.vertcat(jac[:3, :] - skew(p) @ jac[3:, :], jac[3:, :]))

    def frame_velocity(self, q, v, frame_name: str):
        """Linear velocity (3,) of the origin of a frame, in world axes, at ``q`` (nq,),
        ``v`` (nv,)."""
        v = _vector(v, self.nv, "v")
        return self.frame_jacobian(q, frame_name)[:3, :] @ v

    # ----------------------------------------------------------------- dynamics

    def rnea(self, q, v, a, f_ext=None):
        """Inverse dynamics ``M(q) a + c(q, v) - sum_f J_f(q)^T f`` (nv,), gravity included.

        Parameters
        ----------
        q : (nq,) configuration.
        v, a : (nv,) velocity and acceleration.
        f_ext : dict of str to (3,), optional
            External forces, by frame name: a force in world axes applied at the frame
            origin (``J_f`` is the linear part of the frame's Jacobian). Forces on
            frames fixed to the universe have no effect.

        Notes
        -----
        Featherstone's recursion in the joint frames, as pinocchio runs it: velocities,
        accelerations and forces are expressed in each joint's own frame, so the body
        inertias are constants, a joint's transform is one axis rotation after a
        constant placement, and a revolute joint's motion subspace picks one
        component. (Expressed in the world frame, every body inertia becomes a
        rotated 6x6 matrix of the configuration, and the graph and its Hessian grow
        several times; see :meth:`rnea_world`.)
        """
        q = _vector(q, self.nq, "q")
        v, a = _vector(v, self.nv, "v"), _vector(a, self.nv, "a")
        joints, n = self._joints, len(self._joints)
        local = self._local_placements(q)
        world_rot = [ca.SX.eye(3)] + [None] * (n - 1)  # only what external forces need
        external = [None] * n
        for name, force in (f_ext or {}).items():
            frame = self._frame(name)
            i = frame.parentJoint
            if i == 0:
                continue
            force = _vector(force, 3, f"external force on {name!r}")
            fl = self._world_rotation(i, local, world_rot).T @ force
            wrench = (fl, ca.cross(ca.DM(frame.placement.translation), fl))
            external[i] = wrench if external[i] is None else _add(external[i], wrench)
        vel, joint_vel = self._velocities(local, v)
        gravity = np.asarray(self.model.gravity.vector, dtype=float)
        acc = [(ca.SX(ca.DM(-gravity[:3])), ca.SX(ca.DM(-gravity[3:])))] + [None] * (n - 1)
        forces = [None] * n
        for i, joint in enumerate(joints[1:], start=1):
            vi = vel[i]
            ap = _motion_inverse(local[i], acc[joint.parent])
            acc[i] = _add(
                _add(ap, _joint_motion(joint, a[joint.vs])), _motion_cross(vi, joint_vel[i])
            )
            inertia = (joint.mass, joint.lever, joint.inertia)
            fi = _add(
                _inertia_times(inertia, acc[i]), _force_cross(vi, _inertia_times(inertia, vi))
            )
            if external[i] is not None:
                fi = (fi[0] - external[i][0], fi[1] - external[i][1])
            forces[i] = fi
        tau = [None] * self.nv
        for i in range(n - 1, 0, -1):
            joint = joints[i]
            fi = forces[i]
            for k, value in zip(range(joint.vs.start, joint.vs.stop), _joint_force(joint, fi)):
                tau[k] = value
            if joint.parent > 0:
                forces[joint.parent] = _add(forces[joint.parent], _force_act(local[i], fi))
        return ca.densify(ca.vertcat(*tau))

    def _velocities(self, local, v):
        """Spatial velocity ``(lin, ang)`` of every joint frame in its own frame, and each
        joint's own ``S qd``, by the joint-frame recursion (index 0: the universe)."""
        zero = ca.SX.zeros(3)
        vel, joint_vel = [(zero, zero)] + [None] * (len(local) - 1), [None] * len(local)
        for i, joint in enumerate(self._joints[1:], start=1):
            joint_vel[i] = _joint_motion(joint, v[joint.vs])
            vel[i] = _add(_motion_inverse(local[i], vel[joint.parent]), joint_vel[i])
        return vel, joint_vel

    def _world_rotation(self, i, local, world_rot):
        """World rotation of joint frame ``i`` (memoized in ``world_rot``)."""
        if world_rot[i] is None:
            parent = self._joints[i].parent
            world_rot[i] = self._world_rotation(parent, local, world_rot) @ local[i][0]
        return world_rot[i]

    def rnea_world(self, q, v, a, f_ext=None):
        """:meth:`rnea` computed with every quantity in the world frame (the same values;
        a larger graph, kept as a second derivation for the tests)."""
        v, a = _vector(v, self.nv, "v"), _vector(a, self.nv, "a")
        placements = self.forward_kinematics(q)
        subspaces = self._subspaces(placements)
        inertias = self._inertias(placements)
        external = {}
        for name, force in (f_ext or {}).items():
            frame = self._frame(name)
            if frame.parentJoint > 0:
                force = _vector(force, 3, f"external force on {name!r}")
                _, p = self._frame_placement(placements, frame)
                wrench = ca.vertcat(force, ca.cross(p, force))
                external[frame.parentJoint] = external.get(frame.parentJoint, 0) + wrench

        n = len(self._joints)
        vel, acc, forces = [ca.SX.zeros(6)] * n, [-self._gravity] * n, [None] * n
        for i, joint in enumerate(self._joints[1:], start=1):
            s = subspaces[i]
            vj = s @ v[joint.vs]
            vel[i] = vel[joint.parent] + vj
            acc[i] = acc[joint.parent] + s @ a[joint.vs] + motion_cross(vel[i], vj)
            inertia = inertias[i]
            forces[i] = (
                inertia @ acc[i] + force_cross(vel[i], inertia @ vel[i]) - external.get(i, 0)
            )
        tau = ca.SX.zeros(self.nv)
        for i in range(n - 1, 0, -1):
            joint = self._joints[i]
            tau[joint.vs] = subspaces[i].T @ forces[i]
            if joint.parent > 0:
                forces[joint.parent] = forces[joint.parent] + forces[i]
        return ca.densify(tau)

    def _composite(self, placements):
        """World subspaces and the composite-inertia columns ``Ic_i S_i`` (6, nv_i)."""
        subspaces = self._subspaces(placements)
        composite = self._inertias(placements)
        for i in range(len(self._joints) - 1, 0, -1):
            parent = self._joints[i].parent
            if parent > 0:
                composite[parent] = composite[parent] + composite[i]
        return subspaces, [None] + [
            composite[i] @ subspaces[i] for i in range(1, len(self._joints))
        ]

    def mass_matrix(self, q):
        """Joint-space inertia matrix ``M(q)`` (nv, nv), symmetric (CRBA)."""
        subspaces, columns = self._composite(self.forward_kinematics(q))
        mass = ca.SX.zeros(self.nv, self.nv)
        for i in range(1, len(self._joints)):
            vi = self._joints[i].vs
            j = i
            while j > 0:
                vj = self._joints[j].vs
                mass[vj, vi] = subspaces[j].T @ columns[i]  # ancestors come first: upper blocks
                j = self._joints[j].parent
        return ca.densify(ca.triu(mass) + ca.triu(mass, False).T)

    def nonlinear_effects(self, q, v):
        """Coriolis, centrifugal and gravity terms ``c(q, v)`` (nv,)."""
        return self.rnea(q, v, np.zeros(self.nv))

    def gravity(self, q):
        """Generalized gravity ``g(q)`` (nv,)."""
        return self.rnea(q, np.zeros(self.nv), np.zeros(self.nv))

    # ----------------------------------------------------------------- centroidal

    def com(self, q):
        """Centre of mass (3,) of the whole robot, world frame."""
        q = _vector(q, self.nq, "q")
        return self._first_moment(self._local_placements(q)) / self._total_mass

    def _local_placements(self, q):
        """Placement ``(R, p)`` of every joint frame in its parent joint frame."""
        return [None] + [compose(j.placement, j.transform(q[j.qs])) for j in self._joints[1:]]

    def _first_moment(self, local):
        """``sum_i m_i c_i`` (3,) in world axes, accumulated from the leaves in the joint
        frames (each subtree's moment moved once into its parent's frame)."""
        joints, n = self._joints, len(self._joints)
        subtree = self._subtree_mass
        moment = [None] + [ca.SX(j.mass * j.lever) for j in joints[1:]]
        total = ca.SX.zeros(3)
        for i in range(n - 1, 0, -1):
            r, p = local[i]
            moved = r @ moment[i] + subtree[i] * p
            parent = joints[i].parent
            if parent > 0:
                moment[parent] = moment[parent] + moved
            else:
                total = total + moved
        return total

    def _com(self, placements):
        total = ca.SX.zeros(3)
        for i, joint in enumerate(self._joints[1:], start=1):
            r, p = placements[i]
            total = total + joint.mass * (r @ joint.lever + p)
        return total / self._total_mass

    def centroidal_map(self, q):
        """Centroidal momentum matrix ``A_G(q)`` (6, nv).

        Maps ``v`` to ``[linear; angular]`` momentum about the centre of mass in world
        axes, as ``pinocchio.computeCentroidalMap``.
        """
        placements = self.forward_kinematics(q)
        _, columns = self._composite(placements)
        origin = ca.SX.zeros(6, self.nv)  # momentum about the world origin
        for i, joint in enumerate(self._joints[1:], start=1):
            origin[:, joint.vs] = columns[i]
        lin, ang = origin[:3, :], origin[3:, :]
        return ca.densify(ca.vertcat(lin, ang - skew(self._com(placements)) @ lin))

    def centroidal_momentum(self, q, v):
        """Centroidal momentum ``[linear; angular]`` (6,) about the CoM, world axes
        (``centroidal_map(q) @ v``).

        Computed without the map: body velocities by the joint-frame recursion of
        :meth:`rnea`, each body's momentum ``I_i v_i`` with its constant inertia, summed
        from the leaves into the world, then moved to the centre of mass. The graph, and
        above all its second derivatives, are a fraction of those of the map times ``v``.
        """
        q, v = _vector(q, self.nq, "q"), _vector(v, self.nv, "v")
        joints, n = self._joints, len(self._joints)
        local = self._local_placements(q)
        vel, _ = self._velocities(local, v)
        momentum = [None] + [
            _inertia_times((j.mass, j.lever, j.inertia), vel[i])
            for i, j in enumerate(joints[1:], start=1)
        ]
        total = (ca.SX.zeros(3), ca.SX.zeros(3))
        for i in range(n - 1, 0, -1):
            moved = _force_act(local[i], momentum[i])
            parent = joints[i].parent
            if parent > 0:
                momentum[parent] = _add(momentum[parent], moved)
            else:
                total = _add(total, moved)
        lin, ang = total
        com = self._first_moment(local) / self._total_mass
        return ca.densify(ca.vertcat(lin, ang - ca.cross(com, lin)))

    # ----------------------------------------------------------------- configuration space

    def integrate(self, q, dv):
        """Configuration reached from ``q`` (nq,) by the tangent step ``dv`` (nv,).

        As ``pinocchio.integrate``: ``q + dv`` for revolute and prismatic joints; for
        the free-flyer the base placement is multiplied on the right by the SE(3)
        exponential of the local twist ``dv``, the quaternion kept on the side of the
        initial one and normalized to first order.
        """
        q, dv = _vector(q, self.nq, "q"), _vector(dv, self.nv, "dv")
        out = []
        for joint in self._joints[1:]:
            qj, dj = q[joint.qs], dv[joint.vs]
            if joint.kind != "free_flyer":
                out.append(qj + dj)
                continue
            quat0 = qj[3:7]
            step_quat, step_trans = se3_exp(dj)
            quat = quat_mul(quat0, step_quat)
            quat = ca.if_else(step_quat[3] < 0, -quat, quat)
            quat = quat * (3 - ca.dot(quat, quat)) / 2
            out += [qj[:3] + quat_to_rot(quat0) @ step_trans, quat]
        return ca.densify(ca.vertcat(*out))

    def difference(self, q0, q1):
        """Tangent step (nv,) that takes ``q0`` to ``q1`` (both (nq,)).

        As ``pinocchio.difference``: ``q1 - q0`` for revolute and prismatic joints, the
        SE(3) logarithm of ``M0^-1 M1`` (local twist) for the free-flyer.
        """
        q0, q1 = _vector(q0, self.nq, "q0"), _vector(q1, self.nq, "q1")
        out = []
        for joint in self._joints[1:]:
            a, b = q0[joint.qs], q1[joint.qs]
            if joint.kind != "free_flyer":
                out.append(b - a)
                continue
            rel_quat = quat_mul(quat_conj(a[3:7]), b[3:7])
            rel_trans = quat_to_rot(a[3:7]).T @ (b[:3] - a[:3])
            out.append(se3_log(rel_quat, rel_trans))
        return ca.densify(ca.vertcat(*out))

    def neutral(self) -> np.ndarray:
        """Neutral configuration (nq,) as a numpy array (``pinocchio.neutral``)."""
        return np.asarray(pin.neutral(self.model), dtype=float).copy()

"""Numeric robot helpers on pinocchio's own algorithms (no casadi): world contact forces
as pinocchio external forces, the static weight split, inverse-dynamics torques.

These are the one place where a world-frame force at a contact point becomes a force in
a joint's local frame, and where the robot's weight is shared over its contacts; the
warm starts, the independent check, the conformance suite and the baselines use them.
"""

from __future__ import annotations

import numpy as np


def external_forces(model, data, forces: dict, *, positions: dict | None = None) -> list:
    """Pinocchio external forces (one ``pin.Force`` per joint, joint-local) of world forces.

    Parameters
    ----------
    model, data : pinocchio.Model, pinocchio.Data
        ``data`` holds forward kinematics of the current configuration
        (``framesForwardKinematics``).
    forces : dict
        Frame name -> world-frame force (3,) in N acting at the frame origin.
    positions : dict, optional
        Frame name -> world point (3,) where the force acts, instead of the frame origin.
    """
    import pinocchio as pin

    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for frame, f in forces.items():
        fid = model.getFrameId(frame)
        p = (
            np.asarray(positions[frame], float)
            if positions is not None
            else np.array(data.oMf[fid].translation)
        )
        f = np.asarray(f, float)
        joint = model.frames[fid].parentJoint
        fext[joint] = fext[joint] + data.oMi[joint].actInv(pin.Force(f, np.cross(p, f)))
    return fext


def even_stance_forces(robot) -> np.ndarray:
    """World forces (3, n_contacts) in N carrying the robot's weight evenly over its
    contact frames (vertical, ``robot.contact_frames`` order)."""
    nc = len(robot.contact_frames)
    f = np.zeros((3, nc))
    f[2, :] = robot.weight / nc
    return f


def inverse_dynamics_torques(robot, plan) -> np.ndarray:
    """Least-squares joint torques (N+1, nu) of a plan from pinocchio's RNEA.

    Backward-Euler accelerations ``(v[k] - v[k-1]) / h`` (zero at knot 0) and the plan's
    contact forces as external forces at the contact frames; the actuated rows of the
    generalized force are the torques (the unactuated rows are what the plan leaves
    unbalanced).
    """
    import pinocchio as pin

    model, data = robot.model, robot.model.createData()
    out = np.zeros((plan.N + 1, robot.nu))
    for k in range(plan.N + 1):
        a = (plan.v[k] - plan.v[k - 1]) / plan.h if k > 0 else np.zeros(robot.nv)
        pin.framesForwardKinematics(model, data, plan.q[k])
        fext = external_forces(model, data, {f: c.force[k] for f, c in plan.contacts.items()})
        tau = pin.rnea(model, data, plan.q[k], plan.v[k], a, fext)
        out[k] = np.linalg.lstsq(robot.actuation.T, tau, rcond=None)[0]
    return out

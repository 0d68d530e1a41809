"""Full rigid-body dynamics: ``M(q) a + c(q, v) = S^T tau + sum_j J_j(q)^T f_j``."""

from __future__ import annotations

import casadi as ca
import numpy as np

from cimp.core.component import Positive
from cimp.core.dynamics import BlockSpec, Defect, DynamicsModel
from cimp.dynamics.numeric import even_stance_forces
from cimp.dynamics.symbolic import symbolic_robot


class FullDynamics(DynamicsModel):
    """Full dynamics (the paper's eq. 2) through one RNEA pass per knot.

    State ``q`` (nq), ``v`` (nv); control ``tau`` (nu, scaled by 1/100). Defects:

    * ``kinematics``: ``dq - dt v = 0`` (m, rad);
    * ``dynamics``: ``(ID(q, v, dv / dt, f) - S^T tau) / (m g) = 0``, with the contact
      forces entering the RNEA as external forces, so the mass matrix is never formed;
    * ``quaternion`` (free-flying base only, :func:`quaternion_defects`): ``|quat|^2 - 1 =
      0``. The manifold difference is blind to the quaternion's scale, so without this
      row its norm is a free direction of the NLP (and the kinematics built on it, which
      assume a unit quaternion, go wrong).
    """

    class Config(DynamicsModel.Config):
        torque_scale: Positive = 100.0
        """NLP scale of the torques (N m per NLP unit)."""

    def state_blocks(self, robot):
        lim = robot.limits()
        return [
            BlockSpec("q", robot.nq, lim["q_lower"], lim["q_upper"], 1.0, robot_q_labels(robot)),
            BlockSpec("v", robot.nv, -lim["v_max"], lim["v_max"], 1.0, robot.joint_names_v),
        ]

    def control_blocks(self, robot):
        tmax = robot.limits()["tau_max"]
        return [
            BlockSpec(
                "tau",
                robot.nu,
                -tmax,
                tmax,
                self.config.torque_scale,
                list(robot.meta.actuated_joints),
            )
        ]

    def create_data(self, robot):
        """The robot's :class:`~cimp.dynamics.symbolic.SymbolicRobot` (shared per robot)."""
        return symbolic_robot(robot)

    def velocity(self, x, u):
        """``v`` is a state block."""
        return x["v"]

    def torques(self, u):
        """``tau`` is a control block."""
        return u["tau"]

    def defects(self, robot, x, dx, dt, u, forces):
        sym = symbolic_robot(robot)
        f = ca.horzcat(*[forces[name] for name in robot.contact_frames])
        tau_id = sym.rnea(x["q"], x["v"], dx["v"] / dt, f)
        S = ca.DM(robot.actuation)
        return quaternion_defects(robot, x["q"]) + [
            Defect("kinematics", dx["q"] - dt * x["v"], 1.0, robot.joint_names_v),
            Defect(
                "dynamics",
                tau_id - S.T @ u["tau"],
                robot.weight,
                robot.joint_names_v,
                hint="the dynamics cannot be met within the torque limits: the motion needs more "
                "effort than robot.params.effort_limits allow, or the goal is beyond reach.",
            ),
        ]

    def knot_defects(self, robot, x):
        """The unit quaternion of a free-flying base (:func:`quaternion_defects`)."""
        return quaternion_defects(robot, x["q"])

    def initial_values(self, robot, q, v):
        sym = symbolic_robot(robot)
        # Torques holding the posture with the weight carried evenly by the contacts.
        f = even_stance_forces(robot)
        tau_id = np.array(sym.rnea(q, v, np.zeros(robot.nv), f)).reshape(-1)
        return {
            "q": np.asarray(q, float),
            "v": np.asarray(v, float),
            "tau": robot.actuation @ tau_id,
        }


def quaternion_defects(robot, q) -> list[Defect]:
    """``|quat|^2 - 1 = 0`` for a free-flying base (``q[3:7]``, pinocchio's layout); none
    for other robots."""
    if robot.root_joint != "free_flyer":
        return []
    return [Defect("quaternion", ca.sumsqr(q[3:7]) - 1.0, 1.0, ["norm"])]


def robot_q_labels(robot) -> list[str] | None:
    """Per-coordinate labels of ``q`` (joint names when every joint has one coordinate)."""
    return robot.joint_names if robot.nq == robot.nv else None

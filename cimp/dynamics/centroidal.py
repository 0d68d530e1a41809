"""Centroidal dynamics (Orin 2013; the paper's eq. 1 and its transcription, eq. 5-9).

``m r'' = sum_j f_j + m g`` and ``dH/dt = sum_j (x_j - r) x f_j`` with ``r = com(q)`` and
``H = A_ang(q) v`` (the angular rows of the centroidal momentum matrix). Only the rows
along the robot's free base directions (``base_axes`` in its metadata) are dynamics:
a rail-mounted leg (HyL, ``base_axes: [z]``) keeps the vertical linear row only, since
the rail supplies the other force and moment components.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from cimp.core.dynamics import BlockSpec, Defect, DynamicsModel
from cimp.dynamics.full import quaternion_defects, robot_q_labels
from cimp.dynamics.symbolic import symbolic_robot

LINEAR = {"x": 0, "y": 1, "z": 2}
ANGULAR = {"rx": 0, "ry": 1, "rz": 2}


def _axes(robot):
    lin = [LINEAR[a] for a in robot.meta.base_axes if a in LINEAR]
    ang = [ANGULAR[a] for a in robot.meta.base_axes if a in ANGULAR]
    return lin, ang


class CentroidalDynamics(DynamicsModel):
    """Centroidal dynamics with the joint motion as a kinematic control.

    State ``q`` (nq), ``com`` and ``com_vel`` (one entry per free linear base axis),
    ``ang_mom`` (one per free angular axis); control ``v`` (nv). Joint torques are not
    modelled (the "dynamic relaxation" of the paper's first phase); joint position and
    velocity limits are kept. Defects per knot:

    * ``kinematics``: ``dq - dt v = 0``;
    * ``com_kinematics``: ``d r - dt r' = 0``;
    * ``linear_momentum``: ``(m d r' / dt - sum f - m g) / (m g) = 0``;
    * ``angular_momentum``: ``(d H / dt - sum (x_j - r) x f_j) / (m g) = 0``;

    path rows ``com_position``: ``r - com(q) = 0`` and ``angular_map``: ``H - A_ang(q) v = 0``.
    """

    class Config(DynamicsModel.Config):
        pass

    def state_blocks(self, robot):
        lim = robot.limits()
        lin, ang = _axes(robot)
        blocks = [
            BlockSpec("q", robot.nq, lim["q_lower"], lim["q_upper"], 1.0, robot_q_labels(robot))
        ]
        names = "xyz"
        if lin:
            blocks.append(BlockSpec("com", len(lin), labels=[names[i] for i in lin]))
            blocks.append(BlockSpec("com_vel", len(lin), labels=[names[i] for i in lin]))
        if ang:
            blocks.append(BlockSpec("ang_mom", len(ang), labels=[names[i] for i in ang]))
        return blocks

    def control_blocks(self, robot):
        vmax = robot.limits()["v_max"]
        return [BlockSpec("v", robot.nv, -vmax, vmax, 1.0, robot.joint_names_v)]

    def create_data(self, robot):
        """The robot's :class:`~cimp.dynamics.symbolic.SymbolicRobot` (shared per robot)."""
        return symbolic_robot(robot)

    def velocity(self, x, u):
        """``v`` is a control block (the joint motion drives the centroidal state)."""
        return u["v"]

    def defects(self, robot, x, dx, dt, u, forces):
        sym = symbolic_robot(robot)
        lin, ang = _axes(robot)
        g = ca.DM(np.array(robot.model.gravity.linear))
        out = [Defect("kinematics", dx["q"] - dt * u["v"], 1.0, robot.joint_names_v)]
        out += quaternion_defects(robot, x["q"])
        ftot = sum((forces[c] for c in robot.contact_frames), ca.SX.zeros(3))
        if lin:
            out.append(Defect("com_kinematics", dx["com"] - dt * x["com_vel"]))
            rate = robot.mass * dx["com_vel"] / dt - (ftot + robot.mass * g)[lin]
            out.append(
                Defect(
                    "linear_momentum",
                    rate,
                    robot.weight,
                    hint="the contact forces cannot move the centre of mass as asked: raise "
                    "contact.params.max_normal_force or lower the goal.",
                )
            )
        if ang:
            r = sym.com(x["q"])
            pts = sym.contact_points(x["q"])
            moment = sum(
                (ca.cross(pts[:, i] - r, forces[c]) for i, c in enumerate(robot.contact_frames)),
                ca.SX.zeros(3),
            )
            out.append(Defect("angular_momentum", dx["ang_mom"] / dt - moment[ang], robot.weight))
        return out

    def path(self, robot, x, u):
        sym = symbolic_robot(robot)
        lin, ang = _axes(robot)
        out = []
        if lin:
            out.append(Defect("com_position", x["com"] - sym.com(x["q"])[lin]))
        if ang:
            h = sym.centroidal_momentum(x["q"], u["v"])
            out.append(Defect("angular_map", x["ang_mom"] - h[3:][ang]))
        return out

    def knot_defects(self, robot, x):
        """The unit quaternion of a free-flying base (:func:`quaternion_defects`)."""
        return quaternion_defects(robot, x["q"])

    def initial_values(self, robot, q, v):
        sym = symbolic_robot(robot)
        lin, ang = _axes(robot)
        A = np.array(sym.centroidal_map(q))
        vals = {"q": np.asarray(q, float), "v": np.asarray(v, float)}
        if lin:
            vals["com"] = np.array(sym.com(q)).reshape(-1)[lin]
            vals["com_vel"] = (A[:3] @ v / robot.mass)[lin]
        if ang:
            vals["ang_mom"] = (A[3:] @ v)[ang]
        return vals

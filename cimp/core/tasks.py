"""Built-in tasks."""

from __future__ import annotations

import casadi as ca
import numpy as np
from pydantic import Field, model_validator

from cimp.core.task import Task


class JumpTask(Task):
    """Reach and keep a trunk height: the paper's jumping and step-jumping tasks (eq. 10).

    Cost ``h sum_{k=1..N} [ Q (w(q[k]) - goal)^2 + R ||tau[k]||^2 + V ||v[k]||^2 ]``
    plus the terminal posture term ``Q_T ||q_a[N] - q_a*||^2`` over the actuated joints
    (``q_a*`` the nominal posture), where ``w(q)`` is the trunk-frame height. The robot
    starts at rest in its nominal standing posture and must be at rest over the last
    ``rest_knots`` knots (zero velocity: with backward Euler, two such knots mean zero
    acceleration, so the contact forces carry the robot's weight — it ends standing).
    A goal above the highest standing trunk height is only reached by jumping; on a
    step it is only kept by standing on the step top.
    """

    class Config(Task.Config):
        goal_height: float = Field(default=0.85, gt=0.0)
        """Desired trunk height ``w*`` (m). An NLP parameter."""
        goal_weight: float = Field(default=100.0, ge=0.0)
        """``Q`` (1/m^2)."""
        torque_weight: float = Field(default=1.0e-4, ge=0.0)
        """``R`` (1/(N m)^2)."""
        velocity_weight: float = Field(default=1.0e-3, ge=0.0)
        """``V``: a small regularisation of the joint velocities."""
        terminal_weight: float = Field(default=0.1, ge=0.0)
        """``Q_T`` of the terminal posture term (1/rad^2)."""
        rest_knots: int = Field(default=2, ge=0)
        """Number of final knots at zero velocity."""
        drop_height: float = Field(default=0.0, ge=0.0)
        """Start this far (m) above the standing posture, at rest: a drop (no initial equilibrium)."""

        @model_validator(mode="after")
        def _long_enough(self):
            need = self.rest_knots + 2
            if self.N < need:
                raise ValueError(f"a horizon of N = {self.N} intervals cannot leave the ground and come to "
                                 f"rest over {self.rest_knots} final knots; use N >= {need} (default 50)")
            return self

    @property
    def initial_equilibrium(self) -> bool:
        return self.config.drop_height == 0.0

    def initial_state(self, robot):
        q = robot.nominal_q.copy()
        q[robot.meta.base_height_index] += self.config.drop_height
        return q, np.zeros(robot.nv)

    def parameters(self):
        return {"goal_height": self.config.goal_height}

    def add_to(self, nlp, robot, symbolic, knots, params):
        c = self.config
        goal = params["goal_height"]
        act = robot.actuated_v_indices
        qi = [robot.model.joints[robot.model.getJointId(j)].idx_q for j in robot.meta.actuated_joints]
        h = self.h
        track = effort = vel = 0
        for kn in knots[1:]:
            track += h * c.goal_weight * (symbolic.trunk_height(kn.q) - goal) ** 2
            vel += h * c.velocity_weight * ca.sumsqr(kn.v[act])
            if kn.tau is not None:
                effort += h * c.torque_weight * ca.sumsqr(kn.tau)
        nlp.cost("goal", track)
        nlp.cost("velocity", vel)
        if not isinstance(effort, int):
            nlp.cost("effort", effort)
        q_nom = robot.nominal_q
        last = knots[-1]
        nlp.cost("terminal_posture", c.terminal_weight * ca.sumsqr(last.q[qi] - ca.DM(q_nom[qi])))
        for kn in knots[len(knots) - c.rest_knots:] if c.rest_knots else []:
            nlp.constraint("rest", kn.v, knot=kn.k, labels=robot.joint_names_v)

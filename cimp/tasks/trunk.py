"""``trunk``: move the trunk towards a goal (higher, forward) and stand still at the end.

A generic task for any robot, legged or not, fixed to a rail or free-flying: it speaks
of the robot's trunk frame only (its world position and orientation, from the robot's
symbolic model) and of the knot variables. The goal is relative to the initial trunk
position, so the same parameters mean the same motion on every robot.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from pydantic import Field, model_validator

from cimp.core.task import Task
from cimp.tasks.jump import GOAL_NOTE_DISTANCE, add_rest, final_support


class TrunkTask(Task):
    """Reach a trunk goal ``rise`` above and ``forward`` ahead of the start, end at rest.

    With ``p(q)`` the trunk frame's world position, ``R(q)`` its rotation, ``p0`` and
    ``R0`` their initial values and ``g = p0 + (forward, 0, rise)`` the goal, the cost is

    ``h sum_{k=1..N} [ Q_z (p_z - g_z)^2 + Q_x (p_x - g_x)^2 + Q_y (p_y - p0_y)^2
    + Q_R ||R - R0||_F^2 + R ||tau||^2 + V ||v_a||^2 ]``

    plus terminal terms ``T_x (p_x[N] - g_x)^2 + T_y (p_y[N] - p0_y)^2 + T_R ||R[N] -
    R0||_F^2 + Q_T ||q_a[N] - q_a*||^2`` (``q_a*`` the nominal joints, ``v_a`` the
    actuated joint velocities). The robot starts at rest in its nominal standing posture
    and is at rest over the last ``rest_knots`` knots (all of ``v`` zero: with backward
    Euler two such knots mean zero acceleration, so the contacts carry the weight).
    ``rise`` and ``forward`` are NLP parameters (``goal_rise``, ``goal_forward``).

    Nothing here names a contact or a time: a jump (``rise`` beyond any standing height),
    a climb (``forward`` onto a box, with a terrain that has one) and a gait (``forward``
    over a horizon too long for one leap) are all the optimizer's choice.
    """

    class Config(Task.Config):
        rise: float = 0.0
        """Goal trunk height above the initial one (m). An NLP parameter."""
        forward: float = 0.0
        """Goal trunk displacement along world x (m). An NLP parameter."""
        height_weight: float = Field(default=100.0, ge=0.0)
        """``Q_z`` (1/m^2)."""
        forward_weight: float = Field(default=0.0, ge=0.0)
        """``Q_x`` (1/m^2): pulls the trunk forward all along the horizon."""
        lateral_weight: float = Field(default=10.0, ge=0.0)
        """``Q_y`` (1/m^2)."""
        orientation_weight: float = Field(default=10.0, ge=0.0)
        """``Q_R``: keeps the trunk's orientation near its initial one."""
        torque_weight: float = Field(default=1.0e-5, ge=0.0)
        """``R`` (1/(N m)^2)."""
        velocity_weight: float = Field(default=1.0e-3, ge=0.0)
        """``V``: a small regularisation of the actuated joint velocities."""
        terminal_forward_weight: float = Field(default=0.0, ge=0.0)
        """``T_x`` (1/m^2, not scaled by h)."""
        terminal_lateral_weight: float = Field(default=10.0, ge=0.0)
        """``T_y`` (1/m^2)."""
        terminal_orientation_weight: float = Field(default=10.0, ge=0.0)
        """``T_R``."""
        terminal_weight: float = Field(default=0.0, ge=0.0)
        """``Q_T`` of the terminal posture term (1/rad^2). Off by default, as in
        :class:`~cimp.tasks.jump.JumpTask`: with a rise above the nominal posture it makes
        the plan drop into the posture in its last free knots (a near lift-off, then a
        force spike at the first rest knot)."""
        rest_knots: int = Field(default=2, ge=0)
        """Number of final knots at zero velocity."""

        @model_validator(mode="after")
        def _long_enough(self):
            need = self.rest_knots + 2
            if self.N < need:
                raise ValueError(
                    f"a horizon of N = {self.N} intervals cannot move and come to rest over "
                    f"{self.rest_knots} final knots; use N >= {need}"
                )
            return self

    def initial_state(self, robot):
        """The nominal standing posture, at rest."""
        return robot.nominal_q.copy(), np.zeros(robot.nv)

    def parameters(self):
        """``goal_rise`` and ``goal_forward`` (m)."""
        return {"goal_rise": self.config.rise, "goal_forward": self.config.forward}

    def initial_trunk(self, robot) -> np.ndarray:
        """World position (3,) of the trunk frame at the initial state."""
        return robot.frame_position(self.initial_state(robot)[0], robot.meta.trunk_frame)

    def goal(self, robot) -> np.ndarray:
        """World position (3,) of the trunk goal."""
        return self.initial_trunk(robot) + np.array([self.config.forward, 0.0, self.config.rise])

    def add_to(self, nlp, robot, symbolic, knots, params):
        c, h = self.config, self.h
        q_sym = ca.SX.sym("q", robot.nq)
        R_sym, p_sym = symbolic.model.frame_placement(q_sym, robot.meta.trunk_frame)
        trunk = ca.Function("trunk_pose", [q_sym], [p_sym, ca.vec(R_sym)], ["q"], ["p", "R"])
        q0 = self.initial_state(robot)[0]
        p0, R0 = (np.array(x).reshape(-1) for x in trunk(q0))
        R0 = ca.DM(R0)
        gz = p0[2] + params["goal_rise"]
        gx = p0[0] + params["goal_forward"]
        act = robot.actuated_v_indices
        qi = [
            robot.model.joints[robot.model.getJointId(j)].idx_q for j in robot.meta.actuated_joints
        ]
        terms = {"height": 0, "forward": 0, "lateral": 0, "orientation": 0, "velocity": 0}
        effort = 0
        for kn in knots[1:]:
            p, R = trunk(kn.q)
            terms["height"] += h * c.height_weight * (p[2] - gz) ** 2
            terms["forward"] += h * c.forward_weight * (p[0] - gx) ** 2
            terms["lateral"] += h * c.lateral_weight * (p[1] - p0[1]) ** 2
            terms["orientation"] += h * c.orientation_weight * ca.sumsqr(R - R0)
            terms["velocity"] += h * c.velocity_weight * ca.sumsqr(kn.v[act])
            if kn.tau is not None:
                effort += h * c.torque_weight * ca.sumsqr(kn.tau)
        for name, value in terms.items():
            if not isinstance(value, int):
                nlp.cost(name, value)
        if not isinstance(effort, int):
            nlp.cost("effort", effort)
        last = knots[-1]
        p, R = trunk(last.q)
        q_nom = ca.DM(robot.nominal_q[qi])
        nlp.cost(
            "terminal",
            c.terminal_forward_weight * (p[0] - gx) ** 2
            + c.terminal_lateral_weight * (p[1] - p0[1]) ** 2
            + c.terminal_orientation_weight * ca.sumsqr(R - R0)
            + c.terminal_weight * ca.sumsqr(last.q[qi] - q_nom),
        )
        add_rest(nlp, robot, knots, c.rest_knots, "bring the goal closer")

    # -- what the task measures ------------------------------------------------------
    def metrics(self, robot, plan) -> dict:
        """The trunk's figures of a plan (m, s) and the gait the plan discovered.

        ``goal`` (world x, z of the trunk goal); ``apex_rise`` (highest trunk height above
        the start) and ``apex_time``; ``final_forward`` (trunk x displacement at the end)
        and ``final_rise``; ``goal_distance`` (the final trunk's distance to the goal in
        the x-z plane) and ``goal_closest`` (the closest any knot's trunk comes to it: a
        jump's apex, a climb's end); ``flight_knots`` (knots with every contact in flight); ``gait``
        (:func:`gait_phases`: which contacts carry load when);
        ``final_support_min`` / ``final_support_max``
        (:func:`~cimp.tasks.jump.final_support`).
        """
        P = trunk_positions(robot, plan)
        p0 = P[0]
        goal = self.goal(robot)
        rise = P[:, 2] - p0[2]
        apex = int(np.argmax(rise))
        phases = gait_phases(plan)
        lo, hi = final_support(robot, plan)
        return {
            "goal_x": float(goal[0]),
            "goal_z": float(goal[2]),
            "apex_rise": float(rise[apex]),
            "apex_time": float(plan.t[apex]),
            "final_forward": float(P[-1, 0] - p0[0]),
            "final_rise": float(rise[-1]),
            "final_lateral": float(P[-1, 1] - p0[1]),
            "goal_distance": float(np.hypot(P[-1, 0] - goal[0], P[-1, 2] - goal[2])),
            "goal_closest": float(np.min(np.hypot(P[:, 0] - goal[0], P[:, 2] - goal[2]))),
            "flight_knots": sum(p["end"] - p["start"] + 1 for p in phases if not p["stance"]),
            "gait": " | ".join(
                f"{p['t_start']:.2f}-{p['t_end']:.2f} s: {' '.join(p['stance']) or 'flight'}"
                for p in phases
            ),
            "final_support_min": lo,
            "final_support_max": hi,
        }

    def notes(self, robot, plan, metrics: dict) -> list[str]:
        """A note when no knot's trunk comes within
        :data:`~cimp.tasks.jump.GOAL_NOTE_DISTANCE` of its goal (in the x-z plane; a
        jump's trunk meets it at the apex and lands below it; a goal within that distance
        of the start is never noted): the goal is a cost target, so such a plan is valid,
        only not the motion asked for."""
        d = metrics["goal_closest"]
        if d <= GOAL_NOTE_DISTANCE:
            return []
        return [
            f"the trunk comes no closer than {d:.3f} m to its goal ({self.config.forward:.3f} "
            f"m forward and {self.config.rise:.3f} m up; it ends "
            f"{metrics['final_forward']:.3f} m forward and {metrics['final_rise']:.3f} m up): "
            "the goal is a cost target, not a constraint, and this is the best trade-off "
            "the optimizer found"
        ]

    def plot(self, ax, robot, plan) -> bool:
        """Trunk height rise and forward displacement over time, goals dashed."""
        P = trunk_positions(robot, plan)
        ax.plot(plan.t, P[:, 2] - P[0, 2], color="C0", lw=2, label="trunk rise")
        ax.plot(plan.t, P[:, 0] - P[0, 0], color="C1", lw=2, label="trunk forward")
        ax.axhline(self.config.rise, color="C0", ls="--", lw=1.0)
        ax.axhline(self.config.forward, color="C1", ls="--", lw=1.0)
        ax.set_ylabel("trunk [m]")
        return True


def trunk_positions(robot, plan) -> np.ndarray:
    """World position (N+1, 3) of the robot's trunk frame at every knot of ``plan``."""
    frame = robot.meta.trunk_frame
    return np.array([robot.frame_position(q, frame) for q in np.asarray(plan.q, float)])


def gait_phases(plan) -> list[dict]:
    """The plan's contact pattern as maximal runs of knots with the same set of contacts in
    stance (from ``plan.contact_sequence``).

    Returns a list of ``{start, end, t_start, t_end, stance}`` (knots inclusive, seconds,
    and the stance frames' names with the ``_foot`` suffix dropped), in time order; an
    empty ``stance`` is a flight phase.
    """
    frames = list(plan.contacts)
    stance = np.zeros((plan.N + 1, len(frames)), bool)
    for iv in plan.contact_sequence:
        if iv.mode == "stance" and iv.frame in frames:
            stance[iv.start : iv.end + 1, frames.index(iv.frame)] = True
    short = [f.removesuffix("_foot") for f in frames]
    out, start = [], 0
    for k in range(1, plan.N + 2):
        if k == plan.N + 1 or (stance[k] != stance[start]).any():
            out.append(
                {
                    "start": start,
                    "end": k - 1,
                    "t_start": float(plan.t[start]),
                    "t_end": float(plan.t[k - 1]),
                    "stance": [s for s, on in zip(short, stance[start]) if on],
                }
            )
            start = k
    return out

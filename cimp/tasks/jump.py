"""Built-in tasks."""

from __future__ import annotations

import casadi as ca
import numpy as np
from pydantic import Field, model_validator

from cimp.core.component import NonNegative, Positive
from cimp.core.errors import ModelError
from cimp.core.task import Task


class JumpTask(Task):
    """Reach and keep a trunk height: the paper's jumping and step-jumping tasks (eq. 10).

    Cost ``h sum_{k=1..N} [ Q (w(q[k]) - goal)^2 + R ||tau[k]||^2 + V ||v[k]||^2
    + P ||q_a[k] - q_a*||^2 ]`` (the goal term only from ``goal_after`` on; ``P``, a running
    posture term, is 0 unless set, e.g. by the ``discovery`` recipe's exploring phases)
    plus the paper's terminal posture term ``Q_T ||q_a[N] - q_a*||^2`` over the actuated
    joints (``q_a*`` the nominal posture), where ``w(q)`` is the trunk-frame height. The
    robot starts at rest in its nominal standing posture and must be at rest over the last
    ``rest_knots`` knots (zero velocity: with backward Euler, two such knots mean zero
    acceleration, so the contact forces carry the robot's weight — it ends standing).
    A goal above the highest standing trunk height is only reached by jumping; on a
    step it is only kept by standing on the step top.

    The terminal posture term is off by default (``terminal_weight: 0``). With a goal above
    the nominal (crouched) posture it pulls only the last knot down while the goal term
    holds every other knot up, and the optimum pays for both by dropping into the crouch in
    the final free knots and stopping at the first rest knot: the normal force falls to a
    few per cent of the weight, then spikes to 3-4 body weights. Without it the robot ends
    standing at the height the goal term asks for, the weight carried steadily
    (``docs/tuning.md``, ``benchmarks/endings.py``).
    """

    class Config(Task.Config):
        goal_height: Positive = 0.85
        """Desired trunk height ``w*`` (m). An NLP parameter."""
        goal_weight: NonNegative = 100.0
        """``Q`` (1/m^2)."""
        torque_weight: NonNegative = 1.0e-4
        """``R`` (1/(N m)^2)."""
        velocity_weight: NonNegative = 1.0e-3
        """``V``: a small regularisation of the joint velocities."""
        terminal_weight: NonNegative = 0.0
        """``Q_T`` of the terminal posture term (1/rad^2). Off by default: see the class
        docstring (a goal above the nominal posture makes the plan drop at its end)."""
        rest_knots: int = Field(default=2, ge=0)
        """Number of final knots at zero velocity."""
        posture_weight: NonNegative = 0.0
        """``P`` (1/(rad^2 s)) of a running posture term ``h sum_k P ||q_a[k] - q_a*||^2``."""
        goal_after: NonNegative = 0.0
        """Time (s) from which the goal term counts; earlier knots carry none (0, the
        default: every knot, the paper's cost). Not a contact schedule: it says when the
        goal matters, not how to reach it."""
        drop_height: NonNegative = 0.0
        """Start this far (m) above the standing posture, at rest: a drop (no initial
        equilibrium)."""

        @model_validator(mode="after")
        def _long_enough(self):
            need = self.rest_knots + 2
            if self.N < need:
                raise ValueError(
                    f"a horizon of N = {self.N} intervals cannot leave the ground and come to "
                    f"rest over {self.rest_knots} final knots; use N >= {need} (default 50)"
                )
            return self

    @property
    def initial_equilibrium(self) -> bool:
        return self.config.drop_height == 0.0 and not self.config.moving_start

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
        qi = [
            robot.model.joints[robot.model.getJointId(j)].idx_q for j in robot.meta.actuated_joints
        ]
        h = self.h
        q_nom = robot.nominal_q
        track = effort = vel = posture = 0
        for kn in knots[1:]:
            if kn.k * h >= c.goal_after - 1e-9:
                track += h * c.goal_weight * (symbolic.trunk_height(kn.q) - goal) ** 2
            vel += h * c.velocity_weight * ca.sumsqr(kn.v[act])
            if c.posture_weight:
                posture += h * c.posture_weight * ca.sumsqr(kn.q[qi] - ca.DM(q_nom[qi]))
            if kn.tau is not None:
                effort += h * c.torque_weight * ca.sumsqr(kn.tau)
        nlp.cost("goal", track)
        nlp.cost("velocity", vel)
        if not isinstance(effort, int):
            nlp.cost("effort", effort)
        if not isinstance(posture, int):
            nlp.cost("posture", posture)
        last = knots[-1]
        nlp.cost("terminal_posture", c.terminal_weight * ca.sumsqr(last.q[qi] - ca.DM(q_nom[qi])))
        add_rest(nlp, robot, knots, c.rest_knots, "lower the goal")

    # -- what the task measures ------------------------------------------------------
    def metrics(self, robot, plan) -> dict:
        """The jump's figures of a plan (heights in m, times in s).

        ``goal_height``; ``apex_trunk_height`` and ``apex_time`` (highest trunk knot);
        ``final_trunk_height``; ``max_stance_trunk_height`` (the highest trunk height with
        the contacts on the ground, :func:`max_stance_trunk_height`); ``countermovement``
        (how far the trunk first drops below its initial height before the apex);
        ``final_support_min`` / ``final_support_max`` (:func:`final_support`).
        """
        z = trunk_heights(robot, plan)
        apex = int(np.argmax(z))
        lo, hi = final_support(robot, plan)
        return {
            "goal_height": float(self.config.goal_height),
            "apex_trunk_height": float(z[apex]),
            "apex_time": float(plan.t[apex]),
            "final_trunk_height": float(z[-1]),
            "max_stance_trunk_height": max_stance_trunk_height(robot),
            "countermovement": float(max(0.0, z[0] - z[: apex + 1].min())),
            "final_support_min": lo,
            "final_support_max": hi,
        }

    def notes(self, robot, plan, metrics: dict) -> list[str]:
        """A note when the apex misses the goal height by more than
        :data:`GOAL_NOTE_DISTANCE`: the goal is a cost target, so such a plan is valid,
        only not the jump asked for."""
        goal, apex = metrics["goal_height"], metrics["apex_trunk_height"]
        if abs(apex - goal) <= GOAL_NOTE_DISTANCE:
            return []
        side = "below" if apex < goal else "above"
        return [
            f"the apex ({apex:.3f} m) is {abs(apex - goal):.3f} m {side} the goal height "
            f"({goal:.3f} m): the goal is a cost target, not a constraint, and this is "
            "the best trade-off the optimizer found (highest standing trunk: "
            f"{metrics['max_stance_trunk_height']:.3f} m)"
        ]

    def plot(self, ax, robot, plan) -> bool:
        """The trunk height over time with the goal as a dashed line."""
        ax.plot(plan.t, trunk_heights(robot, plan), color="C0", lw=2, label="trunk")
        ax.axhline(
            self.config.goal_height,
            color="k",
            ls="--",
            lw=1.2,
            label=f"goal {self.config.goal_height:.3f} m",
        )
        ax.set_ylabel("trunk height [m]")
        return True


#: how far (m) a plan's trunk may stay from its goal (the jump: at the apex; the trunk
#: task: at its closest knot) before the task notes it
GOAL_NOTE_DISTANCE = 0.05


def add_rest(nlp, robot, knots, count: int, remedy: str) -> None:
    """Zero velocity over the last ``count`` knots (block ``rest``); ``remedy`` completes
    its diagnosis hint ("lengthen the horizon or <remedy>")."""
    for kn in knots[len(knots) - count :] if count else []:
        nlp.constraint(
            "rest",
            kn.v,
            knot=kn.k,
            labels=robot.joint_names_v,
            hint="the robot cannot come to rest by the end of the horizon: lengthen it "
            f"(task.params.N) or {remedy}.",
        )


#: how many final knots :func:`final_support` looks at
SUPPORT_KNOTS = 5


def final_support(robot, plan, knots: int = SUPPORT_KNOTS) -> tuple[float, float]:
    """``(min, max)`` over the last ``knots`` knots of the total vertical contact force in
    body weights. A plan that ends standing still carries its weight steadily there: both
    near 1 (a drop into a crouch shows as a minimum near 0 and a spike above 2)."""
    fz = sum(np.asarray(c.force, float)[:, 2] for c in plan.contacts.values())
    tail = np.asarray(fz)[-knots:] / robot.weight
    return float(tail.min()), float(tail.max())


def trunk_heights(robot, plan) -> np.ndarray:
    """World height (m) of the robot's trunk frame at every knot of ``plan``, (N+1,)."""
    return robot.frame_positions(plan.q, robot.meta.trunk_frame)[:, 2]


_STANCE: dict[tuple, float] = {}


def max_stance_trunk_height(robot, *, ground: float = 0.0, samples: int = 31) -> float:
    """Highest trunk height with every contact point on the ground, within joint limits.

    A grid search over the actuated joints (``samples`` points per joint) followed by
    coordinate refinement with halving steps (pinocchio forward kinematics); meant for
    robots with at most 3 actuated joints. The refinement carries the grid's best point
    to the optimum: on HyL 31 points per joint give the height 121 give, to 1e-12 m
    (tested), in a twentieth of the time (every ``cimp plan`` of a jump reports it).
    Computed once per robot key, ``ground`` and ``samples`` in this process.
    """
    key = (robot.key(), float(ground), int(samples))
    if key not in _STANCE:
        _STANCE[key] = _max_stance_search(robot, ground, samples)
    return _STANCE[key]


def _max_stance_search(robot, ground: float, samples: int) -> float:
    lim = robot.limits()
    idx = [robot.model.joints[robot.model.getJointId(j)].idx_q for j in robot.meta.actuated_joints]
    if len(idx) > 3:
        raise ModelError(
            "max_stance_trunk_height searches a grid and supports at most 3 actuated joints"
        )
    import pinocchio as pin

    q0 = robot.nominal_q.copy()
    q0[robot.meta.base_height_index] = 0.0
    trunk0 = robot.trunk_height(q0)
    # one pinocchio Data for the whole search (creating one per evaluation dominated it)
    model = robot.model
    data = model.createData()
    feet = [model.getFrameId(f) for f in robot.contact_frames]

    def height(qa):
        q = q0.copy()
        q[idx] = qa
        pin.forwardKinematics(model, data, q)
        lowest = min(pin.updateFramePlacement(model, data, f).translation[2] for f in feet)
        return trunk0 - lowest + ground

    axes = [np.linspace(lim["q_lower"][i], lim["q_upper"][i], samples) for i in idx]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(idx))
    heights = [height(qa) for qa in grid]
    i_best = int(np.argmax(heights))
    best, h_best = grid[i_best], heights[i_best]
    step = np.array([(lim["q_upper"][i] - lim["q_lower"][i]) / samples for i in idx])
    for _ in range(40):
        improved = False
        for d in range(len(idx)):
            for s in (-1, 1):
                cand = best.copy()
                cand[d] = np.clip(
                    cand[d] + s * step[d], lim["q_lower"][idx[d]], lim["q_upper"][idx[d]]
                )
                h_cand = height(cand)
                if h_cand > h_best:
                    best, h_best, improved = cand, h_cand, True
        if not improved:
            step /= 2
    return float(h_best)

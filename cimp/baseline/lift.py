"""The ``lift`` warm start: a trunk-height trajectory turned into a whole-body guess with placo.

The trunk-height trajectory ``z_k`` on the phase's grid comes from

* ``source: previous`` — the previous phase's plan (its base-height coordinate,
  resampled onto this grid), or
* ``source: ballistic`` — a sketch of a vertical jump towards ``goal`` (default: the
  task's ``goal_height``): at rest until ``start``; a push at constant acceleration
  from rest lasting ``push_time`` to the take-off height and speed whose ballistic
  apex is ``goal`` (the take-off height capped ``takeoff_margin`` below the highest
  trunk height with the feet where they stand, the push then made longer); the
  flight to the apex and down to a touchdown at that cap height, the leg extended; a
  landing at constant deceleration over ``land_distance``; a smooth rise to
  ``final_height`` (default the touchdown height) over ``settle_time``; at rest after.
  A goal within reach gives no flight: the sketch rises to it and stays.

Joints: the stance knots are, for the sketch, those outside its flight and, for
``previous``, those whose trunk height is within reach of the contact points held at
their initial positions (below the highest such stance height minus
``reach_tolerance``). At a stance knot placo IK puts the trunk at ``z_k`` with the feet
held (:class:`TrunkHeightIK`). Over a run of flight knots the actuated joints blend
with a ``sin^2`` bump from the posture of the stance knot before the run to
``retracted`` (default: the nominal joint angles) and back to the posture of the
stance knot after it (or stay retracted when the run reaches the horizon's end), the
bump's amplitude reduced so the joint speed stays below ``speed_fraction`` of its
limit. The base-height coordinate follows ``z_k`` exactly.

Velocities are the backward differences ``(q[k] - q[k-1]) / h`` (``v[0] = 0``), as the
backward-Euler transcription has them. Contact forces: ``weight`` puts the robot's
weight (shared by the contacts) on stance knots and zero on flight knots;
``dynamics`` puts the vertical force balancing the base row of the inverse dynamics
(``>= 0``) on stance knots. Torques: :func:`~cimp.dynamics.numeric.inverse_dynamics_torques`
(least squares), clipped to the torque limits. The guess is returned as a PRIMAL warm
start.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from cimp.core.component import Params
from cimp.core.errors import ConfigError
from cimp.core.plan import ContactTrack, Plan
from cimp.core.solver import WarmStart
from cimp.core.warmstart import Guess, WarmStartMap
from cimp.dynamics.numeric import even_stance_forces, inverse_dynamics_torques
from cimp.warmstarts.builtin import resample


class Lift(WarmStartMap):
    """Trunk heights (previous plan or ballistic sketch) lifted to joints by placo IK.
    See the module docstring."""

    class Config(Params):
        source: Literal["previous", "ballistic"] = "ballistic"
        """Where the trunk-height trajectory comes from."""
        goal: float | None = Field(default=None, gt=0.0)
        """``ballistic``: apex trunk height (m); default the task's ``goal_height``."""
        start: float = Field(default=0.0, ge=0.0)
        """``ballistic``: time the push starts (s)."""
        push_time: float = Field(default=0.1, gt=0.0)
        """``ballistic``: duration of the push (constant acceleration from rest) (s)."""
        takeoff_margin: float = Field(default=0.01, ge=0.0)
        """``ballistic``: the highest take-off and the touchdown height are this far below
        the highest stance trunk height (m)."""
        land_distance: float = Field(default=0.02, gt=0.0)
        """``ballistic``: trunk travel of the landing's constant deceleration (m)."""
        final_height: float | None = None
        """``ballistic``: trunk height kept at the end (m); default the touchdown height."""
        settle_time: float = Field(default=0.1, gt=0.0)
        """``ballistic``: duration of the rise from the landing's low point to
        ``final_height`` (s)."""
        retracted: dict[str, float] | None = None
        """Actuated joint -> angle of the flight posture; default the nominal posture."""
        speed_fraction: float = Field(default=0.8, gt=0.0, le=1.0)
        """Flight blends keep the joint speeds below this fraction of their limits."""
        reach_tolerance: float = Field(default=1.0e-4, ge=0.0)
        """A trunk height this close below the highest stance height already counts as
        flight (m)."""
        forces: Literal["weight", "dynamics"] = "weight"
        """Stance contact forces: the weight, or the inverse-dynamics vertical force."""

    # -- the trunk-height trajectory -------------------------------------------------
    def trunk_heights(self, problem, previous, robot, task, reach: float) -> np.ndarray:
        """``(z, flight)``: ``z_k`` (N+1,) on the phase's grid and, for the sketch, its
        flight knots (None for ``previous``: the reach decides)."""
        N, h = problem.N, problem.h
        if self.config.source == "previous":
            if not previous:
                raise ConfigError(
                    "warmstart.params.source",
                    "'previous' needs an earlier phase; use source: ballistic for the first phase",
                )
            plan = resample(previous[-1], N, h)
            return np.array([robot.trunk_height(q) for q in plan.q]), None
        q0, _ = task.start_state(robot)
        return ballistic_heights(N, h, robot.trunk_height(q0), reach, self._goal(task), self.config)

    def _goal(self, task) -> float:
        if self.config.goal is not None:
            return self.config.goal
        goal = task.parameters().get("goal_height")
        if goal is None:
            raise ConfigError("warmstart.params.goal", "the task has no goal_height; give goal")
        return float(goal)

    # -- the guess -------------------------------------------------------------------
    def plan(self, problem, previous, robot, task) -> Plan:
        """The whole-body plan on the phase's grid."""
        from cimp.baseline.kinematics import TrunkHeightIK, kinematic_limit

        c = self.config
        N, h = problem.N, problem.h
        q0, _ = task.start_state(robot)
        feet = {f: robot.frame_position(q0, f) for f in robot.contact_frames}
        xs = {round(float(p[0]), 12) for p in feet.values()}
        top = kinematic_limit(
            robot,
            surface_height=min(p[2] for p in feet.values()),
            foot_x=xs.pop() if len(xs) == 1 else None,
            q_start=q0,
        )
        reach = top.trunk_height
        z, flight = self.trunk_heights(problem, previous, robot, task, reach)
        stance = z <= reach - c.reach_tolerance if flight is None else ~flight
        stance[0] = True
        base = robot.meta.base_height_index
        ik = TrunkHeightIK(robot, feet, q0)
        q = np.tile(q0, (N + 1, 1))
        for k in range(N + 1):
            if stance[k]:
                q[k], _ = ik.solve(float(z[k]))
        q[0] = q0
        self._blend_flights(robot, q, stance, h)
        q[:, base] += z - np.array(
            [robot.trunk_height(qk) for qk in q]
        )  # the trunk follows z exactly
        q[0] = q0
        lim = robot.limits()
        q = np.clip(q, lim["q_lower"], lim["q_upper"])
        v = np.zeros((N + 1, robot.nv))
        v[1:] = np.diff(q, axis=0) / h
        nc = len(robot.contact_frames)
        split = even_stance_forces(robot)
        contacts = {}
        for i, f in enumerate(robot.contact_frames):
            force = np.zeros((N + 1, 3))
            force[stance] = split[:, i]
            pos = np.array([robot.frame_position(qk, f) for qk in q])
            contacts[f] = ContactTrack(force, pos)
        plan = Plan(
            robot.name,
            robot.joint_names_v,
            list(robot.meta.actuated_joints),
            h,
            np.arange(N + 1) * h,
            q,
            v,
            np.zeros((N + 1, robot.nu)),
            contacts,
            problem.terrain.geometry(),
        )
        if c.forces == "dynamics":
            fz = np.clip(_base_force(robot, plan), 0.0, None)
            for f in robot.contact_frames:
                plan.contacts[f].force[:, 2] = np.where(stance, fz / nc, 0.0)
        plan.tau = np.clip(inverse_dynamics_torques(robot, plan), -lim["tau_max"], lim["tau_max"])
        plan.metrics["lift"] = {
            "trunk_heights": z.tolist(),
            "stance": stance.tolist(),
            "reach": reach,
        }
        return plan

    def guess(self, problem, previous, robot, task):
        plan = self.plan(problem, previous, robot, task)
        return Guess(problem.initial_guess(plan), WarmStart.PRIMAL)

    def _blend_flights(self, robot, q, stance, h):
        c = self.config
        model = robot.model
        act_q = [model.joints[model.getJointId(j)].idx_q for j in robot.meta.actuated_joints]
        vmax = robot.limits()["v_max"][robot.actuated_v_indices]
        retracted = robot.nominal_q[act_q].copy()
        for j, name in enumerate(robot.meta.actuated_joints):
            if c.retracted and name in c.retracted:
                retracted[j] = c.retracted[name]
        N = len(stance) - 1
        k = 0
        while k <= N:
            if stance[k]:
                k += 1
                continue
            a = k - 1  # last stance knot before the run (knot 0 is always stance)
            b = k
            while b <= N and not stance[b]:
                b += 1
            qa = q[a, act_q]
            if b <= N:  # touchdown at knot b: out to retracted and back
                qb = q[b, act_q]
                T = (b - a) * h
                for i in range(a + 1, b):
                    tau = (i - a) / (b - a)
                    lin = qa + (qb - qa) * tau
                    amp = retracted - lin
                    bump = np.sin(np.pi * tau) ** 2
                    peak = np.abs(retracted - 0.5 * (qa + qb)) * np.pi / T + np.abs(qb - qa) / T
                    scale = np.minimum(1.0, c.speed_fraction * vmax / np.maximum(peak, 1e-12))
                    q[i, act_q] = lin + scale * amp * bump
            else:  # no touchdown: retract and stay
                T = max((N - a) * h, h)
                peak = np.abs(retracted - qa) * np.pi / (2 * T)
                scale = np.minimum(1.0, c.speed_fraction * vmax / np.maximum(peak, 1e-12))
                for i in range(a + 1, N + 1):
                    tau = min(1.0, (i - a) * h / T)
                    q[i, act_q] = qa + scale * (retracted - qa) * np.sin(0.5 * np.pi * tau) ** 2
            k = b


def _base_force(robot, plan) -> np.ndarray:
    """Vertical contact force (N+1,) balancing the base-height row of the inverse dynamics."""
    import pinocchio as pin

    model, data = robot.model, robot.model.createData()
    base = robot.meta.base_height_index
    out = np.zeros(plan.N + 1)
    for k in range(plan.N + 1):
        a = (plan.v[k] - plan.v[k - 1]) / plan.h if k > 0 else np.zeros(robot.nv)
        out[k] = pin.rnea(model, data, plan.q[k], plan.v[k], a)[base]
    return out


def ballistic_heights(N: int, h: float, z0: float, reach: float, goal: float, c):
    """The ``ballistic`` trunk-height sketch on a grid of ``N`` intervals of ``h``:
    ``(z, flight)``, heights (N+1,) and the knots strictly between take-off and touchdown."""
    g = 9.81
    t = np.arange(N + 1) * h
    cap = reach - c.takeoff_margin
    final = cap if c.final_height is None else c.final_height
    T = c.push_time
    if goal <= cap:  # within reach: rise to the goal (smoothstep over push_time), then stay
        tau = np.clip((t - c.start) / T, 0.0, 1.0)
        return z0 + (goal - z0) * (3 * tau**2 - 2 * tau**3), np.zeros(N + 1, bool)
    if cap <= z0:
        raise ConfigError(
            "warmstart.params.takeoff_margin",
            "the take-off height is below the start height",
            value=c.takeoff_margin,
        )
    # constant acceleration from rest over T to (z_to, v_to) with the apex at the goal
    v_to = 0.5 * (-g * T + np.sqrt((g * T) ** 2 + 8.0 * g * (goal - z0)))
    z_to = z0 + 0.5 * v_to * T
    if z_to > cap:  # the stroke is limited by the reach: a longer, gentler push
        z_to, v_to = cap, np.sqrt(2.0 * g * (goal - cap))
        T = 2.0 * (cap - z0) / v_to
    acc = v_to / T
    v_td = np.sqrt(2.0 * g * (goal - cap))  # touchdown with the leg extended
    d_land = min(c.land_distance, cap - z0)
    t1 = c.start + T  # take-off
    t2 = t1 + (v_to + v_td) / g  # touchdown
    t3 = t2 + (2.0 * d_land / v_td if v_td > 0 else 0.0)  # landing low point, at rest
    t4 = t3 + c.settle_time
    low = cap - d_land
    z = np.empty(N + 1)
    for k, tk in enumerate(t):
        if tk <= c.start:
            z[k] = z0
        elif tk <= t1:
            z[k] = z0 + 0.5 * acc * (tk - c.start) ** 2
        elif tk <= t2:
            s = tk - t1
            z[k] = z_to + v_to * s - 0.5 * g * s**2
        elif tk <= t3:
            s = t3 - tk
            z[k] = low + 0.5 * (v_td**2 / (2.0 * d_land)) * s**2
        elif tk <= t4:
            tau = (tk - t3) / c.settle_time
            z[k] = low + (final - low) * (3 * tau**2 - 2 * tau**3)
        else:
            z[k] = final
    return z, (t > t1) & (t < t2)

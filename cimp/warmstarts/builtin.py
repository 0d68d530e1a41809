"""Built-in warm starts: ``standing``, ``resample``, ``centroidal_to_full``, ``same_structure``."""

from __future__ import annotations

import numpy as np

from cimp.core.errors import ConfigError
from cimp.core.plan import ContactTrack, Plan
from cimp.core.solver import WarmStart
from cimp.core.warmstart import Guess, WarmStartMap
from cimp.dynamics.numeric import even_stance_forces, external_forces, inverse_dynamics_torques


def standing_plan(robot, task, terrain_geometry) -> Plan:
    """The initial state held over the whole horizon, the weight shared by the contacts."""
    import pinocchio as pin

    q0, v0 = task.start_state(robot)
    N, h = task.N, task.h
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    split = even_stance_forces(robot)
    forces = {frame: split[:, i] for i, frame in enumerate(robot.contact_frames)}
    contacts = {
        frame: ContactTrack(
            np.tile(forces[frame], (N + 1, 1)), np.tile(robot.frame_position(q0, frame), (N + 1, 1))
        )
        for frame in robot.contact_frames
    }
    fext = external_forces(robot.model, data, forces)
    tau = robot.actuation @ pin.rnea(robot.model, data, q0, v0 * 0, v0 * 0, fext)
    return Plan(
        robot.name,
        robot.plan_joint_names,
        list(robot.meta.actuated_joints),
        h,
        np.arange(N + 1) * h,
        np.tile(q0, (N + 1, 1)),
        np.zeros((N + 1, robot.nv)),
        np.tile(tau, (N + 1, 1)),
        contacts,
        terrain_geometry,
        root_joint=robot.root_joint,
    )


class Standing(WarmStartMap):
    """The standing guess: the initial posture held still (no earlier phase needed)."""

    def guess(self, problem, previous, robot, task):
        """The standing plan on the problem's grid, cold."""
        plan = standing_plan(robot, task, problem.terrain.geometry())
        return Guess(problem.initial_guess(plan), WarmStart.COLD)


def _latest(previous, name):
    if not previous:
        raise ConfigError(
            "warmstart.kind", f"'{name}' needs an earlier phase; use 'standing' for the first phase"
        )
    return previous[-1]


class Resample(WarmStartMap):
    """An earlier plan, linearly interpolated onto this phase's grid (any N and h)."""

    def guess(self, problem, previous, robot, task):
        plan = resample(_latest(previous, "resample"), problem.N, problem.h)
        if np.any(~np.isfinite(plan.tau)):
            plan.tau = inverse_dynamics_torques(robot, plan)
        return Guess(problem.initial_guess(plan), WarmStart.PRIMAL)


def resample(plan: Plan, N: int, h: float) -> Plan:
    """``plan`` linearly interpolated onto ``N`` intervals of ``h`` (held at the end)."""
    if plan.N == N and abs(plan.h - h) < 1e-12:
        return plan
    t = np.arange(N + 1) * h

    def lerp(a):
        return np.stack([np.interp(t, plan.t, a[:, j]) for j in range(a.shape[1])], axis=1)

    contacts = {f: ContactTrack(lerp(c.force), lerp(c.position)) for f, c in plan.contacts.items()}
    v = lerp(plan.v)
    q = lerp(plan.q)
    if plan.root_joint == "free_flyer":  # interpolated quaternions back to unit length
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    return Plan(
        plan.robot,
        plan.joint_names,
        plan.actuated_joints,
        h,
        t,
        q,
        v,
        lerp(plan.tau),
        contacts,
        plan.terrain,
        plan.transcription,
        plan.dynamics,
        plan.task,
        plan.eps,
        plan.friction,
        root_joint=plan.root_joint,
    )


class CentroidalToFull(WarmStartMap):
    """The paper's map: q, v and forces of the centroidal plan; tau by inverse dynamics."""

    def guess(self, problem, previous, robot, task):
        prev = resample(_latest(previous, "centroidal_to_full"), problem.N, problem.h)
        plan = Plan(
            **{**prev.__dict__, "tau": inverse_dynamics_torques(robot, prev), "iterate": None}
        )
        lim = robot.limits()["tau_max"]
        plan.tau = np.clip(plan.tau, -lim, lim)
        return Guess(problem.initial_guess(plan), WarmStart.PRIMAL)


class SameStructure(WarmStartMap):
    """The full primal-dual iterate of the previous phase, whose NLP must have the same
    blocks (e.g. the same phase with another eps or solver)."""

    def guess(self, problem, previous, robot, task):
        prev = _latest(previous, "same_structure")
        it = prev.iterate
        if it is None or it["signature"] != problem.nlp.signature():
            raise ConfigError(
                "warmstart.kind",
                "'same_structure' needs a previous phase with the same NLP "
                "blocks; use 'resample' or 'centroidal_to_full' between different phases",
            )
        return Guess(it["x"], WarmStart.PRIMAL_DUAL, it["lam_x"], it["lam_g"])

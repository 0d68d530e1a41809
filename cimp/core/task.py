"""Task: what the motion must achieve (goal, weights, horizon, initial state).

Contract
--------
A task gives the horizon (``N`` intervals of ``h`` seconds), the initial state, its
NLP parameters (e.g. the goal height, so that a sweep never rebuilds the NLP) and
adds its cost terms and task constraints to an NLP through :meth:`Task.add_to`. It
speaks of the robot through ``w(q)`` features and knot variables only, never of a
dynamics model's internals.

A task also owns its meaning once a plan exists: :meth:`Task.metrics` reports what the
task measures (a jump's apex, a hop's forward distance), written to ``summary.json``
under ``metrics`` and printed by ``cimp plan``; :meth:`Task.plot` may draw a panel of its
own in ``plot.png``. Nothing generic in cimp knows any task's notions.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass

import numpy as np
from pydantic import Field

from cimp.core.component import Component, Params, Positive


@dataclass
class Knot:
    """Symbolic values at one knot: configuration ``q``, velocity ``v``, torques ``tau``
    (``None`` when the phase has none), world contact forces per frame."""

    k: int
    q: object
    v: object
    tau: object | None
    forces: dict


class InitialState(Params):
    """An initial state given as data: configuration ``q`` (nq) and velocity ``v`` (nv,
    zeros when omitted)."""

    q: list[float]
    """Configuration at knot 0 (pinocchio order)."""
    v: list[float] | None = None
    """Velocity at knot 0 (zeros when omitted)."""


class Task(Component):
    """Base class of tasks. See the module docstring.

    The initial state is the task's own (:meth:`initial_state`) unless the config gives
    one (``initial_state: {q: [...], v: [...]}``); :meth:`start_state` returns whichever
    applies. Transcriptions take it as NLP data (a parameterized bound at knot 0), so
    another initial state, like another goal, never rebuilds the NLP.
    """

    group = "tasks"

    class Config(Component.Config):
        N: int = Field(default=50, ge=1)
        """Number of knot intervals."""
        h: Positive = 0.025
        """Knot spacing (s)."""
        initial_state: InitialState | None = None
        """The state at knot 0, overriding the task's own (:meth:`Task.initial_state`)."""
        moving_start: bool = False
        """Knot 0 is a state measured in mid-motion (closed-loop replanning, ``cimp mpc``):
        not in equilibrium, so any initial velocity is accepted and the transcription adds
        no dynamics rows at knot 0."""

    @property
    def N(self) -> int:
        """Number of knot intervals of the horizon."""
        return self.config.N

    @property
    def h(self) -> float:
        """Knot spacing (s)."""
        return self.config.h

    @property
    def initial_equilibrium(self) -> bool:
        """Whether knot 0 is in static equilibrium (the robot was at rest before t = 0);
        never with ``moving_start``."""
        return not self.config.moving_start

    @abstractmethod
    def initial_state(self, robot):
        """``(q0, v0)``: the task's own state at knot 0 (see :meth:`start_state`)."""

    def start_state(self, robot) -> tuple[np.ndarray, np.ndarray]:
        """``(q0 (nq,), v0 (nv,))``: the config's ``initial_state`` if given, else
        :meth:`initial_state`. Raises :class:`~cimp.core.errors.ConfigError` for a state of
        the wrong size, or a nonzero velocity when knot 0 is in equilibrium."""
        from cimp.core.errors import ConfigError

        given = self.config.initial_state
        if given is None:
            q0, v0 = self.initial_state(robot)
            return np.asarray(q0, float), np.asarray(v0, float)
        q0 = np.asarray(given.q, float)
        v0 = np.zeros(robot.nv) if given.v is None else np.asarray(given.v, float)
        for name, arr, n in (("q", q0, robot.nq), ("v", v0, robot.nv)):
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise ConfigError(
                    f"task.params.initial_state.{name}",
                    f"needs {n} finite entries for robot {robot.name!r}",
                    value=list(arr.tolist()),
                )
        if self.initial_equilibrium and np.any(v0 != 0.0):
            raise ConfigError(
                "task.params.initial_state.v",
                "must be zero: this task starts in equilibrium (at rest before t = 0)",
                value=v0.tolist(),
            )
        return q0, v0

    def parameters(self) -> dict[str, float]:
        """NLP parameters of the task with their values."""
        return {}

    @abstractmethod
    def add_to(self, nlp, robot, symbolic, knots: list[Knot], params: dict) -> None:
        """Add cost terms and task constraints; ``params`` maps parameter names to SX."""

    def describe(self) -> dict:
        """The task as recorded in ``plan.json``."""
        return self.spec()

    def metrics(self, robot, plan) -> dict:
        """What the task measures on a finished ``plan`` (JSON-friendly numbers, strings or
        booleans by name); none by default."""
        return {}

    def notes(self, robot, plan, metrics: dict) -> list[str]:
        """Sentences a researcher should read about a finished ``plan`` that is valid
        but may not be what was asked for (a goal far out of reach, say), given the
        task's ``metrics`` of it; none by default. ``cimp plan`` prints each as a
        ``note:`` line and ``summary.json`` lists them under ``notes``."""
        return []

    def plot(self, ax, robot, plan) -> bool:
        """Draw the task's own panel on the matplotlib axes ``ax`` (time on the x axis);
        return whether anything was drawn (the default draws nothing)."""
        return False

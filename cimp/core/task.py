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

from pydantic import Field

from cimp.core.component import Component, Positive


@dataclass
class Knot:
    """Symbolic values at one knot: configuration ``q``, velocity ``v``, torques ``tau``
    (``None`` when the phase has none), world contact forces per frame."""

    k: int
    q: object
    v: object
    tau: object | None
    forces: dict


class Task(Component):
    """Base class of tasks. See the module docstring."""

    group = "tasks"

    class Config(Component.Config):
        N: int = Field(default=50, ge=1)
        """Number of knot intervals."""
        h: Positive = 0.025
        """Knot spacing (s)."""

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
        """Whether knot 0 is in static equilibrium (the robot was at rest before t = 0)."""
        return True

    @abstractmethod
    def initial_state(self, robot):
        """``(q0, v0)``: the state at knot 0."""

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

    def plot(self, ax, robot, plan) -> bool:
        """Draw the task's own panel on the matplotlib axes ``ax`` (time on the x axis);
        return whether anything was drawn (the default draws nothing)."""
        return False

"""Transcription: turns one phase into an NLP with named blocks, and back into a Plan.

Contract
--------
:meth:`Transcription.transcribe` builds a :class:`Problem` from (robot, task, terrain,
dynamics, contact, relaxation). A Problem is the *data* of a transcribed phase: it owns
its :class:`~cimp.core.nlp.NLP`, the robot's symbolic Functions and the contact model's
data, and maps between the NLP and plans: :meth:`Problem.initial_guess` puts a Plan (e.g.
an earlier phase's) onto the NLP's variables, :meth:`Problem.reconstruct` turns a
solution into a Plan, and :meth:`Problem.params` gives the parameter vector of a task.
The task is the only source of parameter values: re-solving a problem with another
task of the same structure (another goal) needs nothing but that task. A transcription
knows nothing of solvers.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from cimp.core.component import Component


class Problem(ABC):
    """A transcribed phase.

    Attributes
    ----------
    robot, task, terrain : Component
        What the problem was built for (the task's parameter values are not baked in).
    nlp : NLP
        The named-block NLP; its parameters are ``eps`` and the task's parameters.
    N : int
        Knot intervals; ``h`` the knot spacing (s).
    transcribe_time : float
        Wall time (s) of building the NLP.
    """

    def __init__(
        self, *, robot, task, terrain, nlp, N: int, h: float, transcribe_time: float = 0.0
    ):
        self.robot, self.task, self.terrain = robot, task, terrain
        self.nlp = nlp
        self.N, self.h = int(N), float(h)
        self.transcribe_time = float(transcribe_time)

    @property
    def parameter_names(self) -> list[str]:
        """Names of the NLP parameters, ``eps`` first."""
        return list(self.nlp.par_blocks)

    def params(self, task, *, eps: float) -> np.ndarray:
        """The NLP parameter vector of ``task`` (same structure as the problem's) at ``eps``
        (body-weight metres). Every parameter must be given: there are no stored defaults."""
        return self.nlp.params({**task.parameters(), "eps": eps})

    @abstractmethod
    def initial_guess(self, plan) -> np.ndarray:
        """Scaled NLP vector ``x0`` from a Plan on the problem's grid."""

    @abstractmethod
    def reconstruct(self, x):
        """A :class:`~cimp.core.plan.Plan` from a (scaled) NLP vector ``x``."""


class Transcription(Component):
    """Base class of transcriptions. See the module docstring."""

    group = "transcriptions"

    @abstractmethod
    def transcribe(self, robot, task, terrain, dynamics, contact, relaxation) -> Problem:
        """Build the NLP of one phase."""

"""Transcription: turns one phase into an NLP with named blocks, and back into a Plan.

Contract
--------
:meth:`Transcription.transcribe` builds a :class:`Problem` from (robot, task, terrain,
dynamics, contact, relaxation). A Problem owns its :class:`~cimp.core.nlp.NLP` and
maps between it and plans: :meth:`Problem.initial_guess` puts a Plan (e.g. an earlier
phase's) onto the NLP's variables, :meth:`Problem.reconstruct` turns a solution into a
Plan. A transcription knows nothing of solvers.
"""

from __future__ import annotations

from abc import abstractmethod

from cimp.core.component import Component


class Problem:
    """A transcribed phase. Subclasses implement the two maps."""

    nlp = None

    @abstractmethod
    def initial_guess(self, plan) -> object:
        """Scaled NLP vector ``x0`` from a Plan."""

    @abstractmethod
    def reconstruct(self, x):
        """A :class:`~cimp.core.plan.Plan` from a (scaled) NLP vector ``x``."""


class Transcription(Component):
    """Base class of transcriptions."""

    group = "transcriptions"

    @abstractmethod
    def transcribe(self, robot, task, terrain, dynamics, contact, relaxation) -> Problem:
        """Build the NLP of one phase."""

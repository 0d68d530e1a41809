"""Recipe: a named way to build a pipeline (``single``, ``hierarchical``, ...).

Contract: :meth:`Recipe.phases` returns the :class:`~cimp.core.config.PhaseSpec` list
of the pipeline for a given terrain spec and run context (the initial contact
positions); the caller builds and runs it. A recipe is
thus only a config generator: anything it builds can also be written by hand.
"""

from __future__ import annotations

from abc import abstractmethod

from cimp.core.component import Component


class Recipe(Component):
    """Base class of recipes."""

    group = "recipes"

    @abstractmethod
    def phases(self, terrain_spec, context: dict) -> list:
        """The pipeline's phases (``PhaseSpec`` list).

        ``context["initial_contacts"]`` maps each contact frame to its initial world position.
        """

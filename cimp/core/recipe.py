"""Recipe: a named way to build a pipeline (``single``, ``hierarchical``, ...).

Contract: :meth:`Recipe.phases` returns the :class:`~cimp.core.config.PhaseSpec` list
of the pipeline for a given terrain spec; the caller builds and runs it. A recipe is
thus only a config generator: anything it builds can also be written by hand.
"""

from __future__ import annotations

from abc import abstractmethod

from cimp.core.component import Component


class Recipe(Component):
    """Base class of recipes."""

    group = "recipes"

    @abstractmethod
    def phases(self, terrain_spec) -> list:
        """The pipeline's phases (``PhaseSpec`` list)."""

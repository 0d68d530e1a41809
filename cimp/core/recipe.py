"""Recipe: a named way to build a pipeline (``single``, ``hierarchical``, ...).

Contract: :meth:`Recipe.phases` returns the :class:`~cimp.core.config.PhaseSpec` list
of the pipeline for the run's (built) terrain and a :class:`RecipeContext` (the initial
contact positions, the horizon); the caller builds and runs it. A recipe is thus only a
config generator: anything it builds can also be written by hand.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from cimp.core.component import Component


@dataclass(frozen=True)
class RecipeContext:
    """What a recipe may know of the run.

    Attributes
    ----------
    initial_contacts : mapping of str to tuple of float
        World position (m) of every contact frame at knot 0, by frame.
    horizon : float or None
        ``N h`` of the task (s).
    task_parameters : frozenset of str
        Names of the task's parameters (its config fields): a recipe sets a task parameter
        on a phase (``PhaseSpec.task_params``) only when the task has it.
    """

    initial_contacts: Mapping[str, tuple[float, float, float]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    horizon: float | None = None
    task_parameters: frozenset = frozenset()

    def __post_init__(self):
        frozen = {k: tuple(float(x) for x in v) for k, v in dict(self.initial_contacts).items()}
        object.__setattr__(self, "initial_contacts", MappingProxyType(frozen))

    @classmethod
    def of(cls, robot, task) -> RecipeContext:
        """The context of planning ``task`` with ``robot``."""
        q0, _ = task.start_state(robot)
        return cls(
            {f: robot.frame_position(q0, f) for f in robot.contact_frames},
            task.N * task.h,
            frozenset(type(task).Config.model_fields),
        )


class Recipe(Component):
    """Base class of recipes."""

    group = "recipes"

    @abstractmethod
    def phases(self, terrain, context: RecipeContext) -> list:
        """The pipeline's phases (``PhaseSpec`` list) for the run's ``terrain`` (a built
        :class:`~cimp.core.terrain.Terrain`) and ``context``."""

"""Pipeline: an ordered list of phases, its result, and how a config becomes one.

:func:`build_setup` is validation and construction in one step: it resolves every
``{kind, params}`` of a :class:`~cimp.core.config.PlanConfig` through the registry,
builds each component once and returns them as a :class:`PlanSetup` (robot, terrain,
task and the :class:`Pipeline`). :meth:`Pipeline.run` runs the phases in order, each
seeing the plans of those before it, and returns a :class:`RunResult`; a
:class:`PipelineData` (one :class:`~cimp.core.phase.PhaseData` per phase) keeps what the
phases built, so a second run with another goal reuses every NLP and solver instance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cimp.core.config import PlanConfig, build
from cimp.core.errors import ConfigError, SolveFailed
from cimp.core.phase import Phase
from cimp.core.recipe import RecipeContext


@dataclass
class RunResult:
    """What one run of a pipeline gives: the plans of every phase run (oldest first), and,
    once a runner has judged and written it, its summary, whether it is ``ok`` (solved and
    passing the check), the error message and the files written."""

    plans: list = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    ok: bool = False
    error: str | None = None
    files: dict = field(default_factory=dict)

    @property
    def plan(self):
        """The plan of the last phase run, or None when no phase ran."""
        return self.plans[-1] if self.plans else None


class PipelineData:
    """The workspace of a :class:`Pipeline`: one :class:`PhaseData` per phase."""

    def __init__(self, pipeline: Pipeline):
        self.phases = [phase.create_data() for phase in pipeline.phases]


@dataclass(frozen=True)
class Pipeline:
    """An ordered list of phases."""

    phases: tuple[Phase, ...]

    def create_data(self) -> PipelineData:
        """A fresh workspace for this pipeline."""
        return PipelineData(self)

    def run(self, robot, task, terrain, *, data: PipelineData | None = None, log=None) -> RunResult:
        """Run the phases in order. On a failed phase, :class:`SolveFailed` carries the
        plans of all phases so far (``exc.plans``), the failed one last."""
        data = data if data is not None else self.create_data()
        out = RunResult()
        for phase, phase_data in zip(self.phases, data.phases):
            try:
                out.plans.append(
                    phase.run(robot, task, terrain, out.plans, data=phase_data, log=log)
                )
            except SolveFailed as exc:
                exc.plans = out.plans + [exc.plan]
                raise
        return out


@dataclass(frozen=True)
class PlanSetup:
    """A validated config and the components built from it, each built once."""

    config: PlanConfig
    robot: object
    terrain: object
    task: object
    pipeline: Pipeline

    @property
    def context(self) -> RecipeContext:
        """The recipe context of this run."""
        return RecipeContext.of(self.robot, self.task)


def build_pipeline(config: PlanConfig, terrain, context: RecipeContext) -> Pipeline:
    """The pipeline of ``config``: its hand-written ``pipeline`` or its recipe's (``single``
    if none), for the run's built ``terrain`` and ``context``."""
    if config.recipe is not None and config.pipeline is not None:
        raise ConfigError("recipe", "give either a recipe or a pipeline, not both")
    specs = config.pipeline
    where = "pipeline"
    if specs is None:
        recipe = build("recipes", config.recipe or {"kind": "single"}, "recipe")
        try:
            specs = recipe.phases(terrain, context)
        except ValueError as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError("recipe", str(exc)) from None
        where = "recipe"
    if not specs:
        raise ConfigError(where, "a pipeline needs at least one phase")
    phases = []
    for i, s in enumerate(specs):
        loc = f"{where}[{i}]"
        phases.append(
            Phase(
                name=s.name,
                dynamics=build("dynamics", s.dynamics, f"{loc}.dynamics"),
                contact=build("contacts", s.contact, f"{loc}.contact"),
                relaxation=build("relaxations", s.relaxation, f"{loc}.relaxation"),
                transcription=build("transcriptions", s.transcription, f"{loc}.transcription"),
                solver=build("solvers", s.solver, f"{loc}.solver"),
                warmstart=build("warmstarts", s.warmstart, f"{loc}.warmstart"),
                terrain=build("terrains", s.terrain, f"{loc}.terrain")
                if s.terrain is not None
                else None,
                grid={
                    **s.task_params,
                    **{k: v for k, v in (("N", s.N), ("h", s.h)) if v is not None},
                },
            )
        )
    return Pipeline(tuple(phases))


def build_setup(config: PlanConfig) -> PlanSetup:
    """Validate and build every component of ``config`` once (raises :class:`ConfigError`)."""
    robot = build("robots", config.robot, "robot")
    terrain = build("terrains", config.terrain, "terrain")
    task = build("tasks", config.task, "task")
    pipeline = build_pipeline(config, terrain, RecipeContext.of(robot, task))
    return PlanSetup(config, robot, terrain, task, pipeline)

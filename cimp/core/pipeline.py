"""From a validated config to a runnable :class:`~cimp.core.phase.Pipeline`."""

from __future__ import annotations

from cimp.core.config import PlanConfig, build
from cimp.core.phase import Phase, Pipeline


def pipeline_context(robot, task) -> dict:
    """What a recipe may know of the run: the initial contact positions (world, m) by frame
    and the horizon ``N h`` (s)."""
    q0, _ = task.initial_state(robot)
    return {"initial_contacts": {f: robot.frame_position(q0, f) for f in robot.contact_frames},
            "horizon": task.N * task.h}


def build_pipeline(config: PlanConfig, *, context: dict | None = None) -> Pipeline:
    """The pipeline of ``config``: its hand-written ``pipeline`` or its recipe's (``single`` if none).

    ``context`` (see :func:`pipeline_context`) is passed to the recipe."""
    specs = config.pipeline
    where = "pipeline"
    if specs is None:
        recipe = build("recipes", config.recipe or {"kind": "single"}, "recipe")
        specs = recipe.phases(config.terrain, context or {})
        where = "recipe"
    phases = []
    for i, s in enumerate(specs):
        loc = f"{where}[{i}]"
        phases.append(Phase(
            name=s.name,
            dynamics=build("dynamics", s.dynamics, f"{loc}.dynamics"),
            contact=build("contacts", s.contact, f"{loc}.contact"),
            relaxation=build("relaxations", s.relaxation, f"{loc}.relaxation"),
            transcription=build("transcriptions", s.transcription, f"{loc}.transcription"),
            solver=build("solvers", s.solver, f"{loc}.solver"),
            warmstart=build("warmstarts", s.warmstart, f"{loc}.warmstart"),
            terrain=build("terrains", s.terrain, f"{loc}.terrain") if s.terrain is not None else None,
            grid={k: v for k, v in (("N", s.N), ("h", s.h)) if v is not None},
        ))
    return Pipeline(tuple(phases))


def build_all(config: PlanConfig):
    """``(robot, terrain, task, pipeline)`` of a validated config."""
    robot = build("robots", config.robot, "robot")
    terrain = build("terrains", config.terrain, "terrain")
    task = build("tasks", config.task, "task")
    return robot, terrain, task, build_pipeline(config, context=pipeline_context(robot, task))

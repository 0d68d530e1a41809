"""``cimp.Planner``: build a pipeline once, then plan and replan many times.

A :class:`Planner` takes a config (a preset name, a config file, a
:class:`~cimp.core.config.PlanConfig` or a built :class:`~cimp.core.pipeline.PlanSetup`),
builds its components and the pipeline's workspace once (every phase's NLP is transcribed
in the constructor), and then

* :meth:`Planner.plan` runs the whole pipeline from its warm starts (cold: the first
  phase from the standing guess), for any values of the task's NLP parameters (e.g.
  ``goal_height``) and any initial state — neither rebuilds an NLP;
* :meth:`Planner.replan` solves only the last phase, warm-started primal-dual from the
  closest solution the planner knows: one of its own recent solutions or an entry of its
  motion library (:mod:`cimp.library`), with the solver's primal-dual warm-start options
  (IPOPT: ``warm_start_init_point``, small bound pushes, ``mu_init`` 1e-6). It solves at
  the last phase's final eps only.

Distance
--------
"Closest" is the Euclidean distance between ``(task parameters, initial state)`` vectors:
each task parameter in its own unit (``goal_height`` in m), the initial configuration
``q`` in its units (m, rad) and the initial velocity ``v`` weighted by
:data:`VELOCITY_WEIGHT` (s): 1 rad/s counts as 0.1 rad. Only solutions of the same NLP
(same block layout) are candidates.

Thread safety
-------------
A planner is **not thread-safe**: it owns one workspace (casadi solver instances are
stateful) and its memory of recent solutions. Use one planner per thread. Planners in
different threads may be built and may plan at once: building an NLP or a solver instance
holds :data:`cimp.core.solver.BUILD_LOCK` (casadi's symbolic layer is not thread-safe),
the solves themselves run in parallel.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cimp.core.component import validate_params
from cimp.core.config import PlanConfig, load, setup
from cimp.core.errors import ConfigError, SolveFailed
from cimp.core.pipeline import PlanSetup
from cimp.core.solver import BUILD_LOCK, WarmStart
from cimp.core.warmstart import Guess

#: weight (s) of the initial velocity in the distance between solutions
VELOCITY_WEIGHT = 0.1


@dataclass
class Solution:
    """A known solution of the last phase's NLP: the task parameters and initial state it
    was solved for, and its primal-dual iterate (scaled NLP units)."""

    task_params: dict[str, float]
    q0: np.ndarray
    v0: np.ndarray
    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    signature: tuple | None = None

    def vector(self, names: list[str]) -> np.ndarray:
        """The point of this solution in (task parameter, initial state) space."""
        return point(names, self.task_params, self.q0, self.v0)

    @classmethod
    def of(cls, task_params: dict, q0, v0, iterate: dict) -> Solution:
        """The solution a plan's ``iterate`` (``x``, ``lam_x``, ``lam_g``, ``signature``)
        is, for ``task_params`` and the start ``(q0, v0)``."""
        return cls(
            dict(task_params),
            q0,
            v0,
            np.array(iterate["x"]),
            np.array(iterate["lam_x"]),
            np.array(iterate["lam_g"]),
            iterate["signature"],
        )


def point(names: list[str], task_params: dict, q0, v0) -> np.ndarray:
    """``(task parameters in the order of names, q0, VELOCITY_WEIGHT v0)`` as one vector."""
    return np.concatenate(
        [
            np.array([float(task_params[n]) for n in names]),
            np.asarray(q0, float).reshape(-1),
            VELOCITY_WEIGHT * np.asarray(v0, float).reshape(-1),
        ]
    )


def _setup(config, overrides) -> PlanSetup:
    if isinstance(config, PlanSetup):
        if overrides:
            raise TypeError("overrides apply to a config file or preset, not to a PlanSetup")
        return config
    if isinstance(config, PlanConfig):
        return setup(config)
    if isinstance(config, (str, Path)):
        return load(config, list(overrides or []))
    raise TypeError(
        f"Planner needs a preset name, a config path, a PlanConfig or a PlanSetup, "
        f"not {type(config).__name__}"
    )


class Planner:
    """Plans and replans one config. See the module docstring.

    Parameters
    ----------
    config : str, Path, PlanConfig or PlanSetup
        A preset name, a config file, or a validated config / built setup.
    library : str, Path or Library, optional
        A motion library (:class:`cimp.library.Library`) whose entries :meth:`replan` may
        start from.
    overrides : list of str, optional
        ``dotted.key=value`` overrides of a config file or preset (as ``cimp plan --set``).
    memory : int
        How many of its own most recent solutions the planner keeps as warm starts.

    Attributes
    ----------
    setup : PlanSetup
        The built components.
    data : PipelineData
        The pipeline's workspace (every NLP and solver instance), built in the constructor.
    """

    def __init__(self, config, *, library=None, overrides=None, memory: int = 16):
        with BUILD_LOCK:  # casadi's symbolic layer is not thread-safe
            self.setup = _setup(config, overrides)
            self.robot, self.terrain = self.setup.robot, self.setup.terrain
            self.task, self.pipeline = self.setup.task, self.setup.pipeline
            self.data = self.pipeline.create_data()
            self.parameter_names = list(self.task.parameters())
            for phase, phase_data in zip(self.pipeline.phases, self.data.phases):
                t = phase.task_for(self.task)
                phase.problem(self.robot, t, phase.terrain or self.terrain, phase_data)
        self.memory = int(memory)
        self._recent: list[Solution] = []
        self._model_dir = None
        if library is not None and not hasattr(library, "entries"):
            from cimp.library import Library

            library = Library.load(library)
        self.library = library
        if library is not None:
            library.validate_for(self)

    # -- the last phase ------------------------------------------------------------------
    @property
    def last_problem(self):
        """The transcribed problem of the last phase (what :meth:`replan` solves)."""
        phase = self.pipeline.phases[-1]
        t = phase.task_for(self.task)
        prob, _, _, _ = phase.problem(
            self.robot, t, phase.terrain or self.terrain, self.data.phases[-1]
        )
        return prob

    def task_for(self, task_params: dict | None = None, initial_state=None):
        """The task with ``task_params`` (NLP parameters only) and ``initial_state``
        (``(q0, v0)``, a ``{q, v}`` mapping, or None for the task's own) applied."""
        task_params = dict(task_params or {})
        bad = [k for k in task_params if k not in self.parameter_names]
        if bad:
            raise ConfigError(
                f"task parameter {bad[0]!r}",
                "is not an NLP parameter of the task (changing it would rebuild the NLP)",
                choices=self.parameter_names,
            )
        update = dict(task_params)
        if initial_state is not None:
            try:
                if isinstance(initial_state, dict):
                    q0, v0 = initial_state.get("q"), initial_state.get("v")
                else:
                    q0, v0 = initial_state
                update["initial_state"] = {
                    "q": np.asarray(q0, float).reshape(-1).tolist(),
                    "v": None if v0 is None else np.asarray(v0, float).reshape(-1).tolist(),
                }
            except (TypeError, ValueError):
                raise ConfigError(
                    "initial_state",
                    "expected (q0, v0) or a {q, v} mapping, each an array of numbers",
                    value=initial_state,
                ) from None
        if not update:
            return self.task
        cls = type(self.task)
        params = validate_params(
            cls.Config, {**self.task.config.model_dump(), **update}, "task.params"
        )
        return cls(params)

    # -- planning ------------------------------------------------------------------------
    def plan(self, *, initial_state=None, **task_params):
        """Run the whole pipeline (cold) for ``task_params`` and ``initial_state``.

        Returns the final :class:`~cimp.core.plan.Plan` (its ``solver`` holds the stats of
        every phase, its ``iterate`` the last phase's primal-dual solution). Raises
        :class:`~cimp.core.errors.SolveFailed` (carrying the last iterate) when a phase
        fails.
        """
        task = self.task_for(task_params, initial_state)
        result = self.pipeline.run(self.robot, task, self.terrain, data=self.data)
        stats = [s for p in result.plans for s in p.solver]
        return self._finish(result.plan, task, stats)

    def replan(self, *, initial_state=None, **task_params):
        """Solve the last phase warm-started primal-dual from the closest known solution
        (see the module docstring); without any known solution, :meth:`plan` (cold).

        The returned plan's ``solver`` stats have one entry with ``"warm_start"`` naming
        the source (``"recent"`` or ``"library"``) and ``"warm_distance"`` its distance; so
        do those of the last iterate a :class:`~cimp.core.errors.SolveFailed` carries
        (with its contact sequence and the task's metrics, as a plan's).
        """
        task = self.task_for(task_params, initial_state)
        found = self.nearest(task)
        if found is None:
            return self.plan(initial_state=initial_state, **task_params)
        solution, source, distance = found
        phase, phase_data = self.pipeline.phases[-1], self.data.phases[-1]
        guess = Guess(solution.x, WarmStart.PRIMAL_DUAL, solution.lam_x, solution.lam_g)
        try:
            plan = phase.run(
                self.robot,
                phase.task_for(task),
                phase.terrain or self.terrain,
                [],
                data=phase_data,
                guess=guess,
                schedule=phase.relaxation.schedule()[-1:],
            )
        except SolveFailed as exc:  # the failed iterate, finished like a plan, says where
            if exc.plan is not None:  # it started from too
                for s in exc.plan.solver:
                    s["warm_start"], s["warm_distance"] = source, float(distance)
                self._finish(exc.plan, task, exc.plan.solver)
            raise
        for s in plan.solver:
            s["warm_start"], s["warm_distance"] = source, float(distance)
        return self._finish(plan, task, plan.solver)

    def nearest(self, task):
        """``(solution, source, distance)`` of the known solution closest to ``task``
        (task parameters and start state), or None when the planner knows none."""
        q0, v0 = task.start_state(self.robot)
        target = point(self.parameter_names, task.parameters(), q0, v0)
        signature = self.last_problem.nlp.signature()
        best = None
        candidates = [(s, "recent") for s in self._recent]
        if self.library is not None:
            candidates += [(s, "library") for s in self.library.solutions()]
        for sol, source in candidates:
            if sol.signature is not None and sol.signature != signature:
                continue
            d = float(np.linalg.norm(sol.vector(self.parameter_names) - target))
            if best is None or d < best[2]:
                best = (sol, source, d)
        return best

    def forget(self) -> None:
        """Drop the planner's memory of its own solutions (the library stays)."""
        self._recent.clear()

    @property
    def recent(self) -> list[Solution]:
        """The planner's own recent solutions, oldest first (a copy)."""
        return list(self._recent)

    def remember(self, solution: Solution) -> None:
        """Add ``solution`` to the planner's memory (e.g. one kept from an earlier plan)."""
        self._recent.append(solution)
        del self._recent[: -self.memory]

    def _finish(self, plan, task, stats):
        from cimp.analysis.sequence import contact_sequence

        plan.terrain = self.terrain.geometry()
        plan.contact_sequence = contact_sequence(plan, force_tol=0.01 * self.robot.weight)
        plan.solver = stats
        plan.metrics.update(task.metrics(self.robot, plan))
        it = plan.iterate
        if it is not None and all(s["status"] in ("success", "acceptable") for s in stats):
            q0, v0 = task.start_state(self.robot)
            self._recent.append(Solution.of(task.parameters(), q0, v0, it))
            del self._recent[: -self.memory]
        return plan

    # -- judging -------------------------------------------------------------------------
    def model_path(self) -> Path:
        """The exact URDF of the planner's robot, written once to a temporary folder."""
        from cimp.run import write_model

        if self._model_dir is None:
            self._model_dir = tempfile.TemporaryDirectory(prefix="cimp-planner-")
        path = Path(self._model_dir.name) / "model.urdf"
        if not path.is_file():
            write_model(self.robot, path)
        return path

    def check(self, plan):
        """The independent check of ``plan`` (:func:`cimp.analysis.check.check_plan`)."""
        from cimp.analysis.check import check_plan

        return check_plan(plan, self.model_path())

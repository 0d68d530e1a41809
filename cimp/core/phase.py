"""Phase and Pipeline: one optimization phase, and an ordered list of them.

A :class:`Phase` is (dynamics, contact, relaxation with its eps schedule, terrain
override, transcription, solver, warm start) — an "optimization phase" in the paper's
sense. :meth:`Phase.run` transcribes it, takes its initial guess from the warm start,
solves once per eps of the schedule (each solve warm-started primal-dual from the
last, the NLP unchanged since eps is a parameter) and returns the Plan. A
:class:`Pipeline` runs phases in order, each seeing the plans of those before it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from cimp.core.diagnosis import diagnose, format_diagnosis
from cimp.core.errors import SolveFailed
from cimp.core.solver import WarmStart


@dataclass(frozen=True)
class Phase:
    """One optimization phase. ``terrain`` overrides the task's terrain when given."""

    name: str
    dynamics: object
    contact: object
    relaxation: object
    transcription: object
    solver: object
    warmstart: object
    terrain: object | None = None
    #: ``{N, h}`` overriding the task's grid for this phase
    grid: dict = field(default_factory=dict)
    #: transcribed problems by (robot, task structure, terrain): a new goal is a new NLP
    #: parameter value, not a new NLP
    _problems: dict = field(default_factory=dict, compare=False, repr=False)

    def problem(self, robot, task, terrain):
        """``(problem, built)``: the transcribed problem of this phase, built once per robot, task
        structure and terrain; ``built`` tells whether this call built it."""
        import json

        structure = {k: v for k, v in task.config.model_dump().items() if k not in task.parameters()}
        key = (id(robot), type(task).__name__, json.dumps(structure, sort_keys=True, default=str),
               type(terrain).__name__, json.dumps(terrain.config.model_dump(), sort_keys=True, default=str))
        built = key not in self._problems
        if built:
            t0 = time.perf_counter()
            prob = self.transcription.transcribe(robot, task, terrain, self.dynamics, self.contact,
                                                 self.relaxation)
            prob.transcribe_time = time.perf_counter() - t0
            self._problems[key] = (robot, prob)  # the robot is kept alive with its id
        return self._problems[key][1], built

    def run(self, robot, task, terrain, previous: list, *, log=None):
        """Solve this phase; return its Plan (raises :class:`SolveFailed` keeping the last iterate)."""
        from cimp.core.warmstarts import signature

        terrain = self.terrain or terrain
        if self.grid:
            from cimp.core.component import validate_params

            params = validate_params(type(task).Config, {**task.config.model_dump(), **self.grid},
                                     f"phase {self.name!r} grid")
            task = type(task)(params)
        problem, built = self.problem(robot, task, terrain)
        build = problem.transcribe_time if built else 0.0
        nlp = problem.nlp
        if log:
            log(f"[{self.name}] NLP {nlp.nx} variables, {nlp.ng} constraints, built in {build:.2f} s")
        guess = self.warmstart.guess(problem, previous, robot, task)
        x0, lam_x, lam_g, level = guess.x0, guess.lam_x0, guess.lam_g0, guess.level
        stats, result = [], None
        for i, eps in enumerate(self.relaxation.schedule()):
            progress = None
            if log:
                def progress(it, f, inf, eps=eps):
                    log(f"[{self.name} eps={eps:.0e}] it {it:4d}  cost {f: .6e}  inf {inf:.2e}")
            p = problem.params(eps=eps, **task.parameters())
            result = self.solver.solve(nlp, x0=x0, p=p, lam_x0=lam_x, lam_g0=lam_g, warm=level, progress=progress)
            stats.append({"phase": self.name, "eps": eps, "nlp_variables": nlp.nx, "nlp_constraints": nlp.ng,
                          "nlp_build_time": build if i == 0 else 0.0, **result.summary()})
            if log:
                log(f"[{self.name} eps={eps:.0e}] {result.status.value}: {result.iterations} iterations, "
                    f"{result.solve_time:.3f} s (+{result.build_time:.2f} s solver build), cost {result.f:.6g}")
            if not result.status.ok:
                break
            x0, lam_x, lam_g, level = result.x, result.lam_x, result.lam_g, WarmStart.PRIMAL_DUAL
        plan = problem.reconstruct(result.x)
        plan.eps = float(self.relaxation.schedule()[len(stats) - 1]) * robot.weight
        plan.solver = stats
        plan.metrics["cost"] = float(result.f)
        plan.metrics["cost_terms"] = _cost_terms(nlp, result.x, p)
        plan.iterate = {"x": result.x, "lam_x": result.lam_x, "lam_g": result.lam_g,
                        "signature": signature(nlp)}
        if not result.status.ok:
            d = diagnose(nlp, result)
            if log:
                log(f"[{self.name}] " + format_diagnosis(d).replace("\n", f"\n[{self.name}] "))
            plan.metrics["diagnosis"] = d
            raise SolveFailed(f"phase {self.name!r}: {d['status']} ({d['raw_status']}); hint: {d['hint']}",
                              plan=plan, diagnosis=d)
        return plan


def _cost_terms(nlp, x, p) -> dict:
    """Value of every named cost term at ``x``."""
    import casadi as ca

    names = list(nlp.cost_terms)
    if not names:
        return {}
    fn = nlp.__dict__.get("_cost_terms_fn")
    if fn is None:  # built once per NLP, reused by every solve of a cached problem
        fn = ca.Function("cost_terms", [nlp.x, nlp.p], [nlp.cost_terms[n] for n in names])
        nlp.__dict__["_cost_terms_fn"] = fn
    out = fn(x, p)
    out = out if isinstance(out, (list, tuple)) else [out]
    return {n: float(v) for n, v in zip(names, out)}


@dataclass
class PipelineResult:
    """Plans of every phase, oldest first; ``plan`` is the last."""

    plans: list = field(default_factory=list)

    @property
    def plan(self):
        """The plan of the last phase."""
        return self.plans[-1]


@dataclass(frozen=True)
class Pipeline:
    """An ordered list of phases."""

    phases: tuple

    def run(self, robot, task, terrain, *, log=None) -> PipelineResult:
        """Run the phases in order. On a failed phase, :class:`SolveFailed` carries the
        plans of all phases so far (``exc.plans``), the failed one last."""
        out = PipelineResult()
        for phase in self.phases:
            try:
                out.plans.append(phase.run(robot, task, terrain, out.plans, log=log))
            except SolveFailed as exc:
                exc.plans = out.plans + [exc.plan]
                raise
        return out

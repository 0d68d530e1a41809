"""Phase: one optimization phase, and the workspace that holds what it builds.

A :class:`Phase` is (dynamics, contact, relaxation with its eps schedule, terrain
override, transcription, solver, warm start) — an "optimization phase" in the paper's
sense. It is immutable; what running it builds (the transcribed :class:`Problem` for a
robot, task structure and terrain, and the solver's data for that problem) lives in a
:class:`PhaseData` that the caller keeps (:meth:`Phase.create_data`), so a later run with
another goal reuses the NLP and the solver instance, and two callers never share state
by accident.

:meth:`Phase.run` transcribes (or reuses) the problem, takes its initial guess from the
warm start, solves once per eps of the schedule (each solve warm-started primal-dual
from the last, the NLP unchanged since eps is a parameter) and returns the Plan.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from cimp.core.component import validate_params
from cimp.core.diagnosis import diagnose, format_diagnosis
from cimp.core.errors import SolveFailed
from cimp.core.solver import WarmStart


class PhaseData:
    """The workspace of one :class:`Phase`: problems by (robot, task structure, terrain)
    key, each with its solver data and cost-term Function. Not thread-safe."""

    def __init__(self):
        self.problems: dict[str, tuple] = {}

    def __len__(self) -> int:
        return len(self.problems)


def _structure_key(robot, task, terrain) -> str:
    """Everything a transcribed problem depends on except the task's NLP parameters and
    its initial state (both NLP data)."""
    params = set(task.parameters()) | {"initial_state"}
    structure = {k: v for k, v in task.config.model_dump(mode="json").items() if k not in params}
    return json.dumps(
        [
            robot.key(),
            type(task).__module__ + ":" + type(task).__qualname__,
            structure,
            terrain.key(),
        ],
        sort_keys=True,
        default=str,
    )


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
    #: task parameters overriding the task's for this phase: its grid (``N``, ``h``) and the
    #: phase's ``task_params``
    grid: dict = field(default_factory=dict)

    def create_data(self) -> PhaseData:
        """A fresh, empty workspace for this phase."""
        return PhaseData()

    def task_for(self, task):
        """``task`` on this phase's grid and with its task parameters (itself when the phase
        overrides none)."""
        if not self.grid:
            return task
        params = validate_params(
            type(task).Config,
            {**task.config.model_dump(), **self.grid},
            f"phase {self.name!r} task_params",
        )
        return type(task)(params)

    def problem(self, robot, task, terrain, data: PhaseData):
        """``(problem, solver_data, cost_terms, built)``: the transcribed problem of ``task``
        (already on this phase's grid) from ``data``, built and stored there on first use,
        with its solver data and cost-term Function."""
        key = _structure_key(robot, task, terrain)
        built = key not in data.problems
        if built:
            prob = self.transcription.transcribe(
                robot, task, terrain, self.dynamics, self.contact, self.relaxation
            )
            data.problems[key] = (
                prob,
                self.solver.create_data(prob.nlp),
                _cost_terms_function(prob.nlp),
            )
        return (*data.problems[key], built)

    def run(
        self,
        robot,
        task,
        terrain,
        previous: list,
        *,
        data: PhaseData | None = None,
        log=None,
        guess=None,
        schedule: list[float] | None = None,
    ):
        """Solve this phase; return its Plan (raises :class:`SolveFailed` keeping the last iterate).

        ``data`` is the phase's workspace (:meth:`create_data`); without it the problem is
        built afresh and dropped afterwards. ``guess`` (a
        :class:`~cimp.core.warmstart.Guess` for this phase's NLP) replaces the warm start's,
        and ``schedule`` the relaxation's eps schedule: a replan from a known iterate
        solves at the final eps only.
        """
        terrain = self.terrain or terrain
        task = self.task_for(task)
        data = data if data is not None else self.create_data()
        problem, solver_data, terms, built = self.problem(robot, task, terrain, data)
        build = problem.transcribe_time if built else 0.0
        nlp = problem.nlp
        if log:
            log(
                f"[{self.name}] NLP {nlp.nx} variables, {nlp.ng} constraints, "
                f"built in {build:.2f} s"
            )
        if guess is None:
            guess = self.warmstart.guess(problem, previous, robot, task)
        x0, lam_x, lam_g, level = guess.x0, guess.lam_x0, guess.lam_g0, guess.level
        stats, result, p = [], None, None
        schedule = list(schedule) if schedule is not None else self.relaxation.schedule()
        for i, eps in enumerate(schedule):
            progress = None
            if log:

                def progress(it, f, inf, eps=eps):
                    log(f"[{self.name} eps={eps:.0e}] it {it:4d}  cost {f: .6e}  inf {inf:.2e}")

            p = problem.params(task, eps=eps)
            result = self.solver.solve(
                nlp,
                x0=x0,
                p=p,
                lam_x0=lam_x,
                lam_g0=lam_g,
                warm=level,
                progress=progress,
                data=solver_data,
            )
            stats.append(
                {
                    "phase": self.name,
                    "eps": eps,
                    "nlp_variables": nlp.nx,
                    "nlp_constraints": nlp.ng,
                    "nlp_build_time": build if i == 0 else 0.0,
                    **result.summary(),
                }
            )
            if log:
                log(
                    f"[{self.name} eps={eps:.0e}] {result.status.value}: "
                    f"{result.iterations} iterations, "
                    f"{result.solve_time:.3f} s (+{result.build_time:.2f} s solver build), "
                    f"cost {result.f:.6g}"
                )
            if not result.status.ok:
                break
            x0, lam_x, lam_g, level = result.x, result.lam_x, result.lam_g, WarmStart.PRIMAL_DUAL
        plan = problem.reconstruct(result.x)
        plan.task = task.describe()
        plan.eps = float(schedule[len(stats) - 1]) * robot.weight
        plan.solver = stats
        plan.metrics["cost"] = float(result.f)
        plan.metrics["cost_terms"] = _cost_terms(terms, result.x, p)
        plan.iterate = {
            "x": result.x,
            "lam_x": result.lam_x,
            "lam_g": result.lam_g,
            "signature": nlp.signature(),
            "p": p,
        }
        if not result.status.ok:
            d = diagnose(nlp, result)
            extra = self.solver.failure_hint(result)
            if extra:
                d["hint"] = f"{d['hint'].rstrip()} {extra}"
            if log:
                log(f"[{self.name}] " + format_diagnosis(d).replace("\n", f"\n[{self.name}] "))
            plan.metrics["diagnosis"] = d
            raise SolveFailed(
                f"phase {self.name!r}: {d['status']} ({d['raw_status']}); hint: {d['hint']}",
                plan=plan,
                diagnosis=d,
            )
        return plan


def _cost_terms_function(nlp):
    """``(names, casadi.Function)`` evaluating every named cost term, or None without terms."""
    import casadi as ca

    names = list(nlp.cost_terms)
    if not names:
        return None
    return names, ca.Function("cost_terms", [nlp.x, nlp.p], [nlp.cost_terms[n] for n in names])


def _cost_terms(terms, x, p) -> dict:
    """Value of every named cost term at ``x``."""
    if terms is None:
        return {}
    names, fn = terms
    out = fn(x, p)
    out = out if isinstance(out, (list, tuple)) else [out]
    return {n: float(v) for n, v in zip(names, out)}

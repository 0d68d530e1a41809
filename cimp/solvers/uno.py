"""Uno (a unified SQP / interior-point framework) through casadi's ``uno`` nlpsol plugin.

A structurally different method for cross-checking IPOPT's plans: with the
``filtersqp`` preset it solves the HyL jump from the standing guess to IPOPT's
optimum, one to two orders of magnitude slower on N = 50.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from cimp.core.solver import Status, WarmStart
from cimp.solvers.nlpsol import NlpsolSolver


def _status(raw: str, stats: dict) -> Status:
    """cimp's status of a Uno solve from casadi's statistics."""
    unified = str(stats.get("unified_return_status", ""))
    raw = raw.lower()
    if stats.get("success") or unified == "SOLVER_RET_SUCCESS":
        return Status.SUCCESS
    if unified == "SOLVER_RET_LIMITED":
        return Status.MAX_ITER
    if "infeasible" in raw:
        return Status.INFEASIBLE
    return Status.ERROR


class Uno(NlpsolSolver):
    """Uno (Vanaret and Leyffer) via ``casadi.nlpsol('uno')``, shipped in the casadi wheel.

    A ``preset`` picks Uno's combination of ingredients: ``filtersqp`` (trust-region
    filter SQP with the BQPD active-set QP solver, the default), ``ipopt`` (a primal-dual
    interior-point method with a filter line search, linear algebra by MUMPS),
    ``funnelsqp`` (SQP with a funnel instead of a filter) or ``filterslp`` (sequential
    linear programming; slow, for comparison only).

    Warm starts: the primal point is always used; ``PRIMAL_DUAL`` also passes the
    multipliers. With the interior-point preset a warm start lowers the initial barrier
    parameter to ``warm_barrier_parameter`` and the push of the point into the interior
    (``barrier_push_variable_to_interior_k1`` / ``_k2``) to ``warm_push``, as cimp's IPOPT
    wrapper does with ``mu_init`` and the bound pushes; active-set presets need no
    translation. Uno silently ignores unknown names in ``options``: check their spelling
    against Uno's option list.
    """

    plugin = "uno"

    class Config(NlpsolSolver.Config):
        preset: Literal["filtersqp", "ipopt", "funnelsqp", "filterslp"] = "filtersqp"
        """Uno preset (its combination of globalization and subproblem methods)."""
        max_iterations: int = Field(default=1000, ge=1)
        """Maximum outer iterations."""
        primal_tolerance: float = Field(default=1.0e-8, gt=0.0)
        """Tolerance on the constraint violation (of the scaled NLP rows)."""
        dual_tolerance: float = Field(default=1.0e-8, gt=0.0)
        """Tolerance on the stationarity residual."""
        time_limit: float | None = Field(default=None, gt=0.0)
        """Wall-time limit (s); none by default."""
        warm_barrier_parameter: float = Field(default=1.0e-4, gt=0.0)
        """Initial barrier parameter of warm-started interior-point solves."""
        warm_push: float = Field(default=1.0e-6, gt=0.0)
        """Push into the interior of warm-started interior-point solves."""
        options: dict[str, Any] = Field(default_factory=dict)
        """Further Uno options, passed through (e.g. ``{TR_radius: 1.0}``)."""

    def uno_options(self, warm: WarmStart) -> dict:
        """The Uno options of one solve."""
        c = self.config
        opts: dict[str, Any] = {
            "preset": c.preset,
            "logger": "SILENT",
            "print_solution": False,
            "max_iterations": c.max_iterations,
            "primal_tolerance": c.primal_tolerance,
            "dual_tolerance": c.dual_tolerance,
        }
        if c.time_limit is not None:
            opts["time_limit"] = c.time_limit
        if warm is not WarmStart.COLD and c.preset == "ipopt":
            opts.update(
                {
                    "barrier_initial_parameter": c.warm_barrier_parameter,
                    "barrier_push_variable_to_interior_k1": c.warm_push,
                    "barrier_push_variable_to_interior_k2": c.warm_push,
                }
            )
        opts.update(c.options)
        return opts

    def options(self, warm: WarmStart) -> dict:
        """casadi's nlpsol options: :meth:`uno_options` under ``uno``."""
        return {"uno": self.uno_options(warm), "print_time": False}

    def status(self, raw, stats, result, nlp) -> Status:
        """From casadi's statistics (see :func:`_status`)."""
        return _status(raw, stats)

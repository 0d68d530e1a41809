"""Uno (a unified SQP / interior-point framework) through casadi's ``uno`` nlpsol plugin.

A structurally different method for cross-checking IPOPT's plans: with the
``filtersqp`` preset it solves the HyL jump from the standing guess to IPOPT's
optimum, one to two orders of magnitude slower on N = 50.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from cimp.core.solver import SCALAR, Status, WarmStart
from cimp.solvers.nlpsol import NlpsolSolver

_NAMES = """
primal_tolerance dual_tolerance loose_primal_tolerance loose_dual_tolerance
loose_tolerance_iteration_threshold max_iterations time_limit print_solution
diverging_iterate_threshold unbounded_objective_threshold residual_scaling_threshold
protect_actual_reduction_against_roundoff protected_actual_reduction_macheps_coefficient
print_subproblem use_function_scaling function_scaling_threshold armijo_decrease_fraction
armijo_tolerance switching_delta switching_infeasibility_exponent
sufficient_infeasibility_decrease_ratio filter_beta filter_gamma filter_ubd filter_fact
filter_capacity filter_sufficient_infeasibility_decrease_factor
filter_reset_iteration_threshold max_number_filter_resets funnel_kappa funnel_beta
funnel_gamma funnel_ubd funnel_fact funnel_update_strategy
funnel_require_acceptance_wrt_current_iterate LS_backtracking_ratio LS_min_step_length
LS_scale_duals_with_step_length SOC_max_iterations SOC_infeasibility_fraction
quasi_newton_memory_size quasi_newton_delta_lower_bound quasi_newton_delta_upper_bound
LBFGS_max_skips_before_reset LSR1_pivot_max_magnitude regularization_failure_threshold
primal_regularization_initial_factor regularization_increase_factor
dual_regularization_fraction primal_regularization_lb primal_regularization_decrease_factor
primal_regularization_fast_increase_factor primal_regularization_slow_increase_factor
threshold_unsuccessful_attempts TR_radius TR_increase_factor TR_decrease_factor
TR_aggressive_decrease_factor TR_activity_tolerance TR_min_radius TR_radius_reset_threshold
switch_to_optimality_requires_linearized_feasibility l1_constraint_violation_coefficient
barrier_initial_parameter barrier_default_multiplier barrier_tau_min barrier_k_sigma
barrier_k_mu barrier_theta_mu barrier_k_epsilon barrier_update_fraction
barrier_regularization_exponent barrier_small_direction_factor
barrier_push_variable_to_interior_k1 barrier_push_variable_to_interior_k2
barrier_damping_factor barrier_small_infeasibility_factor least_square_multiplier_max_norm
"""

#: Uno options known to compile nothing, load no library and write no file: tolerances,
#: limits, globalization, trust region, line search, regularization and barrier settings;
#: ingredients by name (``write_solution_to_file`` and ``libhsl_path`` are not on it, and
#: the linear, LP and QP solvers are the shipped MUMPS and BQPD)
SAFE_UNO_OPTIONS = {
    **dict.fromkeys(_NAMES.split(), SCALAR),
    "logger": frozenset({"SILENT", "DISCRETE", "WARNING", "INFO", "DEBUG", "DEBUG2", "DEBUG3"}),
    "hessian_model": frozenset({"exact", "LBFGS", "identity", "zero"}),
    "inertia_correction_strategy": frozenset({"primal", "primal_dual", "none"}),
    "progress_norm": frozenset({"L1", "L2", "INF"}),
    "residual_norm": frozenset({"L1", "L2", "INF"}),
    "filter_type": frozenset({"standard", "nonmonotone"}),
    "barrier_function": frozenset({"log"}),
    "globalization_mechanism": frozenset({"TR", "LS"}),
    "globalization_strategy": frozenset(
        {"l1_merit", "fletcher_filter_method", "waechter_filter_method", "funnel_method"}
    ),
    "constraint_relaxation_strategy": frozenset({"feasibility_restoration", "l1_relaxation"}),
    "inequality_handling_method": frozenset({"inequality_constrained", "interior_point"}),
    "linear_solver": frozenset({"MUMPS"}),
    "QP_solver": frozenset({"BQPD"}),
    "LP_solver": frozenset({"BQPD"}),
    "BQPD_kmax_heuristic": frozenset({"filtersqp"}),
}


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
        safe_options = SAFE_UNO_OPTIONS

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
        """Further Uno options (e.g. ``{TR_radius: 1.0}``), passed through if
        :data:`SAFE_UNO_OPTIONS` holds them."""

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

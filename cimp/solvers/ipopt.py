"""IPOPT (interior point; MUMPS, or cimp's own sparse LDLᵀ) through casadi, with the exact
Hessian of the SX graph."""

from __future__ import annotations

import contextlib
import os
import sys
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from cimp.core.solver import SCALAR, Status, WarmStart, refuse_unsafe
from cimp.solvers.nlpsol import NlpsolSolver

#: IPOPT's linear solvers that need nothing beyond the casadi wheel (the HSL solvers,
#: pardiso and wsmp load a shared library at run time)
SAFE_LINEAR_SOLVERS = frozenset({"mumps"})
#: the values of the ``linear_solver`` field: those and ``ldl``, cimp's own (cimp.solvers.ldl)
FIELD_LINEAR_SOLVERS = SAFE_LINEAR_SOLVERS | {"ldl"}

_NAMES = """
tol s_max max_iter max_wall_time max_cpu_time dual_inf_tol constr_viol_tol compl_inf_tol
acceptable_tol acceptable_iter acceptable_dual_inf_tol acceptable_constr_viol_tol
acceptable_compl_inf_tol acceptable_obj_change_tol diverging_iterates_tol mu_target
print_level print_user_options print_advanced_options print_info_string inf_pr_output
print_frequency_iter print_frequency_time sb print_timing_statistics timing_statistics
bound_relax_factor honor_original_bounds check_derivatives_for_naninf nlp_lower_bound_inf
nlp_upper_bound_inf fixed_variable_treatment jac_c_constant jac_d_constant hessian_constant
grad_f_constant kappa_d obj_scaling_factor nlp_scaling_max_gradient
nlp_scaling_obj_target_gradient nlp_scaling_constr_target_gradient nlp_scaling_min_value
bound_push bound_frac slack_bound_push slack_bound_frac constr_mult_init_max
bound_mult_init_val bound_mult_init_method least_square_init_primal least_square_init_duals
warm_start_init_point warm_start_bound_push warm_start_bound_frac warm_start_slack_bound_push
warm_start_slack_bound_frac warm_start_mult_bound_push warm_start_mult_init_max
warm_start_entire_iterate mu_strategy mu_oracle fixed_mu_oracle adaptive_mu_globalization
mu_init mu_max_fact mu_max mu_min mu_linear_decrease_factor mu_superlinear_decrease_power
mu_allow_fast_monotone_decrease barrier_tol_factor tau_min
adaptive_mu_restore_previous_iterate adaptive_mu_monotone_init_factor
adaptive_mu_kkterror_red_iters adaptive_mu_kkterror_red_fact quality_function_norm_type
quality_function_centrality quality_function_balancing_term
quality_function_max_section_steps quality_function_section_sigma_tol
quality_function_section_qf_tol sigma_max sigma_min line_search_method alpha_red_factor
accept_every_trial_step accept_after_max_steps alpha_for_y alpha_for_y_tol tiny_step_tol
tiny_step_y_tol watchdog_shortened_iter_trigger watchdog_trial_iter_max theta_max_fact
theta_min_fact eta_phi delta s_phi s_theta gamma_phi gamma_theta alpha_min_frac max_soc
kappa_soc obj_max_inc max_filter_resets filter_reset_trigger corrector_type
skip_corr_if_neg_curv skip_corr_in_monotone_mode corrector_compl_avrg_red_fact soc_method
nu_init nu_inc rho recalc_y recalc_y_feas_tol mehrotra_algorithm fast_step_computation
kappa_sigma expect_infeasible_problem expect_infeasible_problem_ctol
expect_infeasible_problem_ytol start_with_resto soft_resto_pderror_reduction_factor
max_soft_resto_iters required_infeasibility_reduction max_resto_iter
evaluate_orig_obj_at_resto_trial resto_penalty_parameter resto_proximity_weight
bound_mult_reset_threshold constr_mult_reset_threshold resto_failure_feasibility_threshold
min_refinement_steps max_refinement_steps residual_ratio_max residual_ratio_singular
residual_improvement_factor neg_curv_test_tol neg_curv_test_reg max_hessian_perturbation
min_hessian_perturbation perturb_inc_fact_first perturb_inc_fact perturb_dec_fact
first_hessian_perturbation jacobian_regularization_value jacobian_regularization_exponent
perturb_always_cd limited_memory_update_type limited_memory_max_history
limited_memory_max_skipping limited_memory_initialization limited_memory_init_val
limited_memory_init_val_max limited_memory_init_val_min limited_memory_special_for_resto
hessian_approximation_space linear_scaling_on_demand mumps_pivtol mumps_pivtolmax
mumps_mem_percent mumps_permuting_scaling mumps_pivot_order mumps_scaling mumps_dep_tol
derivative_test_perturbation derivative_test_tol derivative_test_print_all
derivative_test_first_index point_perturbation_radius
"""

#: IPOPT options known to compile nothing, load no library and read or write no file:
#: termination, output level, scaling, initialization, barrier, line search, restoration,
#: Hessian, MUMPS and derivative-test settings (``hsllib``, ``pardisolib``, ``output_file``,
#: ``file_print_level``, ``option_file_name``, ``print_options_documentation``,
#: ``dependency_detector``, ... are not on it)
SAFE_IPOPT_OPTIONS = {
    **dict.fromkeys(_NAMES.split(), SCALAR),
    "linear_solver": SAFE_LINEAR_SOLVERS,
    # mc19 (HSL) scaling loads a library
    "linear_system_scaling": frozenset({"none", "slack-based"}),
    "nlp_scaling_method": frozenset({"none", "user-scaling", "gradient-based"}),
    "hessian_approximation": frozenset({"exact", "limited-memory"}),
    "derivative_test": frozenset({"none", "first-order", "second-order", "only-second-order"}),
}

_STATUS = {
    "Solve_Succeeded": Status.SUCCESS,
    "Solved_To_Acceptable_Level": Status.ACCEPTABLE,
    "Maximum_Iterations_Exceeded": Status.MAX_ITER,
    "Maximum_CpuTime_Exceeded": Status.MAX_ITER,
    "Maximum_WallTime_Exceeded": Status.MAX_ITER,
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Restoration_Failed": Status.INFEASIBLE,
    "Search_Direction_Becomes_Too_Small": Status.ACCEPTABLE,
}


def barrier_floor(opts: dict) -> float:
    """The smallest barrier parameter IPOPT's monotone strategy keeps with these options:
    ``min(tol, compl_inf_tol) / (barrier_tol_factor + 1)`` (IPOPT's defaults for the
    options not given). A warm start's ``mu_init`` below it is raised to it at IPOPT's
    first barrier update, which moves the iterate off the point it was started from: on a
    HyL library replan at ``tol`` 1e-5, ``mu_init`` 1e-8 took a median of 11 iterations
    and the floor (9.1e-7) 8. Warm starts therefore start at no less than this floor
    (0 under ``mu_strategy: adaptive``, which has no such floor)."""
    if opts.get("mu_strategy", "monotone") != "monotone":
        return 0.0
    tol = min(float(opts.get("tol", 1.0e-8)), float(opts.get("compl_inf_tol", 1.0e-4)))
    return tol / (float(opts.get("barrier_tol_factor", 10.0)) + 1.0)


#: options already probed by :func:`_ipopt_refuses` (a sweep reads one config per point)
_PROBED: dict[str, tuple[str, str] | None] = {}


def _ipopt_refuses(options: dict) -> tuple[str, str] | None:
    """``(option, why)`` of the first entry of ``options`` that IPOPT refuses (a value of
    the wrong type or outside its range or choices, an option this build lacks), or None.
    Checked by building IPOPT on a one-variable NLP with all of them, then with each
    alone to name the culprit; remembered per process."""
    import json

    key = json.dumps(options, sort_keys=True, default=repr)
    if key in _PROBED:
        return _PROBED[key]
    import casadi as ca

    from cimp.core.solver import BUILD_LOCK

    def why_refused(opts) -> str | None:
        x = ca.SX.sym("x")
        try:
            with BUILD_LOCK, _quiet_stdout():  # casadi's symbolic layer is not thread-safe
                ca.nlpsol(
                    "options_check",
                    "ipopt",
                    {"x": x, "f": x * x},
                    {"ipopt": {**opts, "print_level": 0, "sb": "yes"}, "print_time": 0},
                )
        except RuntimeError as exc:
            text = str(exc)
            if "type mismatch" in text:
                return (
                    "a value of the wrong type; give the type IPOPT expects, e.g. max_iter: "
                    "1000 (a number; 1_000 is text in YAML 1.2)"
                )
            if "Invalid options" in text:
                return "a value outside the option's range or choices (see IPOPT's options)"
            return text.strip().splitlines()[-1]
        return None

    found, together = None, why_refused(options)
    if together is not None:
        for name, value in options.items():
            why = why_refused({name: value})
            if why is not None:
                found = (name, why)
                break
        else:  # refused together only
            found = (next(iter(options)), together)
    _PROBED[key] = found
    return found


@contextlib.contextmanager
def _quiet_stdout():
    """Python's ``sys.stdout`` and file descriptor 1 on the null device: IPOPT prints a
    refused option's documentation through casadi (to ``sys.stdout``) or straight to C's
    stdout."""
    import io

    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        with contextlib.redirect_stdout(io.StringIO()):
            yield
    finally:
        _flush_c_stdout()  # IPOPT's text sits in C's stdout buffer when fd 1 is a file
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def _flush_c_stdout() -> None:
    """``fflush(NULL)`` of the C library (C++'s ``std::cout`` writes through it)."""
    import ctypes

    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to call: nothing buffered to lose
        pass


class Ipopt(NlpsolSolver):
    """IPOPT via ``casadi.nlpsol('ipopt')``.

    Warm starts: ``PRIMAL`` and ``PRIMAL_DUAL`` set ``warm_start_init_point`` with small
    ``warm_start_bound_push`` / ``warm_start_bound_frac`` / ``warm_start_mult_bound_push``
    and a small ``mu_init`` (``warm_mu_init``): with IPOPT's default ``mu_init = 0.1`` a
    warm start is pushed back into the interior and mostly wasted.
    """

    plugin = "ipopt"
    reports_progress = True

    class Config(NlpsolSolver.Config):
        safe_options = SAFE_IPOPT_OPTIONS

        max_iter: int = Field(default=1000, ge=1)
        """Maximum IPOPT iterations."""
        tol: float = Field(default=1.0e-8, gt=0.0)
        """Convergence tolerance."""
        constr_viol_tol: float = Field(default=1.0e-9, gt=0.0)
        """Constraint violation tolerance (of the scaled NLP rows)."""
        acceptable_tol: float = Field(default=1.0e-6, gt=0.0)
        """IPOPT's ``acceptable_tol``."""
        acceptable_constr_viol_tol: float = Field(default=1.0e-8, gt=0.0)
        """IPOPT's ``acceptable_constr_viol_tol``: kept tight so that an "acceptable" plan
        still meets the dynamics to ~1e-6 N (rows are in body weights)."""
        linear_solver: str = "mumps"
        """Linear solver: ``mumps`` (in the casadi wheel) or ``ldl``, cimp's own sparse LDLᵀ
        (:mod:`cimp.solvers.ldl`: compiled once into the cache, loaded through MA27's
        interface; 2-3x faster per iteration on HyL, MUMPS without a C compiler). Any
        other (an HSL solver, pardiso) loads a library from elsewhere at run time and
        needs ``--allow-unsafe-solver-options``."""
        warm_mu_init: float = Field(default=1.0e-4, gt=0.0)
        """``mu_init`` of primal warm starts."""
        warm_dual_mu_init: float = Field(default=1.0e-6, gt=0.0)
        """``mu_init`` of primal-dual warm starts. Both warm ``mu_init`` start at no less than
        IPOPT's barrier floor for ``tol`` (:func:`barrier_floor`; 9.1e-7 at ``tol``
        1e-5), which IPOPT would otherwise raise them to after a few iterations."""
        warm_bound_push: float = Field(default=1.0e-6, gt=0.0)
        """``warm_start_bound_push`` / ``bound_frac`` / ``mult_bound_push`` of warm starts."""
        options: dict[str, Any] = Field(default_factory=dict)
        """Further IPOPT options (e.g. ``{mu_strategy: adaptive}``), passed through if
        :data:`SAFE_IPOPT_OPTIONS` holds them."""
        derivatives: Literal["graph", "knots"] = "graph"
        """How the constraint Jacobian and the Lagrangian Hessian are built: ``graph``,
        casadi differentiates the whole NLP graph; ``knots``, one SX Function per distinct
        knot, differentiated once and mapped over its knots (:mod:`cimp.core.knots`): the
        same derivatives, built in a fraction of the time for long horizons and many DoF
        (HyQ: docs/quadruped.md). With ``compile`` (or ``$CIMP_COMPILE``) the distinct knot
        Functions and their derivatives are compiled to C and cached
        (:mod:`cimp.core.compiled`), not the whole NLP."""
        threads: int = Field(default=1, ge=1, le=64)
        """Threads that evaluate the knot-by-knot derivatives (``derivatives: knots`` only;
        casadi's ``thread`` map over each group of identical knots). More than the machine's
        free cores only adds switching; a sweep's workers each use this many."""

        @model_validator(mode="after")
        def _threads_need_knots(self):
            if self.threads > 1 and self.derivatives != "knots":
                raise ValueError(
                    f"threads {self.threads} applies to derivatives 'knots' only: set "
                    "derivatives to 'knots' or threads to 1"
                )
            return self

        @model_validator(mode="after")
        def _options_have_ipopt_types(self):
            # IPOPT checks its options' types and values only when a solver is built,
            # which would end the run as an internal error after the NLP is transcribed
            # (and, in a pipeline, after the earlier phases are solved): an IPOPT built
            # for a one-variable NLP checks them here (:func:`_ipopt_refuses`). Not with
            # unsafe options allowed, which may load libraries.
            from cimp.core import solver as core

            if not self.options or core._unsafe_allowed:
                return self
            refused = _ipopt_refuses(self.options)
            if refused is not None:
                name, why = refused
                value = self.options[name]
                raise core._refusal(("options", name), f"IPOPT refuses {name} = {value!r}: {why}")
            return self

        @field_validator("linear_solver")
        @classmethod
        def _known_linear_solver(cls, value):
            if value not in FIELD_LINEAR_SOLVERS:
                refuse_unsafe(
                    (),
                    f"linear solver {value!r} loads a shared library at run time; "
                    f"safe: {', '.join(sorted(FIELD_LINEAR_SOLVERS))}",
                )
            return value

    def ipopt_options(self, warm: WarmStart) -> dict:
        """The IPOPT options of one solve."""
        c = self.config
        opts = {
            "max_iter": c.max_iter,
            "tol": c.tol,
            "constr_viol_tol": c.constr_viol_tol,
            "acceptable_tol": c.acceptable_tol,
            "acceptable_constr_viol_tol": c.acceptable_constr_viol_tol,
            "linear_solver": c.linear_solver,
            "print_level": 0,
            "sb": "yes",
        }
        if c.linear_solver == "ldl":
            from cimp.solvers import ldl

            opts.update(ldl.ipopt_options() or {"linear_solver": "mumps"})
        if warm is not WarmStart.COLD:
            push = c.warm_bound_push
            opts.update(
                {
                    "warm_start_init_point": "yes",
                    "warm_start_bound_push": push,
                    "warm_start_bound_frac": push,
                    "warm_start_slack_bound_push": push,
                    "warm_start_slack_bound_frac": push,
                    "warm_start_mult_bound_push": push,
                    "mu_init": c.warm_dual_mu_init
                    if warm is WarmStart.PRIMAL_DUAL
                    else c.warm_mu_init,
                }
            )
        opts.update(c.options)
        if warm is not WarmStart.COLD and "mu_init" not in c.options:
            opts["mu_init"] = max(opts["mu_init"], barrier_floor(opts))
        return opts

    def options(self, warm: WarmStart) -> dict:
        """casadi's nlpsol options: :meth:`ipopt_options` under ``ipopt``."""
        return {"ipopt": self.ipopt_options(warm), "print_time": False}

    def derivative_options(self, nlp) -> dict:
        """With ``derivatives: knots``: IPOPT's ``grad_f``, ``jac_g`` and ``hess_lag``
        Functions built knot by knot (:func:`cimp.core.knots.knot_derivatives`), and no
        parameter multipliers (``calc_lam_p``, which would differentiate the whole graph
        again); else none."""
        if self.config.derivatives != "knots":
            return {}
        from cimp.core import compiled
        from cimp.core.knots import knot_derivatives

        c = self.config
        how = compiled.mode(c.compile)
        d = knot_derivatives(nlp, c.threads, compile=how if how == "background" else how == "on")
        return {**d, "calc_lam_p": False}

    def failure_hint(self, result) -> str | None:
        """With cimp's LDLᵀ factorizing (``linear_solver: ldl``, a compiler present, and
        no ``options`` entry naming another solver), a pointer to MUMPS for a solve that
        ended otherwise than at its iteration cap: the LDLᵀ does not pivot, and on a
        nearly singular KKT matrix (e.g. a tight eps with no torque cost) IPOPT can fail
        with it where it converges with MUMPS."""
        if self.config.linear_solver != "ldl" or result.status is Status.MAX_ITER:
            return None
        from cimp.solvers import ldl

        lib = ldl.ipopt_options()  # {} without a compiler: IPOPT already used MUMPS
        opts = self.ipopt_options(WarmStart.COLD)
        if not lib or opts.get("linear_solver") != lib["linear_solver"]:
            return None
        return (
            "IPOPT factorized with cimp's LDLᵀ (linear_solver: ldl), which does not pivot; "
            "if the solve succeeds with linear_solver: mumps, the failure was the "
            "factorization's."
        )

    def status(self, raw, stats, result, nlp) -> Status:
        """IPOPT's return status mapped onto :class:`~cimp.core.solver.Status`."""
        return _STATUS.get(raw, Status.ERROR)

    def duals(self, nlp, lam_x0, lam_g0, warm):
        """Multipliers only with a primal-dual warm start."""
        return (lam_x0, lam_g0) if warm is WarmStart.PRIMAL_DUAL else (None, None)

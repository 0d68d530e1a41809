"""casadi's ``sqpmethod`` (SQP with a QP subsolver; ``qrqp`` by default)."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field, field_validator

from cimp.core.solver import SCALAR, Status, WarmStart, refuse_unsafe
from cimp.solvers.nlpsol import NlpsolSolver

# Options silencing each QP subsolver (the option names differ per plugin; passing
# qrqp's to another plugin is an "Unknown option" error). ``options.qpsol_options``
# is merged over these.
_QUIET_QPSOL = {
    "qrqp": {"print_iter": False, "print_header": False, "print_info": False},
    "osqp": {"osqp": {"verbose": False}},
    "qpoases": {"printLevel": "none"},
    "highs": {"highs": {"output_flag": False}},
}

#: options of casadi's Function / nlpsol / conic base classes known to be safe (no ``jit``,
#: ``compiler``, ``dump*``, ``monitor``, nested ``*_options`` or injected functions)
SAFE_CASADI_OPTIONS = dict.fromkeys(
    """expand error_on_fail print_time warn_initial_bounds eval_errors_fatal bound_consistency
    calc_lam_x calc_lam_p calc_f calc_g calc_multipliers min_lam show_eval_warnings
    regularity_check verbose verbose_init inputs_check detect_simple_bounds""".split(),
    SCALAR,
)

_QPOASES = """CPUtime boundRelaxation boundTolerance enableCholeskyRefactorisation
enableDriftCorrection enableEqualities enableFarBounds enableFlippingBounds enableFullLITests
enableInertiaCorrection enableNZCTests enableRamping enableRegularisation epsDen epsFlipping
epsIterRef epsLITests epsNZCTests epsNum epsRegularisation finalRamping growFarBounds
hessian_type initialFarBounds initialRamping initialStatusBounds maxDualJump maxPrimalJump
max_schur nWSR numRefinementSteps numRegularisationSteps printLevel schur sparse
terminationTolerance"""

_OSQP = """rho sigma max_iter eps_abs eps_rel eps_prim_inf eps_dual_inf alpha delta polish
polish_refine_iter verbose scaled_termination check_termination warm_start warm_starting
scaling adaptive_rho adaptive_rho_interval adaptive_rho_tolerance adaptive_rho_fraction
time_limit"""

_HIGHS = """output_flag log_to_console time_limit primal_feasibility_tolerance
dual_feasibility_tolerance ipm_optimality_tolerance optimality_tolerance solver presolve
parallel threads simplex_strategy simplex_scale_strategy random_seed objective_bound
infinite_cost infinite_bound small_matrix_value large_matrix_value simplex_iteration_limit
ipm_iteration_limit qp_iteration_limit highs_random_seed"""

_CONIC = dict.fromkeys(["error_on_fail", "print_time", "print_problem", "verbose"], SCALAR)

#: the QP subsolvers shipped in the casadi wheel that cimp knows how to silence, each with
#: the allow-list of its ``qpsol_options`` (qpOASES' ``linsol_plugin``, OSQP's
#: ``linsys_solver`` and HiGHS' file options are not on them)
SAFE_QPSOL_OPTIONS = {
    "qrqp": {
        **_CONIC,
        **dict.fromkeys(
            "constr_viol_tol dual_inf_tol max_iter min_lam print_header print_info "
            "print_iter print_lincomb".split(),
            SCALAR,
        ),
    },
    "qpoases": {**_CONIC, **dict.fromkeys(_QPOASES.split(), SCALAR)},
    "osqp": {
        **_CONIC,
        "warm_start_primal": SCALAR,
        "warm_start_dual": SCALAR,
        "osqp": dict.fromkeys(_OSQP.split(), SCALAR),
    },
    "highs": {**_CONIC, "highs": dict.fromkeys(_HIGHS.split(), SCALAR)},
}

#: sqpmethod's own options known to be safe (``qpsol`` and ``qpsol_options`` are checked
#: against :data:`SAFE_QPSOL_OPTIONS`; ``hess_lag`` and ``jac_fg`` inject functions)
SAFE_SQPMETHOD_OPTIONS = {
    **SAFE_CASADI_OPTIONS,
    **dict.fromkeys(
        """beta c1 convexify_margin elastic_mode gamma_0 gamma_1_min gamma_max init_feasible
        lbfgs_memory max_iter max_iter_eig max_iter_ls merit_memory min_iter min_step_size
        print_header print_iteration print_status second_order_corrections tol_du
        tol_pr""".split(),
        SCALAR,
    ),
    "convexify_strategy": frozenset({"NONE", "regularize", "eigen-reflect", "eigen-clip"}),
    "hessian_approximation": frozenset({"exact", "limited-memory"}),
}


def _drop_small(lam, inequality, threshold):
    """``lam`` with the entries of inequality rows below ``threshold`` in magnitude zeroed."""
    lam = np.array(lam, float, copy=True)
    lam[inequality & (np.abs(lam) < threshold)] = 0.0
    return lam


def _status(raw, stats):
    """cimp's status of an sqpmethod solve."""
    if stats.get("success"):
        return Status.SUCCESS
    if "max_iter" in raw.lower() or "maximum" in raw.lower():
        return Status.MAX_ITER
    if "infeasib" in raw.lower():
        return Status.INFEASIBLE
    return Status.ERROR


class SqpMethod(NlpsolSolver):
    """casadi ``sqpmethod``: exact-Hessian SQP with a line search.

    Works best as a polishing phase warm-started near a solution (it has no barrier to
    keep complementarity pairs apart); from a standing guess prefer IPOPT.
    """

    plugin = "sqpmethod"

    class Config(NlpsolSolver.Config):
        safe_options = SAFE_SQPMETHOD_OPTIONS

        max_iter: int = Field(default=200, ge=1)
        """Maximum SQP iterations."""
        qpsol: str = "qrqp"
        """QP subsolver plugin: ``qrqp``, ``qpoases``, ``osqp`` or ``highs`` (others need
        ``--allow-unsafe-solver-options``)."""
        tol_pr: float = Field(default=1.0e-8, gt=0.0)
        """Primal infeasibility tolerance."""
        tol_du: float = Field(default=1.0e-6, gt=0.0)
        """Dual infeasibility tolerance."""
        dual_drop: float = Field(default=1.0e-6, ge=0.0)
        """Warm-start multipliers of inequality rows and bounds with a magnitude below this
        are set to zero before the solve. An interior-point solution (IPOPT's) carries
        small nonzero multipliers on every inactive inequality; an active-set QP subsolver
        (qrqp) reads each as an active constraint and then drops them one QR
        factorization at a time."""
        options: dict[str, Any] = Field(default_factory=dict)
        """Further sqpmethod options, passed through if :data:`SAFE_SQPMETHOD_OPTIONS`
        holds them; ``qpsol_options`` is checked against the subsolver's list in
        :data:`SAFE_QPSOL_OPTIONS`."""

        @field_validator("qpsol")
        @classmethod
        def _shipped_qpsol(cls, value):
            if value not in SAFE_QPSOL_OPTIONS:
                refuse_unsafe(
                    (),
                    f"QP subsolver {value!r} is not one of the shipped ones known to be safe "
                    f"({', '.join(sorted(SAFE_QPSOL_OPTIONS))})",
                )
            return value

        def option_rules(self):
            """:data:`SAFE_SQPMETHOD_OPTIONS` with the ``qpsol_options`` of ``qpsol``."""
            return {**self.safe_options, "qpsol_options": SAFE_QPSOL_OPTIONS.get(self.qpsol, {})}

    def options(self, warm: WarmStart) -> dict:
        """sqpmethod's options, with a quiet QP subsolver (``options.qpsol_options`` merged in)."""
        c = self.config
        opts = {
            "max_iter": c.max_iter,
            "qpsol": c.qpsol,
            "tol_pr": c.tol_pr,
            "tol_du": c.tol_du,
            "print_time": False,
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "error_on_fail": False,
        }
        options = dict(c.options)
        qp_opts = {"error_on_fail": False, **_QUIET_QPSOL.get(c.qpsol, {})}
        qp_opts.update(options.pop("qpsol_options", {}) or {})
        opts["qpsol_options"] = qp_opts
        opts.update(options)
        return opts

    def status(self, raw, stats, result, nlp) -> Status:
        """From casadi's ``success`` flag and the raw status text."""
        return _status(raw, stats)

    def duals(self, nlp, lam_x0, lam_g0, warm):
        """Every given multiplier, with the small ones of inequality rows and bounds dropped."""
        if lam_x0 is not None:
            lam_x0 = _drop_small(lam_x0, nlp.lbx < nlp.ubx, self.config.dual_drop)
        if lam_g0 is not None:
            lam_g0 = _drop_small(lam_g0, nlp.lbg < nlp.ubg, self.config.dual_drop)
        return lam_x0, lam_g0

"""``sleqp``: SLEQP (an SLP-EQP active-set trust-region method) through casadi ``nlpsol``."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field

from cimp.core.solver import SCALAR, Status, WarmStart
from cimp.solvers.nlpsol import NlpsolSolver

#: SLEQP settings known to compile nothing, load no library and write no file (every
#: setting is a tolerance, a limit or an algorithmic choice; the allow-list still keeps
#: what a config may pass to the library closed)
SAFE_SLEQP_OPTIONS = dict.fromkeys(
    """zero_eps eps obj_lower deadpoint_bound feas_tol slack_tol stat_tol accepted_reduction
    deriv_pert deriv_tol cauchy_tau cauchy_eta linesearch_tau linesearch_eta linesearch_cutoff
    newton_relative_tolerance max_newton_iterations deriv_check hess_eval bfgs_sizing
    tr_solver polishing_type step_rule linesearch parametric_cauchy initial_tr_choice
    dual_estimation_type quasi_newton_num_iterates enable_preprocessor
    enable_restoration_phase perform_newton_step perform_soc use_quadratic_model
    always_warm_start_lp lp_resolves""".split(),
    SCALAR,
)

#: SLEQP's final states (casadi's ``return_status``) that mean a limit was hit.
_LIMITS = ("iteration limit", "time limit", "manual abort")


def _violation(nlp, g: np.ndarray, x: np.ndarray) -> float:
    """Largest violation of the constraint rows and variable bounds (NLP units)."""
    rows = np.maximum(np.maximum(nlp.lbg - g, g - nlp.ubg), 0.0)
    bounds = np.maximum(np.maximum(nlp.lbx - x, x - nlp.ubx), 0.0)
    return float(max(rows.max(initial=0.0), bounds.max(initial=0.0)))


def _status(raw: str, violation: float, feas_tol: float) -> Status:
    """cimp's status of a SLEQP solve.

    casadi's SLEQP interface reports ``success`` (and, at an iteration limit, the
    unified status ``SOLVER_RET_SUCCESS``) for every finished solve, so the status is
    read from SLEQP's own final state, ``return_status``: ``optimal`` is ``SUCCESS``;
    ``iteration limit``, ``time limit`` and ``manual abort`` are ``MAX_ITER``;
    ``infeasible`` is ``INFEASIBLE``; a ``deadpoint`` (the trust radii shrank below
    ``deadpoint_bound``: no further progress) is ``INFEASIBLE`` when its iterate violates
    a row or bound by more than ``feas_tol`` — SLEQP stalls that way on infeasible
    problems, at a minimizer of the violation — and ``ERROR`` otherwise, like
    ``unbounded`` and anything else.
    """
    if raw == "optimal":
        return Status.SUCCESS
    if raw in _LIMITS:
        return Status.MAX_ITER
    if raw == "infeasible":
        return Status.INFEASIBLE
    if raw == "deadpoint" and violation > feas_tol:
        return Status.INFEASIBLE
    return Status.ERROR


class Sleqp(NlpsolSolver):
    """SLEQP (Hansknecht) via ``casadi.nlpsol('sleqp')``, shipped in the casadi wheel.

    Each iteration solves a linear program in an L-infinity trust region (LP solver
    HiGHS) to guess the active set, then an equality-constrained QP on that set (the
    EQP, with the exact Hessian of the Lagrangian by default) in a second, Euclidean,
    trust region (trlib); an exact (l1) penalty merit function accepts the steps. There
    is no barrier, so a complementarity pair may sit on its corner. On the hopper plan
    a polish after IPOPT stalls at a ``deadpoint`` (see the package README).

    Warm starts: SLEQP starts from ``x0`` only. casadi's interface hands SLEQP the primal
    point and no multipliers, so with ``PRIMAL_DUAL`` the passed ``lam_x0`` / ``lam_g0``
    are ignored: SLEQP estimates the multipliers itself at every iterate (least squares
    on the working set, ``dual_estimation_type``), and from the solution the first
    estimate is already the optimal one. What a warm start changes is the initial trust
    region: ``PRIMAL`` and ``PRIMAL_DUAL`` use SLEQP's ``Narrow`` choice (radius 1 in
    NLP units, the LP region shrunk by sqrt(nx)), so that the first steps stay near the
    good point; cold solves use ``cold_trust_region``. The returned multipliers are
    SLEQP's, in casadi's sign convention.

    Unknown names in ``options`` are errors ("Could not find option"); SLEQP's names
    are e.g. ``feas_tol``, ``stat_tol``, ``slack_tol``, ``deadpoint_bound``,
    ``hess_eval`` (``Exact``, ``SR1``, ``Damped BFGS``), ``perform_soc``,
    ``enable_restoration_phase``, ``max_newton_iterations``.
    """

    plugin = "sleqp"

    class Config(NlpsolSolver.Config):
        safe_options = SAFE_SLEQP_OPTIONS

        max_iter: int = Field(default=1000, ge=1)
        """Maximum SLEQP iterations."""
        feas_tol: float = Field(default=1.0e-8, gt=0.0)
        """Tolerance on the violation of constraint rows and bounds (NLP units)."""
        stat_tol: float = Field(default=1.0e-8, gt=0.0)
        """Tolerance on the stationarity residual."""
        slack_tol: float = Field(default=1.0e-8, gt=0.0)
        """Tolerance on complementary slackness."""
        time_limit: float | None = Field(default=None, gt=0.0)
        """Wall-time limit (s); none by default."""
        cold_trust_region: Literal["Narrow", "Wide"] = "Narrow"
        """Initial trust region of cold solves: ``Narrow`` (radius 1) or ``Wide``
        (radius sqrt(nx), Knitro's choice). Warm starts always use ``Narrow``."""
        print_level: int = Field(default=0, ge=0, le=3)
        """SLEQP's log level (0 errors only, 1 warnings, 2 information, 3 debugging);
        SLEQP's warnings (e.g. trust-region subproblem failures it recovers from) come out
        through casadi's warning channel."""
        options: dict[str, Any] = Field(default_factory=dict)
        """Further SLEQP settings (the ``sleqp`` dictionary), passed through if
        :data:`SAFE_SLEQP_OPTIONS` holds them."""

    def sleqp_options(self, warm: WarmStart) -> dict:
        """The casadi options (with the ``sleqp`` settings) of one solve."""
        c = self.config
        settings: dict[str, Any] = {
            "feas_tol": c.feas_tol,
            "stat_tol": c.stat_tol,
            "slack_tol": c.slack_tol,
            "initial_tr_choice": "Narrow" if warm is not WarmStart.COLD else c.cold_trust_region,
        }
        settings.update(c.options)
        opts: dict[str, Any] = {
            "max_iter": c.max_iter,
            "print_level": c.print_level,
            "print_time": False,
            "sleqp": settings,
        }
        if c.time_limit is not None:
            opts["max_wall_time"] = c.time_limit
        return opts

    def options(self, warm: WarmStart) -> dict:
        """casadi's nlpsol options of one solve (see :meth:`sleqp_options`)."""
        return self.sleqp_options(warm)

    def status(self, raw, stats, result, nlp) -> Status:
        """From SLEQP's final state and the iterate's violation (see :func:`_status`)."""
        return _status(raw, _violation(nlp, result.g, result.x), self.config.feas_tol)

    def duals(self, nlp, lam_x0, lam_g0, warm):
        """None: casadi's SLEQP interface does not use warm-start multipliers."""
        return None, None

"""IPOPT (interior point, MUMPS) through casadi, with the exact Hessian of the SX graph."""

from __future__ import annotations

from typing import Any

from pydantic import Field

from cimp.core.solver import Status, WarmStart
from cimp.solvers.nlpsol import NlpsolSolver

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
        """Linear solver (the casadi wheel ships mumps)."""
        warm_mu_init: float = Field(default=1.0e-4, gt=0.0)
        """``mu_init`` of primal warm starts."""
        warm_dual_mu_init: float = Field(default=1.0e-6, gt=0.0)
        """``mu_init`` of primal-dual warm starts."""
        warm_bound_push: float = Field(default=1.0e-6, gt=0.0)
        """``warm_start_bound_push`` / ``bound_frac`` / ``mult_bound_push`` of warm starts."""
        options: dict[str, Any] = Field(default_factory=dict)
        """Further IPOPT options, passed through (e.g. ``{mu_strategy: adaptive}``)."""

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
        return opts

    def options(self, warm: WarmStart) -> dict:
        """casadi's nlpsol options: :meth:`ipopt_options` under ``ipopt``."""
        return {"ipopt": self.ipopt_options(warm), "print_time": False}

    def status(self, raw, stats, result, nlp) -> Status:
        """IPOPT's return status mapped onto :class:`~cimp.core.solver.Status`."""
        return _STATUS.get(raw, Status.ERROR)

    def duals(self, nlp, lam_x0, lam_g0, warm):
        """Multipliers only with a primal-dual warm start."""
        return (lam_x0, lam_g0) if warm is WarmStart.PRIMAL_DUAL else (None, None)

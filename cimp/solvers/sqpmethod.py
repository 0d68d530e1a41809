"""casadi's ``sqpmethod`` (SQP with a QP subsolver; ``qrqp`` by default)."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from cimp.core.solver import Status, WarmStart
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
        max_iter: int = Field(default=200, ge=1)
        """Maximum SQP iterations."""
        qpsol: str = "qrqp"
        """QP subsolver plugin."""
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
        """Further sqpmethod options, passed through."""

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

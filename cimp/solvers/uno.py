"""Uno (unified nonlinear optimization) through casadi's ``uno`` nlpsol plugin."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from cimp.core.solver import Solver, Status
from cimp.solvers._casadi import get_solver, run


def _status(raw, stats):
    text = raw.lower()
    if stats.get("success"):
        return Status.SUCCESS
    if "iteration" in text or "time" in text:
        return Status.MAX_ITER
    if "infeasib" in text:
        return Status.INFEASIBLE
    return Status.ERROR


class Uno(Solver):
    """Uno with a filter SQP strategy (``preset: filtersqp``), exact Hessian.

    A second, structurally different method for cross-checking IPOPT's plans: it
    solves the HyL jump from the standing guess to the same optimum, but its QP
    subproblems are dense in casadi's interface, so it is one to two orders of
    magnitude slower than IPOPT on N = 50.
    """

    class Config(Solver.Config):
        preset: Literal["filtersqp", "ipopt", "byrd"] = "filtersqp"
        """Uno's strategy preset."""
        max_iterations: int = Field(default=1000, ge=1)
        """Maximum outer iterations."""
        options: dict[str, Any] = Field(default_factory=dict)
        """Further Uno options, passed through."""

    @classmethod
    def available(cls):
        import casadi as ca

        return (True, "") if ca.has_nlpsol("uno") else (False, "casadi has no uno plugin")

    def _solve(self, nlp, x0, p, lam_x0, lam_g0, warm, progress):
        c = self.config
        uno = {"preset": c.preset, "max_iterations": c.max_iterations, "logger": "SILENT", **c.options}
        opts = {"uno": uno, "print_time": False}
        key = ("uno", repr(sorted((k, repr(v)) for k, v in uno.items())))
        fn, build = get_solver(nlp, "uno", opts, key)
        return run(fn, nlp, x0, p, lam_x0, lam_g0, _status, "uno", build)

"""``sleqp``: SLEQP (an SLP-EQP active-set trust-region method) through casadi ``nlpsol``."""

from __future__ import annotations

import time
from typing import Any, Literal

import casadi as ca
import numpy as np
from pydantic import Field

from cimp.core.solver import Solver, SolveResult, Status, WarmStart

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


class Sleqp(Solver):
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

    class Config(Solver.Config):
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
        """Further SLEQP settings (the ``sleqp`` dictionary), passed through."""

    @classmethod
    def available(cls) -> tuple[bool, str]:
        """Whether casadi has its SLEQP plugin."""
        try:
            ok = ca.has_nlpsol("sleqp")
        except RuntimeError:
            ok = False
        return (True, "") if ok else (False, "casadi was built without the SLEQP plugin")

    def sleqp_options(self, warm: WarmStart) -> dict:
        """The casadi options (with the ``sleqp`` settings) of one solve."""
        c = self.config
        settings: dict[str, Any] = {"feas_tol": c.feas_tol, "stat_tol": c.stat_tol, "slack_tol": c.slack_tol,
                                    "initial_tr_choice": "Narrow" if warm is not WarmStart.COLD
                                    else c.cold_trust_region}
        settings.update(c.options)
        opts: dict[str, Any] = {"max_iter": c.max_iter, "print_level": c.print_level, "print_time": False,
                                "sleqp": settings}
        if c.time_limit is not None:
            opts["max_wall_time"] = c.time_limit
        return opts

    def _solve(self, nlp, x0, p, lam_x0, lam_g0, warm, progress) -> SolveResult:
        opts = self.sleqp_options(warm)
        key = ("sleqp", repr(sorted((k, repr(v)) for k, v in opts.items())))
        cache = nlp.__dict__.setdefault("_cimp_hopper_sleqp", {})
        build = 0.0
        if key not in cache:
            t0 = time.perf_counter()
            prob = {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": nlp.g}
            cache[key] = ca.nlpsol(nlp.name.replace("/", "_") + "_sleqp", "sleqp", prob, opts)
            build = time.perf_counter() - t0
        fn = cache[key]
        # lam_x0 / lam_g0 are not passed: casadi's SLEQP interface does not use them.
        args = {"x0": x0, "p": p, "lbx": nlp.lbx, "ubx": nlp.ubx, "lbg": nlp.lbg, "ubg": nlp.ubg}
        try:
            sol = fn(**args)
            stats = fn.stats()
        except RuntimeError as exc:
            return SolveResult(Status.ERROR, f"exception: {str(exc).splitlines()[-1]}", x0, np.zeros(nlp.nx),
                               np.zeros(nlp.ng), float("nan"), np.full(nlp.ng, np.nan), 0, 0.0, build, "sleqp")
        raw = str(stats.get("return_status", "unknown"))
        x = np.array(sol["x"]).reshape(-1)
        g = np.array(sol["g"]).reshape(-1)
        f = float(sol["f"])
        status = _status(raw, _violation(nlp, g, x), self.config.feas_tol)
        if not (np.all(np.isfinite(x)) and np.isfinite(f)):
            status = Status.ERROR
        keep = {k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))}
        return SolveResult(status, raw, x, np.array(sol["lam_x"]).reshape(-1), np.array(sol["lam_g"]).reshape(-1),
                           f, g, int(stats.get("iter_count", 0)), 0.0, build, "sleqp", keep)

"""Solver: NLP -> SolveResult.

Contract
--------
:meth:`Solver.solve` (public, validates) calls :meth:`Solver._solve` (the backend).
It receives the :class:`~cimp.core.nlp.NLP`, an initial point, the parameter vector
and, for warm starts, the dual values and a :class:`WarmStart` level; each backend
translates the level into its own options (IPOPT: ``warm_start_init_point``, a small
``mu_init``, small bound pushes). What a backend builds for an NLP (a casadi ``nlpsol``
instance per option set) lives in a :class:`SolverData` made by
:meth:`Solver.create_data` and kept by the caller: pass the same ``data`` to later solves
of the same NLP to reuse it; without ``data`` a solve builds afresh. The solver object
itself stays immutable. :meth:`Solver.available` reports whether the backend runs here.
``cimp.solvers.nlpsol.NlpsolSolver`` is the public base of casadi-backed solvers.
"""

from __future__ import annotations

import enum
import math
import time
from abc import abstractmethod
from dataclasses import dataclass, field

import numpy as np

from cimp.core.component import Component


class Status(enum.Enum):
    """Solver outcome, backend-independent (the raw status is kept beside it)."""

    SUCCESS = "success"
    ACCEPTABLE = "acceptable"
    MAX_ITER = "max_iter"
    INFEASIBLE = "infeasible"
    ERROR = "error"

    @property
    def ok(self) -> bool:
        """True for ``SUCCESS`` and ``ACCEPTABLE``: the iterate is a usable plan."""
        return self in (Status.SUCCESS, Status.ACCEPTABLE)


class WarmStart(enum.Enum):
    """How much of an earlier iterate the solve starts from."""

    COLD = "cold"  #: primal guess only, default barrier start
    PRIMAL = "primal"  #: a good primal guess: start close to it
    PRIMAL_DUAL = "primal_dual"  #: primal and dual values of the same NLP


@dataclass
class SolveResult:
    """What a solve returns.

    ``x``, ``lam_x`` (nx,), ``lam_g`` (ng,) are the final primal and dual iterate in
    NLP (scaled) units; ``g`` the constraint values; ``iterations`` the solver's count;
    ``solve_time`` the wall time of the solve and ``build_time`` that of creating the
    backend (both s); ``stats`` the backend's raw statistics.
    """

    status: Status
    raw_status: str
    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    f: float
    g: np.ndarray
    iterations: int
    solve_time: float
    build_time: float
    solver: str = ""
    stats: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-friendly key figures."""
        return {
            "solver": self.solver,
            "status": self.status.value,
            "raw_status": self.raw_status,
            "iterations": self.iterations,
            "solve_time": self.solve_time,
            "build_time": self.build_time,
            "cost": self.f if math.isfinite(self.f) else None,
        }


class SolverData:
    """The workspace of one solver on one NLP: backend instances by option key.

    Not thread-safe: one solve at a time per data object.
    """

    def __init__(self, nlp):
        self.nlp = nlp
        self.instances: dict = {}

    def get(self, key, build):
        """The instance stored under ``key``, built by ``build()`` on first use; returns
        ``(instance, build_time)`` with ``build_time`` 0 on reuse."""
        if key in self.instances:
            return self.instances[key], 0.0
        t0 = time.perf_counter()
        self.instances[key] = build()
        return self.instances[key], time.perf_counter() - t0


class Solver(Component):
    """Base class of NLP solvers. See the module docstring."""

    group = "solvers"

    def create_data(self, nlp) -> SolverData:
        """A fresh workspace of this solver for ``nlp``."""
        return SolverData(nlp)

    def solve(
        self,
        nlp,
        *,
        x0,
        p,
        lam_x0=None,
        lam_g0=None,
        warm: WarmStart = WarmStart.COLD,
        progress=None,
        data: SolverData | None = None,
    ) -> SolveResult:
        """Solve ``nlp`` from ``x0`` with parameters ``p``.

        Parameters
        ----------
        nlp : NLP
        x0 : ndarray (nx,)
            Initial point (scaled units); clipped into the variable bounds
            (:meth:`~cimp.core.nlp.NLP.bounds` of ``p``).
        p : ndarray (np,)
        lam_x0, lam_g0 : ndarray, optional
            Dual values for a primal-dual warm start.
        warm : WarmStart
        progress : callable, optional
            ``progress(iteration, objective, infeasibility)`` called every iteration.
        data : SolverData, optional
            The workspace of earlier solves of ``nlp`` (from :meth:`create_data`).
        """
        ok, why = self.available()
        if not ok:
            from cimp.core.errors import PluginUnavailableError

            raise PluginUnavailableError(f"solver {type(self).__name__} is not available: {why}")
        lbx, ubx = nlp.bounds(p)  # parameterized bounds (e.g. the initial state) from p
        x0 = np.clip(np.asarray(x0, float), lbx, ubx)
        if not np.all(np.isfinite(x0)):
            bad = [nlp.locate_variable(i) for i in np.flatnonzero(~np.isfinite(x0))[:5]]
            raise ValueError(f"initial guess has non-finite entries: {', '.join(bad)}")
        if warm is WarmStart.PRIMAL_DUAL and (lam_x0 is None or lam_g0 is None):
            raise ValueError("a primal-dual warm start needs lam_x0 and lam_g0")
        if data is None:
            data = self.create_data(nlp)
        elif data.nlp is not nlp:
            raise ValueError("the solver data was made for another NLP")
        t0 = time.perf_counter()
        res = self._solve(data, x0, np.asarray(p, float), lam_x0, lam_g0, warm, progress)
        res.solve_time = time.perf_counter() - t0 - res.build_time
        return res

    @abstractmethod
    def _solve(self, data: SolverData, x0, p, lam_x0, lam_g0, warm, progress) -> SolveResult:
        """Backend solve of ``data.nlp``; ``build_time`` must be set to the time spent
        creating the backend (0 when ``data`` already held it)."""

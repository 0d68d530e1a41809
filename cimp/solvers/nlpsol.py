"""The public base of casadi ``nlpsol``-backed solvers: :class:`NlpsolSolver`.

A casadi-backed solver plugin says which ``nlpsol`` plugin it wraps, which options one
solve uses and how the plugin's raw status maps onto :class:`~cimp.core.solver.Status`;
the base builds the ``nlpsol`` instance once per option set (in the caller's
:class:`~cimp.core.solver.SolverData`), reports progress, runs it and packs the
:class:`~cimp.core.solver.SolveResult`. A plugin solver is then ~30 lines::

    class MySolver(NlpsolSolver):
        plugin = "sleqp"

        class Config(NlpsolSolver.Config):
            safe_options = {"feas_tol": SCALAR}  # what ``options`` may pass through
            max_iter: int = 1000

        def options(self, warm):
            opts = {"max_iter": self.config.max_iter, "print_time": False}
            return {**opts, "sleqp": dict(self.config.options)}

        def status(self, raw, stats, result, nlp):
            return Status.SUCCESS if raw == "optimal" else Status.ERROR

``options`` of every solver config is checked against ``Config.safe_options`` when the
config is validated (see "Configs are data" in :mod:`cimp.core.solver`): a plugin lists
the backend options known not to compile code, load a library or write a file.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import ClassVar, Literal

import casadi as ca
import numpy as np

from cimp.core import compiled
from cimp.core.solver import Solver, SolveResult, Status, WarmStart


class _Progress(ca.Callback):
    """casadi iteration callback reporting (iteration, objective, infeasibility)."""

    def __init__(self, nlp):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.np_ = nlp.nx, nlp.ng, nlp.p.shape[0]
        self.lbg, self.ubg = nlp.lbg, nlp.ubg
        self.fn = None
        self.it = 0
        self.construct("cimp_progress", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n in ("f",):
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        if n == "lam_p":
            return ca.Sparsity.dense(self.np_)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        if self.fn is not None:
            g = np.array(arg[ca.nlpsol_out().index("g")]).reshape(-1)
            inf = float(
                np.max(np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0), initial=0.0)
            )
            self.fn(self.it, float(arg[ca.nlpsol_out().index("f")]), inf)
        self.it += 1
        return [0]


def exception_result(nlp, x0, exc: Exception, build_time: float, solver: str) -> SolveResult:
    """The :class:`~cimp.core.solver.SolveResult` of a backend call that raised ``exc``
    (e.g. a NaN in a function evaluation): status ``ERROR``, the initial point kept."""
    return SolveResult(
        Status.ERROR,
        f"exception: {str(exc).splitlines()[-1].strip()}",
        x0,
        np.zeros(nlp.nx),
        np.zeros(nlp.ng),
        float("nan"),
        np.full(nlp.ng, np.nan),
        0,
        0.0,
        build_time,
        solver,
        {},
    )


def _option_key(opts: dict) -> str:
    return repr(sorted((k, repr(v)) for k, v in opts.items()))


class NlpsolSolver(Solver):
    """Base class of solvers wrapping one casadi ``nlpsol`` plugin.

    Subclasses set :attr:`plugin` and implement :meth:`options`; they may override
    :meth:`status` (default: casadi's ``success`` flag), :meth:`duals` (which warm-start
    multipliers reach the backend) and :attr:`reports_progress`.
    """

    class Config(Solver.Config):
        compile: bool | Literal["background"] | None = None
        """Use compiled NLP functions from the on-disk cache (:mod:`cimp.core.compiled`);
        ``None`` follows ``$CIMP_COMPILE``. ``background`` (solvers that hand over their
        own derivatives, e.g. ``ipopt`` with ``derivatives: knots``): what the cache lacks
        is compiled by a detached process for later builds while this one runs
        uncompiled; ``$CIMP_COMPILE=0`` turns it off. Elsewhere it means no compile."""

    #: the casadi nlpsol plugin name (``ipopt``, ``sqpmethod``, ``uno``, ...)
    plugin: ClassVar[str] = ""
    #: whether the plugin calls casadi's ``iteration_callback`` every iteration
    reports_progress: ClassVar[bool] = False

    @classmethod
    def available(cls) -> tuple[bool, str]:
        """Whether casadi has the plugin."""
        try:
            ok = ca.has_nlpsol(cls.plugin)
        except RuntimeError:
            ok = False
        return (
            (True, "")
            if ok
            else (False, f"casadi was built without the {cls.plugin!r} nlpsol plugin")
        )

    @abstractmethod
    def options(self, warm: WarmStart) -> dict:
        """The casadi ``nlpsol`` options of one solve at warm-start level ``warm``."""

    def status(self, raw: str, stats: dict, result: SolveResult, nlp) -> Status:
        """cimp's status from the plugin's raw status, its statistics, the result (its
        ``x``, ``g``, ``f`` are set) and the NLP; default: casadi's ``success`` flag."""
        return Status.SUCCESS if stats.get("success") else Status.ERROR

    def derivative_options(self, nlp) -> dict:
        """Extra ``nlpsol`` options that hand the backend derivative Functions of ``nlp``
        instead of letting casadi differentiate the whole NLP graph; ``{}`` (the default)
        leaves the derivatives to casadi. When not empty, they are built with the solver
        (counted in its build time) and the whole-NLP compile of :mod:`cimp.core.compiled`
        is not used (the hook compiles what it hands over, if it does)."""
        return {}

    def duals(self, nlp, lam_x0, lam_g0, warm: WarmStart):
        """The multipliers passed to the backend: those of a ``PRIMAL_DUAL`` warm start,
        else none."""
        if warm is WarmStart.PRIMAL_DUAL:
            return lam_x0, lam_g0
        return None, None

    def _solve(self, data, x0, p, lam_x0, lam_g0, warm, progress) -> SolveResult:
        nlp = data.nlp
        opts = dict(self.options(warm))
        callback = None
        if progress is not None and self.reports_progress:
            callback, _ = data.get(("progress",), lambda: _Progress(nlp))
            callback.fn, callback.it = progress, 0
            opts["iteration_callback"] = callback
        key = (
            self.plugin,
            _option_key({k: v for k, v in opts.items() if k != "iteration_callback"}),
            callback is not None,
        )
        prob = {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": nlp.g}
        name = nlp.name.replace("/", "_")

        def build_fn():
            own = self.derivative_options(nlp)
            if own:
                return ca.nlpsol(name, self.plugin, prob, {**opts, **own})
            if compiled.enabled(self.config.compile):
                return compiled.nlpsol(name, self.plugin, nlp, opts)
            return ca.nlpsol(name, self.plugin, prob, opts)

        fn, build = data.get(key, build_fn)
        lam_x0, lam_g0 = self.duals(nlp, lam_x0, lam_g0, warm)
        try:
            return self._run(fn, nlp, x0, p, lam_x0, lam_g0, build)
        finally:
            if callback is not None:
                callback.fn = None

    def _run(self, fn, nlp, x0, p, lam_x0, lam_g0, build_time) -> SolveResult:
        name = self.plugin
        lbx, ubx = nlp.bounds(p)
        args = {"x0": x0, "p": p, "lbx": lbx, "ubx": ubx, "lbg": nlp.lbg, "ubg": nlp.ubg}
        if lam_x0 is not None:
            args["lam_x0"] = lam_x0
        if lam_g0 is not None:
            args["lam_g0"] = lam_g0
        try:
            sol = fn(**args)
        except RuntimeError as exc:  # evaluation errors (NaN in a function) surface here
            return exception_result(nlp, x0, exc, build_time, name)
        try:
            stats = fn.stats()
        except RuntimeError as exc:
            # casadi can fail to assemble the statistics of a solve that did return an
            # iterate (e.g. sqpmethod whose QP subsolver left no status string): keep the
            # iterate, report the status as unknown.
            stats = {
                "return_status": (
                    f"unknown (stats unavailable: {str(exc).splitlines()[-1].strip()})"
                ),
                "success": False,
            }
        raw = str(stats.get("return_status", "unknown"))
        x = np.array(sol["x"]).reshape(-1)
        f = float(sol["f"])
        iters = stats.get("iter_count")
        if iters is None and isinstance(stats.get("iterations"), dict):
            iters = stats["iterations"].get("iter", [0])[-1]
        keep = {k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))}
        res = SolveResult(
            Status.ERROR,
            raw,
            x,
            np.array(sol["lam_x"]).reshape(-1),
            np.array(sol["lam_g"]).reshape(-1),
            f,
            np.array(sol["g"]).reshape(-1),
            int(iters or 0),
            0.0,
            build_time,
            name,
            keep,
        )
        res.status = self.status(raw, stats, res, nlp)
        if not np.all(np.isfinite(x)) or not np.isfinite(f):
            res.status = Status.ERROR
        return res

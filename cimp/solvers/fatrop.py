"""fatrop (a Riccati-based interior-point solver for optimal control) through casadi.

fatrop exploits a stage structure: variables ordered ``x_0 u_0 x_1 u_1 ... x_N u_N``
and, per stage, the rows linking it to the next (``x_{k+1} - F(x_k, u_k) = 0``) then its
own rows. An NLP that records its stages (:attr:`~cimp.core.nlp.NLP.stages`, e.g. from
``backward_euler`` with ``layout: stagewise``) is permuted into that order and passed with
``structure_detection: manual``; any other NLP is solved as one stage
(``structure_detection: none``), which is how the conformance suite's small problems run.
fatrop's casadi interface ignores dual warm-start values; a warm start passes the primal
point only.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from pydantic import Field

from cimp.core import compiled
from cimp.core.solver import SolveResult, Status, WarmStart
from cimp.solvers.nlpsol import NlpsolSolver, exception_result


class Fatrop(NlpsolSolver):
    """fatrop via ``casadi.nlpsol('fatrop')``.

    Its defaults are the tolerances at which fatrop converges on contact-implicit plans
    (``tol`` 1e-4, ``constr_viol_tol`` 1e-6; at 1e-8 it stalls). A plan that must pass
    ``cimp check`` should be polished by a warm IPOPT phase (``same_structure``).
    """

    plugin = "fatrop"

    class Config(NlpsolSolver.Config):
        max_iter: int = Field(default=1000, ge=1)
        """Maximum fatrop iterations."""
        tol: float = Field(default=1.0e-4, gt=0.0)
        """Convergence tolerance."""
        constr_viol_tol: float = Field(default=1.0e-6, gt=0.0)
        """Constraint violation tolerance (of the scaled NLP rows)."""
        warm_mu_init: float = Field(default=1.0e-4, gt=0.0)
        """``mu_init`` of warm starts."""
        warm_bound_push: float = Field(default=1.0e-6, gt=0.0)
        """``bound_push`` / ``bound_frac`` of warm starts."""

    def fatrop_options(self, warm: WarmStart) -> dict:
        """The options passed to fatrop itself."""
        c = self.config
        opts = {
            "max_iter": c.max_iter,
            "tol": c.tol,
            "constr_viol_tol": c.constr_viol_tol,
            "print_level": 0,
        }
        if warm is not WarmStart.COLD:
            opts.update(
                {
                    "mu_init": c.warm_mu_init,
                    "bound_push": c.warm_bound_push,
                    "bound_frac": c.warm_bound_push,
                }
            )
        return opts

    def options(self, warm: WarmStart) -> dict:
        """casadi's nlpsol options (the stage structure is added per NLP)."""
        return {
            "fatrop": self.fatrop_options(warm),
            "print_time": False,
            "structure_detection": "none",
        }

    def status(self, raw, stats, result, nlp) -> Status:
        """From casadi's ``success`` flag and the unified return status."""
        if stats.get("success"):
            return Status.SUCCESS
        if "MAXITER" in str(stats.get("unified_return_status", "")).upper():
            return Status.MAX_ITER
        return Status.ERROR

    def duals(self, nlp, lam_x0, lam_g0, warm):
        """None: fatrop's casadi interface does not take multipliers."""
        return None, None

    def _solve(self, data, x0, p, lam_x0, lam_g0, warm, progress) -> SolveResult:
        nlp = data.nlp
        if not nlp.stages:
            return super()._solve(data, x0, p, lam_x0, lam_g0, warm, progress)
        perm, gperm, dims = data.get(("fatrop_stages",), lambda: _stage_order(nlp))[0]
        opts = dict(self.options(warm))
        opts.update({"structure_detection": "manual", "N": len(nlp.stages) - 1, **dims})
        key = ("fatrop", repr(sorted((k, repr(v)) for k, v in opts.items())))

        def build():
            prob = {"x": nlp.x[perm], "p": nlp.p, "f": nlp.f, "g": nlp.g[gperm]}
            name = nlp.name.replace("/", "_") + "_stages"
            if compiled.enabled(self.config.compile):
                return compiled.nlpsol(name, "fatrop", nlp, opts, prob=prob)
            return ca.nlpsol(name, "fatrop", prob, opts)

        fn, build_time = data.get(key, build)
        lbx, ubx = nlp.bounds(p)
        args = {
            "x0": x0[perm],
            "p": p,
            "lbx": lbx[perm],
            "ubx": ubx[perm],
            "lbg": nlp.lbg[gperm],
            "ubg": nlp.ubg[gperm],
        }
        try:
            sol = fn(**args)
            stats = fn.stats()
        except RuntimeError as exc:
            return exception_result(nlp, x0, exc, build_time, self.plugin)

        def back(values, order, n):
            out = np.zeros(n)
            out[order] = np.array(values).reshape(-1)
            return out

        x = back(sol["x"], perm, nlp.nx)
        res = SolveResult(
            Status.ERROR,
            str(stats.get("return_status", "unknown")),
            x,
            back(sol["lam_x"], perm, nlp.nx),
            back(sol["lam_g"], gperm, nlp.ng),
            float(sol["f"]),
            back(sol["g"], gperm, nlp.ng),
            int(stats.get("iter_count", 0)),
            0.0,
            build_time,
            self.plugin,
            {k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))},
        )
        res.status = self.status(res.raw_status, stats, res, nlp)
        if not np.all(np.isfinite(x)) or not np.isfinite(res.f):
            res.status = Status.ERROR
        return res


def _stage_order(nlp):
    """Variable and row permutations into stage order, and fatrop's ``nx``, ``nu``, ``ng``."""
    st = nlp.stages
    perm = np.concatenate([np.r_[s["x"], s["u"]] for s in st]).astype(int)
    gperm = np.concatenate([np.r_[s["link"], s["path"]] for s in st]).astype(int)
    dims = {
        "nx": [len(s["x"]) for s in st],
        "nu": [len(s["u"]) for s in st],
        "ng": [len(s["path"]) for s in st],
    }
    return perm, gperm, dims

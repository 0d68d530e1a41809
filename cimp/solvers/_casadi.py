"""Shared machinery of casadi ``nlpsol`` backends: caching, progress callback, results."""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from cimp.core.solver import SolveResult, Status


class _Progress(ca.Callback):
    """casadi iteration callback reporting (iteration, objective, infeasibility)."""

    def __init__(self, nlp, fn):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.np_ = nlp.nx, nlp.ng, nlp.p.shape[0]
        self.lbg, self.ubg = nlp.lbg, nlp.ubg
        self.fn = fn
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
        g = np.array(arg[ca.nlpsol_out().index("g")]).reshape(-1)
        inf = float(np.max(np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0), initial=0.0))
        self.fn(self.it, float(arg[ca.nlpsol_out().index("f")]), inf)
        self.it += 1
        return [0]


def solver_cache(owner) -> dict:
    return owner.__dict__.setdefault("_cimp_solvers", {})


def get_solver(nlp, plugin: str, options: dict, key) -> tuple[ca.Function, float]:
    """A casadi nlpsol for ``nlp``, created once per option set and cached on the NLP."""
    cache = solver_cache(nlp)
    if key in cache:
        return cache[key], 0.0
    t0 = time.perf_counter()
    prob = {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": nlp.g}
    fn = ca.nlpsol(nlp.name.replace("/", "_"), plugin, prob, options)
    cache[key] = fn
    return fn, time.perf_counter() - t0


def run(fn, nlp, x0, p, lam_x0, lam_g0, status_map, name, build_time) -> SolveResult:
    """Call an nlpsol Function and pack the result."""
    args = {"x0": x0, "p": p, "lbx": nlp.lbx, "ubx": nlp.ubx, "lbg": nlp.lbg, "ubg": nlp.ubg}
    if lam_x0 is not None:
        args["lam_x0"] = lam_x0
    if lam_g0 is not None:
        args["lam_g0"] = lam_g0
    try:
        sol = fn(**args)
    except RuntimeError as exc:  # evaluation errors (NaN in a function) surface here
        return SolveResult(Status.ERROR, f"exception: {exc}", x0, np.zeros(nlp.nx), np.zeros(nlp.ng),
                           float("nan"), np.full(nlp.ng, np.nan), 0, 0.0, build_time, name, {})
    try:
        stats = fn.stats()
    except RuntimeError as exc:
        # casadi can fail to assemble the statistics of a solve that did return an
        # iterate (e.g. sqpmethod whose QP subsolver left no status string): keep the
        # iterate, report the status as unknown.
        stats = {"return_status": f"unknown (stats unavailable: {str(exc).splitlines()[-1].strip()})",
                 "success": False}
    raw = str(stats.get("return_status", "unknown"))
    status = status_map(raw, stats)
    x = np.array(sol["x"]).reshape(-1)
    f = float(sol["f"])
    if not np.all(np.isfinite(x)) or not np.isfinite(f):
        status = Status.ERROR
    iters = int(stats.get("iter_count", stats.get("iterations", {}).get("iter", [0])[-1]
                          if isinstance(stats.get("iterations"), dict) else 0))
    keep = {k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))}
    return SolveResult(status, raw, x, np.array(sol["lam_x"]).reshape(-1), np.array(sol["lam_g"]).reshape(-1),
                       f, np.array(sol["g"]).reshape(-1), iters, 0.0, build_time, name, keep)

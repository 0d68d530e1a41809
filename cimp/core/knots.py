"""The derivatives of an NLP built knot by knot: one SX Function per distinct knot.

An :class:`~cimp.core.nlp.NLP` is one SX graph over all knots, and casadi's ``nlpsol``
differentiates all of it: the symbolic Jacobian and Lagrangian Hessian of the whole graph,
whose cost grows with the horizon and dominates building a solver for an 18-DoF robot.
But every constraint row of a cimp NLP knows its knot (:class:`~cimp.core.nlp.Block`), and
the rows of most knots are the same function of their own knot's variables (every interior
knot of a transcription). :func:`knot_derivatives` factors the graph by knot without
touching the transcription:

1. the rows of each knot become one SX Function of the variables they depend on (the
   columns of their Jacobian's sparsity) and the parameters; rows without a knot form one
   more group;
2. knots whose Functions are identical (compared by their serialization, with the
   variables renamed) share one; its Jacobian and the upper triangle of the Hessian of
   ``lam . rows`` are built once, symbolically, for the shared Function;
3. an MX graph calls each shared Function and its derivatives through ``Function.map``
   over its knots and scatters the results into the NLP's sparse Jacobian and Lagrangian
   Hessian (entries of a variable that several knots share are summed); the objective's
   gradient and Hessian come from its own, small, SX graph.

The result is the ``grad_f``, ``jac_g`` and ``hess_lag`` Functions IPOPT's casadi
interface accepts instead of deriving its own (``Ipopt.Config.derivatives: knots``). They
are the same derivatives with other rounding; ``tests/test_knots.py`` checks them against
casadi's at random points. Computed once per NLP and kept on it.
"""

from __future__ import annotations

from collections import defaultdict

import casadi as ca
import numpy as np


def _knot_rows(nlp) -> dict:
    """``knot -> row indices`` (ascending) of the NLP's constraints; ``None`` for rows
    without a knot."""
    out = defaultdict(list)
    for b in nlp.con_blocks.values():
        for k, entries in b.knot_entries().items():
            out[k].extend(entries.tolist())
    return {k: sorted(v) for k, v in out.items()}


def knot_functions(nlp) -> list[tuple]:
    """The NLP's constraints factored by knot: ``[(F, members), ...]``, one entry per
    distinct knot Function. ``F(z, p)`` is the rows of one knot as a function of the
    variables ``z`` they depend on and the parameters; ``members`` lists, per knot that
    shares ``F``, its constraint rows and the variable indices ``z`` stands for
    (``(rows, cols)``, ascending). Rows without a knot form one entry of their own."""
    x, p, g = nlp.x, nlp.p, nlp.g
    sp = ca.jacobian_sparsity(g, x)
    rr, cc = (np.asarray(a, int) for a in sp.get_triplet())
    cols_of = defaultdict(list)
    for r, c in zip(rr.tolist(), cc.tolist()):
        cols_of[r].append(c)
    groups: dict = {}
    by_knot = _knot_rows(nlp)
    order = sorted(k for k in by_knot if k is not None) + ([None] if None in by_knot else [])
    for k in order:
        rows = by_knot[k]
        cols = sorted({c for r in rows for c in cols_of[r]})
        z = ca.SX.sym("z", len(cols))
        expr = ca.substitute(g[rows], x[cols], z) if cols else g[rows]
        fn = ca.Function("knot", [z, p], [expr])
        key = ("rest",) if k is None else fn.serialize()
        groups.setdefault(key, (fn, []))[1].append((rows, cols))
    return list(groups.values())


def knot_jacobian(fn):
    """``J(z, p)``: the Jacobian in ``z`` of a knot Function ``F(z, p)``."""
    z, p = fn.sx_in()
    return ca.Function("knot_jac", [z, p], [ca.jacobian(fn(z, p), z)])


def knot_hessian(fn):
    """``H(z, p, lam)``: the upper triangle of the Hessian in ``z`` of ``lam . F(z, p)``."""
    z, p = fn.sx_in()
    lam = ca.SX.sym("lam", fn.size1_out(0))
    hess = ca.hessian(ca.dot(lam, fn(z, p)), z)[0]
    return ca.Function("knot_hess", [z, p, lam], [ca.triu(hess)])


def knot_groups(nlp) -> list[tuple]:
    """:func:`knot_functions` with each Function's derivatives: ``[(F, J, H, members),
    ...]``, ``J`` from :func:`knot_jacobian`, ``H`` from :func:`knot_hessian`."""
    return [(fn, knot_jacobian(fn), knot_hessian(fn), m) for fn, m in knot_functions(nlp)]


def _nonzeros(m):
    """The structural nonzeros of MX ``m`` as a column, in its (column-major) order."""
    return ca.vec(m.nz[:])


def _scatter(nrow: int, ncol: int, rows, cols, values):
    """The sparse ``nrow x ncol`` MX whose entry ``(rows[i], cols[i])`` is the sum of the
    ``values`` entries ``i`` mapped there (``values``: an MX column, one per triplet)."""
    rows, cols = np.asarray(rows, np.int64), np.asarray(cols, np.int64)
    uniq, where = np.unique(cols * nrow + rows, return_inverse=True)  # CCS order
    sp = ca.Sparsity.triplet(nrow, ncol, (uniq % nrow).tolist(), (uniq // nrow).tolist())
    if len(uniq) == len(rows):  # no entry repeats: a permutation
        return ca.MX(sp, values[np.argsort(where).tolist()])
    gather = ca.Sparsity.triplet(len(uniq), len(rows), where.tolist(), list(range(len(rows))))
    return ca.MX(sp, ca.mtimes(ca.DM(gather, 1.0), values))


def knot_derivatives(nlp, threads: int = 1, compile: bool | str = False) -> dict:
    """``{"grad_f", "jac_g", "hess_lag"}``: casadi Functions of the NLP's objective gradient,
    constraint Jacobian and Lagrangian Hessian (upper triangle), built knot by knot (see the
    module docstring), with the input and output names IPOPT's casadi interface expects.
    With ``threads > 1`` each map evaluates its knots on that many threads (casadi's
    ``thread`` map). With ``compile``, the distinct knot Functions and their derivatives
    (a handful of small Functions, whatever the horizon) are compiled to C and cached on
    disk (:func:`cimp.core.compiled.functions`); the maps call the compiled code. With
    ``compile="background"`` the Functions the cache lacks are compiled by a detached
    process for later builds and this one uses them uncompiled. Computed once per
    ``(threads, compile)`` and kept on ``nlp``."""
    threads = int(threads)
    if threads < 1:
        raise ValueError(f"threads must be at least 1, got {threads}")
    memo = nlp.__dict__.setdefault("_knot_derivatives", {})
    compile = "background" if compile == "background" else bool(compile)
    if (threads, compile) in memo:
        return memo[threads, compile]
    if compile:
        # keyed by each knot Function and what is derived from it: on a cache hit its
        # derivatives are not built in SX at all
        from cimp.core import compiled

        parts = knot_functions(nlp)
        wanted = []
        for fn, _ in parts:
            key = fn.serialize()
            wanted += [
                (("value", key), lambda fn=fn: fn),
                (("jacobian", key), lambda fn=fn: knot_jacobian(fn)),
                (("hessian", key), lambda fn=fn: knot_hessian(fn)),
            ]
        flat = compiled.functions(wanted, background=compile == "background")
        groups = [(*flat[3 * i : 3 * i + 3], m) for i, (_, m) in enumerate(parts)]
    else:
        groups = knot_groups(nlp)

    def mapped(fn, n):
        return fn.map(n, "thread", threads) if threads > 1 and n > 1 else fn.map(n)

    x, p, f = nlp.x, nlp.p, nlp.f
    nx, ng = nlp.nx, nlp.ng
    X, P = ca.MX.sym("x", nx), ca.MX.sym("p", p.shape[0])
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    g_parts, g_rows = [], []
    j_rows, j_cols, j_vals = [], [], []
    h_rows, h_cols, h_vals = [], [], []
    for fn, jac, hess, members in groups:
        n, (rows0, cols0) = len(members), members[0]
        C = np.array([c for _, c in members], dtype=np.int64).reshape(n, len(cols0)).T
        R = np.array([r for r, _ in members], dtype=np.int64).reshape(n, len(rows0)).T
        xk = ca.reshape(X[C.flatten(order="F").tolist()], C.shape[0], n)
        lk = ca.reshape(lam_g[R.flatten(order="F").tolist()], R.shape[0], n)
        pk = ca.repmat(P, 1, n)
        g_parts.append(ca.vec(mapped(fn, n)(xk, pk)))
        g_rows += R.flatten(order="F").tolist()
        a, b = (np.asarray(t, np.int64) for t in jac.sparsity_out(0).get_triplet())
        if len(a):
            j_vals.append(_nonzeros(mapped(jac, n)(xk, pk)))
            j_rows += R[a].flatten(order="F").tolist()
            j_cols += C[b].flatten(order="F").tolist()
        a, b = (np.asarray(t, np.int64) for t in hess.sparsity_out(0).get_triplet())
        if len(a):
            h_vals.append(_nonzeros(mapped(hess, n)(xk, pk, lk)))
            h_rows += C[a].flatten(order="F").tolist()
            h_cols += C[b].flatten(order="F").tolist()
    hf = ca.Function("obj_hess", [x, p], [ca.triu(ca.hessian(f, x)[0])])
    a, b = hf.sparsity_out(0).get_triplet()
    if len(a):
        h_vals.append(lam_f * _nonzeros(hf(X, P)))
        h_rows += list(a)
        h_cols += list(b)
    g = ca.vertcat(*g_parts)[np.argsort(g_rows, kind="stable").tolist()] if ng else ca.MX(0, 1)
    jac_g = _scatter(ng, nx, j_rows, j_cols, ca.vertcat(*j_vals)) if j_vals else ca.MX(ng, nx)
    hess_l = _scatter(nx, nx, h_rows, h_cols, ca.vertcat(*h_vals)) if h_vals else ca.MX(nx, nx)
    out = {
        "grad_f": ca.Function(
            "nlp_grad_f", [x, p], [f, ca.gradient(f, x)], ["x", "p"], ["f", "grad_f_x"]
        ),
        "jac_g": ca.Function("nlp_jac_g", [X, P], [g, jac_g], ["x", "p"], ["g", "jac_g_x"]),
        "hess_lag": ca.Function(
            "nlp_hess_l",
            [X, P, lam_f, lam_g],
            [hess_l],
            ["x", "p", "lam_f", "lam_g"],
            ["hess_gamma_x_x"],
        ),
    }
    memo[threads, compile] = out
    return out

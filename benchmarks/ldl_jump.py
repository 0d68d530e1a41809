"""IPOPT with MUMPS against IPOPT with cimp's sparse LDLᵀ (``linear_solver: ldl``,
cimp.solvers.ldl) on the same NLPs, side by side.

For the HyL jump at each N (and, with ``--hyq``, the ``hyq-jump`` preset's NLP) both
solvers are built on cimp's NLP once, then solved cold from the standing guess in
alternation, ``--repeats`` times each. IPOPT's own timing statistics split each solve
into the linear system (factorizations and back solves), function evaluations and the
rest. Also timed: one numeric factorization of the N = 50 jump's KKT sparsity pattern with
casadi's MUMPS and with casadi's own ``ldl`` (random values, a dominant diagonal), the
per-row cost that motivated cimp's solver.

    PYTHONPATH=. python benchmarks/ldl_jump.py --repeats 7 [--hyq] \\
        --out benchmarks/results/ldl_jump.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import casadi as ca
import numpy as np

from cimp.bench.machine import machine_info
from cimp.planner import Planner
from cimp.solvers import ldl
from cimp.warmstarts.builtin import Standing

BASE = {
    "tol": 1e-8,
    "constr_viol_tol": 1e-9,
    "acceptable_tol": 1e-6,
    "acceptable_constr_viol_tol": 1e-8,
    "print_level": 0,
    "sb": "yes",
}


def _problem(preset, overrides):
    planner = Planner(preset, overrides=overrides)
    prob = planner.last_problem
    nlp = prob.nlp
    task = planner.task
    p = prob.params(task, eps=planner.pipeline.phases[-1].relaxation.schedule()[-1])
    lbx, ubx = nlp.bounds(p)
    x0 = np.clip(Standing().guess(prob, [], planner.robot, task).x0, lbx, ubx)
    args = dict(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    return nlp, args


def _solvers(nlp, extra=None):
    prob = {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": nlp.g}
    opts = {**BASE, "print_timing_statistics": "no", **(extra or {})}
    return {
        name: ca.nlpsol(f"s_{name}", "ipopt", prob, {"ipopt": {**opts, **own}, "print_time": False})
        for name, own in (("mumps", {"linear_solver": "mumps"}), ("ldl", ldl.ipopt_options()))
    }


def _series(nlp, args, repeats, extra=None):
    solvers = _solvers(nlp, extra)
    rows = {k: [] for k in solvers}
    for _ in range(repeats):
        for name, s in solvers.items():
            t = time.perf_counter()
            sol = s(**args)
            dt = time.perf_counter() - t
            st = s.stats()
            evals = sum(v for k, v in st.items() if k.startswith("t_wall_nlp"))
            rows[name].append(
                {
                    "solve_time": dt,
                    "iterations": int(st["iter_count"]),
                    "status": st["return_status"],
                    "cost": float(sol["f"]),
                    "evaluations": evals,
                }
            )
    return rows


def _summary(rows):
    t = [r["solve_time"] for r in rows]
    it = rows[0]["iterations"]
    return {
        "solve_median": statistics.median(t),
        "iterations": it,
        "ms_per_iteration": 1e3 * statistics.median(t) / it,
        "evaluations_ms_per_iteration": 1e3
        * statistics.median(r["evaluations"] for r in rows)
        / it,
        "status": rows[0]["status"],
        "cost": rows[0]["cost"],
    }


def _factorizations(N=50, repeats=50):
    """One numeric factorization of the jump's KKT pattern: casadi's MUMPS vs its ``ldl``."""
    nlp, _ = _problem("hyl-jump", [f"task.params.N={N}"])
    x, g = nlp.x, nlp.g
    lam = ca.SX.sym("lam", g.numel())
    H = ca.hessian(nlp.f + ca.dot(lam, g), x)[0].sparsity()
    J = ca.jacobian(g, x).sparsity()
    n, m = x.numel(), g.numel()
    one = lambda sp: ca.DM(sp, 1.0)  # noqa: E731
    K = ca.blockcat([[one(H + ca.Sparsity.diag(n)), one(J.T)], [one(J), one(ca.Sparsity.diag(m))]])
    K = (K + K.T).sparsity()
    rng = np.random.default_rng(0)
    r, c = K.get_triplet()
    vals = {}
    for i, j in zip(r, c):
        if (j, i) not in vals:
            vals[(i, j)] = vals[(j, i)] = rng.uniform(-1, 1) + (20.0 if i == j else 0.0)
    A = ca.DM(K, [vals[(i, j)] for i, j in zip(r, c)])
    out = {"rows": K.size1(), "nonzeros": K.nnz()}
    for name in ("mumps", "ldl"):
        L = ca.Linsol(f"l_{name}", name, K)
        L.sfact(A)
        L.nfact(A)
        t = time.perf_counter()
        for _ in range(repeats):
            L.nfact(A)
        out[f"{name}_ms"] = 1e3 * (time.perf_counter() - t) / repeats
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--sizes", type=int, nargs="+", default=[25, 50, 100])
    ap.add_argument("--hyq", action="store_true", help="also the hyq-jump preset's NLP")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if ldl.library() is None:
        raise SystemExit("cimp's LDL cannot be compiled here (no C compiler)")
    results = {"machine": machine_info(), "repeats": a.repeats, "rows": []}
    results["factorization"] = _factorizations()
    print("factorization", results["factorization"], flush=True)
    cases = [("hyl-jump", N, [f"task.params.N={N}"]) for N in a.sizes]
    if a.hyq:
        cases.append(("hyq-jump", 30, []))
    for preset, N, overrides in cases:
        nlp, args = _problem(preset, overrides)
        extra = {"mumps_permuting_scaling": 0} if preset == "hyq-jump" else None
        repeats = min(a.repeats, 3) if preset == "hyq-jump" else a.repeats
        rows = _series(nlp, args, repeats, extra)
        row = {
            "preset": preset,
            "N": N,
            "variables": int(nlp.nx),
            "constraints": int(nlp.ng),
            "runs": rows,
            **{k: _summary(v) for k, v in rows.items()},
        }
        row["speedup"] = row["mumps"]["solve_median"] / row["ldl"]["solve_median"]
        results["rows"].append(row)
        print(
            f"{preset} N={N}: mumps {row['mumps']['solve_median']:.3f} s "
            f"({row['mumps']['iterations']} it), ldl {row['ldl']['solve_median']:.3f} s "
            f"({row['ldl']['iterations']} it), {row['speedup']:.2f}x",
            flush=True,
        )
        Path(a.out).write_text(json.dumps(results, indent=1, default=str))
    Path(a.out).write_text(json.dumps(results, indent=1, default=str))


if __name__ == "__main__":
    main()

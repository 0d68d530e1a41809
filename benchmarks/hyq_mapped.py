"""The NLP as mapped per-knot casadi Functions (MX) against the SX graph: build and solve.

cimp's NLP is one SX graph over all knots, and ``nlpsol`` differentiates all of it: the
build scales with the horizon. This benchmark factors that graph by knot as
``derivatives: knots`` does (:func:`cimp.core.knots.knot_groups`: one SX Function per
distinct knot, of the variables its rows depend on), but calls the shared Functions
through ``Function.map`` in an MX graph that puts the rows back in the NLP's order and
leaves the derivatives of that graph to casadi. It checks that the mapped constraints
equal the SX ones at a random point, then builds IPOPT's ``nlpsol`` of each form and solves both
from the standing guess, reporting build time, solve time, iterations, IPOPT's evaluation
times and the distance between the two solutions.

    PYTHONPATH=. python benchmarks/hyq_mapped.py [PRESET] [--set KEY=VALUE ...]
        [--out benchmarks/results/hyq_mapped.json]
"""

import argparse
import json
import time

import casadi as ca
import numpy as np

from cimp.core.config import load
from cimp.core.knots import knot_groups
from cimp.core.solver import WarmStart
from cimp.warmstarts.builtin import standing_plan

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("preset", nargs="?", default="hyq-jump")
ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
ap.add_argument("--out", default=None)
args = ap.parse_args()
s = load(args.preset, args.set)
ph = s.pipeline.phases[0]
task = ph.task_for(s.task)
prob = ph.transcription.transcribe(s.robot, task, s.terrain, ph.dynamics, ph.contact, ph.relaxation)
nlp = prob.nlp
x, p, g, f = nlp.x, nlp.p, nlp.g, nlp.f
print("nx", nlp.nx, "ng", nlp.ng, flush=True)

t0 = time.perf_counter()
groups = knot_groups(nlp)  # the factoring of derivatives: knots (its derivatives unused here)
t_factor = time.perf_counter() - t0
sizes = sorted(len(members) for *_, members in groups)
print(f"factored in {t_factor:.2f} s: {len(groups)} knot Functions shared by {sizes} knots")

X = ca.MX.sym("x", nlp.nx)
P = ca.MX.sym("p", nlp.p.shape[0])
pieces, order = [], []
for F, _, _, members in groups:
    n = len(members)
    C = np.array([c for _, c in members], dtype=np.int64).reshape(n, -1).T  # (m, n)
    xg = ca.reshape(X[C.flatten(order="F").tolist()], C.shape[0], n)
    out = F.map(n)(xg, ca.repmat(P, 1, n))
    pieces.append(ca.vec(out))
    for rows, _ in members:
        order += rows
g_all = ca.vertcat(*pieces)
perm = np.argsort(order)
g_mx = g_all[perm.tolist()]
f_mx = ca.Function("f", [x, p], [f])(X, P)

# check equality at a random point
rng = np.random.default_rng(0)
xv = rng.standard_normal(nlp.nx) * 0.1 + np.asarray(nlp.x0).ravel()
pv = prob.params(task, eps=1e-4)
g1 = np.array(ca.Function("g1", [x, p], [g])(xv, pv)).ravel()
g2 = np.array(ca.Function("g2", [X, P], [g_mx])(xv, pv)).ravel()
g_error = float(np.abs(g1 - g2).max())
print("max |g_mapped - g| =", g_error, flush=True)

opts = dict(ph.solver.options(WarmStart.COLD))
opts["ipopt"] = {**opts["ipopt"], "print_level": 0}
x0 = prob.initial_guess(standing_plan(s.robot, task, s.terrain.geometry()))
lbx, ubx = nlp.bounds(pv)
res, rows = {}, {}
for name, prob_d in (
    ("mapped", {"x": X, "p": P, "f": f_mx, "g": g_mx}),
    ("sx", {"x": x, "p": p, "f": f, "g": g}),
):
    t0 = time.perf_counter()
    S = ca.nlpsol(name, "ipopt", prob_d, opts)
    tb = time.perf_counter() - t0
    t0 = time.perf_counter()
    sol = S(x0=x0, p=pv, lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    ts = time.perf_counter() - t0
    st = S.stats()
    res[name] = np.array(sol["x"]).ravel()
    ev = {k: st.get(f"t_wall_{k}", 0.0) for k in ("nlp_g", "nlp_jac_g", "nlp_hess_l")}
    rows[name] = {
        "build": tb,
        "solve": ts,
        "iterations": st["iter_count"],
        "status": st["return_status"],
        "cost": float(sol["f"]),
        "evals": ev,
    }
    print(
        f"{name}: build {tb:.2f} s, solve {ts:.2f} s, {st['iter_count']} it, "
        f"{st['return_status']}, cost {float(sol['f']):.6f}, evals {ev}",
        flush=True,
    )
x_error = float(np.abs(res["mapped"] - res["sx"]).max())
print("max |x_mapped - x_sx| =", x_error)
if args.out:
    from cimp.bench.machine import machine_info

    out = {
        "preset": args.preset,
        "overrides": args.set,
        "machine": machine_info(),
        "nx": nlp.nx,
        "ng": nlp.ng,
        "factor_time": t_factor,
        "knot_functions": sizes,
        "g_error": g_error,
        "x_error": x_error,
        **rows,
    }
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)

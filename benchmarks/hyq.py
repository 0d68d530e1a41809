r"""Where the time goes for HyQ (18 DoF, 4 feet): robot, symbolic model, NLP build, solver
build, solve, and IPOPT's own split of a solve.

Each phase of a preset (default ``hyq-jump``) is transcribed once and solved ``--repeats``
times from the standing guess (the NLP instance and the ``nlpsol`` are reused, so the
solve times are the solver alone). IPOPT's statistics split each solve into function
evaluations (``nlp_f``, ``nlp_g``, ``nlp_grad_f``, ``nlp_jac_g``, ``nlp_hess_l``) and the
rest (mostly the MUMPS factorizations). ``--hessian limited-memory`` replaces the exact
Hessian by L-BFGS: the ``nlpsol`` then never builds the symbolic Hessian.

Usage::

    PYTHONPATH=. python benchmarks/hyq.py
    PYTHONPATH=. python benchmarks/hyq.py --set task.params.N=12 --repeats 3
    PYTHONPATH=. python benchmarks/hyq.py --hessian limited-memory --json out.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import casadi as ca

from cimp.core.config import load
from cimp.warmstarts.builtin import standing_plan

EVALS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def _graph_size(nlp) -> dict:
    """Node counts of the NLP's SX graphs (objective and constraints)."""
    fg = ca.Function("fg", [nlp.x, nlp.p], [nlp.f, nlp.g])
    return {"n_instructions": fg.n_instructions(), "nx": nlp.nx, "ng": nlp.ng}


def main(argv=None) -> dict:
    """Run the benchmark; print a table and return the measurements."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("preset", nargs="?", default="hyq-jump")
    ap.add_argument("--set", action="append", default=[], help="config override key=value")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--hessian", choices=["exact", "limited-memory"], default="exact")
    ap.add_argument("--json", help="write the measurements to this file")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    setup = load(args.preset, args.set)
    robot, task, terrain = setup.robot, setup.task, setup.terrain
    _ = robot.model, robot.nominal_q
    out = {"preset": args.preset, "overrides": args.set, "hessian": args.hessian}
    out["derivatives"] = getattr(setup.pipeline.phases[0].solver.config, "derivatives", "graph")
    out["machine"] = _machine()
    out["robot_load"] = time.perf_counter() - t0
    phase = setup.pipeline.phases[0]
    t0 = time.perf_counter()
    phase.dynamics.create_data(robot)
    out["symbolic_robot"] = time.perf_counter() - t0
    ptask = phase.task_for(task)
    t0 = time.perf_counter()
    prob = phase.transcription.transcribe(
        robot, ptask, terrain, phase.dynamics, phase.contact, phase.relaxation
    )
    out["nlp_build"] = time.perf_counter() - t0
    nlp = prob.nlp
    out["graph"] = _graph_size(nlp)
    opts = dict(phase.solver.options(_cold()))
    opts["ipopt"] = {**opts["ipopt"], "print_level": 0}
    if args.hessian != "exact":
        opts["ipopt"]["hessian_approximation"] = args.hessian
    t0 = time.perf_counter()
    # the preset's derivatives (``derivatives: knots`` builds them knot by knot), counted
    # in the solver build
    opts.update(phase.solver.derivative_options(nlp))
    fn = ca.nlpsol("hyq", "ipopt", {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": nlp.g}, opts)
    out["solver_build"] = time.perf_counter() - t0
    x0 = prob.initial_guess(standing_plan(robot, ptask, terrain.geometry()))
    p = prob.params(ptask, eps=_eps(phase))
    lbx, ubx = nlp.bounds(p)
    runs = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        fn(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)
        wall = time.perf_counter() - t0
        st = fn.stats()
        evals = {k: st.get(f"t_wall_{k}", 0.0) for k in EVALS}
        runs.append(
            {
                "wall": wall,
                "iterations": st["iter_count"],
                "status": st["return_status"],
                **evals,
                "other": wall - sum(evals.values()),
            }
        )
    out["runs"] = runs
    out["solve_median"] = statistics.median(r["wall"] for r in runs)
    print(
        f"{args.preset} {' '.join(args.set)}: {nlp.nx} variables, {nlp.ng} constraints, "
        f"{out['graph']['n_instructions']} SX instructions (f, g)"
    )
    for key in ("robot_load", "symbolic_robot", "nlp_build", "solver_build"):
        print(f"  {key:<16} {out[key]:8.2f} s")
    for r in runs:
        split = ", ".join(f"{k} {r[k]:.2f}" for k in (*EVALS, "other"))
        print(f"  solve {r['wall']:7.2f} s, {r['iterations']} it, {r['status']} ({split})")
    print(f"  median solve {out['solve_median']:.2f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return out


def _machine() -> dict:
    """Platform, CPU count, load average and library versions of this run."""
    import os
    import platform

    import pinocchio

    return {
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "load_average": os.getloadavg(),
        "casadi": ca.__version__,
        "pinocchio": pinocchio.__version__,
    }


def _cold():
    from cimp.core.solver import WarmStart

    return WarmStart.COLD


def _eps(phase) -> float:
    eps = phase.relaxation.config.eps
    return eps[-1] if isinstance(eps, list) else eps


if __name__ == "__main__":
    main()

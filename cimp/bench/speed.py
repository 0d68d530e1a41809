"""``cimp bench speed``: how fast the HyL jump plans, cold and warm, and what cimp costs.

For each horizon N and solver variant (``ipopt``; ``ipopt`` with compiled functions;
``ipopt-ldl`` and ``ipopt-ldl-compiled``: the same with cimp's sparse LDLᵀ in place of
MUMPS, :mod:`cimp.solvers.ldl`; ``ipopt-ldl-eps`` and ``ipopt-ldl-compiled-eps``: those
two with a two-step relaxation schedule, eps = 3e-3 then 1e-4, :data:`EPS_SET`;
``fatrop+polish``: the ``hyl-jump-fatrop`` preset, fatrop on the stage-wise layout then a
few warm IPOPT iterations) a
:class:`~cimp.planner.Planner` is built once and

* **cold**: the goal-0.85 jump planned from the standing guess ``repeats`` times;
* **warm**: a primal-dual replan at goal 0.85 from the planner's own solution at 0.84;

the variants of one N take turns run by run, and so do the library series below (this
VM drifts within minutes; run in blocks, two variants could swap places);

each time is the solver's wall time of the solve (``solve_time``), with IPOPT's iteration
count and the time per iteration. The same NLP written directly in casadi
(``benchmarks/reference_jump.py``) is solved cold in the same loop, alternating with
cimp's cold solve, as the overhead reference, and so is cimp's own NLP handed straight
to ``casadi.nlpsol`` with the same options (what cimp's solver and planner layers add).
A motion library (N = 50, goals 0.80-0.90 every 0.01 m) is built and every entry's goal
is replanned leave-one-out (from the nearest other entry, 0.01 m away), each plan
checked and its apex compared with the entry's plan (the library's refined plan of that
goal, :mod:`cimp.library`) and with the goal's cold plan: with MUMPS, with cimp's LDLᵀ,
with LDLᵀ and compiled functions, and with the latter and ``warm_dual_mu_init`` 1e-8.
The wall time of ``cimp plan hyl-jump --out DIR`` (the README's main job), of the same
with ``linear_solver: ldl`` and of ``cimp plan hyl-jump`` without ``--out`` (it writes
nothing) is measured in subprocesses on warm caches (``CIMP_COMPILE=1``, and Python
bytecode written), the three alternating run by run.
Results: ``speed.json`` (every time, machine and versions), ``speed.md`` and
``speed.png`` (solve time against N).
"""

from __future__ import annotations

import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cimp.core.files import write_text_atomic

ROOT = Path(__file__).resolve().parents[2]

#: the ``--set`` of IPOPT with cimp's LDL^T (an override into the recipe's default solver)
LDL_SET = "recipe.params.solver.params.linear_solver=ldl"

#: the ``--set`` of a two-step relaxation schedule: the complementarity first relaxed to
#: eps = 3e-3, then tightened to the preset's 1e-4 from that solution (primal-dual); on the
#: HyL jump fewer iterations in all than the one tight solve, to an equal or lower cost
#: at every goal of ``benchmarks/eps_schedule.py``
EPS_SET = "recipe.params.eps=[3.0e-3, 1.0e-4]"

#: variant -> (preset, overrides)
VARIANTS = {
    "ipopt": ("hyl-jump", []),
    "ipopt-compiled": ("hyl-jump", ["recipe.params.solver.params.compile=true"]),
    # fatrop on the stage-wise layout, then a few warm IPOPT iterations to the check's
    # tolerances; a warm replan re-solves the last (IPOPT) phase
    "fatrop+polish": ("hyl-jump-fatrop", []),
    # IPOPT with cimp's sparse LDL^T instead of MUMPS (cimp.solvers.ldl)
    "ipopt-ldl": ("hyl-jump", [LDL_SET]),
    "ipopt-ldl-compiled": ("hyl-jump", [LDL_SET, "recipe.params.solver.params.compile=true"]),
    # the same two with the relaxation schedule of EPS_SET (a cold plan makes two solves,
    # its time and iterations their sums; a warm replan solves at the last eps only)
    "ipopt-ldl-eps": ("hyl-jump", [LDL_SET, EPS_SET]),
    "ipopt-ldl-compiled-eps": (
        "hyl-jump",
        [LDL_SET, "recipe.params.solver.params.compile=true", EPS_SET],
    ),
}

#: the library replan series: results key -> (description, overrides)
LIBRARIES = {
    "library": ("MUMPS", []),
    "library_ldl": ("cimp's LDL", [LDL_SET]),
    "library_ldl_compiled": ("cimp's LDL, compiled functions", VARIANTS["ipopt-ldl-compiled"][1]),
    "library_ldl_compiled_mu8": (
        "cimp's LDL, compiled functions, warm_dual_mu_init 1e-8",
        [
            *VARIANTS["ipopt-ldl-compiled"][1],
            "recipe.params.solver.params.warm_dual_mu_init=1.0e-8",
        ],
    ),
    "library_ldl_compiled_mu8_tol5": (
        "cimp's LDL, compiled functions, tol 1e-5 (the closed loop's), warm_dual_mu_init 1e-8 "
        "(started at IPOPT's barrier floor for that tol, 9.1e-7)",
        [
            *VARIANTS["ipopt-ldl-compiled"][1],
            "recipe.params.solver.params.warm_dual_mu_init=1.0e-8",
            "recipe.params.solver.params.tol=1.0e-5",
        ],
    ),
}
# the last series with the entries planned with the relaxation schedule of EPS_SET (the
# replans solve at the schedule's last eps, as every replan does)
LIBRARIES["library_ldl_compiled_mu8_tol5_eps"] = (
    LIBRARIES["library_ldl_compiled_mu8_tol5"][0] + ", entries planned with eps 3e-3 then 1e-4",
    [*LIBRARIES["library_ldl_compiled_mu8_tol5"][1], EPS_SET],
)


def _stats(values):
    v = [x for x in values if x is not None and np.isfinite(x)]
    if not v:
        return {"median": None, "p90": None, "n": 0}
    return {
        "median": float(statistics.median(v)),
        "p90": float(np.percentile(v, 90)),
        "n": len(v),
    }


def _reference():
    path = ROOT / "benchmarks" / "reference_jump.py"
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("reference_jump", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _timed_solve(fn, args) -> dict:
    """Solve time, iterations and status of one call of a casadi nlpsol ``fn``."""
    t = time.perf_counter()
    fn(**args)
    st = fn.stats()
    return {
        "solve_time": time.perf_counter() - t,
        "iterations": st["iter_count"],
        "status": st["return_status"],
    }


def _phases(solver: list[dict]) -> dict:
    """One solve row of a plan's phases: times and iterations summed, the last status."""
    return {
        "solve_time": sum(p["solve_time"] for p in solver),
        "iterations": sum(p["iterations"] for p in solver),
        "status": solver[-1]["status"],
    }


def _solve_row(s):
    it = s["iterations"]
    t = s["solve_time"]
    return {
        "solve_time": t,
        "iterations": it,
        "ms_per_iteration": 1e3 * t / it if it else None,
        "status": s["status"],
    }


def bench_size(names, N, repeats, *, reference=None, reference_repeats=5, log=None):
    """Cold and warm solves of the variants ``names`` at horizon ``N``, run by run in
    turn (this VM drifts within minutes: alternating keeps their ratios honest). The
    reference's cold solves (and cimp's NLP through ``casadi.nlpsol``) follow the
    ``ipopt`` variant's first ``reference_repeats`` cold solves. One result per variant."""
    from cimp.planner import Planner

    runs = []
    for name in names:
        t0 = time.perf_counter()
        preset, overrides = VARIANTS[name]
        planner = Planner(preset, overrides=[f"task.params.N={N}", *overrides])
        run = {"variant": name, "N": N, "build_time": time.perf_counter() - t0}
        run.update(cold=[], warm=[], reference_cold=[], nlpsol_cold=[], planner=planner)
        if name == "ipopt" and reference is not None:
            nlp, args = reference.build(N)
            run["references"] = [
                ("reference_cold", reference.solver(nlp), args),
                ("nlpsol_cold", *_direct(planner, reference)),
            ]
        runs.append(run)
    for i in range(repeats):
        for run in runs:
            run["cold"].append(_cold(run["planner"]))
            for key, fn, args in run.get("references", []) if i < reference_repeats else []:
                run[key].append(_timed_solve(fn, args))
    bases = {}
    for run in runs:
        if run["cold"] and run["cold"][-1]["status"] in ("success", "acceptable"):
            planner = run["planner"]
            planner.forget()
            planner.plan(goal_height=0.84)
            bases[run["variant"]] = planner.recent[-1]
    for _ in range(repeats):
        for run in runs:
            if run["variant"] in bases:
                run["warm"].append(_warm(run["planner"], bases[run["variant"]]))
    out = []
    for run in runs:
        run.pop("planner")
        run.pop("references", None)
        if log:
            c = _stats([r["solve_time"] for r in run["cold"]])
            w = _stats([r["solve_time"] for r in run["warm"]])
            log(
                f"{run['variant']:<15} N={N:<4} cold median {c['median']} s, warm median "
                f"{w['median']} s (build {run['build_time']:.2f} s)"
            )
        out.append(run)
    return out


def _cold(planner) -> dict:
    from cimp.core.errors import SolveFailed

    planner.forget()
    try:
        return _solve_row(_phases(planner.plan(goal_height=0.85).solver))
    except SolveFailed as exc:
        return _solve_row(_phases(exc.plan.solver))


def _warm(planner, base) -> dict:
    from cimp.core.errors import SolveFailed

    planner.forget()
    planner.remember(base)
    try:
        return _solve_row(planner.replan(goal_height=0.85).solver[-1])
    except SolveFailed as exc:
        return _solve_row(exc.plan.solver[-1])


def _direct(planner, reference):
    """cimp's own NLP handed straight to casadi (what the Planner/Solver layers add):
    ``(nlpsol, arguments)``."""
    import casadi as ca

    from cimp.warmstarts.builtin import Standing

    prob = planner.last_problem
    nlp = prob.nlp
    task = planner.task_for({"goal_height": 0.85})
    p = prob.params(task, eps=planner.pipeline.phases[-1].relaxation.schedule()[-1])
    lbx, ubx = nlp.bounds(p)
    x0 = np.clip(Standing().guess(prob, [], planner.robot, task).x0, lbx, ubx)
    fn = ca.nlpsol(
        "direct",
        "ipopt",
        {"x": nlp.x, "p": nlp.p, "f": nlp.f, "g": nlp.g},
        {"ipopt": reference.IPOPT, "print_time": False},
    )
    return fn, dict(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)


def bench_libraries(series, N=50, grid=(0.80, 0.90, 0.01), repeats=2, log=None) -> dict:
    """Leave-one-out replans over a library per series (``{key: overrides}``; library and
    planner both with the preset's overrides): each entry's goal from the nearest other
    entry. The libraries are built first; then every replan runs once per series in turn
    (this VM drifts within minutes: alternating keeps the series' ratios honest), over
    the goals that every series' library holds (``replanned_goals``)."""
    from cimp.library import build
    from cimp.planner import Planner

    start, stop, step = grid
    goals = [round(start + i * step, 10) for i in range(int(round((stop - start) / step)) + 1)]
    out, libs, planners = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for key, overrides in series.items():
            sets = [f"task.params.N={N}", *overrides]
            t0 = time.perf_counter()
            libs[key] = lib = build(
                "hyl-jump", {"goal_height": goals}, f"{tmp}/{key}", overrides=sets
            )
            planners[key] = Planner("hyl-jump", overrides=sets)
            out[key] = {
                "N": N,
                "overrides": list(overrides),
                "goals": goals,
                "entries": len(lib.entries),
                "refined": sum(e["source"] != "cold" for e in lib.entries),
                "skipped": len(lib.meta["skipped"]),
                "build_time": time.perf_counter() - t0,
                "replans": [],
            }
        # paired by goal, over the goals every series' library holds: a series whose
        # build skipped a goal would otherwise be measured over other goals (and other
        # nearest entries) than the rest
        index = {
            key: {e["task_params"]["goal_height"]: i for i, e in enumerate(lib.entries)}
            for key, lib in libs.items()
        }
        common = [g for g in goals if all(g in ix for ix in index.values())]
        for key in out:
            out[key]["replanned_goals"] = common
        for goal in common:
            for _ in range(repeats):
                for key, lib in libs.items():
                    row = _leave_one_out(planners[key], lib, index[key][goal])
                    out[key]["replans"].append(row)
    if log:
        for key, o in out.items():
            t = _stats([r["solve_time"] for r in o["replans"]])
            log(f"library replans, {key}: median {t['median']} s, p90 {t['p90']} s over {t['n']}")
    return out


def _leave_one_out(planner, lib, i) -> dict:
    """Replan entry ``i``'s goal from the nearest other entry of ``lib``."""
    from cimp.library import Library

    entry = lib.entries[i]
    others = [e for j, e in enumerate(lib.entries) if j != i]
    planner.library = Library({**lib.meta, "entries": others}, lib.arrays, lib.path)
    planner.forget()
    plan = planner.replan(goal_height=entry["task_params"]["goal_height"])
    s = plan.solver[-1]
    return {
        "goal": entry["task_params"]["goal_height"],
        "distance": s.get("warm_distance"),
        **_solve_row(s),
        "check": planner.check(plan).passed,
        "cost": plan.metrics["cost"],
        "apex": plan.metrics["apex_trunk_height"],
        "entry_cost": entry["metrics"]["cost"],
        "entry_apex": entry["metrics"]["apex_trunk_height"],
        "entry_source": entry["source"],
        "cold_apex": entry["cold_metrics"]["apex_trunk_height"],
    }


#: the ``cimp plan hyl-jump`` wall-time series: results key -> (extra arguments, what)
WALLS = {
    "wall": (["--out", "{tmp}"], "--out DIR"),
    "wall_ldl": (["--out", "{tmp}", "--set", LDL_SET], f"--out DIR --set '{LDL_SET}'"),
    "wall_no_out": ([], "(no --out: nothing written, no plot)"),
}


def bench_wall(repeats=7, log=None) -> dict:
    """Wall times of ``cimp plan hyl-jump`` (each :data:`WALLS` series), each run in a
    fresh subprocess on warm caches: cimp's compiled functions and Python's bytecode
    (``PYTHONDONTWRITEBYTECODE`` is dropped from the subprocesses' environment, so the
    first, unrecorded round writes the ``.pyc`` files an ordinary installation has). The
    series alternate run by run, so that the machine's drift falls on all of them alike.
    A series stops at its first failed run (its ``error``: the tail of the stderr); one
    that fails in the warming round has no times."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["CIMP_COMPILE"] = "1"
    cmd = [sys.executable, "-m", "cimp.cli", "plan", "hyl-jump", "--quiet"]
    out = {
        key: {"command": " ".join(["cimp", *cmd[3:], what]), "times": []}
        for key, (_, what) in WALLS.items()
    }
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats + 1):  # the first round warms the caches
            for key, (extra, _) in WALLS.items():
                if "error" in out[key]:  # a series stops at its first failure
                    continue
                args = [a.replace("{tmp}", tmp) for a in extra]
                t = time.perf_counter()
                r = subprocess.run(cmd + args, env=env, capture_output=True, text=True)
                dt = time.perf_counter() - t
                if r.returncode != 0:
                    out[key]["error"] = r.stderr[-500:]
                elif i > 0:
                    out[key]["times"].append(dt)
    for series in out.values():
        series["bytecode"] = "written"
        if log and series["times"]:
            log(
                f"{series['command']} (warm cache): median "
                f"{statistics.median(series['times']):.2f} s wall"
            )
    return out


def summarize(results) -> dict:
    """Medians and p90s of every measured series."""
    rows = []
    for r in results["variants"]:
        row = {"variant": r["variant"], "N": r["N"], "build_time": r["build_time"]}
        for kind in ("cold", "warm", "reference_cold", "nlpsol_cold"):
            series = r[kind]
            ok = [x for x in series if x["status"] in ("success", "acceptable", "Solve_Succeeded")]
            row[kind] = {
                **_stats([x["solve_time"] for x in series]),
                "iterations": _stats([x["iterations"] for x in series])["median"],
                "ms_per_iteration": _stats(
                    [1e3 * x["solve_time"] / x["iterations"] for x in series if x["iterations"]]
                )["median"],
                "converged": f"{len(ok)}/{len(series)}",
            }
        rows.append(row)
    out = {"rows": rows}
    for key in LIBRARIES:
        lib = results.get(key)
        if lib and lib["replans"]:
            reps = lib["replans"]
            out[key] = {
                **_stats([x["solve_time"] for x in reps]),
                "iterations": _stats([x["iterations"] for x in reps])["median"],
                "check_passed": f"{sum(x['check'] for x in reps)}/{len(reps)}",
                "max_apex_difference": max(abs(x["apex"] - x["entry_apex"]) for x in reps),
                "apex_within_1cm": f"{sum(abs(x['apex'] - x['entry_apex']) <= 0.01 for x in reps)}"
                f"/{len(reps)}",
                "max_apex_difference_cold": max(abs(x["apex"] - x["cold_apex"]) for x in reps),
                "distance": _stats([x["distance"] for x in reps])["median"],
            }
    for key in WALLS:
        wall = results.get(key)
        if wall and wall.get("times"):
            out[key] = _stats(wall["times"])
    return out


def _fmt(v, scale=1.0, digits=1):
    return "–" if v is None else f"{v * scale:.{digits}f}"


def markdown(results) -> str:
    """The tables of ``speed.md``."""
    s = results["summary"]
    m = results["machine"]
    lines = [
        "# cimp bench speed",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores; {m['platform']}; Python {m['python']}, "
        f"casadi {m['casadi']}, IPOPT {m['ipopt']}, pinocchio {m['pinocchio']}. "
        f"Repeats: {results['repeats']} (the two references: {results['reference_repeats']}, "
        "alternating with cimp's first cold solves; the variants of one N, and the library "
        "series, alternate run by run). Times are solver wall times in ms (median / p90).",
        "",
        "| variant | N | cold ms (md / p90) | cold it | cold ms/it | warm ms (md / p90) "
        "| warm it | warm ms/it | converged cold / warm | reference cold ms | ref it "
        "| cimp / ref | cimp NLP via nlpsol ms | cimp / nlpsol |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in s["rows"]:
        c, w, ref, raw = r["cold"], r["warm"], r["reference_cold"], r["nlpsol_cold"]
        ratio = f"{c['median'] / ref['median']:.2f}" if c["median"] and ref["median"] else "–"
        ratio2 = f"{c['median'] / raw['median']:.2f}" if c["median"] and raw["median"] else "–"
        lines.append(
            f"| {r['variant']} | {r['N']} | {_fmt(c['median'], 1e3)} / {_fmt(c['p90'], 1e3)} "
            f"| {_fmt(c['iterations'], 1, 0)} | {_fmt(c['ms_per_iteration'], 1, 2)} "
            f"| {_fmt(w['median'], 1e3)} / {_fmt(w['p90'], 1e3)} | {_fmt(w['iterations'], 1, 0)} "
            f"| {_fmt(w['ms_per_iteration'], 1, 2)} | {c['converged']} / {w['converged']} "
            f"| {_fmt(ref['median'], 1e3)} | {_fmt(ref['iterations'], 1, 0)} | {ratio} "
            f"| {_fmt(raw['median'], 1e3)} | {ratio2} |"
        )
    for key, (what, _) in LIBRARIES.items():
        lib = s.get(key)
        if lib:
            lines += [
                "",
                f"Library replans, IPOPT with {what} (N = {results[key]['N']}, entries every "
                f"0.01 m over {results[key]['goals'][0]}-{results[key]['goals'][-1]} m, each "
                "goal replanned from the nearest other entry): "
                f"median {_fmt(lib['median'], 1e3)} ms, p90 {_fmt(lib['p90'], 1e3)} ms, "
                f"{_fmt(lib['iterations'], 1, 0)} iterations (median), check passed "
                f"{lib['check_passed']}, apex within 1 cm of the entry's plan "
                f"{lib['apex_within_1cm']} (largest difference "
                f"{_fmt(lib['max_apex_difference'], 100, 2)} cm; to the goal's cold plan "
                f"{_fmt(lib['max_apex_difference_cold'], 100, 2)} cm; "
                f"{results[key]['refined']} of {results[key]['entries']} entries refined "
                "to a lower cost than their cold plan).",
            ]
    for key, (_, what) in WALLS.items():
        if key in s:
            lines += [
                "",
                f"`cimp plan hyl-jump {what}` on warm caches (CIMP_COMPILE=1, bytecode "
                f"written; the series alternate run by run): median {s[key]['median']:.2f} s, "
                f"p90 {s[key]['p90']:.2f} s wall over {s[key]['n']} runs.",
            ]
    return "\n".join(lines) + "\n"


def plot(results, path) -> Path:
    """Median solve time against N, cold and warm, per variant (log-log)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    rows = results["summary"]["rows"]
    for variant in dict.fromkeys(r["variant"] for r in rows):
        sub = [r for r in rows if r["variant"] == variant]
        for kind, ls in (("cold", "-"), ("warm", "--")):
            pts = [(r["N"], r[kind]["median"]) for r in sub if r[kind]["median"]]
            if pts:
                n, t = zip(*pts)
                ax.plot(n, 1e3 * np.array(t), ls, marker="o", label=f"{variant} {kind}")
    ref = [(r["N"], r["reference_cold"]["median"]) for r in rows if r["reference_cold"]["median"]]
    if ref:
        n, t = zip(*ref)
        ax.plot(n, 1e3 * np.array(t), ":", marker="s", color="k", label="casadi reference cold")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("N (knot intervals)")
    ax.set_ylabel("solve time [ms] (median)")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def main(
    out,
    *,
    sizes=(25, 50, 100),
    repeats=20,
    variants=(
        "ipopt",
        "ipopt-compiled",
        "ipopt-ldl",
        "ipopt-ldl-compiled",
        "ipopt-ldl-eps",
        "ipopt-ldl-compiled-eps",
        "fatrop+polish",
    ),
    compiled_sizes=(25, 50),
    library=True,
    wall=True,
    reference_repeats=5,
    log=None,
) -> dict:
    """Run the benchmark and write ``speed.json``, ``speed.md`` and ``speed.png`` to ``out``."""
    from cimp.bench.machine import machine_info

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    reference = _reference()
    results = {
        "machine": machine_info(),
        "repeats": repeats,
        "reference_repeats": reference_repeats,
        "variants": [],
    }
    for N in sizes:
        names = variants_at(N, variants, compiled_sizes)
        ref = reference if "ipopt" in names else None
        results["variants"] += bench_size(
            names, N, repeats, reference=ref, reference_repeats=reference_repeats, log=log
        )
        _write(out, results)
    if library:
        results.update(bench_libraries({k: sets for k, (_, sets) in LIBRARIES.items()}, log=log))
        _write(out, results)
    if wall:
        results.update(bench_wall(log=log))
    results["wall_time"] = time.perf_counter() - t0
    _write(out, results)
    plot(results, out / "speed.png")
    return results


def variants_at(N: int, variants, compiled_sizes) -> list[str]:
    """The ``variants`` benchmarked at horizon ``N``: those with compiled functions (a
    ``-compiled`` in the name) only at the ``compiled_sizes``."""
    return [n for n in variants if "-compiled" not in n or N in compiled_sizes]


def _write(out: Path, results: dict) -> None:
    results["summary"] = summarize(results)
    write_text_atomic(out / "speed.json", json.dumps(results, indent=1, default=str))
    write_text_atomic(out / "speed.md", markdown(results))

"""Sphinx configuration of cimp's documentation (``sphinx-build -W docs docs/_build``).

Files are generated at build time into ``docs/_generated`` so that they never go
stale: ``schema.json`` (the config JSON schema, as ``cimp schema`` prints it),
``api_modules.rst`` (one ``automodule`` per public module under ``cimp/``) and
``sim_jump_table.md`` (the simulation table, from ``benchmarks/results/sim_jump.json``)
and ``fidelity_table.md`` (from ``benchmarks/results/fidelity.json``).

Measured figures (solve times, benchmark durations, machines) are never typed in the
pages: each is a MyST substitution, ``{{ jump_solve_range }}``, computed below from the
result files in ``benchmarks/results`` (see ``benchmarks/README.md``). A page that uses
an undefined name fails the ``-W`` build.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

project = "cimp"
author = "the cimp developers"
copyright = "the cimp developers, BSD-3-Clause"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "amsmath", "substitution"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "none"
# Optional extras are not needed to document their modules.
autodoc_mock_imports = ["mujoco", "example_robot_data"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True
napoleon_use_rtype = False

html_theme = "alabaster"
html_static_path: list[str] = []


def public_modules() -> list[str]:
    """Dotted names of cimp's public modules (no path component starting with ``_``)."""
    pkg = ROOT / "cimp"
    out = []
    for f in sorted(pkg.rglob("*.py")):
        parts = f.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts):
            continue
        out.append(".".join(parts))
    return out


def _write_generated() -> None:
    gen = HERE / "_generated"
    gen.mkdir(exist_ok=True)
    from cimp.core.config import json_schema

    schema = json.dumps(json_schema(), indent=1) + "\n"
    target = gen / "schema.json"
    if not target.is_file() or target.read_text() != schema:
        target.write_text(schema)
    lines = []
    for name in public_modules():
        is_package = (ROOT / Path(*name.split(".")) / "__init__.py").is_file()
        lines += [name, "-" * len(name), "", f".. automodule:: {name}"]
        if not is_package:
            lines += ["   :members:", "   :show-inheritance:"]
        lines.append("")
    text = "\n".join(lines)
    target = gen / "api_modules.rst"
    if not target.is_file() or target.read_text() != text:
        target.write_text(text)


_write_generated()

RESULTS = ROOT / "benchmarks" / "results"


def _read(name: str):
    return json.loads((RESULTS / name).read_text())


def _seconds(values) -> str:
    """A range of times in s, e.g. ``0.33-0.48 s`` (one value: ``0.44 s``)."""
    lo, hi = min(values), max(values)
    return f"{lo:.2f} s" if f"{lo:.2f}" == f"{hi:.2f}" else f"{lo:.2f}-{hi:.2f} s"


def _jump_machine(m: dict) -> str:
    return (
        f"{m['cpu_model']}, {m['cpu_count']} CPUs; casadi {m['casadi']}, IPOPT {m['ipopt']}, "
        f"pinocchio {m['pinocchio']}"
    )


def _at(rows: list[dict], goal: float) -> dict:
    return next(r for r in rows if abs(r["goal"] - goal) < 1e-9)


def figures() -> dict[str, str]:
    """Every measured figure the pages quote, by substitution name, from the result files."""
    jump = _read("jump.json")
    table1 = _read("table1/table1.json")
    j85 = _at(jump["results"], 0.85)
    wall = table1["wall_time"]
    return {
        "jump_goals": ", ".join(f"{r['goal']:.2f}" for r in jump["results"]),
        "jump_solve_range": _seconds([r["solve_time_median"] for r in jump["results"]]),
        "jump_repeats": str(jump["repeats"]),
        "jump_machine": _jump_machine(jump["machine"]),
        "jump_solve_085": _seconds([j85["solve_time_median"]]),
        "jump_solves_085": _seconds(_solves(j85)),
        "jump_iterations_085": str(j85["iterations"]),
        "table1_wall_time": f"{wall:.0f} s ({wall / 60:.1f} min)",
        **_fidelity_figures(),
        **_table1_figures(table1),
    }


def _table1_figures(table1: dict) -> dict[str, str]:
    """The Table I figures its reading quotes: median cost and time reductions, on-top
    counts and the iteration ranges of discovery's two phases on the steps."""
    out = {}
    for task, recipes in table1["table"].items():
        for recipe, row in recipes.items():
            out[f"t1_{task}_{recipe}_cost"] = f"{row['cost_reduction'][0]:.1f} %"
            out[f"t1_{task}_{recipe}_time"] = f"{row['time_reduction'][0]:.1f} %"
            out[f"t1_{task}_{recipe}_top"] = f"{row['on_step_top']}/{row['goals']}"
    its = [
        r["iterations"]
        for task in ("step10", "step15")
        for r in table1["runs"][task]["discovery"]
        if r["iterations"]
    ]
    for i, name in enumerate(("centroidal", "full")):
        vals = [x[i] for x in its if len(x) > i]
        out[f"t1_discovery_{name}_iterations"] = f"{min(vals)}-{max(vals)}"
    mu = table1.get("warm_mu_init")
    out["t1_setting"] = (
        f"IPOPT with `{table1.get('linear_solver', 'mumps')}`, `warm_mu_init` "
        f"{'1e-4' if mu is None else f'{mu:g}'}, discovery's ramp force in the "
        f"`{table1.get('force_frame', 'surface')}` frame"
    )
    out.update(_phase_figures(table1, "t1"))
    return out


def _phase_figures(table1: dict, prefix: str) -> dict[str, str]:
    """Per task and two-phase recipe of a Table I run: the iterations of each phase summed
    over the goals, and the median time per iteration of each phase."""
    out = {}
    for task, recipes in table1["runs"].items():
        for recipe, rows in recipes.items():
            rows = [r for r in rows if len(r["iterations"]) == 2]
            for i, name in enumerate(("centroidal", "full")):
                if not rows:
                    continue
                its = [r["iterations"][i] for r in rows]
                ms = [
                    1e3 * r["phase_solve_times"][i] / r["iterations"][i]
                    for r in rows
                    if r["iterations"][i]
                ]
                key = f"{prefix}_{task}_{recipe}_{name}"
                out[f"{key}_its"] = str(sum(its))
                out[f"{key}_ms"] = f"{statistics.median(ms):.2f} ms"
    return out


def _fidelity_figures() -> dict[str, str]:
    """Machine and load of the fidelity benchmark (``fidelity.json``)."""
    doc = _read("fidelity.json")
    m = doc["machine"]
    return {
        "fidelity_machine": (
            f"{m['cpu']}, {m['cores']} cores; casadi {m['casadi']}, IPOPT {m['ipopt']}, "
            f"pinocchio {m['pinocchio']}, MuJoCo {doc.get('mujoco', '?')}"
        ),
        "fidelity_load": f"{doc['load']:.1f}",
    }


def _solves(row: dict) -> list[float]:
    """The repeat solve times of a result row (the first plan's when none was repeated)."""
    return row.get("solve_times") or [row["solve_time_first"]]


def _sim_table() -> str:
    """The simulation table of docs/simulation.md, from ``sim_jump.json``."""
    rows = _read("sim_jump.json")
    plan = {"hyl-jump": "coarse", "hyl-jump-refined": "refined"}
    lines = [
        "| plan | goal | reference | apex plan | apex sim | error | TD err "
        "| RMS z / hfe / kfe | peak hfe / kfe | standing |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for preset in plan:
        for variant in ("hermite", "trapezoid"):
            for r in sorted(
                (r for r in rows if r["preset"] == preset and r["variant"] == variant),
                key=lambda r: r["goal"],
            ):
                rms, peak = r["rms"], r["v_peak"]
                lines.append(
                    f"| {plan[preset]} | {r['goal']:.2f} | {variant} | {r['apex_plan']:.3f} "
                    f"| {r['apex_sim']:.3f} | {r['apex_error']:+.3f} | {r['touchdown_error']:+.3f} "
                    f"| {rms['slider']:.3f} / {rms['hfe']:.3f} / {rms['kfe']:.3f} "
                    f"| {peak['hfe']:.1f} / {peak['kfe']:.1f} "
                    f"| {'yes' if r['standing'] else 'no'} |"
                )
    return "\n".join(lines) + "\n"


def _fidelity_table() -> str:
    """The fidelity table of docs/transcriptions.md, from ``fidelity.json``."""
    doc = _read("fidelity.json")
    lines = [
        "| case | scheme | h (ms) | apex plan | sim hermite | error | sim trapezoid | error "
        "| peak v / limit | box clearance | front gap | final surface | check | plan time |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in doc["rows"]:
        hm, tr = r["hermite"], r["trapezoid"]
        box, front = r["box_clearance"], hm.get("front_gap")
        surface = hm["surface"] + ("" if hm["on_intended_surface"] else " (not intended)")
        lines.append(
            f"| {r['case']} | {r['transcription']} | {r['h'] * 1e3:.0f} | {hm['apex_plan']:.3f} "
            f"| {hm['apex_sim']:.3f} | {hm['apex_error']:+.3f} | {tr['apex_sim']:.3f} "
            f"| {tr['apex_error']:+.3f} | {hm['v_ratio']:.2f} / {tr['v_ratio']:.2f} "
            f"| {'-' if box is None else f'{box * 1e3:+.1f} mm'} "
            f"| {'-' if front is None else f'{front * 1e3:+.1f} mm'} | {surface} "
            f"| {'pass' if r['check'] else 'FAIL'} | {r['plan_seconds']:.1f} s |"
        )
    return "\n".join(lines) + "\n"


def _countermovement_table() -> str:
    """The countermovement study of docs/tuning.md, from ``countermovement.json``."""
    rows = _read("countermovement.json")["rows"]
    lines = [
        "| condition | start trunk | status | apex | countermovement | cost |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['variant']} | {r['start_trunk_height']:.3f} m | {r['status']} "
            f"| {r['apex_trunk_height']:.3f} m | {r['countermovement'] * 100:.1f} cm "
            f"| {r['cost']:.4f} |"
        )
    return "\n".join(lines) + "\n"


def _write_results() -> None:
    gen = HERE / "_generated"
    for name, make in (
        ("sim_jump_table.md", _sim_table),
        ("countermovement_table.md", _countermovement_table),
        ("fidelity_table.md", _fidelity_table),
    ):
        target = gen / name
        text = make()
        if not target.is_file() or target.read_text() != text:
            target.write_text(text)


_write_results()


def closed_loop_figures() -> dict[str, str]:
    """The figures of docs/mpc.md, from ``closed-loop/closed-loop.json``."""
    r = _read("closed-loop/closed-loop.json")
    m, lat = r["machine"], r["latency"]
    ms = lambda x: "-" if x is None else f"{1e3 * x:.0f} ms"  # noqa: E731
    by = {row["scenario"]: row for row in r["rows"]}
    out = {
        "cl_samples": str(r["samples"]),
        "cl_seed": str(r["seed"]),
        "cl_latency_median": ms(lat["median"]),
        "cl_latency_p90": ms(lat["p90"]),
        "cl_latency_max": ms(lat["max"]),
        "cl_replans": str(lat["count"]),
        "cl_wall_time": f"{r['wall_time'] / 60:.0f} min",
        "cl_machine": (
            f"{m['cpu']}, {m['cores']} cores; casadi {m['casadi']}, IPOPT {m['ipopt']}, "
            f"pinocchio {m['pinocchio']}, MuJoCo {m['mujoco']}; load average "
            f"{m['load_average'][0]:.1f} at the start, {r['load_average_end'][0]:.1f} at the end"
        ),
    }
    # the terrain updates of the midpoint step plan: the first solve after the switch to
    # the stored plan of the new map, and the later ones (step-higher-midpoint)
    recs = [x for x in r["records"] if x["scenario"].endswith("-midpoint") and x["latencies"]]
    first_it = [x["iterations"][0] for x in recs]
    first_lat = [x["latencies"][0] for x in recs]
    higher = [x for x in recs if x["scenario"] == "step-higher-midpoint"]
    later_it = [i for x in higher for i in x["iterations"][1:]]
    later_lat = [t for x in higher for t in x["latencies"][1:]]
    out["cl_switch_first_iterations"] = f"{min(first_it)}-{max(first_it)}"
    out["cl_switch_first_latency"] = f"{min(first_lat):.1f}-{max(first_lat):.1f} s"
    out["cl_switch_later_iterations"] = f"{statistics.median(later_it):.0f}"
    out["cl_switch_later_latency"] = ms(statistics.median(later_lat))
    push = [x for x in r["records"] if x["scenario"] in ("push-down-step", "payload-step")]
    its = [x["iterations"][0] for x in push if x["iterations"]]  # the first, after the push
    out["cl_pushoff_iterations"] = f"{min(its)}-{max(its)}"
    for name, row in by.items():
        key = name.replace("-", "_")
        out[f"cl_{key}_iterations"] = f"{row['iterations_median']:g}"
        if row.get("ideal_latency"):
            out[f"cl_{key}_ideal_latency"] = ms(row["ideal_latency"]["median"])
    return out


def replan_warm_figures() -> dict[str, str]:
    """The replan cost split of docs/mpc.md, from ``replan_warm.json``."""
    rows = _read("replan_warm.json")["rows"]

    def row(problem, setting, perturb=0.0):
        return next(
            r
            for r in rows
            if r["problem"].startswith(problem)
            and r["setting"].startswith(setting)
            and r["perturb"] == perturb
        )

    flat, one = row("hyl-jump", "default"), row("hyl-jump", "max_iter 1")
    mid, mid9 = row("hyl-step10-midpoint", "default"), row("hyl-step10-midpoint", "warm_dual")
    per_it = (flat["solve_ms"] - one["solve_ms"]) / (flat["iterations"][0] - 1)
    return {
        "rw_flat_first": f"{one['wall_ms']:.0f} ms",
        "rw_flat_per_iteration": f"{per_it:.1f} ms",
        "rw_flat_iterations": str(flat["iterations"][0]),
        "rw_mid_iterations": str(mid["iterations"][0]),
        "rw_mid_mu9_iterations": str(mid9["iterations"][0]),
    }


def graph_figures() -> dict[str, str]:
    """HyQ's time split (``hyq-jump.json``), the full-table worker pairs
    (``table1-workers-full.json``) and the contention run (``contention.json``)."""
    hyq = _read("hyq-jump.json")
    runs = hyq["runs"]
    med = lambda key: statistics.median(r[key] for r in runs)  # noqa: E731
    out = {
        "hyq_robot_load": f"{hyq['robot_load']:.1f} s",
        "hyq_symbolic": f"{hyq['symbolic_robot']:.1f} s",
        "hyq_nlp_build": f"{hyq['nlp_build']:.1f} s",
        "hyq_solver_build": f"{hyq['solver_build']:.1f} s",
        "hyq_solves": _seconds([r["wall"] for r in runs]),
        "hyq_solve_median": f"{hyq['solve_median']:.1f} s",
        "hyq_iterations": "/".join(sorted({str(r["iterations"]) for r in runs})),
        "hyq_hessian": f"{med('nlp_hess_l'):.1f} s",
        "hyq_jacobian": f"{med('nlp_jac_g'):.1f} s",
        "hyq_other": f"{med('other'):.1f} s",
        "hyq_other_share": f"{100 * med('other') / hyq['solve_median']:.0f} %",
        "hyq_factorization": f"{1000 * med('other') / runs[0]['iterations']:.0f} ms",
    }
    clean = [p for p in _read("table1-workers-full.json")["pairs"] if p["note"].startswith("clean")]
    before = [p for p in clean if p.get("dask_bookkeeping", "default") == "default"]
    pairs = [p for p in clean if p.get("dask_bookkeeping") == "quiet"]

    def listed(ps):
        return ", ".join(
            f"{p['workers_1_wall_s']:.0f} s and {p['workers_2_wall_s']:.0f} s ({p['speedup']:.2f}x)"
            for p in ps
        )

    def inflation(ps):
        return "-".join(f"{v:.2f}" for v in sorted({round(p["job_inflation"], 2) for p in ps}))

    out.update(
        {
            "t1w_pairs": listed(pairs),
            "t1w_inflation": inflation(pairs),
            "t1w_speedup": f"{statistics.median(p['speedup'] for p in pairs):.2f}x",
            "t1w_pairs_before": listed(before),
            "t1w_inflation_before": inflation(before),
        }
    )
    pcq = _read("parallel_ceiling_quiet.json")
    for key, how in (("pool", "process-pool"), ("dask", "cimp-dask"), ("quiet", "cimp-dask-quiet")):
        out[f"pcq_{key}"] = f"x{pcq['table1'][how]['job_inflation']:.2f}"
    out["pcq_spin"] = f"{pcq['inflation']['spin']:.2f}x"
    idle = _read("dask_idle.json")["runs"]
    out["idle_default"] = f"{idle['Dask defaults']['cpu']['total']:.0f} %"
    out["idle_quiet"] = f"{idle['cimp (quieted)']['cpu']['total']:.0f} %"
    return out


def sim_hyq_figures() -> dict[str, str]:
    """HyQ plans executed in MuJoCo (``sim_hyq.json``, ``benchmarks/sim_hyq.py``)."""
    out = {}
    for r in _read("sim_hyq.json")["rows"]:
        key = "sq_" + r["preset"].replace("hyq-", "").replace("-", "_")
        if r.get("reference", "trapezoid") != "trapezoid":
            key += "_" + r["reference"]
        if r.get("trunk_gain_scale", 1.0) == 0:
            key += "_nofb"
        a = r["apex"]
        phases = r["phases"]
        out.update(
            {
                f"{key}_apex_plan": f"{a['planned']:.3f} m",
                f"{key}_apex_sim": f"{a['simulated']:.3f} m",
                f"{key}_apex_error": f"{100 * a['error']:+.1f} cm",
                f"{key}_speed_sim": f"{r['speed_ratio_sim']['ratio']:.2f}",
                f"{key}_speed_joint": r["speed_ratio_sim"]["joint"].replace("_joint", ""),
                f"{key}_speed_plan": f"{r['speed_ratio_plan']['ratio']:.2f}",
                f"{key}_support": "{:.2f}-{:.2f}".format(*r["final_support"]),
                f"{key}_iterations": " + ".join(str(p["iterations"]) for p in phases),
                f"{key}_build": " + ".join(f"{p['build_time']:.1f} s" for p in phases),
                f"{key}_solve": " + ".join(f"{p['solve_time']:.1f} s" for p in phases),
                f"{key}_rise": f"{r['apex_rise']:.3f} m",
                f"{key}_standing": "stands" if r["standing"] else "falls",
            }
        )
    return out


def library_tol_figures() -> dict[str, str]:
    """Library replans at two IPOPT tolerances (``library_tol.json``)."""
    s = _read("library_tol.json")["summary"]
    out = {"lt_n": str(s["1e-08"]["n"])}
    for name, key in (("tight", "1e-08"), ("loose", "1e-05")):
        v = s[key]
        out[f"lt_{name}_iterations"] = f"{v['iterations_median']:g}"
        out[f"lt_{name}_solve"] = f"{1e3 * v['solve_median']:.0f} ms"
        out[f"lt_{name}_p90"] = f"{1e3 * v['solve_p90']:.0f} ms"
        out[f"lt_{name}_apex"] = f"{100 * v['apex_error_max']:.1f} cm"
    return out


def knots_figures() -> dict[str, str]:
    """HyQ's time split with ``derivatives: knots``: the preset (``hyq-jump-knots.json``,
    ``hk_``), the preset with MUMPS's MC64 permutation back on (``hyq-jump-knots-mc64.json``,
    ``hp_``), with compiled knot Functions from a warm cache (``hyq-jump-compiled.json``,
    ``hc_``) and on an empty cache, compiling them (``hyq-jump-compile-first.json``, ``hf_``)."""
    out = {}
    for prefix, name in (
        ("hk", "hyq-jump-knots.json"),
        ("hp", "hyq-jump-knots-mc64.json"),
        ("hc", "hyq-jump-compiled.json"),
        ("hf", "hyq-jump-compile-first.json"),
    ):
        r = _read(name)
        runs = r["runs"]
        med = lambda key, runs=runs: statistics.median(x[key] for x in runs)  # noqa: E731
        out.update(
            {
                f"{prefix}_nlp_build": f"{r['nlp_build']:.1f} s",
                f"{prefix}_symbolic": f"{r['symbolic_robot']:.1f} s",
                f"{prefix}_solver_build": f"{r['solver_build']:.1f} s",
                f"{prefix}_build_total": f"{r['nlp_build'] + r['solver_build']:.1f} s",
                f"{prefix}_solve_median": f"{r['solve_median']:.1f} s",
                f"{prefix}_iterations": "/".join(sorted({str(x["iterations"]) for x in runs})),
                f"{prefix}_hessian": f"{med('nlp_hess_l'):.2f} s",
                f"{prefix}_jacobian": f"{med('nlp_jac_g'):.2f} s",
                f"{prefix}_other": f"{med('other'):.1f} s",
            }
        )
    return out


def mapped_figures() -> dict[str, str]:
    """The mapped per-knot NLP against the SX graph (``hyq_mapped.json``)."""
    r = _read("hyq_mapped.json")
    m, s = r["mapped"], r["sx"]
    out = {
        "hm_knots": " + ".join(str(n) for n in r["knot_functions"]),
        "hm_x_error": f"{r['x_error']:.0e}",
        "hm_iterations": str(m["iterations"]),
    }
    for name, row in (("mapped", m), ("sx", s)):
        out[f"hm_{name}_build"] = f"{row['build']:.1f} s"
        out[f"hm_{name}_solve"] = f"{row['solve']:.1f} s"
        out[f"hm_{name}_jac"] = f"{row['evals']['nlp_jac_g']:.1f} s"
        out[f"hm_{name}_hess"] = f"{row['evals']['nlp_hess_l']:.1f} s"
    return out


def endings_figures() -> dict[str, str]:
    """Every preset's final support (``endings.json``, ``benchmarks/endings.py``)."""
    rows = _read("endings.json")["rows"]
    return {
        "endings_n": str(len(rows)),
        "endings_steady": str(sum(bool(r.get("steady")) for r in rows)),
        "endings_min": f"{min(r['final_support_min'] for r in rows):.2f}",
        "endings_max": f"{max(r['final_support_max'] for r in rows):.2f}",
    }


def speed_figures() -> dict[str, str]:
    """The last ``cimp bench speed`` run (``speed/speed.json``): cold solves at N = 50, the
    reference, and the fastest library replans."""
    d = _read("speed/speed.json")
    s = d["summary"]
    rows = {(r["variant"], r["N"]): r for r in s["rows"]}
    ms = lambda v: f"{1e3 * v:.1f} ms"
    best = s["library_ldl_compiled_mu8_tol5"]
    eps = s["library_ldl_compiled_mu8_tol5_eps"]
    fourth = _read("speed-fourth-run/speed.json")["summary"]["rows"]
    rows4 = {(r["variant"], r["N"]): r for r in fourth}
    fifth = _read("speed-fifth-run/speed.json")["summary"]["rows"]
    rows5 = {(r["variant"], r["N"]): r for r in fifth}
    return {
        "sp_cold50": ms(rows[("ipopt-ldl-compiled", 50)]["cold"]["median"]),
        "sp_cold50_eps": ms(rows[("ipopt-ldl-compiled-eps", 50)]["cold"]["median"]),
        "sp_cold50_eps_p90": ms(rows[("ipopt-ldl-compiled-eps", 50)]["cold"]["p90"]),
        "sp_cold50_eps_its": f"{rows[('ipopt-ldl-compiled-eps', 50)]['cold']['iterations']:.0f}",
        "sp_cold50_its": f"{rows[('ipopt-ldl-compiled', 50)]['cold']['iterations']:.0f}",
        "sp_warm50_eps": ms(rows[("ipopt-ldl-compiled-eps", 50)]["warm"]["median"]),
        "sp_warm50_eps_its": f"{rows[('ipopt-ldl-compiled-eps', 50)]['warm']['iterations']:.0f}",
        "sp_warm50": ms(rows[("ipopt-ldl-compiled", 50)]["warm"]["median"]),
        "sp_warm50_its": f"{rows[('ipopt-ldl-compiled', 50)]['warm']['iterations']:.0f}",
        "sp_cold50_mumps": ms(rows[("ipopt", 50)]["cold"]["median"]),
        "sp_ref50": ms(rows[("ipopt", 50)]["reference_cold"]["median"]),
        "sp_nlpsol50": ms(rows[("ipopt", 50)]["nlpsol_cold"]["median"]),
        "sp_lib_best": f"{ms(best['median'])} / {ms(best['p90'])}",
        "sp_lib_within": best["apex_within_1cm"],
        "sp_lib_maxdiff": f"{100 * best['max_apex_difference']:.2f} cm",
        "sp_lib_maxdiff_cold": f"{100 * best['max_apex_difference_cold']:.2f} cm",
        "sp_lib_eps": f"{ms(eps['median'])} / {ms(eps['p90'])}",
        "sp_lib_eps_its": f"{eps['iterations']:.0f}",
        "sp_lib_eps_within": eps["apex_within_1cm"],
        "sp_lib_eps_check": eps["check_passed"],
        "sp_lib_its": f"{best['iterations']:.0f}",
        "sp_lib_cold_within": _cold_within(d["library_ldl_compiled_mu8_tol5"]["replans"]),
        "sp_lib_eps_cold_within": _cold_within(d["library_ldl_compiled_mu8_tol5_eps"]["replans"]),
        "sp_lib_refined": str(d["library_ldl_compiled_mu8_tol5"]["refined"]),
        "sp_lib_eps_refined": str(d["library_ldl_compiled_mu8_tol5_eps"]["refined"]),
        "sp_lib_eps_entries": str(d["library_ldl_compiled_mu8_tol5_eps"]["entries"]),
        "sp4_cold50_eps": ms(rows4[("ipopt-ldl-compiled-eps", 50)]["cold"]["median"]),
        "sp4_cold50_mumps": ms(rows4[("ipopt", 50)]["cold"]["median"]),
        "sp5_cold50_eps": ms(rows5[("ipopt-ldl-compiled-eps", 50)]["cold"]["median"]),
        "sp5_cold50_mumps": ms(rows5[("ipopt", 50)]["cold"]["median"]),
    }


def _cold_within(replans) -> str:
    """How many library replans end with the apex within 1 cm of the goal's cold plan."""
    n = sum(abs(r["apex"] - r["cold_apex"]) <= 0.01 for r in replans)
    return f"{n}/{len(replans)}"


def eps_figures() -> dict[str, str]:
    """A relaxation schedule against the single tight solve (``eps_schedule.json``,
    ``benchmarks/eps_schedule.py``): iterations over all goals per N, and the goal-0.85
    plans at N = 50."""
    d = _read("eps_schedule.json")
    out = {}
    for s in d["summary"]:
        key = f"eps_{s['N']}_" + {"1e-4": "one", "3e-3, 1e-4": "s3"}.get(s["schedule"], "")
        if key.endswith("_"):
            continue
        out[f"{key}_its"] = f"{s['iterations']:,}".replace(",", " ")
        out[f"{key}_fewer"] = f"{s['fewer_iterations']}/{s['plans']}"
        out[f"{key}_cost"] = f"{s['cost_not_higher']}/{s['plans']}"
    rows = {(r["N"], r["schedule"], r["goal"]): r for r in d["rows"]}
    for name, sched in (("one", "1e-4"), ("s3", "3e-3, 1e-4")):
        for goal in (0.84, 0.85, 0.92):
            r = rows[(50, sched, goal)]
            g = f"{round(100 * goal)}"
            out[f"eps_{name}_{g}_its"] = str(r["iterations"])
            out[f"eps_{name}_{g}_cost"] = f"{r['cost']:.4f}"
            out[f"eps_{name}_{g}_apex"] = f"{r['apex']:.3f} m"
            out[f"eps_{name}_{g}_apex_time"] = f"{r['apex_time']:.3f} s"
    apexes = [rows[(50, "3e-3, 1e-4", g)]["apex"] for g in (0.84, 0.85, 0.86)]
    out["eps_s3_apex_84_86"] = f"{min(apexes):.3f}-{max(apexes):.3f} m"
    out["eps_e2_max"] = str(  # the text speaks of N = 25 and 50
        max(
            s["max_iterations"]
            for s in d["summary"]
            if s["schedule"] == "1e-2, 1e-4" and s["N"] in (25, 50)
        )
    )
    return out


def ldl_figures() -> dict[str, str]:
    """MUMPS against cimp's LDLᵀ (``ldl_jump.json``) and Table I with LDLᵀ and, on the same
    machine, with MUMPS again (``table1-ldl/``, ``table1-mumps-rerun/``)."""
    d = _read("ldl_jump.json")
    f = d["factorization"]
    out = {
        "ldl_kkt_rows": f"{f['rows']:,}".replace(",", " "),
        "ldl_fact_mumps": f"{f['mumps_ms']:.2f} ms",
        "ldl_fact_ldl": f"{f['ldl_ms']:.2f} ms",
        "ldl_fact_ratio": f"{f['mumps_ms'] / f['ldl_ms']:.0f}x",
        "ldl_repeats": str(d["repeats"]),
        "ldl_machine": f"{d['machine']['cpu']}, {d['machine']['cores']} cores",
    }
    for r in d["rows"]:
        key = "hyq" if r["preset"] == "hyq-jump" else f"n{r['N']}"
        for name in ("mumps", "ldl"):
            v = r[name]
            out[f"ldl_{key}_{name}"] = (
                f"{v['solve_median']:.3f} s, {v['iterations']} it "
                f"({v['ms_per_iteration']:.2f} ms/it)"
            )
        out[f"ldl_{key}_speedup"] = f"{r['speedup']:.2f}x"
        out[f"ldl_{key}_cost"] = (
            "same"
            if abs(r["mumps"]["cost"] - r["ldl"]["cost"]) <= 1e-6 * abs(r["mumps"]["cost"])
            else f"{r['mumps']['cost']:.6f} / {r['ldl']['cost']:.6f}"
        )
    rows = _read("ldl_presets.json")["rows"]
    same = [
        r
        for r in rows
        if r["mumps"]["ok"]
        and r["ldl"]["ok"]
        and r["mumps"]["check"]
        and r["ldl"]["check"]
        and r["mumps"]["surface"] == r["ldl"]["surface"]
    ]
    dcost = [abs(r["ldl"]["cost"] - r["mumps"]["cost"]) / abs(r["mumps"]["cost"]) for r in same]
    speed = [r["mumps"]["solve_time"] / r["ldl"]["solve_time"] for r in same]
    out.update(
        {
            "ldlp_n": str(len(rows)),
            "ldlp_same": str(len(same)),
            "ldlp_cost_max": f"{100 * max(dcost):.2f} %",
            "ldlp_cost_same": str(sum(d < 1e-6 for d in dcost)),
            "ldlp_speedup": f"{min(speed):.2f}-{max(speed):.2f}x",
        }
    )
    for name, folder in (
        ("ldl", "table1-ldl"),
        ("mumps", "table1-mumps-rerun"),
        ("mv", "table1-mumps-vertical"),
        ("lv", "table1-ldl-vertical"),
    ):
        t = _read(f"{folder}/table1.json")
        for task, recipes in t["table"].items():
            for recipe, row in recipes.items():
                out[f"t1{name}_{task}_{recipe}_time"] = f"{row['time_reduction'][0]:.1f} %"
                out[f"t1{name}_{task}_{recipe}_top"] = f"{row['on_step_top']}/{row['goals']}"
                out[f"t1{name}_{task}_{recipe}_solve"] = f"{row['median_solve_time']:.3f} s"
                out[f"t1{name}_{task}_{recipe}_cost"] = f"{row['cost_reduction'][0]:.1f} %"
        out[f"t1{name}_machine"] = t["machine"]["cpu"]
        out.update(_phase_figures(t, f"t1{name}"))
    return out


def discovery_frame_figures() -> dict[str, str]:
    """Discovery with the ramp's force in its own or the vertical frame
    (``discovery_frame.json``): per linear solver and step task, steps on top, median
    wall time, the time reduction against ``single`` and the summed iterations."""
    d = _read("discovery_frame.json")
    out = {"df_repeats": str(d["repeats"]), "df_machine": d["machine"]["cpu"]}
    by = {(v["linear_solver"], v["task"], v["force_frame"] or "single"): v for v in d["variants"]}
    for (ls, task, frame), v in by.items():
        key = f"df_{ls}_{task}_{frame}"
        single = by[(ls, task, "single")]["median_wall"]
        out[f"{key}_top"] = f"{v['on_top']}/{len(v['rows'])}"
        out[f"{key}_wall"] = f"{v['median_wall']:.3f} s"
        out[f"{key}_time"] = f"{100 * (single - v['median_wall']) / single:.1f} %"
        out[f"{key}_its"] = " + ".join(str(i) for i in v["iterations"])
        if frame == "vertical":
            surf = by[(ls, task, "surface")]
            pairs = [
                (a["cost"], b["cost"])
                for a, b in zip(surf["rows"], v["rows"])
                if a["cost"] is not None and b["cost"] is not None
            ]
            gain = sorted(100 * (a - b) / a for a, b in pairs)
            out[f"{key}_cost_gain"] = f"{gain[len(gain) // 2]:.1f} %"
            out[f"{key}_cost_worse"] = str(sum(g < -0.1 for g in gain))
    for frame, folder in (
        ("surface", "robustness-step10"),
        ("vertical", "robustness-step10-vertical"),
    ):
        rates = _read(f"{folder}/robustness.json")["rates"]
        for name in ("discovery", "success"):
            r = rates[name]
            out[f"rob_{frame}_{name}"] = f"{r['count']}/{r['n']}"
    return out


myst_substitutions = {
    **figures(),
    **ldl_figures(),
    **discovery_frame_figures(),
    **endings_figures(),
    **mapped_figures(),
    **knots_figures(),
    **library_tol_figures(),
    **speed_figures(),
    **eps_figures(),
    **sim_hyq_figures(),
    **closed_loop_figures(),
    **replan_warm_figures(),
    **graph_figures(),
}


def setup(app):
    """Keep napoleon off attribute docstrings.

    cimp documents config fields with prose docstrings ("eps (schedule) of the full phase:
    ..."); napoleon would read the text before the first colon as the attribute's type.
    """
    from sphinx.ext import napoleon

    for listener in list(app.events.listeners.get("autodoc-process-docstring", [])):
        if listener.handler is napoleon._process_docstring:
            app.disconnect(listener.id)

    def process(app, what, name, obj, options, lines):
        if what != "attribute":
            napoleon._process_docstring(app, what, name, obj, options, lines)

    app.connect("autodoc-process-docstring", process)

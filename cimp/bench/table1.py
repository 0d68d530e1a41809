"""The paper's Table I: hierarchical vs single full-dynamics solves over 8 goal heights.

For each task (jump, 10 cm step, 15 cm step) and goal, every recipe plans from the
standing guess; each NLP is built once per (task, recipe) and the goal is an NLP
parameter, so repeats measure solves only. Per task and recipe the table gives the
median and the average over goals of the time reduction ``(T_single - T) / T_single``
and the cost reduction ``(J_single - J) / J_single`` (in %), where ``T`` is the median
over repeats of the solve wall time summed over phases and ``J`` the final cost (the
same full-dynamics cost for every recipe). Reductions are taken over the goals where
both plans succeeded and passed the independent check; discovery (final foothold on
the step top) is counted over all goals.

Every recipe solves with IPOPT and cimp's sparse LDLᵀ (``--linear-solver ldl``, the
default here; ``mumps`` runs the recipes as configured), and the discovery recipe's
exploring ramp carries its force in the vertical frame (``--force-frame vertical``, the
default here; ``surface`` runs the recipe's default). With MUMPS a centroidal iteration
costs about what a full one does (the factorization dominates both), so the hierarchical
scheme cannot save time on the jump; with LDLᵀ the evaluations dominate, and the
centroidal phase's are the cheaper ones (docs/benchmarks.md).
"""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cimp.core.files import write_text_atomic

#: the paper's Table I (time and cost reduction in %, median / average)
PAPER = {
    "jump": {"time": (10.36, 0.0), "cost": (0.0, 1.44)},
    "step": {"time": (48.29, 30.46), "cost": (0.0, 12.91)},
}

#: task -> (preset, goals). Jump goals lie above the highest standing trunk height
#: (0.762 m); step goals between it and the highest stance on the step top
#: (see docs/benchmarks.md for how they were chosen).
TASKS = {
    "jump": ("hyl-jump", [0.78, 0.80, 0.82, 0.84, 0.86, 0.88, 0.90, 0.92]),
    "step10": ("hyl-step10", [0.775, 0.785, 0.795, 0.805, 0.815, 0.825, 0.835, 0.845]),
    "step15": ("hyl-step15", [0.80, 0.81, 0.82, 0.83, 0.84, 0.85, 0.86, 0.87]),
}
RECIPES = ["single", "hierarchical", "discovery"]


def _run_one(robot, task_cls, task_cfg, goal, terrain, pipeline, model_path, data):
    from cimp.analysis.check import check_plan
    from cimp.analysis.sequence import contact_sequence
    from cimp.core.component import validate_params
    from cimp.core.errors import SolveFailed

    task = task_cls(
        validate_params(task_cls.Config, {**task_cfg, "goal_height": goal}, "task.params")
    )
    error = None
    t0 = time.perf_counter()
    try:
        plans = pipeline.run(robot, task, terrain, data=data).plans
    except SolveFailed as exc:
        plans, error = exc.plans, str(exc)
    wall = time.perf_counter() - t0
    plan = plans[-1]
    plan.terrain = terrain.geometry()
    seq = contact_sequence(plan, force_tol=0.01 * robot.weight)
    final = [i for i in seq if i.mode == "stance" and i.end == plan.N]
    report = check_plan(plan, model_path)
    phases = [s for p in plans for s in p.solver]
    return {
        "goal": goal,
        "ok": error is None,
        "error": error,
        "check": report.passed,
        "check_failed": report.failed(),
        "iterations": [s["iterations"] for s in phases],
        "phases": [s["phase"] for s in phases],
        "solve_time": sum(s["solve_time"] for s in phases),
        "phase_solve_times": [s["solve_time"] for s in phases],
        "build_time": sum(s["nlp_build_time"] + s["build_time"] for s in phases),
        "wall_time": wall,
        "cost": plan.metrics.get("cost"),
        "apex": float(max(robot.trunk_height(q) for q in plan.q)),
        "final_surface": final[-1].surface if final else None,
        "final_foothold": final[-1].foothold if final else None,
    }


#: per process: (preset, recipe) -> (setup, pipeline workspace, model path), so every goal
#: and repeat a process runs re-solves the NLPs it built for that task and recipe
_WORKSPACES: dict = {}


@dataclass(frozen=True)
class Setting:
    """How every recipe of the table solves: IPOPT's ``linear_solver`` and ``warm_mu_init``
    (``None``: the recipe's own) and the ``force_frame`` of discovery's exploring ramp.
    ``Setting()`` is the benchmark's default; :meth:`recipes_own` the recipes as
    configured."""

    linear_solver: str = "ldl"
    force_frame: str = "vertical"
    warm_mu_init: float | None = 1.0e-6

    @classmethod
    def recipes_own(cls) -> Setting:
        """The recipes' defaults: MUMPS, IPOPT's ``warm_mu_init``, the ramp's own frame."""
        return cls("mumps", "surface", None)


def recipe_override(recipe: str, setting: Setting | None = None) -> str:
    """The ``--set`` of a Table I cell's recipe: its defaults, changed where ``setting``
    (default: :meth:`Setting.recipes_own`, nothing changed) differs from them."""
    s = setting or Setting.recipes_own()
    solver = []
    if s.linear_solver != "mumps":
        solver.append(f"linear_solver: {s.linear_solver}")
    if s.warm_mu_init is not None:
        solver.append(f"warm_mu_init: {s.warm_mu_init:.6e}")
    params = []
    if solver:
        params.append(f"solver: {{kind: ipopt, params: {{{', '.join(solver)}}}}}")
    if recipe == "discovery" and s.force_frame != "surface":
        params.append(f"stages: [{{force_frame: {s.force_frame}}}]")
    inner = f", params: {{{', '.join(params)}}}" if params else ""
    return f"recipe={{kind: {recipe}{inner}}}"


def cell(
    task_name: str,
    recipe: str,
    goal: float,
    repeats: int,
    setting: Setting = Setting(),
) -> dict:
    """One cell of the table: ``task_name`` planned with ``recipe`` at ``goal``, ``repeats``
    times (the row of the first repeat, with the median solve time), solved as ``setting``
    says. Runs in any process; each process builds the NLPs of a (task, recipe) once."""
    from cimp.core.config import load
    from cimp.run import write_model

    preset = TASKS[task_name][0]
    key = (preset, recipe, setting)
    if key not in _WORKSPACES:
        setup = load(preset, [recipe_override(recipe, setting)])
        model_path = write_model(
            setup.robot, Path(tempfile.mkdtemp()) / f"{task_name}_{recipe}.urdf"
        )
        _WORKSPACES[key] = (setup, setup.pipeline.create_data(), model_path)
    setup, data, model_path = _WORKSPACES[key]
    reps = [
        _run_one(
            setup.robot,
            type(setup.task),
            setup.config.task.params,
            goal,
            setup.terrain,
            setup.pipeline,
            model_path,
            data,
        )
        for _ in range(repeats)
    ]
    row = dict(reps[0])
    row["solve_time"] = statistics.median(r["solve_time"] for r in reps)
    row["solve_times"] = [r["solve_time"] for r in reps]
    row["build_time"] = max(r["build_time"] for r in reps)
    return row


def group(
    task_name: str,
    recipe: str,
    goals: list,
    repeats: int,
    setting: Setting = Setting(),
) -> list[dict]:
    """The cells of one (task, recipe) pair at every goal, in order (see :func:`cell`)."""
    return [cell(task_name, recipe, goal, repeats, setting) for goal in goals]


def run(
    *,
    repeats: int = 3,
    quick: bool = False,
    tasks=None,
    recipes=None,
    log=print,
    workers: int = 1,
    scheduler: str | None = None,
    setting: Setting = Setting(),
) -> dict:
    """Run the benchmark; return the JSON-friendly results (see the module docstring).
    ``setting`` is how every recipe solves (:class:`Setting`: IPOPT's linear solver and
    ``warm_mu_init``, the discovery recipe's ramp force frame,
    :class:`~cimp.contacts.terrains.SmoothStepTerrain`).

    With ``workers > 1`` (or a ``scheduler`` address) the cells run on Dask distributed, as
    :mod:`cimp.sweep.engine` runs sweeps; ``workers = 1`` runs them here, in order.
    """
    from cimp.bench.machine import cpu_counters, cpu_share, machine_info

    tasks = tasks or list(TASKS)
    recipes = recipes or list(RECIPES)
    if "single" not in recipes:
        recipes = ["single", *recipes]
    results = {
        "machine": machine_info(),
        "repeats": repeats,
        "quick": quick,
        "recipes": recipes,
        "workers": workers,
        "scheduler": scheduler,
        "linear_solver": setting.linear_solver,
        "force_frame": setting.force_frame,
        "warm_mu_init": setting.warm_mu_init,
        "runs": {},
    }
    cells = [
        (t, r, g)
        for t in tasks
        for r in recipes
        for g in (TASKS[t][1][::3] if quick else TASKS[t][1])
    ]
    t_start = time.perf_counter()
    cpu0 = cpu_counters()

    def report(c, row):
        log(
            f"{c[0]:<7} {c[1]:<13} goal {c[2]:.3f}: {'ok' if row['ok'] else 'FAIL'}"
            f"{'' if row['check'] else ' (check failed)'}  it {row['iterations']}  "
            f"solve {row['solve_time']:.3f} s  cost {row['cost']:.4f}  apex {row['apex']:.3f}"
            f"  final {row['final_surface']}"
        )

    rows = {}
    if workers <= 1 and scheduler is None:
        for c in cells:
            rows[c] = cell(*c, repeats, setting)
            report(c, rows[c])
    else:
        rows = _run_on_dask(cells, repeats, workers, scheduler, report, log, setting)
    for c in cells:
        results["runs"].setdefault(c[0], {}).setdefault(c[1], []).append(rows[c])
    results["wall_time"] = time.perf_counter() - t_start
    results["cpu_share"] = cpu_share(cpu0)
    results["table"] = table(results)
    return results


def longest_first(pairs) -> list:
    """``(task, recipe)`` pairs in the order their jobs go to a cluster: the step tasks'
    two-phase recipes (the longest jobs) first, then the step tasks' ``single``, then the
    jump."""
    return sorted(pairs, key=lambda g: (g[0] == "jump", g[1] == "single"))


def _run_on_dask(cells, repeats, workers, scheduler, report, log, setting=Setting()) -> dict:
    from contextlib import ExitStack

    from distributed import Client, as_completed

    from cimp.sweep.cluster import local_cluster, warn_slow_workers

    with ExitStack() as stack:
        if scheduler is None:
            client = stack.enter_context(local_cluster(workers))
        else:
            client = stack.enter_context(Client(scheduler))
            warn_slow_workers(client, log)
        if getattr(client, "dashboard_link", None):
            log(f"Dask dashboard: {client.dashboard_link}")
        # One job per (task, recipe): a worker builds that pair's NLPs once and re-solves
        # them for every goal (cells of one pair on two workers would build them twice).
        groups: dict = {}
        for c in cells:
            groups.setdefault(c[:2], []).append(c[2])
        order = longest_first(groups)
        batch = client.map(  # one batch: handed out in this order, one job per free worker
            group,
            [g[0] for g in order],
            [g[1] for g in order],
            [groups[g] for g in order],
            [repeats] * len(order),
            [setting] * len(order),
            pure=False,
        )
        futures = dict(zip(batch, order))
        rows = {}
        for fut in as_completed(futures):
            g = futures[fut]
            for goal, row in zip(groups[g], fut.result()):
                rows[(*g, goal)] = row
                report((*g, goal), row)
        return rows


def _stats(values):
    return (float(np.median(values)), float(np.mean(values))) if values else (None, None)


def table(results: dict) -> dict:
    """Per task and recipe: time/cost reductions vs single (median, average) and counts."""
    out = {}
    for task_name, by_recipe in results["runs"].items():
        base = {r["goal"]: r for r in by_recipe["single"]}
        for recipe, rows in by_recipe.items():
            good = lambda r: r["ok"] and r["check"]
            pairs = [(base[r["goal"]], r) for r in rows if good(r) and good(base[r["goal"]])]
            dt = [100 * (b["solve_time"] - r["solve_time"]) / b["solve_time"] for b, r in pairs]
            dc = [100 * (b["cost"] - r["cost"]) / b["cost"] for b, r in pairs]
            its = [sum(r["iterations"]) for r in rows]
            out.setdefault(task_name, {})[recipe] = {
                "time_reduction": _stats(dt),
                "cost_reduction": _stats(dc),
                "compared": len(pairs),
                "success": sum(good(r) for r in rows),
                "goals": len(rows),
                "on_step_top": sum(r["final_surface"] == "box0.top" for r in rows),
                "median_solve_time": float(np.median([r["solve_time"] for r in rows])),
                "median_iterations": float(np.median(its)),
            }
    return out


def _mu(value) -> str:
    return "the recipes' own (1e-4)" if value is None else f"{value:g}"


def _cpu_note(share) -> str:
    if not share:
        return ""
    return (
        f" (machine CPU over the run: {100 * share['busy']:.0f} % busy, "
        f"{100 * share['steal']:.0f} % taken by the hypervisor)"
    )


def markdown(results: dict) -> str:
    """``table1.md``: the table beside the paper's, then the per-goal runs."""
    m = results["machine"]
    fmt = lambda x: "–" if x is None else f"{x:.1f}"
    lines = [
        "# Table I: hierarchical vs single full-dynamics solve",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores; casadi {m['casadi']}, IPOPT {m['ipopt']}, "
        f"pinocchio {m['pinocchio']}; IPOPT's linear solver "
        f"{results.get('linear_solver', 'mumps')}; discovery's ramp force frame "
        f"{results.get('force_frame', 'surface')}; IPOPT's warm_mu_init "
        f"{_mu(results.get('warm_mu_init'))}; "
        f"{results['repeats']} repeats (times are medians of repeats); "
        f"total wall time {results['wall_time']:.0f} s{_cpu_note(results.get('cpu_share'))}.",
        "",
        "| task | recipe | time red. Md. [%] | time red. Av. [%] "
        "| cost red. Md. [%] | cost red. Av. [%] "
        "| paper time Md./Av. | paper cost Md./Av. | success | on step top "
        "| median solve [s] | median iterations |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for task_name, by_recipe in results["table"].items():
        paper = PAPER["jump" if task_name == "jump" else "step"]
        for recipe, t in by_recipe.items():
            top = "–" if task_name == "jump" else f"{t['on_step_top']}/{t['goals']}"
            lines.append(
                f"| {task_name} | {recipe} | {fmt(t['time_reduction'][0])} | "
                f"{fmt(t['time_reduction'][1])} | "
                f"{fmt(t['cost_reduction'][0])} | {fmt(t['cost_reduction'][1])} | "
                f"{paper['time'][0]} / {paper['time'][1]} | "
                f"{paper['cost'][0]} / {paper['cost'][1]} | "
                f"{t['success']}/{t['goals']} | {top} | {t['median_solve_time']:.3f} | "
                f"{t['median_iterations']:.0f} |"
            )
    lines += [
        "",
        "Reductions are vs `single` over the goals where both succeeded and passed `cimp check`.",
        "",
        "## Runs",
        "",
        "| task | recipe | goal | ok | check | iterations | solve [s] | cost | apex [m] | final |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for task_name, by_recipe in results["runs"].items():
        for recipe, rows in by_recipe.items():
            for r in rows:
                lines.append(
                    f"| {task_name} | {recipe} | {r['goal']:.2f} | {r['ok']} | {r['check']} | "
                    f"{'+'.join(map(str, r['iterations']))} | {r['solve_time']:.3f} | "
                    f"{r['cost']:.4f} | "
                    f"{r['apex']:.3f} | {r['final_surface']} |"
                )
    return "\n".join(lines) + "\n"


def plot(results: dict, path: Path) -> Path:
    """Per-goal solve time and cost of every recipe, one column per task."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results["runs"])
    fig, axes = plt.subplots(2, len(names), figsize=(4.2 * len(names), 6), squeeze=False)
    for j, task_name in enumerate(names):
        for recipe, rows in results["runs"][task_name].items():
            g = [r["goal"] for r in rows]
            mark = ["o" if (r["ok"] and r["check"]) else "x" for r in rows]
            axes[0, j].plot(g, [r["solve_time"] for r in rows], "-", label=recipe)
            axes[1, j].plot(g, [r["cost"] for r in rows], "-", label=recipe)
            for gi, r, mk in zip(g, rows, mark):
                axes[0, j].plot(gi, r["solve_time"], mk, color=axes[0, j].lines[-1 - 0].get_color())
        axes[0, j].set_title(task_name)
        axes[0, j].set_ylabel("solve time [s]")
        axes[1, j].set_ylabel("cost")
        axes[1, j].set_xlabel("goal trunk height [m]")
        axes[0, j].legend(fontsize=8)
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
    fig.suptitle("Table I benchmark (x = failed or check failed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(out: str | Path, *, log=print, **options) -> dict:
    """Run (``options`` are :func:`run`'s) and write ``table1.json``, ``table1.md`` and
    ``table1.png`` into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = run(log=log, **options)
    write_text_atomic(out / "table1.json", json.dumps(results, indent=1, default=str))
    write_text_atomic(out / "table1.md", markdown(results))
    plot(results, out / "table1.png")
    log(markdown(results).split("## Runs")[0])
    return results

"""Run a config end to end: plan, check, summarize and write the files (``plan.json``,
``model.urdf``, ``summary.json``, ``plot.png``).

This is what ``cimp plan`` does, as a function for scripts and benchmarks. It sits above
``cimp.core`` (it uses the independent check and the plotting of :mod:`cimp.analysis`),
and nothing in ``cimp.core`` imports it.
"""

from __future__ import annotations

import json
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from cimp.core.config import PlanConfig, setup
from cimp.core.errors import SolveFailed
from cimp.core.pipeline import PlanSetup, RunResult


def write_model(robot, path: Path) -> Path:
    """Write the exact URDF used (limits overridden by the robot's config included)."""
    tree = ET.parse(robot.urdf_path())
    overrides = {
        "effort": robot.config.effort_limits or {},
        "velocity": robot.config.velocity_limits or {},
    }
    for joint in tree.getroot().iter("joint"):
        limit = joint.find("limit")
        for attr, table in overrides.items():
            if joint.get("name") in table and limit is not None:
                limit.set(attr, repr(float(table[joint.get("name")])))
    tree.write(path, encoding="unicode", xml_declaration=True)
    return path


def summarize(robot, task, plans, *, check=None, wall_time=None) -> dict:
    """Key figures of a pipeline run (the ``summary.json`` content): solver figures, the
    discovered contact sequence, the check, and the task's own ``metrics``."""
    from cimp.analysis.sequence import contact_sequence

    plan = plans[-1]
    seq = plan.contact_sequence or contact_sequence(plan, force_tol=0.01 * robot.weight)
    final = [i for i in seq if i.mode == "stance" and i.end == plan.N]
    phases = [s for p in plans for s in p.solver]
    out = {
        "robot": robot.name,
        "task": plan.task,
        "status": phases[-1]["status"] if phases else "unknown",
        "phases": phases,
        "iterations": sum(s["iterations"] for s in phases),
        "solve_time": sum(s["solve_time"] for s in phases),
        "build_time": sum(s["nlp_build_time"] + s["build_time"] for s in phases),
        "cost": plan.metrics.get("cost"),
        "cost_terms": plan.metrics.get("cost_terms", {}),
        "metrics": task.metrics(robot, plan),
        "flight": any(i.mode == "flight" for i in seq),
        "contact_sequence": [i.to_dict() for i in seq],
        "final_foothold": final[-1].to_dict() if final else None,
        "eps": plan.eps,
    }
    if "diagnosis" in plan.metrics:
        out["diagnosis"] = plan.metrics["diagnosis"]
    if check is not None:
        out["check"] = check.to_dict()
    if wall_time is not None:
        out["wall_time"] = wall_time
    return out


def plan(
    config: PlanSetup | PlanConfig,
    out: str | Path | None = None,
    *,
    log=None,
    plot: bool = True,
    check: bool = True,
    data=None,
) -> RunResult:
    """Plan ``config`` (a :class:`~cimp.core.pipeline.PlanSetup` from
    :func:`cimp.core.config.load`, or a validated :class:`~cimp.core.config.PlanConfig`);
    write the files to ``out`` if given. Never loses a computed plan: on a failed phase
    the last iterate is written, with the diagnosis in the summary. ``data`` is the
    pipeline's workspace (:meth:`~cimp.core.pipeline.Pipeline.create_data`) to reuse
    between calls."""
    from cimp.analysis.check import check_plan
    from cimp.analysis.sequence import contact_sequence

    s = config if isinstance(config, PlanSetup) else setup(config)
    robot, terrain, task = s.robot, s.terrain, s.task
    t0 = time.perf_counter()
    error = None
    try:
        result = s.pipeline.run(robot, task, terrain, data=data, log=log)
    except SolveFailed as exc:
        result, error = RunResult(exc.plans), str(exc)
    wall = time.perf_counter() - t0
    plans = result.plans
    final = plans[-1]
    final.terrain = terrain.geometry()
    final.contact_sequence = contact_sequence(final, force_tol=0.01 * robot.weight)
    files = {}
    report = None
    out_dir = Path(out) if out is not None else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        files["model"] = write_model(robot, out_dir / "model.urdf")
    if check:
        import tempfile

        model_path = files.get("model")
        if model_path is None:
            tmp = Path(tempfile.mkdtemp()) / "model.urdf"
            model_path = write_model(robot, tmp)
        report = check_plan(final, model_path)
    summary = summarize(robot, task, plans, check=report, wall_time=wall)
    final.metrics.update(summary["metrics"])
    ok = error is None and (report is None or report.passed)
    summary["ok"] = ok
    if error:
        summary["error"] = error
    elif report is not None and not report.passed:
        summary["error"] = "the plan failed the independent check: " + ", ".join(report.failed())
    if out_dir is not None:
        files["plan"] = final.save(out_dir / "plan.json")
        for i, p in enumerate(plans[:-1]):
            p.save(out_dir / f"phase{i}_{p.solver[0]['phase'] if p.solver else i}.json")
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default))
        files["summary"] = out_dir / "summary.json"
        if plot:
            from cimp.analysis.plotting import plot_plan

            files["plot"] = plot_plan(final, out_dir / "plot.png", task=task, robot=robot)
    result.summary, result.ok, result.error, result.files = summary, ok, summary.get("error"), files
    return result


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o))

"""Run a config end to end and write its files (``plan.json``, ``model.urdf``, ``summary.json``, ``plot.png``).

This is what ``cimp plan`` does, as a function for scripts and benchmarks.
"""

from __future__ import annotations

import json
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cimp.core.config import PlanConfig
from cimp.core.errors import SolveFailed
from cimp.core.pipeline import build_all


@dataclass
class Outcome:
    """Result of :func:`plan`: the plans of every phase, the final one, its summary."""

    plans: list
    summary: dict
    ok: bool
    error: str | None = None
    files: dict = field(default_factory=dict)

    @property
    def plan(self):
        """The final plan (of the last phase run), or None when no phase ran."""
        return self.plans[-1] if self.plans else None


def write_model(robot, path: Path) -> Path:
    """Write the exact URDF used (limits overridden by the robot's config included)."""
    tree = ET.parse(robot.urdf_path())
    overrides = {"effort": robot.config.effort_limits or {}, "velocity": robot.config.velocity_limits or {}}
    for joint in tree.getroot().iter("joint"):
        limit = joint.find("limit")
        for attr, table in overrides.items():
            if joint.get("name") in table and limit is not None:
                limit.set(attr, repr(float(table[joint.get("name")])))
    tree.write(path, encoding="unicode", xml_declaration=True)
    return path


def summarize(robot, task, plans, *, check=None, wall_time=None) -> dict:
    """Key figures of a pipeline run (the ``summary.json`` content)."""
    from cimp.core.sequence import contact_sequence

    plan = plans[-1]
    trunk = np.array([robot.trunk_height(q) for q in plan.q])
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
        "goal_height": task.parameters().get("goal_height"),
        "apex_trunk_height": float(trunk.max()),
        "apex_time": float(plan.t[int(trunk.argmax())]),
        "final_trunk_height": float(trunk[-1]),
        "max_stance_trunk_height": robot.max_stance_trunk_height(),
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


def plan(config: PlanConfig, out: str | Path | None = None, *, log=None, plot: bool = True,
         check: bool = True) -> Outcome:
    """Plan ``config``; write the files to ``out`` if given. Never loses a computed plan:
    on a failed phase the last iterate is written, with the diagnosis in the summary."""
    from cimp.core.check import check_plan
    from cimp.core.sequence import contact_sequence

    robot, terrain, task, pipeline = build_all(config)
    t0 = time.perf_counter()
    error = None
    try:
        plans = pipeline.run(robot, task, terrain, log=log).plans
    except SolveFailed as exc:
        plans, error = exc.plans, str(exc)
    wall = time.perf_counter() - t0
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
    final.metrics.update({k: summary[k] for k in ("apex_trunk_height", "max_stance_trunk_height")})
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
            from cimp.core.plotting import plot_plan

            files["plot"] = plot_plan(final, out_dir / "plot.png", goal=summary["goal_height"],
                                      trunk_frame=robot.meta.trunk_frame,
                                      model_path=files["model"])
    return Outcome(plans, summary, ok, summary.get("error"), files)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o))

"""Fidelity of HyL plans per preset and transcription: planned vs executed in MuJoCo.

Every case plans a preset (with overrides that switch its full phases to another
transcription or clearance), checks it with ``cimp check``'s physics check, measures the
smallest distance of the foot to the boxes along the continuous plan (1 ms samples of the
plan's interpolation, exact box, ground left out: negative means the planned path cuts
into a box) and executes it in MuJoCo with the paper's controller twice, tracking the
knot-Hermite reference and the constant-acceleration (``trapezoid``) one, recording how
close the executed foot came to the box's front face (:func:`front_gap`).

    PYTHONPATH=. python benchmarks/fidelity.py [--cases NAME ...] [--work DIR]
        [--out benchmarks/results/fidelity.json]

Plans already in ``--work`` (``<case>/plan.json``) are reused (their plan time is kept in
``<case>/fidelity_plan_time.json``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

MID = "transcription={kind: midpoint}"
#: case -> (preset, overrides, transcription of its last full phase)
CASES = {
    "hyl-jump": ("hyl-jump", [], "backward_euler"),
    "hyl-jump/midpoint": ("hyl-jump-midpoint", [], "midpoint"),
    "hyl-jump-lift": ("hyl-jump-lift", [], "backward_euler"),
    "hyl-jump-lift/midpoint": ("hyl-jump-lift", [f"pipeline.0.{MID}"], "midpoint"),
    "hyl-three-phase": ("hyl-three-phase", [], "backward_euler"),
    "hyl-three-phase/midpoint": (
        "hyl-three-phase",
        [f"pipeline.1.{MID}", f"pipeline.2.{MID}"],
        "midpoint",
    ),
    "hyl-jump-refined": ("hyl-jump-refined", [], "backward_euler"),
    "hyl-step10": ("hyl-step10", [], "backward_euler"),
    "hyl-step10/midpoint": ("hyl-step10-midpoint", [], "midpoint"),
    "hyl-step10/midpoint-knots-only": (
        "hyl-step10-midpoint",
        ["recipe.params.transcription.params.clearance_samples=0"],
        "midpoint",
    ),
    "hyl-step10/midpoint-no-margin": (
        "hyl-step10-midpoint",
        ["recipe.params.transcription.params.clearance_margin=0.0"],
        "midpoint",
    ),
    "hyl-step15": ("hyl-step15", [], "backward_euler"),
    "hyl-step15/midpoint": ("hyl-step15-midpoint", [], "midpoint"),
    "hyl-step15/midpoint-knots-only": (
        "hyl-step15-midpoint",
        ["recipe.params.transcription.params.clearance_samples=0"],
        "midpoint",
    ),
    "hyl-step15/midpoint-no-margin": (
        "hyl-step15-midpoint",
        ["recipe.params.transcription.params.clearance_margin=0.0"],
        "midpoint",
    ),
}
REFERENCES = ("hermite", "trapezoid")


def plan_case(name: str, work: Path) -> tuple[Path, float]:
    """The case's plan directory and its planning wall time (s)."""
    from cimp.core.config import load
    from cimp.run import plan

    preset, overrides, _ = CASES[name]
    out = work / name.replace("/", "__")
    stamp = out / "fidelity_plan_time.json"
    if (out / "plan.json").is_file() and stamp.is_file():
        return out, json.loads(stamp.read_text())["seconds"]
    t0 = time.perf_counter()
    outcome = plan(load(preset, overrides), out, plot=False)
    seconds = time.perf_counter() - t0
    if not outcome.ok:
        raise SystemExit(f"{name}: {outcome.error}")
    stamp.write_text(json.dumps({"seconds": seconds}))
    return out, seconds


def front_gap(plan, res) -> float | None:
    """The smallest exact distance (m) of the executed contact point to a box where its
    nearest face is the front one (the face the foot meets when it hits the box's front
    corner on the way up), or None on a terrain without boxes. The simulated terrain is
    eroded by the foot radius (:mod:`cimp.sim.mjcf`), so the foot touches that face
    exactly where this distance reaches 0; below 0 it pressed into it."""
    import numpy as np

    from cimp.core.geometry import terrain_distance

    if not plan.terrain["boxes"]:
        return None
    boxes = {"ground_height": -1e9, "boxes": plan.terrain["boxes"]}
    gap = np.inf
    for track in res.contacts.values():
        for p in np.asarray(track["position"]):
            d, face, _ = terrain_distance(boxes, p)
            if face.endswith(".front"):
                gap = min(gap, d)
    return float(gap)


def measure(name: str, work: Path) -> dict:
    """One row of the table (see the module docstring)."""
    from cimp.analysis.check import check_plan, load_checked
    from cimp.analysis.clearance import box_clearance
    from cimp.sim.simulate import SimOptions, simulate

    d, seconds = plan_case(name, work)
    plan, model = load_checked(d)
    report = check_plan(plan, model)
    row = {
        "case": name,
        "preset": CASES[name][0],
        "transcription": plan.transcription,
        "h": plan.h,
        "N": plan.N,
        "plan_seconds": seconds,
        "check": report.passed,
        "check_failed": report.failed(),
        "box_clearance": box_clearance(plan, model)["min"] if plan.terrain["boxes"] else None,
    }
    for ref in REFERENCES:
        res = simulate(plan, model, SimOptions(reference=ref))
        m = res.metrics
        v = m["velocity"]
        row[ref] = {
            "apex_plan": m["apex"]["planned"],
            "apex_sim": m["apex"]["simulated"],
            "apex_error": m["apex"]["error"],
            "v_ratio": max(v[j]["ratio"] for j in v),
            "v_peak": {j: v[j]["max_abs"] for j in v},
            "surface": m["final_foothold"]["foot"]["surface"],
            "on_intended_surface": m["final_foothold"]["foot"]["on_intended_surface"],
            "standing": m["standing"],
            "front_gap": front_gap(plan, res),
        }
    return row


def main(argv=None) -> int:
    from cimp.bench.machine import machine_info

    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--work", type=Path, default=Path("/tmp/cimp-fidelity"))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/fidelity.json"))
    a = ap.parse_args(argv)
    rows = []
    print(
        f"{'case':<34}{'h':>6}{'apex plan':>10}{'herm.':>8}{'err':>8}{'trap.':>8}{'err':>8}"
        f"{'v/lim':>6}{'box':>8}{'front':>8}  surface       check  plan s"
    )
    for name in a.cases:
        r = measure(name, a.work)
        rows.append(r)
        hm, tr = r["hermite"], r["trapezoid"]
        box, front = r["box_clearance"], hm["front_gap"]
        print(
            f"{name:<34}{r['h']:>6.3f}{hm['apex_plan']:>10.4f}{hm['apex_sim']:>8.4f}"
            f"{hm['apex_error']:>+8.4f}{tr['apex_sim']:>8.4f}{tr['apex_error']:>+8.4f}"
            f"{hm['v_ratio']:>6.2f}{(f'{box * 1e3:+.1f}mm' if box is not None else '-'):>8}"
            f"{(f'{front * 1e3:+.1f}mm' if front is not None else '-'):>8}"
            f"  {hm['surface']:<13} {'PASS' if r['check'] else 'FAIL'}  {r['plan_seconds']:.1f}",
            flush=True,
        )
    a.out.parent.mkdir(parents=True, exist_ok=True)
    import mujoco

    doc = {
        "machine": machine_info(),
        "mujoco": mujoco.__version__,
        "load": os.getloadavg()[0],
        "rows": rows,
    }
    a.out.write_text(json.dumps(doc, indent=1))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

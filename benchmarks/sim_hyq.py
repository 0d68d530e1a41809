"""HyQ plans executed in MuJoCo: planned vs simulated apex, standing, joint speeds.

For each preset (default ``hyq-jump``, ``hyq-jump-midpoint`` and ``hyq-box10``) it plans
with :func:`cimp.run.plan` (the independent check included), then runs ``cimp simulate``'s
executor with its default settings (free joint, PD + feed-forward on the 12 joints at
250 Hz, the trunk feedback of HyQ's metadata) in three variants: the default ``trapezoid``
PD reference, ``hermite`` (through the knots), and ``trapezoid`` without the trunk
feedback (``--trunk-gain-scale 0``). It records the apex of the trunk
in the plan and in the simulation, whether the robot stands at the end with every foot
on its planned surface, the largest joint speed over its limit (simulated and planned),
the final support (total vertical force over the last 5 knots, body weights), the gait
and the solver's iterations and times.

    PYTHONPATH=. python benchmarks/sim_hyq.py [--presets hyq-jump ...] [--work DIR]
        [--out benchmarks/results/sim_hyq.json]

Plans already in ``--work`` (``<preset>/plan.json`` with its ``summary.json``) are reused.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def plan_dir(preset: str, work: Path) -> tuple[Path, float | None]:
    """The preset's plan directory and its planning wall time (None when reused)."""
    from cimp.core.config import load
    from cimp.run import plan

    out = work / preset
    if (out / "plan.json").is_file() and (out / "summary.json").is_file():
        return out, None
    t0 = time.perf_counter()
    outcome = plan(load(preset), out, log=None, plot=False)
    seconds = time.perf_counter() - t0
    if not outcome.ok:
        raise SystemExit(f"{preset}: {outcome.error}")
    return out, seconds


#: (PD reference, factor on the trunk feedback gains) of each simulation
VARIANTS = (("trapezoid", 1.0), ("hermite", 1.0), ("trapezoid", 0.0))


def row(preset: str, work: Path, reference: str = "trapezoid", trunk: float = 1.0) -> dict:
    """Plan (or reuse) and simulate ``preset`` with the PD ``reference`` and the trunk
    feedback gains scaled by ``trunk``; its measurements."""
    from cimp.core.plan import Plan
    from cimp.sim.simulate import SimOptions, simulate

    out, seconds = plan_dir(preset, work)
    summary = json.loads((out / "summary.json").read_text())
    plan = Plan.load(out)
    res = simulate(
        plan, out / "model.urdf", SimOptions(reference=reference, trunk_gain_scale=trunk)
    )
    m = res.metrics
    speeds = m["velocity"]
    worst = max(speeds, key=lambda j: speeds[j]["ratio"])
    planned = max(speeds, key=lambda j: speeds[j]["planned_max_abs"] / speeds[j]["limit"])
    metrics = summary["metrics"]
    return {
        "preset": preset,
        "reference": reference,
        "trunk_gain_scale": trunk,
        "transcription": plan.transcription,
        "N": plan.N,
        "h": plan.h,
        "plan_seconds": seconds,
        "phases": [
            {
                k: s.get(k)
                for k in (
                    "phase",
                    "status",
                    "iterations",
                    "nlp_variables",
                    "nlp_constraints",
                    "nlp_build_time",
                    "build_time",
                    "solve_time",
                )
            }
            for s in summary["phases"]
        ],
        "check": summary["check"]["passed"],
        "apex": m["apex"],
        "standing": m["standing"],
        "on_planned_surfaces": all(f["on_intended_surface"] for f in m["final_foothold"].values()),
        "speed_ratio_sim": {"joint": worst, "ratio": speeds[worst]["ratio"]},
        "speed_ratio_plan": {
            "joint": planned,
            "ratio": speeds[planned]["planned_max_abs"] / speeds[planned]["limit"],
        },
        "apex_rise": metrics.get("apex_rise"),
        "final_support": [metrics.get("final_support_min"), metrics.get("final_support_max")],
        "gait": metrics.get("gait"),
    }


def main(argv=None) -> dict:
    from cimp.bench.machine import machine_info

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="*", default=["hyq-jump", "hyq-jump-midpoint", "hyq-box10"])
    ap.add_argument("--work", type=Path, default=Path("sim_hyq_work"))
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    import mujoco

    rows = []
    for preset, (reference, trunk) in ((p, v) for p in args.presets for v in VARIANTS):
        r = row(preset, args.work, reference, trunk)
        rows.append(r)
        a = r["apex"]
        print(
            f"{preset} ({reference}, trunk feedback x{trunk:g}): apex plan {a['planned']:.3f} m, "
            f"simulation {a['simulated']:.3f} m "
            f"({100 * a['error']:+.1f} cm); {'standing' if r['standing'] else 'NOT standing'}, "
            f"on the planned surfaces: {r['on_planned_surfaces']}; peak joint speed "
            f"{r['speed_ratio_sim']['ratio']:.2f}x its limit ({r['speed_ratio_sim']['joint']}), "
            f"planned {r['speed_ratio_plan']['ratio']:.2f}x; final support "
            f"{r['final_support'][0]:.2f}-{r['final_support'][1]:.2f}; check "
            f"{'PASS' if r['check'] else 'FAIL'}",
            flush=True,
        )
    result = {"machine": machine_info(), "mujoco": mujoco.__version__, "rows": rows}
    if args.out:
        args.out.write_text(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()

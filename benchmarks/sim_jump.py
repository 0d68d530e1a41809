"""Coarse HyL jump plans executed in MuJoCo, and what closes the apex gap.

For each goal height, plans ``hyl-jump`` (N = 50, h = 25 ms) and ``hyl-jump-refined``
(the same, then the full MPCC re-solved on N = 250, h = 5 ms from the coarse plan), then
simulates every plan with the paper's controller (PD 300/10, 200/6 + feed-forward,
250 Hz) under several controller variants: the PD reference interpolation (``hermite``,
``hermite_mean``, ``trapezoid``), feed-forward only, PD only, softer gains.

    PYTHONPATH=. python benchmarks/sim_jump.py [--goals 0.80 0.85 0.90] [--work DIR]
        [--out benchmarks/results/sim_jump.json]

Plans already in ``--work`` (``<preset>-<goal>/plan.json``) are reused.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

VARIANTS = {  # SimOptions overrides (the default reference is trapezoid)
    "hermite": {"reference": "hermite"},
    "hermite_mean": {"reference": "hermite_mean"},
    "trapezoid": {"reference": "trapezoid"},
    "ff_only": {"reference": "hermite", "gain_scale": 0.0},
    "pd_only": {"reference": "hermite", "ff_scale": 0.0},
    "gains_x0.3": {"reference": "hermite", "gain_scale": 0.3},
}


def plan_dir(preset: str, goal: float, work: Path) -> Path:
    from cimp.core.config import load
    from cimp.run import plan

    out = work / f"{preset}-{goal:.2f}"
    if not (out / "plan.json").is_file():
        outcome = plan(load(preset, [f"task.params.goal_height={goal}"]), out, plot=False)
        if not outcome.ok:
            raise SystemExit(f"{preset} goal {goal}: {outcome.error}")
    return out


def row(metrics: dict) -> dict:
    e = metrics["events"]["foot"]
    v = metrics["velocity"]
    return {
        "apex_plan": metrics["apex"]["planned"],
        "apex_sim": metrics["apex"]["simulated"],
        "apex_error": metrics["apex"]["error"],
        "liftoff_error": e["liftoff_error"],
        "touchdown_error": e["touchdown_error"],
        "touchdown_sim": e["touchdown"][:1],
        "touchdown_plan": e["planned_touchdown"][:1],
        "rms": metrics["tracking_rms"],
        "v_peak": {j: v[j]["max_abs"] for j in v},
        "v_plan": {j: v[j]["planned_max_abs"] for j in v},
        "v_ratio": max(v[j]["ratio"] for j in v),
        "standing": metrics["standing"],
    }


def main(argv=None) -> int:
    from cimp.core.plan import Plan
    from cimp.sim.simulate import SimOptions, simulate

    ap = argparse.ArgumentParser()
    ap.add_argument("--goals", type=float, nargs="+", default=[0.80, 0.85, 0.90])
    ap.add_argument("--presets", nargs="+", default=["hyl-jump", "hyl-jump-refined"])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS))
    ap.add_argument("--work", type=Path, default=Path("/tmp/cimp-sim-jump"))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/sim_jump.json"))
    a = ap.parse_args(argv)
    results = []
    print(
        f"{'preset':<18}{'goal':>5} {'variant':<13}{'apex plan':>10}{'sim':>8}{'err':>8}"
        f"{'TD err':>8}"
        f"{'rms z':>7}{'rms hfe':>8}{'rms kfe':>8}{'|v|hfe':>7}{'|v|kfe':>7}  standing"
    )
    for preset in a.presets:
        for goal in a.goals:
            d = plan_dir(preset, goal, a.work)
            plan = Plan.load(d)
            for name in a.variants:
                m = simulate(plan, d / "model.urdf", SimOptions(**VARIANTS[name])).metrics
                r = {
                    "preset": preset,
                    "goal": goal,
                    "variant": name,
                    "h": plan.h,
                    "N": plan.N,
                    **row(m),
                }
                results.append(r)
                td = r["touchdown_error"]
                print(
                    f"{preset:<18}{goal:>5.2f} {name:<13}{r['apex_plan']:>10.4f}"
                    f"{r['apex_sim']:>8.4f}"
                    f"{r['apex_error']:>+8.4f}{(f'{td:+.3f}' if td is not None else '-'):>8}"
                    f"{r['rms']['slider']:>7.4f}{r['rms']['hfe']:>8.4f}{r['rms']['kfe']:>8.4f}"
                    f"{r['v_peak']['hfe']:>7.2f}{r['v_peak']['kfe']:>7.2f}  {r['standing']}",
                    flush=True,
                )
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(results, indent=1))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

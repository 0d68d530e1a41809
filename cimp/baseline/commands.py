"""``cimp baseline CONFIG``: the kinematic and time-optimal baselines of a config.

Prints the highest stance trunk height found by placo (on the ground with the foot
free, on the ground with the foot where it stands, and on every step top with the foot
just inside the step's front edge), cimp's own grid search for comparison, and the
toppra time of the fastest stand-up from the nominal posture to the highest posture
with the foot held. ``--json`` prints the same as JSON. Exit status 0, or 2 when the
config is refused.
"""

from __future__ import annotations

import json


def baseline_report(cfg, *, foot_x: float | None = None, toppra: bool = True) -> dict:
    """The baseline figures of a built config (a :class:`~cimp.core.pipeline.PlanSetup`;
    see the module docstring)."""
    from cimp.baseline.kinematics import kinematic_limit
    from cimp.tasks.jump import max_stance_trunk_height

    robot, terrain, task = cfg.robot, cfg.terrain, cfg.task
    geo = terrain.geometry()
    ground = float(geo.get("ground_height", 0.0))
    margin = float(getattr(terrain.config, "edge_margin", 0.0))
    q0 = robot.nominal_q
    stand_x = float(robot.frame_position(q0, robot.contact_frames[0])[0])
    out = {
        "robot": robot.name,
        "terrain": geo,
        "goal_height": task.parameters().get("goal_height"),
        "nominal_trunk_height": robot.trunk_height(q0),
        "grid_search": max_stance_trunk_height(robot, ground=ground),
        "ground": kinematic_limit(robot, surface_height=ground).to_dict(),
        "ground_foot_held": kinematic_limit(robot, surface_height=ground, foot_x=stand_x).to_dict(),
        "steps": [],
    }
    for i, box in enumerate(geo.get("boxes", [])):
        x = foot_x if foot_x is not None else float(box["min"][0]) + margin
        lim = kinematic_limit(robot, surface_height=float(box["max"][2]), foot_x=x)
        out["steps"].append(
            {"box": i, "top": float(box["max"][2]), "edge_x": float(box["min"][0]), **lim.to_dict()}
        )
    if toppra:
        from cimp.baseline.timing import time_optimal_stand_up

        out["stand_up"] = time_optimal_stand_up(robot).to_dict()
    return out


def _cmd_baseline(args) -> int:
    from cimp.core.config import load

    cfg = load(args.config, list(args.set or []))
    r = baseline_report(cfg, foot_x=args.foot_x, toppra=not args.no_toppra)
    if args.json:
        print(json.dumps(r, indent=1))
        return 0
    g, gh = r["ground"], r["ground_foot_held"]
    print(f"baseline of {args.config}: robot {r['robot']}, goal height {r['goal_height']}")
    print(f"  nominal trunk height {r['nominal_trunk_height']:.4f} m")
    print(
        f"  highest stance trunk height on the ground (placo): {g['trunk_height']:.6f} m "
        f"(foot x free, at x = {g['foot'][next(iter(g['foot']))][0]:.4f}; joints at limits: "
        f"{', '.join(g['at_limits']) or 'none'}); grid search {r['grid_search']:.6f} m"
    )
    print(
        f"  ... with the foot held where it stands (x = {gh['foot_x']:.4f}): "
        f"{gh['trunk_height']:.6f} m"
    )
    for s in r["steps"]:
        print(
            f"  highest stance trunk height on step top {s['box']} (z = {s['top']:.3f} m, edge x = "
            f"{s['edge_x']:.3f}, foot x = {s['foot_x']:.4f}): {s['trunk_height']:.6f} m "
            f"(joints at limits: {', '.join(s['at_limits']) or 'none'})"
        )
    if "stand_up" in r:
        su = r["stand_up"]
        print(
            f"  time-optimal stand-up (toppra; velocity and torque limits, "
            f"vertical foot force >= 0): "
            f"{su['duration']:.4f} s from {su['start_height']:.4f} m to {su['end_height']:.4f} m "
            f"(velocity-limit bound {su['velocity_bound']:.4f} s; peak |tau| "
            f"{', '.join(f'{x:.1f}' for x in su['peak_torque'])} N m, peak |v| "
            f"{', '.join(f'{x:.2f}' for x in su['peak_velocity'])} rad/s)"
        )
    goal = r["goal_height"]
    if goal is not None:
        where = (["the ground"] if goal <= g["trunk_height"] else []) + [
            f"step top {s['box']}" for s in r["steps"] if goal <= s["trunk_height"]
        ]
        print(
            f"  goal {goal} m: "
            + (
                f"reachable standing on {', '.join(where)}"
                if where
                else "beyond every standing posture (needs a flight phase)"
            )
        )
    return 0


def add_parsers(subparsers) -> None:
    """Register ``cimp baseline``."""
    p = subparsers.add_parser(
        "baseline", help="kinematic limit (placo) and time-optimal stand-up (toppra)"
    )
    p.add_argument("config", help="config file or preset name")
    p.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a config entry (repeatable)"
    )
    p.add_argument(
        "--foot-x",
        type=float,
        default=None,
        help="foot x on a step top (default: the step's front edge plus its edge margin)",
    )
    p.add_argument("--no-toppra", action="store_true", help="skip the stand-up time")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(fn=_cmd_baseline)

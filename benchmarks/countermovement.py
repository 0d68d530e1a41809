"""When does cimp's optimal HyL jump have a countermovement (a dip before the push-off)?

The paper's jump figure shows one (about 7 cm). This study plans the ``hyl-jump`` task
(goal 0.85 m unless varied) over the conditions that could call for one, and records the
``countermovement`` metric (how far the trunk drops below its start before the apex), the
apex and the cost of every plan:

* the start posture: standing postures from the nominal crouch (trunk 0.583 m) to nearly
  straight (0.732 m): a straighter start leaves less push-off stroke;
* the goal (0.85, 0.90 m), the goal weight (10, 100, 1000), no effort cost;
* weaker joints (100 N m)
  and slower joints (8 rad/s instead of 12);
* a finer grid (h = 12.5 ms);
* a goal that only counts from 0.3 s on (``goal_after``: a dip before it is free);
* from a straighter start, a warm start that crouches first and then jumps like the
  nominal-start plan (is the optimum without a dip only the nearest local one?).

Usage::

    PYTHONPATH=. python benchmarks/countermovement.py --out benchmarks/results/countermovement.json
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path

import numpy as np

SCALES = [1.0, 0.8, 0.6, 0.45]  # actuated joints = scale x nominal (1: the nominal crouch)


def standing(robot, scale: float) -> np.ndarray:
    """A standing posture: the nominal joints scaled, the slider putting the foot on z = 0."""
    q = robot.nominal_q.copy()
    q[1:] = scale * robot.nominal_q[1:]
    q[0] = 0.0
    q[0] = -robot.frame_position(q, robot.contact_frames[0])[2]
    return q


def crouch_first(plan, q0, knots: int):
    """A guess that moves from ``q0`` to ``plan``'s start over ``knots`` knots and then
    follows ``plan`` (delayed by as many knots)."""
    g = copy.deepcopy(plan)
    idx = np.concatenate([np.zeros(knots, int), np.arange(plan.N + 1 - knots)])
    g.q, g.v, g.tau = plan.q[idx].copy(), plan.v[idx].copy(), plan.tau[idx].copy()
    for j in range(knots):
        a = j / knots
        g.q[j] = (1 - a) * q0 + a * plan.q[0]
        g.v[j] = (plan.q[0] - q0) / (knots * plan.h) if j else 0.0
    for c in g.contacts.values():
        c.force, c.position = c.force[idx].copy(), c.position[idx].copy()
    return g


def main(argv=None) -> int:
    from cimp.bench.machine import machine_info
    from cimp.core.solver import WarmStart
    from cimp.core.warmstart import Guess
    from cimp.planner import Planner

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)

    variants = [
        ("default", [], SCALES),
        ("goal 0.90", ["task.params.goal_height=0.90"], [1.0, 0.6]),
        ("goal weight 10", ["task.params.goal_weight=10"], [1.0, 0.45]),
        ("goal weight 1000", ["task.params.goal_weight=1000"], [1.0, 0.45]),
        ("no effort cost", ["task.params.torque_weight=0"], [1.0, 0.45]),
        ("effort limits 100 N m", ["robot.params.effort_limits={hfe: 100, kfe: 100}"], [1.0, 0.45]),
        ("velocity limits 8 rad/s", ["robot.params.velocity_limits={hfe: 8, kfe: 8}"], [1.0, 0.45]),
        ("h 12.5 ms", ["task.params.h=0.0125", "task.params.N=100"], [1.0, 0.6]),
        ("goal from 0.3 s", ["task.params.goal_after=0.3"], [1.0, 0.6]),
    ]
    rows = []
    t_start = time.time()

    def record(name, scale, robot, plan, extra=None):
        m = plan.metrics
        row = {
            "variant": name,
            "start_scale": scale,
            "start_trunk_height": float(robot.trunk_height(standing(robot, scale))),
            "status": plan.solver[-1]["status"],
            "iterations": sum(int(s.get("iterations") or 0) for s in plan.solver),
            "apex_trunk_height": m["apex_trunk_height"],
            "countermovement": m["countermovement"],
            "cost": float(plan.solver[-1]["cost"]),
            **(extra or {}),
        }
        rows.append(row)
        print(
            f"{name:24s} start {row['start_trunk_height']:.3f} m  {row['status']:8s} "
            f"apex {row['apex_trunk_height']:.3f}  countermovement {row['countermovement']:.3f} "
            f"cost {row['cost']:.4f}",
            flush=True,
        )

    for name, overrides, scales in variants:
        p = Planner("hyl-jump", overrides=overrides)
        for s in scales:
            plan = p.plan(initial_state=(standing(p.robot, s), np.zeros(p.robot.nv)))
            record(name, s, p.robot, plan)

    # Warm starts that crouch first, from straighter starts (default task).
    p = Planner("hyl-jump")
    nominal = p.plan()
    phase, data = p.pipeline.phases[-1], p.data.phases[-1]
    for s in [0.6, 0.45]:
        q0 = standing(p.robot, s)
        task = p.task_for({}, (q0, np.zeros(p.robot.nv)))
        for knots in (4, 8):
            t = phase.task_for(task)
            prob, *_ = phase.problem(p.robot, t, p.terrain, data)
            x0 = prob.initial_guess(crouch_first(nominal, q0, knots))
            plan = phase.run(
                p.robot, t, p.terrain, [], data=data, guess=Guess(x0, WarmStart.PRIMAL)
            )
            plan.metrics.update(task.metrics(p.robot, plan))
            record(f"crouch-first guess ({knots} knots)", s, p.robot, plan, {"guess_knots": knots})

    result = {
        "machine": machine_info(),
        "wall_time": time.time() - t_start,
        "rows": rows,
        "with_countermovement": sum(r["countermovement"] > 0.01 for r in rows),
    }
    print(f"{result['with_countermovement']} of {len(rows)} plans dip more than 1 cm")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

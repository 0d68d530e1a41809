"""Baselines: placo's kinematic limit, toppra's stand-up time, and the ``lift`` warm start."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

pytest.importorskip("placo")
pytest.importorskip("toppra")

from conftest import run_preset

from cimp.baseline import kinematic_limit, time_optimal_stand_up
from cimp.baseline.lift import Lift
from cimp.core import registry
from cimp.tasks.jump import max_stance_trunk_height


def test_lift_is_registered_through_entry_points():
    assert registry.resolve("warmstarts", "lift") is Lift


def test_placo_limit_matches_grid_search(hyl):
    lim = kinematic_limit(hyl)
    assert lim.trunk_height == pytest.approx(max_stance_trunk_height(hyl), abs=1e-3)
    assert lim.trunk_height == pytest.approx(0.762, abs=1e-3)
    assert lim.at_limits == ["kfe"]  # the knee at its -20 deg limit
    assert abs(lim.foot["foot"][2]) < 1e-12
    assert hyl.trunk_height(lim.q) == pytest.approx(lim.trunk_height, abs=1e-12)


def test_step_top_limits(hyl):
    """On a step top with the foot just inside the edge (x = 0.13) the leg reaches as far
    as on the ground with the foot there, lifted by the step height."""
    ground = kinematic_limit(hyl, foot_x=0.13)
    for top in (0.10, 0.15):
        lim = kinematic_limit(hyl, surface_height=top, foot_x=0.13)
        np.testing.assert_allclose(lim.foot["foot"][[0, 2]], [0.13, top], atol=1e-5)
        assert lim.trunk_height == pytest.approx(ground.trunk_height + top, abs=1e-6)
        assert lim.trunk_height < max_stance_trunk_height(hyl) + top  # the offset foot costs reach
        assert "kfe" in lim.at_limits
    assert kinematic_limit(hyl, surface_height=0.10, foot_x=0.13).trunk_height == pytest.approx(
        0.8495, abs=1e-3
    )


def test_toppra_stand_up_time(hyl):
    su = time_optimal_stand_up(hyl, gridpoints=201, samples=41)
    lim = hyl.limits()
    assert su.duration > 0
    # no faster than the velocity limits allow: every joint travels its path length at most at v_max
    q_end = kinematic_limit(hyl, foot_x=float(hyl.frame_position(hyl.nominal_q, "foot")[0])).q
    travel = np.abs(q_end[1:] - hyl.nominal_q[1:])  # the path is monotone in both joints
    np.testing.assert_allclose(su.path_length, travel, atol=1e-3)
    assert su.velocity_bound == pytest.approx(np.max(travel / lim["v_max"][1:]), rel=1e-3)
    assert su.duration >= su.velocity_bound
    assert np.all(su.peak_velocity <= lim["v_max"][1:] * (1 + 1e-3))
    assert np.all(su.peak_torque <= lim["tau_max"] * (1 + 1e-3))
    assert su.end_height == pytest.approx(0.7585, abs=1e-3)
    assert 0.15 < su.duration < 0.3  # torque-limited: about twice the velocity bound


def _problem(overrides):
    from cimp.core.config import load

    setup = load("hyl-jump-lift", overrides)
    robot, terrain, task, pipe = setup.robot, setup.terrain, setup.task, setup.pipeline
    ph = pipe.phases[0]
    problem = ph.transcription.transcribe(
        robot, task, terrain, ph.dynamics, ph.contact, ph.relaxation
    )
    return robot, task, ph.warmstart, problem


def test_lift_plan_on_the_problem_grid():
    robot, task, lift, problem = _problem(["task.params.N=30"])
    plan = lift.plan(problem, [], robot, task)
    assert plan.N == problem.N == 30 and plan.h == problem.h
    np.testing.assert_allclose(plan.q[0], robot.nominal_q)
    stance = np.array(plan.metrics["lift"]["stance"])
    assert stance[0] and stance[-1] and not stance.all()  # a flight in the middle
    foot = plan.contacts["foot"]
    held = np.tile(foot.position[0, [0, 2]], (stance.sum(), 1))
    np.testing.assert_allclose(
        foot.position[stance][:, [0, 2]], held, atol=1e-6
    )  # held where it stood
    assert np.all(foot.position[~stance, 2] > 0)
    np.testing.assert_allclose(foot.force[stance, 2], robot.weight)
    assert np.all(foot.force[~stance] == 0)
    z = np.array([robot.trunk_height(q) for q in plan.q])
    np.testing.assert_allclose(z, plan.metrics["lift"]["trunk_heights"], atol=1e-9)
    assert z.max() == pytest.approx(task.config.goal_height, abs=0.02)
    np.testing.assert_allclose(plan.v[1:], np.diff(plan.q, axis=0) / plan.h)
    assert np.all(np.abs(plan.tau) <= robot.limits()["tau_max"])
    x0 = lift.guess(problem, [], robot, task).x0
    assert np.asarray(x0).size == problem.nlp.nx and np.all(np.isfinite(x0))
    # source: previous reads the trunk heights back from an earlier plan
    again = Lift(Lift.Config(source="previous")).plan(problem, [plan], robot, task)
    np.testing.assert_allclose(again.metrics["lift"]["trunk_heights"], z, atol=1e-9)


def test_jump_from_lift_passes_the_check():
    outcome = run_preset("hyl-jump-lift", ["task.params.N=30"])
    assert outcome.ok, outcome.error
    s = outcome.summary
    assert s["check"]["passed"] and s["flight"] and s["metrics"]["apex_trunk_height"] > 0.762


def test_cli_baseline_json(capsys):
    from cimp.baseline.commands import add_parsers

    p = argparse.ArgumentParser()
    add_parsers(p.add_subparsers(dest="command", required=True))
    args = p.parse_args(["baseline", "hyl-step15", "--json", "--no-toppra"])
    assert args.fn(args) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["ground"]["trunk_height"] == pytest.approx(r["grid_search"], abs=1e-3)
    assert r["steps"][0]["foot_x"] == pytest.approx(0.13) and r["steps"][0]["top"] == pytest.approx(
        0.15
    )
    assert r["steps"][0]["trunk_height"] == pytest.approx(0.8995, abs=1e-3)

"""``cimp.Planner``: build once, plan cold, replan warm; the initial state is NLP data."""

from __future__ import annotations

import numpy as np
import pytest

import cimp
from cimp.core.errors import ConfigError

SHORT = ["task.params.N=25"]


@pytest.fixture(scope="module")
def planner():
    return cimp.Planner("hyl-jump", overrides=SHORT)


def _standing_posture(robot, dq):
    """The nominal posture with the joints moved by ``dq`` and the trunk shifted so the foot
    stays on the ground."""
    q = robot.nominal_q.copy()
    q[1:] += dq
    q[0] -= robot.frame_position(q, "foot")[2] - robot.frame_position(robot.nominal_q, "foot")[2]
    return q


def test_the_planner_builds_every_nlp_once_in_its_constructor(planner):
    assert [len(d) for d in planner.data.phases] == [1]
    planner.plan(goal_height=0.84)
    planner.plan(goal_height=0.86)
    assert [len(d) for d in planner.data.phases] == [1]


def test_a_cold_plan_equals_the_pipelines_plan_at_the_default_initial_state(planner):
    from cimp.core.config import load

    s = load("hyl-jump", SHORT)
    ref = s.pipeline.run(s.robot, s.task, s.terrain).plan
    plan = planner.plan()
    np.testing.assert_array_equal(plan.q, ref.q)
    np.testing.assert_array_equal(plan.tau, ref.tau)
    assert plan.solver[0]["iterations"] == ref.solver[0]["iterations"]
    assert planner.check(plan).passed


def test_the_initial_state_is_data_and_holds_at_knot_zero(planner):
    q0 = _standing_posture(planner.robot, np.array([0.05, -0.1]))
    plan = planner.plan(initial_state=(q0, None))
    np.testing.assert_allclose(plan.q[0], q0, atol=1e-12)
    np.testing.assert_allclose(plan.v[0], 0.0, atol=1e-12)
    assert planner.check(plan).passed
    assert len(planner.data.phases[0]) == 1  # the same NLP
    default = planner.plan()
    np.testing.assert_allclose(default.q[0], planner.robot.nominal_q, atol=1e-12)


def test_a_replan_starts_primal_dual_from_the_closest_solution(planner):
    planner.forget()
    cold = planner.plan(goal_height=0.85)
    planner.plan(goal_height=0.80)
    warm = planner.replan(goal_height=0.84)
    s = warm.solver[0]
    assert s["status"] == "success" and s["warm_start"] == "recent"
    assert s["warm_distance"] == pytest.approx(0.01, abs=1e-12)  # from 0.85, not from 0.80
    assert s["iterations"] < cold.solver[0]["iterations"] / 3
    assert planner.check(warm).passed
    assert warm.task["params"]["goal_height"] == 0.84


def test_a_replan_without_any_known_solution_is_a_cold_plan(planner):
    planner.forget()
    plan = planner.replan(goal_height=0.85)
    assert "warm_start" not in plan.solver[0] and plan.solver[0]["status"] == "success"


def test_bad_task_parameters_and_initial_states_are_refused(planner):
    with pytest.raises(ConfigError, match="goal_height") as e:
        planner.plan(N=30)
    assert "rebuild" in str(e.value)
    with pytest.raises(ConfigError, match=r"initial_state\.q"):
        planner.plan(initial_state=([0.5, 0.6], None))
    with pytest.raises(ConfigError, match=r"initial_state\.v.*equilibrium"):
        planner.plan(initial_state=(planner.robot.nominal_q, [0.1, 0.0, 0.0]))
    for shapeless in (5, ("q", "v", "x"), (["a", "b", "c"], None)):  # was a TypeError
        with pytest.raises(ConfigError, match=r"initial_state.*\(q0, v0\)"):
            planner.plan(initial_state=shapeless)


def test_a_config_initial_state_equals_the_planners(planner):
    from cimp.core.config import load

    q0 = _standing_posture(planner.robot, np.array([-0.04, 0.08]))
    s = load("hyl-jump", SHORT + [f"task.params.initial_state={{q: {q0.tolist()}}}"])
    ref = s.pipeline.run(s.robot, s.task, s.terrain).plan
    plan = planner.plan(initial_state={"q": q0})
    np.testing.assert_allclose(plan.q, ref.q, atol=1e-12)

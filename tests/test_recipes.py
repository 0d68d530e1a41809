"""Recipes and warm starts: every recipe runs, warm starts keep what they claim, discovery works."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run_preset

from cimp.core.config import build, load
from cimp.core.solver import WarmStart

SHORT = ["task.params.N=30"]


@pytest.mark.parametrize("recipe", ["single", "hierarchical", "discovery"])
def test_every_recipe_plans_a_short_jump(recipe):
    outcome = run_preset("hyl-jump", SHORT + [f"recipe.kind={recipe}"])
    assert outcome.ok, outcome.error
    assert outcome.summary["check"]["passed"] and outcome.summary["flight"]
    phases = [p["phase"] for p in outcome.summary["phases"]]
    assert phases[-1] == "full" and (recipe == "single") == ("centroidal" not in phases)


def test_same_structure_refeed_converges_at_once():
    """A converged full plan fed back through same_structure needs (almost) no iterations."""
    cfg = load("hyl-jump", SHORT)
    robot, terrain, task, pipe = cfg.robot, cfg.terrain, cfg.task, cfg.pipeline
    phase = pipe.phases[0]
    data = phase.create_data()
    plan = phase.run(robot, task, terrain, [], data=data)
    ws = build("warmstarts", {"kind": "same_structure"}, "warmstart")
    problem, _, _, built = phase.problem(robot, task, terrain, data)
    assert not built  # the phase reuses its NLP
    guess = ws.guess(problem, [plan], robot, task)
    assert guess.level is WarmStart.PRIMAL_DUAL
    p = problem.params(task, eps=1e-4)
    cold = plan.solver[0]["iterations"]
    res = phase.solver.solve(
        problem.nlp, x0=guess.x0, p=p, lam_x0=guess.lam_x0, lam_g0=guess.lam_g0, warm=guess.level
    )
    # restarted at mu = 1e-6 it only has to drive the barrier down (a cold solve: 100+)
    assert res.status.ok and res.iterations <= 15 < cold
    np.testing.assert_allclose(res.f, plan.metrics["cost"], rtol=1e-6)
    from cimp.solvers.ipopt import Ipopt

    tight = Ipopt(warm_dual_mu_init=1e-9, warm_bound_push=1e-9)  # restart at the final barrier
    res = tight.solve(
        problem.nlp, x0=guess.x0, p=p, lam_x0=guess.lam_x0, lam_g0=guess.lam_g0, warm=guess.level
    )
    assert res.status.ok and res.iterations <= 3


def test_same_structure_refuses_a_different_nlp():
    from cimp.core.errors import ConfigError

    cfg = load("hyl-jump", ["task.params.N=30", "recipe.kind=hierarchical"])
    robot, terrain, task, pipe = cfg.robot, cfg.terrain, cfg.task, cfg.pipeline
    centroidal = pipe.phases[0].run(robot, task, terrain, [])
    problem, _, _, _ = pipe.phases[1].problem(robot, task, terrain, pipe.phases[1].create_data())
    with pytest.raises(ConfigError, match="same NLP"):
        build("warmstarts", {"kind": "same_structure"}, "w").guess(
            problem, [centroidal], robot, task
        )


def test_centroidal_to_full_keeps_motion_and_forces_and_balances_torques():
    """The map keeps q, v and forces of the centroidal plan and chooses tau by inverse
    dynamics: pinocchio's RNEA then leaves residuals only in the unactuated row."""
    import pinocchio as pin

    from cimp.dynamics.numeric import inverse_dynamics_torques

    cfg = load("hyl-jump", ["task.params.N=30", "recipe.kind=hierarchical"])
    robot, terrain, task, pipe = cfg.robot, cfg.terrain, cfg.task, cfg.pipeline
    centroidal = pipe.phases[0].run(robot, task, terrain, [])
    problem, _, _, _ = pipe.phases[1].problem(robot, task, terrain, pipe.phases[1].create_data())
    guess = build("warmstarts", {"kind": "centroidal_to_full"}, "w").guess(
        problem, [centroidal], robot, task
    )
    vals = problem.nlp.unpack(guess.x0)
    np.testing.assert_allclose(vals["q"], centroidal.q, atol=1e-12)
    np.testing.assert_allclose(vals["v"], centroidal.v, atol=1e-12)
    tau = inverse_dynamics_torques(robot, centroidal)
    np.testing.assert_allclose(vals["tau"], np.clip(tau, -150, 150), atol=1e-9)
    data = robot.model.createData()
    k = 10
    a = (centroidal.v[k] - centroidal.v[k - 1]) / centroidal.h
    pin.framesForwardKinematics(robot.model, data, centroidal.q[k])
    fid = robot.model.getFrameId("foot")
    fext = [pin.Force.Zero() for _ in range(robot.model.njoints)]
    p, f = np.array(data.oMf[fid].translation), centroidal.contacts["foot"].force[k]
    j = robot.model.frames[fid].parentJoint
    fext[j] = data.oMi[j].actInv(pin.Force(f, np.cross(p, f)))
    gen = pin.rnea(robot.model, data, centroidal.q[k], centroidal.v[k], a, fext)
    np.testing.assert_allclose(gen[1:], tau[k], atol=1e-9)


@pytest.mark.parametrize("height, goal", [(0.10, 0.80), (0.15, 0.85)])
def test_discovery_finds_the_step_top_single_does_not(height, goal, tmp_path):
    """From the standing guess, with no schedule or foothold hint, the discovery recipe ends
    standing on the step top; the single full solve stays on the ground."""
    over = [f"terrain.params.height={height}", f"task.params.goal_height={goal}"]
    found = run_preset("hyl-step10", over, out=tmp_path)
    assert found.ok and found.summary["check"]["passed"]
    ff = found.summary["final_foothold"]
    assert (
        ff["surface"] == "box0.top"
        and ff["foothold"][0] > 0.125
        and abs(ff["foothold"][2] - height) < 1e-3
    )
    single = run_preset("hyl-step10", over + ["recipe={kind: single}"])
    assert single.summary["final_foothold"]["surface"] == "ground"
    assert found.summary["cost"] < single.summary["cost"]


def test_discovery_anchors_the_relaxed_terrain_at_the_initial_foot():

    cfg = load("hyl-step10")
    robot, pipe = cfg.robot, cfg.pipeline
    foot_x = cfg.context.initial_contacts["foot"][0]
    explore = pipe.phases[0].terrain
    assert explore.relaxed and explore.config.anchor_x == pytest.approx(foot_x, abs=1e-12)
    assert abs(explore.distance(robot.frame_position(robot.nominal_q, "foot"))) < 1e-12


def test_discovery_widens_the_ramp_with_the_distance_to_a_far_edge():
    """The paper's steps keep the 0.1 m ramp; a step further away gets a ramp `widen`
    times the anchor-to-centre distance, and `widen: 0` turns that off."""
    near = load("hyl-step10")
    foot_x = near.context.initial_contacts["foot"][0]
    assert near.pipeline.phases[0].terrain.config.smoothing == pytest.approx(0.1)
    far = load("hyl-step10", ["terrain.params.edge_x=0.2"])
    ramp = far.pipeline.phases[0].terrain.config
    assert ramp.smoothing == pytest.approx(2.5 * (0.2 - 0.02 - foot_x)) and ramp.smoothing > 0.2
    assert ramp.anchor_x == pytest.approx(foot_x)
    off = load("hyl-step10", ["terrain.params.edge_x=0.2", "recipe.params.stages=[{widen: 0}]"])
    assert off.pipeline.phases[0].terrain.config.smoothing == pytest.approx(0.1)


def _explore_push(frame: str) -> tuple[float, float]:
    """The exploring (centroidal) plan of hyl-step10 at goal 0.785 with the ramp's force
    frame ``frame``: its largest vertical contact force (body weights) and its cost."""
    from cimp.planner import Planner

    stage = f"recipe.params.stages=[{{force_frame: {frame}}}]"
    pl = Planner("hyl-step10", overrides=[stage])
    phase = pl.pipeline.phases[0]
    task = pl.task_for({"goal_height": 0.785})
    plan = phase.run(pl.robot, task, pl.terrain, [], data=pl.data.phases[0])
    fz = max(float(np.max(np.asarray(c.force)[:, 2])) for c in plan.contacts.values())
    return fz / pl.robot.weight, plan.metrics["cost"]


def test_a_vertical_force_frame_holds_the_exploring_push_off_to_the_grounds_bound():
    """On the ramp's own frame the exploring push-off leans with the slope at the standing
    foot and exceeds the normal-force bound (4 body weights) the exact ground has: the
    friction share adds to it (measured 5.12). ``force_frame: vertical`` judges the bound
    and the cone in the frame of the ground and the box top."""
    bound = build("contacts", {"kind": "complementarity"}, "c").config.max_normal_force
    leaning, _ = _explore_push("surface")
    upright, _ = _explore_push("vertical")
    assert leaning > bound + 0.5
    assert upright <= bound + 1e-6
    cfg = load("hyl-step10", ["recipe.params.stages=[{force_frame: vertical}]"])
    relaxed = cfg.pipeline.phases[0].terrain
    assert relaxed.config.force_frame == "vertical"
    n = relaxed.surfaces(cfg.robot.meta.contact_axes)[0].normal(np.array([0.1, 0.0, 0.0]))
    assert np.allclose(np.array(n, float).ravel(), [0.0, 0.0, 1.0])
    assert load("hyl-step10").pipeline.phases[0].terrain.config.force_frame == "surface"


def test_discovery_continuation_adds_a_relaxed_and_an_exact_full_pass():
    """``continuation``: after the full phase, the full plan re-solved on its own ramp
    (the terrain's relaxed variant, not anchored) and then on the exact terrain, both
    from the plan before them and with the continuation's task parameters; a refined
    phase comes after them. A terrain without a relaxed variant is refused by name."""
    from cimp.core.errors import ConfigError

    cont = "recipe.params.continuation={smoothing: 0.06, task_params: {goal_weight: 50.0}}"
    s = load("hyl-step10", [cont, "recipe.params.refine_h=0.005"])
    names = [ph.name for ph in s.pipeline.phases]
    assert names == ["centroidal", "full", "full_relaxed", "full_exact", "refined"]
    relaxed, exact = s.pipeline.phases[2], s.pipeline.phases[3]
    assert relaxed.terrain.relaxed and relaxed.terrain.config.smoothing == pytest.approx(0.06)
    assert (
        relaxed.terrain.config.profile == "smoothstep" and relaxed.terrain.config.anchor_x is None
    )
    assert exact.terrain is None and type(relaxed.dynamics).__name__ == "FullDynamics"
    for ph in (relaxed, exact):
        assert ph.grid == {"goal_weight": 50.0} and type(ph.warmstart).__name__ == "Resample"
        assert ph.task_for(s.task).config.goal_weight == 50.0
    with pytest.raises(ConfigError, match="relaxed variant"):
        load("hyl-jump", ["recipe.kind=discovery", cont])
    with pytest.raises(ConfigError, match="smoothing"):
        load("hyl-step10", ["recipe.params.continuation={smoothing: -1}"])

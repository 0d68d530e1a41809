"""HyQ, the whole quadruped: the robot plugin, its casadi model against pinocchio, 3D
contact (friction pyramid and second-order cone), discovery with feet at different x,
and a small free-flyer plan that passes the independent check."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from cimp.robots.hyq import hyq_available

pytestmark = pytest.mark.skipif(
    not hyq_available(),
    reason="example-robot-data is not installed (pip install 'cimp[robots]')",
)

ATOL = 1e-10


@pytest.fixture(scope="module")
def hyq():
    from cimp.robots.hyq import HyQ

    return HyQ()


@pytest.fixture(scope="module")
def sym(hyq):
    from cimp.dynamics.symbolic import symbolic_robot

    return symbolic_robot(hyq)


def _random_state(robot, rng):
    """A random configuration within the joint limits (unit base quaternion), v, a, forces."""
    lim = robot.limits()
    q = robot.nominal_q.copy()
    q[:3] += 0.2 * rng.standard_normal(3)
    quat = rng.standard_normal(4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo, hi = lim["q_lower"][7:], lim["q_upper"][7:]
    q[7:] = lo + (hi - lo) * rng.uniform(size=robot.nq - 7)
    v, a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
    f = 200.0 * rng.standard_normal((3, len(robot.contact_frames)))
    return q, v, a, f


# -- the robot -----------------------------------------------------------------------------
def test_hyq_passes_the_robot_conformance_suite(hyq):
    from cimp.testing import check_robot

    errors = check_robot(hyq, n_samples=20, seed=1, atol=ATOL)
    assert max(errors.values()) < ATOL


def test_hyq_stands_on_the_srdf_pose_with_every_foot_on_the_ground(hyq):
    from cimp.robots.hyq import hyq_description, srdf_pose

    pose = srdf_pose(hyq_description()[1])
    q = hyq.nominal_q
    assert hyq.nq == 19 and hyq.nv == 18 and hyq.nu == 12 and hyq.root_joint == "free_flyer"
    np.testing.assert_allclose(q[3:7], [0, 0, 0, 1], atol=0)
    for name, value in pose.items():
        assert q[hyq.model.joints[hyq.model.getJointId(name)].idx_q] == value
    heights = [hyq.frame_position(q, f)[2] for f in hyq.contact_frames]
    np.testing.assert_allclose(heights, 0.0, atol=1e-12)
    # the URDF's joint limits reach the model
    assert hyq.limits()["tau_max"].tolist() == [150.0] * 12
    assert hyq.plan_joint_names == hyq.joint_names[1:]


def test_missing_data_gives_one_line_naming_the_extra(monkeypatch):
    from importlib import metadata

    import cimp.robots.hyq as mod
    from cimp.core.errors import ModelError

    def absent(name):
        raise metadata.PackageNotFoundError(name)

    mod.hyq_description.cache_clear()
    monkeypatch.setattr(mod.metadata, "distribution", absent)
    try:
        with pytest.raises(ModelError, match=r"pip install 'cimp\[robots\]'") as err:
            mod.hyq_description()
        assert "\n" not in str(err.value)
        assert not mod.hyq_available()
    finally:
        mod.hyq_description.cache_clear()


# -- casadi model vs pinocchio ---------------------------------------------------------------
def test_rnea_with_foot_forces_matches_pinocchio(hyq, sym, rng):
    from cimp.dynamics.numeric import external_forces

    model, data = hyq.model, hyq.model.createData()
    for _ in range(20):
        q, v, a, f = _random_state(hyq, rng)
        pin.framesForwardKinematics(model, data, q)
        fext = external_forces(
            model, data, {name: f[:, i] for i, name in enumerate(hyq.contact_frames)}
        )
        expected = pin.rnea(model, data, q, v, a, fext)
        np.testing.assert_allclose(
            np.array(sym.rnea(q, v, a, f)).reshape(-1), expected, atol=ATOL, rtol=0
        )


def test_feet_jacobians_and_centroidal_map_match_pinocchio(hyq, sym, rng):
    model, data = hyq.model, hyq.model.createData()
    q_sx = ca.SX.sym("q", hyq.nq)
    jac = ca.Function(
        "feet_jacobians", [q_sx], [sym.model.frame_jacobian(q_sx, f) for f in hyq.contact_frames]
    )
    for _ in range(20):
        q = _random_state(hyq, rng)[0]
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        feet = np.array(sym.contact_points(q))
        for i, frame in enumerate(hyq.contact_frames):
            fid = model.getFrameId(frame)
            np.testing.assert_allclose(feet[:, i], data.oMf[fid].translation, atol=ATOL, rtol=0)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            ours = np.array(jac(q)[i])
            np.testing.assert_allclose(ours[:3], J[:3], atol=ATOL, rtol=0)
        A = pin.computeCentroidalMap(model, data, q)
        np.testing.assert_allclose(np.array(sym.centroidal_map(q)), A, atol=ATOL, rtol=0)
        np.testing.assert_allclose(
            np.array(sym.com(q)).reshape(-1), pin.centerOfMass(model, data, q), atol=ATOL
        )


def test_manifold_integrate_keeps_a_unit_quaternion(hyq, sym, rng):
    q = _random_state(hyq, rng)[0]
    for _ in range(50):
        dv = 0.05 * rng.standard_normal(hyq.nv)
        nxt = np.array(sym.integrate_fn(q, dv)).reshape(-1)
        np.testing.assert_allclose(nxt, pin.integrate(hyq.model, q, dv), atol=ATOL)
        q = nxt
    assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-12


# -- 3D contact ------------------------------------------------------------------------------
def _friction_rows(kind):
    """The friction rows of one contact at one knot as a function of (lambda_n, t0, t1)."""
    from cimp.contacts.complementarity import ComplementarityContact
    from cimp.core.nlp import NLPBuilder

    contact = ComplementarityContact(friction_cone=kind)
    b = NLPBuilder()
    lam = b.variable("force", 3)
    contact._friction(b, "foot@ground", lam[0], [lam[1], lam[2]], 0.8, 0)
    nlp = b.build()
    return ca.Function("rows", [nlp.x], [nlp.g]), nlp.lbg, nlp.ubg


@pytest.mark.parametrize("kind", ["pyramid", "cone"])
def test_3d_friction_allows_only_forces_inside_the_coulomb_cone(kind, rng):
    rows, lbg, ubg = _friction_rows(kind)
    mu, inside_cone, admitted = 0.8, 0, 0
    for _ in range(2000):
        lam = np.array([rng.uniform(0, 1), *rng.uniform(-1, 1, 2)])
        g = np.array(rows(lam)).reshape(-1)
        ok = bool(np.all(g >= lbg - 1e-12) and np.all(g <= ubg + 1e-12))
        in_cone = np.linalg.norm(lam[1:]) <= mu * lam[0]
        inside_cone += in_cone
        admitted += ok
        if ok:  # every admitted force is in the cone
            assert np.linalg.norm(lam[1:]) <= mu * lam[0] + 1e-12
        if kind == "cone":  # the cone is exact: every force in the cone is admitted
            assert ok == in_cone
        elif np.abs(lam[1:]).max() <= mu / np.sqrt(2) * lam[0]:
            assert ok  # the pyramid is the inscribed square
    assert admitted > 0 and (kind == "pyramid") == (admitted < inside_cone)


def test_two_tangents_span_the_ground_plane():
    from cimp.contacts.complementarity import _tangents

    t = [np.array(x).reshape(-1) for x in _tangents(ca.DM([0, 0, 1]), ["x", "y", "z"])]
    np.testing.assert_allclose(np.array(t), [[1, 0, 0], [0, 1, 0]], atol=1e-15)
    slope = ca.DM([-0.3, 0, 1]) / np.sqrt(1.09)
    t = [np.array(x).reshape(-1) for x in _tangents(slope, ["x", "y", "z"])]
    n = np.array(slope).reshape(-1)
    assert abs(t[0] @ n) < 1e-15 and abs(t[1] @ n) < 1e-15 and abs(t[0] @ t[1]) < 1e-15


def test_discovery_puts_every_initial_foot_on_the_relaxed_surface(hyq):
    """Feet at different x: the logistic relaxed surface is anchored at the front-most foot
    and clamped to the ground behind it, so all four fixed first knots touch it."""
    from cimp.contacts.terrains import SmoothStepTerrain, StepTerrain
    from cimp.core.recipe import RecipeContext
    from cimp.recipes.builtin import Discovery
    from cimp.tasks.trunk import TrunkTask

    task = TrunkTask(forward=1.0, N=10)
    ctx = RecipeContext.of(hyq, task)
    xs = sorted(p[0] for p in ctx.initial_contacts.values())
    assert xs[-1] - xs[0] > 0.7
    terrain = StepTerrain(height=0.10, edge_x=xs[-1] + 0.15)
    explore = Discovery().phases(terrain, ctx)[0].terrain
    assert explore.params["clamp"] and explore.params["anchor_x"] == pytest.approx(xs[-1])
    relaxed = SmoothStepTerrain(**explore.params)
    (surface,) = relaxed.surfaces(["x", "y", "z"])
    for p in ctx.initial_contacts.values():
        assert abs(float(surface.gap(ca.DM(p)))) < 1e-12
    # in front of the feet the relaxed surface rises towards the box
    ahead = np.array([xs[-1] + 0.05, 0.0, 0.0])
    assert float(surface.gap(ca.DM(ahead))) < 0
    # a robot with one foot keeps the unclamped logistic (HyL's behaviour)
    single = RecipeContext({"foot": (0.0, 0.0, 0.0)}, 1.0)
    assert not Discovery().phases(terrain, single)[0].terrain.params["clamp"]


def test_the_trunk_task_notes_a_goal_it_ends_far_from():
    from cimp.tasks.trunk import TrunkTask

    task = TrunkTask(forward=0.6, N=10)
    # a jump that lands 0.2 m from its goal but met it at the apex: nothing to note
    near = {"goal_closest": 0.02, "goal_distance": 0.2, "final_forward": 0.58, "final_rise": 0}
    assert task.notes(None, None, near) == []
    far = {"goal_closest": 0.31, "goal_distance": 0.31, "final_forward": 0.29, "final_rise": 0.01}
    (note,) = task.notes(None, None, far)
    assert note.startswith(
        "the trunk comes no closer than 0.310 m to its goal (0.600 m forward and 0.000 m up; "
        "it ends 0.290 m forward and 0.010 m up)"
    )


# -- a small free-flyer plan and the independent check ----------------------------------------
SMALL = ["task.params.N=8", "task.params.h=0.05", "task.params.rise=0.04"]


@pytest.fixture(scope="module")
def small_plan(tmp_path_factory):
    from cimp.core.config import load
    from cimp.run import plan

    out = tmp_path_factory.mktemp("hyq")
    return plan(load("hyq-jump", SMALL), out, log=None, plot=True), out


def test_a_small_hyq_plan_passes_the_independent_check(small_plan):
    result, out = small_plan
    assert result.ok, result.error
    assert result.summary["check"]["passed"]
    assert (out / "plot.png").is_file()
    plan = result.plan
    assert plan.q.shape == (9, 19) and plan.v.shape == (9, 18) and plan.tau.shape == (9, 12)
    np.testing.assert_allclose(np.linalg.norm(plan.q[:, 3:7], axis=1), 1.0, atol=1e-8)
    assert result.summary["metrics"]["apex_rise"] > 0.02
    assert "gait" in result.summary["metrics"]


def test_free_flyer_plan_file_round_trips_and_is_rechecked(small_plan):
    from cimp.analysis.check import check_plan
    from cimp.core.plan import Plan

    _, out = small_plan
    plan = Plan.load(out)
    assert plan.root_joint == "free_flyer" and len(plan.joint_names) == 12
    assert check_plan(plan, out / "model.urdf").passed
    # a non-unit quaternion or a base off the integrated path fails the kinematics row
    bad = Plan.load(out)
    bad.q[5, 3:7] *= 1.01
    report = check_plan(bad, out / "model.urdf")
    assert "kinematics" in report.failed()
    assert report["kinematics"].knot == 5


def test_a_free_flyer_plan_runs_in_mujoco_and_stands(small_plan):
    pytest.importorskip("mujoco", reason="the simulator needs the 'sim' extra")
    from cimp.core.plan import Plan
    from cimp.sim.simulate import SimOptions, _from_mujoco_q, _to_mujoco_q, simulate

    _, out = small_plan
    plan = Plan.load(out)
    np.testing.assert_array_equal(_from_mujoco_q(_to_mujoco_q(plan.q[3])), plan.q[3])
    res = simulate(plan, out / "model.urdf", SimOptions(settle=0.3))
    assert res.q.shape[1] == 19 and res.v.shape[1] == 18
    m = res.metrics
    assert m["standing"], m["final_foothold"]
    assert all(f["on_intended_surface"] for f in m["final_foothold"].values())
    np.testing.assert_allclose(np.linalg.norm(res.q[:, 3:7], axis=1), 1.0, atol=1e-9)


def test_trunk_feedback_holds_the_free_flying_trunk_against_a_lateral_push(small_plan):
    """Joint PD alone lets an unmodelled sideways push carry the trunk away from the plan;
    the trunk feedback (HyQ's metadata gains) keeps it several times closer."""
    pytest.importorskip("mujoco", reason="the simulator needs the 'sim' extra")
    from cimp.core.plan import Plan
    from cimp.sim.simulate import SimOptions, World, simulate

    _, out = small_plan
    plan = Plan.load(out)
    push = World(pushes=[(0.0, 0.3, (0.0, 80.0, 0.0))])
    drift = {}
    for scale in (0.0, 1.0):
        res = simulate(
            plan, out / "model.urdf", SimOptions(settle=0.3, trunk_gain_scale=scale), push
        )
        drift[scale] = float(np.max(np.abs(res.q[:, 1] - plan.q[0, 1])))
        assert res.metrics["options"]["trunk_gain_scale"] == scale
    assert drift[0.0] > 0.02, drift
    assert drift[1.0] < 0.3 * drift[0.0], drift


def test_trunk_gains_come_from_the_robot_and_are_checked(small_plan):
    from dataclasses import replace

    from cimp.core.plan import Plan
    from cimp.sim.simulate import SimOptions, resolve_trunk_gains

    _, out = small_plan
    plan = Plan.load(out)
    np.testing.assert_allclose(resolve_trunk_gains(plan, SimOptions()), [100, 20, 100, 20])
    half = resolve_trunk_gains(plan, SimOptions(trunk_gain_scale=0.5))
    np.testing.assert_allclose(half, [50, 10, 50, 10])
    assert resolve_trunk_gains(plan, SimOptions(trunk_gain_scale=0.0)) is None
    # a robot on its own base joints (HyL's rail) has no trunk feedback
    assert resolve_trunk_gains(replace(plan, root_joint=None), SimOptions()) is None
    for bad in ((1.0, 2.0), (1.0, -1.0, 1.0, 1.0), (float("nan"),) * 4):
        with pytest.raises(ValueError, match="four non-negative"):
            resolve_trunk_gains(plan, SimOptions(trunk_gains=bad))
    with pytest.raises(ValueError, match="trunk_gain_scale"):
        resolve_trunk_gains(plan, SimOptions(trunk_gain_scale=-1.0))


def test_the_floating_base_animation_draws_the_tree_and_every_frame(small_plan, tmp_path):
    pytest.importorskip("mujoco", reason="the simulator needs the 'sim' extra")
    import pinocchio as pin
    from PIL import Image

    from cimp.core.plan import Plan
    from cimp.sim.report import knot_configurations, tree_segments, write_all
    from cimp.sim.simulate import SimOptions, simulate

    _, out = small_plan
    plan = Plan.load(out)
    model = pin.buildModelFromUrdf(str(out / "model.urdf"), pin.JointModelFreeFlyer())
    feet = list(plan.contacts)
    segs = tree_segments(model, feet)
    # 8 leg links below the hips, 4 feet, and the trunk's outline through its 4 hips
    assert len(segs) == 8 + 4 + 4 and len(set(map(frozenset, segs))) == 16
    hips = {model.names[j][:2]: j - 1 for j in range(2, model.njoints) if model.parents[j] == 1}
    ring = {frozenset((a, b)) for a, b in segs[12:]}
    assert set().union(*ring) == set(hips.values())
    # the outline goes round the trunk, never across it (no lf-rh or rf-lh diagonal)
    assert frozenset((hips["lf"], hips["rh"])) not in ring
    assert frozenset((hips["rf"], hips["lh"])) not in ring
    # between knots the configurations stay on the manifold, at knots they are the knots
    qs = knot_configurations(model, plan, [plan.t[2], 0.5 * (plan.t[2] + plan.t[3])])
    np.testing.assert_allclose(qs[0], plan.q[2], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(qs[1][3:7]), 1.0, atol=1e-12)

    res = simulate(plan, out / "model.urdf", SimOptions(settle=0.2))
    files = write_all(plan, out / "model.urdf", res, tmp_path)
    gif = Image.open(files["gif"])
    assert gif.n_frames == len(np.arange(res.t[0], res.t[-1] + 1e-9, 1 / 25))

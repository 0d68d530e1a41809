"""Tests of the independent plan check (cimp.analysis.check), the contact sequence and
the plan figure.

Synthetic HyL plans are built here with pinocchio: joint torques and contact forces come
from ``rnea(q, v, a) - J^T f`` (the contact Jacobian path), while the check applies the
forces as per-joint external forces, so agreement also tests the force conversion.
"""

from __future__ import annotations

import copy
import json
import os
import pathlib

import numpy as np
import pinocchio as pin
import pytest

from cimp.analysis.check import Tolerances, check_plan
from cimp.analysis.plotting import plot_plan
from cimp.analysis.sequence import contact_sequence
from cimp.core.geometry import terrain_distance, terrain_height
from cimp.core.plan import ContactTrack, Plan

HYL_URDF = pathlib.Path(__file__).parents[1] / "cimp/robots/hyl/hyl.urdf"
H = 0.025
MU = 0.8
FLAT = {"ground_height": 0.0, "boxes": []}
STEP = {"ground_height": 0.0, "boxes": [{"min": [0.1, -1.0, 0.0], "max": [0.5, 1.0, 0.1]}]}


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return pin.buildModelFromUrdf(str(HYL_URDF))


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


def weight(model) -> float:
    return sum(i.mass for i in model.inertias) * np.linalg.norm(model.gravity.linear)


def foot(model, q) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return np.array(data.oMf[model.getFrameId("foot")].translation)


def standing_q(model, hfe=0.6, kfe=-1.5, ground=0.0) -> np.ndarray:
    """Posture with the foot exactly at height ``ground``."""
    q = np.array([0.0, hfe, kfe])
    q[0] = ground - foot(model, q)[2]
    return q


def ik(model, q, target) -> np.ndarray:
    """Joint angles (slider kept) that put the foot at ``target`` in the x-z plane."""
    q, data, fid = q.copy(), model.createData(), model.getFrameId("foot")
    for _ in range(50):
        err = (foot(model, q) - target)[[0, 2]]
        if np.linalg.norm(err) < 1e-14:
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]][:, 1:]
        q[1:] -= np.linalg.solve(J, err)
    return q


def make_plan(model, Q, *, stance, fx=None, terrain=FLAT, V=None, eps=0.0, balanced=True) -> Plan:
    """Backward-Euler plan along ``Q`` (N+1, 3); in stance the vertical force balances the
    unactuated slider row (plus an optional horizontal ``fx``), in flight it is zero."""
    n = len(Q)
    if V is None:
        V = np.zeros((n, model.nv))
        V[1:] = [pin.difference(model, Q[k - 1], Q[k]) / H for k in range(1, n)]
    data, fid = model.createData(), model.getFrameId("foot")
    fx = np.zeros(n) if fx is None else np.broadcast_to(fx, n)
    tau, force, pos = np.zeros((n, 2)), np.zeros((n, 3)), np.zeros((n, 3))
    for k in range(n):
        a = np.zeros(model.nv) if k == 0 else (V[k] - V[k - 1]) / H
        b = pin.rnea(model, data, Q[k], V[k], a)
        J = pin.computeFrameJacobian(model, data, Q[k], fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        if stance[k]:
            force[k] = [fx[k], 0.0, (b[0] - J[0, 0] * fx[k]) / J[2, 0]]
        gen = b - J.T @ force[k]
        assert not balanced or abs(gen[0]) < 1e-9, (
            "the slider row must balance (the synthetic plan is not consistent)"
        )
        tau[k] = gen[1:]
        pos[k] = foot(model, Q[k])
    return Plan(
        robot="hyl",
        joint_names=["slider", "hfe", "kfe"],
        actuated_joints=["hfe", "kfe"],
        h=H,
        t=H * np.arange(n),
        q=np.array(Q, float),
        v=V,
        tau=tau,
        contacts={"foot": ContactTrack(force, pos)},
        terrain=terrain,
        eps=eps,
        friction=MU,
    )


def standing_plan(model, n=11, **kw) -> Plan:
    return make_plan(model, np.tile(standing_q(model), (n, 1)), stance=[True] * n, **kw)


def jump_plan(model, *, n=10, rise=0.03) -> Plan:
    """Stand (knot 0), push off with the foot fixed on the ground (knot 1), then fly
    ballistically with the joints locked (knots 2..n-1), built with exact backward Euler."""
    q0 = standing_q(model)
    q1 = q0.copy()
    q1[0] += rise
    q1 = ik(model, q1, foot(model, q0))
    Q, V = [q0, q1], [np.zeros(3), (q1 - q0) / H]
    data = model.createData()
    for _ in range(2, n):

        def slider_row(vs):
            v = np.array([vs, 0.0, 0.0])
            return pin.rnea(model, data, Q[-1] + H * v, v, (v - V[-1]) / H)[0]

        r0, r1 = slider_row(0.0), slider_row(1.0)  # affine in the slider velocity
        v = np.array([-r0 / (r1 - r0), 0.0, 0.0])
        V.append(v)
        Q.append(Q[-1] + H * v)
    return make_plan(model, np.array(Q), stance=[True, True] + [False] * (n - 2), V=np.array(V))


def test_standing_still_passes_with_static_torques(model):
    plan = standing_plan(model)
    np.testing.assert_allclose(foot(model, plan.q[0])[2], 0.0, atol=1e-15)
    np.testing.assert_allclose(plan.q[0, 0], 0.5827, atol=1e-4)
    np.testing.assert_allclose(plan.tau[0], [9.330, 27.600], atol=2e-3)
    np.testing.assert_allclose(plan.contacts["foot"].force[:, 2], weight(model), rtol=1e-12)
    np.testing.assert_allclose(weight(model), 106.555, atol=1e-3)
    report = check_plan(plan, HYL_URDF)
    assert report.passed, report.table()
    assert report["dynamics"].value < 1e-11
    assert report.notes == []


def test_ballistic_jump_passes(model):
    plan = jump_plan(model)
    g = np.linalg.norm(model.gravity.linear)
    np.testing.assert_allclose(
        np.diff(plan.v[2:, 0]) / H, -g, atol=1e-9
    )  # free fall once the joints are locked
    np.testing.assert_allclose(plan.tau[3:], 0.0, atol=1e-9)  # no joint torque in free fall
    assert plan.contacts["foot"].force[1, 2] > 3 * weight(model)  # the push-off impulse
    assert np.all(plan.contacts["foot"].position[2:, 2] > 0.0)
    report = check_plan(plan, HYL_URDF)
    assert report.passed, report.table()
    assert report["dynamics"].value < 1e-9
    assert report["kinematics"].value < 1e-12


def _corrupt_q(plan):
    plan.q[5, 1] += 1e-3


def _corrupt_tau(plan):
    plan.tau[3, 1] += 0.5


def _corrupt_force(plan):
    plan.contacts["foot"].force[4, 2] += 2.0


@pytest.mark.parametrize(
    "corrupt, quantity, knots",
    [
        (_corrupt_q, "kinematics", {5, 6}),
        (_corrupt_tau, "dynamics", {3}),
        (_corrupt_force, "dynamics", {4}),
    ],
)
def test_corrupted_knot_fails(model, corrupt, quantity, knots):
    plan = standing_plan(model)
    corrupt(plan)
    report = check_plan(plan, HYL_URDF)
    assert not report.passed
    assert quantity in report.failed()
    assert report[quantity].knot in knots


def test_penetration_fails_only_penetration(model):
    q = standing_q(model, ground=-0.01)
    plan = make_plan(model, np.tile(q, (6, 1)), stance=[True] * 6)
    report = check_plan(plan, HYL_URDF)
    assert report.failed() == ["penetration"]
    np.testing.assert_allclose(report["penetration"].value, 0.01, atol=1e-12)


def test_force_at_a_distance_fails_complementarity(model):
    q = standing_q(model, ground=0.01)
    plan = make_plan(model, np.tile(q, (6, 1)), stance=[True] * 6, eps=1e-3)
    report = check_plan(plan, HYL_URDF)
    assert report.failed() == ["complementarity"]
    np.testing.assert_allclose(report["complementarity"].value, 0.01 * weight(model), rtol=1e-9)
    np.testing.assert_allclose(report["complementarity"].limit, 1e-3 + 1e-6)
    relaxed = check_plan(plan, HYL_URDF, tolerances=Tolerances(complementarity=1.1))
    assert relaxed.passed


def test_slip_fails_only_slip(model):
    q0 = standing_q(model)
    x0 = foot(model, q0)
    Q = np.array([ik(model, q0, x0 + [0.004 * k, 0.0, 0.0]) for k in range(8)])
    plan = make_plan(model, Q, stance=[True] * 8)
    report = check_plan(plan, HYL_URDF)
    assert report.failed() == ["slip"]
    assert report["slip"].value > 0.004 * 0.9 * weight(model)


def test_friction_cone_violation_fails_only_friction(model):
    plan = standing_plan(model, fx=0.9 * weight(model))
    report = check_plan(plan, HYL_URDF)
    assert report.failed() == ["friction"]
    np.testing.assert_allclose(report["friction"].value, (0.9 - MU) * weight(model), rtol=1e-9)


def test_pulling_on_the_ground_fails_negative_normal_force(model):
    q0 = standing_q(model)
    p0 = foot(model, q0)
    g = np.linalg.norm(model.gravity.linear)
    heights = q0[0] - np.array(
        [0, 0, 0, 2 * g * H * H, 4 * g * H * H]
    )  # trunk accelerates down at 2 g
    Q = np.array([ik(model, np.r_[z, q0[1:]], p0) for z in heights])
    plan = make_plan(model, Q, stance=[True] * 5)
    report = check_plan(plan, HYL_URDF)
    assert "negative_normal_force" in report.failed() and report["negative_normal_force"].knot == 3
    assert {"dynamics", "kinematics", "penetration", "slip"}.isdisjoint(report.failed())


def test_position_limit_fails(model):
    plan = make_plan(
        model, np.tile(standing_q(model, hfe=0.2, kfe=-0.3), (4, 1)), stance=[True] * 4
    )
    report = check_plan(plan, HYL_URDF)
    assert report.failed() == ["position_limits"]
    assert report["position_limits"].where == "kfe"


@pytest.mark.parametrize(
    "attribute, quantity",
    [('effort="150.0"', "torque_limits"), ('velocity="12.0"', "velocity_limits")],
)
def test_actuator_limits_fail(model, tmp_path, attribute, quantity):
    plan = jump_plan(model)
    urdf = tmp_path / "weak.urdf"
    urdf.write_text(HYL_URDF.read_text().replace(attribute, attribute.split("=")[0] + '="0.5"'))
    assert check_plan(plan, HYL_URDF).passed
    report = check_plan(plan, urdf)
    assert report.failed() == [quantity]


def test_centroidal_plan_checks_unactuated_rows(model, tmp_path):
    plan = standing_plan(model)
    plan.tau[:] = np.nan
    full = check_plan(plan, HYL_URDF)  # dynamics "full" claims torques: NaN ones fail
    assert "torques" in full.failed() and full["torques"].value == plan.tau.size
    plan.dynamics = "centroidal"
    plan = Plan.load(plan.save(tmp_path))
    report = check_plan(plan, HYL_URDF)
    assert report.passed, report.table()
    assert "unactuated rows (slider)" in report.notes[0]
    plan.contacts["foot"].force[2, 2] *= 1.01
    report = check_plan(plan, HYL_URDF)
    assert report.failed() == ["dynamics"] and report["dynamics"].where == "slider"


def test_random_states_match_jacobian_path(model, rng):
    """Random postures, velocities and forces: fext in rnea equals rnea - J^T f."""
    n = 20
    Q = np.column_stack(
        [rng.uniform(0.4, 1.0, n), rng.uniform(-0.8, 1.2, n), rng.uniform(-2.4, -0.4, n)]
    )
    V = rng.standard_normal((n, 3))
    Q[1:] = [pin.integrate(model, Q[k - 1], H * V[k]) for k in range(1, n)]
    plan = make_plan(model, Q, stance=[False] * n, V=V, balanced=False)
    force = rng.standard_normal((n, 3)) * 50
    data, fid = model.createData(), model.getFrameId("foot")
    full = np.zeros((n, 3))
    for k in range(n):
        a = np.zeros(3) if k == 0 else (V[k] - V[k - 1]) / H
        J = pin.computeFrameJacobian(model, data, Q[k], fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        full[k] = pin.rnea(model, data, Q[k], V[k], a) - J.T @ force[k]
    plan.tau = full[:, 1:]
    plan.contacts["foot"].force = force
    report = check_plan(
        plan,
        HYL_URDF,
        tolerances=Tolerances(
            penetration=np.inf,
            complementarity=np.inf,
            slip=np.inf,
            friction=np.inf,
            negative_normal_force=np.inf,
            limits=np.inf,
        ),
    )
    np.testing.assert_allclose(
        report["dynamics"].value, np.max(np.abs(full[:, 0])), rtol=1e-9, atol=1e-9
    )
    assert report["dynamics"].where == "slider"


def test_report_table_and_json(model):
    plan = standing_plan(model)
    plan.tau[3, 0] += 0.5
    report = check_plan(plan, HYL_URDF)
    d = json.loads(json.dumps(report.to_dict()))
    assert d["passed"] is False and d["quantities"]["dynamics"]["passed"] is False
    assert d["quantities"]["dynamics"]["knot"] == 3
    lines = report.table().splitlines()
    assert lines[0].split() == ["quantity", "value", "limit", "unit", "knot", "where", "status"]
    assert len(lines) == 2 + len(report.items) + 2
    row = next(line for line in lines if line.startswith("dynamics"))
    assert row.endswith("FAIL") and "hfe" in row
    assert lines[-2] == "overall: FAIL"
    assert lines[-1].startswith("eps: 0 N m (the smaller of the plan's 0 and the check's 0.01066")
    assert d["eps"] == {"plan": 0.0, "check": pytest.approx(1.0656e-2, rel=1e-4), "used": 0.0}


def test_terrain_distance_step_box():
    cases = [
        ((0.3, 0.0, 0.15), 0.05, "box0.top", (0, 0, 1)),  # above the top
        ((0.05, 0.0, 0.08), 0.05, "box0.front", (-1, 0, 0)),  # beside the -x face
        ((0.55, 0.0, 0.08), 0.05, "box0.back", (1, 0, 0)),  # beside the +x face
        ((0.6, 0.0, 0.05), 0.05, "ground", (0, 0, 1)),  # the ground is nearer than the face
        ((0.3, 1.03, 0.09), 0.03, "box0.right", (0, 1, 0)),
        ((0.3, 0.0, 0.08), -0.02, "box0.top", (0, 0, 1)),  # inside the box, near the top
        ((0.12, 0.0, 0.05), -0.02, "box0.front", (-1, 0, 0)),  # inside, near the front face
        ((0.3, 0.0, -0.01), -0.11, "box0.top", (0, 0, 1)),  # under the box: out through its top
        ((-0.5, 0.0, -0.02), -0.02, "ground", (0, 0, 1)),
        ((0.3, 0.0, 0.1), 0.0, "box0.top", (0, 0, 1)),
    ]  # on the top
    for p, dist, name, normal in cases:
        d, s, n = terrain_distance(STEP, p)
        np.testing.assert_allclose(d, dist, atol=1e-12, err_msg=str(p))
        assert s == name, p
        np.testing.assert_allclose(n, normal, err_msg=str(p))
    np.testing.assert_allclose(
        terrain_distance(STEP, (0.0, 0.0, 0.2))[0], np.hypot(0.1, 0.1), atol=1e-12
    )
    floating = {"ground_height": -0.5, "boxes": [{"min": [-1, -1, 0.2], "max": [1, 1, 0.3]}]}
    d, s, n = terrain_distance(floating, (0.0, 0.0, 0.15))
    assert (s, tuple(n)) == ("box0.bottom", (0, 0, -1)) and np.isclose(d, 0.05)
    assert terrain_height(STEP, 0.3) == 0.1 and terrain_height(STEP, 0.0) == 0.0


def test_terrain_distance_is_exact_against_a_grid(rng):
    """Overlapping boxes, one sunk into the ground: |distance| is the distance to the
    nearest grid point of the other side (boxes span y, so the problem is planar)."""
    terrain = {
        "ground_height": 0.0,
        "boxes": [
            {"min": [0.1, -5, -0.1], "max": [0.5, 5, 0.1]},
            {"min": [0.3, -5, 0.0], "max": [0.7, 5, 0.25]},
        ],
    }
    step = 0.0025
    x, z = np.meshgrid(np.arange(-0.6, 1.3, step), np.arange(-0.6, 0.7, step), indexing="ij")
    grid = np.column_stack([x.ravel(), z.ravel()])
    solid = grid[:, 1] < 0.0
    for b in terrain["boxes"]:
        solid |= np.all(
            (grid > np.array(b["min"])[[0, 2]]) & (grid < np.array(b["max"])[[0, 2]]), axis=1
        )
    for p in rng.uniform([-0.1, 0.0, -0.2], [0.9, 0.0, 0.4], (40, 3)):
        d = terrain_distance(terrain, p)[0]
        other = grid[solid != (d < 0)]
        brute = np.min(np.linalg.norm(other - p[[0, 2]], axis=1))
        assert abs(brute - abs(d)) <= 1.5 * step, (p, d, brute)


def _stance_flight_stance() -> Plan:
    n, w = 15, 106.555
    force, pos = np.zeros((n, 3)), np.zeros((n, 3))
    force[:5, 2], force[10:, 2] = w, w
    pos[:5] = [0.0, 0.0, 0.0]
    pos[5:10] = np.column_stack([np.linspace(0.05, 0.25, 5), np.zeros(5), 0.15 + np.zeros(5)])
    pos[10:] = [0.3, 0.0, 0.1]
    pos[10:, 0] += np.linspace(-1e-4, 1e-4, 5)  # a tiny slide averages out
    pos[9] = [0.3, 0.0, 0.1005]  # touching down without load is still flight
    q = np.zeros((n, 3))
    q[:, 0] = pos[:, 2] + 0.58
    return Plan(
        robot="hyl",
        joint_names=["slider", "hfe", "kfe"],
        actuated_joints=["hfe", "kfe"],
        h=H,
        t=H * np.arange(n),
        q=q,
        v=np.zeros((n, 3)),
        tau=np.full((n, 2), np.nan),
        contacts={"foot": ContactTrack(force, pos)},
        terrain=STEP,
        friction=MU,
    )


def test_contact_sequence_stance_flight_stance():
    plan = _stance_flight_stance()
    seq = contact_sequence(plan)
    assert [(i.mode, i.start, i.end) for i in seq] == [
        ("stance", 0, 4),
        ("flight", 5, 9),
        ("stance", 10, 14),
    ]
    np.testing.assert_allclose(seq[0].foothold, [0.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(seq[2].foothold, [0.3, 0.0, 0.1], atol=1e-15)
    assert (seq[0].surface, seq[1].surface, seq[2].surface) == ("ground", None, "box0.top")
    assert seq[1].foothold is None
    np.testing.assert_allclose([seq[2].t_start, seq[2].t_end], [10 * H, 14 * H])
    assert all(i.frame == "foot" for i in seq)
    strict = contact_sequence(plan, force_tol=200.0)
    assert [(i.mode, i.start, i.end) for i in strict] == [("flight", 0, 14)]


def test_plot_plan_writes_png(model, hyl, tmp_path):
    """With the jump task the figure has the task's trunk panel; without a task, two panels."""
    import matplotlib.pyplot as plt

    from cimp.tasks.jump import JumpTask, trunk_heights

    plan = jump_plan(model)
    np.testing.assert_allclose(
        trunk_heights(hyl, plan), plan.q[:, 0] + hyl.trunk_height(np.zeros(3)), atol=1e-12
    )
    out = plot_plan(plan, tmp_path / "jump.png", task=JumpTask(goal_height=0.7), robot=hyl)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    assert (
        plt.imread(out).shape[0]
        > plt.imread(plot_plan(plan, tmp_path / "bare.png")).shape[0] * 0.99
    )
    out = plot_plan(_stance_flight_stance(), tmp_path / "step.png")
    assert out.is_file()
    # two contact frames: the footfall diagram adds a row and 1.5 in of height (120 dpi)
    two = copy.deepcopy(plan)
    two.contacts["foot_b"] = copy.deepcopy(next(iter(plan.contacts.values())))
    two.contact_sequence = []
    gait = plot_plan(two, tmp_path / "gait.png", task=JumpTask(goal_height=0.7), robot=hyl)
    assert plt.imread(gait).shape[0] == plt.imread(out).shape[0] + 180


def _pixels(path):
    import matplotlib.pyplot as plt

    return plt.imread(path)


def test_plot_worker_draws_the_same_figure_in_another_process(model, hyl, tmp_path):
    """`cimp plan`'s plot worker (a second process, started before the build) draws the
    plan it is handed; the figure is the one plot_plan draws here, pixel for pixel."""
    from cimp.analysis import plotting
    from cimp.tasks.jump import JumpTask

    plan, task = jump_plan(model), JumpTask(goal_height=0.7)
    worker = plotting.prefetch(["cimp.robots.hyl", "cimp.tasks.jump"])
    assert worker.proc.pid != os.getpid()
    job = plotting.plot_async(plan, tmp_path / "w.png", task=task, robot=hyl)
    assert job.wait() == tmp_path / "w.png" and job.by_worker
    assert worker.proc.returncode == 0
    here = plot_plan(plan, tmp_path / "here.png", task=task, robot=hyl)
    np.testing.assert_array_equal(_pixels(tmp_path / "w.png"), _pixels(here))
    # one plot per worker: the next plot_async has none and draws in this process
    job = plotting.plot_async(plan, tmp_path / "again.png", task=task, robot=hyl)
    assert job.wait().is_file() and not job.by_worker


@pytest.mark.parametrize("how", ["killed", "fails"])
def test_plot_worker_failure_draws_the_plot_here(model, hyl, tmp_path, capsys, how):
    """A worker that died before the plot, or fails in it (here: a module it cannot
    import), loses nothing: the plot is drawn in this process, with one line saying why."""
    from cimp.analysis import plotting

    modules = ["cimp.no_such_module"] if how == "fails" else []
    worker = plotting.prefetch(modules)
    if how == "killed":
        worker.proc.kill()
        worker.proc.wait()
    job = plotting.plot_async(jump_plan(model), tmp_path / "p.png")
    assert job.wait().is_file() and not job.by_worker
    err = capsys.readouterr().err
    assert "drawing the plot here" in err
    if how == "fails":
        assert "no_such_module" in err


def test_plot_worker_imports_the_modules_it_is_sent_later(model, hyl, tmp_path, capsys):
    """`cimp plan` starts its worker before it reads the config and sends the modules of
    the robot, task and terrain once it has: the worker imports them, then draws the plan
    it is handed; a module it cannot import (the second half: one that does not exist)
    fails the worker, and the plot is drawn in this process instead."""
    from cimp.analysis import plotting
    from cimp.tasks.jump import JumpTask

    worker = plotting.prefetch()
    plotting.preload(["cimp.robots.hyl", "cimp.tasks.jump"])
    job = plotting.plot_async(jump_plan(model), tmp_path / "w.png", task=JumpTask(), robot=hyl)
    assert job.wait() == tmp_path / "w.png" and job.by_worker
    assert worker.proc.returncode == 0
    plotting.prefetch()
    plotting.preload(["cimp.no_such_module"])
    job = plotting.plot_async(jump_plan(model), tmp_path / "p.png")
    assert job.wait().is_file() and not job.by_worker
    assert "no_such_module" in capsys.readouterr().err


class _LargeTask:
    """A task whose pickle (1 MiB) is larger than a pipe's buffer."""

    def __init__(self):
        self.payload = b"x" * (1 << 20)


def test_a_hung_plot_worker_holds_neither_the_hand_off_nor_the_plot(
    model, tmp_path, monkeypatch, capsys
):
    """A request larger than the pipe's buffer, to a worker that never reads its input:
    the hand-off returns at once (the plan is written by a thread), and the job's timeout
    kills the worker and draws the plot here."""
    import sys
    import threading

    from cimp.analysis import plotting
    from cimp.core import processes

    monkeypatch.setattr(
        processes,
        "python_command",
        lambda *a: [sys.executable, "-c", "import time; time.sleep(600)"],
    )
    worker = plotting.prefetch()
    jobs = []
    hand_off = threading.Thread(
        target=lambda: jobs.append(
            plotting.plot_async(jump_plan(model), tmp_path / "p.png", task=_LargeTask())
        ),
        daemon=True,
    )
    hand_off.start()
    hand_off.join(timeout=60)
    assert not hand_off.is_alive() and jobs, "handing the plan over blocked on the pipe"
    job = jobs[0]  # no robot: drawn here, the task draws no panel
    assert job.wait(timeout=1) == tmp_path / "p.png" and not job.by_worker
    assert worker.proc.returncode is not None and not worker.writer.is_alive()
    assert "took more than 1 s" in capsys.readouterr().err


class _Unpicklable:
    def __reduce__(self):
        raise RuntimeError("this task cannot be pickled")


def test_a_plan_that_cannot_be_pickled_is_drawn_here(model, tmp_path, capsys):
    """Whatever pickling raises (here a RuntimeError from a plugin's __reduce__), the
    plot is drawn in this process and the worker is stopped, not left waiting."""
    from cimp.analysis import plotting

    worker = plotting.prefetch()
    job = plotting.plot_async(jump_plan(model), tmp_path / "p.png", task=_Unpicklable())
    assert job.wait() == tmp_path / "p.png" and not job.by_worker
    assert worker.proc.returncode is not None
    assert "cannot be pickled" in capsys.readouterr().err


def test_an_abandoned_worker_with_a_full_stderr_exits(monkeypatch):
    """Nobody reads an abandoned worker's stderr: it is closed, so a worker that writes
    more than a pipe holds is not held for the parent's lifetime."""
    import sys

    from cimp.analysis import plot_worker
    from cimp.core import processes

    noisy = "import sys; sys.stderr.write('x' * 200000); sys.stderr.flush(); sys.stdin.read()"
    monkeypatch.setattr(processes, "python_command", lambda *a: [sys.executable, "-c", noisy])
    worker = plot_worker.prefetch()
    plot_worker.discard_worker()
    assert worker.proc.wait(timeout=60) is not None
    plot_worker._reap()
    assert worker not in plot_worker._ORPHANS


def test_plot_worker_module_is_light(tmp_path):
    """`cimp plan` starts its worker before numpy is imported: when the worker starts,
    none of numpy, matplotlib or the other subcommands' modules is loaded."""
    import subprocess
    import sys

    from cimp.cli import EXTRA_COMMANDS

    heavy = ["numpy", "matplotlib", *EXTRA_COMMANDS]
    code = (
        "import sys\n"
        "from cimp.analysis import plot_worker\n"
        "def spy(self, *a, **k):\n"
        f"    print('LOADED', sorted(m for m in {heavy!r} if m in sys.modules), flush=True)\n"
        "    raise SystemExit(0)\n"
        "plot_worker.PlotWorker.__init__ = spy\n"
        "from cimp.cli import main\n"
        f"main(['plan', 'hyl-jump', '--out', {str(tmp_path / 'out')!r}])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert "LOADED []" in out.stdout, out.stdout + out.stderr
    assert not (tmp_path / "out").exists()


def test_top_level_help_lists_every_subcommand(capsys):
    """`cimp --help plan` is the top-level help: the extra commands are listed too."""
    from cimp.cli import main

    for flag in ("--help", "-h", "--he"):  # argparse takes an abbreviation too
        with pytest.raises(SystemExit):
            main([flag, "plan"])
        listed = capsys.readouterr().out
        assert "plan" in listed and "bench" in listed and "library" in listed, flag


def test_cimp_plan_with_a_bad_config_leaves_no_plot_worker(tmp_path):
    """The worker starts before the config is read: a config refused (exit 2) ends its
    input without waiting for it, and it exits by itself."""
    from cimp.analysis import plot_worker
    from cimp.cli import main

    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: {kind: no_such_robot}\n")
    started = []
    real = plot_worker.PlotWorker

    class Spy(real):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            started.append(self)

    plot_worker.PlotWorker = Spy
    try:
        assert main(["plan", str(bad), "--out", str(tmp_path / "out")]) == 2
    finally:
        plot_worker.PlotWorker = real
    assert len(started) == 1 and started[0].proc.stdin is None  # its input ended
    assert started[0].proc.wait(timeout=120) == 0
    assert plot_worker._WORKER is None and not (tmp_path / "out").exists()
    plot_worker._reap()
    assert started[0] not in plot_worker._ORPHANS


def test_plot_worker_that_cannot_start(model, tmp_path, monkeypatch, capsys):
    """No process can start (here: no Python at sys.executable): one line on stderr, and
    the plot is drawn in this process."""
    import sys

    from cimp.analysis import plotting

    monkeypatch.setattr(sys, "executable", str(tmp_path / "no-such-python"))
    assert plotting.prefetch() is None
    assert "cannot start the plot worker" in capsys.readouterr().err
    job = plotting.plot_async(jump_plan(model), tmp_path / "p.png")
    assert job.wait().is_file() and not job.by_worker


def test_plot_worker_leaves_no_process(model, tmp_path):
    """An unused worker is abandoned by discard_worker (it exits by itself at the end of
    its input, and the next prefetch reaps it); a cancelled job's worker is killed; a
    worker whose result folder is gone writes nothing (it would recreate the folder)."""
    from cimp.analysis import plot_worker, plotting

    worker = plotting.prefetch()
    plotting.discard_worker()
    assert plot_worker._WORKER is None
    # nothing waited for it: it exits by itself at the end of its (empty) input
    assert worker.proc.wait(timeout=120) == 0 and worker in plot_worker._ORPHANS
    abandoned, worker = worker, plotting.prefetch()
    assert abandoned not in plot_worker._ORPHANS  # reaped
    job = plotting.plot_async(jump_plan(model), tmp_path / "p.png")
    job.cancel()
    assert worker.proc.returncode is not None
    worker = plotting.prefetch()
    job = plotting.plot_async(jump_plan(model), tmp_path / "gone" / "p.png")
    worker.proc.wait(timeout=120)
    assert worker.proc.returncode != 0 and not (tmp_path / "gone").exists()
    job.cancel()


def test_declared_surface_sets_the_normal_but_not_the_gap():
    """A force the plan attributes to the ground, at a foot grazing a box's front face, is
    judged in the ground's friction cone; undeclared, the face's cone applies and fails."""
    from cimp.analysis.check import _declared_normal
    from cimp.core.plan import ContactTrack

    track = ContactTrack(np.zeros((2, 3)), np.zeros((2, 3)), ["ground", "box0.front"])
    np.testing.assert_allclose(_declared_normal(track, 0), [0, 0, 1])
    np.testing.assert_allclose(_declared_normal(track, 1), [-1, 0, 0])
    assert _declared_normal(ContactTrack(np.zeros((1, 3)), np.zeros((1, 3)), [""]), 0) is None
    assert _declared_normal(ContactTrack(np.zeros((1, 3)), np.zeros((1, 3)), None), 0) is None

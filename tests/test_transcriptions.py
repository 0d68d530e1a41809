"""The midpoint transcription, the plan's transcription / interpolation fields, the check's
dispatch on them, and the clearance rows between knots."""

from __future__ import annotations

import copy
import types

import casadi as ca
import numpy as np
import pytest
from conftest import run_preset

from cimp.analysis.check import check_plan
from cimp.core.config import build
from cimp.core.errors import PlanFormatError
from cimp.core.interpolate import resample
from cimp.core.plan import Plan


@pytest.fixture(scope="module")
def midpoint_jump(tmp_path_factory):
    """A short HyL jump transcribed with the midpoint scheme, written to a directory."""
    out = tmp_path_factory.mktemp("midpoint")
    outcome = run_preset("hyl-jump-midpoint", ["task.params.N=24"], out=out)
    assert outcome.ok, outcome.error
    return Plan.load(out), out / "model.urdf"


def _relabelled(plan, transcription):
    other = copy.copy(plan)
    other.transcription = transcription
    return other


def test_midpoint_plan_states_its_scheme_and_passes_its_check(midpoint_jump):
    plan, model = midpoint_jump
    assert (plan.transcription, plan.interpolation) == ("midpoint", "hermite")
    report = check_plan(plan, model)
    assert report.passed, report.table()
    # the trapezoid kinematics hold at the knots (the slider is plain addition)
    dq = np.diff(plan.q, axis=0)
    assert np.max(np.abs(dq - plan.h * 0.5 * (plan.v[1:] + plan.v[:-1]))) < 1e-8


def test_the_check_dispatches_on_the_transcription(midpoint_jump, jump):
    plan, model = midpoint_jump
    as_euler = check_plan(_relabelled(plan, "backward_euler"), model)
    assert {"kinematics", "dynamics"} <= set(as_euler.failed())
    (outcome, out) = jump
    be = Plan.load(out)
    assert check_plan(be, out / "model.urdf").passed
    as_midpoint = check_plan(_relabelled(be, "midpoint"), out / "model.urdf")
    assert {"kinematics", "dynamics"} <= set(as_midpoint.failed())
    with pytest.raises(PlanFormatError, match="'rk4' cannot be checked; valid: backward_euler"):
        check_plan(_relabelled(be, "rk4"), out / "model.urdf")


def test_hermite_is_the_constant_acceleration_motion_of_a_midpoint_plan(midpoint_jump, jump):
    plan, _ = midpoint_jump
    a, b = resample(plan, 1e-3, "hermite"), resample(plan, 1e-3, "trapezoid")
    assert np.max(np.abs(a["q"] - b["q"])) < 1e-7
    assert np.max(np.abs(a["v"] - b["v"])) < 1e-5
    # not so for backward Euler: the two interpolations differ there
    be = Plan.load(jump[1])
    a, b = resample(be, 1e-3, "hermite"), resample(be, 1e-3, "trapezoid")
    assert np.max(np.abs(a["q"] - b["q"])) > 1e-3


def test_plan_sample_follows_the_stated_interpolation(jump):
    be = Plan.load(jump[1])
    d = be.to_dict()
    d["interpolation"] = "trapezoid"
    trap = Plan.from_dict(d)
    t = 0.5 * (be.t[3] + be.t[4])
    assert np.allclose(trap.sample(t)["q"], be.sample(t, "trapezoid")["q"])
    assert not np.allclose(trap.sample(t)["q"], be.sample(t)["q"])
    assert np.allclose(trap.resample_continuous(1e-2)["q"], resample(be, 1e-2, "trapezoid")["q"])


def test_old_plans_load_as_backward_euler_and_bad_fields_are_refused(jump):
    d = Plan.load(jump[1]).to_dict()
    old = {k: v for k, v in d.items() if k not in ("transcription", "interpolation")}
    plan = Plan.from_dict(old)
    assert (plan.transcription, plan.interpolation) == ("backward_euler", "hermite")
    assert Plan.from_dict({**d, "transcription": "midpoint"}).interpolation == "hermite"
    with pytest.raises(PlanFormatError, match="'rk4' is unknown; valid: backward_euler, midpoint"):
        Plan.from_dict({**d, "transcription": "rk4"})
    with pytest.raises(PlanFormatError, match="'linear' is unknown; valid: hermite, hermite_mea"):
        Plan.from_dict({**d, "interpolation": "linear"})
    with pytest.raises(PlanFormatError, match="interpolation must be a non-empty string"):
        Plan.from_dict({**d, "interpolation": 3})


def test_free_flyer_quaternion_rows_hold_at_the_knot_not_the_midpoint():
    from cimp.dynamics.full import FullDynamics
    from cimp.dynamics.symbolic import symbolic_robot
    from cimp.robots.hyq import HyQ
    from cimp.transcriptions.midpoint import MidpointProblem

    robot, dyn = HyQ(), FullDynamics()
    fake = object.__new__(MidpointProblem)  # the rows only, without building an NLP
    fake.dynamics, fake.state_names, fake.sym = dyn, ["q", "v"], symbolic_robot(robot)
    sym = lambda n, d: ca.SX.sym(n, d)
    xp, x = (
        {"q": sym("qp", robot.nq), "v": sym("vp", robot.nv)},
        {
            "q": sym("q", robot.nq),
            "v": sym("v", robot.nv),
        },
    )
    u = {"tau": sym("tau", robot.nu)}
    forces = {f: sym(f"f{f}", 3) for f in robot.contact_frames}
    rows = fake.interval_rows(robot, xp, u, x, u, forces, 0.025)
    names = [d.name for d in rows]
    assert names.count("quaternion") == 1
    quat = rows[names.index("quaternion")].expr
    assert ca.depends_on(quat, x["q"]) and not ca.depends_on(quat, xp["q"])
    kin = rows[names.index("kinematics")].expr
    # trapezoid kinematics: depends on both knots' velocities
    assert ca.depends_on(kin, x["v"]) and ca.depends_on(kin, xp["v"])


def _step_problem(samples):
    robot = build("robots", {"kind": "hyl"}, "robot")
    task = build("tasks", {"kind": "jump", "params": {"N": 6, "h": 0.025}}, "task")
    terrain = build(
        "terrains", {"kind": "step", "params": {"height": 0.1, "edge_x": 0.125}}, "terrain"
    )
    tr = build(
        "transcriptions", {"kind": "midpoint", "params": {"clearance_samples": samples}}, "t"
    )
    return tr.transcribe(
        robot,
        task,
        terrain,
        build("dynamics", {"kind": "full"}, "d"),
        build("contacts", {"kind": "complementarity"}, "c"),
        build("relaxations", {"kind": "scholtes"}, "r"),
    )


def test_clearance_samples_add_one_segment_block_per_interval_piece():
    plain, sampled = _step_problem(0), _step_problem(2)
    between = [n for n in sampled.nlp.con_blocks if n.startswith("clearance.between")]
    assert between and not [n for n in plain.nlp.con_blocks if n.startswith("clearance.betw")]
    blk = sampled.nlp.con_blocks[between[0]]
    assert list(blk.knots) == [k for k in range(1, 7) for _ in range(3)]  # 3 segments each
    # the interior samples lie on the plan's interpolation (the cubic Hermite)
    q0, v0 = np.array([0.60, 0.5, -1.0]), np.array([1.0, -2.0, 4.0])
    q1, v1 = np.array([0.63, 0.45, -0.9]), np.array([1.4, -1.0, 3.0])
    two = types.SimpleNamespace(
        t=np.array([0.0, 0.025]), q=np.array([q0, q1]), v=np.array([v0, v1]), N=1
    )
    from cimp.core.interpolate import _positions

    for s in (0.25, 0.5, 0.8):
        on_curve = _positions(two, np.array([0.025 * s]), "hermite")[0][0]
        got = np.array(sampled.between(q0, v0, q1, v1, 0.025, s)).reshape(-1)
        assert np.allclose(got, on_curve, atol=1e-12)


@pytest.mark.parametrize(
    ("a", "b", "margin", "clear"),
    [
        ((0.10, 0.0, 0.07), (0.15, 0.0, 0.11), 0.0, False),  # cuts the front-top corner
        ((0.10, 0.0, 0.08), (0.15, 0.0, 0.16), 0.0, True),  # passes above it
        ((0.13, 0.0, 0.11), (0.30, 0.0, 0.10), 0.0, True),  # lands on the top face
        ((0.13, 0.0, 0.11), (0.30, 0.0, 0.10), 0.01, True),  # the margin spares the top
        ((0.10, 0.0, 0.02), (0.12, 0.0, 0.09), 0.0, True),  # 5 mm before the front face
        ((0.10, 0.0, 0.02), (0.12, 0.0, 0.09), 0.01, False),  # ... closer than the margin
    ],
)
def test_segment_clearance_rows_are_a_separating_plane(a, b, margin, clear):
    from cimp.core.nlp import NLPBuilder

    robot = build("robots", {"kind": "hyl"}, "robot")
    terrain = build(
        "terrains", {"kind": "step", "params": {"height": 0.1, "edge_x": 0.125}}, "terrain"
    )
    contact = build("contacts", {"kind": "complementarity"}, "c")
    nb = NLPBuilder("segment")
    pa = nb.variable("a", 3, lb=a, ub=a)
    pb = nb.variable("b", 3, lb=b, ub=b)
    segment = [({"foot": pa}, {"foot": pb})]
    contact.add_clearance(nb, robot, terrain, [1], segment, name="t", margin=margin)
    nlp = nb.build()
    solver = ca.nlpsol(
        "s",
        "ipopt",
        {"x": nlp.x, "f": 0, "g": nlp.g},
        {"print_time": 0, "ipopt": {"print_level": 0, "sb": "yes"}},
    )
    solver(x0=nlp.x0, lbx=nlp.lbx, ubx=nlp.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    assert solver.stats()["success"] == clear


@pytest.mark.parametrize(
    ("preset", "expected"),
    [
        ("hyl-jump-midpoint", [("euler", "BackwardEuler", 0), ("midpoint", "Midpoint", 0)]),
        ("hyl-step10-midpoint", [("centroidal", "BackwardEuler", 0), ("full", "Midpoint", 1)]),
        ("hyl-step15-midpoint", [("centroidal", "BackwardEuler", 0), ("full", "Midpoint", 1)]),
    ],
)
def test_midpoint_presets_transcribe_their_full_phases_with_midpoint(preset, expected):
    from cimp.core.config import load

    setup = load(preset)
    on_task_grid = all(not {"N", "h"} & set(p.grid) for p in setup.pipeline.phases)
    assert setup.task.config.h == 0.025 and on_task_grid
    got = [
        (p.name, type(p.transcription).__name__, p.transcription.config.clearance_samples)
        for p in setup.pipeline.phases
    ]
    assert got == expected


def _executed(preset, tmp_path_factory):
    """``preset`` planned and checked, then executed in MuJoCo on both references."""
    pytest.importorskip("mujoco")
    from cimp.sim.simulate import SimOptions, simulate

    out = tmp_path_factory.mktemp(preset)
    outcome = run_preset(preset, out=out)
    assert outcome.ok, outcome.error
    plan = Plan.load(out)
    report = check_plan(plan, out / "model.urdf")
    runs = {
        ref: simulate(plan, out / "model.urdf", SimOptions(reference=ref)).metrics
        for ref in ("hermite", "trapezoid")
    }
    return report, runs


@pytest.fixture(scope="module")
def executed_jump(tmp_path_factory):
    return _executed("hyl-jump-midpoint", tmp_path_factory)


@pytest.fixture(scope="module")
def executed_step15(tmp_path_factory):
    return _executed("hyl-step15-midpoint", tmp_path_factory)


def test_a_25ms_midpoint_jump_executes_at_its_planned_apex_on_either_reference(executed_jump):
    report, runs = executed_jump
    assert report.passed, report.table()
    for ref, m in runs.items():
        assert abs(m["apex"]["error"]) < 0.03, (ref, m["apex"])
        assert max(v["ratio"] for v in m["velocity"].values()) <= 1.10, (ref, m["velocity"])
        assert m["standing"], ref
    # one motion: the two references execute alike
    assert abs(runs["hermite"]["apex"]["simulated"] - runs["trapezoid"]["apex"]["simulated"]) < 1e-3


def test_a_25ms_midpoint_step_plan_lands_on_the_top_clear_of_the_front_face(executed_step15):
    report, runs = executed_step15
    assert report.passed, report.table()
    m = runs["hermite"]
    assert abs(m["apex"]["error"]) < 0.03 and m["standing"]
    assert m["final_foothold"]["foot"]["surface"] == "box0.top"


@pytest.mark.xfail(
    strict=True,
    reason="the knee peaks about 15 % over its limit in MuJoCo at lift-off: the plan holds "
    "the last stance interval's contact force constant while the simulated contact unloads "
    "within it (docs/transcriptions.md)",
)
def test_a_25ms_midpoint_step_plan_keeps_the_joint_speeds_within_10_percent(executed_step15):
    _, runs = executed_step15
    m = runs["hermite"]
    assert max(v["ratio"] for v in m["velocity"].values()) <= 1.10


def _jump_problem(transcription="backward_euler", N=6, dynamics="full"):
    robot = build("robots", {"kind": "hyl"}, "robot")
    task = build("tasks", {"kind": "jump", "params": {"N": N, "h": 0.025}}, "task")
    terrain = build("terrains", {"kind": "flat"}, "terrain")
    return task, build("transcriptions", {"kind": transcription}, "t").transcribe(
        robot,
        task,
        terrain,
        build("dynamics", {"kind": dynamics}, "d"),
        build("contacts", {"kind": "complementarity"}, "c"),
        build("relaxations", {"kind": "scholtes"}, "r"),
    )


@pytest.mark.parametrize(
    "transcription, dynamics, left_out, kept",
    [
        ("backward_euler", "full", ["gap[foot@ground]", "kinematics"], "dynamics"),
        ("midpoint", "full", ["gap[foot@ground]", "kinematics"], "dynamics"),
        (
            "backward_euler",
            "centroidal",
            ["gap[foot@ground]", "com_kinematics", "com_position"],
            "linear_momentum",
        ),
    ],
)
def test_knot0_rows_of_the_fixed_state_alone_are_left_out(transcription, dynamics, left_out, kept):
    """The initial state is fixed, so a knot-0 row of it alone is a constant: the
    kinematics row ``h v[0] = 0`` of a start at rest (kept, an all-zero Jacobian row and a
    singular KKT matrix at every iteration), the gap of the foot standing on the ground
    (kept, an inequality whose slack is pinned to its bound). They are left out: no row
    of the NLP is constant, and the equality rows have full rank."""
    task, prob = _jump_problem(transcription, dynamics=dynamics)
    nlp = prob.nlp
    assert prob.initial_rows == left_out
    for name in left_out:
        assert 0 not in nlp.con_blocks[name].knots
    assert 0 in nlp.con_blocks[kept].knots  # the equilibrium rows stay
    p = prob.params(task, eps=1e-3)
    lbx, ubx = nlp.bounds(p)
    free = np.flatnonzero(lbx != ubx)
    J = ca.Function("J", [nlp.x, nlp.p], [ca.jacobian(nlp.g, nlp.x)])
    Jx = np.array(J(np.clip(nlp.x0, lbx, ubx), p))[:, free]
    pattern = np.array(ca.DM(ca.jacobian(nlp.g, nlp.x).sparsity(), 1))[:, free]
    assert np.all(pattern.sum(axis=1) > 0)  # no constant row
    eq = np.flatnonzero(nlp.lbg == nlp.ubg)
    assert np.linalg.matrix_rank(Jx[eq]) == len(eq)


def test_an_initial_state_violating_the_left_out_rows_is_refused():
    from cimp.core.errors import ConfigError

    task, prob = _jump_problem()
    q0, v0 = task.start_state(prob.robot)
    moving = types.SimpleNamespace(
        parameters=task.parameters, start_state=lambda robot: (q0, v0 + 0.5)
    )
    with pytest.raises(ConfigError, match="kinematics"):
        prob.params(moving, eps=1e-3)
    sunk = q0.copy()
    sunk[prob.robot.meta.base_height_index] -= 0.01  # the foot 1 cm inside the ground
    inside = types.SimpleNamespace(parameters=task.parameters, start_state=lambda r: (sunk, v0))
    with pytest.raises(ConfigError, match=r"gap\[foot@ground\]"):
        prob.params(inside, eps=1e-3)
    assert prob.params(task, eps=1e-3) is not None  # the task's own start is accepted


@pytest.mark.parametrize("preset", ["hyl-step10", "hyl-jump"])
def test_batched_contact_guess_and_extract_equal_a_knot_by_knot_evaluation(preset):
    """The contact model evaluates its surface functions over all knots in one call; a
    knot-by-knot loop over the same functions gives the same surface forces and world
    forces (the stance surface and its normal and tangents per knot)."""
    from cimp.core.config import load

    s = load(preset)
    robot, terrain = s.robot, s.terrain
    contact = s.pipeline.phases[-1].contact
    surf, _ = data = contact.create_data(robot, terrain)
    rng = np.random.default_rng(3)
    nk = 9
    frame = robot.contact_frames[0]
    positions = {frame: rng.normal(scale=0.1, size=(nk, 3)) + [0.1, 0.0, 0.05]}
    forces = {frame: rng.normal(scale=100.0, size=(nk, 3)) + [0.0, 0.0, 200.0]}
    values = contact.guess(None, robot, terrain, forces, positions, data=data)
    mg = robot.weight
    total = np.zeros((nk, 3))
    assigned = np.zeros(nk, int)
    for s_, fn in surf:
        lam = values[f"force[{frame}@{s_.name}]"]
        for k in range(nk):
            gap, n, T, _ = (np.array(o) for o in fn(positions[frame][k]))
            if lam[k].any():  # the owning surface: the force's components on its axes
                assigned[k] += 1
                np.testing.assert_allclose(
                    lam[k, 0], max(forces[frame][k] @ n.reshape(-1) / mg, 0), atol=1e-12
                )
                np.testing.assert_allclose(lam[k, 1:], T.T @ forces[frame][k] / mg, atol=1e-12)
            total[k] += mg * (lam[k, 0] * n.reshape(-1) + T @ lam[k, 1:])
    assert assigned.max() <= 1 and assigned.sum() > 0
    extracted, names = contact.extract(values, robot, terrain, positions, data=data)[frame]
    np.testing.assert_allclose(extracted, total, atol=1e-9)
    assert len(names) == nk

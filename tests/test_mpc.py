"""Closed-loop replanning (cimp.mpc): the stepping executor reproduces simulate(), the
iterate shift between horizons is exact, a short closed-loop run applies every replan
after its measured latency, bad scenario input is refused, and the CLI's exit codes."""

from __future__ import annotations

import argparse
import json
import pickle

import numpy as np
import pytest

SHORT = ["task.params.N=20"]


@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def short_jump():
    """A cold N = 20 jump plan with its planner config mapping (the replans' source)."""
    from cimp.core.config import apply_overrides, load_raw
    from cimp.mpc.loop import planners_for

    data = apply_overrides(load_raw("hyl-jump"), SHORT)
    hp = planners_for(data)
    return data, hp, hp.nominal()


def test_executor_stepped_in_pieces_equals_simulate(mujoco, short_jump):
    """simulate() is the Executor run to the end; stepping it in uneven pieces and
    re-setting the same reference at the same offset changes nothing, bit for bit."""
    from cimp.sim.simulate import Executor, SimOptions, simulate

    _, hp, plan = short_jump
    path = hp.nominal_planner().model_path()
    opt = SimOptions(settle=0.1)
    whole = simulate(plan, path, opt)
    ex = Executor(plan, path, opt)
    for t in (0.0137, 0.05, 0.2, 0.2, 0.3311):
        ex.step_until(t)
        ex.set_reference(plan, 0.0)
    ex.step_until(plan.t[-1] + opt.settle)
    pieces = ex.result()
    for name in ("t", "q", "v", "tau", "q_ref", "v_ref"):
        assert np.array_equal(getattr(whole, name), getattr(pieces, name)), name
    f = whole.contacts["foot"]
    assert np.array_equal(f["force"], pieces.contacts["foot"]["force"])
    assert whole.metrics["standing"]


def test_world_changes_only_the_simulation(mujoco, short_jump):
    """A payload and weaker joints change the executed motion, not the plan; a push acts
    only in its window."""
    from cimp.sim.simulate import Executor, SimOptions, World, simulate

    _, hp, plan = short_jump
    path = hp.nominal_planner().model_path()
    opt = SimOptions(settle=0.05)
    base = simulate(plan, path, opt)
    heavy = simulate(plan, path, opt, World(trunk_mass_scale=1.5))
    weak = simulate(plan, path, opt, World(effort_scale=0.5))
    assert heavy.metrics["apex"]["simulated"] < base.metrics["apex"]["simulated"] - 0.005
    full = Executor(plan, path, opt).effort_limits[:, 1]
    half = Executor(plan, path, opt, World(effort_scale=0.5)).effort_limits[:, 1]
    np.testing.assert_allclose(half, 0.5 * full)
    assert np.all(np.abs(weak.tau) <= half + 1e-12)
    assert np.any(np.abs(base.tau) > half)  # the nominal run needs more than half
    pushed = simulate(plan, path, opt, World(pushes=[(0.2, 0.05, (0.0, 0.0, -300.0))]))
    before = pushed.t < 0.2 - 1e-9
    assert np.array_equal(pushed.q[before], base.q[before])
    assert not np.allclose(pushed.q[~before], base.q[~before])


def test_shifted_solution_is_the_optimum_of_the_shorter_problem(short_jump):
    """Bellman: the tail of the N = 20 optimum, moved onto the N = 20 - s NLP from the plan's
    state at knot s, is feasible there and is its optimum (a warm replan moves it by less
    than the solver's tolerance, in few iterations)."""
    import casadi as ca

    from cimp.core.config import parse
    from cimp.mpc.loop import _with
    from cimp.mpc.shift import shift_iterate
    from cimp.planner import Planner, Solution

    data, hp, plan = short_jump
    src = hp.nominal_planner().last_problem.nlp
    it = plan.iterate
    s = 6
    config = _with(data, plan.N - s)
    config["recipe"] = {"kind": "single"}  # no wall-time cap: the load must not matter
    p = Planner(parse(config))
    prob = p.last_problem
    dst = prob.nlp
    x, lx, lg = shift_iterate(src, it["x"], it["lam_x"], it["lam_g"], dst, s)
    q0, v0 = plan.q[s], plan.v[s]
    assert np.any(np.abs(v0) > 0.1)  # a start in motion
    task = p.task_for(None, (q0, v0))
    par = prob.params(task, eps=1e-4)
    g = ca.Function("g", [dst.x, dst.p], [dst.g])(x, par)
    viol = dst.constraint_violation(np.array(g).reshape(-1))
    assert viol.max() < 1e-6
    lbx, ubx = dst.bounds(par)
    assert np.all(x >= lbx - 1e-9) and np.all(x <= ubx + 1e-9)
    p.forget()
    p.remember(Solution(dict(task.parameters()), q0, v0, x, lx, lg, dst.signature()))
    tail = p.replan(initial_state=(q0, v0))
    assert tail.solver[-1]["status"] == "success"
    assert tail.solver[-1]["iterations"] <= 12
    np.testing.assert_allclose(tail.q, plan.q[s:], atol=1e-4)
    np.testing.assert_allclose(tail.v, plan.v[s:], atol=1e-3)


def test_shift_maps_rows_by_knot_and_refuses_bad_sizes(short_jump):
    from cimp.mpc.shift import shift_iterate

    _, hp, plan = short_jump
    src = hp.nominal_planner().last_problem.nlp
    dst = hp.get(plan.N - 2).last_problem.nlp
    x = np.arange(src.nx, dtype=float)
    out, _, _ = shift_iterate(src, x, np.zeros(src.nx), np.zeros(src.ng), dst, 2)
    q_src, q_dst = src.var_blocks["q"], dst.var_blocks["q"]
    dim = q_src.shape[1]
    np.testing.assert_array_equal(
        out[q_dst.rows][: 3 * dim], x[q_src.rows][2 * dim : 5 * dim]
    )  # knots 0..2 of the new NLP are knots 2..4 of the old
    with pytest.raises(ValueError, match="do not match"):
        shift_iterate(src, x[:-1], np.zeros(src.nx), np.zeros(src.ng), dst, 2)
    with pytest.raises(ValueError, match=">= 0"):
        shift_iterate(src, x, np.zeros(src.nx), np.zeros(src.ng), dst, -1)


def test_shift_moves_every_row_of_a_block_with_several_rows_per_knot():
    """A block may hold several rows per knot (the clearance of each segment between two
    knots): every one of them is shifted, variables and constraint multipliers alike (a
    knot -> row map that kept one row per knot left the others at the guess, 0.34 scaled
    units infeasible on the midpoint step plan's clearance rows)."""
    from types import SimpleNamespace

    from cimp.core.nlp import Block
    from cimp.mpc.shift import shift_iterate

    def nlp(n_knots):  # knots 1..n, two rows of dim 2 per knot, in a var and a con block
        knots = [k for k in range(1, n_knots + 1) for _ in range(2)]
        size = 2 * len(knots)
        b = Block("between", slice(0, size), (len(knots), 2), knots, np.ones(size))
        return SimpleNamespace(
            nx=size,
            ng=size,
            x0=np.full(size, -1.0),
            var_blocks={"between": b},
            con_blocks={"between": b},
        )

    src, dst = nlp(5), nlp(3)
    x = np.arange(src.nx, dtype=float)
    out, lx, lg = shift_iterate(src, x, x + 100, x + 200, dst, 2)
    # knot j of the new NLP is knot j + 2 of the old: both of its rows, in order
    np.testing.assert_array_equal(out, x[8:20])
    np.testing.assert_array_equal(lx, x[8:20] + 100)
    np.testing.assert_array_equal(lg, x[8:20] + 200)


def test_shift_maps_are_kept_per_source_and_shift_and_convert_scales():
    """The index maps are computed once per (source NLP, shift) and kept on the target: a
    second source or another shift onto the same target gets its own map, and variables and
    their multipliers convert between the two NLPs' scales."""
    from types import SimpleNamespace

    from cimp.core.nlp import Block
    from cimp.mpc.shift import shift_iterate

    def nlp(n_knots, scale):
        size = n_knots
        b = Block("q", slice(0, size), (size, 1), list(range(size)), np.full(size, scale))
        c = Block("dyn", slice(0, size), (size, 1), list(range(size)), np.ones(size))
        return SimpleNamespace(
            nx=size, ng=size, x0=np.zeros(size), var_blocks={"q": b}, con_blocks={"dyn": c}
        )

    dst = nlp(3, 1.0)
    a, b = nlp(6, 2.0), nlp(5, 4.0)
    x, lam = np.arange(6.0), np.arange(6.0) + 10
    for _ in range(2):  # the second call uses the kept maps
        out, lx, lg = shift_iterate(a, x, lam, lam, dst, 2)
        np.testing.assert_array_equal(out, 2.0 * x[2:5])  # physical values agree
        np.testing.assert_array_equal(lx, lam[2:5] / 2.0)
        np.testing.assert_array_equal(lg, lam[2:5])
        out, _, _ = shift_iterate(b, x[:5], lam[:5], lam[:5], dst, 2)
        np.testing.assert_array_equal(out, 4.0 * x[2:5])
        out, _, _ = shift_iterate(a, x, lam, lam, dst, 3)
        np.testing.assert_array_equal(out, 2.0 * x[3:6])
    assert len(dst._shift_maps) == 3


def test_moving_start_accepts_a_velocity_and_drops_knot0_dynamics(short_jump):
    _, hp, plan = short_jump
    p = hp.get(plan.N - 3)
    assert not p.task.initial_equilibrium
    dyn = p.last_problem.nlp.con_blocks["dynamics"]
    assert 0 not in dyn.knots
    nominal = hp.nominal_planner().last_problem.nlp.con_blocks["dynamics"]
    assert 0 in nominal.knots


def test_short_closed_loop_run_applies_each_replan_after_its_latency(mujoco, short_jump):
    """A push during the push-off, three replans: each applied at t_start + its measured
    latency (rounded up to the MuJoCo step), the next starting no earlier than that."""
    from cimp.mpc.loop import MPCOptions, run_mpc
    from cimp.mpc.scenarios import get
    from cimp.sim.simulate import SimOptions

    data, hp, plan = short_jump
    sc = get("push-down")
    world = sc.world(plan.terrain, magnitude=-150.0, start=0.05)
    res = run_mpc(
        data,
        hp.nominal_planner().model_path(),
        world=world,
        # no wall-time cap here, so that the machine's load cannot fail every replan
        options=MPCOptions(replan_until=0.2, solver={"kind": "ipopt", "params": {"max_iter": 100}}),
        sim_options=SimOptions(settle=0.1),
        nominal=plan,
    )
    assert res.replans
    dt = 1e-3
    for a, b in zip(res.replans, res.replans[1:] + [None]):
        lag = a.t_apply - a.t_start
        assert a.latency <= lag + 1e-9 < a.latency + dt + 1e-9
        if b is not None:
            assert b.t_start >= a.t_apply - 1e-9
        assert (a.status in ("success", "acceptable")) == a.applied
    applied = [r for r in res.replans if r.applied]
    assert len(res.applied) == 1 + len(applied)
    assert [t for t, _ in res.applied[1:]] == [r.t_start for r in applied]
    # the reference is the nominal plan's until the replan's application, then the replan's
    from cimp.core.interpolate import _positions

    r = applied[0]
    new = res.applied[1][1]
    tick = 4e-3
    i_apply = int(np.searchsorted(res.sim.t, r.t_apply - 1e-9))
    t_last = tick * np.floor(res.sim.t[i_apply - 1] / tick + 1e-6)  # last tick before
    q_old, _ = _positions(plan, np.array([t_last]), "trapezoid")
    np.testing.assert_allclose(res.sim.q_ref[i_apply - 1], q_old[0], atol=1e-9)
    t_next = tick * np.ceil(r.t_apply / tick - 1e-6)  # first tick at or after
    j = int(np.searchsorted(res.sim.t, t_next - 1e-9))
    q_new, _ = _positions(new, np.array([res.sim.t[j] - r.t_start]), "trapezoid")
    np.testing.assert_allclose(res.sim.q_ref[j], q_new[0], atol=1e-9)
    s = res.summary()
    assert s["replans"] == len(res.replans) and s["latency_median"] > 0
    # every applied replan, re-checked with pinocchio on the exact terrain, is physical
    checked = res.check_applied(hp.nominal_planner().model_path())
    assert checked["checked"] == len(applied) >= 1
    assert checked["passed"] == checked["checked"], checked["failures"]


@pytest.mark.parametrize("switch", [True, False])
def test_a_terrain_update_applies_the_stored_plan_of_the_new_map(mujoco, short_jump, switch):
    """At the reveal the loop applies the revealed map's stored nominal plan at once (its
    time 0 at 0, status ``library``, not counted as a replan's latency), and replans from
    the next period on that map; with ``switch_on_reveal`` off the first action after the
    update is a replan on the new map."""
    from cimp.core.interpolate import _positions
    from cimp.mpc.loop import MPCOptions, planners_for, run_mpc
    from cimp.sim.simulate import SimOptions

    data, hp, plan = short_jump
    # a far step: the same jump is feasible on the new map, planned apart
    spec = {"kind": "step", "params": {"height": 0.1, "edge_x": 1.0}}
    res = run_mpc(
        data,
        hp.nominal_planner().model_path(),
        # latencies scaled down: this test is about the switch, and on a loaded machine a
        # 60-iteration replan took 0.2 s, past replan_until, leaving no second replan
        options=MPCOptions(replan_until=0.2, switch_on_reveal=switch, latency_scale=0.1),
        sim_options=SimOptions(settle=0.05),
        nominal=plan,
        revealed=(0.025, spec),  # at the first replan's time
    )
    stored = planners_for({**data, "terrain": spec}).nominal()
    after = res.replans
    assert len(after) >= 2 and all(r.terrain == "revealed" for r in after)
    library = [r for r in res.replans if r.status == "library"]
    assert res.summary()["library_switches"] == len(library)
    assert len(res.latencies()) == len(res.replans) - len(library)
    if not switch:
        assert not library and after[0].iterations > 0
        return
    first = after[0]
    assert library == [first] and first.applied and first.iterations == 0
    assert first.t_apply - first.t_start <= 2e-3  # a lookup, one MuJoCo step
    assert any(p is stored and t == 0.0 for t, p in res.applied)
    assert after[1].t_start >= first.t_apply and after[1].status != "library"
    # between the switch and the next application the reference is the stored plan's
    i = int(np.searchsorted(res.sim.t, first.t_apply + 4e-3))
    q_ref, _ = _positions(
        stored, np.array([4e-3 * np.floor(res.sim.t[i] / 4e-3 + 1e-6)]), "trapezoid"
    )
    np.testing.assert_allclose(res.sim.q_ref[i], q_ref[0], atol=1e-9)


def test_replans_keep_the_config_transcription():
    from cimp.core.config import load_raw
    from cimp.mpc.loop import REPLAN_SOLVER, _with

    d = _with(load_raw("hyl-step10-midpoint"), 12)
    assert d["recipe"]["kind"] == "single"
    assert d["recipe"]["params"]["transcription"]["kind"] == "midpoint"
    assert d["recipe"]["params"]["solver"] == REPLAN_SOLVER
    assert d["task"]["params"]["N"] == 12 and d["task"]["params"]["moving_start"] is True
    assert "transcription" not in _with(load_raw("hyl-jump"), 12)["recipe"]["params"]


def test_bad_scenario_and_magnitude_are_refused():
    from cimp.core.errors import ConfigError
    from cimp.mpc.scenarios import SCENARIOS, get

    with pytest.raises(ConfigError, match="push-down") as e:
        get("shove")
    assert "shove" in str(e.value)
    sc = SCENARIOS["payload"]
    with pytest.raises(ConfigError, match=r"\[0.1, 0.2\]"):
        sc.check_magnitude(0.5)
    with pytest.raises(ConfigError, match="must lie"):
        sc.check_magnitude(float("nan"))
    assert sc.check_magnitude(0.15) == 0.15


def test_scenarios_are_data():
    """Every scenario is a frozen dataclass of plain values whose draws stay in range."""
    import dataclasses

    from cimp.mpc.scenarios import KINDS, SCENARIOS

    rng = np.random.default_rng(0)
    for sc in SCENARIOS.values():
        assert sc.kind in KINDS
        assert dataclasses.is_dataclass(sc)
        pickle.loads(pickle.dumps(sc))
        json.dumps(dataclasses.asdict(sc))
        for _ in range(20):
            d = sc.draw(rng)
            lo, hi = sc.magnitude_range
            assert lo <= d["magnitude"] <= hi
            if sc.start_range is not None:
                assert sc.start_range[0] <= d["start"] <= sc.start_range[1]
    step = SCENARIOS["step-higher"]
    terrain = {"ground_height": 0.0, "boxes": [{"min": [0.125, -1, 0], "max": [2, 1, 0.1]}]}
    assert step.true_terrain(terrain, 0.03)["boxes"][0]["max"][2] == pytest.approx(0.13)
    assert terrain["boxes"][0]["max"][2] == 0.1  # the map is not changed


def _args(**kw):
    base = dict(
        preset="hyl-jump",
        scenario="payload",
        out="/nonexistent-cimp-test/out",
        magnitude=None,
        start=None,
        period=0.025,
        replan_until=None,
        no_gif=True,
        no_switch=False,
    )
    base.update(kw)
    return argparse.Namespace(**base)


@pytest.mark.parametrize(
    "kw, needle",
    [
        ({"scenario": "shove"}, "valid choices"),
        ({"preset": "hyl-step10"}, "defined on preset 'hyl-jump'"),
        ({"preset": "no-such-preset"}, "not a shipped preset"),
        ({"magnitude": 0.9}, "must lie in"),
        ({"period": 0.0}, "must be > 0"),
    ],
)
def test_mpc_cli_refuses_bad_input_with_exit_2(kw, needle, capsys):
    from cimp.cli import main

    a = _args(**kw)
    argv = ["mpc", a.preset, "--scenario", a.scenario, "--out", a.out, "--no-gif"]
    if a.magnitude is not None:
        argv += ["--magnitude", str(a.magnitude)]
    argv += ["--period", str(a.period)]
    assert main(argv) == 2
    assert needle in capsys.readouterr().err


def test_bench_closed_loop_refuses_bad_input(capsys):
    from cimp.cli import main

    assert main(["bench", "closed-loop", "--out", "/tmp/x", "--samples", "0"]) == 2
    assert "--samples" in capsys.readouterr().err
    assert main(["bench", "closed-loop", "--out", "/tmp/x", "--scenarios", "shove"]) == 2
    assert "push-down" in capsys.readouterr().err


def test_mpc_command_writes_its_files_and_exits_by_success(mujoco, tmp_path, capsys):
    """A short `cimp mpc` run (replans only in the first 50 ms): exit 0 when the closed
    loop stands, every promised file, a replans record consistent with the summary."""
    from cimp.cli import main

    out = tmp_path / "mpc"
    argv = ["mpc", "hyl-jump", "--scenario", "payload", "--out", str(out), "--no-gif"]
    code = main(argv + ["--replan-until", "0.05"])
    summary = json.loads((out / "summary.json").read_text())
    assert code == (0 if summary["success"] else 1)
    for name in ("trajectory.npz", "open_loop.npz", "replans.json", "mpc.png"):
        assert (out / name).is_file(), name
    assert not (out / "mpc.gif").exists()
    rec = json.loads((out / "replans.json").read_text())
    assert [r["t_start"] for r in rec["replans"]] == [0.025, 0.05][: len(rec["replans"])]
    assert rec["summary"]["replans"] == len(rec["replans"]) >= 1
    traj = np.load(out / "trajectory.npz")
    assert traj["q"].shape[0] == traj["t"].shape[0] and traj["t"][-1] > 1.25
    assert summary["scenario"]["name"] == "payload" and summary["scenario"]["magnitude"] == 0.15
    check = summary["replans"]["check"]
    assert check["checked"] == sum(r["applied"] for r in rec["replans"])
    assert "closed loop" in capsys.readouterr().out


def test_a_refused_measured_state_is_a_failed_replan_not_a_crash(mujoco, short_jump, monkeypatch):
    """A measured state the NLP refuses (``ConfigError``, e.g. a foot inside the terrain)
    keeps the previous plan, as a failed solve does, and is recorded as ``refused``."""
    from cimp.core.errors import ConfigError
    from cimp.mpc.loop import MPCOptions, run_mpc
    from cimp.planner import Planner
    from cimp.sim.simulate import SimOptions

    def refuse(self, **kw):
        raise ConfigError("task.params.initial_state", "violates the knot-0 rows gap")

    monkeypatch.setattr(Planner, "replan", refuse)
    data, hp, plan = short_jump
    res = run_mpc(
        data,
        hp.nominal_planner().model_path(),
        options=MPCOptions(replan_until=0.1),
        sim_options=SimOptions(settle=0.1),
        nominal=plan,
    )
    assert res.replans and all(r.status == "refused" and not r.applied for r in res.replans)
    assert len(res.applied) == 1  # the nominal plan only


def test_a_measured_joint_past_its_stop_is_put_back_on_its_limit():
    """MuJoCo's joint stops are soft: a measured knee 1e-5 rad past its limit becomes the
    limit itself (the replan's knot 0 is this state and the check holds knots to the
    limits), and a foot below the ground is still lifted out; joints within their limits
    are untouched."""
    from cimp.core.config import build
    from cimp.mpc.loop import measured_state

    robot = build("robots", {"kind": "hyl"}, "robot")
    terrain = build("terrains", {"kind": "flat"}, "terrain").geometry()
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    q = np.array(robot.nominal_q, float)
    knee = robot.nq - 1
    q[knee] = hi[knee] + 1e-5
    q[robot.meta.base_height_index] -= 0.01  # the foot 1 cm into the ground
    q_adm, v_adm = measured_state(robot, q, np.zeros(robot.nv), terrain)
    assert q_adm[knee] == hi[knee]
    assert np.all(q_adm >= lo) and np.all(q_adm <= hi)
    foot = robot.frame_position(q_adm, robot.contact_frames[0])
    assert -1e-9 <= foot[2] <= 1e-6
    untouched = [i for i in range(robot.nq) if i not in (knee, robot.meta.base_height_index)]
    np.testing.assert_array_equal(q_adm[untouched], q[untouched])
    np.testing.assert_array_equal(v_adm, np.zeros(robot.nv))
    # an actuated joint faster than its limit is put back on it; the base is untouched
    act = robot.actuated_v_indices
    vmax = robot.model.velocityLimit
    v = np.zeros(robot.nv)
    v[act[-1]] = -1.05 * vmax[act[-1]]
    v[act[0]] = 0.5 * vmax[act[0]]
    base = [i for i in range(robot.nv) if i not in act]
    v[base] = 3.0
    _, v_adm = measured_state(robot, robot.nominal_q, v, terrain)
    assert v_adm[act[-1]] == -vmax[act[-1]]
    assert v_adm[act[0]] == v[act[0]]
    np.testing.assert_array_equal(v_adm[base], v[base])


def _cl_result(rows, samples=8, seed=0):
    from cimp.sweep.robustness import wilson

    def rate(k, n=samples):
        return {"successes": k, "n": n, "rate": k / n, "wilson95": list(wilson(k, n))}

    return {
        "samples": samples,
        "seed": seed,
        "rows": [
            {
                "scenario": name,
                "magnitude_range": list(mag),
                "preset": "hyl-jump",
                "overrides": [],
                "open_loop": rate(o),
                "closed_loop": rate(c),
                "latency": {"median": lat},
            }
            for name, mag, o, c, lat in rows
        ],
    }


def test_compare_flags_moved_counts_and_says_which_are_beyond_the_intervals():
    from cimp.mpc.bench import compare, compare_table

    old = _cl_result(
        [("a", (1, 2), 8, 8, 0.02), ("b", (1, 2), 2, 7, 0.1), ("gone", (0, 1), 1, 1, 0.1)]
    )
    new = _cl_result(
        [("a", (1, 2), 8, 0, 0.01), ("b", (1, 3), 2, 6, 0.1), ("fresh", (0, 1), 1, 1, 0.1)]
    )
    d = compare(old, new)
    moved = {(r["scenario"], r["column"]): r for r in d["rows"]}
    assert set(moved) == {("a", "closed loop"), ("b", "closed loop")}  # unchanged counts left out
    assert moved["a", "closed loop"]["significant"]  # 8/8 -> 0/8: the intervals part
    assert not moved["b", "closed loop"]["significant"]  # 7/8 -> 6/8: within them
    assert d["only_old"] == ["gone"] and d["only_new"] == ["fresh"]
    assert any(n.startswith("b: magnitude_range") for n in d["notes"])
    assert [r["ratio"] for r in d["latency"] if r["scenario"] == "a"] == [0.5]
    text = compare_table(d)
    assert "a real change" in text and "| a | closed loop | 8/8 | 0/8 |" in text
    seeds = compare(old, _cl_result([], seed=1))
    assert seeds["notes"] == ["seed differs: 0 -> 1"] and not seeds["rows"]
    with pytest.raises(ValueError, match="not a closed-loop.json"):
        compare(old, {"rows": []})


def test_bench_compare_command_reads_files_or_folders_and_refuses_other_json(tmp_path):
    import json

    from cimp.cli import main

    a, b = tmp_path / "a", tmp_path / "b.json"
    a.mkdir()
    (a / "closed-loop.json").write_text(json.dumps(_cl_result([("x", (1, 2), 8, 8, 0.02)])))
    b.write_text(json.dumps(_cl_result([("x", (1, 2), 8, 1, 0.02)])))
    assert main(["bench", "compare", str(a), str(b)]) == 0
    (tmp_path / "other.json").write_text(json.dumps({"rows": []}))
    assert main(["bench", "compare", str(a), str(tmp_path / "other.json")]) == 2
    assert main(["bench", "compare", str(tmp_path / "missing"), str(b)]) == 2


def test_bench_table_reports_the_independent_check_of_the_applied_replans():
    from cimp.mpc.bench import table

    result = _cl_result([("a", (1, 2), 8, 8, 0.02), ("b", (1, 2), 2, 7, 0.1)])
    result["ideal"] = False
    for r, (checked, passed) in zip(result["rows"], ((10, 10), (5, 4))):
        r.update(
            unit="N",
            undisturbed_open_loop=True,
            replans=checked,
            failed_replans=0,
            iterations_median=2,
            replan_check={"checked": checked, "passed": passed},
        )
        r["latency"]["p90"] = 0.05
    assert "the exact terrain they were planned on): 14/15." in table(result).replace("\n", " ")
    for r in result["rows"]:  # a result stored before the check was recorded
        del r["replan_check"]
    assert "independent check" not in table(result)

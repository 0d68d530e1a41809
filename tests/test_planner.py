"""The contact-implicit planner end to end, judged by the independent check."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import run_preset

from cimp.analysis.check import check_plan
from cimp.core.plan import Plan


def test_jump_discovers_flight_and_lands_at_rest(jump):
    outcome, out = jump
    s = outcome.summary
    assert outcome.ok and s["status"] == "success"
    assert s["check"]["passed"]
    q = s["check"]["quantities"]
    assert q["dynamics"]["value"] <= 1e-6 and q["penetration"]["value"] <= 1e-6
    # eps plus what IPOPT's constraint tolerance (1e-8 on rows scaled by the weight) allows
    assert q["complementarity"]["value"] <= outcome.plan.eps + 1e-6
    modes = [i["mode"] for i in s["contact_sequence"]]
    assert modes == ["stance", "flight", "stance"], modes  # one jump, no second free fall
    assert s["metrics"]["apex_trunk_height"] > 0.762  # above every standing posture
    assert s["final_foothold"]["surface"] == "ground"
    plan = outcome.plan
    assert np.abs(plan.v[-1]).max() < 1e-8 and plan.contacts["foot"].force[-1, 2] == pytest.approx(
        106.555, abs=1e-3
    )
    for name in ("plan.json", "model.urdf", "summary.json", "plot.png"):
        assert (out / name).is_file()


def test_cli_check_passes_and_catches_corruption(jump, tmp_path):
    _, out = jump
    ok = subprocess.run(
        [sys.executable, "-m", "cimp.cli", "check", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ok.returncode == 0 and json.loads(ok.stdout)["passed"]
    plan = Plan.load(out)
    plan.q[20, 1] += 1e-3  # bend the hip at one knot
    plan.save(tmp_path)
    (tmp_path / "model.urdf").write_text((out / "model.urdf").read_text())
    bad = subprocess.run(
        [sys.executable, "-m", "cimp.cli", "check", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 1 and "FAIL" in bad.stdout


def test_standing_needs_the_weight(hyl):
    """Goal = the standing height: the robot stays put on lambda_n = m g and the static torques
    (with a tight eps; a loose one lets the foot hover by up to eps / lambda_n)."""
    outcome = run_preset(
        "hyl-jump",
        [
            "task.params.goal_height=0.5827148544304133",
            "task.params.N=10",
            "task.params.torque_weight=0.0",
            "recipe.params.eps=1.0e-8",
        ],
    )
    assert outcome.ok
    plan = outcome.plan
    np.testing.assert_allclose(plan.contacts["foot"].force[:, 2], 106.555, atol=1e-3)
    assert np.abs(plan.v).max() < 1e-6
    # The rail takes horizontal force, so the torques are the static ones (9.330, 27.600) N m
    # of a vertical load plus what the plan's own horizontal foot force adds: -J_x^T f_x.
    import pinocchio as pin

    data = hyl.model.createData()
    J = pin.computeFrameJacobian(
        hyl.model, data, hyl.nominal_q, hyl.model.getFrameId("foot"), pin.LOCAL_WORLD_ALIGNED
    )
    fx = plan.contacts["foot"].force[:, 0]
    expected = np.array([9.330, 27.600]) - np.outer(fx, J[0, 1:])
    np.testing.assert_allclose(plan.tau, expected, atol=2e-3)


def test_drop_reaches_ground_at_ballistic_time(hyl):
    """With the joints locked (velocity limits 0) HyL is one rigid body on the rail: dropped
    from rest 2 cm above standing, its trunk follows the backward-Euler ballistic law
    z_k = z_0 - g h^2 k (k + 1) / 2 and lands at the first knot where that law would pass
    the ground (knot 3 here; the continuous-time fall takes 2.55 knots)."""
    drop, h, g = 0.02, 0.025, 9.81
    outcome = run_preset(
        "hyl-jump",
        [
            f"task.params.drop_height={drop}",
            "task.params.goal_height=0.5827",
            "robot.params.velocity_limits={hfe: 0.0, kfe: 0.0}",
            # a tight eps: no force at a distance cushions the fall
            "recipe.params.eps=1.0e-9",
        ],
    )
    assert outcome.ok, outcome.error
    plan = outcome.plan
    z = plan.q[:, 0] - plan.q[0, 0]
    k = np.arange(plan.N + 1)
    ballistic = -g * h**2 * k * (k + 1) / 2
    touchdown = int(np.argmax(ballistic < -drop))
    assert touchdown == 3 and np.ceil(np.sqrt(2 * drop / g) / h) == touchdown
    np.testing.assert_allclose(z[:touchdown], ballistic[:touchdown], atol=1e-9)
    np.testing.assert_allclose(z[touchdown:], -drop, atol=1e-9)
    first = next(i for i in plan.contact_sequence if i.mode == "stance")
    assert first.start == touchdown and plan.contact_sequence[0].mode == "flight"


def test_too_short_horizon_is_a_config_error():
    from cimp.core.errors import ConfigError

    with pytest.raises(ConfigError) as e:
        run_preset("hyl-jump", ["task.params.N=1"])
    assert "task.params" in str(e.value) and "N >= 4" in str(e.value)


@pytest.mark.parametrize(
    "overrides, block",
    [
        (["robot.params.effort_limits={hfe: 1.0, kfe: 1.0}"], "dynamics"),
        (
            [
                "task.params.goal_height=0.9",
                "recipe.params.solver={kind: ipopt, params: {max_iter: 5}}",
            ],
            None,
        ),
    ],
)
def test_infeasible_requests_fail_with_diagnosis(tmp_path, overrides, block):
    outcome = run_preset("hyl-jump", overrides, out=tmp_path)
    assert not outcome.ok
    s = json.loads((tmp_path / "summary.json").read_text())
    d = s["diagnosis"]
    assert d["status"] != "success" and d["hint"] and d["worst_constraints"]
    if block:
        assert any(w["name"].startswith(block) for w in d["worst_constraints"])
        assert any(a["block"] == "tau" for a in d["active_bounds"])
    assert (tmp_path / "plan.json").is_file()  # the last iterate is kept
    Plan.load(tmp_path)


def test_cli_plan_exit_status_on_failure(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "cimp.cli",
            "plan",
            "hyl-jump",
            "--quiet",
            "--no-plot",
            "--set",
            "robot.params.effort_limits={hfe: 1.0, kfe: 1.0}",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 3 and "solver failed:" in r.stderr and "hint" in r.stderr
    assert (tmp_path / "plan.json").is_file()


def test_reconstructed_plan_passes_check_on_step_terrain(tmp_path):
    """Even when the single solve stays on the ground, its plan is physical against the
    exact box."""
    outcome = run_preset("hyl-step10", ["recipe={kind: single}"], out=tmp_path)
    report = check_plan(outcome.plan, tmp_path / "model.urdf")
    assert report.passed, report.table()


def test_smoothing_relaxation_with_eps_continuation_passes_check():
    outcome = run_preset(
        "hyl-jump",
        ["recipe.params.relaxation=smoothing", "recipe.params.eps=[1.0e-2, 1.0e-3, 1.0e-4]"],
    )
    assert outcome.ok and outcome.summary["check"]["passed"]
    assert [p["eps"] for p in outcome.summary["phases"]] == [1e-2, 1e-3, 1e-4]
    assert outcome.summary["metrics"]["apex_trunk_height"] > 0.762


@pytest.mark.xfail(
    strict=True,
    reason="the penalty relaxation poses no complementarity row (the force x gap and "
    "force x slip products are only penalized in the cost), so nothing bounds them by eps: "
    "its jump plans slip in stance beyond eps and fail the independent check",
)
def test_penalty_relaxation_jump_passes_check():
    outcome = run_preset("hyl-jump", ["recipe.params.relaxation=penalty"])
    assert outcome.summary["check"]["passed"]


def test_uno_solves_the_jump_to_ipopts_optimum():
    """An independent method (Uno's filter SQP) from the same standing guess reaches the same
    plan as IPOPT: same cost, flight discovered, check passed."""
    short = ["task.params.N=20", "task.params.goal_height=0.85"]
    ipopt = run_preset("hyl-jump", short)
    uno = run_preset("hyl-jump", short + ["recipe.params.solver={kind: uno}"])
    assert uno.ok and uno.summary["phases"][0]["solver"] == "uno" and uno.summary["check"]["passed"]
    assert uno.summary["flight"]
    assert uno.summary["cost"] == pytest.approx(ipopt.summary["cost"], rel=1e-5)


def test_solver_builds_in_two_threads_never_overlap():
    """casadi's symbolic layer is not thread-safe: building a solver instance holds
    BUILD_LOCK, so two workspaces built in two threads at once build one after the other
    (the solves themselves are not serialized)."""
    import threading
    import time

    from cimp.core.solver import SolverData

    inside, overlaps = [], []

    def build():
        inside.append(1)
        if len(inside) > 1:
            overlaps.append(len(inside))
        time.sleep(0.05)
        inside.pop()
        return object()

    datas = [SolverData(None) for _ in range(4)]
    threads = [threading.Thread(target=d.get, args=("k", build)) for d in datas]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not overlaps and all("k" in d.instances for d in datas)


def test_warm_starts_begin_at_no_less_than_ipopts_barrier_floor():
    """IPOPT's monotone strategy never lets the barrier fall below min(tol, compl_inf_tol)
    / (barrier_tol_factor + 1): a warm mu_init below it is raised there after a few
    iterations, which moves the iterate off its start. So warm starts begin there."""
    from cimp.core.solver import WarmStart
    from cimp.solvers.ipopt import Ipopt, barrier_floor

    loose = Ipopt(tol=1e-5, warm_dual_mu_init=1e-8)
    assert loose.ipopt_options(WarmStart.PRIMAL_DUAL)["mu_init"] == pytest.approx(1e-5 / 11)
    assert "mu_init" not in loose.ipopt_options(WarmStart.COLD)
    assert Ipopt(warm_dual_mu_init=1e-8).ipopt_options(WarmStart.PRIMAL_DUAL)["mu_init"] == 1e-8
    own = Ipopt(tol=1e-5, options={"mu_init": 1e-9})  # an explicit option is kept
    assert own.ipopt_options(WarmStart.PRIMAL_DUAL)["mu_init"] == 1e-9
    assert barrier_floor({"tol": 1e-5, "barrier_tol_factor": 4}) == pytest.approx(2e-6)
    assert barrier_floor({"tol": 1e-3}) == pytest.approx(1e-4 / 11)  # compl_inf_tol 1e-4
    assert barrier_floor({"tol": 1e-5, "mu_strategy": "adaptive"}) == 0.0


def test_a_loose_replan_from_its_own_optimum_stops_at_once():
    """At tol 1e-5 and warm_dual_mu_init 1e-8 (raised to the floor), a replan from the
    plan's own primal-dual solution converges in an iteration or two (8 when IPOPT had to
    raise the barrier itself)."""
    sets = [
        "task.params.N=20",
        "recipe.params.solver.params.tol=1.0e-5",
        "recipe.params.solver.params.warm_dual_mu_init=1.0e-8",
    ]
    from cimp.planner import Planner

    planner = Planner("hyl-jump", overrides=sets)
    planner.plan(goal_height=0.85)
    plan = planner.replan(goal_height=0.85)
    assert plan.solver[-1]["status"] == "success" and plan.solver[-1]["iterations"] <= 2


def test_speed_bench_variants_are_valid_configs_and_compile_only_where_asked():
    from cimp.bench import speed
    from cimp.core.config import load

    for name, (preset, overrides) in speed.VARIANTS.items():
        cfg = load(preset, ["task.params.N=25", *overrides])
        solver = cfg.pipeline.phases[-1].solver.config
        assert ("-compiled" in name) == bool(getattr(solver, "compile", False)), name
        eps = cfg.pipeline.phases[-1].relaxation.schedule()
        assert eps == ([3e-3, 1e-4] if name.endswith("-eps") else [1e-4]), name
    every = list(speed.VARIANTS)
    assert speed.variants_at(100, every, (25, 50)) == [
        "ipopt",
        "fatrop+polish",
        "ipopt-ldl",
        "ipopt-ldl-eps",
    ]
    assert speed.variants_at(50, every, (25, 50)) == every


def test_speed_bench_variants_and_library_series_take_turns(monkeypatch):
    """`cimp bench speed` runs the variants of one N, and the library series, run by run
    in turn (its ratios are measured side by side), and keeps each series' own results."""
    from cimp.bench import speed

    order = []

    class FakePlanner:
        def __init__(self, preset, overrides=()):
            self.name, self.recent, self.library = " ".join(overrides), [], None

        def forget(self):
            pass

        def plan(self, goal_height):
            self.recent.append(goal_height)

    monkeypatch.setattr("cimp.planner.Planner", FakePlanner)
    row = {"solve_time": 0.01, "iterations": 3, "status": "success"}
    monkeypatch.setattr(speed, "_cold", lambda p: (order.append(("cold", p.name)), row)[1])
    monkeypatch.setattr(speed, "_warm", lambda p, base: (order.append(("warm", p.name)), row)[1])
    runs = speed.bench_size(["ipopt", "ipopt-ldl"], 25, 2)
    ldl = f"task.params.N=25 {speed.LDL_SET}"
    assert order == [
        ("cold", "task.params.N=25"),
        ("cold", ldl),
        ("cold", "task.params.N=25"),
        ("cold", ldl),
        ("warm", "task.params.N=25"),
        ("warm", ldl),
        ("warm", "task.params.N=25"),
        ("warm", ldl),
    ]
    assert [(r["variant"], len(r["cold"]), len(r["warm"])) for r in runs] == [
        ("ipopt", 2, 2),
        ("ipopt-ldl", 2, 2),
    ]

    class FakeLibrary:  # series "b" skipped the goal 0.81
        def __init__(self, folder):
            goals = [0.80, 0.81, 0.82] if folder.endswith("a") else [0.80, 0.82]
            self.entries = [{"source": "cold", "task_params": {"goal_height": g}} for g in goals]
            self.meta = {"skipped": []}

    order.clear()
    monkeypatch.setattr(
        "cimp.library.build", lambda preset, grid, folder, overrides: FakeLibrary(folder)
    )

    def leave_one_out(p, lib, i):
        goal = lib.entries[i]["task_params"]["goal_height"]
        order.append((goal, p.name))
        return {**row, "goal": goal}

    monkeypatch.setattr(speed, "_leave_one_out", leave_one_out)
    out = speed.bench_libraries(
        {"a": ["x=1"], "b": ["x=2"]}, N=25, grid=(0.80, 0.82, 0.01), repeats=1
    )
    a, b = "task.params.N=25 x=1", "task.params.N=25 x=2"
    # paired by goal, not by index ("b"'s second entry is 0.82), over the goals both hold
    assert order == [(0.8, a), (0.8, b), (0.82, a), (0.82, b)]
    for key in "ab":
        assert [r["goal"] for r in out[key]["replans"]] == [0.8, 0.82]
        assert out[key]["replanned_goals"] == [0.8, 0.82]


def test_speed_bench_references_follow_the_first_ipopt_cold_solves(monkeypatch):
    """The hand-written reference (and cimp's NLP through nlpsol) is solved right after
    each of the ipopt variant's first `reference_repeats` cold solves, and no later."""
    from cimp.bench import speed

    order = []

    class FakePlanner:
        def __init__(self, preset, overrides=()):
            self.name, self.recent = " ".join(overrides), []

        def forget(self):
            pass

        def plan(self, goal_height):
            self.recent.append(goal_height)

    class FakeReference:
        def build(self, N):
            return "nlp", {"N": N}

        def solver(self, nlp):
            return "reference"

    row = {"solve_time": 0.01, "iterations": 3, "status": "success"}
    monkeypatch.setattr("cimp.planner.Planner", FakePlanner)
    monkeypatch.setattr(speed, "_cold", lambda p: (order.append(("cold", p.name)), row)[1])
    monkeypatch.setattr(speed, "_warm", lambda p, base: row)
    monkeypatch.setattr(speed, "_direct", lambda planner, reference: ("nlpsol", {}))
    monkeypatch.setattr(speed, "_timed_solve", lambda fn, args: (order.append(fn), row)[1])
    runs = speed.bench_size(
        ["ipopt", "ipopt-ldl"], 25, 3, reference=FakeReference(), reference_repeats=2
    )
    ipopt, ldl = ("cold", "task.params.N=25"), ("cold", f"task.params.N=25 {speed.LDL_SET}")
    assert order == [ipopt, "reference", "nlpsol", ldl] * 2 + [ipopt, ldl]
    assert [len(r["reference_cold"]) for r in runs] == [2, 0]
    assert [len(r["nlpsol_cold"]) for r in runs] == [2, 0]


def test_wall_bench_series_take_turns_and_stop_at_a_failure(monkeypatch):
    """`cimp plan`'s wall-time series alternate run by run after one warming round, and
    a series whose run fails is not run again (its error kept)."""
    import subprocess

    from cimp.bench import speed

    calls = []

    def run(cmd, env, capture_output, text):
        extra = cmd[cmd.index("--quiet") + 1 :]
        key = next(k for k, (e, _) in speed.WALLS.items() if len(e) == len(extra))
        calls.append(key)
        failed = key == "wall_ldl" and calls.count(key) == 2
        return subprocess.CompletedProcess(cmd, 1 if failed else 0, "", "boom" if failed else "")

    monkeypatch.setattr(subprocess, "run", run)
    out = speed.bench_wall(repeats=2)
    assert calls == ["wall", "wall_ldl", "wall_no_out", "wall", "wall_ldl", "wall_no_out"] + [
        "wall",
        "wall_no_out",
    ]
    assert [len(out[k]["times"]) for k in ("wall", "wall_ldl", "wall_no_out")] == [2, 0, 2]
    assert out["wall_ldl"]["error"] == "boom"


def test_speed_bench_refuses_bad_arguments_before_writing(tmp_path):
    """A horizon to compile that is not benchmarked, or a negative reference count, is
    refused with exit 2 before the output folder is created."""
    from cimp.cli import main

    out = tmp_path / "speed"
    assert main(["bench", "speed", "--out", str(out), "--compiled-sizes", "30"]) == 2
    assert main(["bench", "speed", "--out", str(out), "--reference-repeats", "-1"]) == 2
    assert not out.exists()


def test_speed_bench_compiles_the_default_sizes_only_where_benchmarked(monkeypatch, tmp_path):
    """Without --compiled-sizes, 25 and 50 are compiled where --sizes has them: --sizes 100
    alone runs (nothing compiled), --sizes 50 100 compiles 50."""
    import cimp.bench.speed
    from cimp.cli import main

    seen = []
    monkeypatch.setattr(cimp.bench.speed, "main", lambda out, **kw: seen.append(kw))
    assert main(["bench", "speed", "--out", str(tmp_path / "a"), "--sizes", "100"]) == 0
    assert main(["bench", "speed", "--out", str(tmp_path / "b"), "--sizes", "50", "100"]) == 0
    assert [kw["compiled_sizes"] for kw in seen] == [[], [50]]

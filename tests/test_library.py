"""Motion libraries: build, round trip, and warm replans from their entries."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cimp
from cimp.core.errors import ConfigError
from cimp.library import Library, build, parse_grid

SHORT = ["task.params.N=20"]


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    out = tmp_path_factory.mktemp("lib")
    return build("hyl-jump", {"goal_height": [0.83, 0.86]}, out, overrides=SHORT), out


def test_grid_specs_parse_inclusively_and_refuse_nonsense():
    assert parse_grid(["task.params.goal_height=0.75:0.95:0.01"])["goal_height"] == [
        pytest.approx(0.75 + 0.01 * i) for i in range(21)
    ]
    assert parse_grid(["task.params.goal_height=0.8,0.9"]) == {"goal_height": [0.8, 0.9]}
    with pytest.raises(ConfigError, match="task parameters"):
        parse_grid(["robot.params.x=1:2:1"])
    with pytest.raises(ConfigError, match="start <= stop"):
        parse_grid(["task.params.goal_height=0.9:0.8:0.01"])


def test_grid_values_in_exponent_notation_are_numbers():
    assert parse_grid(["task.params.goal_height=8e-1,9e-1"]) == {"goal_height": [0.8, 0.9]}


@pytest.mark.parametrize(
    "items, match",
    [
        (["task.params.goal_height=0.8:inf:0.01"], "not finite"),  # was an internal error
        (["task.params.goal_height=.nan,0.9"], "finite numbers"),
        (["task.params.goal_height=high,0.9"], "finite numbers"),
        (["task.params.goal_height=0.8,0.8"], "twice"),
        (["task.params.goal_height=0.8,0.9", "task.params.goal_height=0.7,0.9"], "given twice"),
        (["task.params.goal_height=0.8:90:0.0001"], "892001 values"),
        (["task.params.goal_height=0:1e12:1e-9"], "at most 10000"),  # counted, not listed
        (["task.params.goal_height=1:30"], "start:stop:step"),  # not YAML's base-60 90
        (["task.params.goal_height=0.8:0.9"], "start:stop:step"),
        (
            ["task.params.goal_height=0:0.99:0.01", "task.params.N=0:199:1"],
            "20,000 entries",
        ),
    ],
)
def test_grid_specs_that_would_mislead_or_never_end_are_refused(items, match):
    with pytest.raises(ConfigError, match=match):
        parse_grid(items)


def test_a_library_round_trips(lib):
    built, out = lib
    meta = json.loads((out / "library.json").read_text())
    assert meta["format"] == "cimp-motion-library" and meta["version"] == 1
    loaded = Library.load(out)
    assert [e["task_params"] for e in loaded.entries] == [
        {"goal_height": 0.83},
        {"goal_height": 0.86},
    ]
    assert all(e["check"] and e["status"] == "success" for e in loaded.entries)
    for k, v in built.arrays.items():
        np.testing.assert_array_equal(loaded.arrays[k], v)
    sol = loaded.solutions()[0]
    np.testing.assert_allclose(sol.q0, loaded.entries[0]["initial_state"]["q"])
    from cimp.cli import main

    assert main(["check", str(out / "plans" / "0000")]) == 0  # entries are checked plans


def test_a_replan_from_a_library_entry_converges_and_passes_the_check(lib):
    _, out = lib
    planner = cimp.Planner("hyl-jump", overrides=SHORT, library=out)
    plan = planner.replan(goal_height=0.85)
    s = plan.solver[0]
    assert s["warm_start"] == "library" and s["warm_distance"] == pytest.approx(0.01, abs=1e-9)
    assert s["status"] == "success" and s["iterations"] < 50
    assert planner.check(plan).passed
    cold = planner.plan(goal_height=0.85)
    apex = plan.metrics["apex_trunk_height"]
    assert abs(apex - cold.metrics["apex_trunk_height"]) < 0.02


def test_a_library_of_another_nlp_is_refused(lib):
    _, out = lib
    with pytest.raises(ConfigError, match="another NLP"):
        cimp.Planner("hyl-jump", overrides=["task.params.N=22"], library=out)


def test_cimp_plan_with_a_library(lib, tmp_path, capsys):
    from cimp.cli import main

    _, out = lib
    args = ["plan", "hyl-jump", "--library", str(out), "--out", str(tmp_path)]
    assert main(args + ["--set", "task.params.N=20", "--set", "task.params.goal_height=0.84"]) == 0
    text = capsys.readouterr().out
    assert "library entry" in text and "PASS" in text
    assert (tmp_path / "plan.json").is_file() and (tmp_path / "model.urdf").is_file()
    assert (tmp_path / "plot.png").is_file()
    summary = json.loads((tmp_path / "summary.json").read_text())
    m = summary["metrics"]  # the goal is met, so there is nothing to note
    assert summary["notes"] == [] and abs(m["apex_trunk_height"] - m["goal_height"]) <= 0.05
    far = tmp_path / "far"  # a goal out of reach, replanned from the 0.86 entry
    args = ["plan", "hyl-jump", "--library", str(out), "--out", str(far), "--no-plot"]
    assert main(args + ["--set", "task.params.N=20", "--set", "task.params.goal_height=2"]) == 0
    (note,) = json.loads((far / "summary.json").read_text())["notes"]
    assert note.startswith("the apex (") and f"note: {note}" in capsys.readouterr().out


def test_cimp_plan_with_a_library_writes_a_result_folder_like_cimp_plan(lib, tmp_path):
    """--out is checked before the solve (a folder cimp did not write is refused and left
    as it was) and written whole, with the sha256 list `cimp check` verifies."""
    from cimp.cli import main
    from cimp.run import verify_files

    _, out = lib
    args = ["plan", "hyl-jump", "--library", str(out), "--set", "task.params.N=20"]
    foreign = tmp_path / "thesis"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("months of work\n")
    assert main([*args, "--out", str(foreign)]) == 2
    assert [p.name for p in foreign.iterdir()] == ["thesis.tex"]
    result = tmp_path / "result"
    assert main([*args, "--out", str(result), "--no-plot"]) == 0
    files = verify_files(result)
    assert sorted(files) == ["model.urdf", "plan.json"]  # summary.json lists the others
    assert main(["check", str(result)]) == 0


def test_cimp_plan_with_a_library_leaves_the_library_alone(lib, tmp_path):
    """--out into the library, inside it or holding it is refused (the result would
    replace it), so is a motion library as the --out of a plain cimp plan, an empty --out,
    and --recipe (the replan solves the library's last phase only)."""
    import shutil

    from cimp.cli import main

    _, out = lib
    library = tmp_path / "lib"
    shutil.copytree(out, library)
    before = sorted(p.relative_to(library) for p in library.rglob("*"))
    args = ["plan", "hyl-jump", "--library", str(library), "--set", "task.params.N=20"]
    for bad in (library, library / "plans" / "0000", tmp_path):
        assert main([*args, "--out", str(bad)]) == 2, bad
    assert main([*args, "--out", ""]) == 2
    assert main([*args, "--recipe", "single", "--out", str(tmp_path / "r")]) == 2
    plain = ["plan", "hyl-jump", "--set", "task.params.N=20", "--out", str(library)]
    assert main(plain) == 2
    assert sorted(p.relative_to(library) for p in library.rglob("*")) == before
    assert Library.load(library).entries


def test_a_failed_library_replan_is_written_marked_failed(lib, tmp_path, capsys):
    """A replan that fails (here: one iteration allowed) exits 3 and still writes its last
    iterate, the summary saying so and naming the entry it started from."""
    from cimp.cli import main

    _, out = lib
    result = tmp_path / "failed"
    args = ["plan", "hyl-jump", "--library", str(out), "--out", str(result), "--no-plot"]
    sets = ["task.params.N=20", "task.params.goal_height=0.845"]
    sets.append("recipe.params.solver.params.max_iter=1")
    assert main([*args, *(a for s in sets for a in ("--set", s))]) == 3
    summary = json.loads((result / "summary.json").read_text())
    assert summary["result"] == "solve_failed" and not summary["ok"]
    assert summary["warm_start"] == "library" and "max_iter" in summary["error"]
    plan = json.loads((result / "plan.json").read_text())
    assert plan["contact_sequence"] and "apex_trunk_height" in plan["metrics"]
    assert "solver failed" in capsys.readouterr().err


def test_an_interrupted_build_leaves_the_previous_library_whole(lib, tmp_path):
    """Killed after its first entry, a rebuild into an existing library leaves that
    library as it was (the new one is written aside); a finished rebuild replaces it."""
    import os
    import shutil
    import subprocess
    import sys

    out = tmp_path / "lib"
    shutil.copytree(lib[1], out)
    before = (out / "library.json").read_text()
    cmd = [sys.executable, "-m", "cimp.cli", "library", "build", "hyl-jump", "--quiet"]
    cmd += ["--grid", "task.params.goal_height=0.84,0.85", "--set", SHORT[0], "--out", str(out)]
    env = {**os.environ, "CIMP_FAULT_AFTER": "library-entry"}
    killed = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert killed.returncode == 9, killed.stderr
    assert (out / "library.json").read_text() == before
    assert len(Library.load(out).entries) == len(lib[0].entries)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    rebuilt = Library.load(out)
    assert [e["task_params"]["goal_height"] for e in rebuilt.entries] == [0.84, 0.85]
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".lib.")]


class _FakePlanner:
    """A planner whose warm replans reach the cost its table gives for (target, source)
    goals, and whose check fails the plans it is told to."""

    parameter_names = ["goal_height"]
    robot = None

    def __init__(self, replan_costs, failing=()):
        self.replan_costs, self.failing, self.memory = replan_costs, set(failing), []

    class _Task:
        def __init__(self, params):
            self.params = params

        def start_state(self, robot):
            return np.zeros(2), np.zeros(2)

    def task_for(self, params):
        return self._Task(params)

    def forget(self):
        self.memory.clear()

    def remember(self, solution):
        self.memory.append(solution)

    def replan(self, goal_height):
        source = self.memory[-1].task_params["goal_height"]
        return _fake_plan(self.replan_costs[(goal_height, source)], tag=(goal_height, source))

    def check(self, plan):
        class Report:
            passed = plan.tag not in self.failing

        return Report()


def _fake_plan(cost, tag=None):
    class Plan:
        pass

    plan = Plan()
    plan.metrics, plan.tag = {"cost": cost}, tag
    plan.solver = [{"status": "success", "iterations": 5}]
    plan.iterate = {"x": [0.0], "lam_x": [0.0], "lam_g": [0.0], "signature": None}
    return plan


def test_refinement_keeps_a_lower_cost_checked_plan_from_a_nearest_neighbour():
    """An entry whose cold solve ended in a worse local optimum is replaced by the warm
    replan from a neighbour that reaches a lower cost and passes the check; a lower-cost
    replan that fails the check, and a replan from an entry that is not a nearest one, are
    not taken."""
    from cimp.library import _refine_sweep

    found = [
        {"params": {"goal_height": g}, "plan": _fake_plan(c), "source": "cold"}
        for g, c in ((0.80, 1.0), (0.81, 2.0), (0.82, 3.0), (0.84, 4.0))
    ]
    costs = {(a, b): 10.0 for a in (0.80, 0.81, 0.82, 0.84) for b in (0.80, 0.81, 0.82, 0.84)}
    costs[(0.81, 0.80)] = 1.5  # better: taken
    costs[(0.82, 0.81)] = 0.5  # better, but fails the check
    costs[(0.82, 0.84)] = 0.1  # better, but 0.84 is not a nearest entry of 0.82
    planner = _FakePlanner(costs, failing={(0.82, 0.81)})
    assert _refine_sweep(planner, found, range(len(found)), None) == 1
    assert found[1]["plan"].metrics["cost"] == 1.5
    assert found[1]["source"] == "warm from {'goal_height': 0.8}"
    assert [f["source"] for f in (found[0], found[2], found[3])] == ["cold"] * 3
    assert found[2]["plan"].metrics["cost"] == 3.0


def test_refined_entries_cost_no_more_than_their_cold_plans(lib):
    """Every entry keeps the cold plan's metrics, and a refined entry is no worse."""
    built, _ = lib
    for e in built.entries:
        assert e["source"] == "cold" or e["source"].startswith("warm from ")
        assert e["metrics"]["cost"] <= e["cold_metrics"]["cost"] * (1 + 1e-9)


def test_a_negative_refine_is_refused_before_anything_is_solved(tmp_path, capsys):
    from cimp.cli import main

    out = tmp_path / "lib"
    argv = ["library", "build", "hyl-jump", "--grid", "task.params.goal_height=0.84"]
    assert main([*argv, "--out", str(out), "--refine", "-1"]) == 2
    assert "--refine" in capsys.readouterr().err and not out.exists()


def test_library_info_names_each_entrys_cost_and_source(lib, capsys):
    from cimp.cli import main

    built, out = lib
    assert main(["library", "info", str(out)]) == 0
    text = capsys.readouterr().out
    for e in built.entries:
        assert f"{e['id']} {e['task_params']}" in text
        assert f"cost {e['metrics']['cost']:.6g}" in text
        if e["source"] != "cold":
            assert e["source"] in text


def _edit_json(edit):
    def damage(folder):
        meta = json.loads((folder / "library.json").read_text())
        edit(meta)
        (folder / "library.json").write_text(json.dumps(meta))

    return damage


def _edit_npz(edit):
    def damage(folder):
        with np.load(folder / "iterates.npz") as data:
            arrays = {k: np.array(data[k]) for k in data.files}
        edit(arrays)
        np.savez(folder / "iterates.npz", **arrays)

    return damage


def _truncate(folder):
    raw = (folder / "iterates.npz").read_bytes()
    (folder / "iterates.npz").write_bytes(raw[: len(raw) // 2])


DAMAGE = {
    "not-json": (lambda f: (f / "library.json").write_text("{not json"), "not valid JSON"),
    "no-task-params": (_edit_json(lambda m: m["entries"][0].pop("task_params")), "task_params"),
    "text-goal": (
        _edit_json(lambda m: m["entries"][0]["task_params"].update(goal_height="high")),
        "goal_height is not a finite number",
    ),
    "short-q": (
        _edit_json(lambda m: m["entries"][1]["initial_state"]["q"].pop()),
        "initial_state.q has shape",
    ),
    "no-nlp-size": (_edit_json(lambda m: m["nlp"].pop("nx")), "nx and ng"),
    "no-status": (_edit_json(lambda m: m["entries"][0].pop("status")), "status and iteration"),
    "listed-metrics": (
        _edit_json(lambda m: m["entries"][1].update(metrics=[1, 2])),
        "metrics is not a dict",
    ),
    "truncated-npz": (_truncate, "iterates.npz cannot be read"),
    "missing-npz": (lambda f: (f / "iterates.npz").unlink(), "iterates.npz is missing"),
    "nan-iterate": (
        _edit_npz(lambda a: a.update(x_0000=a["x_0000"] * np.nan)),
        "x_0000 holds a number that is not finite",
    ),
    "short-iterate": (_edit_npz(lambda a: a.update(lam_g_0001=a["lam_g_0001"][:3])), "lam_g_0001"),
    "missing-iterate": (_edit_npz(lambda a: a.pop("lam_x_0000")), "no lam_x_0000"),
}


@pytest.mark.parametrize("damage", DAMAGE, ids=str)
def test_a_damaged_library_is_refused_in_one_line(lib, tmp_path, damage):
    """A library edited by hand or cut short is refused when it is loaded (exit 2 from
    the command line), naming what is wrong, instead of an internal error or a solve
    started from a damaged iterate."""
    import shutil

    _, out = lib
    folder = tmp_path / "damaged"
    shutil.copytree(out, folder)
    edit, match = DAMAGE[damage]
    edit(folder)
    with pytest.raises(ConfigError, match="is damaged") as err:
        Library.load(folder)
    assert match in str(err.value)


def test_a_library_of_another_robot_s_state_size_is_refused(lib):
    """validate_for compares the entries' initial states with the robot's nq and nv."""
    built, _ = lib
    planner = cimp.Planner("hyl-jump", overrides=SHORT)
    built.validate_for(planner)  # the states as stored: accepted
    meta = json.loads(json.dumps(built.meta))
    for e in meta["entries"]:
        e["initial_state"]["q"] = e["initial_state"]["q"] + [0.0]
    with pytest.raises(ConfigError, match="nq = 3"):
        Library(meta, built.arrays, built.path).validate_for(planner)

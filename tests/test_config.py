"""Registry, config validation and the error messages users see."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from cimp.core import registry
from cimp.core.config import apply_overrides, json_schema, load, load_raw, parse
from cimp.core.errors import ConfigError, PluginNotFoundError


def test_builtins_registered_in_every_group():
    for group, name in [
        ("robots", "hyl"),
        ("dynamics", "full"),
        ("dynamics", "centroidal"),
        ("terrains", "step"),
        ("contacts", "complementarity"),
        ("relaxations", "scholtes"),
        ("relaxations", "penalty"),
        ("relaxations", "smoothing"),
        ("transcriptions", "backward_euler"),
        ("solvers", "ipopt"),
        ("solvers", "sqpmethod"),
        ("warmstarts", "same_structure"),
        ("recipes", "single"),
        ("recipes", "hierarchical"),
        ("tasks", "jump"),
    ]:
        assert name in registry.names(group), (group, name)
        assert registry.resolve(group, name).group == group


def test_unknown_kind_lists_choices():
    with pytest.raises(PluginNotFoundError) as e:
        registry.resolve("solvers", "ipopf", location="pipeline[0].solver.kind")
    msg = str(e.value)
    assert (
        "pipeline[0].solver.kind" in msg
        and "'ipopf'" in msg
        and "ipopt" in msg
        and "sqpmethod" in msg
    )


def test_class_passes_through_resolve():
    from cimp.solvers.ipopt import Ipopt

    assert registry.resolve("solvers", Ipopt) is Ipopt


def test_typo_in_params_names_key_and_valid_keys():
    with pytest.raises(ConfigError) as e:
        parse({"task": {"kind": "jump", "params": {"goal_hieght": 0.8}}})
    msg = str(e.value)
    assert "task.params.goal_hieght" in msg and "unknown key" in msg and "goal_height" in msg


def test_typo_in_top_level_key():
    with pytest.raises(ConfigError) as e:
        parse({"terain": {"kind": "flat"}})
    assert "terain" in str(e.value) and "terrain" in str(e.value)


def test_unknown_kind_in_pipeline_phase():
    with pytest.raises(ConfigError) as e:
        parse({"pipeline": [{"name": "a", "solver": {"kind": "ipopf"}}]})
    assert "pipeline[0].solver.kind" in str(e.value) and "ipopt" in str(e.value)


def test_goal_as_string_is_rejected_with_location():
    with pytest.raises(ConfigError) as e:
        load("hyl-jump", ["task.params.goal_height=high"])
    assert "task.params.goal_height" in str(e.value) and "'high'" in str(e.value)


def test_bad_override_key_lists_valid_keys():
    with pytest.raises(ConfigError) as e:
        apply_overrides(load_raw("hyl-jump"), ["tsk.params.goal_height=0.8"])
    assert "tsk" in str(e.value) and "task" in str(e.value)


def test_unknown_preset_lists_presets():
    with pytest.raises(ConfigError) as e:
        load("hyl-jmp")
    assert "hyl-jump" in str(e.value)


def test_recipe_and_pipeline_are_exclusive():
    with pytest.raises(ConfigError, match="either a recipe or a pipeline"):
        parse({"recipe": {"kind": "single"}, "pipeline": [{"name": "x"}]})


def test_yaml_and_toml_load_the_same(tmp_path):
    (tmp_path / "a.yaml").write_text("task:\n  kind: jump\n  params: {goal_height: 0.9, N: 20}\n")
    (tmp_path / "a.toml").write_text(
        '[task]\nkind = "jump"\n[task.params]\ngoal_height = 0.9\nN = 20\n'
    )
    assert load(tmp_path / "a.yaml") == load(tmp_path / "a.toml")


def test_overrides_reach_params():
    cfg = load("hyl-step10", ["terrain.params.height=0.15", "terrain.params.edge_x=0.2"])
    assert (
        cfg.config.terrain.params["height"] == 0.15 and cfg.config.terrain.params["edge_x"] == 0.2
    )
    assert (
        cfg.terrain.config.height == 0.15 and cfg.terrain.config.edge_x == 0.2
    )  # built once, from them


def test_schema_exports_components():
    schema = json_schema()
    assert {"robot", "terrain", "task", "recipe", "pipeline"} <= set(schema["properties"])


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "cimp.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_cli_plugins_lists_builtins_with_distribution():
    r = _cli("plugins", "--json")
    assert r.returncode == 0
    rows = json.loads(r.stdout)
    solvers = {row["name"]: row for row in rows if row["group"] == "solvers"}
    assert {"ipopt", "sqpmethod"} <= set(solvers) and solvers["ipopt"]["available"] == "yes"
    assert all(
        row["distribution"].startswith("cimp") for row in rows if row["name"] in ("hyl", "ipopt")
    )


def test_cli_unknown_preset_fails_cleanly():
    r = _cli("plan", "no-such-preset", "--quiet")
    assert r.returncode == 2 and "hyl-jump" in r.stderr and "Traceback" not in r.stderr


def test_overrides_index_pipeline_phases():
    cfg = load("hyl-jump-polish", ["pipeline.1.solver.params.max_iter=7"])
    assert cfg.config.pipeline[1].solver.params["max_iter"] == 7
    assert cfg.pipeline.phases[1].solver.config.max_iter == 7
    with pytest.raises(ConfigError, match="not an index of a list of 2"):
        load("hyl-jump-polish", ["pipeline.5.solver.kind=ipopt"])


def test_an_override_into_a_defaulted_component_starts_from_its_default():
    """``recipe.params.solver.params.tol`` sets the tol of the recipe's default solver
    (IPOPT), and ``pipeline.k.solver.params...`` that of a phase that leaves its solver at
    the default; neither needs the ``kind`` set first."""
    cfg = load("hyl-jump", ["recipe.params.solver.params.tol=1.0e-5"])
    assert cfg.config.recipe.params["solver"] == {"kind": "ipopt", "params": {"tol": 1e-5}}
    assert cfg.pipeline.phases[0].solver.config.tol == 1e-5
    cfg = load("hyl-step10", ["recipe.params.solver.params.linear_solver=ldl"])
    assert {p.solver.config.linear_solver for p in cfg.pipeline.phases} == {"ldl"}
    cfg = load("hyl-three-phase", ["pipeline.1.solver.params.max_iter=7"])
    assert cfg.config.pipeline[1].solver.kind == "ipopt"
    assert cfg.pipeline.phases[1].solver.config.max_iter == 7
    assert cfg.pipeline.phases[0].solver.config.max_iter == 1000  # the others untouched
    # a typo still fails, naming the phase's keys
    with pytest.raises(ConfigError, match="unknown key 'solvr'.*solver"):
        load("hyl-three-phase", ["pipeline.1.solvr.params.max_iter=7"])
    # a parameter that is not a component spec starts empty, as before
    with pytest.raises(ConfigError, match="recipe.params.eps"):
        load("hyl-jump", ["recipe.params.eps.x=1"])


def test_strict_yaml_allows_merge_keys_and_equal_keys_in_different_mappings():
    from cimp.core.config import parse_yaml

    text = "base: &b {kind: jump}\ntask:\n  <<: *b\n  kind: jump\nterrain: {kind: flat}\n"
    assert parse_yaml(text, "x")["task"] == {"kind": "jump"}
    assert parse_yaml("a: 1\nb: {a: 1}\n", "x") == {"a": 1, "b": {"a": 1}}
    with pytest.raises(
        ConfigError, match=r"x:2:1: invalid YAML: duplicate key 'a' \(first at line 1"
    ):
        parse_yaml("a: 1\na: 2\n", "x")


def test_yaml_reads_numbers_and_booleans_as_yaml_1_2():
    """PyYAML alone reads YAML 1.1: 1e-3 as text, 1:30 as 90, 012 as 10, yes as True."""
    import math

    from cimp.core.config import parse_yaml
    from cimp.sweep.grid import parse_axis

    cases = {
        "1e-3": 0.001,
        "+1.5e3": 1500.0,
        "-2E2": -200.0,
        ".5": 0.5,
        "1.": 1.0,
        "012": 12,
        "0o17": 15,
        "0x1f": 31,
        "-.Inf": -math.inf,
        "True": True,
        "FALSE": False,
        "1:30": "1:30",
        "1_000": "1_000",
        "yes": "yes",
        "on": "on",
        "NO": "NO",
        "'1e-3'": "1e-3",
        "2026-12-21": "2026-12-21",
        "=": "=",
        "~": None,
    }
    for text, want in cases.items():
        got = parse_yaml(text, "x")
        assert got == want and type(got) is type(want), (text, got)
    assert math.isnan(parse_yaml(".NaN", "x"))
    assert parse_yaml("{a: 1e-3, b: [2e2, yes]}", "x") == {"a": 0.001, "b": [200.0, "yes"]}
    for text in ("!!int 1:30", "!!float abc", "!!bool yes"):
        with pytest.raises(ConfigError, match=r"x:1:1: invalid YAML: .* is not a YAML 1.2"):
            parse_yaml(text, "x")
    for text in ("1" * 5000, "0x" + "f" * 5000, "9223372036854775808"):
        with pytest.raises(ConfigError, match="does not fit in 64 bits"):
            parse_yaml(text, "x")
    assert parse_yaml("-9223372036854775807", "x") == -(2**63 - 1)
    for tag in ("timestamp 2026-12-21", "binary aGk=", "set {a}"):
        with pytest.raises(ConfigError, match="is not YAML 1.2 core"):
            parse_yaml(f"!!{tag}", "x")
    # in configs, --set and --grid alike
    cfg = load("hyl-jump", ["task.params.goal_height=8.5e-1"])
    assert cfg.task.config.goal_height == 0.85
    with pytest.raises(ConfigError, match="goal_height"):
        load("hyl-jump", ["task.params.goal_height=1:30"])  # text, not the integer 90
    axis = parse_axis("task.params.x=1e-3,'1e-3',yes")
    assert axis.values == (0.001, "1e-3", "yes")
    # written back so that they read the same again, at any depth
    assert [parse_yaml(o.split("=", 1)[1], "x") for o in axis.overrides()] == list(axis.values)
    from cimp.sweep.grid import Axis

    nested = {"a": "1e-3", "b": [1e-3, "09", None, True], 1: "x"}
    for value in (["1e-3"], nested, "09", math.inf, -math.inf, [math.inf, "1e-3"]):
        (override,) = Axis("k", (value,)).overrides()
        assert parse_yaml(override.split("=", 1)[1], "x") == value, override


def test_every_component_float_is_finite():
    from cimp.contacts.relaxations import Scholtes
    from cimp.core.component import Params

    class P(Params):
        x: float = 0.0
        xs: list[float] = []

    for bad in ({"x": float("inf")}, {"x": float("nan")}, {"xs": [1.0, float("-inf")]}):
        with pytest.raises(Exception, match="finite"):
            P(**bad)
    assert Scholtes(eps=[1e-2, 1e-4]).schedule() == [1e-2, 1e-4]
    assert Scholtes(eps="1e-3").schedule() == [1e-3]  # text from a Python caller
    for bad in ([], 0, -1e-4, float("inf"), [1e-2, float("nan")], True):
        with pytest.raises(ConfigError, match="finite number > 0"):
            Scholtes(eps=bad)


def test_nlp_size_is_estimated_before_building():
    from cimp.core.config import estimate_variables

    s = load("hyl-jump", ["task.params.N=20"])
    phase = s.pipeline.phases[0]
    total, per = estimate_variables(s.robot, s.terrain, phase.dynamics, 20)
    prob, _, _, _ = phase.problem(s.robot, s.task, s.terrain, phase.create_data())
    assert (total, per) == (prob.nlp.nx, 10)
    with pytest.raises(ConfigError, match="task.params.N: .* above the limit of 50,000"):
        load("hyl-jump", ["task.params.N=5000"])

"""The architecture holds: interfaces enforce their contracts, the layering is what the
docs draw, entry points read off the tree, and a reused NLP takes its parameters from
the task alone."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "cimp"


# -- abstract bases ----------------------------------------------------------------------
def _interfaces():
    from cimp.core.contact import ContactModel
    from cimp.core.dynamics import DynamicsModel
    from cimp.core.recipe import Recipe
    from cimp.core.relaxation import Relaxation
    from cimp.core.robot import Robot
    from cimp.core.solver import Solver
    from cimp.core.task import Task
    from cimp.core.terrain import Terrain
    from cimp.core.transcription import Problem, Transcription
    from cimp.core.warmstart import WarmStartMap

    return [
        Task,
        DynamicsModel,
        Relaxation,
        Solver,
        WarmStartMap,
        ContactModel,
        Terrain,
        Transcription,
        Recipe,
        Robot,
        Problem,
    ]


@pytest.mark.parametrize("base", _interfaces(), ids=lambda c: c.__name__)
def test_a_plugin_missing_an_abstract_method_cannot_be_instantiated(base):
    """Each interface names abstract methods, and a subclass that leaves them out fails at
    instantiation with TypeError (not later, silently)."""
    assert base.__abstractmethods__, f"{base.__name__} declares no abstract method"
    incomplete = type(f"Incomplete{base.__name__}", (base,), {})
    with pytest.raises(TypeError, match="abstract"):
        incomplete()


def test_a_task_without_add_to_is_refused():
    from cimp.core.task import Task

    class NoCost(Task):
        def initial_state(self, robot):
            return robot.nominal_q, np.zeros(robot.nv)

    with pytest.raises(TypeError, match="add_to"):
        NoCost()


# -- entry points and layering -----------------------------------------------------------
def _entry_points() -> dict[str, dict[str, str]]:
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return {g: t for g, t in data["project"]["entry-points"].items() if g.startswith("cimp.")}


def test_no_entry_point_targets_core():
    targets = [v for table in _entry_points().values() for v in table.values()]
    assert targets and not [t for t in targets if t.startswith("cimp.core")]


def test_every_builtin_lives_in_the_package_of_its_concept():
    """The entry-point table can be read off the tree: each group's built-ins live in the
    package named for the concept (relaxations and terrains with the contacts, the
    ``lift`` warm start with the kinematic baselines that make it)."""
    home = {
        "robots": "cimp.robots",
        "dynamics": "cimp.dynamics",
        "contacts": "cimp.contacts",
        "relaxations": "cimp.contacts",
        "terrains": "cimp.contacts",
        "transcriptions": "cimp.transcriptions",
        "solvers": "cimp.solvers",
        "warmstarts": ("cimp.warmstarts", "cimp.baseline.lift"),
        "recipes": "cimp.recipes",
        "tasks": "cimp.tasks",
    }
    for group, table in _entry_points().items():
        for name, target in table.items():
            assert target.startswith(home[group.removeprefix("cimp.")]), (
                f"{group}.{name} -> {target}"
            )


def _imports(path: Path) -> set[str]:
    """The cimp modules a source file imports (anywhere in it, lazily or not)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return {m for m in out if m == "cimp" or m.startswith("cimp.") or m == "casadi"}


#: package -> the cimp packages it may import (besides itself)
LAYERS = {
    "cimp.core": set(),
    "cimp.dynamics": {"cimp.core"},
    "cimp.contacts": {"cimp.core"},
    "cimp.solvers": {"cimp.core"},
    "cimp.robots": {"cimp.core"},
    "cimp.transcriptions": {"cimp.core"},
    "cimp.tasks": {"cimp.core"},
    "cimp.recipes": {"cimp.core"},
    "cimp.warmstarts": {"cimp.core", "cimp.dynamics.numeric"},
    "cimp.analysis": {"cimp.core", "cimp.dynamics.numeric"},
}


def _package_of(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else module


def test_import_layering():
    """core imports no implementation package; dynamics knows nothing of contacts; solvers
    know nothing of robots; nothing imports the command line."""
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        own = _package_of(module)
        for imp in _imports(path) - {"casadi"}:
            if imp == "cimp.cli" and module != "cimp.cli":
                bad.append(f"{module} imports the command line")
            if own not in LAYERS or _package_of(imp) == own:
                continue
            allowed = LAYERS[own]
            if not any(imp == a or imp.startswith(a + ".") for a in allowed):
                bad.append(f"{module} imports {imp}")
    assert not bad, "layering violations:\n" + "\n".join(bad)


def test_the_check_shares_nothing_with_casadi():
    """The independent check and the numeric geometry it uses import no casadi at all."""
    for rel in ("analysis/check.py", "core/geometry.py", "dynamics/numeric.py"):
        assert "casadi" not in _imports(PACKAGE / rel), rel
        assert not any(
            m.startswith(("cimp.dynamics.spatial", "cimp.dynamics.symbolic"))
            for m in _imports(PACKAGE / rel)
        ), rel


# -- parameters have one source of truth ----------------------------------------------------
def test_resolving_a_reused_problem_at_a_new_goal_equals_a_fresh_build():
    """A pipeline workspace built at goal 0.85 and re-run at 0.80 (no parameter repeated
    anywhere) gives the plan a fresh build at 0.80 gives."""
    from cimp.core.config import load

    short = ["task.params.N=30"]
    first = load("hyl-jump", short + ["task.params.goal_height=0.85"])
    data = first.pipeline.create_data()
    first.pipeline.run(first.robot, first.task, first.terrain, data=data)
    again = load("hyl-jump", short + ["task.params.goal_height=0.80"])
    reused = first.pipeline.run(again.robot, again.task, again.terrain, data=data).plan
    assert len(data.phases[0]) == 1  # one NLP, reused
    fresh = again.pipeline.run(again.robot, again.task, again.terrain).plan
    np.testing.assert_allclose(reused.q, fresh.q, atol=1e-7)
    np.testing.assert_allclose(reused.tau, fresh.tau, atol=1e-5)
    assert reused.task["params"]["goal_height"] == 0.80
    assert reused.metrics["cost"] == pytest.approx(fresh.metrics["cost"], rel=1e-8)


def test_an_nlp_parameter_without_a_value_is_refused():
    from cimp.core.nlp import NLPBuilder

    b = NLPBuilder()
    x = b.variable("x", 1)
    g = b.parameter("goal")
    b.cost("c", (x - g) ** 2)
    nlp = b.build()
    with pytest.raises(ValueError, match="goal"):
        nlp.params()
    assert nlp.params({"goal": 0.3}).tolist() == [0.3]


def test_components_hold_no_hidden_state_after_a_run():
    """Running a pipeline leaves its components as they were: what it built is in the
    workspace only."""
    from cimp.core.config import load

    setup = load("hyl-jump", ["task.params.N=30"])
    comps = [setup.robot, setup.task, setup.terrain]
    for phase in setup.pipeline.phases:
        comps += [
            phase.dynamics,
            phase.contact,
            phase.relaxation,
            phase.transcription,
            phase.solver,
            phase.warmstart,
        ]
    before = [set(vars(c)) for c in comps]
    setup.pipeline.run(setup.robot, setup.task, setup.terrain)
    # derived robot data (model, metadata, nominal posture) are pure functions of its config
    derived = {"meta", "model", "nominal_q", "actuation"}
    after = [set(vars(c)) - derived for c in comps]
    assert [a - b for a, b in zip(after, before)] == [set()] * len(comps)

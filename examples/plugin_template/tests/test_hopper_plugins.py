"""cimp's conformance suite on the template's plugins, resolved through the entry points."""

from __future__ import annotations

import pytest

from cimp.core import registry
from cimp.core.config import build
from cimp.testing import (
    check_contact_model,
    check_dynamics_model,
    check_relaxation,
    check_robot,
    check_solver,
)


@pytest.fixture(scope="module")
def hopper():
    return build("robots", {"kind": "hopper"}, "robot")


def test_plugins_are_registered_by_entry_points():
    for group, name, cls in (
        ("robots", "hopper", "Hopper"),
        ("relaxations", "fb_inequality", "FBInequality"),
        ("solvers", "sleqp", "Sleqp"),
        ("tasks", "hop", "HopTask"),
    ):
        entry = {e.name: e for e in registry.entries(group)}[name]
        assert entry.distribution == "cimp-hopper"
        assert registry.resolve(group, name).__name__ == cls


def test_hopper_robot(hopper):
    errors = check_robot(hopper)
    assert max(errors.values()) < 1e-9
    s = hopper.summary()
    assert s["joint_names"] == ["base_x", "base_z", "base_pitch", "hip", "leg"]
    assert s["mass"] == pytest.approx(11.0, abs=1e-12)
    assert s["nominal_trunk_height"] == pytest.approx(0.5, abs=1e-12)
    from cimp.tasks.jump import max_stance_trunk_height

    assert max_stance_trunk_height(hopper) == pytest.approx(0.7, abs=1e-9)


@pytest.mark.parametrize("kind", ["full", "centroidal"])
def test_dynamics_models_on_the_hopper(hopper, kind):
    out = check_dynamics_model(build("dynamics", {"kind": kind}, "dynamics"), hopper)
    assert out["rest_residual"] is not None and out["rest_residual"] < 1e-9


@pytest.mark.parametrize(
    "terrain", [{"kind": "flat"}, {"kind": "step", "params": {"height": 0.2, "edge_x": 0.15}}]
)
def test_contact_model_on_the_hopper(hopper, terrain):
    relaxation = build("relaxations", {"kind": "fb_inequality"}, "relaxation")
    check_contact_model(
        build("contacts", {"kind": "complementarity"}, "contact"),
        hopper,
        build("terrains", terrain, "terrain"),
        relaxation=relaxation,
    )


def test_fb_inequality_relaxation():
    out = check_relaxation(
        build(
            "relaxations",
            {"kind": "fb_inequality", "params": {"eps": [1.0e-3, 1.0e-4]}},
            "relaxation",
        )
    )
    assert out == {"pair_rows": 1, "product_rows": 2, "schedule": [1.0e-3, 1.0e-4]}


def test_uno_resolves_to_cimps_core_solver():
    """The template no longer registers ``uno``: ``kind: uno`` is cimp's built-in Uno."""
    entries = [e for e in registry.entries("solvers") if e.name == "uno"]
    assert [e.distribution for e in entries] == ["cimp"]


@pytest.mark.parametrize("cold_trust_region", ["Narrow", "Wide"])
def test_sleqp_solver(cold_trust_region):
    out = check_solver(
        build(
            "solvers",
            {"kind": "sleqp", "params": {"cold_trust_region": cold_trust_region}},
            "solver",
        )
    )
    # SLEQP re-estimates the multipliers itself; from the solution it stops at once.
    assert out["warm_iterations"] * 4 <= out["rosenbrock_iterations"]
    assert out["infeasible_status"] == "infeasible"


def test_sleqp_status_map():
    from cimp.core.solver import Status
    from cimp_hopper.solvers import _status

    assert _status("optimal", 0.0, 1e-8) is Status.SUCCESS
    assert _status("iteration limit", 0.0, 1e-8) is Status.MAX_ITER
    assert _status("time limit", 1.0, 1e-8) is Status.MAX_ITER
    assert _status("infeasible", 1.0, 1e-8) is Status.INFEASIBLE
    assert _status("deadpoint", 1.0, 1e-8) is Status.INFEASIBLE
    assert _status("deadpoint", 1e-10, 1e-8) is Status.ERROR
    assert _status("unbounded", 0.0, 1e-8) is Status.ERROR


def test_sleqp_rejects_unknown_config_fields():
    from cimp.core.errors import ConfigError

    with pytest.raises(ConfigError, match="max_iterations"):
        build("solvers", {"kind": "sleqp", "params": {"max_iterations": 10}}, "solver")


def test_misspelled_solver_kind_lists_the_templates_solver_too():
    from cimp.core.config import parse
    from cimp.core.errors import ConfigError

    with pytest.raises(ConfigError) as e:
        parse(
            {
                "robot": {"kind": "hopper"},
                "pipeline": [{"name": "full", "solver": {"kind": "ipopf"}}],
            }
        )
    msg = str(e.value)
    assert "pipeline[0].solver.kind" in msg and "'ipopf'" in msg
    assert all(name in msg for name in ("ipopt", "uno", "sqpmethod", "sleqp"))


def test_cli_plugins_lists_the_template_under_its_distribution():
    import json
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-m", "cimp.cli", "plugins", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    rows = {(row["group"], row["name"]): row["distribution"] for row in json.loads(r.stdout)}
    for key in (
        ("robots", "hopper"),
        ("relaxations", "fb_inequality"),
        ("solvers", "sleqp"),
        ("tasks", "hop"),
    ):
        assert rows[key] == "cimp-hopper", key
    assert rows[("solvers", "uno")] == "cimp"

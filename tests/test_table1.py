"""``cimp bench table1``'s cells: the recipe each one plans with, and one real cell."""

from __future__ import annotations

import pytest

from cimp.bench.table1 import Setting, cell, recipe_override
from cimp.core.config import load


@pytest.mark.parametrize(
    "recipe, linear_solver, frame",
    [
        ("single", "mumps", "surface"),
        ("hierarchical", "ldl", "vertical"),
        ("discovery", "mumps", "vertical"),
        ("discovery", "ldl", "surface"),
    ],
)
def test_a_cell_plans_with_the_recipe_its_options_name(recipe, linear_solver, frame):
    """IPOPT's linear solver reaches every phase; the ramp's force frame only discovery's
    exploring phase (``hierarchical``'s relaxed step keeps its own frame), and the
    defaults add nothing."""
    setting = Setting(linear_solver, frame, 1.0e-6 if linear_solver == "ldl" else None)
    cfg = load("hyl-step10", [recipe_override(recipe, setting)])
    assert cfg.config.recipe.kind == recipe
    assert {p.solver.config.linear_solver for p in cfg.pipeline.phases} == {linear_solver}
    mu = {p.solver.config.warm_mu_init for p in cfg.pipeline.phases}
    assert mu == {1.0e-6 if linear_solver == "ldl" else 1.0e-4}
    relaxed = [p.terrain for p in cfg.pipeline.phases if p.terrain is not None]
    expected = frame if recipe == "discovery" else "surface"
    assert [t.config.force_frame for t in relaxed] == [expected] * len(relaxed)
    assert relaxed or recipe == "single"
    assert recipe_override("single") == "recipe={kind: single}"


def test_a_discovery_cell_with_the_vertical_frame_ends_on_the_step_top():
    row = cell("step10", "discovery", 0.805, 1, Setting())
    assert row["ok"] and row["check"] and row["final_surface"] == "box0.top"
    assert len(row["iterations"]) == 2  # centroidal exploration, then the full phase


def test_table1_refuses_a_warm_mu_init_that_is_not_a_positive_number(tmp_path, capsys):
    from cimp.cli import main

    for bad in ("0", "-1e-6", "nan", "small"):
        with pytest.raises(SystemExit) as exc:
            main(["bench", "table1", "--out", str(tmp_path / "t"), "--warm-mu-init", bad])
        assert exc.value.code == 2
        assert "--warm-mu-init" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()

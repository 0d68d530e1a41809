"""The fatrop solver plugin and the stage-wise layout of the backward-Euler transcription."""

from __future__ import annotations

import numpy as np
import pytest

from cimp.core.config import load
from cimp.solvers.fatrop import Fatrop, _stage_order
from cimp.testing import check_solver

SHORT = ["task.params.N=20"]


def _pipeline(phases):
    return SHORT + ["recipe=null", f"pipeline={phases}"]


STAGEWISE = "{kind: backward_euler, params: {layout: stagewise}}"


def test_fatrop_passes_the_solver_conformance_suite():
    out = check_solver(Fatrop(tol=1.0e-9, constr_viol_tol=1.0e-9))
    assert out["rosenbrock_error"] < 1e-6 and out["warm_iterations"] <= out["rosenbrock_iterations"]


def test_fatrop_is_a_registered_solver():
    from cimp.core import registry

    assert registry.resolve("solvers", "fatrop", location="solver.kind") is Fatrop


@pytest.fixture(scope="module")
def stagewise():
    s = load("hyl-jump", _pipeline(f"[{{name: full, transcription: {STAGEWISE}}}]"))
    phase = s.pipeline.phases[0]
    data = phase.create_data()
    prob = phase.problem(s.robot, s.task, s.terrain, data)[0]
    return s, prob


def test_the_stagewise_layout_has_a_valid_stage_structure(stagewise):
    import casadi as ca

    _, prob = stagewise
    nlp = prob.nlp
    perm, gperm, dims = _stage_order(nlp)
    assert sorted(perm) == list(range(nlp.nx)) and sorted(gperm) == list(range(nlp.ng))
    assert len(nlp.stages) == prob.N + 1 and dims["nx"] == [6] * (prob.N + 1)  # q, v
    assert dims["nu"][-1] == 0 and dims["ng"][-1] == 0  # the last stage holds x_N only
    J = ca.Function("J", [nlp.x, nlp.p], [ca.jacobian(nlp.g[gperm], nlp.x[perm])])
    sp = J.sparsity_out(0)
    rows, cols = np.array(sp.get_triplet())
    # every row depends only on its own stage's variables and, for the links, on the next
    # stage's states (through an identity)
    col_stage = np.repeat(np.arange(len(nlp.stages)), np.add(dims["nx"], dims["nu"]))
    row_stage = np.repeat(
        np.arange(len(nlp.stages)), [len(s["link"]) + len(s["path"]) for s in nlp.stages]
    )
    assert np.all((col_stage[cols] == row_stage[rows]) | (col_stage[cols] == row_stage[rows] + 1))


def test_the_stagewise_layout_gives_the_block_layouts_plan(stagewise):

    s, _ = stagewise
    plan = s.pipeline.run(s.robot, s.task, s.terrain).plan
    ref_setup = load("hyl-jump", SHORT)
    ref = ref_setup.pipeline.run(ref_setup.robot, ref_setup.task, ref_setup.terrain).plan
    np.testing.assert_allclose(plan.q, ref.q, atol=1e-4)
    assert plan.metrics["cost"] == pytest.approx(ref.metrics["cost"], rel=1e-5)


def test_fatrop_solves_the_hyl_jump_on_the_stagewise_layout():
    """fatrop converges on the HyL jump (it crept at a cost twice IPOPT's while the NLP
    kept the constant knot-0 kinematics rows: a singular KKT matrix), to IPOPT's optimum
    within its tolerance 1e-4."""
    s = load(
        "hyl-jump",
        _pipeline(
            f"[{{name: full, transcription: {STAGEWISE}, "
            "solver: {kind: fatrop, params: {max_iter: 300}}}]"
        ),
    )
    plan = s.pipeline.run(s.robot, s.task, s.terrain).plan
    assert plan.solver[0]["status"] == "success"
    ref_setup = load("hyl-jump", SHORT)
    ref = ref_setup.pipeline.run(ref_setup.robot, ref_setup.task, ref_setup.terrain).plan
    assert plan.metrics["cost"] == pytest.approx(ref.metrics["cost"], rel=5e-3)


def test_the_fatrop_preset_polishes_to_a_checked_plan_with_ipopts_cost(tmp_path):
    """``hyl-jump-fatrop``: fatrop, then a few warm IPOPT iterations to the check's
    tolerances; the plan passes the check at the cost of IPOPT alone."""
    from conftest import run_preset

    outcome = run_preset("hyl-jump-fatrop", SHORT, out=tmp_path)
    assert outcome.ok, outcome.error
    phases = outcome.summary["phases"]
    assert [p["phase"] for p in phases] == ["fatrop", "polish"]
    assert phases[1]["iterations"] <= 30
    ref_setup = load("hyl-jump", SHORT)
    ref = ref_setup.pipeline.run(ref_setup.robot, ref_setup.task, ref_setup.terrain).plan
    assert outcome.summary["cost"] == pytest.approx(ref.metrics["cost"], rel=1e-6)

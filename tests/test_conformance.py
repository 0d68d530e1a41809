"""cimp.testing's conformance checks on every built-in plugin, and on broken ones."""

from __future__ import annotations

import dataclasses

import numpy as np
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

TERRAINS = {
    "flat": {},
    "step": {"height": 0.10, "edge_x": 0.125},
    "boxes": {"boxes": [{"min": [0.2, -0.5, 0.0], "max": [0.5, 0.5, 0.12]}]},
    "smooth_step": {"height": 0.10, "edge_x": 0.125, "smoothing": 0.02},
}


def builtin(group: str) -> list[str]:
    """Names of the plugins of ``group`` that cimp itself registers."""
    return [e.name for e in registry.entries(group) if e.distribution.split(" ")[0] == "cimp"]


def test_every_builtin_terrain_is_covered():
    assert sorted(builtin("terrains")) == sorted(TERRAINS)


@pytest.mark.parametrize("kind", builtin("robots"))
def test_builtin_robots(kind):
    from cimp.robots.hyl import HERE

    params = (
        {"urdf": str(HERE / "hyl.urdf"), "metadata": str(HERE / "hyl.yaml")}
        if kind == "urdf"
        else {}
    )
    errors = check_robot(build("robots", {"kind": kind, "params": params}, "robot"), n_samples=20)
    assert max(errors.values()) < 1e-9


@pytest.mark.parametrize("kind", builtin("dynamics"))
def test_builtin_dynamics_models(kind, hyl):
    out = check_dynamics_model(build("dynamics", {"kind": kind}, "dynamics"), hyl)
    assert out["rest_residual"] is not None and out["rest_residual"] < 1e-9
    assert out["blocks"][0] == "q"


@pytest.mark.parametrize("terrain", sorted(TERRAINS))
@pytest.mark.parametrize("kind", builtin("contacts"))
def test_builtin_contact_models(kind, terrain, hyl):
    out = check_contact_model(
        build("contacts", {"kind": kind}, "contact"),
        hyl,
        build("terrains", {"kind": terrain, "params": TERRAINS[terrain]}, "terrain"),
    )
    assert out["stance_violation"] < 1e-8 and out["flight_violation"] < 1e-8
    assert out["penetration_violation"] == pytest.approx(0.05, abs=1e-9)  # the 5 cm ground gap row


@pytest.mark.parametrize("kind", builtin("relaxations"))
def test_builtin_relaxations(kind):
    out = check_relaxation(build("relaxations", {"kind": kind}, "relaxation"))
    assert out["schedule"] == [1.0e-4]


#: solver params of the conformance run: fatrop's defaults (tol 1e-4, the tolerance at which
#: it converges on contact-implicit plans) are looser than the suite's 1e-6
SOLVER_PARAMS = {"fatrop": {"tol": 1.0e-9, "constr_viol_tol": 1.0e-9}}


@pytest.mark.parametrize("kind", builtin("solvers"))
def test_builtin_solvers(kind):
    spec = {"kind": kind, "params": SOLVER_PARAMS.get(kind, {})}
    out = check_solver(build("solvers", spec, "solver"))
    assert out["rosenbrock_error"] < 1e-6 and out["mpcc_error"] < 1e-6
    assert out["warm_iterations"] <= out["rosenbrock_iterations"]


def test_ipopt_with_knot_derivatives_passes_the_solver_suite():
    """The suite's problems have rows without knots: one group over all of x."""
    out = check_solver(build("solvers", {"kind": "ipopt", "params": {"derivatives": "knots"}}, "s"))
    assert out["rosenbrock_error"] < 1e-6 and out["mpcc_error"] < 1e-6
    assert out["warm_iterations"] <= out["rosenbrock_iterations"]


# -- the checks catch broken plugins ------------------------------------------------------
def test_check_relaxation_rejects_a_loose_set():
    from cimp.contacts.relaxations import Scholtes
    from cimp.core.relaxation import Relaxed

    class TooLoose(Scholtes):
        def pair(self, a, b, eps):
            r = Relaxed()
            r.add(a * b - 100 * eps, -np.inf, 0.0)
            return r

    with pytest.raises(AssertionError, match=r"TooLoose\.pair: the point with a b = 10 eps"):
        check_relaxation(TooLoose())


def test_check_relaxation_rejects_a_constraining_relaxation_without_rows():
    from cimp.contacts.relaxations import Scholtes
    from cimp.core.relaxation import Relaxed

    class NoRows(Scholtes):
        def pair(self, a, b, eps):
            return Relaxed()

    with pytest.raises(AssertionError, match="constrains is true but pair/product add 0/2 rows"):
        check_relaxation(NoRows())


def test_check_solver_rejects_a_wrong_answer_and_false_success():
    from cimp.core.solver import Status
    from cimp.solvers.ipopt import Ipopt

    class Shifted(Ipopt):
        def _solve(self, nlp, x0, p, lam_x0, lam_g0, warm, progress):
            res = super()._solve(nlp, x0, p, lam_x0, lam_g0, warm, progress)
            return dataclasses.replace(res, x=res.x + 1e-3)

    with pytest.raises(
        AssertionError, match=r"solver Shifted: Rosenbrock with a disk constraint: x = "
    ):
        check_solver(Shifted())

    class AlwaysSucceeds(Ipopt):
        def _solve(self, nlp, x0, p, lam_x0, lam_g0, warm, progress):
            return dataclasses.replace(
                super()._solve(nlp, x0, p, lam_x0, lam_g0, warm, progress), status=Status.SUCCESS
            )

    with pytest.raises(AssertionError, match="an infeasible problem ended success"):
        check_solver(AlwaysSucceeds())


def test_check_dynamics_model_rejects_a_bad_layout(hyl):
    from cimp.core.dynamics import BlockSpec
    from cimp.dynamics.full import FullDynamics

    class VFirst(FullDynamics):
        def state_blocks(self, robot):
            return [BlockSpec("v", robot.nv), BlockSpec("q", robot.nq)]

    with pytest.raises(
        AssertionError, match=r"the first state block must be 'q', got \['v', 'q'\]"
    ):
        check_dynamics_model(VFirst(), hyl)


def test_check_dynamics_model_rejects_rows_not_at_rest(hyl):
    from cimp.core.dynamics import Defect
    from cimp.dynamics.full import FullDynamics

    class Drifting(FullDynamics):
        def path(self, robot, x, u):
            return [Defect("drift", x["v"] - 1.0)]

    with pytest.raises(
        AssertionError, match=r"at rest in the nominal posture.*row drift\[0\] is -1"
    ):
        check_dynamics_model(Drifting(), hyl)


def test_check_contact_model_rejects_a_model_that_lets_points_into_the_ground(hyl):
    from cimp.contacts.complementarity import ComplementarityContact

    class NoGapRow(ComplementarityContact):
        def _surfaces(self, robot, terrain):
            return [
                dataclasses.replace(s, nonnegative_gap=False)
                for s in super()._surfaces(robot, terrain)
            ]

    with pytest.raises(AssertionError, match="5 cm inside the terrain violate no constraint"):
        check_contact_model(NoGapRow(), hyl, build("terrains", {"kind": "flat"}, "terrain"))

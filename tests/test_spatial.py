"""Tests of the casadi rigid-body algorithms of cimp.dynamics.spatial against pinocchio."""

from __future__ import annotations

import pathlib

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from cimp.dynamics.spatial import SUPPORTED_JOINTS, SymbolicModel
from cimp.testing import check_symbolic_model

HYL_URDF = pathlib.Path(__file__).parents[1] / "cimp/robots/hyl/hyl.urdf"
N_SAMPLES = 100
ATOL = 1e-9


@pytest.fixture
def rng():
    return np.random.default_rng(20240601)


def hyl_model() -> pin.Model:
    return pin.buildModelFromUrdf(str(HYL_URDF))


def _random_inertia(rng) -> pin.Inertia:
    """Physically valid inertia with off-diagonal terms and an offset centre of mass."""
    basis = rng.standard_normal((3, 3))
    rotational = 0.05 * (basis @ basis.T) + 0.01 * np.eye(3)
    return pin.Inertia(rng.uniform(0.5, 5.0), 0.1 * rng.standard_normal(3), rotational)


def _unit(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    return x / np.linalg.norm(x)


def free_flyer_quadruped(rng) -> pin.Model:
    """A free-flying trunk with four 3-joint legs of assorted joint types and foot frames."""
    model = pin.Model()
    model.name = "test_quadruped"
    trunk = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    trunk_inertia = pin.Inertia(
        12.0,
        np.array([0.02, -0.01, 0.03]),
        np.array([[0.3, 0.02, -0.01], [0.02, 0.8, 0.03], [-0.01, 0.03, 0.9]]),
    )
    model.appendBodyToJoint(trunk, trunk_inertia, pin.SE3.Identity())
    model.addFrame(pin.Frame("trunk", trunk, pin.SE3.Identity(), pin.FrameType.BODY))
    legs = {
        "lf": [pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRY()],
        "rf": [
            pin.JointModelRX(),
            pin.JointModelRevoluteUnaligned(_unit([0.2, 1.0, -0.3])),
            pin.JointModelRZ(),
        ],
        "lh": [pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelPZ()],
        "rh": [
            pin.JointModelRevoluteUnaligned(_unit([1.0, -0.4, 0.5])),
            pin.JointModelPrismaticUnaligned(_unit([0.3, 0.1, -1.0])),
            pin.JointModelRX(),
        ],
    }
    corners = {"lf": (0.35, 0.2), "rf": (0.35, -0.2), "lh": (-0.35, 0.2), "rh": (-0.35, -0.2)}
    for leg, joints in legs.items():
        x, y = corners[leg]
        parent = trunk
        placement = pin.SE3(
            pin.rpy.rpyToMatrix(0.1 * rng.standard_normal(3)), np.array([x, y, -0.05])
        )
        for k, joint in enumerate(joints):
            parent = model.addJoint(parent, joint, placement, f"{leg}_j{k}")
            model.appendBodyToJoint(parent, _random_inertia(rng), pin.SE3.Identity())
            model.addFrame(
                pin.Frame(f"{leg}_link{k}", parent, pin.SE3.Identity(), pin.FrameType.BODY)
            )
            placement = pin.SE3(
                pin.rpy.rpyToMatrix(0.2 * rng.standard_normal(3)), np.array([0.03, 0.0, -0.3])
            )
        foot = pin.SE3(pin.rpy.rpyToMatrix(rng.standard_normal(3)), np.array([0.02, -0.01, -0.32]))
        model.addFrame(pin.Frame(f"{leg}_foot", parent, foot, pin.FrameType.OP_FRAME))
    model.addFrame(
        pin.Frame(
            "world_marker", 0, pin.SE3(np.eye(3), np.array([1.0, 2.0, 0.0])), pin.FrameType.OP_FRAME
        )
    )
    return model


def _random_configurations(model, n, seed):
    pin.seed(seed)
    lower = np.where(np.abs(model.lowerPositionLimit) > 1e100, -1.0, model.lowerPositionLimit)
    upper = np.where(np.abs(model.upperPositionLimit) > 1e100, 1.0, model.upperPositionLimit)
    return [pin.randomConfiguration(model, lower, upper) for _ in range(n)]


def _assert_all_small(errors: dict):
    assert errors, "no quantity was checked"
    worst = max(errors, key=errors.get)
    assert errors[worst] <= ATOL, (worst, errors[worst])


# ------------------------------------------------------------------ conformance with pinocchio


def test_hyl_matches_pinocchio():
    model = hyl_model()
    assert [model.joints[i].shortname() for i in range(1, model.njoints)] == [
        "JointModelPZ",
        "JointModelRZ",
        "JointModelRZ",
    ]
    errors = check_symbolic_model(model, n_samples=N_SAMPLES, seed=1, atol=ATOL)
    _assert_all_small(errors)
    assert {
        "rnea",
        "rnea_fext",
        "mass_matrix",
        "aba",
        "frame_jacobian",
        "centroidal_map",
        "difference",
    } <= set(errors)


def test_free_flyer_quadruped_matches_pinocchio(rng):
    model = free_flyer_quadruped(rng)
    kinds = {model.joints[i].shortname() for i in range(1, model.njoints)}
    assert {
        "JointModelFreeFlyer",
        "JointModelRevoluteUnaligned",
        "JointModelPrismaticUnaligned",
        "JointModelPZ",
    } <= kinds
    errors = check_symbolic_model(model, n_samples=N_SAMPLES, seed=2, atol=ATOL)
    _assert_all_small(errors)


def test_free_flyer_quadruped_feet_only(rng):
    model = free_flyer_quadruped(rng)
    feet = [f"{leg}_foot" for leg in ("lf", "rf", "lh", "rh")]
    errors = check_symbolic_model(model, n_samples=N_SAMPLES, seed=3, atol=ATOL, frames=feet)
    _assert_all_small(errors)


def test_hyq_matches_pinocchio():
    from cimp.robots.hyq import hyq_available

    if not hyq_available():
        pytest.skip("example-robot-data is not installed (pip install 'cimp[robots]')")
    from cimp.robots.hyq import HyQ

    model = HyQ().model
    errors = check_symbolic_model(model, n_samples=N_SAMPLES, seed=4, atol=ATOL)
    _assert_all_small(errors)


def test_joint_frame_rnea_equals_the_world_frame_derivation_with_a_smaller_graph(rng):
    """Two derivations of inverse dynamics (joint frames, world frame) agree on a model
    with every supported joint kind, and the joint-frame graph and its Lagrangian Hessian
    are the smaller ones (what the NLP differentiates at every knot)."""
    model = free_flyer_quadruped(rng)
    sym = SymbolicModel(model)
    feet = [f"{leg}_foot" for leg in ("lf", "rf", "lh", "rh")]
    q, v, a = ca.SX.sym("q", sym.nq), ca.SX.sym("v", sym.nv), ca.SX.sym("a", sym.nv)
    f = ca.SX.sym("f", 3, len(feet))
    fext = {name: f[:, i] for i, name in enumerate(feet)}
    lam = ca.SX.sym("lam", sym.nv)
    x = ca.vertcat(q, v, a, ca.vec(f))
    fns, hessians = {}, {}
    for name, method in (("joint", sym.rnea), ("world", sym.rnea_world)):
        tau = method(q, v, a, fext)
        fns[name] = ca.Function(name, [q, v, a, f], [tau])
        hess, _ = ca.hessian(ca.dot(lam, tau), x)
        hessians[name] = ca.Function(name, [x, lam], [ca.triu(hess)]).n_nodes()
    for _ in range(5):
        qs = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        args = (qs, rng.normal(size=sym.nv), rng.normal(size=sym.nv), rng.normal(size=(3, 4)))
        np.testing.assert_allclose(
            np.array(fns["joint"](*args)), np.array(fns["world"](*args)), atol=1e-9, rtol=0
        )
    assert fns["joint"].n_nodes() < 0.8 * fns["world"].n_nodes()
    assert hessians["joint"] < 0.5 * hessians["world"], hessians


def test_check_reports_a_wrong_model(monkeypatch):
    """The checker fails loudly, naming the quantity and the sample, on a mismatch."""
    import cimp.testing.dynamics

    reference = hyl_model()
    inertia = reference.inertias[2]
    reference.inertias[2] = pin.Inertia(1.01 * inertia.mass, inertia.lever, inertia.inertia)
    stale = SymbolicModel(hyl_model())  # built from the unmodified upper-leg inertia
    monkeypatch.setattr(cimp.testing.dynamics, "SymbolicModel", lambda _model: stale)
    with pytest.raises(
        AssertionError, match=r"(?s)rnea: max abs error .* at sample \d+.*mass_matrix"
    ):
        check_symbolic_model(reference, n_samples=5, seed=0, atol=ATOL)


# ------------------------------------------------------------------ properties


@pytest.mark.parametrize("build", ["hyl", "quadruped"])
def test_mass_matrix_symmetric_positive_definite(build, rng):
    model = hyl_model() if build == "hyl" else free_flyer_quadruped(rng)
    sym = SymbolicModel(model)
    q = ca.SX.sym("q", sym.nq)
    mass_matrix = ca.Function("mass_matrix", [q], [sym.mass_matrix(q)])
    for qk in _random_configurations(model, N_SAMPLES, seed=5):
        m = np.array(mass_matrix(qk))
        assert m.shape == (sym.nv, sym.nv)
        assert np.array_equal(m, m.T)
        assert np.linalg.eigvalsh(m).min() > 0.0


def test_zero_step_is_smooth(rng):
    """integrate(q, 0) = q and difference(q, q) = 0 with finite derivatives (series branches)."""
    model = free_flyer_quadruped(rng)
    sym = SymbolicModel(model)
    q, q1, dv = ca.SX.sym("q", sym.nq), ca.SX.sym("q1", sym.nq), ca.SX.sym("dv", sym.nv)
    step = sym.integrate(q, dv)
    diff = sym.difference(q, q1)
    derivatives = [
        ca.jacobian(step, dv),
        ca.jacobian(diff, q1),
        ca.hessian(ca.sumsqr(step), dv)[0],
        ca.hessian(ca.sumsqr(diff), q1)[0],
    ]
    f = ca.Function("f", [q, q1, dv], [step, diff, *derivatives])
    for qk in _random_configurations(model, 10, seed=6):
        out = [np.array(x) for x in f(qk, qk, np.zeros(sym.nv))]
        assert all(np.all(np.isfinite(x)) for x in out)
        np.testing.assert_allclose(out[0].ravel(), qk, atol=1e-15)
        np.testing.assert_allclose(out[1].ravel(), 0.0, atol=1e-15)
        # at a zero step, d integrate / d dv and d difference / d q1 are inverse maps
        np.testing.assert_allclose(out[3] @ out[2], np.eye(sym.nv), atol=1e-12)


def test_integrate_difference_round_trip(rng):
    model = free_flyer_quadruped(rng)
    sym = SymbolicModel(model)
    q, dv = ca.SX.sym("q", sym.nq), ca.SX.sym("dv", sym.nv)
    round_trip = ca.Function("round_trip", [q, dv], [sym.difference(q, sym.integrate(q, dv))])
    for qk in _random_configurations(model, 20, seed=7):
        for scale in (1e-9, 1e-3, 0.5):
            step = scale * rng.standard_normal(sym.nv)
            np.testing.assert_allclose(np.array(round_trip(qk, step)).ravel(), step, atol=1e-12)


def test_numeric_inputs_give_constant_expressions(rng):
    model = free_flyer_quadruped(rng)
    sym = SymbolicModel(model)
    data = model.createData()
    (q,) = _random_configurations(model, 1, seed=8)
    v, a = rng.standard_normal(sym.nv), rng.standard_normal(sym.nv)
    tau = sym.rnea(q, v, a)
    assert isinstance(tau, ca.SX) and tau.shape == (sym.nv, 1) and tau.is_constant()
    np.testing.assert_allclose(
        np.array(ca.evalf(tau)).ravel(), pin.rnea(model, data, q, v, a), atol=ATOL
    )
    np.testing.assert_array_equal(sym.neutral(), pin.neutral(model))
    with pytest.raises(ValueError, match="v must have"):
        sym.rnea(q, v[:-1], a)
    with pytest.raises(TypeError, match="casadi.Function"):
        sym.rnea(ca.MX.sym("q", sym.nq), v, a)


# ------------------------------------------------------------------ errors


def test_unsupported_joint_is_rejected():
    model = pin.Model()
    base = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "hinge")
    model.appendBodyToJoint(base, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    ball = model.addJoint(base, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(ball, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    with pytest.raises(NotImplementedError) as info:
        SymbolicModel(model)
    message = str(info.value)
    assert "'ball'" in message and "JointModelSpherical" in message
    assert all(kind in message for kind in SUPPORTED_JOINTS)


def test_unknown_frame_is_rejected():
    sym = SymbolicModel(hyl_model())
    with pytest.raises(LookupError, match="'toe'.*foot"):
        sym.frame_jacobian(np.zeros(sym.nq), "toe")

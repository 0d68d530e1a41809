"""Dynamics models: cross-model invariants and known static solutions."""

from __future__ import annotations

import casadi as ca
import numpy as np

from cimp.dynamics.centroidal import CentroidalDynamics
from cimp.dynamics.full import FullDynamics
from cimp.dynamics.symbolic import SymbolicRobot


def _random_state(hyl, rng):
    lim = hyl.limits()
    q = np.array([rng.uniform(0.3, 1.0), *rng.uniform(lim["q_lower"][1:], lim["q_upper"][1:])])
    return q, rng.normal(size=3), rng.normal(size=3), rng.normal(size=(3, 1)) * 50


def test_centroidal_and_full_agree_on_momentum_rate(hyl, rng):
    """The slider row of the full dynamics is the vertical centroidal momentum rate:
    ID(q, v, a, f)[slider] = d/dt (A(q) v)_z + m g - f_z."""
    sym = SymbolicRobot(hyl)
    q, v = ca.SX.sym("q", 3), ca.SX.sym("v", 3)
    h = sym.centroidal_map(q) @ v
    a = ca.SX.sym("a", 3)
    hdot = ca.Function("hdot", [q, v, a], [ca.jacobian(h, q) @ v + ca.jacobian(h, v) @ a])
    for _ in range(100):
        qn, vn, an, f = _random_state(hyl, rng)
        tau = np.array(sym.rnea(qn, vn, an, f)).reshape(-1)
        rate = np.array(hdot(qn, vn, an)).reshape(-1)
        np.testing.assert_allclose(tau[0], rate[2] + hyl.weight - f[2, 0], atol=1e-9, rtol=0)


def test_full_defects_vanish_for_static_stance(hyl):
    model = FullDynamics()
    q = hyl.nominal_q
    init = model.initial_values(hyl, q, np.zeros(3))
    x = {"q": ca.DM(q), "v": ca.DM.zeros(3)}
    dx = {"q": ca.DM.zeros(3), "v": ca.DM.zeros(3)}
    forces = {"foot": ca.DM([0, 0, hyl.weight])}
    for d in model.defects(hyl, x, dx, 0.025, {"tau": ca.DM(init["tau"])}, forces):
        np.testing.assert_allclose(np.array(ca.DM(d.expr)), 0.0, atol=1e-9)
    np.testing.assert_allclose(init["tau"], [9.330, 27.600], atol=2e-3)


def test_centroidal_defects_need_the_weight(hyl):
    """A static stance satisfies the centroidal rows only with lambda_n = m g."""
    model = CentroidalDynamics()
    q = hyl.nominal_q
    init = model.initial_values(hyl, q, np.zeros(3))
    x = {k: ca.DM(init[k]) for k in ("q", "com", "com_vel")}
    dx = {k: ca.DM.zeros(*x[k].shape) for k in x}
    u = {"v": ca.DM.zeros(3)}
    for fz, zero in ((hyl.weight, True), (0.9 * hyl.weight, False)):
        rows = {
            d.name: np.array(ca.DM(d.expr))
            for d in model.defects(hyl, x, dx, 0.025, u, {"foot": ca.DM([0, 0, fz])})
        }
        assert (abs(rows["linear_momentum"]).max() < 1e-9) == zero
    for d in model.path(hyl, x, u):
        np.testing.assert_allclose(np.array(ca.DM(d.expr)), 0.0, atol=1e-12)

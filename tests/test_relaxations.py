"""Each relaxation on a problem with a known solution: min (a-1)^2 + (b-1)^2, 0 <= a ⟂ b >= 0."""

from __future__ import annotations

import numpy as np
import pytest

from cimp.contacts.relaxations import Penalty, Scholtes, Smoothing
from cimp.core.nlp import NLPBuilder
from cimp.solvers.ipopt import Ipopt


def _solve(relaxation, eps):
    b = NLPBuilder("pair")
    a = b.variable("a", 1, lb=0.0, init=0.6)
    c = b.variable("b", 1, lb=0.0, init=0.4)  # asymmetric: a = b is a saddle
    e = b.parameter("eps", value=eps)
    b.cost("track", (a - 1) ** 2 + (c - 1) ** 2)
    r = relaxation.pair(a, c, e)
    if r.rows:
        import casadi as ca

        b.constraint("pair", ca.vertcat(*r.rows), lb=r.lb, ub=r.ub)
    if not isinstance(r.cost, float):
        b.cost("penalty", r.cost)
    nlp = b.build()
    res = Ipopt().solve(nlp, x0=nlp.x0, p=nlp.params())
    vals = nlp.unpack(res.x)
    return res, float(vals["a"][0, 0]), float(vals["b"][0, 0])


@pytest.mark.parametrize("eps", [1e-2, 1e-4])
def test_scholtes_product_at_eps(eps):
    res, a, b = _solve(Scholtes(), eps)
    assert res.status.ok
    # The optimum lies on the relaxed curve a b = eps, next to the corner (1, 0) or (0, 1).
    assert a * b <= eps + 1e-9 and abs(a * b - eps) < 1e-6
    assert max(a, b) > 1 - 2 * eps and min(a, b) < 2 * eps


@pytest.mark.parametrize("eps", [1e-2, 1e-4])
def test_smoothing_product_exactly_eps(eps):
    res, a, b = _solve(Smoothing(), eps)
    assert res.status.ok and abs(a * b - eps) < 1e-8


def test_penalty_moves_product_into_cost():
    # weak penalty: interior minimum where 2 (a - 1) + (w / eps) a = 0 with a = b
    res, a, b = _solve(Penalty(weight=1e-3), 1.0)
    assert res.status.ok
    np.testing.assert_allclose([a, b], [1 / (1 + 0.5e-3)] * 2, rtol=1e-7)
    # strong penalty: the minimum is the complementary corner (1, 0) or (0, 1)
    res, a, b = _solve(Penalty(weight=1.0), 1e-3)
    assert res.status.ok and abs(max(a, b) - 1) < 1e-6 and min(a, b) < 1e-7
    assert Penalty.constrains is False and Scholtes.constrains is True


def test_product_rows_bound_both_signs():
    import casadi as ca

    a, c = ca.SX.sym("a"), ca.SX.sym("c")
    r = Scholtes().product(a, c, 0.1)
    f = ca.Function("f", [a, c], [ca.vertcat(*r.rows)])
    lb, ub = np.array(r.lb, float), np.array(r.ub, float)
    inside = np.array(f(1.0, 0.05)).reshape(-1)
    outside = np.array(f(1.0, -0.2)).reshape(-1)
    assert np.all((inside >= lb) & (inside <= ub))
    assert not np.all((outside >= lb) & (outside <= ub))

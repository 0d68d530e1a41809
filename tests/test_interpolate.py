"""Continuous plans (cimp.core.interpolate): knots reproduced, C1 positions, piecewise-constant
torques and forces on (t[k-1], t[k]]."""

from __future__ import annotations

import numpy as np
import pytest

from cimp.core.interpolate import METHODS, resample, sample
from cimp.core.plan import ContactTrack, Plan


def _plan(rng, N=12, h=0.025):
    """Random knots obeying backward Euler: q[k] = q[k-1] + h v[k]."""
    v = rng.normal(size=(N + 1, 3))
    v[0] = 0.0
    q = np.zeros((N + 1, 3))
    q[0] = [0.58, 0.6, -1.5]
    for k in range(1, N + 1):
        q[k] = q[k - 1] + h * v[k]
    tau = rng.normal(size=(N + 1, 2))
    force = rng.normal(size=(N + 1, 3))
    return Plan(
        "test",
        ["slider", "hfe", "kfe"],
        ["hfe", "kfe"],
        h,
        np.arange(N + 1) * h,
        q,
        v,
        tau,
        {"foot": ContactTrack(force, np.zeros((N + 1, 3)))},
        {"ground_height": 0.0, "boxes": []},
    )


def test_hermite_reproduces_every_knot(rng):
    p = _plan(rng)
    for k in range(p.N + 1):
        s = p.sample(p.t[k])
        np.testing.assert_allclose(s["q"], p.q[k], atol=1e-12)
        np.testing.assert_allclose(s["v"], p.v[k], atol=1e-12)
        np.testing.assert_array_equal(s["tau"], p.tau[k])
        np.testing.assert_array_equal(s["forces"]["foot"], p.contacts["foot"].force[k])


@pytest.mark.parametrize("method", METHODS)
def test_positions_are_c1(rng, method):
    p = _plan(rng)
    d = 1e-7
    for k in range(1, p.N):
        before, after = sample(p, p.t[k] - d, method), sample(p, p.t[k] + d, method)
        np.testing.assert_allclose(before["q"], after["q"], atol=1e-5)
        np.testing.assert_allclose(
            before["v"], after["v"], atol=1e-4
        )  # velocity continuous at knots
    # the velocity is the derivative of the position (central differences inside intervals)
    t = np.linspace(p.t[0] + 1e-3, p.t[-1] - 1e-3, 97)
    e = 1e-7  # (the acceleration jumps at knots: keep the stencil short)
    for ti in t:
        fd = (sample(p, ti + e, method)["q"] - sample(p, ti - e, method)["q"]) / (2 * e)
        np.testing.assert_allclose(fd, sample(p, ti, method)["v"], atol=1e-4)


def test_interval_mean_velocity_is_the_backward_euler_velocity(rng):
    """Any C1 curve through the knot positions has mean velocity v[k] on (t[k-1], t[k]]."""
    p = _plan(rng)
    for method in ("hermite", "hermite_mean"):
        r = resample(p, 2e-5, method)
        for k in range(1, p.N + 1):
            i = (r["t"] >= p.t[k - 1] - 1e-12) & (r["t"] <= p.t[k] + 1e-12)
            mean = np.trapezoid(r["v"][i], r["t"][i], axis=0) / p.h
            np.testing.assert_allclose(mean, p.v[k], atol=2e-6)
            np.testing.assert_allclose(r["q"][i][[0, -1]], p.q[[k - 1, k]], atol=1e-12)


def test_trapezoid_lags_the_knots_by_half_a_step(rng):
    p = _plan(rng)
    for k in range(p.N + 1):
        s = sample(p, p.t[k], "trapezoid")
        np.testing.assert_allclose(s["v"], p.v[k], atol=1e-12)
        np.testing.assert_allclose(s["q"], p.q[k] - 0.5 * p.h * (p.v[k] - p.v[0]), atol=1e-12)


def test_torques_and_forces_are_piecewise_constant(rng):
    p = _plan(rng)
    for k in range(1, p.N + 1):
        for ti in (p.t[k - 1] + 1e-9, 0.5 * (p.t[k - 1] + p.t[k]), p.t[k]):
            s = p.sample(ti)
            np.testing.assert_array_equal(s["tau"], p.tau[k])
            np.testing.assert_array_equal(s["forces"]["foot"], p.contacts["foot"].force[k])
    np.testing.assert_array_equal(p.sample(p.t[0])["tau"], p.tau[0])
    late = p.sample(p.t[-1] + 1.0)
    np.testing.assert_array_equal(late["tau"], p.tau[-1])
    np.testing.assert_allclose(late["q"], p.q[-1])
    np.testing.assert_array_equal(late["v"], 0.0)


def test_resample_grid_and_shapes(rng):
    p = _plan(rng)
    r = p.resample_continuous(0.004)
    assert r["t"][0] == p.t[0] and abs(r["t"][-1] - p.t[-1]) < 1e-12
    assert np.allclose(np.diff(r["t"])[:-1], 0.004)
    m = len(r["t"])
    assert r["q"].shape == (m, 3) and r["v"].shape == (m, 3) and r["tau"].shape == (m, 2)
    assert r["forces"]["foot"].shape == (m, 3)
    with pytest.raises(ValueError, match="method"):
        sample(p, 0.01, "linear")

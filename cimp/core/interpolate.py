"""Continuous trajectories from a plan's knots.

A plan states how it is meant to be interpolated (``plan.interpolation``, see
``docs/plan-format.md``); :func:`sample` and :func:`resample` use it when given no
``method``. The conventions below are those of backward Euler; a ``midpoint`` plan
(:mod:`cimp.transcriptions.midpoint`) holds ``q[k] = q[k-1] + h (v[k-1] + v[k]) / 2``,
so its cubic Hermite is the constant-acceleration curve and ``hermite`` and
``trapezoid`` give the same motion.

A backward-Euler plan holds knots on a uniform grid (``docs/plan-format.md``):
for k = 1..N, ``q[k] = q[k-1] + h v[k]`` (pinocchio's ``integrate``; plain addition for
the 1-DoF joints this module supports) and the dynamics hold at knot k with
``a[k] = (v[k] - v[k-1]) / h``, ``tau[k]`` and the contact forces of knot k.

Positions and velocities
------------------------
``method="hermite"`` (what both shipped transcriptions state) is the cubic Hermite curve
through ``(t[k], q[k])`` with slope ``v[k]`` at ``t[k]``: it reproduces every knot's
``q`` and ``v`` exactly and is C1 (the velocity is continuous at the knots, the
acceleration is not). It is consistent with backward Euler in the sense that matters for
positions: any C1 curve through the knot positions has mean velocity ``(q[k] - q[k-1]) /
h = v[k]`` over the interval ``(t[k-1], t[k]]``, which is exactly the backward-Euler
kinematics. The price of taking the end-of-interval velocity as the slope at both ends
is an overshoot inside an interval where the velocity changes fast: from rest to
``v[k]`` in one interval the curve's velocity peaks at ``4/3 v[k]`` (at 2/3 of the
interval) and its acceleration starts at ``4 a[k]``.

Two alternatives share the same interface:

- ``"hermite_mean"``: cubic Hermite through the knot positions with the slope at
  ``t[k]`` the mean ``(v[k] + v[k+1]) / 2`` of the two intervals' velocities (``v[0]``,
  ``v[N]`` at the ends). Knot positions exact, C1, interval means ``v[k]`` exact, no
  systematic overshoot; the knot velocities themselves are not reproduced.
- ``"trapezoid"``: the motion the planned accelerations produce in continuous time:
  constant acceleration ``a[k]`` on ``(t[k-1], t[k]]`` (where the planned torque
  ``tau[k]`` acts), so the velocity is piecewise linear through the knot velocities and
  the position piecewise quadratic, C1, starting at ``q[0]``. It reproduces the knot
  velocities, and its positions lag the knots by ``h (v[k] - v[0]) / 2`` (telescoping
  sum): about the knot curve delayed by ``h / 2``, exact again wherever the plan rests.

Torques and forces
------------------
Piecewise constant, as backward Euler defines them: the value at knot k acts on
``(t[k-1], t[k]]``; at ``t[0]`` (and before) the knot-0 value holds, after ``t[N]`` the
knot-N value. Outside ``[t[0], t[N]]`` the end configuration is held with zero velocity.
"""

from __future__ import annotations

import numpy as np

METHODS = ("hermite", "hermite_mean", "trapezoid")


def _check(plan):
    if plan.q.shape[1] != plan.v.shape[1]:
        raise ValueError(
            "interpolation needs nq == nv (1-DoF joints); this plan has "
            f"nq = {plan.q.shape[1]}, nv = {plan.v.shape[1]}"
        )


def _slopes(plan, method):
    v = plan.v
    if method == "hermite":
        return v
    if method == "hermite_mean":
        m = v.copy()
        m[1:-1] = 0.5 * (v[1:-1] + v[2:])
        return m
    raise ValueError(f"unknown interpolation method {method!r}; choose from {', '.join(METHODS)}")


def _locate(plan, t):
    """Interval index k (1..N) with t in (t[k-1], t[k]] and the clipped time."""
    t0, tN = plan.t[0], plan.t[-1]
    tc = np.clip(t, t0, tN)
    k = np.searchsorted(plan.t, tc, side="left")  # t[k-1] < tc <= t[k]
    return np.clip(k, 1, plan.N), tc


def _piecewise_index(plan, t):
    """Knot whose torque / force acts at time t: k with t in (t[k-1], t[k]], clamped to 0..N."""
    t = np.asarray(t, float)
    k = np.searchsorted(plan.t, t, side="left")
    return np.clip(k, 0, plan.N)


def _positions(plan, t, method):
    t = np.asarray(t, float)
    k, tc = _locate(plan, t)
    h = plan.t[k] - plan.t[k - 1]
    s = ((tc - plan.t[k - 1]) / h)[..., None]
    q0, q1 = plan.q[k - 1], plan.q[k]
    if method == "trapezoid":
        v = plan.v
        qt = np.zeros_like(plan.q)
        qt[0] = plan.q[0]
        qt[1:] = plan.q[0] + np.cumsum(0.5 * (v[:-1] + v[1:]) * np.diff(plan.t)[:, None], axis=0)
        hh = h[..., None]
        q = qt[k - 1] + hh * (v[k - 1] * s + 0.5 * (v[k] - v[k - 1]) * s**2)
        vel = v[k - 1] + (v[k] - v[k - 1]) * s
    else:
        m = _slopes(plan, method)
        m0, m1 = m[k - 1], m[k]
        hh = h[..., None]
        s2, s3 = s**2, s**3
        q = (
            (2 * s3 - 3 * s2 + 1) * q0
            + (s3 - 2 * s2 + s) * hh * m0
            + (-2 * s3 + 3 * s2) * q1
            + (s3 - s2) * hh * m1
        )
        vel = (
            (6 * s2 - 6 * s) * q0 / hh
            + (3 * s2 - 4 * s + 1) * m0
            + (-6 * s2 + 6 * s) * q1 / hh
            + (3 * s2 - 2 * s) * m1
        )
    outside = ((t < plan.t[0]) | (t > plan.t[-1]))[..., None]
    vel = np.where(outside, 0.0, vel)
    return q, vel


def plan_method(plan, method: str | None) -> str:
    """``method``, or when it is None the interpolation the plan states
    (``plan.interpolation``; ``hermite`` for a plan object without one)."""
    return method if method is not None else getattr(plan, "interpolation", "hermite")


def sample(plan, t: float, method: str | None = None) -> dict:
    """The plan at time ``t`` (s): ``{q, v, tau, forces: {frame: (3,)}}``.

    See the module docstring for ``method`` and the conventions; ``None`` (default) takes
    the plan's ``interpolation``.
    """
    _check(plan)
    method = plan_method(plan, method)
    q, v = _positions(plan, np.atleast_1d(float(t)), method)
    k = int(_piecewise_index(plan, float(t)))
    return {
        "q": q[0],
        "v": v[0],
        "tau": plan.tau[k].copy(),
        "forces": {f: c.force[k].copy() for f, c in plan.contacts.items()},
    }


def resample(plan, dt: float, method: str | None = None, *, t_end: float | None = None) -> dict:
    """The plan sampled every ``dt`` s from ``t[0]`` to ``t[N]`` (or ``t_end``), both included;
    ``method`` as in :func:`sample`.

    Returns ``{t: (M,), q: (M, nq), v: (M, nv), tau: (M, nu), forces: {frame: (M, 3)}}``.
    """
    _check(plan)
    method = plan_method(plan, method)
    if dt <= 0:
        raise ValueError("dt must be positive")
    end = plan.t[-1] if t_end is None else float(t_end)
    n = int(np.floor((end - plan.t[0]) / dt + 1e-9))
    t = plan.t[0] + dt * np.arange(n + 1)
    if t[-1] < end - 1e-12:
        t = np.append(t, end)
    q, v = _positions(plan, t, method)
    k = _piecewise_index(plan, t)
    return {
        "t": t,
        "q": q,
        "v": v,
        "tau": plan.tau[k],
        "forces": {f: c.force[k] for f, c in plan.contacts.items()},
    }

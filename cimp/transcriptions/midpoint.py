"""Midpoint collocation of a constant-acceleration interval: knots that agree in continuous time.

Knots ``k = 0..N`` at ``t = k h`` as in :mod:`cimp.transcriptions.backward_euler` (same
blocks, bounds, initial state, contact rows at the knots and initial equilibrium at knot
0); only the dynamics rows of an interval differ. The interval ``(t[k-1], t[k]]`` is one
motion with the constant acceleration ``a_k = (v[k] - v[k-1]) / h``: the velocity is
linear, the configuration quadratic in time, which is exactly the cubic Hermite through
the two knots' ``q`` and ``v`` (the Hermite curve's cubic term vanishes when the
kinematics below hold). The torques ``tau[k]`` and the contact forces ``f[k]`` act
constantly over the interval, as in backward Euler, and the model's implicit dynamics is
collocated at the interval's midpoint with the state there,

* ``v_mid = (v[k-1] + v[k]) / 2``, other state blocks likewise averaged;
* ``q_mid = integrate(q[k-1], h/2 v[k-1] + h^2/8 a_k)``, the quadratic's value at
  ``t[k-1] + h/2`` (Hermite-Simpson's midpoint, ``(q[k-1] + q[k]) / 2 + h (v[k-1] -
  v[k]) / 8`` for 1-DoF joints), not the chord's midpoint
  ``integrate(q[k-1], difference(q[k-1], q[k]) / 2)``, which lies ``h^2 a_k / 8`` off
  the curve the executor tracks;

and ``dx = x[k] - x[k-1]``. For the full model the kinematics row becomes the trapezoid
``difference(q[k-1], q[k]) = h (v[k-1] + v[k]) / 2`` and the dynamics row
``RNEA(q_mid, v_mid, a_k, f[k]) = S^T tau[k]`` (the forces applied at the contact points
of ``q_mid``). Rows the model declares to hold at every knot
(:meth:`~cimp.core.dynamics.DynamicsModel.knot_defects`, e.g. a free-flying base's unit
quaternion) are taken at knot ``k``, not at the midpoint (pinocchio's ``integrate``
renormalizes a quaternion, so the row would lose its gradient there).

Plans state ``transcription: midpoint`` and ``interpolation: hermite``: sampled with
either the cubic Hermite or the constant-acceleration (``trapezoid``) interpolation they
give the same motion, whose accelerations are the ones the planned torques produce at
the interval midpoints.
"""

from __future__ import annotations

from cimp.transcriptions.backward_euler import BackwardEuler, BackwardEulerProblem


class MidpointProblem(BackwardEulerProblem):
    """One phase transcribed with the midpoint scheme (see the module docstring)."""

    transcription = "midpoint"
    interpolation = "hermite"

    def midpoint_state(self, robot, x_prev, x, u_prev, u, h):
        """The state at the middle of the interval: block averages, and for ``q`` the
        constant-acceleration curve's ``integrate(q_prev, h/2 v_prev + h^2/8 a)``."""
        dyn = self.dynamics
        mid = {n: 0.5 * (x_prev[n] + x[n]) for n in self.state_names}
        v_prev, v = dyn.velocity(x_prev, u_prev), dyn.velocity(x, u)
        q_prev = dyn.configuration(x_prev)
        mid["q"] = self.sym.integrate_fn(q_prev, h * (0.375 * v_prev + 0.125 * v))
        return mid

    def interval_rows(self, robot, x_prev, u_prev, x, u, forces, h):
        """The model's rows at the interval midpoint (controls ``u`` of the interval's end
        knot, held over it), its per-knot rows at knot ``k``."""
        dyn = self.dynamics
        x_mid = self.midpoint_state(robot, x_prev, x, u_prev, u, h)
        dx = {n: dyn.tangent(robot, n, x_prev[n], x[n]) for n in self.state_names}
        at_knot = dyn.knot_defects(robot, x)
        skip = {d.name for d in at_knot}
        rows = [d for d in dyn.defects(robot, x_mid, dx, h, u, forces) if d.name not in skip]
        return at_knot + rows


class Midpoint(BackwardEuler):
    """Midpoint collocation of constant-acceleration intervals (see the module docstring).

    Options as :class:`~cimp.transcriptions.backward_euler.BackwardEuler`'s (``layout``,
    ``clearance_samples``).
    """

    problem_class = MidpointProblem

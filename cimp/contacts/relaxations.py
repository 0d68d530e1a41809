"""Built-in relaxations: ``scholtes`` (the paper's), ``penalty``, ``smoothing``."""

from __future__ import annotations

import casadi as ca

from cimp.core.component import Positive
from cimp.core.relaxation import Relaxation, Relaxed


class Scholtes(Relaxation):
    """``a b <= eps`` and ``-eps <= a c <= eps`` (Scholtes 2001; the paper's relaxation)."""

    def pair(self, a, b, eps):
        r = Relaxed()
        r.add(a * b - eps, -ca.inf, 0.0)
        return r

    def product(self, a, c, eps):
        r = Relaxed()
        r.add(a * c - eps, -ca.inf, 0.0)
        r.add(a * c + eps, 0.0, ca.inf)
        return r


class Penalty(Relaxation):
    """The products move into the cost: ``weight / eps * (a b + (a c)^2)``.

    No complementarity row is posed, so a plan may keep force at a small distance;
    as eps shrinks the weight grows. Check such plans against the exact terrain.
    """

    constrains = False

    class Config(Relaxation.Config):
        weight: Positive = 1.0e-2
        """Penalty weight multiplying 1/eps."""

    def pair(self, a, b, eps):
        return Relaxed(cost=self.config.weight / eps * a * b)

    def product(self, a, c, eps):
        return Relaxed(cost=self.config.weight / eps * (a * c) ** 2)


class Smoothing(Relaxation):
    """Smoothed Fischer-Burmeister: ``a + b - sqrt(a^2 + b^2 + 2 eps) = 0``.

    With ``a, b >= 0`` this row holds exactly when ``a b = eps``: the complementarity
    becomes a smooth equality (Kanzow 1996). Products ``a c = 0`` with a free ``c``
    have no NCP form and are bounded as in :class:`Scholtes`.
    """

    def pair(self, a, b, eps):
        r = Relaxed()
        r.add(a + b - ca.sqrt(a**2 + b**2 + 2 * eps), 0.0, 0.0)
        return r

    def product(self, a, c, eps):
        return Scholtes.product(self, a, c, eps)

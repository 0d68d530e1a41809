"""``fb_inequality``: the Fischer-Burmeister function as an inequality relaxation."""

from __future__ import annotations

import casadi as ca

from cimp.core.relaxation import Relaxation, Relaxed


class FBInequality(Relaxation):
    """Fischer-Burmeister inequality: ``sqrt(a^2 + b^2 + 2 eps) - a - b >= 0``.

    For ``a, b >= 0`` the row holds exactly when ``a b <= eps``, so the relaxed set is
    Scholtes' (the plan's ``eps`` keeps its meaning, and the physics check its
    tolerances); only the function describing the set differs. Its gradient
    ``(a / s - 1, b / s - 1)`` with ``s = sqrt(a^2 + b^2 + 2 eps)`` stays bounded by
    ``sqrt(2)`` whatever the magnitudes of ``a`` and ``b``, where Scholtes' ``(b, a)``
    grows with them; on the boundary far from the corner it tends to the gradient of
    ``min(a, b)``. The question it answers is whether that conditioning changes the
    solver's path on an MPCC.

    The product ``a c = 0`` (``c`` free) becomes the two rows
    ``sqrt(a^2 + c^2 + 2 eps) - a -+ c >= 0``, which for ``a >= 0`` hold exactly when
    ``|a c| <= eps``: Scholtes' product bounds, again with bounded gradients.
    """

    def pair(self, a, b, eps):
        r = Relaxed()
        r.add(ca.sqrt(a**2 + b**2 + 2 * eps) - a - b, 0.0, ca.inf)
        return r

    def product(self, a, c, eps):
        s = ca.sqrt(a**2 + c**2 + 2 * eps)
        r = Relaxed()
        r.add(s - a - c, 0.0, ca.inf)
        r.add(s - a + c, 0.0, ca.inf)
        return r

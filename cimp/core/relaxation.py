"""Relaxation: how a complementarity condition becomes NLP rows (a *set*, not a residual).

Two conditions occur in contact models, for a normal force ``a >= 0`` (body weights):

* a **pair** ``0 <= a  ⟂  b >= 0`` (force and gap): :meth:`Relaxation.pair`;
* a **product** ``a c = 0`` with ``c`` free (force and tangential displacement):
  :meth:`Relaxation.product`.

Both return :class:`Relaxed`: rows ``lb <= expr <= ub`` and a cost term. ``eps`` is an
NLP parameter (body-weight metres), so a schedule of eps values re-solves the same NLP
without rebuilding it. The caller imposes ``a >= 0`` and, for pairs, ``b >= 0``.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Annotated

from pydantic import BeforeValidator

from cimp.core.component import Component

_EPS_VALID = (
    "must be a finite number > 0 or a non-empty list of them (body-weight metres), "
    "e.g. 1.0e-4 or [1.0e-2, 1.0e-4]"
)


def _eps_value(v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise ValueError(_EPS_VALID)
    try:
        x = float(v)
    except ValueError:
        raise ValueError(_EPS_VALID) from None
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(_EPS_VALID)
    return x


def _eps_schedule(value):
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError(_EPS_VALID)
        return [_eps_value(v) for v in value]
    return _eps_value(value)


#: a relaxation eps or a continuation schedule: a finite number > 0, or a non-empty list of them
EpsSchedule = Annotated[float | list[float], BeforeValidator(_eps_schedule)]


@dataclass
class Relaxed:
    """NLP rows ``lb <= expr <= ub`` (lists of SX and floats) and a cost term."""

    rows: list = field(default_factory=list)
    lb: list = field(default_factory=list)
    ub: list = field(default_factory=list)
    cost: object = 0.0

    def add(self, expr, lb, ub):
        """Append the row ``lb <= expr <= ub``."""
        self.rows.append(expr)
        self.lb.append(lb)
        self.ub.append(ub)


class Relaxation(Component):
    """Base class of relaxations. ``eps`` of the config is the default eps schedule."""

    group = "relaxations"

    class Config(Component.Config):
        eps: EpsSchedule = 1.0e-4
        """Relaxation parameter (body-weight metres); a list is a continuation schedule."""

    #: whether the condition is kept exactly as ``eps -> 0`` by constraints (not only a cost)
    constrains: bool = True

    def schedule(self) -> list[float]:
        """The eps values to solve with, in order."""
        eps = self.config.eps
        return list(eps) if isinstance(eps, list) else [float(eps)]

    @abstractmethod
    def pair(self, a, b, eps) -> Relaxed:
        """Relax ``0 <= a ⟂ b >= 0``."""

    def bound(self, a, b, eps) -> Relaxed:
        """``a b <= eps`` for a pair whose ``b`` is data (a fixed initial gap): the one form
        every relaxation shares, since an equality such as ``a b = eps`` cannot hold at a
        given gap of zero."""
        r = Relaxed()
        r.add(a * b - eps, -float("inf"), 0.0)
        return r

    @abstractmethod
    def product(self, a, c, eps) -> Relaxed:
        """Relax ``a c = 0`` (``a >= 0``, ``c`` free)."""

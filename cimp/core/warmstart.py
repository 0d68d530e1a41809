"""Warm start: the initial guess of a phase, from an earlier phase's plan (or none).

Contract
--------
:meth:`WarmStartMap.guess` receives the phase's transcribed problem, the plans of the
earlier phases (oldest first) and the robot and task, and returns a :class:`Guess`:
either a trajectory (a Plan on the phase's grid, mapped onto the NLP by the problem)
or a full NLP iterate, plus the :class:`~cimp.core.solver.WarmStart` level that tells
the solver how to treat it. Warm starts know nothing of any solver's options.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass

import numpy as np

from cimp.core.component import Component
from cimp.core.solver import WarmStart


@dataclass
class Guess:
    """An initial point: scaled ``x0`` and optional duals, with its warm-start level."""

    x0: np.ndarray
    level: WarmStart = WarmStart.COLD
    lam_x0: np.ndarray | None = None
    lam_g0: np.ndarray | None = None


class WarmStartMap(Component):
    """Base class of warm-start maps. See the module docstring."""

    group = "warmstarts"

    @abstractmethod
    def guess(self, problem, previous: list, robot, task) -> Guess:
        """The initial point of ``problem``."""

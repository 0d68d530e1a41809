"""DynamicsModel: continuous robot dynamics in implicit form, as casadi expressions.

Contract
--------
A model declares its **state** and **control** blocks (named, with bounds and scales
derived from the robot) and gives, for one knot,

* :meth:`DynamicsModel.defects` — the implicit dynamics rows ``F(x, dx, dt, u, f) = 0``
  where ``dx`` is the state difference to the previous knot and ``f`` the world-frame
  contact forces at the contact frames. A transcription chooses *where* the rows are
  evaluated (backward Euler: at the end of the interval);
* :meth:`DynamicsModel.path` — algebraic rows that hold at every knot;
* :meth:`DynamicsModel.configuration` — the configuration ``q`` (for kinematics, costs).

* :meth:`DynamicsModel.velocity` and :meth:`DynamicsModel.torques` — where the joint
  velocity ``v`` and the joint torques ``tau`` live among the blocks (a state of the full
  model, a control of the centroidal one; no torques at all in the centroidal model), so
  a transcription never guesses block names.

The model knows nothing of contacts' complementarity, of the time grid or of solvers.
:meth:`DynamicsModel.create_data` returns the named casadi Functions of one robot
(:class:`cimp.dynamics.symbolic.SymbolicRobot`): the model itself stays immutable and
holds none of them.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field

import numpy as np

from cimp.core.component import Component


@dataclass(frozen=True)
class BlockSpec:
    """A named per-knot variable block: ``dim`` entries with physical bounds and scale."""

    name: str
    dim: int
    lb: np.ndarray | float = -np.inf
    ub: np.ndarray | float = np.inf
    scale: np.ndarray | float = 1.0
    labels: list[str] | None = field(default=None)


@dataclass(frozen=True)
class Defect:
    """A named group of equality rows ``expr == 0``, divided by ``scale``; ``hint`` is
    what a user can change when these rows are the hardest to meet."""

    name: str
    expr: object
    scale: object = 1.0
    labels: list[str] | None = None
    hint: str | None = None


class DynamicsModel(Component):
    """Base class of dynamics models (``full``, ``centroidal``, ...). See the module docstring."""

    group = "dynamics"

    @abstractmethod
    def state_blocks(self, robot) -> list[BlockSpec]:
        """Per-knot state blocks, in order; the first is always ``q`` (nq)."""

    @abstractmethod
    def control_blocks(self, robot) -> list[BlockSpec]:
        """Per-knot control (algebraic) blocks."""

    @abstractmethod
    def defects(self, robot, x: dict, dx: dict, dt, u: dict, forces: dict) -> list[Defect]:
        """Implicit dynamics rows at one knot.

        Parameters
        ----------
        x, u : dict of casadi SX
            State and control blocks at the knot (physical units).
        dx : dict of casadi SX
            ``x - x_prev`` per state block (a tangent vector for ``q``: pinocchio
            ``difference``), over a step of length ``dt``.
        forces : dict
            Contact frame -> world-frame force (3,) in N acting at the frame origin.
        """

    def knot_defects(self, robot, x: dict) -> list[Defect]:
        """The rows of :meth:`defects` that constrain the state of the knot alone (e.g. a
        unit quaternion), by name; none by default. :meth:`defects` includes them; a
        transcription that evaluates :meth:`defects` between knots drops the rows of these
        names there and asks for them at the knots."""
        return []

    def path(self, robot, x: dict, u: dict) -> list[Defect]:
        """Algebraic rows holding at every knot (none by default)."""
        return []

    def configuration(self, x: dict):
        """The configuration ``q`` from the state blocks."""
        return x["q"]

    @abstractmethod
    def initial_values(self, robot, q, v) -> dict[str, np.ndarray]:
        """State and control block values of the robot at ``(q, v)``.

        Used for knot 0 and guesses.
        """

    @abstractmethod
    def velocity(self, x: dict, u: dict):
        """The joint velocity ``v`` (nv) among the state and control blocks of one knot."""

    def torques(self, u: dict):
        """The joint torques ``tau`` (nu) among the control blocks, or ``None`` when the
        model has none (the default)."""
        return None

    @abstractmethod
    def create_data(self, robot):
        """The named casadi Functions of ``robot`` that this model and its callers use.

        The returned object has at least ``rnea(q, v, a, f) -> tau``,
        ``contact_points(q) -> p`` (3, n_contacts), ``com(q)``, ``centroidal_map(q)``,
        ``trunk_height(q)``, ``difference_fn(q0, q1)``, ``integrate_fn(q, dv)`` and the
        symbolic ``model`` (see :class:`cimp.dynamics.symbolic.SymbolicRobot`). Callers
        keep it (a transcribed problem holds its own); the model stores nothing.
        """

    def tangent(self, robot, name: str, prev, cur):
        """Difference ``cur - prev`` of one state block (``q`` uses the manifold difference)."""
        if name == "q":
            return self.create_data(robot).difference_fn(prev, cur)
        return cur - prev

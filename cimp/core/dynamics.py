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

The model knows nothing of contacts' complementarity, of the time grid or of solvers.
Symbolic robot algorithms come from :class:`cimp.dynamics.spatial.SymbolicModel`,
wrapped into named casadi Functions once per robot and cached.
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
    """A named group of equality rows ``expr == 0``, divided by ``scale``."""

    name: str
    expr: object
    scale: object = 1.0
    labels: list[str] | None = None


class DynamicsModel(Component):
    """Base class of dynamics models (``full``, ``centroidal``, ...). See the module docstring."""

    group = "dynamics"
    #: whether the model has joint torques (a ``tau`` control block)
    has_torques: bool = False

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

    def path(self, robot, x: dict, u: dict) -> list[Defect]:
        """Algebraic rows holding at every knot (none by default)."""
        return []

    def configuration(self, x: dict):
        """The configuration ``q`` from the state blocks."""
        return x["q"]

    @abstractmethod
    def initial_values(self, robot, q, v) -> dict[str, np.ndarray]:
        """State and control block values of the robot at ``(q, v)`` (used for knot 0 and guesses)."""

    def tangent(self, robot, name: str, prev, cur):
        """Difference ``cur - prev`` of one state block (``q`` uses the manifold difference)."""
        if name == "q":
            return self.symbolic(robot).difference_fn(prev, cur)
        return cur - prev

    # -- shared symbolic robot, cached per robot -----------------------------------------
    def symbolic(self, robot) -> SymbolicRobot:
        """Named casadi Functions of ``robot`` (built on first use, cached on the robot)."""
        cache = robot.__dict__.setdefault("_cimp_symbolic", None)
        if cache is None:
            cache = SymbolicRobot(robot)
            robot.__dict__["_cimp_symbolic"] = cache
        return cache


class SymbolicRobot:
    """Named casadi Functions of one robot, each built once.

    Attributes (casadi.Function): ``rnea(q, v, a, f) -> tau`` where ``f`` stacks the
    world forces (3 per contact frame, in ``robot.contact_frames`` order);
    ``contact_points(q) -> p`` (3, n_contacts); ``com(q)``; ``centroidal_map(q)`` (6, nv);
    ``trunk_height(q)``; ``difference_fn(q0, q1)``; ``integrate_fn(q, dv)``.
    """

    def __init__(self, robot):
        import time

        import casadi as ca

        from cimp.dynamics.spatial import SymbolicModel

        t0 = time.perf_counter()
        m = SymbolicModel(robot.model)
        self.model = m
        nq, nv, nc = robot.nq, robot.nv, len(robot.contact_frames)
        q, v, a = ca.SX.sym("q", nq), ca.SX.sym("v", nv), ca.SX.sym("a", nv)
        f = ca.SX.sym("f", 3, nc)
        q1, dv = ca.SX.sym("q1", nq), ca.SX.sym("dv", nv)
        fext = {name: f[:, i] for i, name in enumerate(robot.contact_frames)}
        self.rnea = ca.Function("rnea", [q, v, a, f], [m.rnea(q, v, a, fext)],
                                ["q", "v", "a", "f"], ["tau"])
        pts = ca.horzcat(*[m.frame_placement(q, name)[1] for name in robot.contact_frames])
        self.contact_points = ca.Function("contact_points", [q], [pts], ["q"], ["p"])
        self.com = ca.Function("com", [q], [m.com(q)], ["q"], ["com"])
        self.centroidal_map = ca.Function("centroidal_map", [q], [m.centroidal_map(q)], ["q"], ["A"])
        self.trunk_height = ca.Function(
            "trunk_height", [q], [m.frame_placement(q, robot.meta.trunk_frame)[1][2]], ["q"], ["w"])
        self.difference_fn = ca.Function("difference", [q, q1], [m.difference(q, q1)], ["q0", "q1"], ["dq"])
        self.integrate_fn = ca.Function("integrate", [q, dv], [m.integrate(q, dv)], ["q", "dv"], ["q_next"])
        self.build_time = time.perf_counter() - t0

"""Named casadi Functions of one robot (the data a dynamics model creates), built once.

:func:`symbolic_robot` returns the :class:`SymbolicRobot` of a robot, built on first use
and shared by every dynamics model of a robot with the same
:meth:`~cimp.core.component.Component.key` (robots are immutable, so equal keys mean the
same model). It is the ``create_data`` of
the built-in dynamics models.
"""

from __future__ import annotations

import threading
import time

import casadi as ca
import numpy as np

from cimp.dynamics.spatial import SymbolicModel

_CACHE: dict[str, SymbolicRobot] = {}
_LOCK = threading.Lock()


def symbolic_robot(robot) -> SymbolicRobot:
    """The :class:`SymbolicRobot` of ``robot``, built once per robot key in this process."""
    key = robot.key()
    with _LOCK:
        sym = _CACHE.get(key)
        if sym is None:
            sym = _CACHE[key] = SymbolicRobot(robot)
    return sym


class SymbolicRobot:
    """Named casadi Functions of one robot, each built once.

    Attributes (casadi.Function): ``rnea(q, v, a, f) -> tau`` where ``f`` stacks the
    world forces (3 per contact frame, in ``robot.contact_frames`` order);
    ``contact_points(q) -> p`` (3, n_contacts); ``com(q)``; ``centroidal_map(q)`` (6, nv);
    ``centroidal_momentum(q, v)`` (6,: ``centroidal_map(q) @ v``, a smaller graph);
    ``trunk_height(q)``; ``difference_fn(q0, q1)``; ``integrate_fn(q, dv)``.
    """

    def __init__(self, robot):
        t0 = time.perf_counter()
        m = SymbolicModel(robot.model)
        self.model = m
        nq, nv, nc = robot.nq, robot.nv, len(robot.contact_frames)
        q, v, a = ca.SX.sym("q", nq), ca.SX.sym("v", nv), ca.SX.sym("a", nv)
        f = ca.SX.sym("f", 3, nc)
        q1, dv = ca.SX.sym("q1", nq), ca.SX.sym("dv", nv)
        fext = {name: f[:, i] for i, name in enumerate(robot.contact_frames)}
        self.rnea = ca.Function(
            "rnea", [q, v, a, f], [m.rnea(q, v, a, fext)], ["q", "v", "a", "f"], ["tau"]
        )
        pts = ca.horzcat(*[m.frame_placement(q, name)[1] for name in robot.contact_frames])
        self.contact_points = ca.Function("contact_points", [q], [pts], ["q"], ["p"])
        self.com = ca.Function("com", [q], [m.com(q)], ["q"], ["com"])
        self.centroidal_map = ca.Function(
            "centroidal_map", [q], [m.centroidal_map(q)], ["q"], ["A"]
        )
        self.centroidal_momentum = ca.Function(
            "centroidal_momentum", [q, v], [m.centroidal_momentum(q, v)], ["q", "v"], ["h"]
        )
        self.trunk_height = ca.Function(
            "trunk_height", [q], [m.frame_placement(q, robot.meta.trunk_frame)[1][2]], ["q"], ["w"]
        )
        self.difference_fn = ca.Function(
            "difference", [q, q1], [m.difference(q, q1)], ["q0", "q1"], ["dq"]
        )
        self.integrate_fn = ca.Function(
            "integrate", [q, dv], [m.integrate(q, dv)], ["q", "dv"], ["q_next"]
        )
        self.frames = list(robot.contact_frames)
        self.build_time = time.perf_counter() - t0

    def contact_tracks(self, q) -> dict:
        """Positions of every contact frame at the configurations ``q`` (K, nq), one
        evaluation of :attr:`contact_points` over all K columns: ``{frame: (K, 3)}``."""
        q = np.atleast_2d(np.asarray(q, float))
        pts = np.array(self.contact_points(q.T)).reshape(3, q.shape[0], len(self.frames))
        return {f: pts[:, :, i].T.copy() for i, f in enumerate(self.frames)}

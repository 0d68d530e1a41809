"""Terrain: the world's surfaces, exactly (for checks) and as the NLP sees them.

Contract
--------
* :meth:`Terrain.geometry` returns the **exact** geometry as data,
  ``{ground_height, boxes: [{min: [x, y, z], max: [x, y, z]}]}``: the solid is the
  half-space below the ground united with the boxes. This is what plans are judged
  against and what ``plan.json`` records.
* :meth:`Terrain.surfaces` returns the surfaces that can carry a contact force, in
  the form the NLP uses (casadi expressions of the contact point).
* :meth:`Terrain.solids` returns, per solid the NLP must keep the point out of, the
  outward signed distances of the point to its faces; the point is outside when at
  least one is >= 0 (the contact model poses this exactly).

A terrain whose NLP form differs from its exact geometry (a smoothed step used to
explore) says so in :attr:`Terrain.relaxed`; the exact geometry stays the truth.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from cimp.core.component import Component
from cimp.core.geometry import terrain_distance, terrain_height


@dataclass(frozen=True)
class Surface:
    """A contact surface in NLP form.

    Attributes
    ----------
    name : str
        e.g. ``ground`` or ``box0.top``.
    gap : callable
        ``gap(p) -> SX`` signed distance of the point ``p`` (3,) along the normal (m).
    normal : callable
        ``normal(p) -> SX (3,)`` unit outward normal, world frame.
    region : callable or None
        ``region(p) -> list of SX``: the surface carries force only where all are >= 0
        (m); ``None`` means everywhere.
    nonnegative_gap : bool
        Whether ``gap(p) >= 0`` must hold everywhere (true for the ground; false for a
        box top, which a point beside the box is below).
    """

    name: str
    gap: Callable
    normal: Callable
    region: Callable | None = None
    nonnegative_gap: bool = True


@dataclass(frozen=True)
class Solid:
    """A solid the contact point must stay out of: outside iff ``max_i faces(p)[i] >= 0``."""

    name: str
    faces: Callable  # p -> list of SX (outward signed distances to face planes, m)
    #: indices into ``faces`` of the faces a contact point may rest on (a box's top); a
    #: clearance margin keeps the point that far from the other faces only
    supports: tuple[int, ...] = ()


class Terrain(Component):
    """Base class of terrains. See the module docstring for the contract."""

    group = "terrains"
    #: true when the NLP form is a relaxation of the exact geometry
    relaxed: bool = False

    @abstractmethod
    def geometry(self) -> dict:
        """Exact geometry ``{ground_height, boxes: [{min, max}]}``."""

    @abstractmethod
    def surfaces(self, axes: list[str]) -> list[Surface]:
        """Force-carrying surfaces for a contact point moving along world ``axes``."""

    def solids(self, axes: list[str]) -> list[Solid]:
        """Solids to keep out of, besides the surfaces' nonnegative gaps (none by default)."""
        return []

    def exploration(self, smoothing: float) -> dict | None:
        """``{kind, params}`` of a relaxed variant of this terrain for exploring phases,
        with edges smoothed over ``smoothing`` metres; ``None`` if it has no edges."""
        return None

    # -- exact, numeric -----------------------------------------------------------
    def distance(self, p) -> float:
        """Exact signed distance (m) of point ``p`` (3,) to the solid, positive outside."""
        return terrain_distance(self.geometry(), p)[0]

    def height(self, x: float, y: float = 0.0) -> float:
        """Exact height of the terrain top at ``(x, y)`` (m)."""
        return terrain_height(self.geometry(), x, y)


AXIS = {"x": 0, "y": 1, "z": 2}


def vertical():
    """Constant upward normal, for horizontal surfaces."""
    return lambda p: ca.DM([0.0, 0.0, 1.0])

"""Built-in terrains: ``flat``, ``step``, ``boxes`` (exact) and ``smooth_step`` (relaxed)."""

from __future__ import annotations

from typing import Literal

import casadi as ca
from pydantic import BaseModel, ConfigDict, Field, model_validator

from cimp.core.component import Finite, NonNegative, Positive
from cimp.core.terrain import AXIS, Solid, Surface, Terrain, vertical


class Box(BaseModel):
    """An axis-aligned box, corners ``min`` and ``max`` (m, world frame)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    min: tuple[Finite, Finite, Finite]
    max: tuple[Finite, Finite, Finite]

    @model_validator(mode="after")
    def _ordered(self):
        # ``not a < b`` (rather than ``a >= b``) also refuses NaN, should one get here
        if not all(a < b for a, b in zip(self.min, self.max)):
            raise ValueError(f"box min {self.min} must be below max {self.max} on every axis")
        return self


class BoxesTerrain(Terrain):
    """Flat ground at ``ground_height`` plus axis-aligned boxes, posed exactly.

    NLP form: the ground (``z - ground_height >= 0``) and each box top are surfaces; a
    box top carries force only at least ``edge_margin`` inside its edges (so a plan
    cannot stand on the corner from just outside the box); each box is a solid whose
    faces keep the point outside.
    """

    class Config(Terrain.Config):
        ground_height: Finite = 0.0
        """Height of the ground plane (m)."""
        boxes: list[Box] = Field(default_factory=list)
        """The boxes standing on the ground."""
        edge_margin: NonNegative = 0.005
        """How far inside a box top's edges its force may act (m)."""

    def _boxes(self) -> list[Box]:
        return list(self.config.boxes)

    def geometry(self):
        return {
            "ground_height": self.config.ground_height,
            "boxes": [{"min": list(b.min), "max": list(b.max)} for b in self._boxes()],
        }

    def surfaces(self, axes):
        g0 = self.config.ground_height
        out = [Surface("ground", lambda p: p[2] - g0, vertical())]
        m = getattr(self.config, "edge_margin", 0.0)
        for i, b in enumerate(self._boxes()):
            top = b.max[2]
            hor = [AXIS[a] for a in axes if a in ("x", "y")]

            def region(p, b=b, hor=hor):
                rows = []
                for j in hor:
                    rows += [p[j] - (b.min[j] + m), (b.max[j] - m) - p[j]]
                return rows

            out.append(
                Surface(
                    f"box{i}.top",
                    lambda p, top=top: p[2] - top,
                    vertical(),
                    region,
                    nonnegative_gap=False,
                )
            )
        return out

    def solids(self, axes):
        out = []
        for i, b in enumerate(self._boxes()):
            hor = [AXIS[a] for a in axes if a in ("x", "y")]

            def faces(p, b=b, hor=hor):
                rows = [p[2] - b.max[2]]
                for j in hor:
                    rows += [b.min[j] - p[j], p[j] - b.max[j]]
                return rows

            out.append(Solid(f"box{i}", faces, supports=(0,)))
        return out


class FlatTerrain(BoxesTerrain):
    """Flat ground at ``ground_height`` (m)."""

    class Config(Terrain.Config):
        ground_height: Finite = 0.0
        """Height of the ground plane (m)."""

    def _boxes(self):
        return []

    def geometry(self):
        return {"ground_height": self.config.ground_height, "boxes": []}


class StepTerrain(BoxesTerrain):
    """A box step of ``height`` whose front edge is at ``x = edge_x``, extending forward.

    The box spans ``x`` in ``[edge_x, edge_x + length]`` and ``y`` in ``[-width/2, width/2]``.
    """

    class Config(Terrain.Config):
        height: Positive = 0.10
        """Step height above the ground (m)."""
        edge_x: Finite = 0.125
        """x of the step's front edge (m)."""
        length: Positive = 1.0
        """Extent of the step along x (m)."""
        width: Positive = 1.0
        """Extent of the step along y (m)."""
        ground_height: Finite = 0.0
        """Height of the ground plane (m)."""
        edge_margin: NonNegative = 0.005
        """How far inside the step top's edges its force may act (m)."""

    def exploration(self, smoothing):
        return {
            "kind": "smooth_step",
            "params": {**self.config.model_dump(), "smoothing": smoothing},
        }

    def _boxes(self):
        c = self.config
        g = c.ground_height
        return [
            Box(
                min=(c.edge_x, -c.width / 2, g),
                max=(c.edge_x + c.length, c.width / 2, g + c.height),
            )
        ]


class SmoothStepTerrain(StepTerrain):
    """The step of :class:`StepTerrain`, relaxed: one smooth surface for exploration.

    NLP form: a single surface of height ``ground + height * (s(x - c) - s(x - c -
    length))`` with ``c = edge_x + shift`` the ramp centre and ``s`` the ramp profile
    over ``smoothing`` metres:

    * ``smoothstep`` (default): the C1 ``3 u^2 - 2 u^3`` of ``u = clip((x - c) / smoothing
      + 1/2, 0, 1)``; it rises from the ground to the top over ``smoothing`` metres
      centred on ``c`` and is exactly flat elsewhere, so a robot standing on the ground
      away from the ramp stands on this surface too.
    * ``logistic``: ``1 / (1 + exp(-4 (x - c) / smoothing))`` (the same slope at
      ``c``), never flat: a foot anywhere on the ground side sees a (small) slope up
      towards the step. With ``anchor_x`` the profile is shifted down so that the
      surface is exactly at the ground at ``x = anchor_x`` (e.g. the initial foot,
      whose knot is fixed) and below it behind: ``s(x) = (L(x) - L(a)) / (1 - L(a))``,
      the top still at ``height`` (the far edge, ``length`` away, falls with the same
      profile, less its value at the anchor: zero there, and with ``clamp`` behind it).

    Its gap is the vertical distance, its normal the profile's (the force's frame: or the
    vertical, ``force_frame``). The foot can slide up
    the ramp, which gives the solver a gradient towards the step top that the exact
    box (whose top is reached from the ground only by leaving it) does not. A ``shift``
    of ``-smoothing / 2`` puts the whole ramp in front of the edge (it reaches the top
    at the edge). The exact geometry (for checks, plots and the next phase) remains the
    box.
    """

    relaxed = True

    class Config(StepTerrain.Config):
        smoothing: Positive = 0.02
        """Width of the ramp (m)."""
        shift: Finite = 0.0
        """Ramp centre relative to the edge (m); negative moves it to the ground side."""
        profile: Literal["smoothstep", "logistic"] = "smoothstep"
        """Ramp profile: compact ``smoothstep`` or everywhere-sloped ``logistic``."""
        anchor_x: Finite | None = None
        """``logistic`` only: x where the surface meets the ground exactly (m); behind it
        the surface is below the ground. ``None``: no shift (the surface is slightly above
        the ground everywhere)."""
        clamp: bool = False
        """``logistic`` with ``anchor_x``: keep the surface at the ground behind the anchor
        (not below it), so that every contact starting on the ground behind the anchor (a
        quadruped's hind feet) starts exactly on the relaxed surface too."""
        force_frame: Literal["surface", "vertical"] = "surface"
        """The frame of the contact force on the ramp: ``surface``, its normal and tangents
        (the ramp is a contact surface like any other); ``vertical``, the world vertical
        and the horizontal axes, the frame of every surface the foot can end on (ground,
        box top). Where the ramp slopes, ``surface`` lets the force bound and the friction
        cone lean with it: a push-off from the slope at the standing foot can exceed the
        normal-force bound the exact ground has by the friction share (HyL: 5.12 body
        weights vertical against 4). ``vertical`` judges the bound and the cone as the
        exact surfaces do (docs/benchmarks.md)."""

    def _ramp(self, d):
        c = self.config
        if c.profile == "smoothstep":
            u = ca.fmin(ca.fmax(d / c.smoothing + 0.5, 0.0), 1.0)
            return u * u * (3 - 2 * u)
        return 1.0 / (1.0 + ca.exp(-4.0 * d / c.smoothing))

    def _profile(self, x):
        c = self.config
        centre = c.edge_x + c.shift

        rise = self._ramp(x - centre)
        fall = self._ramp(x - centre - c.length)
        if c.profile == "logistic" and c.anchor_x is not None:
            a = float(self._ramp(c.anchor_x - centre))
            rise = (rise - a) / (1.0 - a)
            if c.clamp:
                rise = ca.fmax(rise, 0.0)
            # the surface stays exactly at the ground at the anchor (and, clamped, behind
            # it) however wide the ramp: a wide ramp's far edge reaches back to the anchor
            b = float(self._ramp(c.anchor_x - centre - c.length))
            if c.clamp:
                fall = ca.fmax(fall - b, 0.0)
            elif b > 1e-15:  # below that, its value at the anchor is under 1e-15 heights
                fall = fall - b
        return c.ground_height + c.height * (rise - fall)

    def surfaces(self, axes):
        def gap(p):
            return p[2] - self._profile(p[0])

        def normal(p):
            x = ca.SX.sym("x")
            slope = ca.Function("slope", [x], [ca.jacobian(self._profile(x), x)])(p[0])
            n = ca.vertcat(-slope, 0, 1)
            return n / ca.norm_2(n)

        if self.config.force_frame == "vertical":
            return [Surface("step", gap, vertical())]
        return [Surface("step", gap, normal)]

    def solids(self, axes):
        return []

    def exploration(self, smoothing):
        return None

"""Built-in recipes: ``single`` (the baseline) and ``hierarchical`` (the paper's)."""

from __future__ import annotations

from pydantic import Field

from cimp.core.config import ComponentSpec, PhaseSpec
from cimp.core.recipe import Recipe


def _eps(value):
    return {"eps": value}


class Single(Recipe):
    """One full-dynamics phase from the standing guess (the paper's baseline)."""

    class Config(Recipe.Config):
        eps: float | list[float] = 1.0e-4
        """Relaxation eps (body-weight metres) or a continuation schedule."""
        relaxation: str = "scholtes"
        """Relaxation kind."""
        solver: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="ipopt"))
        """Solver of the phase."""

    def phases(self, terrain_spec):
        c = self.config
        return [PhaseSpec(name="full", relaxation=ComponentSpec(kind=c.relaxation, params=_eps(c.eps)),
                          solver=c.solver)]


class Hierarchical(Recipe):
    """The paper's scheme: a centroidal phase, then the full phase warm-started from it.

    The centroidal phase explores: it has no joint torques (only joint position and
    velocity limits), and — with ``relax_terrain`` — sees the terrain's relaxed variant
    (a step becomes a smooth ramp, :class:`~cimp.contacts.terrains.SmoothStepTerrain`)
    so that a foothold on a step top is reachable by sliding the foot up the ramp
    rather than by a combinatorial jump over an edge. The full phase then sees the
    exact terrain and starts from the centroidal plan (``centroidal_to_full``: q, v,
    forces; tau by inverse dynamics), solved with IPOPT's warm-start options.
    """

    class Config(Recipe.Config):
        centroidal_eps: float | list[float] = 1.0e-4
        """eps (schedule) of the centroidal phase (body-weight metres)."""
        full_eps: float | list[float] = 1.0e-4
        """eps (schedule) of the full phase."""
        relax_terrain: bool = True
        """Explore on the terrain's relaxed variant in the centroidal phase."""
        smoothing: float = Field(default=0.02, gt=0.0)
        """Edge smoothing of the relaxed terrain (m)."""
        solver: ComponentSpec = Field(default_factory=lambda: ComponentSpec(kind="ipopt"))
        """Solver of both phases."""

    def phases(self, terrain_spec):
        from cimp.core.config import build

        c = self.config
        explore = None
        if c.relax_terrain:
            relaxed = build("terrains", terrain_spec, "terrain").exploration(c.smoothing)
            explore = ComponentSpec(**relaxed) if relaxed else None
        return [
            PhaseSpec(name="centroidal", dynamics=ComponentSpec(kind="centroidal"),
                      relaxation=ComponentSpec(kind="scholtes", params=_eps(c.centroidal_eps)),
                      solver=c.solver, terrain=explore),
            PhaseSpec(name="full", relaxation=ComponentSpec(kind="scholtes", params=_eps(c.full_eps)),
                      solver=c.solver, warmstart=ComponentSpec(kind="centroidal_to_full")),
        ]

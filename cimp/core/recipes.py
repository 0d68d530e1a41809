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

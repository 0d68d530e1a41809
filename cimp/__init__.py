"""cimp: contact-implicit trajectory optimization for legged robots.

``cimp.Planner`` (:class:`cimp.planner.Planner`) builds a config once and plans and
replans it; it is imported on first use, so ``import cimp`` stays light.
"""

__all__ = ["Planner"]


def __getattr__(name):
    if name == "Planner":
        from cimp.planner import Planner

        return Planner
    raise AttributeError(f"module 'cimp' has no attribute {name!r}")

"""Conformance checks for cimp's own components and for plugin authors.

``check_symbolic_model(model)`` compares the casadi algorithms built from a pinocchio
model with pinocchio's own; ``check_robot(robot)`` checks a robot plugin end to end.
"""

from cimp.testing.dynamics import check_symbolic_model
from cimp.testing.robots import check_robot

__all__ = ["check_robot", "check_symbolic_model"]

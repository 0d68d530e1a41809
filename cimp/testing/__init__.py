"""Conformance checks for cimp's own components and for plugin authors.

``check_symbolic_model(model)`` compares the casadi algorithms built from a pinocchio
model with pinocchio's own; ``check_robot(robot)`` checks a robot plugin end to end;
``check_dynamics_model``, ``check_contact_model``, ``check_relaxation`` and
``check_solver`` check the other plugin kinds through their contracts. Each raises an
``AssertionError`` naming the failed property and returns the measured quantities.
"""

from cimp.testing.components import (
    check_contact_model,
    check_dynamics_model,
    check_relaxation,
    check_solver,
)
from cimp.testing.dynamics import check_symbolic_model
from cimp.testing.robots import check_robot

__all__ = [
    "check_contact_model",
    "check_dynamics_model",
    "check_relaxation",
    "check_robot",
    "check_solver",
    "check_symbolic_model",
]

"""Reusable checks for cimp components and plugins."""

from cimp.testing.dynamics import check_symbolic_model

__all__ = ["check_symbolic_model"]

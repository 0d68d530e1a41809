"""Casadi rigid-body algorithms built from pinocchio models, and the dynamics models on them."""

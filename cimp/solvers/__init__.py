"""Solver backends: IPOPT (default) and casadi's SQP method, through casadi ``nlpsol``."""

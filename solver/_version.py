"""Solver version stamped on every stored result."""

SOLVER_VERSION = "0.1.0"

"""Errors the solver raises; each message names the field or quantity and the rule."""

from __future__ import annotations


class SolverError(Exception):
    """Base class of the solver's own errors."""


class StabilityError(SolverError, ValueError):
    """The time step is unstable for the model's highest frequency."""

    def __init__(self, message: str, max_stable_dt: float):
        super().__init__(message)
        self.max_stable_dt = max_stable_dt


class BlowUpError(SolverError, FloatingPointError):
    """The integration produced non-finite or absurd values."""

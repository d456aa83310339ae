"""Zhai's explicit two-step integration, eqs (14)–(16), over arrays with any trailing shape.

A small contract after scipy.integrate._ivp: the caller supplies ``accelerations(step, y, out)``
and an ``observe(step, y, a)`` hook; the integrator returns an `IntegrationResult` with a
status code and message. Blow-up (non-finite or absurd displacements) ends the run with a
failure status instead of numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import BlowUpError, StabilityError

STATUS_MESSAGES = {0: "the passage was integrated to the end", -1: "integration blew up", 1: "cancelled"}


@dataclass(frozen=True)
class IntegrationResult:
    status: int
    message: str
    n_steps: int


def zhai_stability_limit(psi: float = 0.5, phi: float = 0.5) -> float:
    """Largest Ω = ω Δt for which the undamped Zhai scheme stays bounded (spectral radius ≤ 1).

    Found by bisection on the amplification matrix of x'' = −ω² x; 2.0 for ψ = φ = ½.
    """

    def radius(w: float) -> float:
        w2 = w * w
        a = np.array([[1 - (0.5 + psi) * w2, 1.0, -psi], [-(1 + phi) * w2, 1.0, -phi], [-w2, 0.0, 0.0]])
        return float(np.max(np.abs(np.linalg.eigvals(a))))

    lo, hi = 1e-3, 4.0
    while radius(hi) <= 1 + 1e-9:
        hi *= 2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radius(mid) <= 1 + 1e-9 else (lo, mid)
    return lo


def check_time_step(dt: float, omega_max: float, psi: float, phi: float) -> float:
    """Raise `StabilityError` when dt exceeds the stable limit for ω_max; return that limit."""
    dt_max = zhai_stability_limit(psi, phi) / omega_max
    if dt > dt_max:
        raise StabilityError(
            f"settings.dt = {dt:.3g} s is unstable for the model's highest frequency "
            f"{omega_max / (2 * np.pi):.4g} Hz; the largest stable dt is {dt_max:.3g} s",
            max_stable_dt=dt_max,
        )
    return dt_max


def zhai(
    y: np.ndarray,
    n_steps: int,
    dt: float,
    accelerations: Callable[[int, np.ndarray, np.ndarray], None],
    observe: Callable[[int, np.ndarray, np.ndarray], None],
    *,
    psi: float = 0.5,
    phi: float = 0.5,
    blowup_limit: float = 0.5,
    check_every: int = 200,
    should_stop: Callable[[int], bool] | None = None,
) -> IntegrationResult:
    """Integrate y[..., 0, ...] (displacement) / y[..., 1, ...] (velocity) in place.

    ``y`` has shape (n_dof, 2, *rest); ``accelerations(step, y, out)`` fills out (n_dof, *rest).
    Step 0 is the initial state (eq. 14); step 1 uses eq. (15); later steps eq. (16).
    """
    a = np.empty_like(y[:, 0])
    a_prev = np.empty_like(a)
    x, v = y[:, 0], y[:, 1]
    c_x0, c_x1 = (0.5 + psi) * dt * dt, psi * dt * dt
    c_v0, c_v1 = (1 + phi) * dt, phi * dt
    accelerations(0, y, a)
    observe(0, y, a)
    a_prev[...] = a  # eq. (15): the first step has no A_{n-2} term
    for n in range(1, n_steps + 1):
        x += dt * v
        x += c_x0 * a - c_x1 * a_prev
        v += c_v0 * a - c_v1 * a_prev
        a_prev, a = a, a_prev
        accelerations(n, y, a)
        observe(n, y, a)
        if n % check_every == 0 or n == n_steps:
            peak = np.max(np.abs(x))
            if not np.isfinite(peak) or not np.all(np.isfinite(a)) or peak > blowup_limit:
                raise BlowUpError(
                    f"the integration blew up at t = {n * dt:.4f} s (step {n}): "
                    f"max |displacement| = {peak:.3g} m exceeds {blowup_limit} m or is not finite"
                )
            if should_stop is not None and should_stop(n):
                return IntegrationResult(1, STATUS_MESSAGES[1], n)
    return IntegrationResult(0, STATUS_MESSAGES[0], n_steps)

"""Zhai's explicit two-step integration, eqs (14)–(16): stability limit and result contract.

The stepping itself runs in the compiled kernel (`_kernel.run_steps`); this module holds
what is independent of the model: the stable-step bound of the scheme for given ψ, φ and
the small result record (status code and message, after scipy.integrate._ivp).
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from .errors import StabilityError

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

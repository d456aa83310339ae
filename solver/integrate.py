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


def _spectral_radius(w: float, c: float, psi: float, phi: float) -> float:
    """Spectral radius of one Zhai step for x'' = −ω²x − c x' with h = 1 (W = ωΔt, C = cΔt)."""
    w2 = w * w
    ax, av = 0.5 + psi, 1 + phi
    m = np.array([[1 - ax * w2, 1 - ax * c, -psi], [-av * w2, 1 - av * c, -phi], [-w2, -c, 0.0]])
    return float(np.max(np.abs(np.linalg.eigvals(m))))


def zhai_stability_limit(psi: float = 0.5, phi: float = 0.5, damping_ratio: float = 0.0) -> float:
    """Largest Ω = ω Δt for which the Zhai scheme stays bounded (spectral radius ≤ 1).

    Bisection on the amplification matrix of x'' = −ω²x − 2ζωx'; Ω = 2 for ψ = φ = ½ undamped,
    less with damping (explicit schemes lose stability to strong damping).
    """
    radius = lambda w: _spectral_radius(w, 2 * damping_ratio * w, psi, phi)  # noqa: E731
    lo, hi = 1e-4, 4.0
    while radius(hi) <= 1 + 1e-9:
        hi *= 2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radius(mid) <= 1 + 1e-9 else (lo, mid)
    return lo


def check_time_step(dt: float, omega_max: float, psi: float, phi: float, damping_max: float = 0.0) -> float:
    """Raise `StabilityError` when dt exceeds the stable limit; return that limit [s].

    ``omega_max`` is the highest circular frequency of the model and ``damping_max`` the
    largest damping rate (spectral radius of M⁻¹C) [1/s]; they are combined as one mode
    with ζ = c/(2ω) (conservative when the stiffest mode is also the most damped).
    """
    zeta = min(damping_max / (2 * omega_max), 5.0) if omega_max > 0 else 0.0
    dt_max = zhai_stability_limit(psi, phi, zeta) / omega_max
    if dt > dt_max:
        raise StabilityError(
            f"settings.dt = {dt:.3g} s is unstable for the model's highest frequency "
            f"{omega_max / (2 * np.pi):.4g} Hz; the largest stable dt is {dt_max:.3g} s",
            max_stable_dt=dt_max,
        )
    return dt_max

"""Equivalent extreme-value event vs Monte Carlo; exceedances and EN 1990 A2 limits."""

import numpy as np
import pytest

from solver.stochastic import (
    CODE_LIMITS,
    RandomParameter,
    code_limit_exceedances,
    exceedance_probability,
    extreme_value_distribution,
    representative_point_set,
)

A = RandomParameter(path="amplitude", distribution="lognormal", mean=1.0, cov=0.2)
W = RandomParameter(path="omega", distribution="uniform", lower=np.pi / 4, upper=3 * np.pi / 4)


def _w_closed_form(a: np.ndarray, w: np.ndarray) -> np.ndarray:
    """max_{t in [0, 1]} |a sin(w t)|: a if the peak pi/2 is reached, else a sin(w)."""
    return a * np.where(w >= np.pi / 2, 1.0, np.sin(w))


def _mc_cdf(w_grid: np.ndarray) -> np.ndarray:
    rng = np.random.default_rng(12345)
    u = rng.random((100_000, 2))
    samples = np.sort(_w_closed_form(A.ppf(u[:, 0]), W.ppf(u[:, 1])))
    return np.searchsorted(samples, w_grid, side="right") / samples.size


@pytest.mark.parametrize(("virtual_process", "n_points", "n_grid"), [("linear", 300, 501), ("sine", 150, 201)])
def test_extreme_value_cdf_matches_monte_carlo(virtual_process: str, n_points: int, n_grid: int) -> None:
    """X(t) = A sin(w t), t in [0, 1]; PDEM CDF of max|X| vs 1e5-sample MC.

    Tolerance 0.02 (brief): MC sampling error is ~0.004 (DKW 95 %), the rest is the
    finite point set and the TVD smoothing (measured 0.007 linear, 0.006 sine).
    """
    ps = representative_point_set([A, W], n_points)
    t = np.linspace(0.0, 1.0, 1001)
    x = ps.points[:, :1] * np.sin(ps.points[:, 1:2] * t[None, :])
    w_grid = np.linspace(0.0, 2.5, n_grid)
    pdf, cdf = extreme_value_distribution(x, ps.probabilities, w_grid, virtual_process=virtual_process)
    assert np.max(np.abs(cdf - _mc_cdf(w_grid))) < 0.02
    assert cdf[-1] <= 1.0 and np.all(np.diff(cdf) >= -1e-12)
    assert np.sum(pdf) * (w_grid[1] - w_grid[0]) == pytest.approx(1.0, abs=1e-3)


def test_cdf_short_grid_ends_below_one() -> None:
    w = np.linspace(0.5, 1.5, 11)
    _, cdf = extreme_value_distribution(w, np.full(11, 1 / 11), np.linspace(0.0, 1.0, 201))
    assert 0.45 < cdf[-1] < 0.6  # only about half of the mass is below 1.0


def test_exceedance_and_code_limits() -> None:
    prob = np.array([0.2, 0.3, 0.5])
    deck = np.array([[0.0, 3.0, -1.0], [0.0, -4.0, 1.0], [0.0, 5.5, 0.0]])  # peaks 3, 4, 5.5 m/s^2
    assert exceedance_probability(deck, prob, 3.5) == pytest.approx(0.8)
    out = code_limit_exceedances(prob, deck_acceleration=deck, carbody_acceleration=[0.9, 1.2, 2.1])
    assert out == pytest.approx(
        {"deck_ballasted": 0.8, "deck_direct_fastened": 0.5, "carbody_very_good": 0.8,
         "carbody_good": 0.5, "carbody_acceptable": 0.5}
    )
    assert CODE_LIMITS["deck_ballasted"][1] == 3.5 and CODE_LIMITS["carbody_good"][1] == 1.3
    assert set(code_limit_exceedances(prob, carbody_acceleration=[0.1, 0.2, 0.3])) == {
        "carbody_very_good", "carbody_good", "carbody_acceptable"}
    with pytest.raises(ValueError):
        code_limit_exceedances(prob)

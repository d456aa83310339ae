"""The paper's deterministic case (§6.2, Figs 4–8) on the smooth track.

The paper's curves include one irregularity sample it does not publish, so the checks are
on what the physics fixes: where the peaks are and how large the displacement is.
"""

from __future__ import annotations

import numpy as np
import pytest

import solver

SPEEDS = (80.0, 100.0, 110.0, 130.0, 300.0, 330.0, 340.0, 350.0, 380.0)


@pytest.fixture(scope="module")
def sweep() -> dict[float, solver.Response]:
    case = solver.paper_case(irregularity=False)
    return {v: solver.simulate(case, v) for v in SPEEDS}


def test_midspan_displacement_at_340_kmh_is_about_3_1_mm(sweep):
    """Paper: 4.51 mm stochastic is +45 % over the deterministic value, i.e. ≈ 3.1 mm; ±5 %
    because the paper's value includes its irregularity sample."""
    assert sweep[340.0].maxima()["bridge_displacement_max"] == pytest.approx(3.1e-3, rel=0.05)


def test_bridge_acceleration_peaks_at_the_primary_resonance_and_near_a_third_of_it(sweep):
    """Fig. 4: the peak between 330 and 350 km/h (v_br = 346 km/h) and a sub-resonance near v_br/3 ≈ 115 km/h."""
    acc = {v: r.maxima()["bridge_acceleration_filtered_max"] for v, r in sweep.items()}
    high = {v: a for v, a in acc.items() if v >= 300}
    assert 330 <= max(high, key=high.get) <= 350
    assert acc[110.0] > 1.5 * max(acc[80.0], acc[130.0])
    assert acc[340.0] > 2 * acc[300.0] and acc[340.0] > 1.5 * acc[380.0]


def test_carbody_peaks_near_pitch_resonance_and_near_340_kmh(sweep):
    """Fig. 6: car-body peaks near v_pr ≈ 100 km/h and near the train-induced resonance."""
    car = {v: r.maxima()["carbody_acceleration_max"] for v, r in sweep.items()}
    assert max(car[100.0], car[110.0]) > 1.25 * max(car[80.0], car[130.0])
    assert car[340.0] > 1.25 * max(car[300.0], car[380.0])


def test_last_car_is_excited_more_than_the_first_at_resonance(sweep):
    """Fig. 8: at v_br the bridges, set in resonance by the front cars, shake the last car harder
    (paper: 1.48× with its irregularity; here the smooth track must give clearly > 1)."""
    a = np.abs(sweep[340.0].carbody_acceleration)
    assert a[-1].max() > 1.2 * a[0].max()


def test_paper_case_with_irregularity_is_in_the_range_of_table_4():
    """Table 4/5 deterministic values at 340 km/h: 0.169 g deck (raw midspan) and 0.031 g car body.

    The paper's irregularity sample is not published: seeds 0–2 of the TB/T 3352 spectrum give
    0.133–0.151 g, so the bounds are ±30 % for the deck and 0.5–1.5× for the car body.
    """
    m = solver.simulate(solver.paper_case(), 340.0).maxima()
    g = 9.81
    assert 0.7 * 0.169 < m["bridge_acceleration_max"] / g < 1.3 * 0.169
    assert 0.5 * 0.031 < m["carbody_acceleration_max"] / g < 1.5 * 0.031
    assert m["bridge_displacement_max"] == pytest.approx(3.1e-3, rel=0.05)

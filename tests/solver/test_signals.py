"""Tests for solver.signals."""

import numpy as np
import pytest

from solver import signals as sg

FS = 1000.0  # Hz
T = np.arange(0, 4.0, 1 / FS)  # 4 s -> 0.25 Hz bins


@pytest.mark.parametrize("hann", [False, True])
def test_amplitude_of_pure_sine(hann: bool) -> None:
    """A 0.3 m/s^2 sine at 12.5 Hz (on a bin) plus an offset reads 0.3 at 12.5 Hz.

    Tolerance 1 %: on a bin both windows are exact up to rounding; a missing
    single-sided factor 2 or window gain correction would be off by >= 50 %.
    """
    x = 0.3 * np.sin(2 * np.pi * 12.5 * T + 0.4) + 0.05
    f, a = sg.amplitude_spectrum(T, x, hann=hann)
    k = np.argmax(a[1:]) + 1
    assert f[k] == pytest.approx(12.5)
    assert a[k] == pytest.approx(0.3, rel=0.01)
    assert a[0] == pytest.approx(0.05, rel=0.01)
    assert f[-1] == pytest.approx(FS / 2)


def test_amplitude_spectrum_last_axis() -> None:
    """Several channels at once: each row gives its own amplitude (1 %)."""
    x = np.vstack([1.0 * np.cos(2 * np.pi * 5 * T), 2.0 * np.cos(2 * np.pi * 5 * T)])
    f, a = sg.amplitude_spectrum(T, x)
    k = np.argmin(np.abs(f - 5.0))
    np.testing.assert_allclose(a[:, k], [1.0, 2.0], rtol=0.01)


def test_amplitude_spectrum_rejects_nonuniform_time() -> None:
    with pytest.raises(ValueError, match="uniformly"):
        sg.amplitude_spectrum([0.0, 0.1, 0.3], [0.0, 1.0, 0.0])


def test_lowpass_keeps_5hz_removes_100hz() -> None:
    """30 Hz, 4th-order zero-phase filter: 5 Hz kept within 1 %, 100 Hz below 1 %.

    Theory for the forward-backward filter: |H|^2 = 1/(1 + (f/fc)^8), i.e. 1 - 3e-7
    at 5 Hz and 7e-5 at 100 Hz.  Amplitudes measured away from the ends (0.5 s).
    Zero phase: the kept sine matches the input within 1 % (a one-sample delay
    would already differ by 3 %).
    """
    keep = np.sin(2 * np.pi * 5 * T)
    drop = np.sin(2 * np.pi * 100 * T)
    out_keep = sg.lowpass(keep, FS, 30.0)
    out_drop = sg.lowpass(drop, FS, 30.0)
    mid = slice(500, -500)
    assert np.abs(out_keep[mid]).max() == pytest.approx(1.0, rel=0.01)
    assert np.abs(out_drop[mid]).max() < 0.01
    assert np.abs(out_keep[mid] - keep[mid]).max() < 0.01
    both = sg.lowpass(np.vstack([keep, drop]), FS, 30.0)
    np.testing.assert_allclose(both[0], out_keep)


def test_lowpass_rejects_bad_cutoff() -> None:
    with pytest.raises(ValueError, match="Nyquist"):
        sg.lowpass(np.zeros(100), FS, 600.0)


def test_deck_filter_cutoff() -> None:
    """max(30 Hz, 1.5 f0, f3): each term can govern."""
    assert sg.deck_filter_cutoff_hz(3.0, 27.0) == 30.0
    assert sg.deck_filter_cutoff_hz(25.0, 36.0) == 37.5
    assert sg.deck_filter_cutoff_hz(5.0, 45.0) == 45.0


def test_decimation_keeps_global_peak() -> None:
    """The global max |x| survives exactly, with its time; size <= max_points."""
    rng = np.random.default_rng(0)
    x = rng.normal(size=100_003)
    x[54_321] = -9.0
    t = np.arange(x.size) * 1e-4
    td, xd, factor = sg.decimate_uniform(t, x, 1000)
    assert xd.size <= 1000 and factor == 101
    i = np.argmax(np.abs(xd))
    assert xd[i] == -9.0 and td[i] == t[54_321]
    assert np.all(np.diff(td) > 0.0)
    # every kept sample is the max |x| of its bin (the last bin is shorter)
    bin_max = [np.abs(x[i : i + factor]).max() for i in range(0, x.size, factor)]
    np.testing.assert_array_equal(np.abs(xd), bin_max)


def test_decimation_noop_when_short() -> None:
    t = np.arange(10.0)
    td, xd, factor = sg.decimate_uniform(t, t**2, 10)
    assert factor == 1
    np.testing.assert_array_equal(xd, t**2)


@pytest.mark.parametrize(
    ("value", "ballastless", "limit", "passed"),
    [
        (5.0, True, 5.0, True),  # at the limit: "shall not exceed" -> passes
        (5.0 + 1e-9, True, 5.0, False),
        (3.5, False, 3.5, True),
        (3.6, False, 3.5, False),
        (4.0, True, 5.0, True),
    ],
)
def test_deck_check(value: float, ballastless: bool, limit: float, passed: bool) -> None:
    """Deck limit 5.0 (ballastless) / 3.5 m/s^2 (ballasted), margin (limit - value)/limit."""
    (check,) = sg.code_checks(value, None, ballastless)
    assert check.limit == limit and check.passed is passed and check.unit == "m/s^2"
    assert check.margin == pytest.approx((limit - value) / limit, abs=1e-12)


def test_carbody_checks() -> None:
    """1.2 m/s^2 fails 'very good' (1.0) and passes 'good' (1.3) and 'acceptable' (2.0)."""
    checks = sg.code_checks(2.0, 1.2, ballastless=True)
    assert len(checks) == 4
    by_limit = {c.limit: c for c in checks[1:]}
    assert sorted(by_limit) == [1.0, 1.3, 2.0]
    assert not by_limit[1.0].passed and by_limit[1.3].passed and by_limit[2.0].passed
    assert by_limit[1.0].margin == pytest.approx(-0.2)
    assert by_limit[2.0].margin == pytest.approx(0.4)
    d = checks[0].to_dict()
    assert d == {"name": checks[0].name, "value": 2.0, "limit": 5.0, "unit": "m/s^2",
                 "passed": True, "margin": pytest.approx(0.6)}


def test_code_checks_reject_bad_values() -> None:
    with pytest.raises(ValueError):
        sg.code_checks(float("nan"), None, True)
    with pytest.raises(ValueError):
        sg.code_checks(1.0, -0.1, True)

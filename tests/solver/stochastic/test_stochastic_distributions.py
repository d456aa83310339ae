"""RandomParameter validation, distributions and the non-physical check."""

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import stats

from solver.stochastic import NonPhysicalParameterError, RandomParameter, paper_random_parameters


def test_paper_table_2() -> None:
    params = paper_random_parameters()
    assert len(params) == 11
    covs = {p.path: p.cov for p in params}
    assert covs["track.pad_stiffness"] == 0.35 and covs["track.pad_damping"] == 0.35
    assert covs["bridges[*].mass_per_length"] == 0.05
    assert covs["train.vehicles[*].carbody_mass"] == 0.25
    assert all(p.distribution == "normal" and p.mean is None for p in params)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"distribution": "normal", "cov": 0.0}, "cov: must be > 0"),
        ({"distribution": "normal"}, "cov: required"),
        ({"distribution": "normal", "cov": 0.1, "lower": 0.0}, "not allowed"),
        ({"distribution": "uniform", "lower": 2.0, "upper": 1.0}, "lower < upper"),
        ({"distribution": "uniform", "lower": 1.0}, "both lower and upper"),
        ({"distribution": "truncated_normal", "cov": 0.1}, "at least one bound"),
        ({"distribution": "lognormal", "cov": 0.1, "mean": -1.0}, "must be > 0"),
        ({"distribution": "normal", "cov": 0.1, "extra": 1}, "extra"),
    ],
)
def test_validation_messages(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ValidationError, match=fragment):
        RandomParameter(path="track.pad_stiffness", **kwargs)


def test_mean_from_case_required() -> None:
    p = RandomParameter(path="track.pad_stiffness", distribution="normal", cov=0.35)
    with pytest.raises(ValueError, match="track.pad_stiffness has no mean"):
        p.ppf(0.5)
    assert p.ppf(0.5, 5e7) == pytest.approx(5e7)
    assert p.std(5e7) == pytest.approx(0.35 * 5e7)


def test_distributions_match_scipy() -> None:
    ln = RandomParameter(path="a", distribution="lognormal", cov=0.3)
    f = ln.frozen(2.0)
    assert f.mean() == pytest.approx(2.0) and f.std() == pytest.approx(0.6)
    un = RandomParameter(path="b", distribution="uniform", cov=0.2)
    assert un.std(10.0) == pytest.approx(2.0)
    assert un.ppf([0.0, 1.0], 10.0) == pytest.approx(10 + np.array([-1, 1]) * np.sqrt(3) * 2)
    tn = RandomParameter(path="c", distribution="truncated_normal", cov=0.5, lower=0.0)
    x = tn.ppf(np.linspace(0.001, 0.999, 50), 1.0)
    assert x.min() > 0.0
    u = np.linspace(0.01, 0.99, 7)
    ref = stats.truncnorm(a=-2.0, b=np.inf, loc=1.0, scale=0.5)
    assert tn.ppf(u, 1.0) == pytest.approx(ref.ppf(u))
    assert tn.pdf(0.7, 1.0) == pytest.approx(ref.pdf(0.7))


def test_check_physical_raises_naming_parameter() -> None:
    p = RandomParameter(path="track.pad_stiffness", distribution="normal", cov=0.35)
    p.check_physical([1e7, 5e7], strictly_positive=True)
    with pytest.raises(NonPhysicalParameterError) as err:
        p.check_physical([5e7, -1.2e7], strictly_positive=True)
    assert err.value.path == "track.pad_stiffness" and err.value.value == -1.2e7
    assert "track.pad_stiffness = -1.2e+07 is non-physical: must be > 0" in str(err.value)
    assert isinstance(err.value, ValueError)
    z = RandomParameter(path="bridges[*].damping_ratio", distribution="normal", cov=0.25)
    with pytest.raises(NonPhysicalParameterError, match="damping_ratio = 1 .*< 1"):
        z.check_physical([0.03, 1.0], strictly_positive=False, upper_exclusive=1.0)
    z.check_physical([0.0, 0.5], strictly_positive=False, upper_exclusive=1.0)

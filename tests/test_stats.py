"""The one interval rule: scipy's Student-t interval of a mean, and paired ratios."""
import numpy as np
import pytest
import scipy.stats

from frictionlib.stats import interval, mean_interval, paired_ratio


def test_interval_matches_scipy():
    rng = np.random.default_rng(3)
    x = rng.normal(2.0, 0.5, 40)
    mean, low, high = interval(x)
    ref = scipy.stats.t.interval(0.95, x.size - 1, loc=x.mean(), scale=scipy.stats.sem(x))
    assert (low, high) == pytest.approx(ref, rel=1e-12)
    assert mean == pytest.approx(x.mean())


def test_interval_covers_the_true_mean_at_its_level():
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(2000):
        _, low, high = interval(rng.normal(1.0, 1.0, 8))
        hits += low <= 1.0 <= high
    assert 0.93 < hits / 2000 < 0.97


def test_mean_interval_along_an_axis_and_divergence():
    x = np.array([[1.0, 2.0, 3.0], [1.0, np.inf, 3.0]])
    mean, half = mean_interval(x, axis=1)
    assert mean[0] == 2.0 and np.isfinite(half[0])
    assert np.isinf(mean[1]) and np.isnan(half[1])


def test_paired_ratio_is_the_mean_of_per_run_ratios():
    a = np.array([2.0, 4.0, 6.0])
    b = np.array([1.0, 2.0, 2.0])
    mean, low, high = paired_ratio(a, b)
    assert mean == pytest.approx(np.mean(a / b))
    assert low < mean < high


@pytest.mark.parametrize("bad, error, match", [
    ([1.0], ValueError, "at least 2"),
    ([1.0, np.nan], ValueError, "NaN"),
    ("abc", TypeError, "values"),
    (None, TypeError, "values"),
])
def test_bad_samples(bad, error, match):
    with pytest.raises(error, match=match):
        interval(bad)


def test_bad_confidence_and_pairs():
    with pytest.raises(ValueError, match="confidence"):
        interval([1.0, 2.0], confidence=1.5)
    with pytest.raises(ValueError, match="pair"):
        paired_ratio([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="denominator"):
        paired_ratio([1.0, 2.0], [1.0, 0.0])

"""The one verdict rule: equivalence, thresholds, comparisons and summaries on constructed intervals."""
import math

import pytest
from hypothesis import given, strategies as st

from frictionlib import verdicts as v
from frictionlib.verdicts import Estimate


def est(value, low, high):
    return Estimate(value, low, high)


@pytest.mark.parametrize("interval, expected", [
    ((1.0, 0.9, 1.1), v.REPRODUCES),          # inside the band [0.7, 1.3]
    ((1.0, 0.6, 1.1), v.UNDECIDED),           # reaches below the band
    ((1.0, 0.5, 1.5), v.UNDECIDED),           # wider than the band: can never reproduce
    ((2.0, 1.8, 2.2), v.DOES_NOT),            # wholly above
    ((0.5, 0.4, 0.6), v.DOES_NOT),            # wholly below
    ((1.3, 1.3, 1.3), v.REPRODUCES),          # an exact value on the band's edge
])
def test_equivalence_three_outcomes(interval, expected):
    assert v.equivalence(est(*interval), 1.0, 0.3) == expected


def test_equivalence_scales_with_the_target():
    e = est(5.70, 5.57, 5.83)
    assert v.equivalence(e, 1.04, 0.3) == v.DOES_NOT
    assert v.equivalence(e, 5.5, 0.3) == v.REPRODUCES


@pytest.mark.parametrize("bad, match", [(dict(target=0.0), "target"), (dict(target=-1.0), "target"),
                                        (dict(tolerance=0.0), "tolerance"), (dict(tolerance=1.5), "tolerance"),
                                        (dict(target=math.nan), "target")])
def test_equivalence_refuses_bad_input(bad, match):
    args = dict(target=1.0, tolerance=0.3) | bad
    with pytest.raises((ValueError, TypeError), match=match):
        v.equivalence(est(1, 1, 1), **args)


@pytest.mark.parametrize("interval, side, expected", [
    ((3.0, 2.5, 3.5), "above", v.REPRODUCES), ((2.0, 1.5, 2.5), "above", v.UNDECIDED),
    ((1.5, 1.0, 2.0), "above", v.DOES_NOT), ((1.9, 1.8, 2.2), "below", v.UNDECIDED),
    ((0.5, 0.4, 1.9), "below", v.REPRODUCES), ((2.5, 2.0, 3.0), "below", v.DOES_NOT),
])
def test_threshold(interval, side, expected):
    assert v.threshold(est(*interval), 2.0, side) == expected


def test_threshold_refuses_an_unknown_side():
    with pytest.raises(ValueError, match="side"):
        v.threshold(est(1, 1, 1), 1.0, "beside")


def test_estimate_refuses_disordered_or_nan():
    with pytest.raises(ValueError, match="low <= value <= high"):
        Estimate(1.0, 1.1, 1.2)
    with pytest.raises(ValueError, match="low"):
        Estimate(1.0, math.nan, 1.2)


def test_check():
    assert v.check(1) == v.REPRODUCES and v.check(False) == v.DOES_NOT
    with pytest.raises(ValueError, match="0 or 1"):
        v.check(0.5)


def test_compare_and_within_the_noise():
    a, b = est(1.02, 0.98, 1.06), est(0.99, 0.95, 1.03)
    assert v.compare(a, b) == v.WITHIN_NOISE
    assert v.compare(est(2, 1.9, 2.1), b) == v.ABOVE and v.compare(b, est(2, 1.9, 2.1)) == v.BELOW


def test_first_decided_needs_a_persistent_crossing():
    # the chapter-5 case: a noisy first level that looks above, below at 2x-8x, above from 16x on
    levels = [1, 2, 4, 8, 16, 32]
    smc = [est(1.02, 1.00, 1.04), est(1.041, 1.03, 1.05), est(1.077, 1.06, 1.09), est(1.189, 1.17, 1.21),
           est(1.60, 1.55, 1.65), est(2.5, 2.4, 2.6)]
    ff = [est(0.99, 0.97, 1.01), est(1.058, 1.05, 1.07), est(1.188, 1.17, 1.2), est(1.453, 1.42, 1.48),
          est(1.50, 1.45, 1.52), est(2.0, 1.9, 2.1)]
    assert v.first_decided(levels, smc, ff) == (4, 16)
    assert v.first_decided(levels[:4], smc[:4], ff[:4]) is None
    with pytest.raises(ValueError, match="same length"):
        v.first_decided(levels, smc[:2], ff)


def test_across_readings_summaries():
    s = v.across_readings({"book": v.DOES_NOT, "fast": v.REPRODUCES, "damped": v.UNDECIDED})
    assert s.kind == "some" and s.holds == ("fast",)
    assert s.text({"fast": "a faster period"}) == "holds only under a faster period (undecided under damped)"
    assert v.across_readings({"a": v.REPRODUCES, "b": v.REPRODUCES}).text() == "holds under every reading tried"
    assert v.across_readings({"a": v.DOES_NOT}).text() == "holds under no reading tried"
    most = v.across_readings({"a": v.REPRODUCES, "b": v.REPRODUCES, "c": v.REPRODUCES, "d": v.DOES_NOT})
    assert most.text() == "holds under every reading tried except d"
    decided = v.across_readings({"a": v.REPRODUCES, "b": v.REPRODUCES, "c": v.UNDECIDED})
    assert decided.text() == "holds under every reading tried where it is decided (undecided under c)"
    with pytest.raises(ValueError, match="among"):
        v.across_readings({"a": "partly"})


@given(st.lists(st.sampled_from(v.VERDICTS), min_size=1, max_size=30))
def test_shares_sum_to_one_and_count(words):
    s = v.shares(words)
    assert math.isclose(sum(s.values()), 1.0)
    assert all(math.isclose(s[w] * len(words), words.count(w)) for w in v.VERDICTS)


@given(st.floats(0.01, 100), st.floats(0.0, 3.0), st.floats(0.0, 3.0), st.floats(0.05, 0.9))
def test_equivalence_agrees_with_a_direct_band_test(target, a, b, tol):
    low, high = sorted((target * a, target * b))
    got = v.equivalence(est(low, low, high), target, tol)
    inside = target * (1 - tol) <= low and high <= target * (1 + tol)
    outside = high < target * (1 - tol) or low > target * (1 + tol)
    assert got == (v.REPRODUCES if inside else v.DOES_NOT if outside else v.UNDECIDED)

"""Chapter 1's checks of the derivation, on the library's sliding-mode controller."""
import numpy as np
import pytest

from frictionlib.book.config import BookConfig
from frictionlib.book.ch01_derivation import experiments as derivation


@pytest.fixture(scope="module")
def config():
    return BookConfig.load()


@pytest.fixture(scope="module")
def params(config):
    return derivation.chapter_params(config)


@pytest.fixture(scope="module")
def check(params):
    return derivation.reaching_condition_check(params, points=5)


def test_corrected_law_meets_the_reaching_condition_everywhere_in_the_band(check):
    for law in ("corrected", "corrected_heavy"):
        assert check.loc[law, "holds"] == 1.0
        assert check.loc[law, "worst_margin"] <= 1e-9
    assert check.loc["corrected_heavy", "mass"] == 2 * check.loc["corrected", "mass"]


def test_the_paper_slips_break_the_reaching_condition(check, params):
    # K = Delta_f + eta with m = 2 kg gives only half the reaching rate at the band edge: eta/2 short
    assert check.loc["paper_gain", "holds"] < 1.0
    np.testing.assert_allclose(check.loc["paper_gain", "worst_margin"], params.reaching_rate / 2)
    # -f_hat instead of +f_hat: in sliding the error is 2*F_s, beyond any band f_p < F_s
    assert check.loc["paper_sign", "holds"] < 1.0
    assert check.loc["paper_sign", "worst_margin"] > params.static_friction


def test_reaching_table_shows_every_law_in_percent(check):
    table = derivation.reaching_table(check)
    assert list(table["law"]) == [derivation.LAWS[key][0] for key in check.index]
    np.testing.assert_allclose(table["reaching condition holds (% of points)"], 100 * check["holds"])


def test_switching_law_curves_saturate_inside_the_layer_only(params):
    c = derivation.switching_law_curves(params, boundary_layer=1e-3, points=201)
    gain, s = c["gain"], c["s"]
    np.testing.assert_allclose(c["switching"], -gain * np.sign(s))
    np.testing.assert_allclose(c["boundary_layer_law"], -gain * np.clip(s / 1e-3, -1, 1), atol=1e-12)


def test_paper_boundary_layer_is_the_papers_number(config):
    assert derivation.paper_boundary_layer_mm(config.paper) == config.paper["figure9"]["boundary_layer_thickness_mm"]


def test_law_check_holds_for_the_corrected_law_and_fails_for_a_broken_layer(params):
    curves = derivation.switching_law_curves(params, boundary_layer=1e-3, points=201)
    assert derivation.law_check(params, curves)
    broken = dict(curves, boundary_layer_law=curves["boundary_layer_law"] * 1.01)
    assert not derivation.law_check(params, broken)


def test_derivation_params_must_be_smc_params():
    with pytest.raises(TypeError, match="params"):
        derivation.reaching_condition_check({"mass": 1.0})

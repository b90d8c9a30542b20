"""GMS identification: recovery of known parameters, a non-GMS plant, the chapter's report, input validation."""
import numpy as np
import pytest

from frictionlib.friction import GMS, GMSParams, LuGre, LuGreParams
from frictionlib.identification import (GMSExperimentSettings, fit_maxwell_slip, fit_steady_sliding,
                                        identify_gms)
from frictionlib.book.config import BookConfig
from frictionlib.identification import gms_fit
from frictionlib.book.ch02_friction_models import gms_identification as gi
from frictionlib.references import filtered_random

TRUE = GMSParams(k=[5e4, 2.5e4, 1.5e4, 1.0e4], alpha=[0.2, 0.25, 0.3, 0.25], Fc=0.95, Fs=1.45, Vs=8e-4,
                 delta=1.3, C=35.0, sigma2=0.35)
# tolerances on the recovered parameters (relative); the data are exact, so the
# limits are set by the sampling of the ramp (1 nm per sample) and the optimiser
RTOL_ELEMENTS = 1e-3
RTOL_STRIBECK = 1e-4
RTOL_C = 1e-3


@pytest.fixture(scope="module")
def recovered():
    return identify_gms(GMS(TRUE), n_elements=4)


def test_identifying_a_gms_recovers_its_parameters(recovered):
    p = recovered.params
    np.testing.assert_allclose(p.k, TRUE.k, rtol=RTOL_ELEMENTS)
    np.testing.assert_allclose(p.alpha, TRUE.alpha, rtol=RTOL_ELEMENTS)
    for name in ("Fc", "Fs", "Vs", "delta", "sigma2"):
        assert getattr(p, name) == pytest.approx(getattr(TRUE, name), rel=RTOL_STRIBECK), name
    assert p.C == pytest.approx(TRUE.C, rel=RTOL_C)


def test_recovered_model_reproduces_every_experiment(recovered):
    table = recovered.residuals.set_index("experiment")
    assert list(table.index) == ["virgin presliding curve", "steady sliding", "speed step",
                                 "presliding loop (not fitted)"]
    assert (table["relative"] < 1e-6).all()
    # the data really exercise the model: the step moves the force, the ramp reaches break-away
    data = recovered.plant_data
    assert np.ptp(data.step_force[:, data.after_step]) > 0.2
    assert data.virgin_force.max() == pytest.approx(TRUE.steady_sliding(1e-5), rel=1e-9)


def test_fewer_elements_give_a_larger_but_bounded_presliding_residual(recovered):
    two = identify_gms(GMS(TRUE), n_elements=2)
    virgin = lambda r: r.residuals.set_index("experiment").loc["virgin presliding curve", "relative"]
    assert virgin(two) > 100 * virgin(recovered)
    assert virgin(two) < 0.05
    assert two.params.k.sum() == pytest.approx(TRUE.k.sum(), rel=0.1)


def test_a_lugre_plant_gives_its_stribeck_curve_and_stiffness():
    # steady sliding of LuGre is g(v)*sign(v) + sigma2*v with delta = 2: exactly the GMS form
    lugre = BookConfig.load().section("lugre_canudas1995", LuGreParams)
    result = identify_gms(LuGre(lugre), n_elements=4)
    p = result.params
    for ours, theirs in (("Fc", "Fc"), ("Fs", "Fs"), ("Vs", "vs"), ("delta", "delta"), ("sigma2", "sigma2")):
        assert getattr(p, ours) == pytest.approx(getattr(lugre, theirs), rel=1e-4), ours
    # its exponential virgin curve is not piecewise linear; 4 elements catch most of sigma0
    assert 0.7 * lugre.sigma0 < p.k.sum() < 1.05 * lugre.sigma0


def test_maxwell_slip_fit_reads_slopes_and_break_points():
    k_true, b_true = np.array([3e4, 2e4, 5e3]), np.array([2e-6, 7e-6, 15e-6])
    x = np.linspace(0, 25e-6, 2501)
    k, b = fit_maxwell_slip(x, gms_fit.maxwell_slip_curve(x, k_true, b_true), 3)
    np.testing.assert_allclose(k, k_true, rtol=1e-6)
    np.testing.assert_allclose(b, b_true, rtol=1e-6)


def test_input_validation():
    with pytest.raises(ValueError, match="plant"):
        identify_gms("not a model")
    with pytest.raises(ValueError, match="plant"):
        identify_gms(GMS([TRUE, TRUE]))
    with pytest.raises(ValueError, match="n_elements"):
        identify_gms(GMS(TRUE), n_elements=0)
    with pytest.raises(ValueError, match="step_speeds"):
        GMSExperimentSettings(step_speeds=[1e-3, -1e-3])
    with pytest.raises(ValueError, match="sliding_speeds"):
        GMSExperimentSettings(sliding_speeds=[0.0, 1e-4, 1e-3, 1e-2, 1e-1])
    with pytest.raises(ValueError, match="average_fraction"):
        GMSExperimentSettings(average_fraction=1.5)
    with pytest.raises(ValueError, match="ramp_speed"):
        GMSExperimentSettings(ramp_speed=float("nan"))
    with pytest.raises(ValueError, match="x must be increasing"):
        fit_maxwell_slip(np.linspace(1e-6, 0, 100), np.linspace(0, 1, 100), 2)
    with pytest.raises(ValueError, match="shape"):
        fit_steady_sliding(np.logspace(-5, -1, 6), np.ones(5))
    with pytest.raises(ValueError, match="no friction to fit"):
        fit_steady_sliding(np.logspace(-5, -1, 6), np.zeros(6))
    # settings checked against each other: a step longer than an experiment is refused
    with pytest.raises(ValueError, match="h = 0.6 s is too long"):
        GMSExperimentSettings(h=0.6)
    with pytest.raises(ValueError, match="sliding_distance"):
        GMSExperimentSettings(h=1e-3)


def test_the_report_runs_plant_and_gms_through_the_protocol_without_fitting(recovered):
    report = gi.gms_fit_report(GMS(TRUE), recovered.params)
    assert report.params is recovered.params
    assert report.residual("steady sliding") < 1e-6 and report.plant_stiffness == pytest.approx(TRUE.k.sum())
    # a wrong GMS shows as a residual: the report does not refit
    wrong = GMSParams(**{**TRUE.to_dict(), "Fc": 0.8, "sigma1": None})
    assert gi.gms_fit_report(GMS(TRUE), wrong).residual("steady sliding") > 0.1
    with pytest.raises(TypeError, match="params"):
        gi.gms_fit_report(GMS(TRUE), TRUE.to_dict())
    with pytest.raises(TypeError, match="plant"):
        gi.gms_fit_report("plant", TRUE)


def test_the_clamp_comparison_on_the_books_references():
    config = BookConfig.load()
    reference = filtered_random(config.reference, seeds=[1, 2], period=config.setup.control_period)
    comparison = gi.clamp_comparison(TRUE, reference, gi.clamp_feedforward(config))
    assert comparison.readings == ("clamp", "slip", "unclamped") and comparison.feedforward_runs == 2
    # the clamp against itself is zero; a fast reversal from slow sliding separates the readings
    assert comparison.difference("clamp") == 0.0
    assert comparison.difference("slip") > 0.1 and comparison.difference("unclamped") > 1e-3
    assert comparison.feedforward_rms > 0.5
    assert comparison.difference("clamp", "faster") == 0.0 and comparison.relaxation_factor == 10.0
    with pytest.raises(ValueError, match="reading"):
        comparison.difference("literal")
    with pytest.raises(ValueError, match="ramp"):
        gi.clamp_comparison(TRUE, reference, gi.clamp_feedforward(config), ramp=1e-5)

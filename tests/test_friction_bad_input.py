"""Bad input at the public constructors and entry points of chapter 2 (property-based, hypothesis).

Every case throws one bad value (NaN, inf, negative, zero where it must be
positive, empty, mis-shaped, wrongly typed) at one parameter and requires a
ValueError or TypeError whose message names that parameter.
"""
import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from frictionlib.book.config import BookConfig
from frictionlib.book.ch02_friction_models import phenomena as fp
from frictionlib.friction import GMS, AsperityModel, AsperityParams, GMSParams
from frictionlib.identification import GMSExperimentSettings
from frictionlib.uncertainty_band import presliding_range

CONFIG = BookConfig.load()
PLANT = CONFIG.plant
GMS_PARAMS = GMSParams(k=[4e4, 3e4], alpha=[0.4, 0.6], Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0, C=50.0, sigma2=0.4)

NOT_A_NUMBER = st.sampled_from([None, "1", [1.0, 2.0], {"a": 1}, b"1"])
NON_FINITE = st.sampled_from([float("nan"), float("inf"), -float("inf")])
NEGATIVE = st.floats(max_value=-1e-12, allow_nan=False, allow_infinity=False)
NOT_POSITIVE = st.one_of(NEGATIVE, st.just(0.0))
BAD_SCALAR = st.one_of(NOT_A_NUMBER, NON_FINITE, NOT_POSITIVE)
BAD_COUNT = st.one_of(st.sampled_from([None, "3", 2.5, True, float("nan")]), st.integers(max_value=0))
BAD_SPEEDS = st.one_of(st.just([]), st.just([[1e-3]]), st.just([1e-3, float("nan")]), st.just([1e-3, -1e-3]),
                       st.just(None), st.just("fast"))

CASES = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def raises_naming(name, call):
    with pytest.raises((ValueError, TypeError), match=name):
        call()


@CASES
@given(field=st.sampled_from(["stiffness_total", "yield_deflection_min", "yield_deflection_max", "aging_time",
                              "contact_size"]), value=BAD_SCALAR)
def test_asperity_parameters_that_must_be_positive(field, value):
    raises_naming(field, lambda: dataclasses.replace(PLANT, **{field: value}))


@CASES
@given(field=st.sampled_from(["stiffness_cv", "strength_gain", "gap_mean", "sigma2", "initial_age"]),
       value=st.one_of(NOT_A_NUMBER, NON_FINITE, NEGATIVE))
def test_asperity_parameters_that_must_not_be_negative(field, value):
    raises_naming(field, lambda: dataclasses.replace(PLANT, **{field: value}))


@CASES
@given(value=st.one_of(st.sampled_from([None, "3", 2.5, True, float("nan")]), st.integers(max_value=-1),
                       st.integers(min_value=2 ** 53, max_value=2 ** 60)))
def test_asperity_seed_and_population_seeds(value):   # 0 is a valid seed (not a valid count)
    raises_naming("seed", lambda: AsperityParams(**{**BookConfig.load().plant.to_dict(), "seed": value}))
    raises_naming(r"seeds\[0\]", lambda: AsperityModel.from_seeds(PLANT, [value]))


@CASES
@given(field=st.sampled_from(["Fc", "Fs", "Vs", "delta", "C"]), value=BAD_SCALAR)
def test_gms_parameters(field, value):
    raises_naming(field, lambda: GMSParams(**{**GMS_PARAMS.to_dict(), "sigma1": None, field: value}))


@CASES
@given(reading=st.one_of(st.text(max_size=8).filter(lambda t: t not in ("clamp", "slip", "unclamped")),
                         st.sampled_from([None, 1, True])))
def test_gms_reading(reading):
    raises_naming("against_motion", lambda: GMS(GMS_PARAMS, against_motion=reading))


@CASES
@given(field=st.sampled_from(["h", "ramp_speed", "ramp_distance", "sliding_distance", "step_duration",
                              "loop_amplitude", "loop_frequency"]), value=BAD_SCALAR)
def test_gms_identification_protocol(field, value):
    raises_naming(field, lambda: GMSExperimentSettings(**{field: value}))


@CASES
@given(argument=st.sampled_from(["tolerance", "leg", "step"]), value=BAD_SCALAR)
def test_presliding_range_scalars(argument, value):
    kwargs = dict(tolerance=0.4, speeds=[1e-3], leg=2e-4, reversals=2, step=1e-8)
    raises_naming(argument, lambda: presliding_range(GMS(GMS_PARAMS), **{**kwargs, argument: value}))


@CASES
@given(speeds=BAD_SPEEDS, reversals=st.one_of(st.just(2), BAD_COUNT))
def test_presliding_range_speeds_and_reversals(speeds, reversals):
    name = "speeds" if reversals == 2 else "speeds|reversals"
    raises_naming(name, lambda: presliding_range(GMS(GMS_PARAMS), 0.4, speeds, leg=2e-4, reversals=reversals,
                                                 step=1e-8))


@CASES
@given(field=st.sampled_from(["amplitude", "frequency", "h"]), value=BAD_SCALAR)
def test_figure2_settings(field, value):
    base = dict(amplitude=5e-4, frequency=1.0, periods=4, h=1e-4, surfaces=2)
    raises_naming(field, lambda: fp.Figure2Settings(**{**base, field: value}))
    raises_naming(field, lambda: fp.presliding_band(PLANT, 0.4, **{k: v for k, v in {**base, field: value}.items()
                                                                   if k != "surfaces"}))


@CASES
@given(field=st.sampled_from(["periods", "surfaces"]), value=BAD_COUNT)
def test_figure2_counts(field, value):
    base = dict(amplitude=5e-4, frequency=1.0, periods=4, h=1e-4, surfaces=2)
    raises_naming(field, lambda: fp.Figure2Settings(**{**base, field: value}))


@CASES
@given(field=st.sampled_from(["speed", "leg", "step"]), value=BAD_SCALAR)
def test_presliding_range_settings(field, value):
    base = dict(speed=1e-3, speeds=(1e-3, 3e-3), leg=1e-3, reversals=4, step=1e-7)
    raises_naming(field, lambda: fp.PreslidingRangeSettings(**{**base, field: value}))


@CASES
@given(experiment=st.sampled_from([fp.presliding_memory, fp.steady_sliding, fp.frictional_lag,
                                   fp.break_away_vs_rate, fp.dwell_time, fp.stick_slip, fp.step_size_convergence,
                                   fp.parameter_table]),
       params=st.sampled_from([None, "plant", PLANT.to_dict(), GMS_PARAMS]))
def test_every_experiment_wants_the_plant(experiment, params):
    raises_naming("params", lambda: experiment(params))


@CASES
@given(argument=st.sampled_from(["speed", "duration", "settle", "mass"]), value=BAD_SCALAR)
def test_experiment_settings(argument, value):
    calls = {"speed": lambda v: fp.dwell_time(PLANT, speed=v),
             "duration": lambda v: fp.stick_slip(PLANT, duration=v),
             "settle": lambda v: fp.stick_slip(PLANT, settle=v),
             "mass": lambda v: fp.stick_slip(PLANT, mass=v)}
    raises_naming(argument, lambda: calls[argument](value))


def test_the_settle_time_must_fit_in_the_run():
    raises_naming("settle", lambda: fp.stick_slip(PLANT, duration=1.0, settle=2.0))
    raises_naming("peak_window", lambda: fp.dwell_time(PLANT, peak_window=1e-3, reslide=0.25e-3))
    assert np.isfinite(fp.presliding_band(PLANT, 0.4, periods=3).v1)

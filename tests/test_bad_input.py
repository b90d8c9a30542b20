"""Bad input, thrown as a careless user would, at every public constructor and entry point.

For each entry point a valid call is written once (``valid()``); every case
replaces one parameter by a bad value of one kind (NaN, inf, negative, zero,
empty, mis-shaped, wrong type), drawn by hypothesis, and requires a
``ValueError`` or ``TypeError`` whose message names that parameter: never a
silent NaN, never an error from deep inside numpy or scipy that names nothing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from frictionlib import controllers as C
from frictionlib import disturbances as D
from frictionlib import estimators as E
from frictionlib import metrics as M
from frictionlib import references as R
from frictionlib import stability as S
from frictionlib import stats
from frictionlib import uncertainty_band as U
from frictionlib.book.config import BookConfig, Setup
from frictionlib.friction import (GMS, AsperityParams, CoulombViscousParams, GMSParams, LuGre, LuGreParams,
                                  StaticStribeck, StribeckParams)
from frictionlib.plant import Plant, simulate_open_loop
from frictionlib.simulate import simulate

# ---------------------------------------------------------------------------------------------
# kinds of bad values


def _floats(lo=None, hi=None):
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


KINDS = {
    "nan": st.just(math.nan),
    "inf": st.sampled_from([math.inf, -math.inf]),
    "negative": _floats(-1e6, -1e-9),
    "zero": st.just(0.0),
    "empty": st.sampled_from([[], np.array([])]),
    "shape": st.sampled_from([[[1.0, 2.0], [3.0, 4.0]], np.ones((2, 2, 2))]),
    "shape3": st.just(np.ones((2, 2, 2))),
    "type": st.sampled_from(["abc", None, {"a": 1}, object()]),
    "wrongtype": st.sampled_from(["abc", {"a": 1}, object()]),     # for parameters where None is valid
    "fraction": _floats(1.0 + 1e-9, 1e3),          # a probability/fraction above 1
    "noninteger": _floats(0.1, 0.9).map(lambda x: 3 + x),
    "array_nan": st.just([1.0, math.nan, 2.0]),
    "array_negative": _floats(-1e3, -1e-9).map(lambda x: [1.0, x]),
}
POSITIVE = ("nan", "inf", "negative", "zero", "type", "shape")
NONNEGATIVE = ("nan", "inf", "negative", "type", "shape")
POSITIVE_INT = ("zero", "negative", "noninteger", "type")
ARRAY_POSITIVE = ("array_nan", "array_negative", "empty", "type")


@dataclass(frozen=True)
class Entry:
    """An entry point: ``call(**kwargs)`` with ``valid()`` kwargs, and the bad kinds per parameter."""

    name: str
    call: Callable
    valid: Callable[[], dict]
    params: dict

    def cases(self):
        for param, kinds in self.params.items():
            for kind in kinds:
                yield pytest.param(self, param, kind, id=f"{self.name}-{param}-{kind}")


def _gms_params(**kw):
    d = dict(k=[2e4, 3e4], alpha=[0.4, 0.6], Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0, C=50.0, sigma2=0.4)
    d.update(kw)
    return d


def _reference():
    return R.filtered_random(R.FilteredRandomParams(duration=0.2, transient=0.05, ramp_duration=0.05), seeds=[1], period=1e-3)


def _smc(**kw):
    d = dict(mass=1.0, bandwidth=200.0, reaching_rate=0.1, static_friction=1.0, presliding_uncertainty=1.5,
             sliding_uncertainty=0.2, presliding_velocity=1e-3)
    d.update(kw)
    return d


def _plant():
    return Plant(1.0, StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3)))


ENTRIES = [
    Entry("GMSParams", lambda **k: GMSParams(**k), _gms_params,
          {"k": ARRAY_POSITIVE, "alpha": ("array_nan", "array_negative", "type"), "Fc": POSITIVE, "Fs": POSITIVE,
           "Vs": POSITIVE, "delta": POSITIVE, "C": POSITIVE, "sigma2": NONNEGATIVE}),
    Entry("LuGreParams", lambda **k: LuGreParams(**k),
          lambda: dict(sigma0=1e5, sigma1=316.0, sigma2=0.4, Fc=1.0, Fs=1.5, vs=1e-3),
          {"sigma0": POSITIVE, "sigma1": NONNEGATIVE, "sigma2": NONNEGATIVE, "Fc": POSITIVE, "Fs": POSITIVE,
           "vs": POSITIVE, "delta": POSITIVE}),
    Entry("StribeckParams", lambda **k: StribeckParams(**k), lambda: dict(Fc=1.0, Fs=1.4, Vs=1e-3),
          {"Fc": NONNEGATIVE, "Fs": NONNEGATIVE, "Vs": POSITIVE, "delta": POSITIVE, "sigma2": NONNEGATIVE}),
    Entry("CoulombViscousParams", lambda **k: CoulombViscousParams(**k), lambda: dict(Fc=1.0),
          {"Fc": NONNEGATIVE, "sigma2": NONNEGATIVE}),
    Entry("AsperityParams", lambda **k: AsperityParams(**k), lambda: {**BookConfig.load().plant.to_dict(), "seed": 3, "n_junctions": 20},
          {"seed": ("negative", "noninteger", "type"), "n_junctions": POSITIVE_INT,
           "stiffness_total": POSITIVE, "stiffness_cv": NONNEGATIVE, "yield_deflection_min": POSITIVE,
           "contact_size": POSITIVE, "gap_mean": NONNEGATIVE, "sigma2": NONNEGATIVE, "aging_time": POSITIVE}),
    Entry("GMS.drive", lambda x, h: GMS(GMSParams(**_gms_params())).drive(x, h),
          lambda: dict(x=np.linspace(0, 1e-4, 50), h=1e-4), {"x": ("array_nan", "type", "shape3"), "h": POSITIVE}),
    Entry("LuGre.step", lambda dx, v, h: LuGre(LuGreParams(1e5, 316.0, 0.4, 1.0, 1.5, 1e-3)).step(
        LuGre(LuGreParams(1e5, 316.0, 0.4, 1.0, 1.5, 1e-3)).initial_state(2), dx, v, h),
          lambda: dict(dx=np.zeros(2), v=np.zeros(2), h=1e-4),
          {"dx": ("array_nan", "type", "shape"), "v": ("array_nan", "type", "shape"), "h": POSITIVE}),
    Entry("Plant", lambda **k: Plant(**k), lambda: dict(mass=1.0, friction=_plant().friction),
          {"mass": ("nan", "inf", "negative", "zero", "type", "shape", "empty"), "friction": ("type",)}),
    Entry("simulate_open_loop", lambda **k: simulate_open_loop(**k),
          lambda: dict(model=_plant().friction, u=np.zeros(20), mass=1.0, h=1e-4),
          {"u": ("array_nan", "type"), "mass": ("nan", "negative", "zero", "type"), "h": POSITIVE}),
    Entry("FilteredRandomParams", lambda **k: R.FilteredRandomParams(**k), lambda: dict(),
          {"cutoff_frequency": POSITIVE, "order": POSITIVE_INT, "rms_amplitude": POSITIVE, "duration": POSITIVE,
           "transient": NONNEGATIVE, "ramp_duration": NONNEGATIVE, "seeds": ("empty", "type", "array_negative")}),
    Entry("filtered_random", lambda **k: R.filtered_random(**k),
          lambda: dict(params=R.FilteredRandomParams(duration=0.5, transient=0.1, ramp_duration=0.1), seeds=[1, 2], duration=0.5,
                       period=1e-3),
          {"params": ("type",), "seeds": ("empty", "wrongtype", "array_negative", "array_nan"),
           "duration": ("nan", "inf", "negative", "zero", "wrongtype"), "period": POSITIVE}),
    Entry("sinusoid", lambda **k: R.sinusoid(**k), lambda: dict(amplitude=1e-3, frequency=1.0, duration=1.0, period=1e-3),
          {"amplitude": ("nan", "inf", "negative", "type"), "frequency": ("nan", "inf", "negative", "zero", "type"),
           "duration": POSITIVE, "period": POSITIVE, "ramp_duration": NONNEGATIVE}),
    Entry("PDParams", lambda **k: C.PDParams(**k), lambda: dict(proportional_gain=1e4, derivative_gain=10.0),
          {"proportional_gain": NONNEGATIVE + ("empty",), "derivative_gain": NONNEGATIVE + ("empty",)}),
    Entry("PFeedforwardParams", lambda **k: C.PFeedforwardParams(**k), lambda: dict(proportional_gain=1e4, mass=1.0),
          {"proportional_gain": NONNEGATIVE, "derivative_gain": NONNEGATIVE, "mass": POSITIVE,
           "friction_substeps": POSITIVE_INT}),
    Entry("SlidingModeParams", lambda **k: C.SlidingModeParams(**k), _smc,
          {"mass": POSITIVE, "bandwidth": POSITIVE, "reaching_rate": POSITIVE, "static_friction": NONNEGATIVE,
           "presliding_uncertainty": NONNEGATIVE, "sliding_uncertainty": NONNEGATIVE,
           "presliding_velocity": NONNEGATIVE, "boundary_layer": ("nan", "inf", "negative", "zero", "wrongtype"),
           "regime_velocity": ("type",)}),
    Entry("controller call", lambda k, position, velocity: _called_controller(k, position, velocity),
          lambda: dict(k=0, position=np.zeros(2), velocity=np.zeros(2)),
          {"k": ("negative", "noninteger", "type"), "position": ("array_nan", "type", "shape"),
           "velocity": ("array_nan", "type", "shape")}),
    Entry("BackwardDifference", lambda **k: E.BackwardDifference(**k), lambda: dict(cutoff=50.0),
          {"cutoff": ("nan", "inf", "negative", "zero", "wrongtype")}),
    Entry("KalmanVelocity", lambda **k: E.KalmanVelocity(**k),
          lambda: dict(mass=1.0, position_noise_std=1e-7, resolution=1e-7, unmodelled_force_std=1.0),
          {"mass": ("nan", "negative", "zero", "type"), "position_noise_std": NONNEGATIVE,
           "resolution": NONNEGATIVE, "unmodelled_force_std": POSITIVE, "initial_velocity_std": NONNEGATIVE,
           "force_correlation_time": POSITIVE}),
    Entry("gaussian_input_disturbance", lambda **k: D.gaussian_input_disturbance(**k),
          lambda: dict(std=0.05, n=100, period=1e-3, seeds=[1, 2], bandwidth=50.0),
          {"std": ("nan", "inf", "negative", "type"), "n": POSITIVE_INT, "period": POSITIVE,
           "seeds": ("empty", "type", "array_negative"), "bandwidth": ("nan", "inf", "negative", "zero", "wrongtype"),
           "order": POSITIVE_INT}),
    Entry("Measurement", lambda **k: D.Measurement(**k), lambda: dict(noise_std=1e-7, resolution=1e-7, seed=1),
          {"noise_std": NONNEGATIVE, "resolution": NONNEGATIVE, "seed": ("negative", "noninteger", "type")}),
    Entry("simulate", lambda **k: simulate(**k),
          lambda: dict(plant=_plant(), controller=C.PD(C.PDParams(1e4, 100.0)), reference=_reference()),
          {"plant": ("type",), "controller": ("type",), "reference": ("type",), "substeps": POSITIVE_INT,
           "estimator": ("wrongtype",), "input_disturbance": ("array_nan", "wrongtype"), "measurement": ("wrongtype",),
           "initial_position": ("nan", "inf", "wrongtype"), "initial_velocity": ("nan", "inf", "wrongtype"),
           "engine": ("type",)}),
    Entry("rms_error", lambda **k: M.rms_error(**k), lambda: dict(error=np.ones((1, 100)), period=1e-3, transient=0.01),
          {"error": ("array_nan", "empty", "type"), "period": POSITIVE, "transient": NONNEGATIVE}),
    Entry("max_error", lambda **k: M.max_error(**k), lambda: dict(error=np.ones((1, 100)), period=1e-3),
          {"error": ("array_nan", "empty", "type"), "period": POSITIVE, "transient": NONNEGATIVE}),
    Entry("total_variation_rate", lambda **k: M.total_variation_rate(**k),
          lambda: dict(control=np.ones((1, 100)), period=1e-3),
          {"control": ("array_nan", "empty", "type"), "period": POSITIVE, "transient": NONNEGATIVE}),
    Entry("interval", lambda **k: stats.interval(**k), lambda: dict(values=[1.0, 2.0, 3.0]),
          {"values": ("array_nan", "empty", "type"), "confidence": ("nan", "negative", "zero", "fraction", "type")}),
    Entry("spectral_radius", lambda **k: S.spectral_radius(**k),
          lambda: dict(proportional_gain=1e4, derivative_gain=10.0, mass=1.0, viscous=0.4, period=1e-3, substeps=10),
          {"proportional_gain": ("nan", "inf", "type"), "derivative_gain": ("nan", "inf", "type"),
           "mass": POSITIVE, "viscous": NONNEGATIVE, "period": POSITIVE, "substeps": POSITIVE_INT}),
    Entry("V1Law", lambda **k: U.V1Law(**k), lambda: dict(kappa=0.04),
          {"kappa": POSITIVE, "frequency_exponent": ("nan", "inf", "type"), "amplitude_exponent": ("nan", "inf", "type")}),
    Entry("equivalent_sinusoid", lambda **k: U.equivalent_sinusoid(**k),
          lambda: dict(reference_position=np.sin(np.linspace(0, 20, 2000)) * 1e-3, period=1e-3),
          {"reference_position": ("array_nan", "type", "empty"), "period": POSITIVE}),
    Entry("Setup", lambda **k: Setup(**k), lambda: dict(plant="asperity", plant_mass=1.0, control_period=1e-3, substeps=10),
          {"plant_mass": POSITIVE, "control_period": POSITIVE, "substeps": POSITIVE_INT}),
]


def _called_controller(k, position, velocity):
    ref = _reference().broadcast(2)
    c = C.SlidingMode(C.SlidingModeParams(**_smc()))
    c.reset(2, ref)
    return c(k, position, velocity, ref)


CASES = [case for entry in ENTRIES for case in entry.cases()]


def test_there_are_enough_cases():
    assert len(CASES) >= 200, len(CASES)


def test_every_valid_call_works():
    for entry in ENTRIES:
        entry.call(**entry.valid())


@pytest.mark.parametrize("entry, param, kind", CASES)
@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_bad_value_is_refused_naming_the_parameter(entry, param, kind, data):
    bad = data.draw(KINDS[kind], label=f"{param} ({kind})")
    kwargs = entry.valid()
    kwargs[param] = bad
    with pytest.raises((ValueError, TypeError)) as info:
        entry.call(**kwargs)
    assert param in str(info.value), f"{entry.name}({param}={bad!r}) raised without naming {param}: {info.value}"


# ---------------------------------------------------------------------------------------------
# the silent cases an earlier review found, one test each


def test_short_duration_override_is_refused():
    # used to return a 3-sample reference scaled to 1 mm RMS (a velocity of metres per second)
    params = R.FilteredRandomParams()
    with pytest.raises(ValueError, match="duration"):
        R.filtered_random(params, seeds=[1], duration=0.0015, period=1e-3)


def test_seeds_of_a_reference_are_checked_once():
    with pytest.raises(ValueError, match=r"seeds\[1\]"):
        R.FilteredRandomParams(seeds=(1, -2))
    with pytest.raises(TypeError, match=r"seeds\[0\]"):
        R.filtered_random(R.FilteredRandomParams(duration=0.5, transient=0.1, ramp_duration=0.1), seeds=[True], period=1e-3)


def test_empty_signal_blames_the_signal_not_the_transient():
    with pytest.raises(ValueError, match="error must hold at least 2 samples"):
        M.rms_error(np.zeros((3, 0)), 1e-3)


def test_steady_sliding_estimate_refuses_nan():
    from frictionlib.book.config import BookConfig

    with pytest.raises(ValueError, match="v must be finite"):
        BookConfig.load().plant.steady_sliding_estimate(math.nan)


def test_friction_estimate_refuses_a_record_shorter_than_its_window():
    from frictionlib.identification.smc_variables import MeasuredRuns, estimate_friction

    runs = MeasuredRuns(np.zeros((1, 5)), np.zeros((1, 5)), 1e-3)
    with pytest.raises(ValueError, match="smoothing window"):
        estimate_friction(runs, mass=1.0)


def test_gms_protocol_refuses_a_step_longer_than_its_experiments():
    from frictionlib.identification.gms_fit import GMSExperimentSettings

    with pytest.raises(ValueError, match="h"):
        GMSExperimentSettings(h=0.6)

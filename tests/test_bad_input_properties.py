"""Property-based bad input (hypothesis) over the public constructors and entry points of the library core.

The contract, for every entry point and every argument: a call with that one argument replaced by
anything (None, a bool, a string, a dict, NaN, inf, a huge or tiny number, an empty or mis-shaped or
mixed array, an object) either

- raises ``ValueError`` or ``TypeError`` whose message names the argument (a word of the message), or
  another argument of the call when the problem is their combination (``transient`` longer than the
  ``error`` record), or for a data file a :class:`~frictionlib.datasets.DataFileError` that names the file, or
- returns a result that holds no NaN (the input was legitimate, if unusual).

Anything else fails: an ``AttributeError``, ``IndexError``, ``KeyError``, ``LinAlgError``, ``OverflowError``,
``MemoryError``, a ``RuntimeWarning`` from frictionlib, a NaN in the result. The same holds for files: a
parameter file with one field replaced by any JSON value, and a data file mutated anywhere (with a
manifest beside it every mutation must be refused).

Every test draws a fixed number of examples (``max_examples``) with ``derandomize=True``, so the run
is reproducible; sizes a call may allocate are capped (:data:`frictionlib.validation.MAX_VALUES` is
lowered for the run), so a legitimate but large input stays fast.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable
from unittest import mock

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from frictionlib import controllers as C
from frictionlib import disturbances as D
from frictionlib import estimators as E
from frictionlib import metrics as M
from frictionlib import plant as P
from frictionlib import references as R
from frictionlib import stability as S
from frictionlib import stats
from frictionlib import validation
from frictionlib.datasets import DataFileError, load_start_stop_run, load_tribometer, read_epos
from frictionlib.friction import (GMS, AsperityModel, AsperityParams, CoulombViscous, CoulombViscousParams,
                                  GMSParams, LuGre, LuGreParams, StaticStribeck, StribeckParams)
from frictionlib.identification.records import MotionRecord
from frictionlib.params import PACKAGE_DATA
from frictionlib.simulate import simulate

#: the examples of each test (the sum is the number of generated bad inputs of a run: see test_enough_examples)
EXAMPLES = {"argument": 2000, "parameter_file": 300, "tribometer_file": 150, "epos_file": 100}
#: the allocation cap during the run (values per array)
TEST_MAX_VALUES = 200_000


def _settings(name):
    return settings(max_examples=EXAMPLES[name], deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                           HealthCheck.data_too_large])


# ---------------------------------------------------------------------------------------------
# anything a careless caller may pass

class _Opaque:
    def __repr__(self):
        return "<opaque>"


SPECIAL = [None, True, False, np.True_, "1.0", "abc", "", b"1", {}, {"a": 1}, [], [[]], (), _Opaque(),
           math.nan, math.inf, -math.inf, 0, 0.0, -0.0, -1, -1e-9, 1e300, -1e300, 1e-300, 5e-324, 2 ** 64,
           1 + 2j, np.array([]), np.array([math.nan]), np.ones((2, 2, 2)), [1.0, None], [True, False],
           np.array([True, False]), [1.0, "2"], [[1.0], [2.0, 3.0]], np.float32(math.nan), np.int64(-3)]
ANYTHING = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-2 ** 70, max_value=2 ** 70),
    st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.booleans(), st.none()), max_size=4),
    st.text(max_size=6),
)


def _has_nan(value, depth=0) -> bool:
    """True if the result holds a NaN anywhere (arrays, numbers, containers, dataclasses, frames)."""
    if depth > 6:
        return False
    if isinstance(value, (float, np.floating)):
        return bool(np.isnan(value))
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "fc" and bool(np.isnan(value).any())
    if isinstance(value, pd.DataFrame):
        return any(_has_nan(value[c].to_numpy(), depth + 1) for c in value.columns)
    if isinstance(value, dict):
        return any(_has_nan(v, depth + 1) for v in value.values())
    if isinstance(value, (list, tuple)):
        return any(_has_nan(v, depth + 1) for v in value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return any(_has_nan(getattr(value, f.name), depth + 1) for f in dataclasses.fields(value))
    return False


def _names(message: str, name: str) -> bool:
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", message) is not None


# ---------------------------------------------------------------------------------------------
# the entry points: a valid call, and the arguments to replace


@dataclass(frozen=True)
class Entry:
    name: str
    call: Callable
    valid: Callable[[], dict]
    arguments: tuple
    nan_ok: tuple = ()              # result keys documented as NaN when there is nothing to report


GMS_VALID = dict(k=[2e4, 3e4], alpha=[0.4, 0.6], Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0, C=50.0, sigma2=0.4)
LUGRE_VALID = dict(sigma0=1e5, sigma1=316.0, sigma2=0.4, Fc=1.0, Fs=1.5, vs=1e-3)
SMC_VALID = dict(mass=1.0, bandwidth=200.0, reaching_rate=0.1, static_friction=1.0, presliding_uncertainty=1.5,
                 sliding_uncertainty=0.2, presliding_velocity=1e-3)
LOOP = dict(mass=1.0, viscous=0.4, period=1e-3, substeps=10)
NOISE = D.NoiseParams.load(PACKAGE_DATA / "noise.json")


def _gms():
    return GMS(GMSParams(**GMS_VALID))


def _lugre():
    return LuGre(LuGreParams(**LUGRE_VALID))


def _stribeck():
    return StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3))


def _short_reference(batch=1):
    return R.sinusoid([1e-3] * batch, 2.0, 0.05, ramp_duration=0.01)


def _ramp_reference():
    t = np.arange(20) * 1e-3
    return dict(t=t, position=(1e-3 * t)[None], velocity=np.full((1, 20), 1e-3), acceleration=np.zeros((1, 20)))


def _called(k, position, velocity):
    ref = _short_reference(2)
    c = C.SlidingMode(C.SlidingModeParams(**SMC_VALID))
    c.reset(2, ref)
    return c(k, position, velocity, ref)


def _result():
    return simulate(P.Plant(1.0, _stribeck()), C.PD(C.PDParams(1e4, 100.0)), _short_reference())


RESULT = _result()

ENTRIES = [
    # friction parameter sets and models
    Entry("GMSParams", GMSParams, lambda: dict(GMS_VALID), tuple(GMS_VALID) + ("sigma1",)),
    Entry("LuGreParams", LuGreParams, lambda: dict(LUGRE_VALID), tuple(LUGRE_VALID) + ("delta",)),
    Entry("StribeckParams", StribeckParams, lambda: dict(Fc=1.0, Fs=1.4, Vs=1e-3),
          ("Fc", "Fs", "Vs", "delta", "sigma2")),
    Entry("CoulombViscousParams", CoulombViscousParams, lambda: dict(Fc=1.0, sigma2=0.4), ("Fc", "sigma2")),
    Entry("AsperityParams", AsperityParams, lambda: dict(seed=3, n_junctions=8),
          ("seed", "n_junctions", "stiffness_total", "stiffness_cv", "yield_deflection_min", "yield_deflection_max",
           "contact_size", "gap_mean", "sigma2", "aging_time", "strength_gain", "initial_age")),
    Entry("GMS", GMS, lambda: dict(params=GMSParams(**GMS_VALID), against_motion="clamp"),
          ("params", "against_motion")),
    Entry("LuGre", LuGre, lambda: dict(params=LuGreParams(**LUGRE_VALID)), ("params",)),
    Entry("AsperityModel", AsperityModel, lambda: dict(params=AsperityParams(seed=3, n_junctions=8)), ("params",)),
    Entry("CoulombViscous", CoulombViscous, lambda: dict(params=CoulombViscousParams(1.0)), ("params",)),
    Entry("initial_state", lambda batch: _gms().initial_state(batch), lambda: dict(batch=2), ("batch",)),
    Entry("initial_state (static)", lambda batch: _stribeck().initial_state(batch), lambda: dict(batch=2),
          ("batch",)),
    Entry("drive", lambda x, h: _gms().drive(x, h), lambda: dict(x=np.linspace(0, 1e-4, 30), h=1e-4), ("x", "h")),
    Entry("step", lambda state, dx, v, h: _lugre().step(state, dx, v, h),
          lambda: dict(state=_lugre().initial_state(2), dx=np.zeros(2), v=np.zeros(2), h=1e-4),
          ("state", "dx", "v", "h")),
    # the plant
    Entry("Plant", P.Plant, lambda: dict(mass=1.0, friction=_stribeck()), ("mass", "friction")),
    Entry("check_step", P.check_step, lambda: dict(friction=_gms(), mass=1.0, h=1e-5, extra_stiffness=0.0),
          ("friction", "mass", "h", "extra_stiffness")),
    Entry("simulate_open_loop", P.simulate_open_loop,
          lambda: dict(model=_gms(), u=np.full(30, 0.5), mass=1.0, h=1e-5, x0=0.0, v0=0.0),
          ("model", "u", "mass", "h", "x0", "v0")),
    Entry("simulate_spring_drive", P.simulate_spring_drive,
          lambda: dict(model=_gms(), drive_speed=[1e-3], spring_stiffness=1e3, duration=0.01, mass=1.0, h=1e-5,
                       preload=0.0, damping=0.0, record_every=10),
          ("model", "drive_speed", "spring_stiffness", "duration", "mass", "h", "preload", "damping",
           "record_every")),
    Entry("step_map", P.step_map, lambda: dict(mass=1.0, viscous=0.4, h=1e-4), ("mass", "viscous", "h")),
    Entry("period_map", P.period_map, lambda: dict(LOOP), tuple(LOOP)),
    # references
    Entry("Reference", R.Reference, _ramp_reference, ("t", "position", "velocity", "acceleration", "trajectory")),
    Entry("Reference.take", lambda runs: _short_reference(3).take(runs), lambda: dict(runs=[0, 2]), ("runs",)),
    Entry("Reference.broadcast", lambda batch: _short_reference().broadcast(batch), lambda: dict(batch=3),
          ("batch",)),
    Entry("FilteredRandomParams", R.FilteredRandomParams, lambda: dict(duration=0.1, transient=0.02,
                                                                        ramp_duration=0.01),
          ("cutoff_frequency", "order", "rms_amplitude", "duration", "transient", "ramp_duration", "seeds")),
    Entry("filtered_random", R.filtered_random,
          lambda: dict(params=R.FilteredRandomParams(duration=0.1, transient=0.02, ramp_duration=0.01), seeds=[1, 2],
                       duration=0.1, period=1e-3),
          ("params", "seeds", "duration", "period")),
    Entry("sinusoid", R.sinusoid, lambda: dict(amplitude=1e-3, frequency=2.0, duration=0.1, period=1e-3,
                                               ramp_duration=0.02),
          ("amplitude", "frequency", "duration", "period", "ramp_duration")),
    Entry("point_to_point", R.point_to_point, lambda: dict(distance=1e-3, move_duration=0.02, dwell_duration=0.01,
                                                           duration=0.1, period=1e-3),
          ("distance", "move_duration", "dwell_duration", "duration", "period")),
    # disturbances and the measurement
    Entry("Measurement", D.Measurement, lambda: dict(noise_std=1e-7, resolution=1e-7, seed=1),
          ("noise_std", "resolution", "seed")),
    Entry("gaussian_input_disturbance", D.gaussian_input_disturbance,
          lambda: dict(std=0.05, n=50, period=1e-3, seeds=[1, 2], bandwidth=50.0, order=2),
          ("std", "n", "period", "seeds", "bandwidth", "order")),
    Entry("position_noise", D.position_noise, lambda: dict(std=1e-7, n=50, seeds=[1]), ("std", "n", "seeds")),
    Entry("quantize", D.quantize, lambda: dict(x=np.linspace(0, 1e-5, 20), resolution=1e-7), ("x", "resolution")),
    Entry("NoiseParams", D.NoiseParams, lambda: NOISE.to_dict(),
          ("encoder_resolution", "position_noise_std", "disturbance_fraction", "disturbance_seeds",
           "measurement_seeds", "disturbance_bandwidth", "disturbance_filter_order",
           "kalman_unmodelled_force_std", "kalman_initial_velocity_std", "kalman_force_correlation_time")),
    # controllers
    Entry("PDParams", C.PDParams, lambda: dict(proportional_gain=1e4, derivative_gain=10.0),
          ("proportional_gain", "derivative_gain")),
    Entry("PFeedforwardParams", C.PFeedforwardParams, lambda: dict(proportional_gain=1e4),
          ("proportional_gain", "derivative_gain", "mass", "friction_substeps")),
    Entry("SlidingModeParams", C.SlidingModeParams, lambda: dict(SMC_VALID), tuple(SMC_VALID) + ("boundary_layer",)),
    Entry("controller call", _called, lambda: dict(k=0, position=np.zeros(2), velocity=np.zeros(2)),
          ("k", "position", "velocity")),
    # estimators
    Entry("BackwardDifference", E.BackwardDifference, lambda: dict(cutoff=50.0), ("cutoff",)),
    Entry("KalmanVelocity", E.KalmanVelocity,
          lambda: dict(mass=1.0, position_noise_std=1e-7, resolution=1e-7, unmodelled_force_std=1.0),
          ("mass", "position_noise_std", "resolution", "unmodelled_force_std", "initial_velocity_std",
           "unmodelled_force_state", "force_correlation_time")),
    Entry("KalmanVelocity.from_noise", E.KalmanVelocity.from_noise,
          lambda: dict(noise=NOISE, mass=1.0, unmodelled_force_state=False), ("noise", "mass",
                                                                               "unmodelled_force_state")),
    Entry("estimate_record", E.estimate_record,
          lambda: dict(estimator=E.BackwardDifference(), measured_position=np.zeros((1, 20)),
                       applied_force=np.zeros((1, 20)), period=1e-3, x0=0.0),
          ("estimator", "measured_position", "applied_force", "period", "x0")),
    # the loop
    Entry("simulate", simulate,
          lambda: dict(plant=P.Plant(1.0, _stribeck()), controller=C.PD(C.PDParams(1e4, 100.0)),
                       reference=_short_reference()),
          ("plant", "controller", "reference", "substeps", "estimator", "measurement", "input_disturbance",
           "initial_position", "initial_velocity"), nan_ok=("sliding_variable",)),
    # stability
    Entry("spectral_radius", S.spectral_radius, lambda: dict(proportional_gain=1e4, derivative_gain=10.0, **LOOP),
          ("proportional_gain", "derivative_gain") + tuple(LOOP)),
    Entry("sensitivity_peak", S.sensitivity_peak,
          lambda: dict(proportional_gain=1e4, derivative_gain=10.0, frequency_points=50, **LOOP),
          ("proportional_gain", "derivative_gain", "frequency_points") + tuple(LOOP)),
    Entry("margins", S.margins, lambda: dict(proportional_gain=1e4, derivative_gain=10.0, **LOOP),
          ("proportional_gain", "derivative_gain") + tuple(LOOP),
          nan_ok=("phase_crossover_rad_s", "gain_crossover_rad_s")),
    Entry("closed_loop_poles", S.closed_loop_poles, lambda: dict(proportional_gain=1e4, derivative_gain=10.0, **LOOP),
          ("proportional_gain", "derivative_gain") + tuple(LOOP)),
    Entry("zoh_model", lambda **k: S.zoh_model(**k).A, lambda: dict(mass=1.0, viscous=0.4, period=1e-3),
          ("mass", "viscous", "period")),
    # metrics and statistics
    Entry("rms_error", M.rms_error, lambda: dict(error=np.ones((1, 50)), period=1e-3, transient=0.01),
          ("error", "period", "transient")),
    Entry("max_error", M.max_error, lambda: dict(error=np.ones((1, 50)), period=1e-3, transient=0.01),
          ("error", "period", "transient")),
    Entry("control_effort", M.control_effort, lambda: dict(control=np.ones((1, 50)), period=1e-3, transient=0.0),
          ("control", "period", "transient")),
    Entry("total_variation_rate", M.total_variation_rate, lambda: dict(control=np.ones((1, 50)), period=1e-3),
          ("control", "period", "transient")),
    Entry("high_frequency_power", M.high_frequency_power,
          lambda: dict(control=np.ones((1, 64)), period=1e-3, frequency=100.0), ("control", "period", "frequency")),
    Entry("summary", M.summary, lambda: dict(result=RESULT, transient=0.01), ("result", "transient")),
    Entry("interval", stats.interval, lambda: dict(values=[1.0, 2.0, 3.0], confidence=0.95),
          ("values", "confidence")),
    Entry("mean_interval", stats.mean_interval, lambda: dict(values=[[1.0, 2.0, 3.0]], confidence=0.95),
          ("values", "confidence")),
    Entry("paired_ratio", stats.paired_ratio, lambda: dict(numerator=[1.0, 2.0, 3.0], denominator=[2.0, 2.5, 3.5]),
          ("numerator", "denominator", "confidence")),
    # records and data loaders (arguments; the files themselves below)
    Entry("MotionRecord", MotionRecord,
          lambda: dict(time=np.arange(10) * 1e-3, position=np.linspace(0, 1e-4, 10), drive_force=np.ones(10),
                       position_unit="m", force_unit="N"),
          ("time", "position", "drive_force", "position_unit", "force_unit", "name", "position_resolution")),
    Entry("load_tribometer", lambda **k: load_tribometer(**k),
          lambda: dict(path=TRIBOMETER_COPY, nominal_period=0.005, max_irregular_fraction=0.01, max_stroke=0.1),
          ("path", "nominal_period", "expected_samples", "max_irregular_fraction", "max_stroke")),
]


# ---------------------------------------------------------------------------------------------
# a small valid tribometer file (written once into a temporary folder)

def _tribometer_text(n=400) -> str:
    t = np.arange(n) * 0.005
    phase = np.mod(t, 1.0)
    position = -110.0 + 0.2 * np.minimum(phase, 1.0 - phase)            # mm, a triangle of 0.1 mm
    normal = 5e6 * np.minimum(1.0, t / 0.1)                             # uN
    friction = -0.45 * normal * np.sign(np.cos(2 * np.pi * t))          # uN
    rows = "".join(f"{a:.3f}\t{b:.1f}\t{c:.4f}\t{d:.1f}\n" for a, b, c, d in zip(t, normal, position, friction))
    return "Time [s]\tNormal [uN]\tPosition [mm]\tFriction [uN]\n" + rows


@pytest.fixture(scope="module")
def data_folder(tmp_path_factory):
    return tmp_path_factory.mktemp("bad_input_data")


TRIBOMETER_COPY = None      # set by the autouse fixture below (a module-level path the entries read)


@pytest.fixture(autouse=True, scope="module")
def _tribometer_copy(data_folder):
    global TRIBOMETER_COPY
    TRIBOMETER_COPY = data_folder / "plain" / "record.txt"
    TRIBOMETER_COPY.parent.mkdir()
    TRIBOMETER_COPY.write_text(_tribometer_text())
    with mock.patch.object(validation, "MAX_VALUES", TEST_MAX_VALUES):
        yield


CASES = [(entry, argument) for entry in ENTRIES for argument in entry.arguments]


def test_enough_examples():
    """At least 300 generated bad inputs per run, over at least 200 (entry point, argument) pairs."""
    assert sum(EXAMPLES.values()) >= 300 and len(CASES) >= 200, (sum(EXAMPLES.values()), len(CASES))


def _documented(entry, result):
    """The result without the parts documented as NaN when there is nothing to report (``entry.nan_ok``)."""
    if isinstance(result, dict):
        return {k: v for k, v in result.items() if k not in entry.nan_ok}
    if dataclasses.is_dataclass(result) and entry.nan_ok:
        return [getattr(result, f.name) for f in dataclasses.fields(result) if f.name not in entry.nan_ok]
    return result


def test_every_valid_call_works():
    for entry in ENTRIES:
        assert not _has_nan(_documented(entry, entry.call(**entry.valid()))), entry.name


def _check_contract(entry, argument, bad):
    kwargs = entry.valid()
    kwargs[argument] = bad
    try:
        result = entry.call(**kwargs)
    except DataFileError as exc:
        assert str(exc).startswith(str(kwargs.get("path"))), f"{entry.name}({argument}={bad!r}): {exc!r}"
        return
    except (ValueError, TypeError) as exc:
        named = _names(str(exc), argument) or any(_names(str(exc), other) for other in kwargs)
        assert named, f"{entry.name}({argument}={bad!r}) raised without naming an argument: {exc!r}"
        return
    assert not _has_nan(_documented(entry, result)), f"{entry.name}({argument}={bad!r}) returned a NaN"


@_settings("argument")
@given(case=st.sampled_from(CASES), bad=ANYTHING)
def test_any_argument_gives_a_clear_error_or_a_valid_result(case, bad):
    entry, argument = case
    _check_contract(entry, argument, bad)


# ---------------------------------------------------------------------------------------------
# parameter files: one field replaced by any JSON value

JSON_VALUE = st.recursive(st.one_of(st.none(), st.booleans(), st.integers(-10 ** 20, 10 ** 20),
                                    st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=5)),
                          lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                  st.dictionaries(st.text(max_size=3), inner, max_size=2)),
                          max_leaves=5)
PARAMETER_FILES = [(GMSParams, GMS_VALID), (LuGreParams, LUGRE_VALID), (StribeckParams, dict(Fc=1.0, Fs=1.4, Vs=1e-3)),
                   (CoulombViscousParams, dict(Fc=1.0)), (C.SlidingModeParams, SMC_VALID),
                   (C.PDParams, dict(proportional_gain=1e4, derivative_gain=10.0)),
                   (R.FilteredRandomParams, dict(duration=0.1, transient=0.02, ramp_duration=0.01)),
                   (AsperityParams, dict(seed=3, n_junctions=8)), (D.NoiseParams, NOISE.to_dict())]


@_settings("parameter_file")
@given(spec=st.sampled_from(PARAMETER_FILES), data=st.data(), value=JSON_VALUE)
def test_a_parameter_file_field_of_any_json_value(spec, data, value):
    cls, valid = spec
    field = data.draw(st.sampled_from(sorted(valid)), label="field")
    d = json.loads(json.dumps({**valid, field: value}))           # as a JSON file would hold it
    try:
        params = cls.from_dict(d, source="params.json")
    except (ValueError, TypeError) as exc:
        assert "params.json" in str(exc) and _names(str(exc), field), repr(exc)
        return
    assert not _has_nan(params)
    assert not isinstance(value, bool) or isinstance(getattr(params, field), bool), f"{field}={value} taken as a number"


# ---------------------------------------------------------------------------------------------
# data files mutated anywhere

def _mutations(lines):
    """A strategy of (description, mutated lines) for a text file of ``lines``."""
    index = st.integers(0, len(lines) - 1)
    junk = st.sampled_from(["nan", "", "inf", "-inf", "1e999", "abc", "0x10", "1,5", "--1", " ", "\t", "1e-400"])

    def replace_field(i, j, value):
        out = list(lines)
        sep = "\t" if "\t" in out[i] else ";"
        fields = out[i].rstrip("\r\n").split(sep)
        if fields:
            fields[j % len(fields)] = value
        out[i] = sep.join(fields) + "\n"
        return "field", out

    def drop(i, k):
        return "drop", lines[:i] + lines[i + k:]

    def duplicate(i):
        return "duplicate", lines[:i + 1] + lines[i:]

    def swap(i, j):
        out = list(lines)
        out[i], out[j] = out[j], out[i]
        return "swap", out

    def truncate(i, cut):
        return "truncate", lines[:i] + [lines[i][:cut % max(1, len(lines[i]))]]

    def unit(i, u):
        out = list(lines)
        out[0] = re.sub(r"\[[^\]]*\]", f"[{u}]", out[0], count=1 + i % 4)
        return "unit", out

    return st.one_of(
        st.builds(replace_field, index, st.integers(0, 3), junk),
        st.builds(drop, index, st.integers(1, 50)),
        st.builds(duplicate, index),
        st.builds(swap, index, index),
        st.builds(truncate, index, st.integers(0, 40)),
        st.builds(unit, st.integers(0, 3), st.sampled_from(["m", "km", "N", "mN", "kN", "s", "ms", "", "uN"])),
    )


TRIBOMETER_LINES = _tribometer_text().splitlines(keepends=True)


@_settings("tribometer_file")
@given(mutation=_mutations(TRIBOMETER_LINES), with_manifest=st.booleans())
def test_a_mutated_tribometer_file_is_refused_or_loads_finite(data_folder, mutation, with_manifest):
    kind, lines = mutation
    folder = data_folder / ("manifest" if with_manifest else "bare")
    folder.mkdir(exist_ok=True)
    path = folder / "record.txt"
    text = "".join(lines)
    path.write_text(text)
    if with_manifest:
        original = _tribometer_text().encode()
        (folder / "manifest.json").write_text(json.dumps({"files": {"record.txt": {
            "samples": len(TRIBOMETER_LINES) - 1, "sha256": hashlib.sha256(original).hexdigest()}}}))
    try:
        record = load_tribometer(path)
    except DataFileError as exc:
        assert str(exc).startswith(str(path)), exc
        return
    assert not _has_nan(record.data)
    if with_manifest:   # the manifest pins the file: only a mutation that changed nothing may load
        assert text == _tribometer_text(), f"a {kind} mutation loaded despite the manifest"


EPOS_FILE = Path(__file__).resolve().parents[1] / "data" / "external" / "screwdrives" / "experiments" / "driveNo1" / \
    "start_stop" / "50.csv"
EPOS_LINES = EPOS_FILE.read_bytes().decode().replace("\r\n", "\n").splitlines(keepends=True)


@_settings("epos_file")
@given(mutation=_mutations(EPOS_LINES))
def test_a_mutated_epos_export_is_refused_or_loads_finite(data_folder, mutation):
    kind, lines = mutation
    folder = data_folder / "driveNo1" / "start_stop"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "50.csv"
    path.write_text("".join(lines))
    try:
        record = read_epos(path)
        run = load_start_stop_run(path, "driveNo1")
    except DataFileError as exc:
        assert str(exc).startswith(str(path)), exc
        return
    assert not _has_nan(record) and not _has_nan(run.data)


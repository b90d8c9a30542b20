"""The kinds of bad input an audit found accepted silently or refused obscurely in the library core (issue 23).

One test per kind, with the audit's own example and its relatives: each must now raise a ValueError
or TypeError naming the argument and the problem, at the call the user made.
"""
from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from frictionlib import estimators as E
from frictionlib import metrics as M
from frictionlib import references as R
from frictionlib import stability as S
from frictionlib.datasets import DataFileError, load_start_stop_run, load_steady_state_run, load_tribometer
from frictionlib.disturbances import NoiseParams
from frictionlib.friction import (GMS, AsperityModel, AsperityParams, CoulombViscous, CoulombViscousParams,
                                  GMSParams, LuGre, LuGreParams, StaticStribeck, StribeckParams)
from frictionlib.identification.records import MotionRecord
from frictionlib.params import PACKAGE_DATA
from frictionlib.plant import check_step

ROOT = Path(__file__).resolve().parents[1]
TRIBOMETER = ROOT / "data" / "external" / "tribometer"
DRIVES = ROOT / "data" / "external" / "screwdrives" / "experiments"
GMS_PARAMS = GMSParams(k=[2e4, 3e4], alpha=[0.4, 0.6], Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0, C=50.0, sigma2=0.4)
LOOP = dict(mass=1.0, viscous=0.4, period=1e-3, substeps=10)


# booleans taken as numbers ---------------------------------------------------------------------

@pytest.mark.parametrize("make", [lambda: CoulombViscousParams(True), lambda: CoulombViscousParams(1.0, False),
                                  lambda: StribeckParams(Fc=1.0, Fs=np.True_, Vs=1e-3),
                                  lambda: GMSParams(**{**GMS_PARAMS.to_dict(), "sigma1": None, "k": [True, 3e4]}),
                                  lambda: R.sinusoid(True, 1.0, 1.0)])
def test_a_boolean_is_not_a_number(make):
    with pytest.raises(TypeError, match="boolean"):
        make()


def test_a_boolean_in_a_parameter_file_is_refused_naming_file_and_field(tmp_path):
    path = tmp_path / "coulomb.json"
    path.write_text(json.dumps({"Fc": True, "sigma2": 0.4}))
    with pytest.raises(TypeError, match=r"coulomb\.json.*Fc.*boolean"):
        CoulombViscousParams.load(path)


def test_numbers_in_strings_are_not_numbers():
    with pytest.raises(TypeError, match="amplitude.*string"):
        R.sinusoid([1e-3, "2e-3"], 1.0, 1.0)


# references -------------------------------------------------------------------------------------

def _ramp(n=200, T=1e-3):
    t = np.arange(n) * T
    return t, (0.01 * t)[None], np.full((1, n), 0.01), np.zeros((1, n))


@pytest.mark.parametrize("change, name", [
    (lambda x, v, a: (x, 0 * v, a), "velocity"),           # moving, but at zero velocity
    (lambda x, v, a: (x, -v, a), "velocity"),              # moving the other way
    (lambda x, v, a: (x, 2 * v, a), "velocity"),           # twice as fast
    (lambda x, v, a: (x, v, a + 50.0), "acceleration"),    # accelerating at constant velocity
])
def test_a_reference_that_contradicts_itself_is_refused(change, name):
    t, x, v, a = _ramp()
    R.Reference(t, x, v, a)                                # consistent: accepted
    with pytest.raises(ValueError, match=f"{name} is not the derivative"):
        R.Reference(t, *change(x, v, a))
    R.Reference(t, *change(x, v, a), trajectory=False)     # independent desired states: the caller says so


def test_the_library_references_are_consistent_up_to_the_nyquist_frequency():
    for ref in (R.sinusoid(1e-3, 450.0, 0.1), R.point_to_point(1e-3, 2e-3, 1e-3, 0.1),
                R.filtered_random(R.FilteredRandomParams.load(PACKAGE_DATA / "reference_random.json"))):
        assert ref.trajectory and ref.take([0]).trajectory


def test_a_ramp_or_move_longer_than_the_record_is_refused():
    with pytest.raises(ValueError, match="ramp_duration"):
        R.sinusoid(1e-3, 1.0, 1.0, ramp_duration=2.0)
    with pytest.raises(ValueError, match="ramp_duration"):
        R.FilteredRandomParams(duration=1.0, transient=0.1, ramp_duration=1.5)
    with pytest.raises(ValueError, match="half way"):          # used to stop half way without a word
        R.point_to_point(1e-3, move_duration=2.0, dwell_duration=0.5, duration=1.5)
    assert R.point_to_point(1e-3, move_duration=1.0, dwell_duration=0.5, duration=1.5).position[0, -1] == 1e-3


def test_a_huge_reference_is_refused_before_allocating():
    start = time.monotonic()
    with pytest.raises(ValueError, match="duration"):
        R.sinusoid(1e-3, 1, 1e9)                               # was "Unable to allocate 7.28 TiB"
    with pytest.raises(ValueError, match="duration"):
        R.filtered_random(R.FilteredRandomParams(), seeds=[1], duration=1e9)
    with pytest.raises(ValueError, match="batch"):
        R.sinusoid(1e-3, 1, 1.0).broadcast(10 ** 9)
    assert time.monotonic() - start < 1


@pytest.mark.parametrize("runs", [[5], 5, [-6], [0, 9], [1.5], [True], [], "0"])
def test_take_out_of_range_names_the_runs(runs):
    ref = R.sinusoid([1e-3] * 5, 1.0, 0.1)
    with pytest.raises((ValueError, TypeError), match="runs"):
        ref.take(runs)
    assert ref.take([-1, 4]).batch == 2


# plant and friction models ------------------------------------------------------------------------

@pytest.mark.parametrize("h", [-1e-4, 0.0, np.nan, "1e-4"])
def test_check_step_refuses_a_step_that_is_not_positive(h):
    with pytest.raises((ValueError, TypeError), match=r"\bh\b"):
        check_step(GMS(GMS_PARAMS), 1.0, h)
    assert check_step(GMS(GMS_PARAMS), 1.0, 1e-5) < 2


@pytest.mark.parametrize("model", [GMS(GMS_PARAMS), LuGre(LuGreParams(1e5, 316.0, 0.4, 1.0, 1.5, 1e-3)),
                                   AsperityModel(AsperityParams(seed=1, n_junctions=4)),
                                   CoulombViscous(CoulombViscousParams(1.0)),
                                   StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3))])
@pytest.mark.parametrize("batch", [0, -2, 1.5, True])
def test_an_empty_state_is_refused_by_every_model(model, batch):
    with pytest.raises((ValueError, TypeError), match="batch"):
        model.initial_state(batch)


# stability ----------------------------------------------------------------------------------------

def test_margins_of_a_loop_without_a_positive_gain_are_refused():
    with pytest.raises(ValueError, match="proportional_gain must be > 0"):
        S.margins(-1, **LOOP)                                  # was "zero-size array to reduction operation"
    with pytest.raises(ValueError, match="derivative_gain"):
        S.margins(1e4, -5.0, **LOOP)
    assert S.margins(1e4, 10.0, **LOOP)["gain_margin"] > 1


@pytest.mark.parametrize("gain", [np.nan, np.inf, None, "1e4"])
def test_closed_loop_poles_refuse_a_gain_that_is_not_a_number(gain):
    with pytest.raises((ValueError, TypeError), match="proportional_gain"):
        S.closed_loop_poles(gain, **LOOP)                      # NaN was a LinAlgError


# objects where an object is expected ----------------------------------------------------------------

@pytest.mark.parametrize("bad", [None, {"position_noise_std": 1e-7}, "noise.json"])
def test_a_dict_or_none_where_an_object_is_expected(bad):
    with pytest.raises(TypeError, match="noise must be a NoiseParams"):
        E.KalmanVelocity.from_noise(bad, 1.0)
    with pytest.raises(TypeError, match="estimator must be a StateEstimator"):
        E.estimate_record(bad, np.zeros(10), np.zeros(10), 1e-3)
    with pytest.raises(TypeError, match="result must be a SimulationResult"):
        M.summary(bad, 0.1)
    with pytest.raises(TypeError, match="params must be a"):
        GMS(bad)
    with pytest.raises(TypeError, match="params must be a"):
        CoulombViscous(bad)
    E.KalmanVelocity.from_noise(NoiseParams.load(PACKAGE_DATA / "noise.json"), 1.0)


# records --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("units, name", [(("furlong", "N"), "position_unit"), (("m", "N m"), "force_unit"),
                                         (("rad", "N"), "force_unit"), (("mm", "N"), "position_unit")])
def test_a_record_in_units_the_tables_cannot_label_is_refused(units, name):
    kwargs = dict(time=np.arange(10) * 1e-3, position=np.zeros(10), drive_force=np.zeros(10))
    with pytest.raises(ValueError, match=name):
        MotionRecord(**kwargs, position_unit=units[0], force_unit=units[1])
    assert MotionRecord(**kwargs, position_unit="rad", force_unit="N m").speed_unit == "rad/s"


# the tribometer and screw-drive loaders -------------------------------------------------------------

@pytest.fixture
def tribometer_copy(tmp_path):
    """The stored record and its manifest, copied: what a user (or an accident) may then change."""
    for name in ("test_data_2.txt", "manifest.json"):
        shutil.copy(TRIBOMETER / name, tmp_path / name)
    return tmp_path / "test_data_2.txt"


def test_the_stored_record_matches_its_manifest():
    manifest = json.loads((TRIBOMETER / "manifest.json").read_text())["files"]["test_data_2.txt"]
    assert load_tribometer(TRIBOMETER / "test_data_2.txt").n_samples == manifest["samples"] == 42579


def test_a_record_truncated_at_a_line_boundary_fails_without_a_stated_count(tribometer_copy):
    lines = tribometer_copy.read_text().splitlines(keepends=True)
    tribometer_copy.write_text("".join(lines[:-5000]))       # 5000 of 42 579 rows lost, the last line whole
    with pytest.raises(DataFileError, match="37579 samples, but the manifest .* states 42579"):
        load_tribometer(tribometer_copy)


def test_an_edited_record_fails_its_checksum(tribometer_copy):
    text = tribometer_copy.read_text()
    i = text.index("\n", 100000) + 1
    line = text[i:text.index("\n", i)]
    fields = line.split("\t")
    fields[3] = f"{float(fields[3]) * 1.01:.1f}"              # one friction value 1 % off
    tribometer_copy.write_text(text.replace(line, "\t".join(fields), 1))
    with pytest.raises(DataFileError, match="SHA-256"):
        load_tribometer(tribometer_copy)


def test_rows_cut_from_the_middle_fail_even_without_a_manifest(tmp_path):
    lines = (TRIBOMETER / "test_data_2.txt").read_text().splitlines(keepends=True)
    path = tmp_path / "record.txt"
    path.write_text("".join(lines[:10000] + lines[15000:]))
    with pytest.raises(DataFileError, match="gap of 25"):
        load_tribometer(path)


@pytest.mark.parametrize("column, unit, words", [("Position", "m", "position spans 0.2397 m"),
                                                 ("Normal", "N", "normal force reaches"),
                                                 ("Friction", "mN", "friction force reaches")])
def test_a_header_with_the_wrong_unit_fails_clearly(tribometer_copy, column, unit, words):
    text = tribometer_copy.read_text()
    header, rest = text.split("\n", 1)
    old = header.split(f"{column} [")[1].split("]")[0]
    tribometer_copy.write_text(header.replace(f"{column} [{old}]", f"{column} [{unit}]") + "\n" + rest)
    with pytest.raises(DataFileError, match=words):
        load_tribometer(tribometer_copy)                      # mm data under 'm' loaded 0.23 m strokes


def test_a_run_loaded_as_the_other_kind_fails():
    steady = DRIVES / "driveNo1" / "steady_state" / "0.096kg" / "50.csv"
    start_stop = DRIVES / "driveNo1" / "start_stop" / "50.csv"
    with pytest.raises(DataFileError, match="steady-state run"):
        load_start_stop_run(steady, "driveNo1")
    with pytest.raises(DataFileError, match="start-stop run"):
        load_steady_state_run(start_stop, "driveNo1")
    assert load_start_stop_run(start_stop, "driveNo1").kind == "start_stop"
    assert load_steady_state_run(steady, "driveNo1").kind == "steady_state"

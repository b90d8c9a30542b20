"""Identify your own stage: the record identification with its defaults on ordinary servo logs (issue 22).

Simulated records of every stroke profile of frictionlib.identification.synthetic.PROFILES (plateaus inside a
stroke, one speed per stroke, start-stop moves, 25 Hz and 2 kHz sampling, a Stribeck sweep) with a known mass,
Coulomb level, viscous coefficient, direction offset and Stribeck curve (or none), identified with
RecordSettings() and nothing else; the choice of the map; partial results; errors that name the mistake; the
command line on the shipped real records.
"""
import json
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings as hyp_settings, strategies as st

from frictionlib.book.config import BookConfig
from frictionlib.datasets import load_start_stop_run
from frictionlib.friction import LuGre, LuGreParams
from frictionlib.identification import MotionRecord, RecordSettings, identify_record
from frictionlib.identification.map_selection import f_test, speed_levels
from frictionlib.identification.outcomes import IdentificationWarning, NotIdentified, identified
from frictionlib.identification.static_maps import SlidingPoints, fit_static_maps
from frictionlib.identification.synthetic import PROFILES, StrokeMotion, stroke_motion, simulate_record
from frictionlib.identify import main

CONFIG = BookConfig.load()
MASS, FC, SIGMA2, OFFSET, FS, VS = 3.0, 20.0, 50.0, -3.0, 30.0, 0.01
#: the mass within its interval or within this relative error: the interval covers the noise, not the smoothing
#: of the speed changes, which biases a fast-sampled record by a few parts in a thousand
MASS_RTOL = 0.005


def _axis(motion, stribeck=False, seed=1, **kw):
    params = LuGreParams(sigma0=2e5, sigma1=0.0, sigma2=SIGMA2, Fc=FC, Fs=FS if stribeck else FC, vs=VS, delta=2.0)
    t, x = stroke_motion(motion)
    record, _ = simulate_record(LuGre(params), t, x, motion.substeps, 1e-6, 0.2, seed, mass=MASS, offset=OFFSET, **kw)
    return record


def _covers(e, truth, rtol=0.0):
    return e.ci_low <= truth <= e.ci_high or abs(e.value - truth) <= rtol * abs(truth)


@pytest.fixture(scope="module")
def identified_profiles():
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        for name, motion in PROFILES.items():
            stribeck = name == "Stribeck levels"
            record = _axis(motion, stribeck=stribeck)
            # the mass's friction basis is the static map: the lag of a LuGre with a steep Stribeck curve at the
            # slow plateaus biases it (inverse_dynamics docstring), so the sweep is given its mass
            settings = RecordSettings(fit_models=False, mass=MASS if stribeck else None)
            out[name] = (record, identify_record(record, settings))
    return out


@pytest.mark.parametrize("name", [n for n in PROFILES if n != "Stribeck levels"])
def test_every_stroke_profile_is_identified_with_the_defaults(identified_profiles, name):
    record, ident = identified_profiles[name]
    seg = ident.segmentation
    motion = PROFILES[name]
    assert seg.strokes.n == motion.n_strokes and seg.strokes.reaches_sliding.all()
    # a sliding segment on every plateau of every stroke
    assert len(seg.sliding) == sum(len(motion.plateaus[k % len(motion.plateaus)]) for k in range(motion.n_strokes))
    assert _covers(ident.mass_estimate.estimate, MASS, MASS_RTOL)
    maps = ident.maps
    # the offset is one constant force: a shared slope and a Coulomb level per direction
    assert maps.direction_model == "offset" and maps.asymmetric
    for group, level in (("+", FC + OFFSET), ("-", FC - OFFSET)):
        assert _covers(maps.coulomb_viscous[group]["Fc"], level, 1e-3), (group, maps.coulomb_viscous[group])
        assert _covers(maps.coulomb_viscous[group]["sigma2"], SIGMA2, 0.01)
    assert _covers(maps.asymmetry["dFc"], 2 * OFFSET, 1e-3)
    # no Stribeck curve in the friction, none in the map, and it says why
    assert not maps.stribeck and "Coulomb + viscous" in maps.model_name
    assert all(reason for reason in maps.stribeck_reasons.values())
    assert _covers(ident.smc.static_friction, FC, 0.3)


def test_a_stribeck_sweep_is_identified_with_its_constraints(identified_profiles):
    _, ident = identified_profiles["Stribeck levels"]
    maps = ident.maps
    assert maps.direction_model == "offset" and set(maps.stribeck) == {"+", "-"}
    for group, shift in (("+", OFFSET), ("-", -OFFSET)):
        p = maps.stribeck[group]
        assert _covers(p["Fc"], FC + shift, 0.005) and _covers(p["Fs"], FS + shift, 0.005)
        assert _covers(p["Vs"], VS, 0.02) and _covers(p["sigma2"], SIGMA2, 0.03)
        assert p["Fs"].value >= p["Fc"].value >= 0 and p["sigma2"].value >= 0
        assert "Stribeck accepted" in maps.stribeck_reasons[group]
    # with the mass estimated, its second fit holds the maps' Stribeck term (and finds its size)
    record = identified_profiles["Stribeck levels"][0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        estimated = identify_record(record, RecordSettings(fit_models=False))
    assert "Stribeck term" in estimated.friction_basis
    assert estimated.mass_estimate.coefficients["Fs-Fc+"] == pytest.approx(FS - FC, rel=0.02)


def test_speed_levels_that_cannot_resolve_a_stribeck_curve_give_coulomb_viscous_and_say_so():
    # the case: a real Stribeck curve, but three speed levels per stroke
    record = _axis(PROFILES["plateaus in a stroke"], stribeck=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        ident = identify_record(record, RecordSettings(fit_models=False, mass=MASS))
    maps = ident.maps
    assert not maps.stribeck and maps.model_name.startswith("Coulomb + viscous")
    for group in maps.groups():
        assert "3 speed level(s)" in maps.stribeck_reasons[group]
    assert "stribeck_min_levels" in maps.explanation()
    # the fitted map opposes the motion at every speed of its range
    v = np.linspace(-0.12, 0.12, 241)
    assert np.all(maps.curve(v) * v >= 0)


def test_levels_are_clustered_and_the_f_test_is_stated():
    speeds = np.array([0.02, 0.0201, 0.0199, 0.05, 0.0502, 0.1, 0.0999, 0.1003])
    assert speed_levels(speeds, 0.1).tolist() == [0, 0, 0, 1, 1, 2, 2, 2]
    F, p = f_test(10.0, 2, 1.0, 4, 20)
    assert F == pytest.approx(((10 - 1) / 2) / (1 / 16)) and 0 < p < 1e-6
    assert f_test(1.0, 2, 1.0, 4, 4) == (pytest.approx(np.nan, nan_ok=True), 1.0)


@hyp_settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from([-1, 1]), st.floats(1e-3, 1.0), st.floats(0.01, 100.0)),
                min_size=3, max_size=24),
       st.floats(0.0, 5.0), st.floats(-50.0, 50.0))
def test_no_fitted_map_ever_pushes_along_the_motion(points, stribeck_bump, slope):
    direction, speed, level = map(np.array, zip(*points))
    level = level + stribeck_bump * np.exp(-(speed / 0.05) ** 2) + slope * speed
    level = np.maximum(level, 0.01)
    n = speed.size
    sliding = SlidingPoints(direction * speed, direction * level, np.full(n, 0.1), np.full(n, 50), np.arange(n))
    maps = fit_static_maps(sliding, RecordSettings(n_bootstrap=20))
    v = np.concatenate([-np.geomspace(1e-4, 10.0, 50), np.geomspace(1e-4, 10.0, 50)])
    assert np.all(maps.curve(v) * v >= 0)
    for params in maps.stribeck.values():
        assert params["Fs"].value >= params["Fc"].value >= 0 and params["sigma2"].value >= 0


# --------------------------------------------------------------------------------------------- errors that help

def _drive_record(**change):
    record = _axis(PROFILES["plateaus in a stroke"])
    fields = dict(time=record.time, position=record.position, drive_force=record.drive_force)
    fields.update(change)
    return MotionRecord(**fields)


def test_errors_name_the_likely_mistake():
    record = _drive_record()
    with pytest.raises(ValueError, match="sign looks flipped"):
        identify_record(_drive_record(drive_force=-record.drive_force), RecordSettings(fit_models=False))
    with pytest.raises(ValueError, match="sign looks flipped"):
        identify_record(_drive_record(position=-record.position), RecordSettings(fit_models=False))
    with pytest.raises(ValueError, match="settings.mass"):
        identify_record(record, RecordSettings(fit_models=False, mass=1e4))
    with pytest.raises(ValueError, match="columns swapped"):
        identify_record(_drive_record(position=record.drive_force, drive_force=record.position),
                        RecordSettings(fit_models=False))
    for factor, column in ((1e30, "position"), (1e-300, "position")):
        with pytest.raises(ValueError, match=f"check the unit .* of {column}"):
            _drive_record(position=record.position * factor)
    with pytest.raises(ValueError, match="check the unit .* of drive_force"):
        _drive_record(drive_force=record.drive_force * 1e30)
    with pytest.raises(ValueError, match="position_unit and force_unit"):
        MotionRecord(time=record.time, position=record.position, drive_force=record.drive_force,
                     position_unit="furlong")
    n = 4
    good = dict(speed=np.array([0.1, 0.2, -0.1, -0.2]), force=np.array([1.0, 1.1, -1.0, -1.1]),
                spread=np.full(n, 0.1), n_samples=np.full(n, 10), cluster=np.arange(n))
    for name, value, message in (("n_samples", np.full(n, -10), "n_samples must be >= 1"),
                                 ("spread", np.full(n, -0.1), "spread must be >= 0"),
                                 ("cluster", np.array([0, 1.5, 2, 3]), "cluster must hold whole numbers")):
        with pytest.raises(ValueError, match=message):
            SlidingPoints(**{**good, name: value})
    from frictionlib.identification import identify_constant_speed_runs
    with pytest.raises(ValueError, match="velocity_runs and force_runs: .* check the units"):
        identify_constant_speed_runs([np.full(10, 0.1), np.full(10, -0.1)], [np.tile([1e308, -1e308], 5),
                                                                             np.full(10, -1.0)])


def test_a_wrong_mass_or_sign_never_gives_negative_friction():
    record = _drive_record()
    for settings in (RecordSettings(fit_models=False, mass=30.0), RecordSettings(fit_models=False, mass=0.3)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IdentificationWarning)
            try:
                ident = identify_record(record, settings)
            except ValueError as exc:
                assert "mass" in str(exc) or "sign" in str(exc)
                continue
        assert ident.smc.static_friction.value > 0
        assert all(g["Fc"].value > 0 for g in ident.maps.coulomb_viscous.values())


def test_partial_results_say_what_is_missing_and_why():
    path = CONFIG.external_path("screwdrives", "experiments", "driveNo1", "start_stop", "50.csv")
    record = load_start_stop_run(path, "driveNo1").motion_record()
    ident = identify_record(record)                       # the defaults: 25 Hz, one reversal, averaged velocity
    assert ident.settings.window_seconds(record.period) == pytest.approx(0.2)
    assert "give settings.mass" in ident.not_identified["mass"] and ident.mass is None
    assert identified(ident.smc.static_friction) and ident.smc.static_friction.value > 0
    for name in ("v1 (measured on the record)", "presliding distance d", "GMS", "LuGre"):
        assert name in ident.not_identified and ident.not_identified[name]
    assert isinstance(ident.smc.v1, NotIdentified)
    table = ident.table().set_index("quantity")
    assert table.loc["mass (estimated)", "note"] and np.isnan(table.loc["mass (estimated)", "value"])
    # with the mass given: one reversal, so no complete branch for v1, and a transition of less than a sample
    with pytest.warns(IdentificationWarning, match="presliding distance not resolved"):
        given = identify_record(record, RecordSettings(mass=2.2e-6, fit_models=False))
    assert "no complete branch" in given.not_identified["v1 (measured on the record)"]
    assert given.smc.presliding_distance.bound >= 0 and not identified(given.smc.presliding_distance)
    assert np.isnan(given.smc.table().set_index("variable").loc["presliding distance d", "value"])


def test_a_direction_that_drops_out_of_the_mass_is_warned():
    motion = StrokeMotion(plateaus=((0.05, 0.1),), n_strokes=2, directions=(1, -1))
    record = _axis(motion)
    # cut the second stroke to its transition: no direction - rows outside the transitions
    seg_stop = np.flatnonzero(np.diff(np.sign(np.gradient(record.position))) < 0)[0] + 60
    part = record.take(slice(0, seg_stop))
    with pytest.warns(IdentificationWarning, match="direction - has no moving samples"):
        from frictionlib.identification import estimate_mass
        try:
            estimate_mass(part, RecordSettings())
        except ValueError:
            pass


# --------------------------------------------------------------------------------------------- the command

def _start_stop_csv(tmp_path, drive="driveNo1", run="50.csv"):
    path = CONFIG.external_path("screwdrives", "experiments", drive, "start_stop", run)
    out = tmp_path / f"{drive}_{run}"
    load_start_stop_run(path, drive).data.to_csv(out, index=False)
    return out


def test_the_command_on_the_shipped_screw_drive_runs(tmp_path, capsys):
    for drive, run in (("driveNo1", "50.csv"), ("driveNo3", "200.csv")):
        csv = _start_stop_csv(tmp_path, drive, run)
        out = tmp_path / "report.json"
        linear = drive != "driveNo3"
        columns = (["--position", "nut_position_m", "--force", "nut_force_equivalent_N"] if linear else
                   ["--position", "motor_angle_rad", "--force", "motor_torque_Nm", "--rotary"])
        assert main([str(csv), "--time", "time_s", *columns, "--out", str(out), "--bootstrap", "50"]) == 0
        text = capsys.readouterr().out
        assert "static map:" in text and "not identified:" in text and "F_s =" in text
        report = json.loads(out.read_text())
        assert report["smc"]["F_s"]["identified"] and report["smc"]["F_s"]["value"] > 0
        assert report["mass"]["identified"] or report["mass"]["reason"]
        assert report["not identified"] and all(report["not identified"].values())
        dumped = json.dumps(report)
        assert str(tmp_path) not in dumped and "/" not in report["record"]["name"]


def test_the_command_on_the_shipped_tribometer_record(tmp_path, capsys):
    record = CONFIG.external_path("tribometer", "test_data_2.txt")
    out = tmp_path / "tribometer.json"
    args = [str(record), "--time", "Time [s]", "--position", "Position [mm]", "--friction", "Friction [uN]",
            "--position-scale", "1e-3", "--force-scale=-1e-6", "--start", "7.75", "--stop", "60", "--bootstrap", "50",
            "--out", str(out)]
    assert main(args) == 0
    report = json.loads(out.read_text())
    assert report["maps"]["direction model"] == "symmetric" and report["smc"]["presliding distance d"]["identified"]
    assert 2.2 < report["smc"]["F_s"]["value"] < 2.5
    assert set(report["models"]) == {"GMS", "LuGre"}
    assert all(0 < m["nrmse held-out part"] < 0.5 for m in report["models"].values())
    # the file's sign convention is the other one: the error says so
    flipped = [a if a != "--force-scale=-1e-6" else "--force-scale=1e-6" for a in args]
    assert main(flipped + ["--no-models"]) == 2
    assert "sign looks flipped" in capsys.readouterr().err


def test_the_command_refuses_bad_input_in_one_line(tmp_path, capsys):
    csv = _start_stop_csv(tmp_path)
    base = [str(csv), "--time", "time_s", "--position", "nut_position_m", "--force", "nut_force_equivalent_N"]
    for extra, message in ((["--position-scale", "1e30"], "check the unit"),
                           (["--force-scale", "0"], "--force-scale must be a finite, non-zero factor"),
                           (["--mass", "-1"], "mass must be > 0")):
        assert main(base + extra + ["--no-models"]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
    assert main([str(csv), "--time", "nope", "--position", "1", "--force", "2"]) == 2
    assert "is not a column" in capsys.readouterr().err
    assert main([str(tmp_path / "missing.csv"), "--time", "0", "--position", "1", "--force", "2"]) == 2


def test_the_module_runs_as_a_command(tmp_path):
    csv = _start_stop_csv(tmp_path)
    done = subprocess.run([sys.executable, "-m", "frictionlib.identify", str(csv), "--time", "time_s", "--position",
                           "nut_position_m", "--force", "nut_force_equivalent_N", "--bootstrap", "20"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "SMC variables:" in done.stdout


def test_gms_and_lugre_on_a_plateau_log_find_the_coulomb_level_and_the_offset():
    from frictionlib.identification import identification_report
    record = _axis(PROFILES["plateaus in a stroke"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        report = identification_report(record, RecordSettings(n_bootstrap=50))
    for kind in ("GMS", "LuGre"):
        model = report["models"][kind]
        assert model["parameters"]["Fc"] == pytest.approx(FC, rel=0.01)
        assert model["parameters"]["offset"] == pytest.approx(OFFSET, abs=0.05)
        assert model["nrmse held-out part"] < 0.05
    assert report["mass"]["identified"] and report["maps"]["direction model"] == "offset"
    assert "presliding distance d" in report["not identified"] and report["warnings"]
    json.dumps(report, allow_nan=False)

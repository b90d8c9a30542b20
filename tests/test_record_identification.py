"""Identification from arbitrary records, validated on simulated records with known friction.

The simulated records (frictionlib.identification.synthetic, settings and seeds in
data/synthetic_tribometer.json) copy the tribometer: 200 Hz, 229 um strokes, 1 s dwells, 0.2 then
0.25 mm/s, 0.1 um position resolution, its force noise. The friction is a known GMS or LuGre, so the
answers are known: the Coulomb level and the model parameters exactly; the SMC variables through
their definitions, from the same record without noise (same smoother), and from the model's
kinematics (a GMS transition ends at twice the largest break point, 2*alpha_i*Fc/k_i).
"""
import dataclasses

import numpy as np
import pytest

from frictionlib.datasets import load_steady_state_folder
from frictionlib.friction import GMS, GMSParams, LuGre, LuGreParams
from frictionlib.identification import (MotionRecord, RecordSettings, estimate_mass, fit_gms, fit_static_maps,
                                        holdout_validation, identify_constant_speed_runs, identify_record,
                                        segment_record)
from frictionlib.identification.outcomes import identified
from frictionlib.identification.static_maps import SlidingPoints
from frictionlib.identification.synthetic import ReciprocatingMotion, reciprocating_motion, simulate_record
from frictionlib.book.config import BookConfig

CONFIG = BookConfig.load()
CFG = CONFIG.section("synthetic_tribometer")
SETTINGS = RecordSettings(**CFG["identification"])
MOTION = ReciprocatingMotion.from_dict(CFG["motion"])
GMS_TRUE = GMSParams.from_dict(CFG["gms"])
LUGRE_TRUE = LuGreParams.from_dict(CFG["lugre"])
#: where an interval is narrower, stiffnesses must still be within this relative error: the record's
#: position resolution, not its force noise, limits them, and the bootstrap's model of the
#: quantisation (independent errors) underestimates that (model_fit docstring)
STIFFNESS_RTOL = 1e-3


def _record(model, motion=MOTION, seed=0, noisy=True, mass=None):
    t, x = reciprocating_motion(motion)
    return simulate_record(model, t, x, motion.substeps, CFG["position_resolution"] if noisy else 0.0,
                           CFG["force_noise_std"] if noisy else 0.0, seed, mass=mass,
                           position_noise_std=CFG["position_noise_std"] if noisy else 0.0)


@pytest.fixture(scope="module")
def gms_case():
    record, true = _record(GMS(GMS_TRUE), seed=CFG["seeds"]["gms"])
    clean, _ = _record(GMS(GMS_TRUE), noisy=False)
    return record, true, identify_record(record, SETTINGS), identify_record(clean, dataclasses.replace(
        SETTINGS, fit_models=False))


@pytest.fixture(scope="module")
def lugre_case():
    record, _ = _record(LuGre(LUGRE_TRUE), seed=CFG["seeds"]["lugre"])
    return record, identify_record(record, SETTINGS)


def _covers(estimate, truth):
    return estimate.ci_low <= truth <= estimate.ci_high


# --------------------------------------------------------------------------------------------- regimes

def test_regimes_of_the_simulated_record(gms_case):
    record, _, ident, _ = gms_case
    seg = ident.segmentation
    assert seg.strokes.n == MOTION.n_strokes and seg.n_reversals == MOTION.n_strokes - 1
    assert len(seg.dwells) == MOTION.n_strokes + 1                       # the lead-in and one after each stroke
    np.testing.assert_allclose(seg.dwells["duration_s"].iloc[1:], MOTION.dwell, atol=0.1)
    assert len(seg.sliding) == MOTION.n_strokes                          # one steady stretch per stroke
    np.testing.assert_allclose(np.abs(seg.sliding["speed"]), MOTION.speeds[1], rtol=0.01)
    # a GMS transition ends at twice its largest break point; detected within a smoothing window's travel
    s = seg.strokes
    after = np.flatnonzero(s.after_reversal)
    distance = np.abs(record.position[s.transition_end[after]] - record.position[s.onset[after]])
    swing = 2 * np.max(GMS_TRUE.alpha * GMS_TRUE.Fc / GMS_TRUE.k)
    np.testing.assert_allclose(distance, swing, atol=seg.window * record.period * MOTION.speeds[1])
    labels = seg.regimes()
    assert set(labels) == {"dwell", "transition", "sliding", "moving"}
    assert seg.table().set_index("item").loc["reversals", "count"] == MOTION.n_strokes - 1


# --------------------------------------------------------------------------------------------- known answers

def test_static_maps_recover_the_coulomb_level(gms_case):
    maps = gms_case[2].maps
    for group in ("+", "-", "pooled"):
        assert _covers(maps.coulomb_viscous[group]["Fc"], GMS_TRUE.Fc)
        assert np.isnan(maps.coulomb_viscous[group]["sigma2"].value)   # one sliding speed: no viscous slope
    assert not maps.asymmetric and _covers(maps.asymmetry["dFc"], 0.0)
    assert "speeds span a ratio of 1" in maps.stribeck_reasons["pooled"] and not maps.stribeck
    np.testing.assert_allclose(maps.curve(np.array([-2e-4, 3e-4])), [-GMS_TRUE.Fc, GMS_TRUE.Fc], atol=1e-4)


def test_gms_fit_recovers_the_known_model(gms_case):
    fit = gms_case[2].gms
    estimates = fit.estimates()
    assert _covers(estimates["Fc"], GMS_TRUE.Fc) and _covers(estimates["offset"], 0.0)
    truth = {f"k_{i + 1}": k for i, k in enumerate(GMS_TRUE.k)}
    truth.update({f"alpha_{i + 1}": a for i, a in enumerate(GMS_TRUE.alpha)}, stiffness=GMS_TRUE.stiffness)
    for name, value in truth.items():
        e = estimates[name]
        assert _covers(e, value) or abs(e.value - value) <= STIFFNESS_RTOL * value, name
        assert e.ci_low < e.value < e.ci_high
    # the residual is at the level of the position quantisation: stiffness * resolution / sqrt(12)
    assert fit.rms < GMS_TRUE.stiffness * CFG["position_resolution"] / np.sqrt(12)
    assert fit.nrmse < 1e-3 and fit.kind == "GMS" and fit.params.n_elements == 3


def test_lugre_fit_recovers_the_known_model_and_the_models_are_told_apart(gms_case, lugre_case):
    _, ident = lugre_case
    estimates = ident.lugre.estimates()
    assert _covers(estimates["Fc"], LUGRE_TRUE.Fc) and _covers(estimates["offset"], 0.0)
    e = estimates["sigma0"]
    assert _covers(e, LUGRE_TRUE.sigma0) or abs(e.value - LUGRE_TRUE.sigma0) <= STIFFNESS_RTOL * LUGRE_TRUE.sigma0
    # each record is fitted far better by the model that made it
    assert ident.lugre.nrmse < 0.1 * ident.gms.nrmse
    assert gms_case[2].gms.nrmse < 0.1 * gms_case[2].lugre.nrmse


def test_smc_variables_of_the_simulated_record(gms_case):
    record, true, ident, clean = gms_case
    smc, exact = ident.smc, clean.smc
    noise = CFG["force_noise_std"]
    # sliding at the Coulomb level: the band is centred there, its half width is the noise
    assert _covers(smc.static_friction, GMS_TRUE.Fc)
    assert smc.sliding_uncertainty.value < 4 * noise and exact.sliding_uncertainty.value < 1e-6
    # f_s: a GMS holds its sliding force through the dwell, so |F| <= Fc before the band entry; the
    # quadratic smoother overshoots the knee of the transition (the same on the clean record)
    assert np.max(np.abs(true)) == pytest.approx(GMS_TRUE.Fc)
    assert GMS_TRUE.Fc < exact.presliding_uncertainty.value < 1.01 * GMS_TRUE.Fc
    assert smc.presliding_uncertainty.value == pytest.approx(exact.presliding_uncertainty.value, abs=5 * noise)
    # the presliding distance: the band entry, at the end of the swing plus up to half a smoothing
    # window's travel and one sample (the smoothed knee), with and without noise (whose band is wider)
    swing = 2 * np.max(GMS_TRUE.alpha * GMS_TRUE.Fc / GMS_TRUE.k)
    half_window = (ident.segmentation.window // 2 + 1) * record.period * MOTION.speeds[1]
    for result in (smc, exact):
        assert swing <= result.presliding_distance.value <= swing + half_window
    assert smc.kappa.value == pytest.approx(2 * np.pi * np.sqrt(2 * smc.presliding_distance.value))
    assert smc.law.kappa == pytest.approx(smc.kappa.value)
    # the transition ends at the cruising speed, so the measured v1 is that speed
    assert smc.v1.value == pytest.approx(MOTION.speeds[1], rel=0.01)
    # chapter 4's rule for a sinusoidal reference: v1 = kappa f sqrt(A)
    t = np.arange(4001) * 1e-3
    v1, intervals = smc.designed_v1(1e-3 * np.sin(2 * np.pi * t), 1e-3)
    assert v1[0] == pytest.approx(smc.kappa.value * 1.0 * np.sqrt(1e-3), rel=0.01)
    assert intervals[0].ci_low <= v1[0] <= intervals[0].ci_high
    table = smc.table().set_index("variable")
    assert list(table.index[:3]) == ["F_s", "f_p", "f_s"] and table.loc["F_s", "unit"] == "N"


def test_mass_is_estimated_jointly():
    spec = CFG["mass_record"]
    motion = ReciprocatingMotion.from_dict(spec["motion"])
    record, _ = _record(GMS(GMS_TRUE), motion=motion, seed=CFG["seeds"]["mass"], mass=spec["mass"])
    assert record.drive_force is not None and record.friction is None
    settings = dataclasses.replace(SETTINGS, fit_models=False)
    estimate = estimate_mass(record, settings)
    assert _covers(estimate.estimate, spec["mass"])
    assert estimate.estimate.value == pytest.approx(spec["mass"], rel=1e-3)
    assert estimate.coefficients["Fc+"] == pytest.approx(GMS_TRUE.Fc, rel=1e-3)
    assert 0.005 < estimate.relative_excitation < 0.1
    ident = identify_record(record, settings)
    assert ident.mass == estimate.estimate.value and ident.segmentation.mass == ident.mass
    # S0[u] - m S2[x] filters force and acceleration differently where the speed changes, so the band
    # of this record of speed steps is off by a little
    assert ident.smc.static_friction.value == pytest.approx(GMS_TRUE.Fc, rel=1e-3)
    # with the mass given, it is not estimated
    given = identify_record(record, dataclasses.replace(settings, mass=spec["mass"]))
    assert given.mass_estimate is None and given.mass == spec["mass"]


def test_holdout_validation_on_the_simulated_record(gms_case):
    record = gms_case[0]
    result = holdout_validation(record, dataclasses.replace(SETTINGS, n_model_bootstrap=0))
    table = result.table()
    assert list(table["model"]) == ["GMS", "GMS", "LuGre", "LuGre"]
    gms_fitted, gms_held_out = table["normalised rms error"].iloc[:2]
    assert gms_held_out < 1e-3 and gms_held_out < 3 * gms_fitted
    assert table["normalised rms error"].iloc[3] > 10 * gms_held_out
    per_regime = result.validations[1].table().set_index("samples")
    assert per_regime.loc["all", "n"] == per_regime.loc[["sliding", "transition", "dwell"], "n"].sum() + \
        int(np.sum(result.validations[1].regimes[result.validations[1].warmup:] == "moving"))


def test_bootstrap_is_seeded(gms_case):
    record = gms_case[0]
    settings = dataclasses.replace(SETTINGS, fit_models=False)
    one, again = identify_record(record, settings), identify_record(record, settings)
    other = identify_record(record, dataclasses.replace(settings, bootstrap_seed=SETTINGS.bootstrap_seed + 1))
    assert one.table().equals(again.table()) and one.maps.table().equals(again.maps.table())
    np.testing.assert_array_equal(one.smc.table()["value"], other.smc.table()["value"])
    assert not np.allclose(one.smc.table()["bootstrap std"], other.smc.table()["bootstrap std"], rtol=1e-9, atol=0)


# --------------------------------------------------------------------------------------------- constant-speed runs

def _stribeck_level(speed, Fc, Fs, Vs, sigma2):
    return Fc + (Fs - Fc) * np.exp(-(speed / Vs) ** 2) + sigma2 * speed


def test_constant_speed_runs_recover_an_asymmetric_stribeck_map():
    rng = np.random.default_rng(CFG["seeds"]["gms"])
    speeds = np.geomspace(1e-4, 2e-2, 10)
    truth = {1: (1.0, 1.4, 1e-3, 5.0), -1: (1.3, 1.6, 2e-3, 5.0)}
    velocity, force = [], []
    for d, params in truth.items():
        for s in speeds:
            velocity.append(np.full(400, d * s) * (1 + 0.002 * rng.standard_normal(400)))
            force.append(d * _stribeck_level(s, *params) + 0.01 * rng.standard_normal(400))
    result = identify_constant_speed_runs(velocity, force, SETTINGS)
    maps = result.maps
    assert maps.asymmetric and maps.asymmetry["dFc"].ci_high < 0
    for d, name in ((1, "+"), (-1, "-")):
        fitted = maps.stribeck[name]
        for key, value in zip(("Fc", "Fs", "Vs", "sigma2"), truth[d]):
            assert _covers(fitted[key], value), (name, key)
    np.testing.assert_allclose(maps.residuals(), 0.0, atol=0.003)
    # the band holds every run's mean friction; per direction it is narrower
    F_s, f_p = result.static_friction.value, result.sliding_uncertainty.value
    levels = np.abs([f.mean() for f in force])
    assert np.all(np.abs(levels - F_s) <= f_p)
    assert all(result.per_direction[k][1].value < f_p for k in ("+", "-"))
    # the same runs with one map for both directions: no asymmetry, one pooled Stribeck map
    same = [np.sign(v.mean()) * _stribeck_level(abs(v.mean()), *truth[1]) + 0.01 * rng.standard_normal(400)
            for v in velocity]
    symmetric = identify_constant_speed_runs(velocity, same, SETTINGS).maps
    assert not symmetric.asymmetric and list(symmetric.stribeck) == ["pooled"]
    assert _covers(symmetric.stribeck["pooled"]["Fs"], truth[1][1])


def test_the_worm_drive_is_asymmetric():
    folder = load_steady_state_folder(CONFIG.external_path("screwdrives", "experiments", "driveNo3", "steady_state",
                                                           "0.096kg"), "driveNo3")
    result = identify_constant_speed_runs([r.data["motor_velocity_rad_s"] for r in folder.runs],
                                          [r.data["motor_torque_Nm"] for r in folder.runs],
                                          dataclasses.replace(SETTINGS, n_bootstrap=50), "rad/s", "N m")
    cv = result.maps.coulomb_viscous
    assert result.maps.asymmetric and cv["-"]["Fc"].value > 1.8 * cv["+"]["Fc"].value
    assert "N m" in result.maps.table()["unit"].iloc[0]


# --------------------------------------------------------------------------------------------- refusals

def test_records_it_cannot_support_are_refused(gms_case):
    record = gms_case[0]
    with pytest.raises(ValueError, match="too short"):
        identify_record(record.take(slice(0, 150)), SETTINGS)
    with pytest.raises(ValueError, match="sampling too coarse for the smoothing window"):
        identify_record(record, dataclasses.replace(SETTINGS, smoothing_window=0.011))
    first_stroke = MOTION.lead_in + MOTION.stroke / np.mean(MOTION.speeds) + 0.5 * MOTION.dwell
    # one stroke, no reversal: the sliding part is identified, the rest is not, each with its reason
    one = identify_record(record.part(0.0, first_stroke), dataclasses.replace(SETTINGS, fit_models=False))
    assert _covers(one.smc.static_friction, GMS_TRUE.Fc)
    assert one.maps.coulomb_viscous["pooled"]["Fc"].value == pytest.approx(GMS_TRUE.Fc, rel=1e-4)
    assert "0 reversals" in one.not_identified["presliding distance d"]
    assert "no complete branch" in one.not_identified["v1 (measured on the record)"]
    assert not identified(one.smc.v1) and np.isnan(one.smc.v1.value) and one.smc.law is None
    short_strokes = dataclasses.replace(MOTION, stroke=60e-6, n_strokes=6)
    with pytest.raises(ValueError, match="has no sliding"):
        identify_record(_record(GMS(GMS_TRUE), motion=short_strokes)[0], SETTINGS)
    drive = MotionRecord(time=record.time, position=record.position, drive_force=record.friction)
    # a drive force without inertia: the mass is not identified, the sliding part still is (inertia neglected)
    partial = identify_record(drive, SETTINGS)
    assert "give settings.mass" in partial.not_identified["mass"] and partial.mass is None
    assert partial.gms is None and "needs the mass" in partial.not_identified["GMS"]
    assert _covers(partial.smc.static_friction, GMS_TRUE.Fc) and "inertia neglected" in partial.friction_basis
    still = MotionRecord(time=record.time, position=np.zeros_like(record.time), friction=record.friction)
    with pytest.raises(ValueError, match="position never changes"):
        identify_record(still, SETTINGS)
    with pytest.raises(TypeError, match="record must be a MotionRecord"):
        identify_record((record.time, record.position), SETTINGS)
    seg = segment_record(record, SETTINGS)
    maps = fit_static_maps(SlidingPoints.from_segmentation(seg), SETTINGS)
    with pytest.raises(TypeError, match="maps must be a StaticMaps"):
        fit_gms(record, "maps", SETTINGS, seg)


def test_motion_record_and_settings_are_checked():
    t = np.arange(100) * 0.005
    x = np.linspace(0.0, 1e-4, 100)
    uneven = t.copy()
    uneven[50:] += 0.002
    for kwargs, message in (({"time": uneven}, "uniformly sampled"), ({"time": t[::-1]}, "time must increase"),
                            ({"position": x[:99]}, "position must have the shape of time"),
                            ({"friction": None}, "drive_force or friction is required"),
                            ({"position": np.where(t > 0.2, np.nan, x)}, "position must be finite"),
                            ({"name": 3}, "name must be a str")):
        with pytest.raises((ValueError, TypeError), match=message):
            MotionRecord(**{"time": t, "position": x, "friction": np.ones(100), **kwargs})
    for kwargs, name in (({"mass": 0.0}, "mass"), ({"smoothing_order": 5}, "smoothing_order"),
                         ({"dwell_fraction": 0.3}, "dwell_fraction"), ({"sliding_blocks": 1}, "sliding_blocks"),
                         ({"band_quantile": 0.5}, "band_quantile"), ({"v1_statistic": "mode"}, "v1_statistic"),
                         ({"stribeck_min_speed_ratio": 1.0}, "stribeck_min_speed_ratio"),
                         ({"n_bootstrap": 10}, "n_bootstrap"), ({"n_model_bootstrap": 5}, "n_model_bootstrap"),
                         ({"bootstrap_seed": -1}, "bootstrap_seed"), ({"confidence": 1.5}, "confidence"),
                         ({"transition_tolerance": 1.0}, "transition_tolerance")):
        with pytest.raises(ValueError, match=name):
            RecordSettings(**kwargs)
    with pytest.raises(TypeError, match="fit_offset must be a bool"):
        RecordSettings(fit_offset=1)
    with pytest.raises(TypeError, match="settings must be a RecordSettings"):
        identify_record(MotionRecord(time=t, position=x, friction=np.ones(100)), settings={"mass": 1.0})


def test_a_coarse_real_start_stop_run_is_identified_or_refused_honestly():
    from frictionlib.datasets import load_start_stop_run
    path = CONFIG.external_path("screwdrives", "experiments", "driveNo1", "start_stop", "200.csv")
    record = load_start_stop_run(path, "driveNo1").motion_record()
    coarse = dataclasses.replace(SETTINGS, smoothing_window=0.2, stiffness_fraction=1.0, fit_models=False)
    with pytest.raises(ValueError, match="sampling too coarse"):
        identify_record(record, dataclasses.replace(coarse, smoothing_window=0.1))
    # 25 Hz of an averaged velocity: the accelerations do not identify the inertia
    with pytest.raises(ValueError, match="does not identify the mass"):
        estimate_mass(record, coarse)
    with pytest.warns(UserWarning, match="presliding distance not resolved"):
        ident = identify_record(record, dataclasses.replace(coarse, mass=2.2e-6))
    seg = ident.segmentation
    assert seg.strokes.n == 2 and seg.n_reversals == 1 and len(seg.sliding) == 2
    # one reversal: no complete branch between two reversals, so no measured v1
    assert np.isnan(ident.smc.v1.value) and ident.smc.v1_branches.size == 0
    # the presliding distance is not resolved: below one sample of travel at 200 rpm; flagged, with its bound
    d = ident.smc.presliding_distance
    assert not identified(d) and "not resolved" in d.reason and any("not resolved" in w for w in ident.warnings)
    assert 0 < d.bound < 200 * 2 * np.pi / 60 * record.period
    assert ident.maps.table()["unit"].iloc[0] == "N m"


def test_basic_bootstrap_interval_corrects_the_replicates_bias():
    from frictionlib.identification.model_fit import basic_interval
    reps = np.linspace(1.1, 1.3, 201)                       # replicates all above the estimate 1.0
    linear = basic_interval(1.0, reps, 0.9)
    assert linear.ci_low == pytest.approx(2 - np.quantile(reps, 0.95)) and linear.ci_high < 1.0
    log = basic_interval(1.0, reps, 0.9, "log")
    assert log.ci_low == pytest.approx(1 / np.quantile(reps, 0.95)) and 0 < log.ci_low < log.ci_high < 1.0
    assert basic_interval(0.01, np.linspace(0.0, 0.5, 201), 0.9, "nonnegative").ci_low == 0.0
    # an estimate at the bound 0 with every replicate above it: the interval still holds the replicates' spread
    at_bound = basic_interval(0.0, np.linspace(1e-3, 2e-3, 201), 0.9, "nonnegative")
    assert at_bound.ci_low == 0.0 and at_bound.ci_high == pytest.approx(np.quantile(np.linspace(1e-3, 2e-3, 201), 0.95))
    assert np.isnan(basic_interval(1.0, [], 0.9).std)      # no replicates: no interval


def test_the_bootstrap_of_a_statistic_draws_with_replacement_and_needs_two_units():
    from frictionlib.identification.bootstrap import resample_statistic

    values = np.array([1.0, 2.0, 5.0])
    reps = resample_statistic(values, np.max, np.random.default_rng(0), 500)
    assert reps.shape == (500,) and set(np.unique(reps)) == {1.0, 2.0, 5.0}
    # with replacement: P(max < 5) = (2/3)^3, so some replicates miss the largest value, not all
    assert 0 < np.mean(reps < 5.0) < 1
    rng = np.random.default_rng(0)
    assert np.all(np.isnan(resample_statistic(np.array([3.0]), np.max, rng, 10)))
    assert rng.integers(0, 1000) == np.random.default_rng(0).integers(0, 1000), "one unit must draw nothing"

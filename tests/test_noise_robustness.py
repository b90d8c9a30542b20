"""Chapter 5 experiments: statistics, regime misjudgement, batched stacking, parameter files, contracts.

The estimator checks of issue 6 (Kalman convergence on noise-free data, Kalman
beating the backward difference) are in tests/test_estimators.py and the
disturbance statistics and parameter errors in tests/test_disturbances.py;
this file covers what the chapter's experiment code adds on top.
"""
import json

import numpy as np
import pandas as pd
import pytest
import scipy.signal

import frictionlib.params
from frictionlib.controllers import PD, PDParams, SlidingMode, SlidingModeParams
from frictionlib.disturbances import NoiseParams
from frictionlib.estimators import BackwardDifference, KalmanVelocity, estimate_record
from frictionlib.experiments import noise_robustness as nr
from frictionlib.friction import StaticStribeck, StribeckParams
from frictionlib.references import FilteredRandomParams, filtered_random
from frictionlib.simulate import Measurement, Plant, simulate

T = 1e-3
NOISE = NoiseParams.load("noise.json")


# ----------------------------------------------------------------------------- statistics

def test_confidence_interval_on_known_data():
    mean, half = nr.mean_confidence_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    # s = sqrt(2.5), t_{0.975, 4} = 2.776445 (statistical tables)
    assert mean == pytest.approx(3.0)
    assert half == pytest.approx(2.776445 * np.sqrt(2.5) / np.sqrt(5), rel=1e-6)
    _, half90 = nr.mean_confidence_interval([1.0, 2.0, 3.0, 4.0, 5.0], confidence=0.90)
    assert half90 == pytest.approx(2.131847 * np.sqrt(2.5) / np.sqrt(5), rel=1e-6)
    # along an axis, one interval per row; a constant row has zero width
    data = np.array([[1.0, 2.0, 3.0, 4.0, 5.0], [7.0, 7.0, 7.0, 7.0, 7.0]])
    m, h = nr.mean_confidence_interval(data, axis=1)
    np.testing.assert_allclose(m, [3.0, 7.0])
    np.testing.assert_allclose(h, [half, 0.0])
    # a diverged run (inf) makes the mean inf and the interval undefined
    m, h = nr.mean_confidence_interval([1.0, np.inf, 2.0])
    assert np.isinf(m) and np.isnan(h)


def test_confidence_interval_covers_the_true_mean_95_percent_of_the_time():
    # small samples (n = 5): a normal quantile (1.96) instead of Student's t would cover only ~88 %
    rng = np.random.default_rng(60301)
    samples = rng.normal(2.0, 3.0, size=(4000, 5))
    mean, half = nr.mean_confidence_interval(samples, axis=1)
    coverage = np.mean(np.abs(mean - 2.0) <= half)
    assert abs(coverage - 0.95) < 0.015            # binomial std 0.0034


@pytest.mark.parametrize("values, kwargs, match", [
    ([1.0], {}, "at least 2"),
    ([1.0, np.nan, 2.0], {}, "NaN"),
    ([1.0, 2.0], {"confidence": 1.0}, "confidence"),
    ([1.0, 2.0], {"confidence": 0.0}, "confidence"),
])
def test_confidence_interval_bad_input(values, kwargs, match):
    with pytest.raises(ValueError, match=match):
        nr.mean_confidence_interval(values, **kwargs)


# ----------------------------------------------------------------------------- regime misjudgement

def test_regime_misjudgement_is_zero_with_the_true_state_and_counts_disagreements():
    v1 = 2e-3
    truth = np.array([[0.0, 1e-3, 2e-3, 3e-3, -3e-3, -1e-3, 5e-3, 0.0]])
    assert nr.regime_misjudgement(truth, truth, v1, T)[0] == 0.0
    # |v| = v1 is sliding for both: no disagreement from the boundary itself
    assert nr.regime_misjudgement(-truth, truth, v1, T)[0] == 0.0
    estimate = truth.copy()
    estimate[0, 1] = 2.5e-3      # presliding judged sliding
    estimate[0, 4] = -1.9e-3     # sliding judged presliding
    estimate[0, 6] = 4e-3        # wrong value, right regime
    assert nr.regime_misjudgement(estimate, truth, v1, T)[0] == pytest.approx(2 / 8)
    # the transient is left out: from t = 2T on, 1 of the 6 samples is misjudged
    assert nr.regime_misjudgement(estimate, truth, v1, T, transient=2 * T)[0] == pytest.approx(1 / 6)
    # one v1 per run
    both = np.vstack([estimate, estimate])
    rates = nr.regime_misjudgement(both, np.vstack([truth, truth]), np.array([2e-3, 10e-3]), T)
    np.testing.assert_allclose(rates, [2 / 8, 0.0])
    with pytest.raises(ValueError, match="shape"):
        nr.regime_misjudgement(both, truth, v1, T)
    with pytest.raises(ValueError, match="presliding_velocity"):
        nr.regime_misjudgement(truth, truth, -1e-3, T)


# ----------------------------------------------------------------------------- stacking = separate runs

@pytest.fixture(scope="module")
def short_loop():
    ref = filtered_random(FilteredRandomParams.load("reference_random.json"), seeds=[1, 2, 3, 4, 5], duration=1.2)
    plant = Plant(1.0, StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3, sigma2=0.4)))
    smc = SlidingModeParams(mass=1.0, bandwidth=200.0, reaching_rate=[0.5, 1.0, 2.0], static_friction=1.2,
                            presliding_uncertainty=1.5, sliding_uncertainty=0.35, presliding_velocity=1e-3)
    disturbance = 0.05 * np.random.default_rng(7).standard_normal((5, ref.n_samples))
    return ref, plant, smc, disturbance


def test_stacked_controller_and_estimator_equal_separate_runs(short_loop):
    ref, plant, smc, d = short_loop
    sensor = dict(noise_std=1e-7, resolution=1e-7)
    seeds = [11, 12, 13, 14, 15]
    stacked = simulate(plant, nr.StackedController([PD(PDParams(2e4, 200.0)), SlidingMode(smc)], [2, 3]), ref,
                       estimator=nr.StackedEstimator([BackwardDifference(), KalmanVelocity(1.0, 1e-7, 1e-7, 1.0)],
                                                     [2, 3]),
                       input_disturbance=d, measurement=Measurement(**sensor, seed=seeds))
    pd_part = simulate(plant, PD(PDParams(2e4, 200.0)), ref.take([0, 1]), estimator=BackwardDifference(),
                       input_disturbance=d[:2], measurement=Measurement(**sensor, seed=seeds[:2]))
    smc_part = simulate(plant, SlidingMode(smc), ref.take([2, 3, 4]), estimator=KalmanVelocity(1.0, 1e-7, 1e-7, 1.0),
                        input_disturbance=d[2:], measurement=Measurement(**sensor, seed=seeds[2:]))
    for name in ("position", "velocity", "feedback_velocity", "control", "applied_force"):
        np.testing.assert_array_equal(getattr(stacked, name)[:2], getattr(pd_part, name))
        np.testing.assert_array_equal(getattr(stacked, name)[2:], getattr(smc_part, name))
    assert np.all(np.isnan(stacked.sliding_variable[:2]))
    np.testing.assert_array_equal(stacked.sliding_variable[2:], smc_part.sliding_variable)


def test_stacked_estimator_offline_equals_its_parts():
    rng = np.random.default_rng(3)
    y = np.cumsum(1e-6 * rng.standard_normal((4, 300)), axis=1)
    u = rng.standard_normal((4, 300))
    kalman = dict(mass=1.0, position_noise_std=1e-7, resolution=1e-7, unmodelled_force_std=1.0)
    stacked = estimate_record(nr.StackedEstimator([BackwardDifference(), KalmanVelocity(**kalman)], [1, 3]),
                              y, u, T)
    first = estimate_record(BackwardDifference(), y[:1], u[:1], T)
    rest = estimate_record(KalmanVelocity(**kalman), y[1:], u[1:], T)
    for k in range(2):
        np.testing.assert_array_equal(stacked[k][:1], first[k])
        np.testing.assert_array_equal(stacked[k][1:], rest[k])


def test_stacking_checks(short_loop):
    ref, *_ = short_loop
    with pytest.raises(ValueError, match="sizes"):
        nr.StackedController([PD(PDParams(1.0, 0.0))], [2, 3])
    with pytest.raises(ValueError, match="Controller"):
        nr.StackedController([object()], [2])
    with pytest.raises(ValueError, match="batch"):
        nr.StackedController([PD(PDParams(1.0, 0.0))], [2]).reset(5, ref)
    with pytest.raises(ValueError, match="batch"):
        nr.StackedEstimator([BackwardDifference()], [2]).reset(3, T, 0.0)
    with pytest.raises(ValueError, match="before reset"):
        nr.StackedEstimator([BackwardDifference()], [2]).update(np.zeros(2), np.zeros(2))


# ----------------------------------------------------------------------------- parameters

def test_controller_parameters_prefer_the_tuned_file(tmp_path, monkeypatch):
    monkeypatch.setattr(frictionlib.params, "DATA_DIR", tmp_path)
    entry = {"type": "PD", "proportional_gain": 1e4, "derivative_gain": 0.0}
    (tmp_path / "controllers.json").write_text(json.dumps({"P": entry}))
    assert nr.controller_file() == "controllers.json"
    assert nr.controller_parameters("P").proportional_gain == 1e4
    (tmp_path / "controllers_tuned.json").write_text(json.dumps({"P": {**entry, "proportional_gain": 3e4}}))
    assert nr.controller_file() == "controllers_tuned.json"
    assert nr.controller_parameters("P").proportional_gain == 3e4
    # a tuned file without the key is an error, not a silent mix of tuned and untuned sets
    with pytest.raises(ValueError, match="controllers_tuned.json"):
        nr.controller_parameters("SMC")


@pytest.mark.parametrize("field, value", [
    ("n_seeds", 1), ("n_seeds", 0), ("table_duration", -1.0), ("sweep_duration", 0.0), ("estimator_duration", -3.0),
    ("levels", [0.0, -1.0]), ("levels", [1.0, 1.0]), ("bandwidths", [0.0]), ("bandwidth_levels", [0.0]),
    ("gain_scales", [0.0, 1.0]), ("gain_margin_bandwidth", np.nan), ("gain_margin_levels", []),
    ("example_run", 20), ("confidence", 1.5), ("divergence_limit", 0.0),
    ("sensor_scales", [0.0, 10.0]), ("sensor_scales", [-1.0, 1.0]),
])
def test_settings_bad_parameters(field, value):
    with pytest.raises(ValueError, match=field):
        nr.NoiseExperimentSettings(**{field: value})


def test_seed_sets_come_from_the_noise_file():
    dist, meas = nr.seed_sets(nr.NoiseExperimentSettings())
    assert dist == NOISE.disturbance_seeds[:20] and meas == NOISE.measurement_seeds[:20]
    assert len(set(dist) | set(meas)) == 40
    with pytest.raises(ValueError, match="n_seeds"):
        nr.seed_sets(nr.NoiseExperimentSettings(n_seeds=len(NOISE.disturbance_seeds) + 1))


def test_scaled_smc_gain():
    base = SlidingModeParams(mass=2.0, bandwidth=200.0, reaching_rate=0.5, static_friction=1.2,
                             presliding_uncertainty=1.5, sliding_uncertainty=0.3, presliding_velocity=1e-3)
    k_slide, k_pre = nr.switching_gains(base)
    assert k_slide == pytest.approx(0.3 + 2.0 * 0.5) and k_pre == pytest.approx(1.5 + 2.0 * 0.5)
    scaled = nr.scaled_smc_parameters(base, np.array([0.5, 1.0, 3.0]))
    s_slide, s_pre = nr.switching_gains(scaled)
    np.testing.assert_allclose(s_slide, k_slide * np.array([0.5, 1.0, 3.0]))
    np.testing.assert_allclose(s_pre, k_pre * np.array([0.5, 1.0, 3.0]))
    assert scaled.static_friction == base.static_friction
    assert scaled.presliding_velocity == base.presliding_velocity
    with pytest.raises(ValueError, match="gain_scale"):
        nr.scaled_smc_parameters(base, -1.0)


# ----------------------------------------------------------------------------- disturbances of a sweep

def test_disturbance_grid_levels_bandwidths_and_common_random_numbers():
    n, std = 40_000, 0.05
    seeds = NOISE.disturbance_seeds[:3]
    cells = [(0.0, nr.WHITE), (1.0, nr.WHITE), (4.0, nr.WHITE), (2.0, 20.0)]
    d, labels = nr.disturbance_grid(std, n, seeds, cells)
    assert d.shape == (1 + 3 * 3, n) and len(labels) == d.shape[0]
    assert np.all(d[0] == 0) and labels.seed.iloc[0] == nr.NO_SEED and labels.level.iloc[0] == 0
    np.testing.assert_allclose(labels.std_N, labels.level * std)
    rows = labels.level.to_numpy() > 0
    np.testing.assert_allclose(d[rows].std(axis=1), labels.std_N[rows], rtol=0.06)
    # one realisation per bandwidth, scaled by the level (common random numbers)
    np.testing.assert_allclose(d[4:7], 4.0 * d[1:4])
    assert list(labels.seed.iloc[1:4]) == list(seeds)
    # the 20 Hz rows are low-passed: little power above 40 Hz, unlike the white rows
    f, psd = scipy.signal.welch(d[1:], fs=1 / T, nperseg=4096, axis=-1)
    above = psd[:, f > 40].sum(axis=1) / psd.sum(axis=1)
    assert np.all(above[-3:] < 0.01) and np.all(above[:3] > 0.8)


def test_chosen_level_is_the_fraction_of_the_mean_nominal_force():
    ref = nr.loop_reference()
    force = nr.nominal_control_force(ref)
    assert force.shape == (ref.n_samples,)
    # independent check of the feedforward: m*xddot_d plus the GMS driven along x_d at the control rate
    gms = nr.tracking.identified_gms()
    params = nr.controller_parameters("P_feedforward")
    approx = params.mass * ref.acceleration[0] + gms.drive(ref.position[0], T)
    assert np.mean(np.abs(force)) == pytest.approx(np.mean(np.abs(approx)), rel=0.02)
    assert nr.chosen_disturbance_std(NOISE) == pytest.approx(NOISE.disturbance_fraction * np.mean(np.abs(force)))


# ----------------------------------------------------------------------------- experiment contracts

SMALL = nr.NoiseExperimentSettings(n_seeds=2, table_duration=1.5, sweep_duration=1.5, estimator_duration=1.5,
                                   levels=(0.0, 2.0),
                                   bandwidths=(20.0,), bandwidth_levels=(2.0,), gain_scales=(1.0, 2.0),
                                   gain_margin_levels=(4.0,))


@pytest.fixture(scope="module")
def small_table3():
    return nr.table3(SMALL, write=False)


def test_table3_contract(small_table3):
    r = small_table3
    assert list(r.table.scheme) == ["P+FF", "P+FF", "SMC", "SMC"]
    assert r.runs.groupby("scheme").size().to_dict() == {"P+FF": 3, "SMC": 3}
    for label in ("P+FF", "SMC"):
        runs = r.runs[r.runs.scheme == label]
        clean, noisy = runs[runs.level == 0], runs[runs.level == 1]
        row = r.table[(r.table.scheme == label) & (r.table.measure == "RMS")].iloc[0]
        assert row["noise-free (mm)"] == pytest.approx(clean.rms_error_m.iloc[0] * 1e3)
        assert row["disturbed (mm)"] == pytest.approx(noisy.rms_error_m.mean() * 1e3)
        assert row["ratio"] == pytest.approx(np.mean(noisy.rms_error_m / clean.rms_error_m.iloc[0]))
        # the true state: no velocity error, no misjudged regime
        assert np.all(runs.velocity_error_m_per_s == 0)
        if label == "SMC":
            assert np.all(runs.regime_misjudged == 0)
        else:
            assert runs.regime_misjudged.isna().all()
        # the example traces are the runs of the table
        np.testing.assert_allclose(np.sqrt(np.mean(r.error_noise_free[label][r.t >= nr.transient()] ** 2)),
                                   clean.rms_error_m.iloc[0], rtol=1e-12)
    assert r.disturbance_std == pytest.approx(nr.chosen_disturbance_std())
    paper = nr.paper_values()
    assert r.table["paper disturbed (mm)"].tolist() == [paper.loc["P+FF", "rms_mm"], paper.loc["P+FF", "max_mm"],
                                                        paper.loc["SMC", "rms_mm"], paper.loc["SMC", "max_mm"]]


def test_estimator_comparison_contract(small_table3):
    c = nr.estimator_comparison(SMALL, write=False)
    assert len(c.table) == 2 * (1 + 3 * len(SMALL.sensor_scales))
    truth = c.runs[c.runs.source == "true state"]
    assert np.all(truth.velocity_error_m_per_s == 0) and np.all(truth.rms_ratio_to_true_state == 1.0)
    assert np.all(truth[truth.scheme == "SMC"].regime_misjudged == 0)
    estimated = c.runs[c.runs.source != "true state"]
    assert np.all(estimated.velocity_error_m_per_s > 0)
    # the true-state bound is the same simulation as Table 3's disturbed runs
    t3 = small_table3.runs[small_table3.runs.level == 1].set_index(["scheme", "seed"]).rms_error_m
    np.testing.assert_array_equal(truth.set_index(["scheme", "seed"]).rms_error_m.loc[t3.index], t3)
    # a noisier sensor spoils the backward difference more than the force-state Kalman filter
    smc = c.runs[c.runs.scheme == "SMC"].groupby(["sensor", "source"]).velocity_error_m_per_s.mean()
    noisy = nr.sensor_label(10.0, nr.noise_parameters())
    assert smc.loc[(noisy, "backward difference")] > 2 * smc.loc[(noisy, "Kalman (x, v, force)")]
    assert set(c.feedback_velocity) == set(nr.VELOCITY_SOURCES)


def test_sweeps_contract():
    sweep = nr.disturbance_sweep(SMALL, write=False)
    cells = sweep.summary[["scheme", "bandwidth_Hz", "level"]].apply(tuple, axis=1).tolist()
    assert cells == [(s, b, lv) for s in ("P+FF", "SMC") for b, lv in ((nr.WHITE, 0.0), (nr.WHITE, 2.0), (20.0, 2.0))]
    assert np.all(sweep.summary[sweep.summary.level == 0].rms_ratio == 1.0)
    claim = sweep.claim_table(paper_ratio=1e9)      # no run grows a billion-fold: the claim cannot hold
    assert len(claim) == 2 and set(claim["P+FF grows by the paper's ratio"]) == {"no"}
    assert set(claim["claim holds"]) == {"no"}
    margin = nr.gain_margin_sweep(SMALL, write=False)
    assert len(margin.summary) == 4 and margin.summary.n_runs.tolist() == [1, 2, 1, 2]
    np.testing.assert_allclose(margin.summary.std_over_K, margin.summary.std_N / margin.summary.K_sliding_N)
    k = margin.summary.groupby("gain_scale").K_sliding_N.first()
    assert k.loc[2.0] == pytest.approx(2 * k.loc[1.0])


def test_claim_verdicts_on_a_known_summary():
    rows = []
    for level, pff, pff_ci, smc, smc_ci in [(1.0, 5.0, 0.1, 1.02, 0.01), (2.0, 4.0, 0.1, 1.02, 0.01),
                                            (4.0, 6.0, 0.1, 1.5, 0.1), (8.0, 4.6, 0.2, 1.05, 0.1)]:
        for scheme, ratio, ci in (("P+FF", pff, pff_ci), ("SMC", smc, smc_ci)):
            rows.append(dict(scheme=scheme, bandwidth_Hz=nr.WHITE, level=level, std_N=0.05 * level,
                             rms_ratio=ratio, rms_ratio_ci=ci))
    sweep = nr.DisturbanceSweep(summary=pd.DataFrame(rows), runs=pd.DataFrame(), disturbance_std=0.05,
                                settings=nr.NoiseExperimentSettings())
    claim = sweep.claim_table(paper_ratio=4.6)
    assert claim["P+FF grows by the paper's ratio"].tolist() == ["yes", "no", "yes", "within CI"]
    assert claim["SMC barely changes"].tolist() == ["yes", "yes", "no", "within CI"]
    assert claim["claim holds"].tolist() == ["yes", "no", "no", "within CI"]


def test_short_records_are_the_start_of_the_paper_reference():
    full, short = nr.loop_reference(), nr.loop_reference(3.0)
    assert full.n_samples == 10_001 and short.n_samples == 3_001
    np.testing.assert_array_equal(short.position, full.position[:, :3_001])
    np.testing.assert_array_equal(short.acceleration, full.acceleration[:, :3_001])
    # the white disturbance of a short record is the start of the long one too (one generator per seed)
    seeds = NOISE.disturbance_seeds[:2]
    long_d, _ = nr.disturbance_grid(0.05, 10_001, seeds, [(1.0, nr.WHITE), (1.0, 20.0)])
    short_d, _ = nr.disturbance_grid(0.05, 3_001, seeds, [(1.0, nr.WHITE), (1.0, 20.0)])
    np.testing.assert_array_equal(short_d, long_d[:, :3_001])
    with pytest.raises(ValueError, match="duration"):
        nr.loop_reference(20.0)

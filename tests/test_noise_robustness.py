"""Chapter 5 experiments: the loop from the configuration, paired Monte Carlo, Table 3, sweeps, estimators, steps.

The disturbance statistics are in tests/test_disturbances.py and the
estimators' own checks in tests/test_estimators.py; this file covers what the
chapter's experiment code adds on top. The experiments run on a small copy of
the chapter's setup (3 pairs, 1.5 s records) so the contracts can be checked
in seconds; nothing is written into the tree.
"""
import dataclasses
import json
import shutil

import numpy as np
import pandas as pd
import pytest
import scipy.signal

from frictionlib.book import pipeline
from frictionlib import stats
from frictionlib.book.config import BookConfig
from frictionlib.controllers import PD, PDParams, SlidingMode, SlidingModeParams, StackedController
from frictionlib.estimators import BackwardDifference, KalmanVelocity, StackedEstimator, estimate_record
from frictionlib.book import ch05_noise_robustness as nr
from frictionlib.book.ch05_noise_robustness import numbers
from frictionlib.friction import StaticStribeck, StribeckParams
from frictionlib.metrics import rms_error
from frictionlib.references import filtered_random
from frictionlib.book.scorecard import read_quantities
from frictionlib.simulate import Measurement, Plant, simulate

T = 1e-3
SMALL_DURATION = 1.5


@pytest.fixture(scope="module")
def config():
    return BookConfig.load()


def _small_config(config):
    return dataclasses.replace(config, reference=dataclasses.replace(config.reference, duration=SMALL_DURATION))


@pytest.fixture(scope="module")
def settings(config):
    stored = config.section(nr.SECTION, nr.NoiseExperimentSettings)
    return dataclasses.replace(stored, reference_seeds=stored.reference_seeds[:3], sweep_pairs=2,
                               gain_scales=(1.0, 2.0), gain_margin_levels=(4.0,))


@pytest.fixture(scope="module")
def loop(config, settings):
    return nr.noise_loop(_small_config(config), config.results.tuned_controllers(),
                         config.results.identified_gms(), settings)


@pytest.fixture(scope="module")
def runs(loop):
    return nr.table3_runs(loop)


# ----------------------------------------------------------------------------- settings and the loop

def test_the_stored_settings_pair_100_references_with_100_disturbances(config):
    settings = config.section(nr.SECTION, nr.NoiseExperimentSettings)
    assert len(settings.reference_seeds) >= 100
    nr.check_seeds(settings, config.noise)          # enough disturbance / measurement seeds, disjoint lists
    assert len(config.noise.disturbance_seeds) >= len(settings.reference_seeds)


@pytest.mark.parametrize("field, value", [
    ("reference_seeds", [5]), ("reference_seeds", [1, 1, 2]), ("reference_seeds", [-1, 2]),
    ("sweep_pairs", 1), ("sweep_pairs", 4), ("bandwidth_levels", [0.0]), ("gain_scales", [1.0, 1.0]),
    ("gain_margin_bandwidth", np.nan), ("gain_margin_levels", []), ("sensor_scales", [0.0, 10.0]),
    ("sensor_scales", [-1.0, 1.0]), ("example_pair", 3), ("divergence_limit", 0.0), ("barely_changed", 1.5),
])
def test_settings_bad_parameters_name_the_parameter(field, value):
    good = dict(reference_seeds=[11, 12, 13], sweep_pairs=3, example_pair=0)
    with pytest.raises((ValueError, TypeError), match=field):
        nr.NoiseExperimentSettings(**{**good, field: value})


def test_seed_lists_must_be_disjoint_and_long_enough(config, settings):
    shared = dataclasses.replace(settings, reference_seeds=(1, config.noise.disturbance_seeds[0]))
    with pytest.raises(ValueError, match="must not share"):
        nr.check_seeds(shared, config.noise)
    many = dataclasses.replace(settings, reference_seeds=tuple(range(1, len(config.noise.disturbance_seeds) + 2)))
    with pytest.raises(ValueError, match="disturbance_seeds"):
        nr.check_seeds(many, config.noise)


def test_the_loop_needs_both_tuned_schemes(config, settings):
    tuned = config.results.tuned_controllers()
    gms = config.results.identified_gms()
    with pytest.raises(KeyError, match="SMC"):
        nr.noise_loop(config, {"P_feedforward": tuned["P_feedforward"]}, gms, settings)
    with pytest.raises(TypeError, match="SMC"):
        nr.noise_loop(config, {**tuned, "SMC": tuned["P"]}, gms, settings)
    with pytest.raises(TypeError, match="gms"):
        nr.noise_loop(config, tuned, "gms_identified.json", settings)


def test_the_loop_is_built_from_the_configuration(loop, config, settings):
    assert loop.n_pairs == 3 and loop.reference_seeds == settings.reference_seeds
    assert loop.disturbance_seeds == config.noise.disturbance_seeds[:3]
    assert loop.measurement_seeds == config.noise.measurement_seeds[:3]
    assert loop.period == config.setup.control_period and loop.substeps == config.setup.substeps
    expected = filtered_random(config.reference, seeds=[settings.reference_seeds[1]], duration=SMALL_DURATION, period=1e-3)
    np.testing.assert_array_equal(loop.references.position[1], expected.position[0])
    # a subset keeps the chapter's level and its pairs' seeds
    part = loop.take([2])
    assert part.disturbance_std == loop.disturbance_std and part.reference_seeds == (settings.reference_seeds[2],)
    with pytest.raises(ValueError, match="pairs"):
        loop.take([3])
    with pytest.raises(ValueError, match="scheme"):
        loop.controller("PD")


def test_chosen_level_is_the_fraction_of_the_mean_nominal_force(loop, config):
    force = nr.nominal_control_force(loop)
    assert force.shape == (loop.n_pairs, loop.n_samples)
    # independent check of the feedforward: m*xddot_d plus the GMS driven along x_d at the control rate
    from frictionlib.friction.gms import GMS

    approx = loop.params["P+FF"].mass * loop.references.acceleration + GMS(loop.friction_estimate).drive(
        loop.references.position, T)
    assert np.mean(np.abs(force)) == pytest.approx(np.mean(np.abs(approx)), rel=0.02)
    assert loop.disturbance_std == pytest.approx(config.noise.disturbance_fraction * np.mean(np.abs(force)))
    readings = nr.disturbance_readings(loop).set_index("reading")
    assert readings.loc["mean_abs_u_ff", "multiple"] == pytest.approx(1.0)
    assert readings.loc["mean_abs_u_ff", "std_N"] == pytest.approx(loop.disturbance_std)
    assert set(readings.index) == set(nr.READINGS)


# ----------------------------------------------------------------------------- building blocks

def test_regime_misjudgement_is_zero_with_the_true_state_and_counts_disagreements():
    v1 = 2e-3
    truth = np.array([[0.0, 1e-3, 2e-3, 3e-3, -3e-3, -1e-3, 5e-3, 0.0]])
    assert nr.regime_misjudgement(truth, truth, v1, T)[0] == 0.0
    assert nr.regime_misjudgement(-truth, truth, v1, T)[0] == 0.0      # |v| = v1 is sliding for both
    estimate = truth.copy()
    estimate[0, 1] = 2.5e-3      # presliding judged sliding
    estimate[0, 4] = -1.9e-3     # sliding judged presliding
    estimate[0, 6] = 4e-3        # wrong value, right regime
    assert nr.regime_misjudgement(estimate, truth, v1, T)[0] == pytest.approx(2 / 8)
    assert nr.regime_misjudgement(estimate, truth, v1, T, transient=2 * T)[0] == pytest.approx(1 / 6)
    both = np.vstack([estimate, estimate])
    rates = nr.regime_misjudgement(both, np.vstack([truth, truth]), np.array([2e-3, 10e-3]), T)
    np.testing.assert_allclose(rates, [2 / 8, 0.0])
    with pytest.raises(ValueError, match="shape"):
        nr.regime_misjudgement(both, truth, v1, T)
    with pytest.raises(ValueError, match="presliding_velocity"):
        nr.regime_misjudgement(truth, truth, -1e-3, T)


def test_disturbance_cells_levels_bandwidths_and_common_random_numbers(loop, config):
    long = dataclasses.replace(loop, references=filtered_random(config.reference, seeds=list(loop.reference_seeds),
                                                                duration=40.0, period=1e-3))
    cells = [(0.0, nr.WHITE), (1.0, nr.WHITE), (4.0, nr.WHITE), (2.0, 20.0)]
    d, labels = nr.disturbance_cells(long, cells, scheme="SMC")
    n = long.n_pairs
    assert d.shape == (4 * n, long.n_samples) and len(labels) == d.shape[0]
    assert np.all(d[:n] == 0) and np.all(labels.level.iloc[:n] == 0)
    assert list(labels.pair) == list(range(n)) * 4 and set(labels.scheme) == {"SMC"}
    np.testing.assert_allclose(labels.std_N, labels.level * long.disturbance_std)
    disturbed = labels.level.to_numpy() > 0
    np.testing.assert_allclose(d[disturbed].std(axis=1), labels.std_N[disturbed], rtol=0.06)
    np.testing.assert_allclose(d[2 * n:3 * n], 4.0 * d[n:2 * n])     # one realisation per pair, scaled
    assert not np.allclose(d[n], d[n + 1])                            # pairs draw their own numbers
    f, psd = scipy.signal.welch(d[n:], fs=1 / T, nperseg=4096, axis=-1)
    above = psd[:, f > 40].sum(axis=1) / psd.sum(axis=1)
    assert np.all(above[-n:] < 0.01) and np.all(above[:n] > 0.8)      # the 20 Hz rows are low-passed


def test_paired_ratios_divide_by_the_baseline_of_the_same_pair():
    runs = pd.DataFrame({"scheme": ["A", "A", "A", "A", "B", "B"], "pair": [0, 1, 0, 1, 0, 0],
                         "level": [0, 0, 1, 1, 0, 1], "rms_error_m": [2.0, 4.0, 3.0, 2.0, 1.0, 5.0],
                         "max_error_m": [1.0, 1.0, 2.0, 3.0, 1.0, 1.0]})
    out = nr.paired_ratios(runs, ["scheme"], runs.level == 0)
    np.testing.assert_allclose(out.rms_ratio, [1.0, 1.0, 1.5, 0.5, 1.0, 5.0])
    np.testing.assert_allclose(out.max_ratio, [1.0, 1.0, 2.0, 3.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="baseline"):
        nr.paired_ratios(runs, ["scheme"], runs.pair == 0)            # pair 1 has no baseline
    with pytest.raises(ValueError, match="exactly one"):
        nr.paired_ratios(runs, [], runs.level == 0)                   # two baselines on pair 0


def test_summarise_is_the_student_interval_and_counts_divergence():
    runs = pd.DataFrame({"cell": ["a"] * 4 + ["b"] * 3, "x": [1.0, 2.0, 3.0, 4.0, 1.0, np.inf, 2.0],
                         "diverged": [False] * 5 + [True, False]})
    s = nr.summarise(runs, ["cell"], ["x"]).set_index("cell")
    mean, low, high = stats.interval([1.0, 2.0, 3.0, 4.0])
    assert (s.loc["a", "x"], s.loc["a", "x_low"], s.loc["a", "x_high"]) == pytest.approx((mean, low, high))
    assert s.loc["a", "n_runs"] == 4 and s.loc["a", "n_diverged"] == 0
    assert np.isinf(s.loc["b", "x"]) and np.isnan(s.loc["b", "x_low"]) and s.loc["b", "n_diverged"] == 1


def test_scaled_smc_gain():
    base = SlidingModeParams(mass=2.0, bandwidth=200.0, reaching_rate=0.5, static_friction=1.2,
                             presliding_uncertainty=1.5, sliding_uncertainty=0.3, presliding_velocity=1e-3)
    k_slide, k_pre = nr.switching_gains(base)
    assert k_slide == pytest.approx(0.3 + 2.0 * 0.5) and k_pre == pytest.approx(1.5 + 2.0 * 0.5)
    scaled = nr.scaled_smc_parameters(base, np.array([0.5, 1.0, 3.0]))
    s_slide, s_pre = nr.switching_gains(scaled)
    np.testing.assert_allclose(s_slide, k_slide * np.array([0.5, 1.0, 3.0]))
    np.testing.assert_allclose(s_pre, k_pre * np.array([0.5, 1.0, 3.0]))
    assert scaled.static_friction == base.static_friction and scaled.presliding_velocity == base.presliding_velocity
    with pytest.raises(ValueError, match="gain_scale"):
        nr.scaled_smc_parameters(base, -1.0)


# ----------------------------------------------------------------------------- the core's stacking, which the batches rely on

@pytest.fixture(scope="module")
def short_loop():
    ref = filtered_random(BookConfig.load().reference, seeds=[1, 2, 3, 4, 5], duration=1.2, period=1e-3)
    plant = Plant(1.0, StaticStribeck(StribeckParams(Fc=1.0, Fs=1.4, Vs=1e-3, sigma2=0.4)))
    smc = SlidingModeParams(mass=1.0, bandwidth=200.0, reaching_rate=[0.5, 1.0, 2.0], static_friction=1.2,
                            presliding_uncertainty=1.5, sliding_uncertainty=0.35, presliding_velocity=1e-3)
    disturbance = 0.05 * np.random.default_rng(7).standard_normal((5, ref.n_samples))
    return ref, plant, smc, disturbance


def test_stacked_controller_and_estimator_equal_separate_runs(short_loop):
    ref, plant, smc, d = short_loop
    sensor = dict(noise_std=1e-7, resolution=1e-7)
    seeds = [11, 12, 13, 14, 15]
    stacked = simulate(plant, StackedController([PD(PDParams(2e4, 200.0)), SlidingMode(smc)], [2, 3]), ref,
                       estimator=StackedEstimator([BackwardDifference(), KalmanVelocity(1.0, 1e-7, 1e-7, 1.0)],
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


def test_stacked_estimator_offline_equals_its_parts():
    rng = np.random.default_rng(3)
    y = np.cumsum(1e-6 * rng.standard_normal((4, 300)), axis=1)
    u = rng.standard_normal((4, 300))
    kalman = dict(mass=1.0, position_noise_std=1e-7, resolution=1e-7, unmodelled_force_std=1.0)
    stacked = estimate_record(StackedEstimator([BackwardDifference(), KalmanVelocity(**kalman)], [1, 3]), y, u, T)
    first = estimate_record(BackwardDifference(), y[:1], u[:1], T)
    rest = estimate_record(KalmanVelocity(**kalman), y[1:], u[1:], T)
    for k in range(2):
        np.testing.assert_array_equal(stacked[k][:1], first[k])
        np.testing.assert_array_equal(stacked[k][1:], rest[k])


# ----------------------------------------------------------------------------- Table 3 and Figure 8

def test_table3_runs_pair_every_reference_with_its_disturbance(loop, runs):
    assert runs.groupby(["scheme", "level"]).size().to_dict() == {(s, lv): 3 for s in ("P+FF", "SMC")
                                                                   for lv in (0.0, 1.0)}
    assert not runs.diverged.any()
    for scheme in ("P+FF", "SMC"):
        part = runs[runs.scheme == scheme]
        clean = part[part.level == 0].set_index("pair")
        noisy = part[part.level == 1].set_index("pair")
        np.testing.assert_allclose(noisy.rms_ratio, noisy.rms_error_m / clean.rms_error_m.loc[noisy.index])
        assert list(noisy.disturbance_seed) == list(loop.disturbance_seeds)
        assert np.all(clean.rms_ratio == 1.0)


def test_the_noise_free_runs_are_the_plain_loop(loop, runs):
    # an independent path: the scheme simulated directly, no stacking, no guard, no disturbance
    for scheme in ("P+FF", "SMC"):
        result = simulate(loop.plant, loop.controller(scheme), loop.references, substeps=loop.substeps, record=())
        clean = runs[(runs.scheme == scheme) & (runs.level == 0)].sort_values("pair")
        np.testing.assert_array_equal(clean.rms_error_m, rms_error(result.error, T, loop.transient))


def test_table3_summary_and_scorecard_quantities(loop, runs):
    summary = nr.table3_summary(runs)
    assert list(zip(summary.scheme, summary.measure)) == [("P+FF", "rms"), ("P+FF", "max"), ("SMC", "rms"),
                                                          ("SMC", "max")]
    quantities = {row[0]: row[1:] for row in nr.scorecard_rows(loop, runs)}
    for scheme in ("P+FF", "SMC"):
        noisy = runs[(runs.scheme == scheme) & (runs.level == 1)].sort_values("pair")
        clean = runs[(runs.scheme == scheme) & (runs.level == 0)].sort_values("pair")
        row = summary[(summary.scheme == scheme) & (summary.measure == "rms")].iloc[0]
        expected = stats.paired_ratio(noisy.rms_error_m.to_numpy(), clean.rms_error_m.to_numpy())
        assert (row.ratio, row.ratio_low, row.ratio_high) == pytest.approx(expected)
        assert quantities[f"table3.{scheme}.ratio_rms"] == pytest.approx(expected)
        assert row.noise_free_m == pytest.approx(clean.rms_error_m.mean())
    ratios = nr.example_ratios(runs, loop.settings.example_pair)
    assert quantities["fig8.drawn"] == (float(ratios["P+FF"] > ratios["SMC"]),)
    per_pair = nr.scheme_ratio(runs)
    assert quantities["table3.ratio.P+FF/SMC"] == pytest.approx(stats.interval(per_pair))
    with pytest.raises(ValueError, match="pair"):
        nr.example_ratios(runs, 7)
    with pytest.raises(ValueError, match="SMC"):
        nr.table3_summary(runs[runs.scheme == "P+FF"])


def test_figure8_runs_are_the_table_runs_of_the_example_pair(loop, runs):
    f8 = nr.figure8_runs(loop)
    rms = f8.rms().set_index("scheme")
    pair = loop.settings.example_pair
    for scheme in ("P+FF", "SMC"):
        part = runs[(runs.scheme == scheme) & (runs.pair == pair)].set_index("level")
        assert rms.loc[scheme, "noise_free_m"] == part.loc[0.0, "rms_error_m"]    # batch-independent, exactly
        assert rms.loc[scheme, "disturbed_m"] == part.loc[1.0, "rms_error_m"]
    assert f8.reference_seed == loop.reference_seeds[pair] and f8.disturbance_seed == loop.disturbance_seeds[pair]


def test_table3_display_puts_the_papers_numbers_beside_ours(loop, runs, config):
    table = nr.table3_display(nr.table3_summary(runs), config.paper).set_index("tracking error")
    paper = config.paper
    for scheme in ("P+FF", "SMC"):
        assert table.loc["RMS, disturbed (µm)", f"{scheme}: the paper's"] == \
            f"{1e3 * paper['table3'][scheme]['rms_error_mm']:.4g}"
        assert " [" in table.loc["maximum, ratio", f"{scheme}: ours"]       # point [low, high]
    ratio = paper["table3"]["P+FF"]["rms_error_mm"] / paper["table2"]["P+FF"]["rms_error_mm"]
    assert table.loc["RMS, ratio", "P+FF: the paper's"] == f"{ratio:.3g}"


# ----------------------------------------------------------------------------- sweeps

@pytest.fixture(scope="module")
def sweep(loop):
    small = dataclasses.replace(loop, noise=dataclasses.replace(loop.noise, disturbance_level_multipliers=(0.0, 2.0),
                                                                disturbance_bandwidth_sweep=(20.0,)),
                                settings=dataclasses.replace(loop.settings, bandwidth_levels=(2.0,)))
    return small, nr.disturbance_sweep(small.sweep_loop())


def test_sweeps_contract(sweep):
    small, summary = sweep
    cells = summary[["scheme", "bandwidth_Hz", "level"]].apply(tuple, axis=1).tolist()
    assert cells == [(s, b, lv) for s in ("P+FF", "SMC") for b, lv in ((nr.WHITE, 0.0), (nr.WHITE, 2.0),
                                                                        (20.0, 2.0))]
    assert np.all(summary[summary.level == 0].rms_ratio == 1.0) and np.all(summary.n_runs == 2)
    claims = nr.claim_cells(summary, paper_ratio=1e9, barely_changed=0.1)   # nothing grows a billion-fold
    assert len(claims) == 2 and set(claims.pff_grows) == {"no"} and set(claims.claim_holds) == {"no"}
    assert len(nr.claim_table(claims)) == 2


def test_claim_verdicts_on_a_known_summary():
    rows = []
    for level, pff, smc, half in [(1.0, 5.0, 1.02, 0.01), (2.0, 4.0, 1.02, 0.01), (4.0, 6.0, 1.5, 0.1),
                                  (8.0, 4.6, 1.05, 0.1)]:
        for scheme, ratio in (("P+FF", pff), ("SMC", smc)):
            rows.append(dict(scheme=scheme, bandwidth_Hz=nr.WHITE, level=level, std_N=0.05 * level,
                             rms_ratio=ratio, rms_ratio_low=ratio - half, rms_ratio_high=ratio + half))
    claims = nr.claim_cells(pd.DataFrame(rows), paper_ratio=4.6, barely_changed=0.1)
    assert claims.pff_grows.tolist() == ["yes", "no", "yes", "undecided"]
    assert claims.smc_flat.tolist() == ["yes", "yes", "no", "undecided"]
    assert claims.claim_holds.tolist() == ["yes", "no", "no", "undecided"]


def test_gain_margin_contract_and_onset(loop):
    summary = nr.gain_margin_sweep(loop.sweep_loop())
    assert summary.n_runs.tolist() == [2, 2, 2, 2] and summary.gain_scale.tolist() == [1.0, 1.0, 2.0, 2.0]
    np.testing.assert_allclose(summary.std_over_K, summary.std_N / summary.K_sliding_N)
    k = summary.groupby("gain_scale").K_sliding_N.first()
    assert k.loc[2.0] == pytest.approx(2 * k.loc[1.0])
    known = pd.DataFrame({"gain_scale": [1.0] * 3, "level": [1.0, 2.0, 4.0], "std_N": [0.1, 0.2, 0.4],
                          "K_sliding_N": 0.3, "K_presliding_N": 1.6, "std_over_K": [1 / 3, 2 / 3, 4 / 3],
                          "rms_ratio_low": [1.0, 1.05, 1.5], "rms_ratio_high": [1.05, 1.2, 2.0]})
    onset = nr.onset_cells(known, barely_changed=0.1).iloc[0]
    assert onset.held_std_N == 0.1 and onset.changed_std_N == 0.4      # 0.2 is undecided
    assert onset.changed_std_over_K == pytest.approx(4 / 3)


# ----------------------------------------------------------------------------- estimators

@pytest.fixture(scope="module")
def estimators(loop):
    return nr.estimator_runs(loop.sweep_loop())


def test_estimator_comparison_contract(loop, runs, estimators):
    truth = estimators[estimators.source == "true state"]
    assert np.all(truth.velocity_error_m_per_s == 0) and np.all(truth.rms_ratio == 1.0)
    assert np.all(truth[truth.scheme == "SMC"].regime_misjudged == 0)
    assert truth[truth.scheme == "P+FF"].regime_misjudged.isna().all()
    measured = estimators[estimators.source != "true state"]
    assert np.all(measured.velocity_error_m_per_s > 0)
    # the true-state bound is the same simulation as Table 3's disturbed runs
    t3 = runs[(runs.level == 1) & runs.pair.isin([0, 1])].set_index(["scheme", "pair"]).rms_error_m
    np.testing.assert_array_equal(truth.set_index(["scheme", "pair"]).rms_error_m.loc[t3.index], t3)
    # a noisier sensor spoils the backward difference more than the force-state Kalman filter
    smc = estimators[estimators.scheme == "SMC"].groupby(["sensor_scale", "source"]).velocity_error_m_per_s.mean()
    assert smc.loc[(10.0, "backward difference")] > 2 * smc.loc[(10.0, "Kalman (x, v, force)")]
    summary = nr.estimator_comparison(loop.sweep_loop())
    assert len(summary) == 2 + len(loop.settings.sensor_scales) * 4
    assert summary.sensor_scale.isna().sum() == 2
    table = nr.estimator_table(summary, loop.noise)
    assert table.sensor.iloc[0] == "true state" and len(table) == 1 + 3 * len(loop.settings.sensor_scales)
    assert list(table.sensor.iloc[1:4]) == ["exact position"] * 3   # named on each of its rows, no blank


def test_velocity_traces_are_the_comparison_runs_of_the_example_pair(loop, estimators):
    traces = nr.velocity_traces(loop)
    pair = loop.settings.example_pair
    rows = estimators[(estimators.scheme == "SMC") & (estimators.sensor_scale == 1.0) & (estimators.pair == pair)]
    for source, row in rows.set_index("source").iterrows():
        error = rms_error(traces.estimate[source] - traces.true_velocity[source], T, loop.transient)
        assert error == row.velocity_error_m_per_s
    with pytest.raises(ValueError, match="source"):
        nr.make_estimator("finite difference", loop.noise, 1.0)


# ----------------------------------------------------------------------------- the pipeline steps

def test_the_steps_write_their_products_from_the_configuration(config, tmp_path):
    inputs = tmp_path / "inputs"
    shutil.copytree(config.inputs, inputs, ignore=shutil.ignore_patterns("results", "external"))
    section = json.loads((inputs / "noise_robustness.json").read_text())
    section.update(reference_seeds=section["reference_seeds"][:3], sweep_pairs=2, gain_scales=[1.0],
                   gain_margin_levels=[4.0], sensor_scales=[0.0, 1.0])
    (inputs / "noise_robustness.json").write_text(json.dumps(section))
    reference = json.loads((inputs / "reference_random.json").read_text())
    (inputs / "reference_random.json").write_text(json.dumps({**reference, "duration": SMALL_DURATION}))
    noise = json.loads((inputs / "noise.json").read_text())
    (inputs / "noise.json").write_text(json.dumps({**noise, "disturbance_level_multipliers": [0.0, 1.0],
                                                   "disturbance_bandwidth_sweep": [20.0]}))
    results = tmp_path / "results"
    results.mkdir()
    for name in ("controllers_tuned.json", "gms_identified.json"):      # the needs, as the stored products
        shutil.copy(config.results.path(name), results / name)
    small = BookConfig.load(inputs, results)
    steps = ["table3_runs_pff", "table3_runs_smc", "table3", "noise_sweeps", "noise_gain_margin", "noise_estimators"]
    pipeline.run(small, steps, workers=1, fresh=False, log=open(tmp_path / "log", "w"))
    written = {p.name for s in steps for p in pipeline.STEPS[s].products}
    assert all((results / name).is_file() for name in written)
    quantities = read_quantities(small.results)
    for name in ("table3.P+FF.ratio_rms", "table3.SMC.ratio_rms", "table3.ratio.P+FF/SMC", "fig8.drawn"):
        assert name in quantities
    assert quantities["fig8.drawn"].value in (0.0, 1.0) and not quantities["fig8.drawn"].has_interval
    result = nr.Table3Result.read(small.results)
    assert len(result.runs) == 12 and result.row("SMC").n_pairs == 3
    with pytest.raises(KeyError, match="PD"):
        result.row("PD")


# ----------------------------------------------------------------------------- the numbers of the prose

def _known_sweep(smc_first=1.02):
    rows = []
    for scheme, ratios in (("P+FF", [1.0, 1.1, 1.2, 1.3, 1.05, 1.4]), ("SMC", [1.0, smc_first, 1.05, 1.5, 1.03, 2.0])):
        for (bandwidth, level), ratio in zip([(nr.WHITE, 0.0), (nr.WHITE, 1.0), (nr.WHITE, 2.0), (nr.WHITE, 4.0),
                                              (20.0, 1.0), (20.0, 4.0)], ratios):
            half = 0.0 if level == 0 else 0.01
            rows.append(dict(scheme=scheme, bandwidth_Hz=bandwidth, level=level, std_N=0.05 * level,
                             rms_ratio=ratio, rms_ratio_low=ratio - half, rms_ratio_high=ratio + half))
    return pd.DataFrame(rows)


def test_sweep_numbers_on_a_known_sweep(loop):
    q = numbers.sweep_numbers(_known_sweep(), loop, paper_ratio=4.6)
    assert q.smc_flat_level == 2.0 and q.next_level == 4.0 and q.next_verdict == "no"
    assert q.crossover_level == 4.0 and q.top_level == 4.0
    assert q.relations == ["below", "below", "above"] and q.smc_cross == (1.5, 1.49, 1.51)
    assert q.claim_holds == 0 and q.disturbed_cells == 5
    assert q.pff_top_grows == "no"
    assert sorted(q.smc_band) == [(20.0, 2.0), (nr.WHITE, 1.5)]
    assert q.top_sigma_over_force == pytest.approx(0.2 / loop.nominal_force_mean)
    with pytest.raises(ValueError, match="revisit"):
        numbers.sweep_numbers(_known_sweep(smc_first=1.3), loop, paper_ratio=4.6)     # the text no longer fits


def test_the_crossover_is_the_level_from_which_the_intervals_decide_it(loop):
    # a noisy mean above the P+FF's at the lowest level (1.02 against 1.01, intervals overlapping) is no
    # crossing; the crossing is where the SMC's interval lies wholly above the P+FF's, to the top
    sweep = _known_sweep()
    first = (sweep.scheme == "P+FF") & (sweep.level == 1.0) & np.isinf(sweep.bandwidth_Hz)
    sweep.loc[first, ["rms_ratio", "rms_ratio_low", "rms_ratio_high"]] = [1.01, 1.0, 1.02]
    q = numbers.sweep_numbers(sweep, loop, paper_ratio=4.6)
    assert q.relations == ["within the noise", "below", "above"] and q.crossover_level == 4.0
    top = (sweep.scheme == "SMC") & (sweep.level == 4.0) & np.isinf(sweep.bandwidth_Hz)
    sweep.loc[top, ["rms_ratio", "rms_ratio_low", "rms_ratio_high"]] = [1.31, 1.25, 1.4]   # overlaps 1.3 at the top
    with pytest.raises(ValueError, match="not decidedly above"):
        numbers.sweep_numbers(sweep, loop, paper_ratio=4.6)


def test_table3_numbers_say_what_the_intervals_decide(runs, config):
    result = nr.Table3Result(runs=runs, summary=nr.table3_summary(runs), readings=pd.DataFrame())
    q = numbers.table3_numbers(result, config.paper)
    row = result.row("SMC")
    assert q.smc.ratio == (row.ratio, row.ratio_low, row.ratio_high)
    paper_clean = 1e-3 * config.paper["table2"]["P+FF"]["rms_error_mm"]
    assert q.pff.over_paper == pytest.approx(result.row("P+FF").noise_free_m / paper_clean)
    # a P+FF that the disturbance clearly hurts more: the ordering is decided (no pairs needed)
    hurt = runs.copy()
    noisy = (hurt.scheme == "P+FF") & (hurt.level == 1)
    hurt.loc[noisy, "rms_ratio"] = 2.0 + 0.01 * hurt.loc[noisy, "pair"]
    decided = numbers.table3_numbers(nr.Table3Result(hurt, result.summary, result.readings), config.paper)
    assert decided.pairs_needed is None and decided.ordering[1] > 1

"""Adaptive SMC: the causal window estimate, v1 tracking a step, consistency with the fixed design, validation.

Also the point-to-point reference (frictionlib.references.point_to_point) and the chapter's settings file.
"""
import dataclasses

import numpy as np
import pytest

from frictionlib import uncertainty_band as ub
from frictionlib.controllers.adaptive import AdaptiveSlidingMode, AdaptiveSlidingModeParams, adaptive_presliding_velocity, sliding_window_equivalent_sinusoid
from frictionlib.controllers import SlidingMode, SlidingModeParams
from frictionlib.book import ch08_adaptive_smc as chapter
from frictionlib.friction import CoulombViscous, CoulombViscousParams
from frictionlib.book.config import BookConfig
from frictionlib.book.results import MissingResultError
from frictionlib.references import (Reference, filtered_random, point_to_point,
                                    sinusoid)
from frictionlib.simulate import Plant, simulate

from configs import copied_config
from frictionlib.params import read_json, write_json

T = 1e-3
LAW = ub.V1Law(kappa=0.04)


def smc(**over):
    base = dict(mass=1.0, bandwidth=300.0, reaching_rate=0.1, static_friction=1.0, presliding_uncertainty=1.5,
                sliding_uncertainty=0.2, presliding_velocity=2e-3)
    base.update(over)
    return SlidingModeParams(**base)


def adaptive(**over):
    base = dict(sliding_mode=smc(), law=LAW, window=2.0, method="rms")
    base.update(over)
    return AdaptiveSlidingModeParams(**base)


@pytest.fixture(scope="module")
def random_ref():
    return filtered_random(BookConfig.load().reference, seeds=[1, 2, 3], duration=10.0, period=1e-3)


def step_reference(amplitudes, frequencies, step_time=6.0, duration=12.0):
    step = chapter.StepChange(amplitudes, frequencies, step_time, duration, tolerance=0.05)
    return chapter.step_change_reference(step, T)


# ----------------------------------------------------------------------------- point-to-point reference

def test_point_to_point_moves_dwells_and_derivatives():
    D = np.array([2e-3, -1e-3])
    move, dwell = 0.5, 1.0
    r = point_to_point(D, move, dwell, duration=6.0, period=T)
    assert r.batch == 2 and r.n_samples == 6001
    for a in (r.position, r.velocity, r.acceleration):
        np.testing.assert_array_equal(a[:, 0], 0.0)
    cycle = 2 * (move + dwell)
    phase = np.mod(r.t, cycle)
    at_zero = (phase < dwell - 1e-9) | (phase > cycle - 1e-9)
    at_far = (phase > dwell + move + 1e-9) & (phase < 2 * dwell + move - 1e-9)
    np.testing.assert_allclose(r.position[:, at_zero], 0.0, atol=1e-15)
    np.testing.assert_allclose(r.position[:, at_far], np.broadcast_to(D[:, None], r.position[:, at_far].shape),
                               rtol=1e-12)
    np.testing.assert_array_equal(r.velocity[:, at_zero | at_far], 0.0)
    # quintic move: peak speed 15/8 D/T_m, peak acceleration 10/sqrt(3) D/T_m^2 (to the sampling resolution)
    np.testing.assert_allclose(np.abs(r.velocity).max(axis=1), 15 / 8 * np.abs(D) / move, rtol=1e-6)
    np.testing.assert_allclose(np.abs(r.acceleration).max(axis=1), 10 / np.sqrt(3) * np.abs(D) / move ** 2,
                               rtol=1e-4)
    # derivatives consistent with the position (central differences)
    cd_v = (r.position[:, 2:] - r.position[:, :-2]) / (2 * T)
    cd_a = (r.velocity[:, 2:] - r.velocity[:, :-2]) / (2 * T)
    assert np.max(np.abs(cd_v - r.velocity[:, 1:-1])) <= 1e-4 * np.abs(r.velocity).max()
    # the quintic's jerk jumps by 60 D/T_m^3 where a move starts or ends: there a central difference is off by
    # up to half a jump times T; elsewhere by O(T^2)
    jerk_jump = 60 * np.abs(D)[:, None] / move ** 3
    assert np.all(np.abs(cd_a - r.acceleration[:, 1:-1]) <= 0.5 * jerk_jump * T * (1 + 1e-6))


@pytest.mark.parametrize("kwargs, name", [
    (dict(distance=0.0), "distance"), (dict(distance=np.nan), "distance"),
    (dict(move_duration=0.0), "move_duration"), (dict(dwell_duration=-1.0), "dwell_duration"),
    (dict(distance=[1e-3, 2e-3], move_duration=[0.5, 0.5, 0.5]), "broadcast"),
    (dict(duration=0.0), "duration")])
def test_point_to_point_validation(kwargs, name):
    args = dict(distance=1e-3, move_duration=0.5, dwell_duration=1.0, duration=4.0, period=1e-3)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        point_to_point(**args)


# ----------------------------------------------------------------------------- the causal window estimate

@pytest.mark.parametrize("method", ["rms", "reversal"])
def test_window_estimate_is_design_v1s_estimator_on_each_window(random_ref, method):
    """Value k is equivalent_sinusoid of the samples k-N+1..k.

    equivalent_sinusoid is an independent implementation (np.std and its own reversal search).
    """
    window = 1.5
    A, f = sliding_window_equivalent_sinusoid(random_ref.position, T, window, random_ref.velocity,
                                              random_ref.acceleration, method)
    N = int(round(window / T))
    assert np.all(np.isnan(A[:, :N - 1])) and np.all(np.isfinite(A[:, N - 1:]))
    for k in (N - 1, 2345, 6789, random_ref.n_samples - 1):
        sl = slice(k - N + 1, k + 1)
        A_ref, f_ref = ub.equivalent_sinusoid(random_ref.position[:, sl], T, random_ref.velocity[:, sl],
                                              random_ref.acceleration[:, sl], method)
        np.testing.assert_allclose(A[:, k], A_ref, rtol=1e-9)
        np.testing.assert_allclose(f[:, k], f_ref, rtol=1e-9)


@pytest.mark.parametrize("method", ["rms", "reversal"])
def test_schedule_is_causal(random_ref, method):
    """Changing the reference after sample k0 leaves v1 up to k0 exactly as it was, and changes it later."""
    params = adaptive(method=method)
    ref = random_ref.take(0)
    k0 = 5000
    tail = slice(k0 + 1, None)
    pos, vel, acc = (np.array(a) for a in (ref.position, ref.velocity, ref.acceleration))
    pos[:, tail] *= 3.0
    vel[:, tail] *= 3.0
    acc[:, tail] *= 3.0
    changed = Reference(ref.t, pos, vel, acc, trajectory=False)          # a jump at k0: not one trajectory
    a = adaptive_presliding_velocity(params, ref).presliding_velocity
    b = adaptive_presliding_velocity(params, changed).presliding_velocity
    np.testing.assert_array_equal(a[:, :k0 + 1], b[:, :k0 + 1])
    assert not np.allclose(a[:, k0 + 2100:], b[:, k0 + 2100:])


def test_per_run_windows_equal_single_runs(random_ref):
    windows = np.array([1.0, 2.0, 3.5])
    batch = adaptive_presliding_velocity(adaptive(window=windows), random_ref).presliding_velocity
    for b, w in enumerate(windows):
        alone = adaptive_presliding_velocity(adaptive(window=float(w)), random_ref.take(b)).presliding_velocity
        np.testing.assert_array_equal(batch[b], alone[0])


# ----------------------------------------------------------------------------- consistency with the fixed design

@pytest.mark.parametrize("method", ["rms", "reversal"])
def test_constant_sinusoid_gives_the_fixed_design(method):
    """A stationary reference of the law's own type: after one window, v1 is the fixed design_v1 value."""
    A, f = 1.5e-3, 1.0
    ref = sinusoid(A, f, duration=10.0, period=T)
    whole_periods = slice(0, 10000)   # 10 whole periods: the design's equivalent sinusoid is exact
    fixed = ub.design_v1(LAW, ref.position[:, whole_periods], T, ref.velocity[:, whole_periods],
                         ref.acceleration[:, whole_periods], method=method)
    rec = adaptive_presliding_velocity(adaptive(method=method, window=2.0), ref)   # a window of 2 periods
    v = rec.presliding_velocity[0]
    np.testing.assert_array_equal(v[:1999], 2e-3)                          # the initial band, window not full
    np.testing.assert_allclose(v[1999:], fixed[0], rtol=1e-6)
    np.testing.assert_allclose(fixed, LAW(A, f), rtol=1e-5)
    # the whole-record design (10 periods plus one sample) agrees to the end-sample effect
    whole = ub.design_v1(LAW, ref.position, T, ref.velocity, ref.acceleration, method=method)
    np.testing.assert_allclose(v[-1], whole[0], rtol=1e-3)


def test_paper_reference_gives_the_fixed_design_on_average(random_ref):
    """On the paper's reference the window estimate wanders around the whole-record design without bias.

    Per seed, the median of v1 over the record is within 15 % of that seed's whole-record design, and
    within 5 % on average over the seeds.
    """
    rec = adaptive_presliding_velocity(adaptive(window=2.0), random_ref)
    whole = ub.design_v1(LAW, random_ref.position, T, random_ref.velocity, random_ref.acceleration)
    ratio = np.median(rec.presliding_velocity[:, 2000:], axis=1) / whole
    assert np.all(np.abs(ratio - 1) < 0.15), ratio
    assert abs(ratio.mean() - 1) < 0.05, ratio


def test_closed_loop_with_a_constant_reference_equals_the_fixed_smc():
    """Same plant, same sinusoid: the adaptive controller's control history is the fixed SMC's (v1 = design)."""
    ref = sinusoid(1e-3, 2.0, duration=3.0, period=T)
    design = float(ub.design_v1(LAW, ref.position[:, :3000], T, ref.velocity[:, :3000],
                                ref.acceleration[:, :3000])[0])
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4)))
    fixed = simulate(plant, SlidingMode(smc(presliding_velocity=design)), ref)
    controller = AdaptiveSlidingMode(adaptive(sliding_mode=smc(presliding_velocity=design), window=1.0))
    adapted = simulate(plant, controller, ref)
    np.testing.assert_allclose(controller.adaptation.presliding_velocity, design, rtol=1e-9)
    np.testing.assert_allclose(adapted.control, fixed.control, rtol=0, atol=1e-9)
    np.testing.assert_allclose(adapted.sliding_variable, fixed.sliding_variable, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(controller.presliding_velocity, controller.adaptation.presliding_velocity[:, -1])


# ----------------------------------------------------------------------------- tracking a step change

@pytest.mark.parametrize("method", ["rms", "reversal"])
@pytest.mark.parametrize("amplitudes, frequencies", [((2e-3, 0.5e-3), (1.0, 3.3)), ((0.3e-3, 3e-3), (4.0, 0.5))])
def test_v1_tracks_a_step_in_amplitude_and_frequency_within_one_window(method, amplitudes, frequencies):
    """Stated time: one window. From step + window on, v1 stays within 5 % of the law at the new sinusoid."""
    window, step_time = 2.0, 6.0
    ref = step_reference(amplitudes, frequencies, step_time)
    rec = adaptive_presliding_velocity(adaptive(method=method, window=window), ref)
    v, t = rec.presliding_velocity[0], rec.t
    old, new = (float(LAW(a, f)) for a, f in zip(amplitudes, frequencies))
    assert abs(new / old - 1) > 0.5                      # a step the check can see
    before = (t >= window + 1.0) & (t < step_time)        # old sinusoid: f1 = 1 Hz -> 2 whole periods in a window
    if frequencies[0] == 1.0:
        np.testing.assert_allclose(v[before], old, rtol=0.05)
    after = t >= step_time + window
    np.testing.assert_allclose(v[after], new, rtol=0.05)
    settle = chapter.settling_time(t, v, new, 0.05, step_time) - step_time
    assert 0 < settle <= window + T
    # the window does not look ahead: right after the step, v1 has not moved to the new value
    just_after = (t >= step_time) & (t < step_time + 0.05)
    assert np.all(np.abs(v[just_after] / new - 1) > 0.05)


def test_settling_time_definition():
    t = np.arange(10.0)
    value = np.array([5, 5, 1, 1.2, 1, 1.01, 1, 1, 1, 1])
    assert chapter.settling_time(t, value, 1.0, 0.05, after=1.0) == 4.0
    assert chapter.settling_time(t, value, 1.0, 0.05, after=6.0) == 6.0
    assert np.isnan(chapter.settling_time(t, value, 2.0, 0.05, after=0.0))


# ----------------------------------------------------------------------------- hold rules and clipping

def test_dwell_longer_than_the_window_holds_v1():
    ref = point_to_point(2e-3, 0.5, 3.0, duration=14.0, period=T)
    rec = adaptive_presliding_velocity(adaptive(window=2.0), ref)
    v, t, adapted = rec.presliding_velocity[0], rec.t, rec.adapted[0]
    assert not adapted[:1999].any() and np.all(v[:1999] == 2e-3)
    # a window entirely inside a dwell is at rest: v1 is held
    phase = np.mod(t, 7.0)
    at_rest = ((phase >= 5.5) & (phase < 6.5)) & (t > 3.0)   # dwell at D from 3.5 s (+7 s); window 2 s
    assert at_rest.any() and not adapted[at_rest].any()
    for segment in np.split(np.flatnonzero(at_rest), np.flatnonzero(np.diff(np.flatnonzero(at_rest)) > 1) + 1):
        last = np.flatnonzero(adapted[:segment[0]])[-1]       # the last window that saw motion
        assert segment.size == 1000 and np.all(v[segment] == v[last])
    assert adapted.any() and np.all(np.isfinite(v)) and np.all(v > 0)


def test_band_is_clipped():
    ref = sinusoid([0.2e-3, 5e-3], [0.3, 5.0], duration=6.0, period=T)
    unclipped = adaptive_presliding_velocity(adaptive(), ref).presliding_velocity[:, -1]
    assert unclipped[0] < 1e-3 < 3e-3 < unclipped[1]
    clipped = adaptive_presliding_velocity(
        adaptive(minimum_presliding_velocity=1e-3, maximum_presliding_velocity=3e-3), ref).presliding_velocity
    np.testing.assert_allclose(clipped[:, -1], [1e-3, 3e-3])


# ----------------------------------------------------------------------------- validation

@pytest.mark.parametrize("over, name", [
    (dict(window=0.0), "window"), (dict(window=-1.0), "window"), (dict(window=np.nan), "window"),
    (dict(window=[[1.0]]), "window"), (dict(method="fft"), "method"),
    (dict(minimum_presliding_velocity=-1e-3), "minimum_presliding_velocity"),
    (dict(minimum_presliding_velocity=2e-3, maximum_presliding_velocity=1e-3), "maximum_presliding_velocity"),
    (dict(maximum_presliding_velocity=np.nan), "maximum_presliding_velocity"),
    (dict(rest_amplitude=0.0), "rest_amplitude"), (dict(law="kinematic"), "law"),
    (dict(sliding_mode=None), "sliding_mode"),
    (dict(sliding_mode=smc(presliding_velocity=[1e-3, 2e-3]), window=[1.0, 2.0, 3.0]), "window")])
def test_parameter_validation_names_the_parameter(over, name):
    with pytest.raises(ValueError, match=name):
        adaptive(**over)


def test_window_checks_at_reset_and_controller_checks():
    ref = sinusoid(1e-3, 1.0, duration=3.0, period=T)
    with pytest.raises(ValueError, match="window .*longer than the reference record"):
        adaptive_presliding_velocity(adaptive(window=5.0), ref)
    with pytest.raises(ValueError, match="window must hold at least 2 samples"):
        adaptive_presliding_velocity(adaptive(window=1e-4), ref)
    with pytest.raises(ValueError, match="params must be AdaptiveSlidingModeParams"):
        AdaptiveSlidingMode(smc())
    with pytest.raises(ValueError, match="method"):
        sliding_window_equivalent_sinusoid(ref.position, T, 1.0, method="median")
    controller = AdaptiveSlidingMode(adaptive(window=[1.0, 2.0]))
    with pytest.raises(ValueError, match="batch"):
        controller.reset(3, ref)
    with pytest.raises(RuntimeError, match="reset"):
        AdaptiveSlidingMode(adaptive())(0, np.zeros(1), np.zeros(1), ref)


def test_parameters_round_trip(tmp_path):
    p = adaptive(window=1.5, method="reversal", maximum_presliding_velocity=5e-3)
    path = write_json(tmp_path / "adaptive.json", p.to_dict())
    q = AdaptiveSlidingModeParams.from_dict(read_json(path))
    assert isinstance(q.sliding_mode, SlidingModeParams) and isinstance(q.law, ub.V1Law)
    assert q.to_dict() == p.to_dict()


# ----------------------------------------------------------------------------- chapter 8's settings, inputs and step

PRODUCTS = ("controllers_tuned.json", "v1_law.json", "gms_identified.json", "v1_calibration.json",
            "smc_identified.json")


def _inputs(tmp_path, edit=None, products=PRODUCTS):
    return copied_config(tmp_path, edit, products)


def test_chapter_settings_define_a_held_out_set():
    config = BookConfig.load()
    s = chapter.load_settings(config)
    assert not set(s.reference_seeds) & set(config.reference.seeds)
    assert s.evaluation_start >= s.window
    kinds = {f.kind for f in s.families}
    assert kinds == {"filtered_random", "sinusoid", "point_to_point"}
    random = [f.parameters for f in s.families if f.kind == "filtered_random"]
    amplitudes = [p["rms_amplitude"] for p in random]
    cutoffs = [p["cutoff_frequency"] for p in random]
    assert max(amplitudes) / min(amplitudes) >= 10 - 1e-9          # amplitudes span a decade
    assert min(cutoffs) <= 0.5 and max(cutoffs) >= 5.0
    assert s.method == config.section("v1_design")["design_method"]   # the v1 chapter's estimator
    assert set(s.controllers("clean")) == set(chapter.CONTROLLERS)
    assert "whole-record SMC" not in s.controllers("disturbed")
    with pytest.raises(ValueError, match="evaluation_start"):
        dataclasses.replace(s, evaluation_start=s.window / 2)
    with pytest.raises(ValueError, match="parameters"):
        chapter.ReferenceFamily("bad", "sinusoid", {"amplitude": 1e-3})
    with pytest.raises(ValueError, match="disturbed_controllers"):
        dataclasses.replace(s, disturbed_controllers=("adaptive SMC",))
    with pytest.raises(ValueError, match="disturbed_controllers"):
        dataclasses.replace(s, disturbed_controllers=("fixed SMC", "PID"))
    with pytest.raises(ValueError, match="disturbance_seeds"):
        dataclasses.replace(s, disturbance_seeds=s.disturbance_seeds[:3])


@pytest.mark.parametrize("fallback", ["fallback_law_kappa", "fallback_calibration_factor"])
def test_no_fallback_constants_are_accepted(tmp_path, fallback):
    def edit(name, d):
        if name == "adaptive_smc":
            d[fallback] = 2.0
    with pytest.raises(ValueError, match=fallback):
        chapter.load_settings(_inputs(tmp_path, edit, products=()))


@pytest.mark.parametrize("missing", PRODUCTS)
def test_a_missing_input_product_names_its_file_and_make_results(tmp_path, missing):
    config = _inputs(tmp_path, products=[p for p in PRODUCTS if p != missing])
    settings = chapter.load_settings(config)
    with pytest.raises(MissingResultError, match=missing.replace(".", "[.]") + ".*make results"):
        chapter.controller_inputs(config, settings)


def test_controller_setup_applies_each_rule_once():
    config = BookConfig.load()
    settings = chapter.load_settings(config)
    inputs = chapter.controller_inputs(config, settings)
    setup = chapter.controller_setup(config, settings, inputs)
    ref = filtered_random(config.reference, period=1e-3)
    designed = ub.design_v1(inputs.law, ref.position, ref.period, ref.velocity, ref.acceleration, settings.method)
    assert setup.fixed_v1 == pytest.approx(designed.mean(), rel=1e-12)
    fields = [f.name for f in dataclasses.fields(SlidingModeParams)]
    differ = lambda a, b: {f for f in fields if np.any(getattr(a, f) != getattr(b, f))}  # noqa: E731
    assert differ(setup.fixed, inputs.smc) == {"presliding_velocity"}
    assert differ(setup.consistent, setup.fixed) == {"sliding_uncertainty"}
    assert setup.consistent.sliding_uncertainty == config.results.identified_smc().sliding_uncertainty
    assert setup.calibrated.presliding_velocity == pytest.approx(inputs.calibration * setup.fixed_v1)
    assert setup.calibrated_adaptive.minimum_presliding_velocity == pytest.approx(inputs.calibration * setup.fixed_v1)
    assert setup.calibrated_adaptive.law.kappa == pytest.approx(inputs.calibration * inputs.law.kappa)
    assert setup.consistent_adaptive.sliding_mode == setup.consistent and setup.adaptive.sliding_mode == setup.fixed
    s = setup.fixed
    assert setup.switching_velocity_step == pytest.approx(
        (s.presliding_uncertainty + s.mass * s.reaching_rate) * config.setup.control_period / s.mass)
    with pytest.raises(TypeError, match="inputs"):
        chapter.controller_setup(config, settings, "inputs")
    with pytest.raises(ValueError, match="calibration"):
        dataclasses.replace(inputs, calibration=0.0)


def _small(name, d):
    """A reduced chapter 8: two families, short records, two controllers when disturbed."""
    if name == "adaptive_smc":
        d.update(window=1.0, duration=3.0, evaluation_start=1.0, runs_per_family=2, reference_seeds=[201, 202],
                 disturbance_seeds=[80101, 80102, 80103, 80104], measurement_seeds=[80201, 80202, 80203, 80204],
                 disturbed_controllers=["fixed SMC", "adaptive SMC"], window_study=[1.0, 2.0],
                 families=[d["families"][0], d["families"][5]])
        d["step_change"].update(step_time=2.5, duration=5.0)
    return d


def test_the_step_runs_every_controller_and_pairs_the_runs(tmp_path):
    config = _inputs(tmp_path, _small)
    chapter.produce_adaptive_smc(config)
    held = chapter.load_results(config)
    runs = held.runs
    clean, disturbed = runs[runs["condition"] == "clean"], runs[runs["condition"] == "disturbed"]
    assert len(clean) == len(chapter.CONTROLLERS) * (2 + 1) and len(disturbed) == 2 * (2 + 2)
    # the ratios are the geometric means of the paired per-run ratios
    a = clean[clean["controller"] == "adaptive SMC"].sort_values(["family", "run"])
    b = clean[clean["controller"] == "fixed SMC"].sort_values(["family", "run"])
    expected = np.exp(np.mean(np.log(a["rms_error_m"].to_numpy() / b["rms_error_m"].to_numpy())))
    assert held.ratio("adaptive SMC")[0] == pytest.approx(expected, rel=1e-9)
    # a deterministic family runs once when clean: a ratio without an interval
    sine = held.ratio("adaptive SMC", family="sinusoid 0.2 Hz, 1 mm")
    assert np.isfinite(sine[0]) and np.isnan(sine[1])
    # the family table is the mean of the runs
    fam = held.families.set_index(["condition", "family", "controller"])
    mean = clean.groupby(["family", "controller"])["rms_error_m"].mean()
    for (family, controller), value in mean.items():
        assert fam.loc[("clean", family, controller), "rms_error_m"] == pytest.approx(value, rel=1e-9)
    # the fixed SMCs use one band; P+FF has none
    settings = chapter.load_settings(config)
    setup = chapter.controller_setup(config, settings, chapter.controller_inputs(config, settings))
    np.testing.assert_allclose(clean.loc[clean["controller"] == "fixed SMC", "v1_mean_m_per_s"], setup.fixed_v1)
    assert clean.loc[clean["controller"] == "P+FF", "v1_mean_m_per_s"].isna().all()
    card = config.results.read_csv("scorecard_adaptive.csv").set_index("quantity")
    assert "adaptive.ratio_rms" in card.index
    assert card.loc["adaptive.ratio_rms", "value"] == pytest.approx(held.ratio("adaptive SMC")[0], rel=1e-9)
    assert (card["low"] <= card["value"]).all() and (card["value"] <= card["high"]).all()


def test_geometric_ratio_and_interval():
    ratio, lo, hi = chapter.geometric_ratio([1.0, 2.0, 4.0], [2.0, 4.0, 8.0])
    assert ratio == pytest.approx(0.5) and lo == pytest.approx(0.5) and hi == pytest.approx(0.5)
    r, lo, hi = chapter.geometric_ratio([1.0, 4.0], [1.0, 1.0])
    assert r == pytest.approx(2.0)
    half = 12.706204736174707 * np.std(np.log([1.0, 4.0]), ddof=1) / np.sqrt(2)   # t(0.975, 1 dof)
    assert np.log(hi / r) == pytest.approx(half) and np.log(r / lo) == pytest.approx(half)
    assert np.isnan(chapter.geometric_ratio([3.0], [1.5])[1])

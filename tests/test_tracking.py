"""Chapter 3: the loop, the tuned optimum, the SMC variables, Table 2 and its step-size check, the offset check."""
import dataclasses
import json

import numpy as np
import pandas as pd
import pytest

from frictionlib import stats
from frictionlib.book.config import BookConfig
from frictionlib.book.schemes import table2_keys
from frictionlib.controllers import (PD, DivergenceGuard, PDParams, SlidingModeParams, StackedController,
                                     load_parameter_sets)
from frictionlib.book import ch03_smc_tuning as tr
from frictionlib.book.ch03_smc_tuning import checks
from frictionlib.book.ch03_smc_tuning import table2
from frictionlib.book.ch03_smc_tuning import tuning
from frictionlib.friction import CoulombViscous, CoulombViscousParams
from frictionlib.friction.asperity import AsperityModel
from frictionlib.plant import Plant, simulate_open_loop
from frictionlib.references import sinusoid
from frictionlib.simulate import simulate

CONFIG = BookConfig.load()
PROTOCOL = tuning.TuningProtocol.from_config(CONFIG)


@pytest.fixture(scope="module")
def loop():
    return tr.tracking_loop(CONFIG)


@pytest.fixture(scope="module")
def tuned():
    return CONFIG.results.tuned_controllers()


# ----------------------------------------------------------------------------- the loop and its runs

def test_pure_p_linear_loop_is_unstable_above_about_one_kn_per_m(loop, tuned):
    """The claim behind the P/PD split: the hold's lag beats the viscous damping above ~1 kN/m."""
    table = checks.pure_p_linear_stability(loop, [100.0, 300.0, 3e3, 2e4, 1e5])
    radius = table["spectral_radius"].to_numpy()
    assert np.all(radius[:2] < 1) and np.all(radius[2:] > 1)
    assert np.all(np.diff(radius[2:]) > 0)
    assert np.all((table["growth_rate"] > 0) == (radius > 1))
    # the tuned P and P+FF are linearly unstable (friction-limited), the tuned PD is stable inside the margin
    rows = checks.tuned_parameter_table(loop, tuned, PROTOCOL.frequency_points).set_index("scheme")
    assert rows.loc["P", "spectral_radius"] > 1 and rows.loc["P_feedforward", "spectral_radius"] > 1
    assert rows.loc["PD", "spectral_radius"] < 1
    assert rows.loc["PD", "sensitivity_peak"] <= PROTOCOL.max_sensitivity + 1e-9
    assert np.isnan(rows.loc["P", "sensitivity_peak"])


def test_divergence_guard_stops_only_the_diverging_run_also_around_a_stacked_controller():
    plant = Plant(1.0, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.4)))
    ref = sinusoid(1e-3, 1.0, duration=1.0, period=1e-3)
    unstable, stable = PD(PDParams(3e6, 0.0)), PD(PDParams(2e4, 200.0))
    for controller in (PD(PDParams([3e6, 2e4], [0.0, 200.0])), StackedController([unstable, stable], [1, 1])):
        guarded, diverged = tr.run_guarded(plant, controller, ref.broadcast(2), 1e-2, 10)
        assert diverged.tolist() == [True, False]
        alone = simulate(plant, PD(PDParams(2e4, 200.0)), ref)
        np.testing.assert_array_equal(guarded.error[1], alone.error[0])
        rms, mx = tr.error_measures(guarded, diverged, transient=0.1)
        assert np.isinf(rms[0]) and np.isinf(mx[0]) and np.isfinite(rms[1])
    with pytest.raises(ValueError, match="limit"):
        DivergenceGuard(unstable, limit=0.0)


def test_a_batched_evaluation_equals_each_request_run_alone(loop):
    """The contract behind the side-by-side tuning: a run's result does not depend on its batch."""
    runs = tuning.CandidateRuns(dataclasses.replace(loop, threads=2), (2,))
    requests = {"p": runs.feedback("feedback", [2e4, 5e4], 0.0), "ff": runs.feedback("feedforward", 2.4e4, 0.0)}
    together = runs.evaluate(requests)
    for name, controller in (("p", runs.feedback("feedback", [2e4, 5e4], 0.0)),
                             ("ff", runs.feedback("feedforward", 2.4e4, 0.0))):
        alone = tuning.CandidateRuns(dataclasses.replace(loop, threads=1), (2,)).evaluate({name: controller})[name]
        np.testing.assert_array_equal(together[name].rms, alone.rms)
        np.testing.assert_array_equal(together[name].max, alone.max)
    assert together["p"].rms.shape == (2, 1) and together["ff"].rms.shape == (1, 1)
    with pytest.raises(ValueError, match="kind"):
        runs.feedback("lead-lag", 1.0, 0.0)


def test_loop_parts_are_checked(loop):
    with pytest.raises(TypeError, match="plant"):
        dataclasses.replace(loop, plant="asperity")
    with pytest.raises(TypeError, match="friction_estimate"):
        dataclasses.replace(loop, friction_estimate=None)
    with pytest.raises(ValueError, match="substeps"):
        loop.with_substeps(0)
    with pytest.raises(ValueError, match="divergence_limit"):
        dataclasses.replace(loop, divergence_limit=-1.0)


# ----------------------------------------------------------------------------- the tuned optimum

@pytest.fixture(scope="module")
def neighbours(loop, tuned):
    """Mean RMS over the tuning seeds at the tuned P and PD and at neighbours x/÷ 1.15, in one batch."""
    runs = tuning.CandidateRuns(loop, loop.design_seeds[:PROTOCOL.n_tuning_seeds])
    step = 1.15
    p = tuned["P"].proportional_gain
    kp0, kd0 = tuned["PD"].proportional_gain, tuned["PD"].derivative_gain
    p_gains = np.array([p, p / step, p * step])
    pd_kp = np.array([kp0, kp0 / step, kp0 * step, kp0, kp0])
    pd_kd = np.array([kd0, kd0, kd0, kd0 / step, kd0 * step])
    ev = runs.evaluate({"p": runs.feedback("feedback", np.concatenate([p_gains, PROTOCOL.gain_margin * p_gains]), 0),
                        "pd": runs.feedback("feedback", pd_kp, pd_kd)})
    p_mean = np.where(ev["p"].diverged.any(axis=1), np.inf, ev["p"].rms.mean(axis=1))
    p_ok = ~ev["p"].diverged[:3].any(axis=1) & ~ev["p"].diverged[3:].any(axis=1)
    pd_mean = ev["pd"].rms.mean(axis=1)
    pd_ok = (loop_margin_ok(loop, pd_kp, pd_kd)) & np.isfinite(pd_mean)
    return {"p": p_mean[:3], "p_ok": p_ok, "pd": pd_mean, "pd_ok": pd_ok}


def loop_margin_ok(loop, kp, kd):
    from frictionlib import stability
    return stability.linear_margin_ok(kp, kd, PROTOCOL.max_sensitivity, PROTOCOL.frequency_points,
                                      **loop.linear_loop)


def test_tuned_p_is_a_minimum_of_its_neighbourhood(neighbours):
    mean, ok = neighbours["p"], neighbours["p_ok"]
    assert ok[0], "the tuned P gain must itself be admissible"
    for i in (1, 2):
        assert (not ok[i]) or mean[i] > mean[0], f"neighbour {i} is admissible and better: {mean}"
    assert ok[1]   # the lower neighbour is admissible (the optimum is not at the bottom of the search)


def test_tuned_pd_is_a_minimum_of_its_neighbourhood(neighbours):
    mean, ok = neighbours["pd"], neighbours["pd_ok"]
    assert ok[0]
    for i in range(1, 5):
        assert (not ok[i]) or mean[i] > mean[0], f"neighbour {i} is admissible and better: {mean}"
    assert ok[1]   # a lower Kp is admissible: the optimum is where the margin starts to bind


def test_the_stored_trace_ends_at_the_stored_gains_and_obeys_the_margins(tuned):
    trace = CONFIG.results.read_csv("tuning_trace.csv")
    for key in ("P", "P_feedforward", "PD", "PD_feedforward"):
        t = trace[trace["scheme"] == key]
        best = t.loc[t["mean_rms"].idxmin()]
        assert best["status"] == tuning.ADMISSIBLE
        assert best["proportional_gain"] == pytest.approx(tuned[key].proportional_gain, rel=1e-8)
        assert np.all(np.isinf(t.loc[t["status"] != tuning.ADMISSIBLE, "mean_rms"]))
    pd_trace = trace[trace["scheme"] == "PD"]
    rejected = pd_trace[pd_trace["status"] == tuning.OUTSIDE_MARGIN]
    assert not np.any(loop_margin_ok(tr.tracking_loop(CONFIG), rejected["proportional_gain"].to_numpy(),
                                     rejected["derivative_gain"].to_numpy()))


def test_tuned_file_is_the_registrys_json_with_every_scheme():
    path = CONFIG.results.require("controllers_tuned.json")
    sets = load_parameter_sets(path)
    assert set(sets) == {*table2_keys(), "SMC_boundary_layer"}
    assert sets["P"].derivative_gain == 0.0 and sets["P_feedforward"].derivative_gain == 0.0
    assert sets["PD"].derivative_gain > 0
    layer = sets["SMC_boundary_layer"]
    assert layer.boundary_layer == pytest.approx(layer.bandwidth * PROTOCOL.layer_error_bound)
    assert "tuning" in json.loads(path.read_text())["description"]


def test_pd_search_ends_where_the_sensitivity_limit_binds():
    """On a Coulomb + viscous plant the error falls with the gains, so the search must end on the M_s limit,
    with a smaller error than where it started; it runs through the same code as the book's tuning."""
    from frictionlib import stability
    from frictionlib.friction import CoulombViscous, CoulombViscousParams

    friction = CoulombViscous(CoulombViscousParams(Fc=1.0, sigma2=0.4))
    reference = dataclasses.replace(CONFIG.reference, duration=1.0, transient=0.2, seeds=(1,))
    small = tr.TrackingLoop(plant=Plant(1.0, friction), friction_estimate=friction, reference_params=reference,
                            period=1e-3, substeps=10, divergence_limit=1e-2)
    runs = tuning.CandidateRuns(small, (1,))
    protocol = dataclasses.replace(PROTOCOL, max_evaluations=60)
    ask = lambda controller: runs.evaluate({"x": controller})["x"]  # noqa: E731
    result = tuning.tune_pd("PD", runs, protocol, ask)
    kp, kd = result.params.proportional_gain, result.params.derivative_gain
    peak = float(stability.sensitivity_peak(kp, kd, protocol.frequency_points, **small.linear_loop))
    assert protocol.max_sensitivity * 0.9 < peak <= protocol.max_sensitivity
    start = ask(runs.feedback("feedback", *tuning.pd_start(1.0, protocol.bandwidth0))).rms.mean()
    assert result.objective < 0.5 * start
    assert len(result.trace) == result.evaluations
    assert set(result.trace["status"]) <= {tuning.ADMISSIBLE, tuning.OUTSIDE_MARGIN, tuning.DIVERGED}
    assert tuning.phase_margin_bound(2.0) == pytest.approx(28.955, abs=1e-3)
    with pytest.raises(ValueError, match="max_sensitivity"):
        tuning.phase_margin_bound(1.0)


@pytest.mark.parametrize("field, value", [("gain_margin", 0.5), ("max_sensitivity", 1.0), ("n_tuning_seeds", 0),
                                          ("p_gain_bounds", (1e4, 1e3)), ("bandwidth_period_range", (0.3, 0.1)),
                                          ("reaching_rate", 0.0), ("reaching_rates", ()), ("p_line_steps", (1, 3)),
                                          ("layer_error_bound", -1.0)])
def test_protocol_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(PROTOCOL, **{field: value})


# ----------------------------------------------------------------------------- SMC variables

@pytest.fixture(scope="module")
def variables(loop):
    seeds = loop.design_seeds
    return tr.plant_smc_variables(CONFIG.friction_model(), CONFIG.results.v1_law(), loop.reference(seeds), seeds,
                                  loop.transient, PROTOCOL.speed_points, PROTOCOL.fluctuation_sigmas)


def test_smc_variables_are_the_stored_ones(variables, tuned, loop):
    stored = tr.read_smc_variables(CONFIG.results)
    smc = tuned["SMC"]
    assert isinstance(smc, SlidingModeParams) and smc.boundary_layer is None
    for name in ("static_friction", "sliding_uncertainty", "presliding_uncertainty", "presliding_velocity"):
        assert getattr(smc, name) == pytest.approx(getattr(variables, name), rel=1e-12), name
        assert getattr(stored, name) == getattr(smc, name), name
    np.testing.assert_array_equal(stored.designed_v1, variables.designed_v1)
    lo, hi = PROTOCOL.bandwidth_period_range
    assert lo - 1e-12 <= smc.bandwidth * loop.period <= hi + 1e-12


def test_v1_is_the_law_at_the_equivalent_sinusoid(variables, loop):
    """Independent arithmetic: A = sqrt(2) std(x), f = std(v)/(2 pi std(x)), v1 = kappa f sqrt(A), largest seed."""
    ref = loop.reference(loop.design_seeds)
    law = CONFIG.results.v1_law()
    A = np.sqrt(2) * ref.position.std(axis=1)
    f = ref.velocity.std(axis=1) / (2 * np.pi * ref.position.std(axis=1))
    assert law.frequency_exponent == 1.0 and law.amplitude_exponent == 0.5
    assert variables.presliding_velocity == pytest.approx((law.kappa * f * np.sqrt(A)).max(), rel=1e-9)


def test_fs_fp_cover_the_plants_sliding_friction(variables):
    """Steady sliding at speeds between the grid points of the derivation stays inside F_s +- f_p."""
    from frictionlib.book.ch02_friction_models import phenomena as fp

    lo, hi = variables.speed_range
    grid = np.geomspace(lo, hi, PROTOCOL.speed_points)
    between = np.sqrt(grid[1:] * grid[:-1])[::2]                  # not used by the derivation
    steady = fp.steady_sliding(CONFIG.plant, speeds=np.concatenate([-between, between]))
    F = np.abs(steady.force)
    assert np.all(np.abs(F - variables.static_friction) <= variables.sliding_uncertainty)
    # the band is tight: the derivation's own envelope touches both edges
    assert variables.envelope_high.max() == pytest.approx(variables.static_friction + variables.sliding_uncertainty)
    assert variables.envelope_low.min() == pytest.approx(variables.static_friction - variables.sliding_uncertainty)
    # and the estimate does not cover the presliding peak: f_s > F_s + f_p
    assert variables.presliding_uncertainty > variables.static_friction + variables.sliding_uncertainty


def test_fs_bounds_the_presliding_friction(variables):
    """A slow force ramp up to just below break-away, then down: the friction never exceeds f_s."""
    h = 1e-4
    t = np.arange(int(4.0 / h)) * h
    u = 1.45 * np.sin(np.pi * t / 4.0) ** 2                        # peaks at 1.45 N < break-away
    r = simulate_open_loop(AsperityModel(CONFIG.plant), u[None], 1.0, h)
    assert np.abs(r["x"]).max() < 50e-6                            # premise: presliding throughout
    assert np.abs(r["f"]).max() <= variables.presliding_uncertainty
    assert np.abs(r["f"]).max() > 0.9 * 1.45                       # and the ramp really loaded it


def test_smc_variables_round_trip_and_choose_bandwidth(variables):
    back = tr.SMCVariables.from_dict(json.loads(json.dumps(variables.to_dict())))
    for name in variables.__dataclass_fields__:
        np.testing.assert_array_equal(np.asarray(getattr(back, name)), np.asarray(getattr(variables, name)))
    with pytest.raises(ValueError, match="missing"):
        tr.SMCVariables.from_dict({"static_friction": 1.0})
    choose = tr.smc_design.choose_bandwidth
    assert choose([50, 100, 300, 1000], [4.0, 3.0, 2.0, 1.0], 1e-3, (0.1, 0.3)) == 300.0   # best inside the range
    assert choose([50, 100, 300, 1000], [4.0, 1.0, 2.0, 0.5], 1e-3, (0.1, 0.3)) == 100.0
    with pytest.raises(ValueError, match="no swept bandwidth"):
        choose([50.0], [1.0], 1e-3, (0.1, 0.3))


# ----------------------------------------------------------------------------- Table 2 and the step-size check

def _fake_runs(scales=None):
    """Five schemes on four seeds at 10 substeps, and the given schemes again at finer steps, scaled."""
    seeds = np.arange(1, 5)
    level = {"P": 60.0, "PD": 1.0, "P_feedforward": 15.0, "PD_feedforward": 0.2, "SMC": 14.0}
    frames = []
    for substeps, factor, keys in [(10, 1.0, table2_keys())] + (scales or []):
        for key in keys:
            rms = level[key] * 1e-6 * (1 + 0.01 * seeds) * factor
            frames.append(pd.DataFrame({"scheme": key, "seed": seeds, "substeps": substeps, "rms": rms,
                                        "max": 3 * rms, "control_rms": 1.0, "control_tv": 50.0, "diverged": False}))
    return pd.concat(frames, ignore_index=True)


def test_table2_summary_intervals_ratios_and_the_papers_columns():
    runs = _fake_runs([(20, 1.1, ("P",))])
    paper = CONFIG.paper["table2"]
    table = table2.summary(runs, paper).set_index("scheme")
    assert list(table.index) == list(table2_keys())
    p = runs[(runs["scheme"] == "P") & (runs["substeps"] == 10)]
    mean, low, high = stats.interval(p["rms"].to_numpy())
    bias = 0.1 * mean                                   # P rerun 10 % higher at the halved step
    assert (table.loc["P", "rms"], table.loc["P", "rms_low"], table.loc["P", "rms_high"]) == pytest.approx(
        (mean, low - bias, high + bias))
    smc = runs[(runs["scheme"] == "SMC") & (runs["substeps"] == 10)]
    assert table.loc["P", "ratio_rms"] == pytest.approx(np.mean(p["rms"].to_numpy() / smc["rms"].to_numpy()))
    assert table.loc["SMC", "ratio_rms"] == 1.0 and table.loc["SMC", "ratio_rms_high"] == 1.0
    assert table.loc["P", "paper_rms"] == pytest.approx(paper["P"]["rms_error_mm"] * 1e-3)
    assert table.loc["P_feedforward", "paper_ratio_rms"] == pytest.approx(
        paper["P+FF"]["rms_error_mm"] / paper["SMC"]["rms_error_mm"])
    assert np.isnan(table.loc["PD", "paper_rms"]) and table.loc["P", "seeds"] == 4
    rows = dict((q, v) for q, v, *_ in table2.scorecard_rows(table.reset_index()))
    assert rows["table2.P+FF.max"] == table.loc["P_feedforward", "max"]
    assert rows["table2.ratio.P/SMC.rms"] == table.loc["P", "ratio_rms"]


def test_step_size_check_and_the_precision_it_supports():
    runs = _fake_runs([(20, 1.2, ("P_feedforward", "SMC")), (40, 1.26, ("P_feedforward",))])
    check = table2.step_size_check(runs).set_index(["scheme", "measure", "fine"])
    assert check.loc[("P_feedforward", "rms", 20), "mean_change"] == pytest.approx(0.2)
    assert check.loc[("P_feedforward", "rms", 40), "mean_change"] == pytest.approx(0.05)     # 1.26 / 1.2
    assert check.loc[("P_feedforward", "max", 20), "largest_seed_change"] == pytest.approx(0.2)
    assert ("P", "rms", 20) not in check.index
    precision = table2.step_precision(runs, "P_feedforward", "max")
    value = runs[(runs["scheme"] == "P_feedforward") & (runs["substeps"] == 10)]["max"].mean()
    assert precision.value == pytest.approx(value)
    assert precision.step_uncertainty == pytest.approx(0.26 * value)   # the largest change over the halvings
    assert precision.place == 10.0 ** np.floor(np.log10(0.26 * value))
    assert precision.rounded == pytest.approx(np.round(value / precision.place) * precision.place)
    assert precision.significant_figures == 1
    with pytest.raises(ValueError, match="one plant step"):
        table2.step_precision(runs, "PD", "rms")
    with pytest.raises(ValueError, match="measure"):
        table2.step_precision(runs, "SMC", "median")


def test_table2_intervals_carry_the_plant_step_bias():
    # P+FF 20 % higher at the finest step on the first three seeds; the SMC converged; P never rerun
    runs = _fake_runs([(20, 1.1, ("P_feedforward", "SMC")), (40, 1.2, ("P_feedforward",))])
    runs = runs[~((runs["substeps"] == 40) & (runs["seed"] == 4))]
    table = table2.summary(runs, CONFIG.paper["table2"]).set_index("scheme")
    base = runs[(runs["scheme"] == "P_feedforward") & (runs["substeps"] == 10)].set_index("seed")["rms"]
    bias = 0.2 * base.loc[[1, 2, 3]].mean()              # over the seeds the finest step ran on
    assert table.loc["P_feedforward", "rms_step_bias"] == pytest.approx(bias)
    mean, low, high = stats.interval(base.to_numpy())
    assert (table.loc["P_feedforward", "rms_low"], table.loc["P_feedforward", "rms_high"]) == pytest.approx(
        (low - bias, high + bias))
    # the statistical half-width (what a step change is held against) leaves the bias out
    assert table2.half_widths(table.reset_index())[("P_feedforward", "rms")] == pytest.approx(
        0.5 * (high - low) / mean)
    smc_bias = table.loc["SMC", "rms_step_bias"]
    assert smc_bias == pytest.approx(0.1 * runs[(runs["scheme"] == "SMC") & (runs["substeps"] == 10)]["rms"].mean())
    ratio = table.loc["P_feedforward", "ratio_rms"]
    smc = runs[(runs["scheme"] == "SMC") & (runs["substeps"] == 10)]["rms"].to_numpy()
    _, r_low, r_high = stats.paired_ratio(base.to_numpy(), smc)
    widen = ratio * (bias / mean + smc_bias / smc.mean())
    assert (table.loc["P_feedforward", "ratio_rms_low"], table.loc["P_feedforward", "ratio_rms_high"]) == \
        pytest.approx((r_low - widen, r_high + widen))
    # a scheme the check did not rerun keeps its interval over the references, and says its bias is 0
    p = runs[(runs["scheme"] == "P") & (runs["substeps"] == 10)]["rms"].to_numpy()
    assert table.loc["P", "rms_step_bias"] == 0.0
    assert (table.loc["P", "rms_low"], table.loc["P", "rms_high"]) == pytest.approx(stats.interval(p)[1:])
    assert table.loc["SMC", "ratio_rms_low"] == table.loc["SMC", "ratio_rms_high"] == 1.0
    with pytest.raises(ValueError, match="measure"):
        table2.step_bias(runs, "P", "median")


def test_stored_table2_carries_the_measured_step_bias_of_p_ff():
    runs = CONFIG.results.read_csv("table2_runs.csv")
    row = table2.summary(runs, CONFIG.paper["table2"]).set_index("scheme").loc["P_feedforward"]
    finest = runs[(runs["scheme"] == "P_feedforward")]["substeps"].max()
    assert finest > table2.base_substeps(runs)
    # the bias is the change the step-size check measured, and it is the widest of the schemes'
    assert row["max_step_bias"] == pytest.approx(table2.step_precision(runs, "P_feedforward", "max").step_uncertainty)
    assert row["rms_high"] - row["rms_low"] > 2 * row["rms_step_bias"] > 0


def test_band_statistics_counts_by_regime():
    params = SlidingModeParams(mass=1.0, bandwidth=300.0, reaching_rate=0.1, static_friction=1.0,
                               presliding_uncertainty=1.5, sliding_uncertainty=0.2, presliding_velocity=1e-3)
    v = np.array([[0.0, 5e-4, 2e-3, -2e-3]])
    f = np.array([[1.6, -1.0, 1.1, -0.7]])      # outside, inside, inside, outside (|-0.7 + 1| = 0.3 > 0.2)
    df = table2.band_statistics(params, f, v).set_index("regime")
    assert df.loc["presliding", "share of time"] == 0.5 and df.loc["presliding", "outside the band"] == 0.5
    assert df.loc["sliding", "outside the band"] == 0.5
    assert df.loc["presliding", "largest excess"] == pytest.approx(0.1)
    assert df.loc["sliding", "largest excess"] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="friction"):
        table2.band_statistics(params, f, v[:, :2])


def test_stored_table2_is_the_summary_of_the_stored_runs():
    runs = CONFIG.results.read_csv("table2_runs.csv")
    stored = CONFIG.results.read_csv("table2.csv")
    again = table2.summary(runs, CONFIG.paper["table2"])
    pd.testing.assert_frame_equal(stored, again, check_dtype=False, rtol=1e-9)
    settings = tr.Table2Settings.from_config(CONFIG)
    assert stored["seeds"].min() == len(settings.seeds) >= 100
    assert not runs["diverged"].any()


def test_table2_settings_are_checked():
    settings = tr.Table2Settings.from_config(CONFIG)
    with pytest.raises(ValueError, match="figure_seed"):
        dataclasses.replace(settings, figure_seed=10 ** 6)
    with pytest.raises(ValueError, match=r"step_checks\[0\]: schemes"):
        dataclasses.replace(settings, step_checks=({"substeps": 20, "schemes": ["PI"], "seeds": 10},))
    with pytest.raises(ValueError, match=r"step_checks\[0\]: seeds"):
        dataclasses.replace(settings, step_checks=({"substeps": 20, "schemes": ["P"], "seeds": 10 ** 4},))
    with pytest.raises(ValueError, match="substeps"):
        dataclasses.replace(settings, step_checks=({"substeps": 0, "schemes": ["P"], "seeds": 10},))
    with pytest.raises(ValueError, match="seeds"):
        dataclasses.replace(settings, seeds=(1, 1, 2))


# ----------------------------------------------------------------------------- the smaller checks

def test_the_p_loop_is_only_locally_bounded(loop, tuned):
    """Started 0.1 mm off the reference the tuned P loop settles; started 1 mm off it diverges. PD settles."""
    sweep = checks.offset_sweep(loop, tuned, [1e-4, 1e-3], [1], window=5.0, schemes=("P", "PD"))
    by = sweep.set_index(["scheme", "offset"])
    assert not by.loc[("P", 1e-4), "diverged"] and by.loc[("P", 1e-3), "diverged"]
    assert not by.loc[("PD", 1e-3), "diverged"] and by.loc[("PD", 1e-3), "envelope"] < 1e-5
    largest = checks.largest_settling_offset(sweep).set_index("scheme")
    assert largest.loc["P", "largest_settled"] == 1e-4 and largest.loc["P", "smallest_diverged"] == 1e-3
    assert largest.loc["PD", "largest_settled"] == 1e-3 and np.isnan(largest.loc["PD", "smallest_diverged"])


def test_feedforward_with_the_plants_own_model_tracks_far_better_than_with_the_identified_gms(loop, tuned):
    check = checks.feedforward_check(loop, tuned["PD_feedforward"], AsperityModel(CONFIG.plant), seeds=[1])
    rms = dict(zip(check.estimates, check.rms[:, 0]))
    assert rms["plant's own model"] < 0.2 * rms["identified GMS"]
    assert rms["identified GMS"] < 0.5 * rms["none (inertia only)"]
    with pytest.raises(TypeError, match="params"):
        checks.feedforward_check(loop, tuned["PD"], AsperityModel(CONFIG.plant), seeds=[1])


def test_the_figure_run_is_one_seed_of_table2(loop, tuned):
    run = checks.figure_run(loop, tuned, 1, schemes=("P", "P_feedforward", "SMC"))
    runs = CONFIG.results.read_csv("table2_runs.csv")
    base = runs[(runs["seed"] == 1) & (runs["substeps"] == loop.substeps)].set_index("scheme")
    for key in ("P", "P_feedforward", "SMC"):
        assert run.rms[key] == pytest.approx(base.loc[key, "rms"], rel=1e-9)
        assert run.max[key] == pytest.approx(base.loc[key, "max"], rel=1e-9)
    assert run.p_largest == (base.loc["P", "rms"] > base.loc[["P_feedforward", "SMC"], "rms"].max())

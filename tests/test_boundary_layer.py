"""Boundary layer (chapter 6): the Phi -> 0 limit in the loop, the error bound |e| <= Phi/lambda, chattering,
the pipeline step and the chapter's reading side, settings validation."""
import dataclasses
import types

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from frictionlib import metrics  # noqa: E402
from frictionlib.book.config import BookConfig  # noqa: E402
from frictionlib.controllers import SlidingMode, SlidingModeParams  # noqa: E402
from frictionlib.book.ch06_boundary_layer import experiments as bl  # noqa: E402
from frictionlib.book.ch06_boundary_layer import numbers  # noqa: E402
from frictionlib.book.ch06_boundary_layer import report as br  # noqa: E402
from frictionlib.friction import CoulombViscous, CoulombViscousParams  # noqa: E402
from frictionlib.friction.asperity import AsperityModel  # noqa: E402
from frictionlib.references import Reference, filtered_random  # noqa: E402
from frictionlib.book.results import MissingResultError  # noqa: E402
from frictionlib.simulate import Plant, simulate  # noqa: E402

T = 1e-3
MASS = 2.5  # not 1, so that a K*T/m written without the mass shows
LAMBDA = 200.0


def smc(**over):
    base = dict(mass=MASS, bandwidth=LAMBDA, reaching_rate=0.5, static_friction=1.2, presliding_uncertainty=1.5,
                sliding_uncertainty=0.35, presliding_velocity=1e-3)
    base.update(over)
    return SlidingModeParams(**base)


@pytest.fixture(scope="module")
def config():
    return BookConfig.load()


@pytest.fixture(scope="module")
def reference(config):
    return filtered_random(config.reference, seeds=[3], duration=2.0, period=1e-3)


def paper_width(params, config):
    return bl.paper_boundary_layer(params, bl.paper_thickness(config))


# ----------------------------------------------------------------------------- Phi -> 0 in the closed loop

def test_closed_loop_tends_to_the_switching_loop_as_the_layer_shrinks(reference):
    """On the asperity plant: below the smallest nonzero |s| of the switching run the layer loop IS the switching
    loop (same trajectory to the bit); a layer well inside the sampling band K*T/m changes the error and the
    chattering by a few per cent only, while a layer a few bands wide changes the chattering by a large factor."""
    params = smc(mass=1.0)
    plant = Plant(1.0, AsperityModel(BookConfig.load().plant))
    sw = simulate(plant, SlidingMode(params), reference)
    s = np.abs(sw.sliding_variable)
    tiny = 0.5 * s[s > 0].min()
    band = bl.sampling_step(params, T)["sliding"]                  # (1 + lambda*T/2)*K_p*T/m
    widths = np.array([tiny, 0.1 * band, 4.0 * band])
    lay = simulate(plant, SlidingMode(dataclasses.replace(params, boundary_layer=widths)), reference)
    np.testing.assert_array_equal(lay.position[0], sw.position[0])
    np.testing.assert_array_equal(lay.control[0], sw.control[0])
    rms = metrics.rms_error(lay.error, T, 0.5) / metrics.rms_error(sw.error, T, 0.5)[0]
    tv = metrics.total_variation_rate(lay.control, T, 0.5) / metrics.total_variation_rate(sw.control, T, 0.5)[0]
    assert abs(rms[1] - 1) < 0.15 and abs(tv[1] - 1) < 0.15
    assert tv[2] < 0.2


# ----------------------------------------------------------------------------- error bound, frictionless plant

def _frictionless_run(reference, widths, disturbance_fraction):
    """Fc = 0 plant, controller without friction estimate (one gain K = f_p + m*eta), |d| <= fraction*K."""
    params = smc(static_friction=0.0, presliding_velocity=0.0)
    K = bl.switching_gains(params)["sliding"]
    law = dataclasses.replace(params, boundary_layer=np.asarray(widths, dtype=float))
    d = bl.bounded_disturbance(np.full(len(widths), disturbance_fraction * K), reference.n_samples, T,
                               bandwidth=20.0, seed=11)
    assert np.allclose(np.abs(d).max(axis=1), disturbance_fraction * K)          # premise: the stated bound
    plant = Plant(MASS, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.0)))
    r = simulate(plant, SlidingMode(law), reference.broadcast(len(widths)), input_disturbance=d)
    e = np.abs(r.error[:, int(0.5 / T):])
    return e.max(axis=1) * LAMBDA / np.asarray(widths), K


def test_error_bound_holds_on_a_frictionless_plant_with_a_disturbance_below_K(reference, config):
    """|d| <= D = 0.8 K. Continuous time: |s| <= Phi*D/K inside the layer, so |e| <= (D/K)*Phi/lambda.
    Sampled with a zero-order hold the same steady bound holds while the loop inside the layer does not
    oscillate, Phi >= delta = (1 + lambda*T/2)*K*T/m, up to the coupling through edot, of order (lambda*T)^2/2.
    Stated tolerance: |e| <= (D/K)*(1 + lambda*T)*Phi/lambda (= 0.96 Phi/lambda here, so the bound
    |e| <= Phi/lambda itself holds). The paper's width is one of the layers, so its 0.02 mm in the error is
    checked through the conversion Phi = lambda*0.02 mm."""
    band = bl.sampling_step(smc(), T)["sliding"]
    phi_paper = paper_width(smc(), config)
    widths = [band, 2 * band, 5 * band, 20 * band, phi_paper]
    ratio, _ = _frictionless_run(reference, widths, 0.8)
    assert np.all(ratio <= 0.8 * (1 + LAMBDA * T)), ratio
    assert np.all(ratio[:3] >= 0.5 * 0.8), ratio          # the bound is nearly reached: the check is not vacuous
    e_paper_max = ratio[-1] * phi_paper / LAMBDA
    assert e_paper_max <= bl.paper_thickness(config)


def test_error_bound_breaks_when_the_disturbance_exceeds_K_or_the_layer_is_below_the_sampling_limit(reference):
    """The same check fails (i) with |d| up to 1.5 K, (ii) with Phi = delta/4 < delta/2, where the sampled loop
    inside the layer is unstable and chatters like the switching law."""
    band = bl.sampling_step(smc(), T)["sliding"]
    ratio_big_d, _ = _frictionless_run(reference, [2 * band, 5 * band], 1.5)
    assert np.all(ratio_big_d > 1.0), ratio_big_d
    ratio_thin, _ = _frictionless_run(reference, [0.25 * band], 0.8)
    assert ratio_thin[0] > 1.5, ratio_thin


def test_sampled_layer_loop_is_monotone_above_delta_overshoots_below_and_chatters_below_half_delta():
    """The discrete-time analysis behind the recommended width: per-period factor 1 - delta/Phi of the loop on s.
    Frictionless plant at rest on x_d = 0, constant disturbance D = 0.5 K, s starts at 0 and should settle at
    s* = Phi*D/K: monotonically for Phi = 1.1 delta, with an overshoot for Phi = 0.75 delta, never for
    Phi = 0.45 delta (a limit cycle of the order of delta, the switching law's chattering)."""
    params = smc(static_friction=0.0, presliding_velocity=0.0)
    K = bl.switching_gains(params)["sliding"]
    delta = bl.sampling_step(params, T)["sliding"]
    widths = np.array([1.1, 0.75, 0.45]) * delta
    n = 400
    zeros = np.zeros((3, n))
    ref = Reference(np.arange(n) * T, zeros, zeros, zeros)
    plant = Plant(MASS, CoulombViscous(CoulombViscousParams(Fc=0.0, sigma2=0.0)))
    r = simulate(plant, SlidingMode(dataclasses.replace(params, boundary_layer=widths)), ref,
                 input_disturbance=np.full((3, n), 0.5 * K))
    s = r.sliding_variable
    target = 0.5 * widths
    assert np.all(np.abs(s[:2, -1] - target[:2]) < 1e-3 * target[:2])          # the two stable layers settle
    assert s[0].max() <= target[0] * (1 + 1e-6)                                 # ... the wide one from below
    assert s[1].max() > 1.05 * target[1]                                        # ... the narrower with overshoot
    assert np.ptp(s[2, -100:]) > 0.5 * widths[2]                                # the thin one never settles


# ----------------------------------------------------------------------------- chattering

def test_switching_law_chatters_more_than_a_wide_layer_on_the_same_run(reference, config):
    """Book plant, the chapter's SMC (the tuned switching law): total variation and power above the chattering
    frequency of the control are several times larger for sign(s) than for a layer of 10 delta_s."""
    params = bl.switching_smc(config)
    wide = 10 * bl.recommended_boundary_layer(params, T)
    plant = config.book_plant()
    sw = simulate(plant, SlidingMode(params), reference)
    lay = simulate(plant, SlidingMode(dataclasses.replace(params, boundary_layer=wide)), reference)
    tv_sw, tv_lay = (metrics.total_variation_rate(r.control, T, 0.5)[0] for r in (sw, lay))
    hf_sw, hf_lay = (metrics.high_frequency_power(r.control, T, 50.0, 0.5)[0] for r in (sw, lay))
    assert tv_sw > 5 * tv_lay and hf_sw > 5 * hf_lay, (tv_sw, tv_lay, hf_sw, hf_lay)


def test_gains_come_from_the_smc_own_band():
    params = smc()
    K = bl.switching_gains(params)
    assert K == {"sliding": pytest.approx(0.35 + MASS * 0.5), "presliding": pytest.approx(1.5 + MASS * 0.5)}
    # without a presliding regime there is one gain
    one = bl.switching_gains(smc(presliding_velocity=0.0))
    assert one["presliding"] == one["sliding"]
    step = bl.sampling_step(params, T)
    assert step["sliding"] == pytest.approx((1 + LAMBDA * T / 2) * K["sliding"] * T / MASS)
    assert bl.recommended_boundary_layer(params, T) == step["presliding"]


# ----------------------------------------------------------------------------- parameters and settings

def test_the_smc_is_the_tuned_switching_law_and_a_missing_one_is_named(config, tmp_path):
    params = bl.switching_smc(config)
    assert isinstance(params, SlidingModeParams) and params.boundary_layer is None
    assert params.bandwidth == config.results.tuned("SMC").bandwidth
    with pytest.raises(MissingResultError, match=r"controllers_tuned\.json.*make results"):
        bl.switching_smc(config.with_results(tmp_path))


def test_sweep_grid_spans_three_decades_and_holds_the_paper_and_recommended_widths(config):
    settings = bl.settings(config)
    params = smc(bandwidth=150.0)
    widths = bl.sweep_widths(settings, params, T, paper_width(params, config))
    assert np.all(np.diff(widths) > 0)
    assert widths.max() / widths.min() >= 1000.0 * (1 - 1e-9)
    assert np.isclose(widths, 150.0 * bl.paper_thickness(config), rtol=1e-12, atol=0).sum() == 1
    assert np.isclose(widths, bl.recommended_boundary_layer(params, T), rtol=1e-12, atol=0).sum() == 1


def test_pareto_mask_against_brute_force():
    rng = np.random.default_rng(5)
    x, y = rng.random(40), rng.random(40)
    keep = br.pareto_mask(x, y)
    for i in range(40):
        dominated = any(x[j] <= x[i] and y[j] <= y[i] and (x[j] < x[i] or y[j] < y[i]) for j in range(40))
        assert keep[i] == (not dominated)


@pytest.mark.parametrize("field, value", [("figure_seed", 99), ("width_max", 1e-5), ("transient", 20.0),
                                          ("chatter_tolerance_factor", 0.5), ("reference_seeds", [1, 1]),
                                          ("comparison_seeds", [4]), ("bound_check_disturbance_seed", -1),
                                          ("kalman_unmodelled_force_state", "yes")])
def test_settings_validation_names_the_parameter(config, field, value):
    d = {**config.sections[bl.SECTION], field: value}
    with pytest.raises((ValueError, TypeError), match=field.split("_")[0]):
        bl.BoundaryLayerSettings.from_dict(d)


# ----------------------------------------------------------------------------- the step and the chapter's side

SMALL = dict(reference_seeds=[1, 2], comparison_seeds=[1, 2, 3], duration=1.5, transient=0.5,
             width_min=1e-3, width_max=1e-2, points_per_decade=1, figure_seed=1, bound_check_duration=1.5)


@pytest.fixture(scope="module")
def produced(tmp_path_factory):
    """The step run on small settings into a temporary store (the tuned SMC copied in), read back."""
    import shutil

    base = BookConfig.load()
    folder = tmp_path_factory.mktemp("bl") / "results"
    folder.mkdir()
    shutil.copy(base.results.path("controllers_tuned.json"), folder / "controllers_tuned.json")
    sections = {**base.sections, bl.SECTION: {**base.sections[bl.SECTION], **SMALL}}
    config = dataclasses.replace(base.with_results(folder), sections=types.MappingProxyType(sections))
    bl.produce_boundary_layer(config)
    return config, br.load_results(config)


def test_the_step_writes_every_run_and_the_scorecard_from_the_comparison(produced):
    config, results = produced
    widths = results.widths
    n_w = widths.size
    assert n_w == 4                                     # 1e-3, 1e-2, the paper's, the recommended
    # per condition: one switching run and one run per width for every grid seed
    for condition in bl.CONDITIONS:
        runs = results.sweep[results.sweep["condition"] == condition]
        assert len(runs) == 2 * (1 + n_w) and set(runs["seed"]) == {1, 2}
    assert list(results.comparison["law"]) == [law for law in bl.LAWS for _ in range(3)]
    # the same seed, law and width in the sweep and in the comparison give the same run
    sweep = results.sweep[(results.sweep["condition"] == "true_state") & (results.sweep["controller"] == "layer")]
    at = sweep[np.isclose(sweep["boundary_layer_m_per_s"], results.paper_width) & (sweep["seed"] == 2)]
    same = results.comparison[(results.comparison["law"] == "paper") & (results.comparison["seed"] == 2)]
    assert at["rms_error_m"].iloc[0] == pytest.approx(same["rms_error_m"].iloc[0], rel=1e-9)
    card = results.scorecard
    paper = results.law_runs("paper")
    switching = results.law_runs("switching")
    assert card.loc["bl.rms", "value"] == pytest.approx(paper["rms_error_m"].mean(), rel=1e-9)
    ratio = paper["control_tv_N_per_s"].to_numpy() / switching["control_tv_N_per_s"].to_numpy()
    assert card.loc["bl.chattering_ratio", "value"] == pytest.approx(ratio.mean(), rel=1e-9)
    assert card.loc["bl.chattering_ratio", "high"] < 1.0          # the layer removes the chattering
    for q in ("bl.rms", "bl.max", "bl.ratio_rms", "bl.ratio_max"):
        assert card.loc[q, "low"] < card.loc[q, "value"] < card.loc[q, "high"]
    # the frictionless bound check: one row per (fraction, width)
    assert len(results.bound) == n_w * len(results.settings.bound_check_disturbance_fractions)


def test_scorecard_refuses_unpaired_seeds(produced):
    _, results = produced
    comparison = results.comparison.copy()
    comparison.loc[comparison["law"] == "paper", "seed"] += 10
    with pytest.raises(ValueError, match="same seeds"):
        bl.scorecard_rows(comparison)


def test_tables_and_numbers_of_the_chapter(produced):
    _, results = produced
    assert len(results.sweep_table()) == 1 + results.widths.size
    assert len(results.figure9_table()) == 5 and len(results.recommended_table()) == 6
    assert len(results.bound_table()) == results.widths.size
    design, comparison = numbers.design_numbers(results), numbers.comparison_numbers(results)
    sweep, bound = numbers.sweep_numbers(results), numbers.bound_numbers(results)
    assert design.recommended_width == results.recommended
    assert design.recommended_error_bound == pytest.approx(results.recommended / results.lam)
    assert comparison.paper.tv_factor == pytest.approx(1.0 / comparison.paper.tv[0])
    assert sweep.width_min <= sweep.better_low <= sweep.better_high <= sweep.width_max
    # the widest breached layer is NaN exactly when no layer of the sweep breaches the bound on the plant
    breached = results.grouped("true_state")[0]["max_error_over_bound"] > 1.0
    assert np.isnan(bound.breach_until) == (not breached.any())
    values = [v for q in (design, sweep) for v in dataclasses.astuple(q)]
    values += [bound.bound_fraction, bound.stable_low, bound.stable_high, bound.outside_max]
    values += [*comparison.paper.rms, *comparison.recommended.max, comparison.layer_rms]
    assert np.all(np.isfinite(values)), values


def test_live_figure9_breach_and_switching_band(produced):
    config, results = produced
    fig9 = bl.figure9(config)
    assert fig9.boundary_layer == pytest.approx(results.paper_width)
    band = br.switching_band_table(fig9)
    assert band["share of time"].sum() == pytest.approx(1.0)
    breach = br.bound_breach(fig9)
    k = int(np.argmin(np.abs(breach.t)))
    assert breach.error_ratio[k] == pytest.approx(breach.error_ratio.max())
    assert breach.violation >= 0 and breach.since_crossing >= 0


def test_figures_return_none_and_print_their_fingerprints(produced, capsys):
    from frictionlib.book.ch06_boundary_layer import figures as draw

    config, results = produced
    fig9 = bl.figure9(config)
    for call in (lambda: draw.figure9(fig9), lambda: draw.sweep(results), lambda: draw.pareto(results),
                 lambda: draw.error_bound(results), lambda: draw.bound_breach(br.bound_breach(fig9))):
        assert call() is None
    printed = capsys.readouterr().out
    assert "paper's layer" in printed and "asperity plant" in printed


def test_the_chapter_reads_no_missing_product_silently(tmp_path):
    import shutil

    base = BookConfig.load()
    tmp_path.joinpath("results").mkdir()
    shutil.copy(base.results.path("controllers_tuned.json"), tmp_path / "results" / "controllers_tuned.json")
    with pytest.raises(MissingResultError, match=r"boundary_layer_sweep\.csv"):
        br.load_results(base.with_results(tmp_path / "results"))
    assert isinstance(pd.DataFrame(), pd.DataFrame)

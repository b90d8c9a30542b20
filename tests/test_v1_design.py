"""Chapter 4: the sinusoid sweep, the laws, the design, the closed loop, its pipeline steps and the
chapter's reading side. Contracts on small inputs, and the physics findings the chapter reports."""
import dataclasses
import types

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from frictionlib import uncertainty_band as ub  # noqa: E402
from frictionlib.book.config import BookConfig  # noqa: E402
from configs import starting_smc  # noqa: E402
from frictionlib.controllers import SlidingModeParams  # noqa: E402
from frictionlib.book.ch04_v1_design import closed_loop as vcl  # noqa: E402
from frictionlib.book.ch04_v1_design import design as vd  # noqa: E402
from frictionlib.book.ch04_v1_design import numbers as v1_numbers  # noqa: E402
from frictionlib.book.ch04_v1_design import report as vr  # noqa: E402
from frictionlib.book.results import MissingResultError  # noqa: E402

SMALL = dict(frequencies=(1.0, 2.0, 4.0), amplitudes=(0.5e-3, 1e-3, 2e-3), row_amplitude=1e-3,
             row_frequency=2.0, panel_frequencies=(4.0, 1.0), panel_amplitudes=(2e-3, 0.5e-3),
             samples_per_period=2000, periods=3, reference_seeds=(1, 2), v1_factors=(0.0, 1.0, 3.0))


def small_config(tmp_path, **changes):
    """The book's configuration with the chapter's settings made small, writing results into tmp_path."""
    config = BookConfig.load().with_results(tmp_path / "results")
    section = {**config.sections[vd.SECTION], **SMALL, **changes}
    return dataclasses.replace(config, sections=types.MappingProxyType({**config.sections, vd.SECTION: section}))


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    return small_config(tmp_path_factory.mktemp("v1"))


@pytest.fixture(scope="module")
def design(config):
    return vd.settings(config)


@pytest.fixture(scope="module")
def sweep(config, design):
    return vd.sinusoid_sweep(config.plant, design)


@pytest.fixture(scope="module")
def laws(sweep):
    return vd.fit_laws(sweep)


@pytest.fixture(scope="module")
def no_ageing(config, design):
    return vd.sinusoid_sweep(vd.no_ageing(config.plant), design)


@pytest.fixture(scope="module")
def produced(config):
    """The v1_law step run on the small settings into a temporary store, and a small closed loop beside it
    (chapter 2's presliding range, which the chapter quotes, copied from the book's store)."""
    import shutil

    config.results.folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(BookConfig.load().results.path("presliding_range.json"), config.results.path("presliding_range.json"))
    vd.produce_v1_law(config)
    design = vd.settings(config)
    smc = starting_smc()
    reference = dataclasses.replace(config.reference, duration=1.2, transient=0.4)
    loop = vcl.closed_loop_v1_sweep(config.book_plant(), smc, config.results.v1_law(), design, reference,
                                   config.setup.control_period, config.setup.substeps)
    config.results.write_csv(vcl.SWEEP, loop.to_table())
    config.results.write_params(vcl.CALIBRATION, loop.calibration(design.design_method))
    return vr.load_results(config), loop


def test_sweep_has_one_run_per_grid_point_in_one_batch(sweep, design):
    n = design.periods * design.samples_per_period + 1
    assert sweep.v1.shape == (9,) and sweep.velocity.shape == sweep.friction.shape == (9, n)
    assert np.all(np.isfinite(sweep.v1)) and np.all(sweep.v1 > 0)
    pairs = {(a, f) for a in design.amplitudes for f in design.frequencies}
    assert set(zip(sweep.amplitude.tolist(), sweep.frequency.tolist())) == pairs
    for a, f in pairs:
        b = sweep.run(a, f)
        assert (sweep.amplitude[b], sweep.frequency[b]) == (a, f)
        # the prescribed motion really is A sin(2 pi f t): its peak speed
        assert np.max(np.abs(sweep.velocity[b])) == pytest.approx(2 * np.pi * f * a, rel=1e-4)
    assert np.all(np.diff(sweep.frequency[sweep.frequency_row()]) > 0)
    assert np.all(sweep.amplitude[sweep.frequency_row()] == design.row_amplitude)
    # 3 periods from t = 0: reversals at 1/4, 3/4, ..., 11/4 of a period, so 5 complete branches
    assert sweep.branches.shape[1] == 5 and np.all(np.isfinite(sweep.branches))
    with pytest.raises(ValueError, match="no run"):
        sweep.run(3e-3, 2.0)


def test_v1_grows_with_frequency_and_amplitude_and_matches_the_kinematic_law(sweep, laws, design):
    assert np.all(np.diff(sweep.v1[sweep.frequency_row()]) > 0)
    assert np.all(np.diff(sweep.v1[sweep.amplitude_row()]) > 0)
    assert laws.law.r_squared > 0.99
    assert laws.frequency_fit.r_squared > 0.99 and laws.amplitude_fit.r_squared > 0.99
    # the row fits and the joint law agree where they meet: a = kappa sqrt(A_row), c = kappa f_row
    assert laws.frequency_fit.slope == pytest.approx(laws.law.kappa * np.sqrt(design.row_amplitude), rel=0.05)
    assert laws.amplitude_fit.slope == pytest.approx(laws.law.kappa * design.row_frequency, rel=0.05)


def test_without_ageing_the_plant_follows_the_paper_laws_exactly(no_ageing):
    # rate independent: loops depend on the path only, so v1 ~ f^1 A^0.5 up to the d/A term
    fits = vd.fit_laws(no_ageing)
    assert fits.power.frequency_exponent == pytest.approx(1.0, abs=0.01)
    assert fits.power.amplitude_exponent == pytest.approx(0.5, abs=0.01)
    d = vd.run_presliding_distance(no_ageing.amplitude, no_ageing.frequency, no_ageing.v1)
    for a in no_ageing.design.amplitudes:
        runs = [no_ageing.run(a, f) for f in no_ageing.design.frequencies]
        assert np.ptp(d[runs]) < 0.02 * np.mean(d[runs])


def test_with_ageing_the_band_grows_slower_than_linearly_in_frequency(sweep, laws, no_ageing):
    # the finding of the chapter: contacts age near slow reversals, so d shrinks as f grows
    assert laws.power.frequency_exponent < 0.98
    assert laws.power.frequency_exponent < vd.fit_laws(no_ageing).power.frequency_exponent - 0.02
    d = vd.run_presliding_distance(sweep.amplitude, sweep.frequency, sweep.v1)
    assert np.all(np.diff(d[sweep.frequency_row()]) < 0)
    # and the dwell near the reversal falls with it
    dwell = vd.dwell_from_reversal(sweep.amplitude, sweep.frequency, d)
    assert np.all(np.diff(dwell[sweep.frequency_row()]) < 0)


def test_run_distance_inverts_the_exact_kinematics():
    a, f, d = np.array([1e-3, 2e-3]), np.array([2.0, 0.5]), np.array([15e-6, 30e-6])
    v = ub.speed_at_distance_from_reversal(a, f, d)
    np.testing.assert_allclose(vd.run_presliding_distance(a, f, v), d, rtol=1e-9)
    # the dwell: A (1 - cos(2 pi f t)) = d at t = dwell
    t = vd.dwell_from_reversal(a, f, d)
    np.testing.assert_allclose(a * (1 - np.cos(2 * np.pi * f * t)), d, rtol=1e-12)


def test_law_distance_against_the_virgin_curve(config, laws, design):
    # the chapter's finding: d of the law lies above the virgin distance at V_max - tol/2 but is about
    # half what Masing's rule predicts from the virgin curve, and below the presliding range
    cmp = vd.presliding_comparison(config.plant, laws.law, design.tolerance)
    assert cmp["law_distance_m"] == pytest.approx(laws.law.presliding_distance)
    assert cmp["masing_distance_m"] == pytest.approx(2 * cmp["virgin_distance_m"])
    assert cmp["virgin_distance_m"] < cmp["law_distance_m"] < cmp["full_yield_m"]
    assert 0.45 < cmp["law_distance_m"] / cmp["masing_distance_m"] < 0.65
    # the virgin curve really reaches V_max - tol/2 there (independent evaluation)
    from frictionlib.friction.asperity import AsperityModel
    model = AsperityModel(config.plant)
    x = cmp["virgin_distance_m"]
    v = model.virgin_curve(np.array([x - 2e-8, x]))[0]
    assert v[0] < cmp["static_force_N"] - design.tolerance / 2 <= v[1]
    with pytest.raises(ValueError, match="tolerance"):
        vd.presliding_comparison(config.plant, laws.law, 4.0)


def test_full_yield_distance_is_where_the_virgin_curve_reaches_its_capacity(config):
    from frictionlib.friction.asperity import AsperityModel

    x = vd.full_yield_distance(config.plant)
    model = AsperityModel(config.plant)
    capacity = model.virgin_static_force()[0]
    below, at = model.virgin_curve(np.array([x * (1 - 1e-6), x]))[0]
    assert below < capacity and at == pytest.approx(capacity, rel=1e-12)
    factor = config.plant.aging_factor(config.plant.initial_age)
    assert config.plant.yield_deflection_min * factor < x <= config.plant.yield_deflection_max * factor
    with pytest.raises(TypeError, match="plant"):
        vd.full_yield_distance({"seed": 1})


def test_tolerance_scan_reproduces_the_sweep_at_its_own_tolerance(sweep, laws, design):
    scan = vd.tolerance_scan(sweep)
    assert list(scan["tolerance_N"]) == list(design.tolerance_scan)
    row = scan[scan["tolerance_N"] == design.tolerance].iloc[0]
    assert row["kappa_m05"] == pytest.approx(laws.law.kappa, rel=1e-12)
    # a larger tolerance admits more of the presliding curve: v1 (hence kappa) falls
    above = scan[scan["tolerance_N"] >= design.tolerance]
    assert np.all(np.diff(above["kappa_m05"]) < 0)


def test_reference_design_both_methods(config):
    law = ub.V1Law(kappa=0.04)
    reference = dataclasses.replace(config.reference, duration=4.0)
    table = vd.reference_design(law, reference, (1, 2), config.setup.control_period)
    assert list(table["seed"]) == [1, 2]
    for method in ub.DESIGN_METHODS:
        np.testing.assert_allclose(table[f"v1_{method}_m_per_s"],
                                   law(table["amplitude_m"], table[f"frequency_{method}_Hz"]), rtol=1e-12)
    # A_eq = sqrt(2) * standard deviation of the position: at most sqrt(2) * the stated RMS
    assert np.all(table["amplitude_m"] <= np.sqrt(2) * reference.rms_amplitude * (1 + 1e-12))


def test_the_v1_law_step_writes_what_the_chapter_reads(config, design, produced):
    results, _ = produced
    store = config.results
    law = store.v1_law()
    assert law.form == "fixed" and law.n_points == 9 and law == results.fits["plant"].law
    # the sinusoid table holds both plants, every grid point once, and the stored v1 is the sweep's
    assert sorted(results.sinusoids["plant"].unique()) == sorted(vd.PLANTS) and len(results.sinusoids) == 18
    sweep = vd.sinusoid_sweep(config.plant, design)
    # (stored with ten significant figures)
    np.testing.assert_allclose(results.runs("plant")["v1_m_per_s"].to_numpy(), sweep.v1, rtol=1e-9)
    # the scorecard quantities: the check is computed from the panels, the exponents carry intervals
    card = results.scorecard
    assert card.loc["fig5.monotonic", "value"] == 1.0 and np.isnan(card.loc["fig5.monotonic", "low"])
    p = card.loc["v1.frequency_exponent"]
    assert p["low"] < p["value"] < p["high"] and p["value"] == pytest.approx(results.fits["plant"].power.frequency_exponent)
    # the chapter's tables have one row per tolerance / fit / distance / quantity
    assert len(results.tolerance_table()) == len(design.tolerance_scan)
    assert len(results.fits_table()) == 5 and len(results.presliding_table()) == 7
    assert len(results.design_summary()) == 5


def test_a_band_that_stops_growing_fails_the_monotonic_check(config, design, produced):
    results, _ = produced
    sinusoids = results.sinusoids.copy()
    plant = sinusoids["plant"] == "plant"
    at = plant & np.isclose(sinusoids["frequency_Hz"], 4.0) & np.isclose(sinusoids["amplitude_m"], 1e-3)
    sinusoids.loc[at, "v1_m_per_s"] = 0.0
    rows = dict((r[0], r[1]) for r in vd.scorecard_rows(sinusoids, results.fits["plant"], design))
    assert rows["fig5.monotonic"] == 0.0


def test_live_panel_loops_are_the_runs_the_step_measured(config, produced):
    results, _ = produced
    loops = vr.panel_loops(config, results, periods_shown=2)
    assert loops.velocity.shape[0] == len(loops.v1) == 4
    assert [len(r) for r in loops.rows] == [2, 2]
    full = vd.drive_sinusoids(config.plant, loops.amplitude, loops.frequency, results.design)
    measured = ub.measure_v1(full[0], full[1], loops.sliding.curve, results.design.tolerance)
    np.testing.assert_allclose(measured, loops.v1, rtol=1e-9)
    # the overshoot beyond the band is positive and, by the definition of v1, at most the tolerance
    assert 0 < loops.overshoot() <= results.design.tolerance


def test_closed_loop_sweep_contract_and_calibration(produced):
    results, loop = produced
    assert loop.rms_error.shape == loop.v1.shape == loop.presliding_fraction.shape == (2, 3)
    np.testing.assert_allclose(loop.v1, loop.designed_v1[:, None] * np.array([0.0, 1.0, 3.0]))
    # v1 = 0: the presliding regime |v| < v1 is never entered; a larger band is entered at least as often
    assert np.all(loop.presliding_fraction[:, 0] == 0.0)
    assert np.all(loop.presliding_fraction[:, 2] >= loop.presliding_fraction[:, 1])
    assert loop.optimum_factor == loop.factors[np.argmin(loop.rms_error.mean(axis=0))]
    # the per-run table round-trips, and the calibration read from the store is the sweep's
    back = vcl.ClosedLoopV1Sweep.from_table(loop.to_table())
    for name in ("rms_error", "max_error", "v1", "designed_v1", "presliding_fraction"):
        np.testing.assert_array_equal(getattr(back, name), getattr(loop, name))
    cal = results.calibration
    assert cal.factor == loop.optimum_factor and cal.n_seeds == 2
    ratio = loop.rms_error[:, loop.optimum_index] / loop.rms_error[:, loop.design_index]
    assert cal.rms_ratio == pytest.approx(ratio.mean())
    table = results.closed_loop.table()
    assert table["seeds best"].sum() == 2 and table["RMS / RMS at design"][loop.design_index] == 1.0
    q = v1_numbers.closed_loop_numbers(results)
    assert q.optimum == loop.optimum_factor and q.seeds == 2
    assert q.ratio[0] == pytest.approx(ratio.mean()) and q.ratio[1] <= q.ratio[0] <= q.ratio[2]
    assert q.rms_optimum <= q.rms_design


def test_sweep_table_must_be_complete():
    df = pd.DataFrame({"seed": [1, 1, 2], "v1_factor": [0.0, 1.0, 0.0], "designed_v1_m_per_s": 1e-3,
                       **{c: 1.0 for c in vcl.ClosedLoopV1Sweep._COLUMNS.values()}})
    with pytest.raises(ValueError, match="every factor for every seed"):
        vcl.ClosedLoopV1Sweep.from_table(df)


def test_closed_loop_step_needs_the_tuned_smc_and_names_it(tmp_path):
    config = small_config(tmp_path)
    with pytest.raises(MissingResultError, match=r"controllers_tuned\.json.*make results"):
        vcl.produce_v1_closed_loop(config)


def test_the_chapter_reads_no_missing_product_silently(tmp_path):
    with pytest.raises(MissingResultError, match=r"v1_fits\.json"):
        vr.load_results(small_config(tmp_path))


def test_closed_loop_refuses_a_scalar_band_sweep_on_an_array_smc(config, design):
    smc = dataclasses.replace(starting_smc(), presliding_velocity=np.array([1e-3, 2e-3]))
    with pytest.raises(ValueError, match="scalar presliding_velocity"):
        vcl.closed_loop_v1_sweep(config.book_plant(), smc, ub.V1Law(kappa=0.04), design, config.reference,
                                config.setup.control_period, config.setup.substeps)
    with pytest.raises(TypeError, match="smc"):
        vcl.closed_loop_v1_sweep(config.book_plant(), {"kappa": 1}, ub.V1Law(kappa=0.04), design,
                                config.reference, config.setup.control_period, config.setup.substeps)


@pytest.mark.parametrize("change, name", [
    (dict(row_amplitude=3e-3), "row_amplitude"),
    (dict(row_frequency=2.5), "row_frequency"),
    (dict(panel_frequencies=(7.0, 1.0)), "panel_frequencies"),
    (dict(frequencies=(1.0,)), "frequencies"),
    (dict(amplitudes=(1e-3, -2e-3)), "amplitudes"),
    (dict(tolerance=0.0), "tolerance"),
    (dict(tolerance_scan=(0.2, 0.3)), "tolerance_scan"),
    (dict(periods=1), "periods"),
    (dict(samples_per_period=10), "samples_per_period"),
    (dict(reference_seeds=(1,)), "reference_seeds"),
    (dict(reference_seeds=(1, 1)), "reference_seeds"),
    (dict(v1_factors=(0.0, 0.5, 2.0)), "v1_factors"),
    (dict(v1_factors=(1.0, 0.5, 2.0)), "v1_factors"),
    (dict(design_method="spectral"), "design_method"),
])
def test_settings_checks(design, change, name):
    with pytest.raises((ValueError, TypeError), match=name):
        dataclasses.replace(design, **change)


def test_figures_return_none_and_print_their_fingerprints(config, produced, capsys):
    from frictionlib.book.ch04_v1_design import figures as draw

    results, _ = produced
    assert draw.friction_velocity_loops(vr.panel_loops(config, results)) is None
    assert draw.v1_laws(results) is None
    assert draw.law_deviations(results) is None
    assert draw.closed_loop_sweep(results.closed_loop) is None
    printed = capsys.readouterr().out
    assert "band $[-v_1, v_1]$" in printed and "law's $d$" in printed and "least mean error" in printed

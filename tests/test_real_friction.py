"""Chapter 9's experiments on real friction: settings, the phenomena comparison, the screw drives' bands,
the stored models, the summaries of the closed loop. Nothing is written into the tree (temporary stores).

The physics checks run the chapter's machinery on simulated records whose friction is known (the
simulated tribometer of data/synthetic_tribometer.json): a GMS has no break-away peak and a
presliding distance of twice its largest break point; the book's asperity plant, driven along the same
path, ages at rest and overshoots after a dwell.
"""
import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from frictionlib.book.config import BookConfig
from frictionlib.book import ch09_real_friction as rf
from frictionlib.book.ch09_real_friction import loop as real_plant
from frictionlib.book.ch09_real_friction.phenomena import _phenomena_numbers
from frictionlib.friction import GMS, GMSParams
from frictionlib.identification import RecordSettings, identify_record
from frictionlib.identification.synthetic import ReciprocatingMotion, reciprocating_motion, simulate_record
from frictionlib.book.results import ResultStore

CONFIG = BookConfig.load()
DATA, SETTINGS = rf.load_settings(CONFIG)
SYNTH = CONFIG.section("synthetic_tribometer")
MOTION = ReciprocatingMotion.from_dict(SYNTH["motion"])
GMS_TRUE = GMSParams.from_dict(SYNTH["gms"])
FAST = dataclasses.replace(SETTINGS["tribometer"], fit_models=False, n_bootstrap=50)


@pytest.fixture(scope="module")
def simulated():
    """A simulated tribometer record of a known GMS, and the asperity plant driven along its path."""
    t, x = reciprocating_motion(MOTION)
    record, _ = simulate_record(GMS(GMS_TRUE), t, x, MOTION.substeps, SYNTH["position_resolution"],
                                SYNTH["force_noise_std"], SYNTH["seeds"]["gms"],
                                position_noise_std=SYNTH["position_noise_std"])
    plant_record = rf.asperity_along(CONFIG.plant, record, DATA.asperity_substeps)
    return record, identify_record(record, FAST), plant_record, identify_record(plant_record, FAST)


# --------------------------------------------------------------------------------------------- settings

def test_the_settings_load_and_bad_values_are_named():
    assert DATA.tribometer_samples > 0 and SETTINGS["tribometer"].n_elements in DATA.element_counts
    for kwargs, name in (({"holdout_fraction": 1.5}, "holdout_fraction"), ({"element_counts": (2, 2)},
                         "element_counts"), ({"drives": ("driveNo9",)}, "drives"),
                         ({"payload_mass": -1.0}, "payload_mass"), ({"annotated_rows": "guess"}, "annotated_rows"),
                         ({"curve_points": 1}, "curve_points")):
        with pytest.raises(ValueError, match=name):
            dataclasses.replace(DATA, **kwargs)
    with pytest.raises(TypeError, match="tribometer_file"):
        dataclasses.replace(DATA, tribometer_file=3)
    with pytest.raises(ValueError, match="different halves"):
        real_plant.RealPlantSettings(plant_part="first half", design_part="first half")
    with pytest.raises(ValueError, match="table3_runs"):
        real_plant.RealPlantSettings(table3_runs=1)
    with pytest.raises(ValueError, match="plant_part"):
        real_plant.RealPlantSettings(plant_part="third half")


# --------------------------------------------------------------------------------------------- phenomena

def test_a_gms_record_shows_its_presliding_distance_and_no_break_away_peak(simulated):
    record, ident, _, _ = simulated
    n = _phenomena_numbers(ident, record)
    # a GMS transition ends at twice its largest break point (plus the smoothed knee, half a window)
    swing = 2 * np.max(GMS_TRUE.alpha * GMS_TRUE.Fc / GMS_TRUE.k)
    half_window = (ident.segmentation.window // 2 + 1) * record.period * MOTION.speeds[1]
    assert swing <= n["d"].value <= swing + half_window
    # a GMS holds its sliding force: no peak above the plateau (within the smoother's overshoot of the knee)
    assert np.all(np.abs(n["peak"]) < 0.01) and n["partial"] == 0
    curves = rf.transition_curves(ident, record)
    assert curves["median"].iloc[0] == pytest.approx(-1.0, abs=0.02)
    assert curves["median"].iloc[-1] == pytest.approx(1.0, abs=0.01)
    dwells = rf.dwell_curves(ident, record)
    assert np.all(np.abs(dwells["median"]) < 1e-3)                    # a GMS at rest keeps its force


def test_the_asperity_plant_on_the_same_path_ages_and_overshoots(simulated):
    record, ident, plant_record, plant = simulated
    np.testing.assert_array_equal(plant_record.position, record.position)
    numbers = rf.phenomena_numbers(ident, record, plant, plant_record)
    table = rf.phenomena_table(numbers, SETTINGS["tribometer"], DATA.peak_threshold).set_index("phenomenon")
    peak = table.loc["break-away peak above the sliding level after a dwell"]
    assert peak["asperity plant shows it"] == "shown" and peak["tribometer shows it"] == "not shown"
    assert peak["asperity plant"] > 0.5                                 # per cent above the plateau
    assert (table.loc["non-local memory (minor loops)", ["asperity plant shows it", "tribometer shows it"]]
            == "not testable").all()
    assert table.loc["stick-slip behind a spring", "tribometer shows it"] == "not testable"


def test_the_phenomena_rules_follow_the_evidence():
    rows = []
    for record, peak, drift, ratio, partial in (("tribometer", (0.03, 0.02, 0.04), (0.2, 0.15, 0.25), 4.0, 2),
                                                ("asperity plant", (0.0, -0.01, 0.01), (0.01, 0.0, 0.02), 1.0, 0)):
        rows += [{"record": record, "quantity": "presliding distance", "value": 1e-4, "low": np.nan,
                  "high": np.nan, "unit": "m"},
                 {"record": record, "quantity": "peak", "value": peak[0], "low": peak[1], "high": peak[2], "unit": "-"},
                 {"record": record, "quantity": "drift", "value": drift[0], "low": drift[1], "high": drift[2],
                  "unit": "-"},
                 {"record": record, "quantity": "speed_ratio", "value": ratio, "low": np.nan, "high": np.nan,
                  "unit": "-"},
                 {"record": record, "quantity": "partial", "value": partial, "low": np.nan, "high": np.nan,
                  "unit": "-"}]
    table = rf.phenomena_table(pd.DataFrame(rows), RecordSettings(), 0.01).set_index("phenomenon")
    real, plant = table["tribometer shows it"], table["asperity plant shows it"]
    assert real["break-away peak above the sliding level after a dwell"] == "shown"
    assert plant["break-away peak above the sliding level after a dwell"] == "not shown"
    assert real["force held at rest in a dwell"] == "not shown" and plant["force held at rest in a dwell"] == "shown"
    assert real["Stribeck curve and viscous rise"] == "testable" and plant["Stribeck curve and viscous rise"] \
        == "not testable"
    assert real["non-local memory (minor loops)"] == "testable"
    with pytest.raises(TypeError, match="settings"):
        rf.phenomena_table(pd.DataFrame(rows), {"transition_tolerance": 0.1}, 0.01)
    with pytest.raises(ValueError, match="peak_threshold"):
        rf.phenomena_table(pd.DataFrame(rows), RecordSettings(), -0.1)


# --------------------------------------------------------------------------------------------- screw drives

def test_the_payload_torque_of_a_lead_screw():
    assert rf.payload_torque("driveNo1", DATA) == pytest.approx(2 * DATA.payload_mass * DATA.gravity * 2e-3
                                                               / (2 * math.pi))
    assert math.isnan(rf.payload_torque("driveNo3", DATA))


def test_one_odd_estimate_needs_the_widest_band_of_the_drives():
    drives = [rf.identify_drive(CONFIG, DATA, dataclasses.replace(SETTINGS["drive"], n_bootstrap=50), d)
              for d in DATA.drives]
    table = rf.asymmetry_table(drives, DATA).set_index("drive")
    assert (table["band ratio"] >= 1.0).all()                             # both directions' band holds each one
    assert table.loc["driveNo3", "asymmetric"] and table.loc["driveNo3", "dFc high"] < 0
    runs = rf.drive_runs(drives).set_index("drive")
    assert runs.loc["driveNo3", "annotated rows"] == 3 and runs.loc["driveNo1", "annotated rows"] == 0
    points = rf.drive_points(drives)
    assert (points["speed"] > 0).all() and (points["level"] > 0).all()
    with pytest.raises(ValueError, match="drive"):
        rf.identify_drive(CONFIG, DATA, SETTINGS["drive"], "driveNo7")


def test_start_stop_runs_are_refused_with_a_reason_or_left_unresolved():
    attempts = rf.start_stop_attempts(CONFIG, DATA, SETTINGS["start_stop"])
    assert len(attempts) == 6 and set(attempts["outcome"]) <= {"refused", "identified"}
    refused = attempts[attempts["outcome"] == "refused"]
    assert (refused["reason"].str.len() > 20).all()
    taken = attempts[attempts["outcome"] == "identified"]
    # 25 Hz: no transition is resolved; where the mass is not identified the transition is not known at all
    # (NaN: identify_record returns the sliding part with the reasons, issue 22)
    assert (taken["transition_samples"].dropna() < 1).all()


# --------------------------------------------------------------------------------------------- stored models

def test_a_stored_model_predicts_what_was_fitted(tmp_path):
    store = ResultStore(tmp_path)
    params = dataclasses.replace(GMS_TRUE, Fc=2.0, Fs=2.0)
    store.write_json(rf.MODELS_FILE, {"GMS first half": {"kind": "GMS", "params": params.to_dict(), "offset": 0.1,
                                                         "nrmse": 0.05}})
    model = rf.stored_model(store, "GMS", "first half")
    x = np.linspace(0.0, 2e-4, 400)
    np.testing.assert_allclose(model.predict(x, 0.005), GMS(params).drive(x, 0.005) + 0.1)
    assert real_plant.plant_gms(store, "first half").Fc == 2.0             # the plant leaves the offset out
    with pytest.raises(ValueError, match="kind"):
        rf.stored_model(store, "Dahl", "first half")
    with pytest.raises(KeyError, match="second half"):
        rf.stored_model(store, "GMS", "second half")


def test_the_smc_design_reads_the_identified_variables(tmp_path):
    store = ResultStore(tmp_path)
    rows = [{"set": "tribometer second half", "variable": v, "value": x, "low": np.nan, "high": np.nan,
             "unit": "N"} for v, x in (("F_s", 2.3), ("f_p", 0.08), ("f_s", 2.6))]
    store.write_csv("real_smc_variables.csv", pd.DataFrame(rows))
    store.write_csv("real_v1_design.csv", pd.DataFrame({"seed": [1, 2], "v1": [4e-3, 5e-3]}))
    design = real_plant.smc_design(store, "second half")
    assert (design.static_friction, design.presliding_velocity) == (2.3, 5e-3)
    params = design.params(1.0, 300.0, 0.1, boundary_layer=6e-3)
    assert params.sliding_uncertainty == 0.08 and params.presliding_uncertainty == 2.6
    assert params.boundary_layer == 6e-3
    with pytest.raises(KeyError):
        real_plant.smc_design(store, "first half")


# --------------------------------------------------------------------------------------------- summaries

def _table3_runs(ff_ratio, smc_ratio, n=5):
    rows = []
    for key, free, ratio in (("P_feedforward", 2e-5, ff_ratio), ("SMC", 1e-5, smc_ratio)):
        rows.append({"scheme": key, "run": -1, "seed": -1, "std_N": 0.0, "rms": free, "max": 4 * free})
        rows += [{"scheme": key, "run": i, "seed": 100 + i, "std_N": 0.1, "rms": free * ratio * (1 + 0.01 * i),
                  "max": 4 * free * ratio} for i in range(n)]
    return pd.DataFrame(rows)


def test_table3_ratios_are_per_run_and_paired():
    table = real_plant.table3_summary(_table3_runs(3.0, 1.5)).set_index(["scheme", "measure"])
    assert table.loc[("P_feedforward", "rms"), "ratio"] == pytest.approx(3.0 * 1.02)
    assert table.loc[("SMC", "rms"), "ratio"] == pytest.approx(1.5 * 1.02)
    both = table.loc[("P+FF/SMC", "rms")]
    assert both["ratio"] == pytest.approx(2.0) and both["ratio_low"] == pytest.approx(2.0)   # paired: no spread
    assert table.loc[("SMC", "max"), "ratio"] == pytest.approx(1.5)


def test_the_boundary_layer_ratio_pairs_the_seeds():
    seeds = np.arange(1, 6)
    runs = pd.DataFrame({"scheme": ["SMC"] * 5 + ["SMC_boundary_layer"] * 5, "seed": np.tile(seeds, 2),
                         "rms": np.r_[seeds * 1e-5, seeds * 2e-5], "max": np.r_[seeds * 3e-5, seeds * 3e-5]})
    table = real_plant.boundary_layer_summary(runs).set_index("measure")
    assert table.loc["rms", "ratio"] == pytest.approx(2.0) and table.loc["max", "ratio"] == pytest.approx(1.0)
    assert table.loc["rms", "layer"] == pytest.approx(6e-5)
    with pytest.raises(ValueError, match="same seeds"):
        real_plant.boundary_layer_summary(runs[runs["seed"] != 3].iloc[1:])


def test_the_feedforward_summary_pairs_each_model_with_its_own_and_the_smc_per_seed():
    seeds = np.arange(1, 7)
    own = 3e-5 * (1 + 0.1 * seeds)
    check = pd.DataFrame({"model": [real_plant.FEEDFORWARD_MODELS[0]] * 6 + [real_plant.FEEDFORWARD_MODELS[1]] * 6,
                          "seed": np.tile(seeds, 2), "rms": np.r_[own, 0.5 * own], "max": np.r_[4 * own, 2 * own]})
    runs = pd.DataFrame({"scheme": ["SMC"] * 6 + ["P"] * 6, "seed": np.tile(seeds, 2),
                         "rms": np.r_[own / 4, own], "max": np.r_[own, own]})
    table = real_plant.feedforward_summary(check, runs).set_index("model")
    perfect = table.loc[real_plant.FEEDFORWARD_MODELS[1]]
    assert perfect["over_own"] == pytest.approx(0.5) and perfect["over_own_high"] == pytest.approx(0.5)
    assert perfect["over_smc"] == pytest.approx(2.0)
    assert table.loc[real_plant.FEEDFORWARD_MODELS[0], "over_smc"] == pytest.approx(4.0)
    assert perfect["rms"] == pytest.approx(np.mean(0.5 * own)) and perfect["rms_low"] < perfect["rms"]
    with pytest.raises(ValueError, match="lack the SMC on the seed"):
        real_plant.feedforward_summary(check, runs[runs["seed"] != 4])


def _table2(scale, paper):
    keys = ("P", "P_feedforward", "SMC")
    rms = np.array([5.0, 2.0, 1.0]) * scale
    t = pd.DataFrame({"scheme": keys, "rms": rms, "rms_low": 0.9 * rms, "rms_high": 1.1 * rms,
                      "ratio_rms": rms / rms[-1], "ratio_rms_low": 0.9 * rms / rms[-1],
                      "ratio_rms_high": 1.1 * rms / rms[-1]})
    t["paper_rms"] = [paper * 4.4, paper * 1.04, paper] if paper else np.nan
    t["paper_ratio_rms"] = [4.4, 1.04, 1.0] if paper else np.nan
    return t


def test_table2_comparison_sets_the_real_plant_beside_the_book_and_the_paper():
    table = rf.table2_comparison(_table2(1e-5, 1.4e-5), _table2(3e-6, None), "rms").set_index("scheme")
    assert table.loc["P", "real friction (µm)"] == "50 [45, 55]"
    assert table.loc["P", "book's plant (µm)"] == pytest.approx(15.0)
    assert table.loc["P+FF", "paper (µm)"] == pytest.approx(1.04 * 14)
    assert table.loc["P+FF", "real / SMC"] == "2 [1.8, 2.2]" and table.loc["SMC", "real / SMC"] == "1"
    assert table.loc["P", "paper / SMC"] == pytest.approx(4.4)
    with pytest.raises(ValueError, match="measure"):
        rf.table2_comparison(_table2(1e-5, 1.4e-5), _table2(3e-6, None), "mean")
    with pytest.raises(ValueError, match="lacks the scheme"):
        rf.table2_comparison(_table2(1e-5, 1.4e-5), _table2(3e-6, None).iloc[:2], "rms")


def _card():
    ids = ("t3_ff", "t3_smc", "bl_costs", "bl_costs_max")
    return pd.DataFrame({"id": ids, "artefact": "Table 3", "claim": ["a", "b", "c", "d"], "unit": "",
                         "paper": [4.6, 1.0, 2.1, 1.9], "ours": [1.02, 1.01, 2.07, 0.81],
                         "verdict": ["does not", "reproduces", "reproduces", "does not"],
                         "real": [1.08, 1.06, 0.9, 0.22],
                         "real_verdict": ["does not", "reproduces", "does not", "does not"]})


def test_the_noise_and_layer_tables_take_the_book_and_the_paper_from_the_scorecard():
    t3 = real_plant.table3_summary(_table3_runs(3.0, 1.5))
    table = rf.table3_display(t3, _card()).set_index("scheme")
    assert table.loc["P+FF", "book's plant"] == 1.02 and table.loc["SMC", "paper"] == 1.0
    assert table.loc["P+FF", "noise-free (µm)"] == pytest.approx(20.0)
    assert table.loc["SMC", "real: disturbed / noise-free"].startswith("1.53 [")
    layer = pd.DataFrame({"measure": ["rms", "max"], "layer": [2e-5, 1e-5], "layer_low": [1.9e-5, 0.9e-5],
                          "layer_high": [2.1e-5, 1.1e-5], "switching": [1e-5, 5e-5], "ratio": [2.0, 0.2],
                          "ratio_low": [1.9, 0.19], "ratio_high": [2.1, 0.21]})
    shown = rf.layer_display(layer, _card()).set_index("error")
    assert shown.loc["maximum", "book's plant"] == 0.81 and shown.loc["RMS", "paper"] == 2.1
    assert shown.loc["RMS", "layer (µm)"] == "20 [19, 21]"
    assert list(rf.verdict_changes(_card(), _card()["id"])["id"]) == ["bl_costs"]
    with pytest.raises(KeyError, match="no claim"):
        rf.table3_display(t3, _card().iloc[1:])
    no_real = _card().assign(real=np.nan)
    with pytest.raises(ValueError, match="scorecard_real.csv"):
        rf.verdict_display(no_real, no_real["id"])


def test_error_traces_measure_after_the_transient():
    from frictionlib.book.ch09_real_friction.loop import ErrorTraces

    t = np.arange(11) * 0.1
    error = np.where(t < 0.5 - 1e-12, 9.0, np.array([1.0, -3.0] * 6)[:11])     # large only in the transient
    traces = ErrorTraces(t=t, reference=np.zeros_like(t), errors={"P": error})
    rms, largest = traces.measures(0.1, 0.5)["P"]
    kept = error[5:]
    assert rms == pytest.approx(np.sqrt(np.mean(kept ** 2)))
    assert largest == 3.0
    with pytest.raises(ValueError, match="transient"):
        traces.measures(0.1, 1.0)

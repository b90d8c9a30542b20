"""The study of plausible setups (frictionlib.book.ch10_study): engines agree, a killed worker loses nothing, the store
resumes, a malformed space is rejected naming the entry, the claims use the scorecard's rules.

A small space (short records, a coarse gain grid, two seeds, two control periods) keeps the file fast;
everything is written under tmp_path.
"""
from __future__ import annotations

import copy
import json
import os
import signal
import threading
import time

import numpy as np
import pytest

from frictionlib.book import scorecard
from frictionlib.book.config import BookConfig
from frictionlib.book.ch10_study import engine
from frictionlib.book.ch10_study import space as sp
from frictionlib.book.ch10_study.claims import study_claims, verdicts
from frictionlib.book.ch10_study.evaluate import base_from_config, evaluate_chunk, quantities
from frictionlib.book.ch10_study.store import StudyStore, setup_key

CONFIG = BookConfig.load()
RAW = sp.with_book_values(CONFIG.section("study_space"), CONFIG)


def small_raw() -> dict:
    raw = copy.deepcopy(RAW)
    raw["settings"].update(duration=1.2, transient=0.4, tuning_seeds=[1], evaluation_seeds=[1, 2],
                           disturbance_seeds=[70101, 70102], max_chunk_setups=2, n_setups=2)
    raw["settings"]["gain_bound"] = {**raw["settings"]["gain_bound"], "points": 3}
    for v in raw["variables"]:
        if v["name"] == "control_period":
            v["values"] = [0.001, 0.002]
    return raw


@pytest.fixture(scope="module")
def small():
    space = sp.parse_space(small_raw())
    base = base_from_config(CONFIG, space)
    return space, base, sp.sample(space, 8)


def store_text(store: StudyStore) -> dict:
    return {k: store.path(k).read_text() for k in store.keys()}


@pytest.fixture(scope="module")
def serial_store(small, tmp_path_factory):
    space, base, setups = small
    store = StudyStore(tmp_path_factory.mktemp("serial"))
    engine.run_setups(setups, base, store, scheduler=engine.SERIAL)
    return store


def test_local_cluster_equals_serial(small, serial_store, tmp_path):
    space, base, setups = small
    store = StudyStore(tmp_path / "cluster")
    records = engine.run_setups(setups, base, store, workers=2)
    assert len(store.keys()) == len(setups)
    assert store_text(store) == store_text(serial_store)
    assert records == [serial_store.read(setup_key(s, base)) for s in setups]


def test_killed_worker_loses_nothing(small, serial_store, tmp_path):
    from dask.distributed import Client, LocalCluster

    space, base, setups = small
    store = StudyStore(tmp_path / "killed")
    killed = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        pids = client.run(os.getpid)

        def kill_one():
            deadline = time.monotonic() + 60
            while not store.keys() and time.monotonic() < deadline:
                time.sleep(0.05)
            pid = next(iter(pids.values()))
            os.kill(pid, signal.SIGKILL)
            killed.append(len(store.keys()))

        killer = threading.Thread(target=kill_one)
        killer.start()
        try:
            engine.run_setups(setups, base, store, client=client)
        except Exception:          # the study may stop with the worker; what it finished must stay
            pass
        killer.join()
    assert killed, "no worker was killed"
    assert killed[0] < len(setups), "the worker was killed only after the study had finished"
    kept = store_text(store)
    assert kept, "nothing survived the killed worker"
    # the rerun resumes: it computes only what is missing, and the stored records are not touched
    missing = engine.pending(setups, base, store)
    assert len(missing) == len(setups) - len(kept)
    engine.run_setups(setups, base, store, scheduler=engine.SERIAL)
    final = store_text(store)
    assert {k: final[k] for k in kept} == kept
    assert final == store_text(serial_store)


def test_repeated_run_recomputes_nothing(small, serial_store, monkeypatch):
    space, base, setups = small

    def refuse(*args, **kwargs):
        raise AssertionError("a stored setup was recomputed")

    monkeypatch.setattr(engine, "evaluate_chunk", refuse)
    records = engine.run_setups(setups, base, serial_store, scheduler=engine.SERIAL)
    assert len(records) == len(setups)


def test_key_changes_with_setup_inputs_and_code(small, monkeypatch):
    space, base, setups = small
    key = setup_key(setups[0], base)
    assert key == setup_key(dict(setups[0]), base)
    assert key != setup_key({**setups[0], "mass": setups[0]["mass"] * (1 + 1e-9)}, base)
    other = base_from_config(CONFIG, sp.parse_space({**small_raw(), "settings": {**small_raw()["settings"],
                                                                                 "duration": 1.6}}))
    assert key != setup_key(setups[0], other)
    import frictionlib.book.ch10_study.store as store_module
    monkeypatch.setattr(store_module, "CODE_VERSION", "another")
    assert key != setup_key(setups[0], base)


def test_record_does_not_depend_on_its_chunk(small, serial_store):
    space, base, setups = small
    same = [s for s in setups if s["control_period"] == setups[0]["control_period"]]
    alone = evaluate_chunk(same[:1], base)[0]
    assert json.dumps(alone, sort_keys=True) == json.dumps(serial_store.read(setup_key(same[0], base)),
                                                           sort_keys=True)


@pytest.mark.parametrize("index, change, words", [
    (1, {"low": 6.0}, "0 < low < high"),
    (3, {"reason": ""}, "needs a reason"),
    (6, {"kind": "normal"}, "kind must be one of"),
    (0, {"book": 0.003}, "book value"),
])
def test_malformed_space_rejected_naming_the_entry(index, change, words):
    raw = copy.deepcopy(RAW)
    raw["variables"][index].update(change)
    name = RAW["variables"][index]["name"]
    with pytest.raises(ValueError, match=rf"variables\[{index}\] \('{name}'\).*{words}"):
        sp.parse_space(raw)


def test_space_needs_every_variable_and_setting():
    raw = copy.deepcopy(RAW)
    del raw["variables"][2]
    with pytest.raises(ValueError, match="missing variable.*reference_amplitude"):
        sp.parse_space(raw)
    raw = copy.deepcopy(RAW)
    del raw["settings"]["sobol_seed"]
    with pytest.raises(ValueError, match="sobol_seed"):
        sp.parse_space(raw)


def test_sample_is_seeded_and_inside_the_ranges():
    space = sp.parse_space(RAW)
    a, b = sp.sample(space, 64), sp.sample(space, 64)
    assert a == b
    for v in space.variables:
        values = [s[v.name] for s in a]
        if v.kind == "log":
            assert v.low <= min(values) and max(values) <= v.high
        else:
            assert set(values) <= set(v.values) and len(set(values)) > 1
    for s in a[:5]:
        assert space.setup(space.unit_point(s)) == s


def test_claims_follow_the_scorecard_rules(small, serial_store):
    space, base, setups = small
    record = serial_store.read(setup_key(setups[0], base))
    claims = study_claims(CONFIG, record)
    assert {"t2_ff_equal", "t3_ff", "bl_costs_max", "fig9"} <= set(claims.ids)
    q = quantities(record)
    got = verdicts(record, claims)
    for c in claims.claims:
        value, low, high = q[c["ours"]]
        ours = scorecard.Quantity(value, low, high) if np.isfinite(value) else None
        assert got[c["id"]] == scorecard.claim_verdict(c, ours, CONFIG.paper, claims.tolerance)


# ---------------------------------------------------------------------------------------------
# the validation of the study's shortcuts (frictionlib.book.ch10_study.validation)

def validation_raw(record: dict, plant: dict) -> dict:
    raw = small_raw()
    raw["settings"]["validation"] = {"seed": 3, "setups": 2, "record": record, "tuning": record, "plant": plant}
    return raw


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    """The validation of 2 setups of the small space: the 'record' variant IS the study's (no override),
    the asperity comparison on a 0.8 s record."""
    from frictionlib.book.ch10_study import validation as va

    space = sp.parse_space(validation_raw({}, {"duration": 0.8, "transient": 0.3}))
    base = base_from_config(CONFIG, space)
    setups = sp.sample(space, 8)
    folder = tmp_path_factory.mktemp("validation")
    first = engine.run_setups(setups[:1], base, StudyStore(folder), scheduler=engine.SERIAL)
    claims = study_claims(CONFIG, first[0])
    table = va.run_validation(space, base, setups, claims, folder, CONFIG.plant, scheduler=engine.SERIAL)
    return space, base, setups, claims, folder, table


def test_validation_writes_its_table_and_what_it_ran(validated):
    import pandas as pd
    from frictionlib.book.ch10_study import validation as va

    space, base, setups, claims, folder, table = validated
    stored = pd.read_csv(folder / "validation.csv")
    assert list(stored.columns) == ["claim", "comparison", "n", "agree", "agreement", "low", "high",
                                    "holds_shortcut", "holds_check"]
    assert len(stored) == 3 * len(claims.ids)
    assert set(stored["comparison"]) == {"record", "tuning", "plant"}
    assert (stored["n"] == 2).all()
    assert ((stored["low"] <= stored["agreement"]) & (stored["agreement"] <= stored["high"])).all()
    run = json.loads((folder / "validation.json").read_text())
    chosen = va.choose(len(setups), va.validation_settings(space))
    assert run["setups"] == chosen and len(set(chosen)) == 2
    assert run["plant"] == {"study": "gms", "record": "gms", "tuning": "gms", "plant_gms": "gms",
                            "plant_asperity": "asperity"}
    # four distinct computations but the unchanged 'record' variant, which is the study's own records
    assert run["keys"]["record"] == run["keys"]["study"] == [setup_key(setups[i], base) for i in chosen]
    assert len({k for name in ("study", "plant_gms", "plant_asperity") for k in run["keys"][name]}) == 6
    assert all(StudyStore(folder / va.FOLDER).has(k) for k in run["keys"]["plant_asperity"])
    assert run["settings"]["plant_asperity"]["duration"] == 0.8


def test_validation_agrees_fully_with_itself_and_resumes(validated, monkeypatch):
    from frictionlib.book.ch10_study import validation as va

    space, base, setups, claims, folder, table = validated
    same = table[table["comparison"] == "record"]
    assert (same["agreement"] == 1.0).all() and (same["agree"] == same["n"]).all()
    assert (same["holds_shortcut"] == same["holds_check"]).all()

    def refuse(*args, **kwargs):
        raise AssertionError("a stored validation record was recomputed")

    monkeypatch.setattr(engine, "evaluate_chunk", refuse)
    again = va.run_validation(space, base, setups, claims, folder, CONFIG.plant, scheduler=engine.SERIAL)
    assert again.equals(table)


def test_asperity_plant_scales_like_the_gms_plant():
    from frictionlib.friction.asperity import AsperityModel
    from frictionlib.book.ch10_study.evaluate import AsperityStudyBase, asperity_params

    space = sp.parse_space(validation_raw({}, {}))
    base = base_from_config(CONFIG, space)
    asp = AsperityStudyBase(**{f: getattr(base, f) for f in base.__dataclass_fields__}, asperity=CONFIG.plant)
    setup = {**space.book_setup(), "friction_level": 1.7, "presliding_stiffness": 0.6, "viscous": 2.0}
    one = AsperityModel(asperity_params(space.book_setup(), asp))
    scaled_params = asperity_params(setup, asp)
    scaled = AsperityModel(scaled_params)
    assert np.allclose(scaled.virgin_static_force(), 1.7 * one.virgin_static_force(), rtol=1e-12)
    assert np.allclose(scaled.virgin_stiffness(), 0.6 * one.virgin_stiffness(), rtol=1e-12)
    assert scaled_params.sigma2 == pytest.approx(2.0 * CONFIG.plant.sigma2)
    assert asperity_params(space.book_setup(), asp) == CONFIG.plant


def test_validation_settings_do_not_change_the_study_records():
    a = base_from_config(CONFIG, sp.parse_space(validation_raw({}, {})))
    b = base_from_config(CONFIG, sp.parse_space(validation_raw({"duration": 10.0}, {"duration": 0.5})))
    setup = sp.sample(sp.parse_space(small_raw()), 1)[0]
    assert setup_key(setup, a) == setup_key(setup, b) == setup_key(setup, base_from_config(
        CONFIG, sp.parse_space(small_raw())))


@pytest.mark.parametrize("change, words", [
    ({"setups": 0}, r"settings\.validation\.setups: must be an integer in \[1, the design's"),
    ({"seed": -1}, r"settings\.validation\.seed: must be a non-negative integer"),
    ({"record": {"duration": -3.0}}, r"settings\.validation\.record\.duration: must be a positive number"),
    ({"plant": {"duration": 0.2, "transient": 0.5}}, r"settings\.validation\.plant: transient .* shorter"),
    ({"record": {"tuning_seeds": []}}, r"settings\.validation\.record\.tuning_seeds: must be a non-empty"),
    ({"plant": {"mass": 2.0}}, r"settings\.validation\.plant: unknown key\(s\) \['mass'\]"),
    ({"extra": 1}, r"settings\.validation has unknown entries \['extra'\]"),
])
def test_bad_validation_settings_rejected_naming_the_entry(change, words):
    from frictionlib.book.ch10_study import validation as va

    raw = validation_raw({}, {})
    raw["settings"]["validation"].update(change)
    with pytest.raises(ValueError, match=words):
        va.validation_settings(sp.parse_space(raw))
    raw = validation_raw({}, {})
    del raw["settings"]["validation"]["plant"]
    with pytest.raises(ValueError, match=r"settings\.validation lacks \['plant'\]"):
        va.validation_settings(sp.parse_space(raw))


def test_the_live_check_says_what_each_setup_is_not_its_record_hash():
    from frictionlib.book.ch10_study import report

    live = report.live_check(CONFIG, CONFIG.study, count=1)
    assert list(live.columns) == ["setup", "control_period", "mass", "reference_amplitude",
                                  "largest_difference"]
    row = live.iloc[0]
    setups = report.design(sp.space_from_config(CONFIG), report.read_manifest(CONFIG.study)["sobol_base"]).setups
    setup = setups[int(live.loc[0, "setup"])]
    assert (row.mass, row.reference_amplitude, row.control_period) == \
        (setup["mass"], setup["reference_amplitude"], setup["control_period"])
    assert row.largest_difference == 0.0  # the stored record is what the code computes here


# ---------------------------------------------------------------------------------------------
# the rebuilt study (issue 20): verdicts on constructed intervals, no admissible gain, the inverse search

def test_the_study_verdicts_on_constructed_intervals_and_their_shares():
    """An equivalence claim and a threshold claim, each on an interval inside, outside and across its
    boundary; the shares count only 'reproduces' as holding, and report the undecided and no-number shares."""
    import pandas as pd
    from frictionlib.book.ch10_study.analysis import shares
    from frictionlib.book.ch10_study.claims import Claims
    from frictionlib.verdicts import DOES_NOT, REPRODUCES, UNDECIDED

    spec = CONFIG.section("scorecard")
    chosen = {c["id"]: c for c in spec["claims"] if c["id"] in ("t2_smc_rms", "t3_ff_sensitive")}
    claims = Claims(tuple(chosen.values()), dict(CONFIG.paper), float(spec["tolerance"]))
    paper = scorecard.paper_value(CONFIG.paper, chosen["t2_smc_rms"]["paper"]) * 1e-3      # mm -> m
    cases = {"t2_smc_rms": [(paper, 0.9 * paper, 1.1 * paper), (2 * paper, 1.8 * paper, 2.2 * paper),
                            (paper, 0.5 * paper, 1.5 * paper)],
             "t3_ff_sensitive": [(2.7, 2.5, 3.0), (1.3, 1.1, 1.5), (2.0, 1.5, 2.5)]}
    expected = [REPRODUCES, DOES_NOT, UNDECIDED]
    table = {}
    for cid, intervals in cases.items():
        got = [scorecard.claim_verdict(chosen[cid], scorecard.Quantity(*q), claims.paper, claims.tolerance)
               for q in intervals]
        assert got == expected, cid
        got.append(scorecard.claim_verdict(chosen[cid], None, claims.paper, claims.tolerance))
        assert got[-1] == ""                     # no number (no admissible gain, or a diverged loop)
        table[f"verdict.{cid}"] = got
        table[f"holds.{cid}"] = [v == REPRODUCES for v in got]
    table = pd.DataFrame({**table, "row": [0, 1, 2, 3]})
    share = shares(table, claims).set_index("claim")
    for cid in cases:
        assert share.loc[cid, "share"] == 0.25 and share.loc[cid, "holds"] == 1
        assert share.loc[cid, "undecided"] == 0.25 and share.loc[cid, "no_number"] == 0.25
        assert share.loc[cid, "low"] <= 0.25 <= share.loc[cid, "high"]


def test_a_setup_with_no_admissible_gain_is_reported_not_clipped(small):
    """Without viscous damping the sampled P loop of a mass is unstable at every gain: no grid, no tuned gain,
    P and P+FF measures NaN (every claim on them has no number), the SMC still evaluated; the bounds table
    counts it as 'no gain', never as a gain at the grid's end."""
    import dataclasses
    import pandas as pd
    from frictionlib.book.ch10_study.analysis import bounds, paper_targets, setup_table, shares
    from frictionlib.book.ch10_study.evaluate import gain_bound_of, gain_grid

    space, base, setups = small
    undamped = dataclasses.replace(base, gms=dataclasses.replace(base.gms, sigma2=0.0))
    setup = {**space.book_setup(), "control_period": 0.001}
    assert gain_bound_of(setup, undamped) == 0.0 and gain_grid(undamped, setup).size == 0
    assert gain_bound_of(setup, base) > 0 and gain_grid(base, setup).size == 3
    record = evaluate_chunk([setup], undamped)[0]
    for scheme in ("P", "P+FF"):
        assert not record["tuned"][f"{scheme}.admissible"] and record["tuned"][f"{scheme}.grid_index"] == -1
        assert np.isnan(record["tuned"][scheme])
    assert all(np.isnan(record["runs"][name]["rms"]).all() for name in ("P", "P+FF", "P+FF.noisy"))
    assert np.isfinite(record["runs"]["SMC"]["rms"]).all()
    claims = study_claims(CONFIG, record)
    got = verdicts(record, claims)
    assert got["t2_p_rms"] == got["t2_ff_equal"] == got["fig7"] == got["smc_robust"] == ""
    assert got["t2_smc_rms"] != ""
    table = setup_table([setup], [record], claims, space, paper_targets(CONFIG.paper))
    cell = bounds(table, 3).set_index(["scheme", "control_period"])
    assert cell.loc[("P", "all"), "no_gain"] == 1.0
    assert cell.loc[("P", "all"), "at_bound"] == cell.loc[("P", "all"), "at_low_end"] == 0.0
    share = shares(pd.concat([table], ignore_index=True), claims).set_index("claim")
    assert share.loc["t2_p_rms", "no_number"] == 1.0 and share.loc["t2_p_rms", "share"] == 0.0


def test_tuned_gains_respect_the_linear_bound_and_the_force_its_limit(small, serial_store):
    from frictionlib.stability import zoh_model

    space, base, setups = small
    margin = base.settings["gain_bound"]["gain_margin"]
    for s in setups:
        t = serial_store.read(setup_key(s, base))["tuned"]
        for scheme in ("P", "P+FF"):
            if t[f"{scheme}.admissible"]:
                assert t[scheme] <= t["bound"] * (1 + 1e-12)
                z = zoh_model(s["mass"], base.gms.sigma2 * s["viscous"], s["control_period"])
                closed = np.asarray(z.A) - np.asarray(z.B) @ np.array([[margin * t[scheme], 0.0]])
                assert np.abs(np.linalg.eigvals(closed)).max() < 1.0


def tiny_raw() -> dict:
    raw = small_raw()
    raw["settings"]["inverse"] = {
        "seed": 5, "popsize": 1, "maxiter": 1, "tolerance": 0.3, "candidates": 2,
        "spread_seeds": [{"evaluation_seeds": [3, 4], "disturbance_seeds": [70103, 70104]}],
        "protocol": {"duration": 1.6, "transient": 0.4, "tuning_seeds": [1, 2], "evaluation_seeds": [1, 2, 3],
                     "disturbance_seeds": [70101, 70102, 70103]}}
    raw["settings"]["validation"] = {"seed": 3, "setups": 2, "record": {"duration": 2.4},
                                     "tuning": {"duration": 2.4, "tuning_seeds": [1, 2]}, "plant": {}}
    return raw


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    """The whole study (design, inverse search and its re-evaluations, validation) on a tiny space, serial."""
    from frictionlib.book.ch10_study import report

    space = sp.parse_space(tiny_raw())
    folder = tmp_path_factory.mktemp("tiny_study")
    mp = pytest.MonkeyPatch()
    mp.setattr(report, "space_from_config", lambda config: space)
    try:
        manifest = report.run_study(CONFIG, folder, scheduler=engine.SERIAL)
        yield space, folder, manifest, mp
    finally:
        mp.undo()


def test_inverse_candidates_are_re_evaluated_on_the_full_protocol(tiny_study):
    """Each top candidate's full-protocol objective is that of its record on the asperity plant with the
    protocol's record, tuning seeds and references, stored in the inverse store; the seed-set spread is
    the objective on the other references."""
    from frictionlib.book.ch10_study import inverse as iv
    from frictionlib.book.ch10_study.analysis import inverse_objective, paper_targets
    from frictionlib.book.ch10_study.evaluate import AsperityStudyBase

    space, folder, manifest, _ = tiny_study
    assert manifest["n_setups"] == 2 * (space.dimension + 2) and manifest["sobol_base"] == 2
    product = json.loads((folder / "inverse.json").read_text())
    assert product["evaluations"] == 2 * product["population"] == 2 * space.dimension
    assert len(product["candidates"]) == 2
    base = base_from_config(CONFIG, space)
    spread, full = iv.protocol_bases(base, space.settings["inverse"], CONFIG.plant)
    assert isinstance(full, AsperityStudyBase) and full.settings["duration"] == 1.6
    assert full.settings["evaluation_seeds"] == [1, 2, 3] and full.settings["tuning_seeds"] == [1, 2]
    targets = paper_targets(CONFIG.paper)
    own = StudyStore(folder / iv.FOLDER)
    objectives = [c["objective"] for c in product["candidates"]]
    assert objectives == sorted(objectives) and product["best_search_objective"] == objectives[0]
    for c in product["candidates"]:
        record = own.read(setup_key(c["setup"], full))
        assert len(record["runs"]["SMC"]["rms"]) == 3
        assert c["objective_full"] == inverse_objective(record, targets)
        other = inverse_objective(own.read(setup_key(c["setup"], spread[0])), targets)
        assert c["objective_seed_sets"] == [c["objective"], other]
        assert c["objective"] == inverse_objective(StudyStore(folder).read(c["key"]), targets)
    best = product["candidates"][product["best_full"]]["objective_full"]
    assert best == min(c["objective_full"] for c in product["candidates"])


def test_tiny_study_products_and_a_rerun_computes_nothing(tiny_study):
    import pandas as pd
    from frictionlib.book.ch10_study import report

    space, folder, manifest, mp = tiny_study
    card = pd.read_csv(folder / "scorecard_study.csv").set_index("quantity")
    for cid in manifest["claims"]:
        assert {f"share.{cid}", f"undecided.{cid}", f"agreement.{cid}"} <= set(card.index)
    sens = pd.read_csv(folder / "sensitivity.csv")
    assert len(sens) == len(manifest["claims"]) * space.dimension
    assert {"first", "total", "total_low", "total_high"} <= set(sens.columns)
    assert set(pd.read_csv(folder / "validation.csv")["comparison"]) == {"record", "tuning", "plant"}
    before = {p.name: p.read_text() for p in folder.glob("*.*")}

    def refuse(*args, **kwargs):
        raise AssertionError("a stored setup was recomputed")

    mp.setattr(engine, "evaluate_chunk", refuse)
    report.run_study(CONFIG, folder, scheduler=engine.SERIAL)
    assert {p.name: p.read_text() for p in folder.glob("*.*")} == before
    for name, frame in report.rebuild_tables(CONFIG, folder).items():
        path = folder / f"rebuilt_{name}"
        frame.to_csv(path, index=False)
        pd.testing.assert_frame_equal(pd.read_csv(path), pd.read_csv(folder / name), check_dtype=False)


def test_the_share_column_flags_a_claim_the_validation_seldom_confirms():
    from frictionlib.book.scorecard_page import AGREEMENT_FLAG, _share_text

    row = {"share": 0.5, "share_low": 0.4, "share_high": 0.6, "undecided": 0.1}
    assert "validation" not in _share_text({**row, "agreement": AGREEMENT_FLAG})
    assert "validation" not in _share_text(row)
    assert "(validation agrees in only 85\u00a0%)" in _share_text({**row, "agreement": 0.85})

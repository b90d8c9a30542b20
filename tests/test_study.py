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
from frictionlib.book.ch10_study.analysis import first_order
from frictionlib.book.ch10_study.claims import study_claims, verdicts
from frictionlib.book.ch10_study.evaluate import base_from_config, evaluate_chunk, quantities
from frictionlib.book.ch10_study.store import StudyStore, setup_key

CONFIG = BookConfig.load()
RAW = sp.with_book_values(CONFIG.section("study_space"), CONFIG)


def small_raw() -> dict:
    raw = copy.deepcopy(RAW)
    raw["settings"].update(duration=1.2, transient=0.4, gain_grid_points=5, gain_grid_low=0.004,
                           tuning_seeds=[1], evaluation_seeds=[1, 2], disturbance_seeds=[70101, 70102],
                           max_chunk_setups=2)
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


def test_first_order_index_finds_the_deciding_variable():
    rng = np.random.default_rng(5)
    u = rng.random((2000, 2))
    y = (u[:, 0] > 0.5).astype(float)
    groups = np.minimum((u * 8).astype(int), 7)
    assert first_order(y, groups[:, 0]) > 0.95
    assert first_order(y, groups[:, 1]) < 0.02


# ---------------------------------------------------------------------------------------------
# the validation of the study's shortcuts (frictionlib.book.ch10_study.validation)

def validation_raw(record: dict, plant: dict) -> dict:
    raw = small_raw()
    raw["settings"]["validation"] = {"seed": 3, "setups": 2, "record": record, "plant": plant}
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
    assert len(stored) == 2 * len(claims.ids)
    assert set(stored["comparison"]) == {"record", "plant"}
    assert (stored["n"] == 2).all()
    assert ((stored["low"] <= stored["agreement"]) & (stored["agreement"] <= stored["high"])).all()
    run = json.loads((folder / "validation.json").read_text())
    chosen = va.choose(len(setups), va.validation_settings(space))
    assert run["setups"] == chosen and len(set(chosen)) == 2
    assert run["plant"] == {"study": "gms", "record": "gms", "plant_gms": "gms", "plant_asperity": "asperity"}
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
    ({"setups": 0}, r"settings\.validation\.setups: must be an integer in \[1, n_setups"),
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
    setups = sp.sample(sp.space_from_config(CONFIG), report.read_manifest(CONFIG.study)["n_setups"])
    setup = setups[int(live.loc[0, "setup"])]
    assert (row.mass, row.reference_amplitude, row.control_period) == \
        (setup["mass"], setup["reference_amplitude"], setup["control_period"])
    assert row.largest_difference == 0.0  # the stored record is what the code computes here

"""The study of plausible setups (frictionlib.study): engines agree, a killed worker loses nothing, the store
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

from frictionlib import scorecard
from frictionlib.config import BookConfig
from frictionlib.study import engine, space as sp
from frictionlib.study.analysis import first_order
from frictionlib.study.claims import study_claims, verdicts
from frictionlib.study.evaluate import base_from_config, evaluate_chunk, quantities
from frictionlib.study.store import StudyStore, setup_key

CONFIG = BookConfig.load()
RAW = json.loads((CONFIG.inputs / "study_space.json").read_text())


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
    import frictionlib.study.store as store_module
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

"""The stored products and the input files are proven in CI, not only regenerated (issue 23).

- the study's tables are rebuilt from its records with the current inputs and must equal the stored ones
  (a value edited in study.csv or shares.csv, a changed paper number, a record edited by hand fail here);
- the study's manifest names the inputs its tables read (the paper's numbers, the scorecard's claims);
- every key of every input file is read by some code (a dead input presented as a setting fails here);
- the paper's numbers are validated at load time by the parameter sets' own mechanism.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from configs import copied_config
from frictionlib.book import paper as paper_module
from frictionlib.book.ch10_study import report
from frictionlib.book.ch10_study.store import read_manifest
from frictionlib.book.config import BookConfig
from frictionlib.book.results import ResultStore
from frictionlib.params import PACKAGE_DATA

CONFIG = BookConfig.load()
ROOT = Path(__file__).parents[1]
#: the code that may read an input: the library, the book and the tests (a test fixture such as
#: synthetic_tribometer.json is read by tests only); this file itself is left out
SOURCES = "\n".join(p.read_text() for p in sorted([*ROOT.joinpath("frictionlib").rglob("*.py"),
                                                   *ROOT.joinpath("tests").glob("*.py")])
                     if p.name != Path(__file__).name)


def _frames_equal(stored: pd.DataFrame, built: pd.DataFrame, name: str) -> list[str]:
    problems = []
    if list(stored.columns) != list(built.columns) or len(stored) != len(built):
        return [f"{name}: columns or rows differ"]
    for col in stored.columns:
        a, b = stored[col], built[col]
        if pd.api.types.is_numeric_dtype(a) and pd.api.types.is_numeric_dtype(b):
            x, y = a.to_numpy(float), b.to_numpy(float)
            # the stored CSV holds repr floats (17 digits): bit for bit on this platform, 1e-12 across CPUs
            same = np.isclose(x, y, rtol=1e-12, atol=0.0, equal_nan=True)
            if not same.all():
                i = int(np.flatnonzero(~same)[0])
                problems.append(f"{name}: column {col!r} row {i}: stored {x[i]!r}, rebuilt {y[i]!r}")
        elif not (a.fillna("").astype(str).to_numpy() == b.fillna("").astype(str).to_numpy()).all():
            problems.append(f"{name}: column {col!r} differs")
    return problems


def test_the_stored_study_tables_are_what_its_records_and_the_inputs_give():
    built = report.rebuild_tables(CONFIG, CONFIG.study)
    problems = []
    for name, frame in built.items():
        stored = pd.read_csv(CONFIG.study / name)
        problems += _frames_equal(stored, pd.read_csv(_roundtrip(frame)), name)
    assert not problems, "the stored study is stale or edited (run `make study`):\n" + "\n".join(problems)


def _roundtrip(frame: pd.DataFrame):
    import io
    text = io.StringIO()
    frame.to_csv(text, index=False)
    text.seek(0)
    return text


def test_the_study_manifest_names_the_inputs_its_tables_read():
    manifest = read_manifest(CONFIG.study)
    assert manifest["inputs"] == report.inputs_digest(CONFIG), \
        "paper_results.json or scorecard.json changed since the study's tables were built: run `make study`"


def test_a_changed_paper_number_changes_the_study_inputs(tmp_path):
    def edit(stem, d):
        if stem == "paper_results":
            d["table2"]["P"]["rms_error_mm"] *= 1.5
        return d
    changed = copied_config(tmp_path, edit)
    assert report.inputs_digest(changed) != report.inputs_digest(CONFIG)


def _keys(d, prefix=""):
    if isinstance(d, dict):
        for k, v in d.items():
            if k == "description":
                continue
            yield prefix + k, k
            if isinstance(v, dict):
                yield from _keys(v, prefix + k + ".")
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                for x in v:
                    yield from _keys(x, prefix + k + "[].")


def _read_by_code(key: str) -> bool:
    """A key is read if the library or the book names it: as a string, an attribute or a dataclass field."""
    if re.fullmatch(r"\d+(\.\d+)?", key):      # a row named by a number (e.g. a frequency): data, not a key
        return True
    pattern = re.compile(r"""["']%s["']|\b%s\b\s*[:=]|\.%s\b""" % ((re.escape(key),) * 3))
    return bool(pattern.search(SOURCES))


@pytest.mark.parametrize("path", sorted(PACKAGE_DATA.glob("*.json")), ids=lambda p: p.name)
def test_every_key_of_every_input_file_is_read_by_some_code(path):
    d = json.loads(path.read_text())
    unread = sorted({full for full, key in _keys(d) if not _read_by_code(key)})
    assert not unread, f"{path.name}: keys no code reads (a dead input): {unread}"


def test_the_dead_input_check_finds_a_dead_key():
    assert not _read_by_code("a_setting_nothing_reads_xyz")
    assert _read_by_code("control_period") and _read_by_code("disturbance_fraction")


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["table2"]["P"].update(rms_error_mm=-0.061), r"table2.*'P'.*rms_error_mm must be > 0"),
    (lambda d: d["table2"]["SMC"].update(max_error_mm=float("nan")), r"max_error_mm"),
    (lambda d: d["table3"].pop("SMC"), r"table3 must hold the rows .*missing \['SMC'\]"),
    (lambda d: d["table2"]["P+FF"].update(max_error_mm=0.001), r"at least rms_error_mm"),
    (lambda d: d["figure9"].update(boundary_layer_thickness_mm=0), r"figure9.*boundary_layer_thickness_mm"),
    (lambda d: d.update(table4={}), r"unknown table"),
    (lambda d: d["table2"]["P"].update(rms_error_mm=True), r"rms_error_mm"),
])
def test_the_paper_numbers_are_validated_at_load(tmp_path, edit, match):
    def change(stem, d):
        if stem == "paper_results":
            edit(d)
        return d
    with pytest.raises((ValueError, TypeError), match=match):
        copied_config(tmp_path, change)


def test_the_paper_numbers_load_unchanged():
    raw = json.loads((PACKAGE_DATA / "paper_results.json").read_text())
    checked = paper_module.validate_paper(raw)
    assert checked["table2"]["P"]["rms_error_mm"] == raw["table2"]["P"]["rms_error_mm"]
    with pytest.raises(TypeError):
        checked["table2"] = {}


@pytest.mark.parametrize("call, match", [
    (lambda: ResultStore(None), "folder must be a folder path"),
    (lambda: ResultStore(""), "folder must be a folder path"),
    (lambda: BookConfig.load(42), "inputs must be a folder"),
    (lambda: BookConfig.load(results=3.5), "results must be a folder"),
])
def test_folders_given_as_something_else_are_refused_naming_the_argument(call, match):
    with pytest.raises(TypeError, match=match):
        call()


def test_compare_with_a_missing_folder_says_so(tmp_path, capsys):
    from frictionlib.book import pipeline

    with pytest.raises(SystemExit):
        pipeline.main(["--compare", str(tmp_path / "nonexistent")])
    assert "no such folder" in capsys.readouterr().err
    with pytest.raises(FileNotFoundError, match="does not exist"):
        pipeline.compare(tmp_path / "nonexistent", tmp_path)


def _stale(study_folder) -> list[str]:
    config = BookConfig.load(study=study_folder)
    problems = []
    for name, frame in report.rebuild_tables(config, study_folder).items():
        problems += _frames_equal(pd.read_csv(study_folder / name), pd.read_csv(_roundtrip(frame)), name)
    return problems


@pytest.mark.parametrize("mutation", ["record x10", "tuned gain x3 in study.csv", "mass x1.5 in study.csv"])
def test_the_study_check_fails_on_an_edited_store(tmp_path, mutation):
    import shutil

    folder = tmp_path / "study"
    shutil.copytree(CONFIG.study, folder, ignore=shutil.ignore_patterns("validation"))
    if mutation == "record x10":
        key = read_manifest(folder)["keys"][3]
        path = folder / "records" / f"{key}.json"
        d = json.loads(path.read_text())
        d["record"]["runs"]["SMC"]["rms"][0] *= 10
        path.write_text(json.dumps(d))
    else:
        table = pd.read_csv(folder / "study.csv")
        column = "tuned_P+FF" if "tuned" in mutation else "mass"
        table.loc[5, column] *= 3 if "tuned" in mutation else 1.5
        table.to_csv(folder / "study.csv", index=False)
    assert _stale(folder)

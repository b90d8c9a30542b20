"""The scorecard's rules, the paper's numbers it quotes, and the table it builds."""
import json
import math
import shutil

import numpy as np
import pytest

import book
from frictionlib.book import scorecard
from frictionlib.book.config import BookConfig
from frictionlib.params import PACKAGE_DATA
from frictionlib.book.results import ResultStore
from frictionlib.book.scorecard import Quantity, fill, paper_value, quantity_table, verdict

T = 0.3


@pytest.mark.parametrize("rule, ours, paper, expected", [
    ("check", Quantity(1.0), math.nan, "reproduces"),
    ("check", Quantity(0.0), math.nan, "does not"),
    ("value", Quantity(0.9, 0.8, 1.0), 1.4, "partly"),         # outside interval and tolerance, within 2x
    ("value", Quantity(0.9, 0.8, 1.3), 1.25, "reproduces"),    # paper inside our interval
    ("value", Quantity(1.1), 1.0, "reproduces"),               # within the tolerance
    ("value", Quantity(5.0), 1.0, "does not"),
    ("ordering", Quantity(4.0, 3.5, 4.5), 4.4, "reproduces"),
    ("ordering", Quantity(11.0, 10.0, 12.0), 4.4, "partly"),   # ordering holds, ratio does not
    ("ordering", Quantity(1.2, 0.9, 1.5), 4.4, "does not"),    # interval reaches 1, paper's ratio far outside
    ("ordering", Quantity(1.2, 0.9, 1.5), 1.4, "partly"),      # interval reaches 1, paper's ratio inside it
    ("ordering", Quantity(0.8, 0.7, 0.9), 4.4, "does not"),
    ("below_one", Quantity(0.5, 0.4, 0.6), math.nan, "reproduces"),
    ("below_one", Quantity(0.9, 0.8, 1.1), math.nan, "partly"),
    ("below_one", Quantity(1.2), math.nan, "does not"),
])
def test_verdict_rules(rule, ours, paper, expected):
    assert verdict(rule, ours, paper, T) == expected


def test_verdict_errors():
    assert verdict("value", None, 1.0, T) == ""
    with pytest.raises(ValueError, match="rule"):
        verdict("majority", Quantity(1.0), 1.0, T)
    with pytest.raises(ValueError, match="check must be 0 or 1"):
        verdict("check", Quantity(0.5), math.nan, T)
    with pytest.raises(ValueError, match="paper's number"):
        verdict("value", Quantity(1.0), math.nan, T)


def test_paper_values_come_from_paper_results():
    paper = BookConfig.load().paper
    assert paper_value(paper, "table2.P.rms_error_mm") == paper["table2"]["P"]["rms_error_mm"]
    ratio = paper_value(paper, {"ratio": ["table2.P.rms_error_mm", "table2.SMC.rms_error_mm"]})
    assert ratio == pytest.approx(paper["table2"]["P"]["rms_error_mm"] / paper["table2"]["SMC"]["rms_error_mm"])
    assert math.isnan(paper_value(paper, None))
    assert paper_value(paper, {"stated": 0.5, "text": "square root"}) == 0.5
    with pytest.raises(KeyError, match="no 'table9"):
        paper_value(paper, "table9.P")
    with pytest.raises(ValueError, match="must be a number"):
        paper_value(paper, ["x"])


def test_every_claim_is_well_formed():
    config = BookConfig.load()
    spec = config.section("scorecard")
    ids = [c["id"] for c in spec["claims"]]
    assert len(ids) == len(set(ids))
    for c in spec["claims"]:
        assert c["rule"] in scorecard.RULES
        paper_value(config.paper, c["paper"])       # resolves
        if c["rule"] in ("value", "ordering"):
            assert math.isfinite(paper_value(config.paper, c["paper"])), c["id"]


def test_fill_formats_and_refuses_unknown_names():
    q = {"table2.ratio.P/SMC.rms": Quantity(11.234)}
    assert fill("ratio {table2.ratio.P/SMC.rms:.2g}", q) == "ratio 11"
    with pytest.raises(KeyError, match="nope"):
        fill("{nope}", q)


def test_build_from_a_results_folder(tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for p in PACKAGE_DATA.glob("*.json"):
        shutil.copy(p, inputs / p.name)
    spec = json.loads((inputs / "scorecard.json").read_text())
    spec["claims"] = [c for c in spec["claims"] if c["id"] in ("t2_p_rms", "fig1", "t2_p_worst")]
    next(c for c in spec["claims"] if c["id"] == "t2_p_rms")["mechanism"] = "P over SMC is {table2.ratio.P/SMC.rms:.2g}"
    (inputs / "scorecard.json").write_text(json.dumps(spec))
    config = BookConfig.load(inputs, tmp_path / "results")
    store = ResultStore(tmp_path / "results")
    store.write_csv("scorecard_ch3.csv", quantity_table([
        ("table2.P.rms", 4.1e-5, 4.0e-5, 4.2e-5), ("table2.ratio.P/SMC.rms", 11.0, 10.5, 11.5)]))
    store.write_csv("scorecard_ch1.csv", quantity_table([("fig1.law_check", 1.0)]))
    store.write_csv("scorecard_real.csv", quantity_table([("real.table2.P.rms", 6.0e-5, 5.5e-5, 6.5e-5)]))
    # the study's shares come from the table the claims file names (an explicit input), not from the store
    with pytest.raises(FileNotFoundError, match="scorecard_study.csv does not exist"):
        scorecard.build(config)
    (inputs / "study").mkdir()
    quantity_table([("share.t2_p_rms", 0.25, 0.2, 0.3)]).to_csv(inputs / "study" / spec["study_table"], index=False)
    table = scorecard.build(config).set_index("id")
    assert table.loc["t2_p_rms", "share"] == pytest.approx(0.25)
    assert table.loc["t2_p_rms", ["share_low", "share_high"]].tolist() == pytest.approx([0.2, 0.3])
    assert np.isnan(table.loc["fig1", "share"])
    assert table.loc["t2_p_rms", "ours"] == pytest.approx(0.041)        # mm
    assert table.loc["t2_p_rms", "verdict"] == "partly"
    assert table.loc["t2_p_rms", "real"] == pytest.approx(0.060)
    assert table.loc["t2_p_rms", "real_verdict"] == "reproduces"
    assert table.loc["t2_p_worst", "verdict"] == "partly"
    assert table.loc["fig1", "verdict"] == "reproduces"
    by_claim = {c["id"]: c for c in spec["claims"]}
    assert by_claim["t2_p_rms"]["section"] == table.loc["t2_p_rms", "section"]
    assert scorecard.summary(table.reset_index()) == {"reproduces": 1, "partly": 2, "does not": 0,
                                                      "not evaluated": 0}
    # a quantity listed twice is refused
    store.write_csv("scorecard_dup.csv", quantity_table([("fig1.law_check", 1.0)]))
    with pytest.raises(ValueError, match="also in another"):
        scorecard.build(config)


def test_quantity_table_refuses_bad_rows():
    with pytest.raises(ValueError, match="finite"):
        quantity_table([("x", math.nan)])
    with pytest.raises(ValueError, match="name"):
        quantity_table([("", 1.0)])


def test_every_claims_section_is_a_label_of_a_chapter():
    labels = {name: book.section_labels(book.load(book.notebook_path(name))) for name in book.chapter_names()}
    everywhere = set().union(*labels.values())
    assert "sec-table2" in labels["03_smc_tuning"]          # the collector reads the labels it should
    missing = {c["id"]: c["section"] for c in BookConfig.load().section("scorecard")["claims"]
               if c["section"] not in everywhere}
    assert not missing, f"claims whose evidence section is no label of any chapter: {missing}"


def test_the_label_collector_sees_only_label_lines():
    nb = {"cells": [{"cell_type": "markdown", "source": ["(sec-a)=\n", "# A\n", "text (sec-b)= inline\n"]},
                    {"cell_type": "code", "source": "(sec-c)=\n", "outputs": []}]}
    assert book.section_labels(nb) == {"sec-a"}


def test_the_reader_tables_fit_the_claims_and_say_what_is_missing():
    config = BookConfig.load()
    table = scorecard.build(config)
    tables = scorecard.reader_tables(table)
    assert len(tables["verdicts"]) == len(tables["why"]) == len(table)
    assert all(e == f"{{ref}}`{s}`" for e, s in zip(tables["why"]["Evidence"], table["section"]))
    # neither the real plant nor the study yet: one row that names the chapters that provide them
    bare = table.assign(real=math.nan, real_verdict="", share=math.nan, share_low=math.nan, share_high=math.nan)
    beyond = scorecard.reader_tables(bare)["beyond"]
    assert len(beyond) == 1 and "chapter 9" in beyond.iloc[0, 1] and "chapter 10" in beyond.iloc[0, 2]
    # the real plant only: its rows, and the study's column still says where it comes from
    one = bare.copy()
    one.loc[one["id"] == "t2_p_rms", ["real", "real_verdict"]] = [0.05, "reproduces"]
    beyond = scorecard.reader_tables(one)["beyond"]
    assert list(beyond["Claim"]) == list(one.loc[one["id"] == "t2_p_rms", "claim"])
    assert beyond["Real friction"].iloc[0] == "0.05 mm" and beyond["Verdict there"].iloc[0] == "reproduces"
    assert "chapter 10" in beyond["Plausible setups where it holds"].iloc[0]
    one.loc[one["id"] == "t2_p_rms", ["share", "share_low", "share_high"]] = [0.8, 0.7, 0.9]
    beyond = scorecard.reader_tables(one)["beyond"]
    assert beyond["Plausible setups where it holds"].iloc[0] == "80 % [70, 90]"


def test_an_interval_shows_the_digits_that_tell_its_bounds_apart():
    assert scorecard._interval_text(0.040689, 0.041153) == "[0.0407, 0.0412]"
    assert scorecard._interval_text(10.5, 12.4) == "[10, 12]"

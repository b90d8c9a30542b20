"""The scorecard's rules, the paper's numbers it quotes, and the table it builds."""
import json
import math
import re
import shutil

import numpy as np
import pandas as pd
import pytest

import book
from frictionlib.book import scorecard
from frictionlib.book import scorecard_page as page
from frictionlib.book.config import BookConfig
from frictionlib.params import PACKAGE_DATA
from frictionlib.book.results import ResultStore
from frictionlib.book.scorecard import Quantity, fill, paper_value, quantity_table, verdict

T = 0.3


R, N, U = "reproduces", "does not reproduce", "undecided"


@pytest.mark.parametrize("rule, ours, paper, threshold, expected", [
    ("check", Quantity(1.0), math.nan, None, R),
    ("check", Quantity(0.0), math.nan, None, N),
    ("equivalent", Quantity(1.0, 0.9, 1.1), 1.0, None, R),         # inside the band [0.7, 1.3]
    ("equivalent", Quantity(1.0, 0.6, 1.1), 1.0, None, U),         # straddles the band's edge
    ("equivalent", Quantity(5.0, 4.5, 5.5), 1.0, None, N),         # wholly outside
    ("equivalent", Quantity(1.1), 1.0, None, R),                   # an exact value within the tolerance
    ("above", Quantity(11.0, 10.0, 12.0), 4.4, 1.0, R),            # the ordering holds over the interval
    ("above", Quantity(1.2, 0.9, 1.5), 4.4, 1.0, U),               # the interval reaches 1
    ("above", Quantity(0.8, 0.7, 0.9), 4.4, 1.0, N),
    ("below", Quantity(0.5, 0.4, 0.6), math.nan, 1.0, R),
    ("below", Quantity(0.9, 0.8, 1.1), math.nan, 1.0, U),
    ("below", Quantity(1.2), math.nan, 1.0, N),
])
def test_verdict_rules(rule, ours, paper, threshold, expected):
    assert verdict(rule, ours, paper, T, threshold) == expected


def test_verdict_errors():
    assert verdict("equivalent", None, 1.0, T) == ""
    with pytest.raises(ValueError, match="rule"):
        verdict("majority", Quantity(1.0), 1.0, T)
    with pytest.raises(ValueError, match="0 or 1"):
        verdict("check", Quantity(0.5), math.nan, T)
    with pytest.raises(ValueError, match="paper's number"):
        verdict("equivalent", Quantity(1.0), math.nan, T)
    with pytest.raises(ValueError, match="threshold"):
        verdict("above", Quantity(1.0), math.nan, T)


def test_claims_file_checks_name_the_claim():
    good = {"id": "x", "rule": "above", "kind": "qualitative", "threshold": 1.0, "reads": "a sentence"}
    scorecard.check_claims([good])
    for bad, match in ((dict(threshold=None), "threshold"), (dict(reads=""), "reads"), (dict(kind="vibes"), "kind"),
                       (dict(rule="check"), "picture"), (dict(rule="value"), "rule")):
        with pytest.raises(ValueError, match=match):
            scorecard.check_claims([good | bad])
    with pytest.raises(ValueError, match="unique id"):
        scorecard.check_claims([good, good])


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
        if c["rule"] == "equivalent":
            assert math.isfinite(paper_value(config.paper, c["paper"])), c["id"]
    scorecard.check_claims(spec["claims"])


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
    assert table.loc["t2_p_rms", "verdict"] == N                   # 0.041 [0.040, 0.042] against 0.061 +- 30 %
    assert table.loc["t2_p_rms", "real"] == pytest.approx(0.060)
    assert table.loc["t2_p_rms", "real_verdict"] == R
    assert table.loc["t2_p_worst", "verdict"] == R                 # 11 [10.5, 11.5] above 1
    assert table.loc["fig1", "verdict"] == "reproduces"
    by_claim = {c["id"]: c for c in spec["claims"]}
    assert by_claim["t2_p_rms"]["section"] == table.loc["t2_p_rms", "section"]
    assert scorecard.summary(table.reset_index()) == {R: 2, N: 1, U: 0, "not evaluated": 0}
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


def test_the_page_tables_fit_the_claims():
    config = BookConfig.load()
    table = scorecard.build(config)
    verdicts_table = page.verdict_table(table)
    assert len(verdicts_table) == len(table)
    assert all(f"<{s}>`" in why for why, s in zip(verdicts_table["Why"], table["section"]))
    for word, cell in zip(table["verdict"], verdicts_table["Verdict (book's reading)"]):
        assert cell == page.badge(word) and word in cell
    counts = page.counts_table(table).set_index("Kind of claim")
    total = sum(int(n) for n in re.findall(r"`(\d+) ", counts.loc["all claims", "Verdicts"]))
    assert total == (table["verdict"] != "").sum()
    lines = page.bottom_line(table)
    assert list(lines) == list(page.BOTTOM_HEADINGS)
    for _, r in table[table["conclusion"]].iterrows():      # each failed conclusion named where it belongs
        assert f"\u201c{r['short']}\u201d (paper" in lines["conclusions"]
    assert all("*" not in text and "`" not in text for text in lines.values())   # plain: glued into the landing page


def test_across_readings_follow_the_per_reading_verdicts(tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for p in PACKAGE_DATA.glob("*.json"):
        shutil.copy(p, inputs / p.name)
    spec = json.loads((inputs / "scorecard.json").read_text())
    spec["claims"] = [c | {"mechanism": "", "why": ""} for c in spec["claims"] if c["id"] == "t2_ff_equal"]
    spec.pop("study_table")
    (inputs / "scorecard.json").write_text(json.dumps(spec))
    (inputs / "readings.json").write_text(json.dumps({"readings": [
        {"id": "book", "label": "the book's"}, {"id": "fast", "label": "a faster period"},
        {"id": "damped", "label": "presliding damping"}]}))
    config = BookConfig.load(inputs, tmp_path / "results")
    store = ResultStore(tmp_path / "results")
    q = "table2.ratio.P+FF/SMC.rms"
    store.write_csv("scorecard_ch3.csv", quantity_table([(q, 5.7, 5.6, 5.8)]))
    store.write_csv("scorecard_readings.csv", quantity_table([
        (f"reading.fast.{q}", 1.05, 1.0, 1.1), (f"reading.damped.{q}", 1.2, 0.8, 1.6)]))
    row = scorecard.build(config).set_index("id").loc["t2_ff_equal"]
    assert row["readings"] == {"book": N, "fast": R, "damped": U}
    assert row["across"] == "holds only under a faster period (undecided under presliding damping)"


def test_better_controllers_refuse_a_missing_scheme():
    config = BookConfig.load()
    t = config.results.read_csv("table2.csv")
    out = page.better_controllers({"here": t})
    assert list(out["Scheme"]) == ["PD", "PD+FF", "SMC"]
    with pytest.raises(KeyError, match="PD_feedforward"):
        page.better_controllers({"here": t[t["scheme"] != "PD_feedforward"]})


def test_better_controllers_sentence_decides_on_intervals():
    def t2(pd_ratio, pdff_ratio):
        rows = [("PD", *pd_ratio), ("PD_feedforward", *pdff_ratio), ("SMC", 1.0, 1.0, 1.0)]
        return pd.DataFrame([{"scheme": k, "rms": 1e-6, "rms_low": 1e-6, "rms_high": 1e-6, "ratio_rms": v,
                              "ratio_rms_low": lo, "ratio_rms_high": hi} for k, v, lo, hi in rows])
    tables = {"here": t2((0.5, 0.4, 0.6), (0.1, 0.05, 0.15)), "there": t2((1.5, 1.2, 1.8), (0.9, 0.7, 1.1))}
    text = page.better_controllers_sentence(tables)
    assert text == ("PD has less RMS error than the SMC in 1 of 2 cases, more with there; "
                    "PD+FF has less RMS error than the SMC in 1 of 2 cases, within the noise with there")


def test_better_controllers_tables_skip_a_reading_without_the_references():
    config = BookConfig.load()
    r = config.results.read_csv("readings_table2.csv")
    out = page.better_controllers_tables(config.results.read_csv("table2.csv"), None, r, scorecard.readings_of(config))
    assert list(out)[0] == "the book's plant, the book's reading"
    broken = r.copy()
    broken.loc[(broken.reading == "fast_period") & (broken.scheme == "PD"), "rms"] = float("nan")
    fewer = page.better_controllers_tables(config.results.read_csv("table2.csv"), None, broken,
                                           scorecard.readings_of(config))
    assert len(fewer) == len(out) - 1


def test_totals_badges_count_every_claim():
    table = scorecard.build(BookConfig.load())
    line = page.totals_badges(table)
    counts = [int(n) for n in re.findall(r"`(\d+) ", line)]
    assert sum(counts) == len(table) == int(re.match(r"\*\*(\d+) claims", line).group(1))
    assert all(f"{{{page.BADGES[w]}}}" in line for w in page.BADGES)

"""One idiom for the numbers of the prose: the chapter's package computes named quantities in SI units,
the chapter's cells name the glue keys and apply the display unit (``display.glue(key, q.x, unit="µm")``).

Two checks read the code cells of the stored chapters: no glue call multiplies by a
literal unit factor (``1e6 * x``, ``MM * x``: the unit goes through ``unit=``), and
no glue key comes from a loop over a dictionary of keys the library made
(``for name, value in report.numbers(...).items(): display.glue(name, value)``).
The chapters not yet converted are listed in :data:`PENDING`. The number
functions of the converted chapters are checked on small inputs whose answer is
known.
"""
from __future__ import annotations

import ast
import math
import warnings
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

import book
from frictionlib.book.ch03_smc_tuning import numbers as ch3
from frictionlib.book.ch09_real_friction import numbers as ch9
from frictionlib.book.ch10_study import numbers as ch10
from frictionlib.book.ch10_study.validation import PAIRS, StoredValidation

#: chapters that still glue the old ways (their owners convert them; the list shrinks to empty)
PENDING: tuple = ()
#: factors that turn SI into a display unit when a cell writes them out
UNIT_FACTORS = {1e6, 1e3, 1e-3, 1e-6, 100}
UNIT_NAMES = {"UM", "MM"}


def _is_factor(node: ast.AST) -> bool:
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return node.value in UNIT_FACTORS
    return isinstance(node, ast.Name) and node.id in UNIT_NAMES


def idiom_problems(source: str) -> list[str]:
    """What in a code cell's ``source`` glues a number the old ways (empty when it follows the idiom)."""
    source = "\n".join(line for line in source.split("\n") if not line.lstrip().startswith(("%", "!")))
    with warnings.catch_warnings():           # a caption's "\pm" in a plain string is the chapter's business
        warnings.simplefilter("ignore", SyntaxWarning)
        warnings.simplefilter("ignore", DeprecationWarning)
        tree = ast.parse(source)
    loop_names = {n.id for node in ast.walk(tree) if isinstance(node, (ast.For, ast.comprehension))
                  for n in ast.walk(node.target) if isinstance(n, ast.Name)}
    problems = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "glue"):
            continue
        call = ast.unparse(node)[:80]
        if node.args and isinstance(node.args[0], ast.Name) and node.args[0].id in loop_names:
            problems.append(f"{call}: a glue key taken from a loop over names made elsewhere; "
                            "name the key in the cell")
        for n in ast.walk(node.args[1]) if len(node.args) > 1 else ():
            if isinstance(n, ast.BinOp) and isinstance(n.op, (ast.Mult, ast.Div)) and (
                    _is_factor(n.left) or _is_factor(n.right)):
                problems.append(f"{call}: a literal unit factor; pass unit=... to display.glue")
                break
    return problems


def chapter_problems(name: str) -> list[str]:
    nb = book.load(book.notebook_path(name))
    return [f"cell {i}: {p}" for i, c in enumerate(nb["cells"]) if c["cell_type"] == "code"
            for p in idiom_problems(book.text(c["source"]))]


@pytest.mark.parametrize("name", [n for n in book.chapter_names() if n not in PENDING])
def test_a_converted_chapter_names_its_glue_keys_and_applies_units_through_glue(name):
    problems = chapter_problems(name)
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)


def test_the_pending_list_names_only_chapters_that_still_need_it():
    done = [n for n in PENDING if not chapter_problems(n)]
    assert not done, f"{done} follow the idiom now: take them off PENDING"


@pytest.mark.parametrize("source, found", [
    ("display.glue('rms', 1e6 * run.rms['P'], sig=3)", "literal unit factor"),
    ("display.glue('v1', MM * band.v1)", "literal unit factor"),
    ("display.glue('pct', row['share'] * 100, sig=2)", "literal unit factor"),
    ("for name, (value, sig) in report.numbers(held).items():\n    display.glue(name, value, sig=sig)",
     "glue key taken from a loop"),
])
def test_the_idiom_check_flags_literal_factors_and_library_keys(source, found):
    assert any(found in p for p in idiom_problems(source)), idiom_problems(source)


@pytest.mark.parametrize("source", [
    "display.glue('rms', run.rms['P'], sig=3, unit='µm')",
    "for key, tag in (('P', 'p'), ('SMC', 'smc')):\n    display.glue(f'{tag}_rms', t.loc[key, 'rms'], unit='µm')",
    "display.glue('ratio', a / b, sig=2)\ndisplay.glue('twice', 2 * x)",
])
def test_the_idiom_check_passes_the_idiom(source):
    assert idiom_problems(source) == []


# --- chapter 3 ---------------------------------------------------------------------------------

def test_ch3_margins_of_a_sensitivity_peak():
    m = ch3.margins(2.0)
    assert m.gain == 2.0
    assert m.phase == pytest.approx(math.degrees(2 * math.asin(0.25)))
    with pytest.raises(ValueError, match="max_sensitivity"):
        ch3.margins(1.0)


def test_ch3_sweep_numbers_pick_the_best_reaching_rate_and_the_ratios():
    rows = [("bandwidth", lam, 0.1, rms) for lam, rms in ((100.0, 8.0), (300.0, 4.0), (1000.0, 2.0))]
    rows += [("reaching_rate", 300.0, eta, rms) for eta, rms in ((0.01, 5.0), (0.1, 4.0), (1.0, 3.0), (10.0, 6.0))]
    sweeps = pd.DataFrame(rows * 2, columns=["swept", "bandwidth", "reaching_rate", "rms"])
    q = ch3.sweep_numbers(sweeps, bandwidth=300.0, reaching_rate=0.1, mass=2.0)
    assert (q.first_over_chosen, q.first_over_last) == (2.0, 4.0)
    assert q.best_reaching_rate == 1.0 and q.best_reaching_force == 2.0
    assert q.reaching_improvement == pytest.approx(0.25)


# --- chapter 9 ---------------------------------------------------------------------------------

def test_ch9_presliding_numbers_and_the_loop_stiffness():
    ev = pd.DataFrame({"record": ["tribometer", "asperity plant"], "quantity": ["presliding distance"] * 2,
                       "value": [4e-6, 2e-6]})
    sets = pd.DataFrame({"set": ["tribometer", "tribometer"], "variable": ["F_s", "f_p"], "value": [3.0, 0.5]})
    d = ch9.presliding_numbers(ev, sets)
    assert (d.real, d.plant, d.real_over_plant) == (4e-6, 2e-6, 2.0)
    assert d.loop_stiffness == pytest.approx(1.5e6)       # 2 F_s / d [N/m]


def test_ch9_loop_numbers_take_the_layer_from_the_layered_smc():
    smc = SimpleNamespace(static_friction=3.0)
    layered = SimpleNamespace(boundary_layer=6.0, bandwidth=300.0)
    t2 = pd.DataFrame({"scheme": ["SMC"], "max": [6e-6], "paper_max": [2e-6]})
    b2 = pd.DataFrame({"scheme": ["SMC"], "max": [3e-6]})
    q = ch9.loop_numbers({"SMC": smc, "SMC_boundary_layer": layered}, {"SMC": SimpleNamespace(static_friction=2.0)},
                         t2, b2)
    assert q.layer_thickness == pytest.approx(0.02)
    assert (q.static_friction_over_book, q.smc_max_over_book, q.smc_max_over_paper) == (1.5, 2.0, 3.0)


# --- chapter 8 ---------------------------------------------------------------------------------

def test_ch8_family_roles_name_the_families_the_prose_describes():
    from frictionlib.book import ch08_adaptive_smc as ad
    from frictionlib.book.ch08_adaptive_smc import numbers as ch8
    from frictionlib.book.config import BookConfig

    config = BookConfig.load()
    settings = ad.load_settings(config)
    roles = ch8.family_roles(settings, config.reference)
    by = {f.name: f for f in settings.families}
    amplitudes = {f.name: f.parameters["rms_amplitude"] for f in settings.families if f.random}
    assert amplitudes[roles.small] == min(amplitudes.values()) < max(amplitudes.values()) == amplitudes[roles.large]
    assert by[roles.design].parameters["rms_amplitude"] == pytest.approx(config.reference.rms_amplitude)
    assert (by[roles.sine].kind, by[roles.p2p].kind) == ("sinusoid", "point_to_point")
    spread = ch8.family_spread(settings, roles)
    assert spread.slow_cutoff < spread.fast_cutoff


# --- chapter 10 --------------------------------------------------------------------------------

def _validation(agreement, holds_shortcut, holds_check) -> StoredValidation:
    claims = [f"c{i}" for i in range(len(agreement))]
    table = pd.concat([pd.DataFrame({"comparison": name, "claim": claims, "agreement": agreement,
                                     "low": np.asarray(agreement) - 0.1, "high": 1.0,
                                     "holds_shortcut": holds_shortcut, "holds_check": holds_check})
                       for name in PAIRS], ignore_index=True)
    settings = {"duration": 10.0, "transient": 1.0, "tuning_seeds": [1, 2]}
    return StoredValidation(table=table, run={"setups": [0, 1, 2, 3],
                                              "settings": {"record": settings, "tuning": settings,
                                                           "plant_asperity": settings}})


def test_ch10_agreements_find_the_worst_claim_and_the_largest_shift():
    checked = _validation([1.0, 0.75, 0.5, 1.0], holds_shortcut=[2, 3, 1, 0], holds_check=[2, 1, 4, 1])
    a = ch10.agreements(checked)
    assert list(a) == list(PAIRS)
    r = a["record"]
    assert r.mean == 0.8125 and r.disagreement == pytest.approx(0.1875)
    assert (r.worst, r.worst_low, r.worst_claim, r.full) == (0.5, 0.4, "c2", 2)
    assert (r.more, r.fewer) == (2, 1)
    assert (r.shift_claim, r.shift_from, r.shift_to) == ("c2", 1, 4)
    assert r.by_claim["c1"] == 0.75
    run = ch10.validation_run(checked)
    assert (run.setups, run.tuning_seeds, run.claims) == (4, 2, 4)
    assert run.flagged == 2                 # c1 (75 %) and c2 (50 %) are below the scorecard's 90 %

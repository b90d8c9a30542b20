"""The control period is stated once (setup.json) and reaches every consumer (issue 18, the chapter-9 bug).

The library has no default period: every reference generator and every linear-loop model takes it as a
required argument, so a consumer that forgets to pass it fails at once instead of silently running at 1 ms.
These tests change the period in a scratch copy of the inputs and follow it into each chapter's loop.
"""
from __future__ import annotations

import inspect
from types import SimpleNamespace

import numpy as np
import pytest

from configs import copied_config
from frictionlib import references, stability
from frictionlib.book import ch03_smc_tuning as ch03
from frictionlib.book import ch05_noise_robustness as ch05
from frictionlib.book.ch07_identification import protocol as ch07_protocol
from frictionlib.book.ch08_adaptive_smc import setup as ch08_setup
from frictionlib.book.ch08_adaptive_smc import settings as ch08_settings
from frictionlib.book.ch09_real_friction import tribometer as ch09_tribometer
from frictionlib.book.loop import TrackingLoop
from frictionlib.friction.gms import GMS

PERIOD = 5e-4   # not the book's 1 ms


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    def edit(stem, d):
        if stem == "setup":
            d["control_period"] = PERIOD
        return d
    return copied_config(tmp_path_factory.mktemp("period"), edit,
                         products=["gms_identified.json", "controllers_tuned.json", "v1_law.json",
                                   "presliding_range.json"])


def test_the_library_has_no_default_period():
    for fn in (references.filtered_random, references.sinusoid, references.point_to_point, stability.zoh_model):
        parameter = inspect.signature(fn).parameters["period"]
        assert parameter.default is inspect.Parameter.empty, fn.__name__
    with pytest.raises(TypeError, match="period"):
        references.sinusoid(1e-3, 1.0, 1.0)


def test_the_book_loop_and_its_references_take_the_period_of_setup_json(config):
    assert config.setup.control_period == PERIOD
    loop = TrackingLoop.from_config(config, GMS(config.results.identified_gms()))
    assert loop.period == PERIOD and loop.reference([1]).period == PERIOD
    assert ch03.tracking_loop(config).period == PERIOD


def test_chapter5_monte_carlo_runs_at_the_period_of_setup_json(config):
    settings = config.section(ch05.SECTION, ch05.NoiseExperimentSettings)
    loop = ch05.noise_loop(config, config.results.tuned_controllers(), config.results.identified_gms(), settings)
    assert loop.period == PERIOD and loop.references.period == PERIOD
    assert np.isclose(np.diff(loop.references.t[:2])[0], PERIOD)


def test_chapter7_protocol_samples_at_the_period_of_setup_json(config):
    assert ch07_protocol.load_settings(config).period == PERIOD


def test_chapter8_references_run_at_the_period_of_setup_json(config):
    settings = ch08_settings.load_settings(config)
    reference, runs = ch08_setup.family_references(config, settings, "clean")
    assert reference.period == PERIOD and len(runs) == reference.batch


def test_chapter9_v1_design_uses_the_period_of_setup_json(config, monkeypatch):
    """The bug of issue 18: chapter 9's v1 design built the reference without the period (stuck at 1 ms)."""
    seen = []

    def designed_v1(position, period, velocity, acceleration, method):
        seen.append(period)
        n = position.shape[0]
        return np.full(n, 1e-3), [SimpleNamespace(ci_low=0.9e-3, ci_high=1.1e-3)] * n

    tribo = SimpleNamespace(fits={"second half": SimpleNamespace(smc=SimpleNamespace(designed_v1=designed_v1))})
    table = ch09_tribometer.v1_design_table(config, tribo)
    assert seen == [PERIOD] and len(table) == len(config.reference.seeds)


def test_the_study_point_of_the_book_takes_the_period_of_setup_json(config):
    from frictionlib.book.ch10_study.space import space_from_config

    assert space_from_config(config).book_setup()["control_period"] == PERIOD

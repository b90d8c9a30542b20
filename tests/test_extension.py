"""The documented extension points (issue 18): a new friction model is its file plus one row of the plant table,
a new controller its file plus one row of the scheme table; one Table 2 step then runs with both, book-wide.

The toy friction model is a Dahl model (``dF/dx = sigma0 (1 - F/Fc sign(dx))``, plus viscous friction), the toy
controller a PD with a constant force bias. Both are defined here as a newcomer would write them in a file of
their own; the test registers them through the public tables only, runs the pipeline step ``table2`` on a tiny
configuration whose ``setup.json`` names the toy plant, and removes the rows afterwards.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

import numba
import numpy as np
import pytest

from configs import copied_config
from frictionlib.book import plants, schemes
from frictionlib.book.ch03_smc_tuning import steps as ch03_steps
from frictionlib.book.config import BookConfig
from frictionlib.controllers import Controller, register as register_controller
from frictionlib.controllers.base import _REGISTRY
from frictionlib.friction.base import FrictionModel
from frictionlib.params import ParameterSet
from frictionlib.validation import positive

# ----------------------------------------------------------------------------- the toy friction model


@dataclass(frozen=True)
class DahlParams(ParameterSet):
    """Dahl friction: presliding stiffness sigma0 [N/m], Coulomb level Fc [N], viscous sigma2 [N s/m]."""

    sigma0: float
    Fc: float
    sigma2: float

    def __post_init__(self):
        for name in ("sigma0", "Fc", "sigma2"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))


@numba.njit(cache=True)
def _dahl_kernel(params, state, dx, v, h, force):
    sigma0, Fc, sigma2 = params
    (f,) = state
    for b in range(v.shape[0]):
        r = b if sigma0.shape[0] > 1 else 0
        s = 1.0 if dx[b] > 0 else (-1.0 if dx[b] < 0 else 0.0)
        # exact solution of dF/dx = sigma0 (1 - F s / Fc) over the increment
        target = s * Fc[r, 0]
        if s != 0.0:
            f[b] = target + (f[b] - target) * np.exp(-sigma0[r, 0] * abs(dx[b]) / Fc[r, 0])
        force[b] = f[b] + sigma2[r, 0] * v[b]


class Dahl(FrictionModel):
    kernel = _dahl_kernel

    def __init__(self, params: DahlParams):
        self.params = params
        self._tuple = tuple(np.array([[float(getattr(params, n))]]) for n in ("sigma0", "Fc", "sigma2"))

    def params_tuple(self):
        return self._tuple

    def initial_state(self, batch: int = 1):
        return (np.zeros(batch),)

    def presliding_stiffness(self):
        return np.array([self.params.sigma0])

    def viscous_coefficient(self):
        return np.array([self.params.sigma2])

    def break_away_force(self):
        return np.array([self.params.Fc])


# ----------------------------------------------------------------------------- the toy controller


@dataclass(frozen=True, eq=False)
class BiasedPDParams(ParameterSet):
    proportional_gain: float
    derivative_gain: float
    bias: float


class BiasedPD(Controller):
    """``u = Kp e + Kd edot + bias sign(xdot_d)``: a PD that knows the friction's sign (Python law only)."""

    def _control(self, k, x, v, reference):
        p = self.params
        return (p.proportional_gain * (reference.position[:, k] - x)
                + p.derivative_gain * (reference.velocity[:, k] - v) + p.bias * np.sign(reference.velocity[:, k]))


# ----------------------------------------------------------------------------- the tiny configuration

DAHL = {"sigma0": 1.0e5, "Fc": 1.0, "sigma2": 0.4}


def _tiny(tmp_path):
    def edit(stem, d):
        if stem == "reference_random":
            d.update(seeds=[1, 2], duration=1.2, transient=0.4)
        if stem == "tracking":
            d["table2"].update(seeds=[1, 2, 3], figure_seed=1, offsets=[1e-4], offset_seeds=2, offset_window=0.3,
                               step_checks=[{"substeps": 20, "schemes": ["SMC", "toy_biased_pd"], "seeds": 2}])
        return d
    copied = copied_config(tmp_path, edit, products=["controllers_tuned.json", "gms_identified.json"])
    (copied.inputs / "plant_dahl.json").write_text(json.dumps({"description": "a toy Dahl plant", **DAHL}))
    setup = json.loads((copied.inputs / "setup.json").read_text())
    (copied.inputs / "setup.json").write_text(json.dumps({**setup, "plant": "dahl"}))
    return BookConfig.load(copied.inputs, copied.results.folder)


@pytest.fixture
def extended():
    register_controller("BiasedPD", BiasedPDParams)(BiasedPD)
    plant = plants.register(plants.PlantKind(key="dahl", params_file="plant_dahl.json", params_type=DahlParams,
                                             model=Dahl, population=None, description="a toy Dahl model"))
    row = schemes.register(schemes.Scheme("toy_biased_pd", "biased PD", "C7", in_table2=True, in_paper=False,
                                          params=BiasedPDParams(2.0e4, 200.0, 1.0)))
    try:
        yield plant, row
    finally:
        plants.PLANTS.pop("dahl")
        schemes.SCHEMES.pop("toy_biased_pd")
        _REGISTRY.pop("BiasedPD")


def test_a_new_plant_and_a_new_scheme_run_through_one_table2_step(extended, tmp_path):
    config = _tiny(tmp_path)
    loop = ch03_steps.tracking_loop(config)
    assert isinstance(loop.plant.friction, Dahl) and loop.viscous == DAHL["sigma2"]
    ch03_steps.produce_table2(config)
    runs = config.results.read_csv("table2_runs.csv")
    table = config.results.read_csv("table2.csv").set_index("scheme")
    assert "toy_biased_pd" in set(runs["scheme"]) and "toy_biased_pd" in table.index
    assert set(runs.loc[runs["scheme"] == "toy_biased_pd", "substeps"]) == {10, 20}
    toy = runs[runs["scheme"] == "toy_biased_pd"]
    assert not toy["diverged"].any() and np.all(np.isfinite(toy["rms"])) and np.all(toy["rms"] < 1e-3)
    assert np.isnan(table.loc["toy_biased_pd", "paper_rms"])          # not one of the paper's schemes
    assert config.results.exists("figure7.png")


def test_the_tables_refuse_a_second_row_under_a_taken_name(extended):
    with pytest.raises(ValueError, match="already registered"):
        plants.register(plants.PlantKind(key="dahl", params_file="plant_dahl.json", params_type=DahlParams,
                                         model=lambda p: Dahl(p), population=None, description="another"))
    with pytest.raises(ValueError, match="label 'P\\+FF' is taken"):
        schemes.register(schemes.Scheme("another", "P+FF", "C8", in_table2=False, in_paper=False))
    with pytest.raises(ValueError, match="plant must be one of"):
        plants.plant_kind("lugre_plant")

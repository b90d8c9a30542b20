"""The setup space of the study: loaded from ``data/study_space.json``, validated, sampled.

Each variable is one entry of ``variables`` (``name``, ``kind``, its range,
the book's value ``book``, the ``reason`` for the range). Kinds:

- ``log``: ``low * (high/low)**u`` for ``u`` in [0, 1);
- ``grid``: one of ``values`` (the unit interval split evenly between them);
- ``choice``: one of ``values`` (a category), split the same way.

A setup is a plain ``{name: value}`` dict. :func:`sample` draws setups from a
scrambled, seeded Sobol sequence (``scipy.stats.qmc.Sobol``); :func:`design` is
the study's Saltelli design on it (the matrices A, B and the d matrices AB_i
of ``scipy.stats.sobol_indices``, N*(d+2) setups that serve the shares and the
Sobol indices alike);
values are rounded to 12 significant figures, so a setup read back from the
store is the very setup that was run (and hashes the same).
"""
from __future__ import annotations

import json

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.stats.qmc

from frictionlib.params import read_json

__all__ = ["KINDS", "SIGNIFICANT", "SETTINGS", "Variable", "parse_variable", "SetupSpace",
           "REQUIRED_VARIABLES", "parse_space", "SECTION", "load_space", "book_values", "space_from_config",
           "with_book_values", "sample", "Design", "design"]

KINDS = ("log", "grid", "choice")
SIGNIFICANT = 12
#: settings every space file must hold (name -> what it is)
SETTINGS = {
    "n_setups": "the base sample N of the Saltelli design (a power of 2): the study runs N*(d+2) setups",
    "sobol_seed": "seed of the Sobol scrambling",
    "duration": "record length [s]",
    "transient": "start window left out of the errors [s]",
    "plant_step": "target plant step h [s]",
    "tuning_seeds": "reference seeds of the gain tuning",
    "evaluation_seeds": "reference seeds of Table 2, Table 3 and the boundary layer",
    "disturbance_seeds": "one input-disturbance seed per evaluation seed",
    "actuator": "the force limit: factor on the reference's largest force demand, and its reason",
    "gain_bound": "the admissible gains: gain_margin on the sampled linear loop, the grid's points and ratio, the reason",
    "feedforward_perturbation": "relative perturbation of the 'perturbed' feedforward model",
    "chunk_samples": "runs x samples of one batched simulation (memory bound)",
    "max_chunk_setups": "setups of one chunk at most",
    "live_seed": "seed of the chapter's live subset",
    "live_setups": "setups the chapter re-executes",
    "inverse": "the inverse search (seed, popsize, maxiter, tolerance)",
}


def _round(x: float) -> float:
    return float(f"{float(x):.{SIGNIFICANT}g}")


@dataclass(frozen=True)
class Variable:
    """One setup variable (see the module docstring)."""

    name: str
    kind: str
    low: float | None
    high: float | None
    values: tuple | None
    book: object
    unit: str
    reason: str

    def value(self, u: float):
        """The variable's value at ``u`` in [0, 1] of the unit interval."""
        if self.kind == "log":
            return _round(self.low * (self.high / self.low) ** float(u))
        index = min(int(float(u) * len(self.values)), len(self.values) - 1)
        return self.values[index]

    def position(self, value) -> float:
        """Where ``value`` sits on the unit interval (the inverse of :meth:`value`)."""
        if self.kind == "log":
            return math.log(float(value) / self.low) / math.log(self.high / self.low)
        return (self.values.index(value) + 0.5) / len(self.values)


def _entry_error(i: int, entry, message: str) -> ValueError:
    name = entry.get("name") if isinstance(entry, dict) else None
    return ValueError(f"study space: variables[{i}]" + (f" ({name!r})" if name else "") + f": {message}")


def parse_variable(i: int, entry) -> Variable:
    """One entry of ``variables``; a malformed entry raises a ValueError naming it."""
    if not isinstance(entry, dict):
        raise _entry_error(i, entry, f"must be an object, got {type(entry).__name__}")
    for key in ("name", "kind", "book", "reason"):
        if key not in entry:
            raise _entry_error(i, entry, f"missing {key!r}")
    name, kind, reason = entry["name"], entry["kind"], entry["reason"]
    if not isinstance(name, str) or not name.isidentifier():
        raise _entry_error(i, entry, f"name must be an identifier, got {name!r}")
    if kind not in KINDS:
        raise _entry_error(i, entry, f"kind must be one of {KINDS}, got {kind!r}")
    if not isinstance(reason, str) or len(reason.split()) < 3:
        raise _entry_error(i, entry, "needs a reason for its range (a sentence)")
    book = entry["book"]
    low = high = values = None
    if kind == "log":
        try:
            low, high = float(entry["low"]), float(entry["high"])
        except (KeyError, TypeError, ValueError):
            raise _entry_error(i, entry, "a 'log' variable needs numbers 'low' and 'high'") from None
        if not (math.isfinite(low) and math.isfinite(high) and 0 < low < high):
            raise _entry_error(i, entry, f"needs 0 < low < high, got low={low}, high={high}")
        if not isinstance(book, (int, float)) or isinstance(book, bool) or not low <= book <= high:
            raise _entry_error(i, entry, f"book value {book!r} must lie in [{low}, {high}]")
        book = float(book)
    else:
        values = entry.get("values")
        if not isinstance(values, list) or len(values) < 2 or len(set(map(str, values))) != len(values):
            raise _entry_error(i, entry, f"a {kind!r} variable needs a list of at least 2 distinct 'values'")
        if kind == "grid":
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in values):
                raise _entry_error(i, entry, "grid values must be positive numbers")
            if sorted(values) != values:
                raise _entry_error(i, entry, "grid values must be increasing")
            values = [float(v) for v in values]
        if book not in values:
            raise _entry_error(i, entry, f"book value {book!r} must be one of {values}")
        values = tuple(values)
    return Variable(name=name, kind=kind, low=low, high=high, values=values, book=book,
                    unit=str(entry.get("unit", "")), reason=reason)


@dataclass(frozen=True)
class SetupSpace:
    """The variables and the study's settings (``settings`` the raw dict, validated for presence)."""

    variables: tuple
    settings: dict

    @property
    def names(self) -> tuple:
        return tuple(v.name for v in self.variables)

    @property
    def dimension(self) -> int:
        return len(self.variables)

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(f"the study space has no variable {name!r}")

    def setup(self, u) -> dict:
        """The setup at the point ``u`` (d,) of the unit cube."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.dimension,):
            raise ValueError(f"u must have shape ({self.dimension},), got {u.shape}")
        return {v.name: v.value(x) for v, x in zip(self.variables, np.clip(u, 0.0, 1.0))}

    def book_setup(self) -> dict:
        """The book's own setup (the reference point of the study)."""
        return {v.name: v.book for v in self.variables}

    def unit_point(self, setup: dict) -> np.ndarray:
        """A setup's position in the unit cube (categories at the middle of their share)."""
        return np.array([v.position(setup[v.name]) for v in self.variables])


REQUIRED_VARIABLES = ("control_period", "mass", "reference_amplitude", "reference_cutoff", "bandwidth_period",
                      "reaching_rate", "feedforward_model", "noise_fraction", "noise_bandwidth", "v1_factor",
                      "friction_level", "presliding_stiffness", "viscous")


def parse_space(d, source: str = "study_space.json") -> SetupSpace:
    """Validate the JSON of a space file (see the module docstring); errors name the entry."""
    if not isinstance(d, dict) or "variables" not in d or "settings" not in d:
        raise ValueError(f"{source}: needs 'variables' and 'settings'")
    if not isinstance(d["variables"], list):
        raise ValueError(f"{source}: 'variables' must be a list")
    try:
        variables = tuple(parse_variable(i, e) for i, e in enumerate(d["variables"]))
    except ValueError as err:
        raise ValueError(f"{source}: {err}") from None
    names = [v.name for v in variables]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"{source}: variable(s) {twice} declared twice")
    missing = [n for n in REQUIRED_VARIABLES if n not in names]
    if missing:
        raise ValueError(f"{source}: missing variable(s) {missing} (the evaluation needs each)")
    unknown = [n for n in names if n not in REQUIRED_VARIABLES]
    if unknown:
        raise ValueError(f"{source}: variable(s) {unknown} are not used by the evaluation")
    settings = d["settings"]
    missing = [k for k in SETTINGS if k not in settings]
    if missing:
        raise ValueError(f"{source}: settings lack " + ", ".join(f"{k} ({SETTINGS[k]})" for k in missing))
    n = settings["n_setups"]
    if not isinstance(n, int) or n < 2 or n & (n - 1):
        raise ValueError(f"{source}: settings.n_setups must be a power of 2, got {n!r}")
    if len(settings["disturbance_seeds"]) != len(settings["evaluation_seeds"]):
        raise ValueError(f"{source}: settings.disturbance_seeds needs one seed per evaluation seed")
    if not 0 < settings["transient"] < settings["duration"]:
        raise ValueError(f"{source}: settings.transient must lie in (0, duration)")
    return SetupSpace(variables=variables, settings=dict(settings))


#: the configuration section of the space (``data/study_space.json``)
SECTION = "study_space"


def load_space(path: str | Path) -> SetupSpace:
    """Read and validate a space file."""
    path = Path(path)
    return parse_space(read_json(path), source=str(path))


def book_values(config) -> dict:
    """The book's own value of each study variable the configuration states (the one source of each):
    the control period and mass of ``setup.json``, the reference's RMS amplitude and cut-off of
    ``reference_random.json``, the disturbance fraction of ``noise.json``."""
    return {"control_period": config.setup.control_period, "mass": config.setup.plant_mass,
            "reference_amplitude": config.reference.rms_amplitude,
            "reference_cutoff": config.reference.cutoff_frequency,
            "noise_fraction": config.noise.disturbance_fraction}


def space_from_config(config) -> SetupSpace:
    """The study's space: the configuration's section ``study_space`` (``data/study_space.json``), validated;
    the book's point takes the values the configuration states (:func:`book_values`), which the space file
    leaves out, so the study's book setup is the book's."""
    return parse_space(with_book_values(config.section(SECTION), config), source=f"{SECTION}.json")


def with_book_values(raw, config):
    """A copy of the raw space ``raw`` whose variables stated by the configuration carry its values as ``book``."""
    raw = json.loads(json.dumps(raw))
    stated = book_values(config)
    for entry in raw.get("variables", []) if isinstance(raw, dict) else []:
        if isinstance(entry, dict) and entry.get("name") in stated:
            if "book" in entry:
                raise ValueError(f"{SECTION}.json: variable {entry['name']!r} must not state a book value "
                                 "(the configuration states it)")
            entry["book"] = stated[entry["name"]]
    return raw


def sample(space: SetupSpace, n: int | None = None) -> list[dict]:
    """The study's setups: the first ``n`` (default ``n_setups``) points of the seeded, scrambled Sobol sequence."""
    n = int(space.settings["n_setups"] if n is None else n)
    m = int(math.ceil(math.log2(max(n, 2))))
    sobol = scipy.stats.qmc.Sobol(space.dimension, scramble=True, seed=int(space.settings["sobol_seed"]))
    points = sobol.random_base2(m)[:n]
    return [space.setup(u) for u in points]


@dataclass(frozen=True)
class Design:
    """The Saltelli design of :func:`design`: ``setups`` in the order A (N rows), B (N), AB_1 .. AB_d (N each)."""

    base: int
    dimension: int
    setups: list

    def block(self, values, name):
        """``values`` (one per setup, in order) split as ``(f_A, f_B, f_AB)`` of ``scipy.stats.sobol_indices``
        (shapes ``(1, N)``, ``(1, N)``, ``(d, 1, N)``); ``name`` names the values in an error."""
        y = np.asarray(values, dtype=float)
        if y.shape != (len(self.setups),):
            raise ValueError(f"{name} must hold one value per setup of the design ({len(self.setups)}), got {y.shape}")
        n, d = self.base, self.dimension
        return y[:n][None], y[n:2 * n][None], y[2 * n:].reshape(d, 1, n)

    def row(self) -> np.ndarray:
        """The base row (0 .. N-1) each setup belongs to (its A row, B row or AB_i row)."""
        return np.tile(np.arange(self.base), self.dimension + 2)


def design(space: SetupSpace, n: int | None = None) -> Design:
    """The study's setups: a Saltelli design on the seeded, scrambled Sobol sequence of dimension 2d.

    A and B are the first and last d coordinates of its first ``n`` points (default ``n_setups``, a
    power of 2); AB_i is A with its column i from B.
    """
    n = int(space.settings["n_setups"] if n is None else n)
    if n < 2 or n & (n - 1):
        raise ValueError(f"the design's base n must be a power of 2 (>= 2), got {n}")
    d = space.dimension
    sobol = scipy.stats.qmc.Sobol(2 * d, scramble=True, seed=int(space.settings["sobol_seed"]))
    points = sobol.random_base2(int(math.log2(n)))
    A, B = points[:, :d], points[:, d:]
    blocks = [A, B]
    for i in range(d):
        AB = A.copy()
        AB[:, i] = B[:, i]
        blocks.append(AB)
    return Design(base=n, dimension=d, setups=[space.setup(u) for u in np.concatenate(blocks)])

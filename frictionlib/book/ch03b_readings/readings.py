"""The declared readings of the paper (``data/readings.json``) and what each changes in the book's loop.

A *reading* answers one open point of the paper that decides a verdict: the
P loop (``"loop"``), the disturbance of Table 3 (``"noise"``) or the input of
the feedforward (``"feedforward"``). The book's own reading (id ``"book"``)
answers every point. A reading names only what it changes against the book
(its ``parameters``); everything else is the book's: ``setup.json``'s loop,
the tuned gains of chapter 3, the disturbance of chapter 5, the feedforward on
the reference.

:func:`load_readings` parses and validates the file; :func:`loop_variant`
turns a loop reading into the configuration and parameter sets it runs
(a faster period, another plant, gains bounded by a margin);
:func:`gain_margin_gain` is the bounded gain; :func:`families` says which
claim families (Table 2, Table 3, the layer) a reading changes.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import scipy.optimize

from frictionlib import stability
from frictionlib.controllers import PDParams, PFeedforwardParams
from frictionlib.book.plants import PLANTS, PlantKind, register as register_plant
from frictionlib.friction.lugre import LuGre, LuGreParams
from frictionlib.validation import positive, positive_int

__all__ = ["LUGRE_PLANT", "SECTION", "POINTS", "BOOK", "FAMILIES", "NOISE_FORMS", "NOISE_SIGNALS", "FEEDFORWARD_INPUTS",
           "LOOP_PARAMETERS", "Reading", "Readings", "load_readings", "parse_readings", "families",
           "LoopVariant", "loop_variant", "gain_margin_gain"]

#: the input file of the readings (``data/readings.json``)
SECTION = "readings"
#: the open points a reading interprets
POINTS = ("loop", "noise", "feedforward")
#: the id of the book's own reading
BOOK = "book"
#: the claim families a reading can change: Table 2, Table 3, the boundary-layer comparison
FAMILIES = ("table2", "table3", "bl")
#: the forms of the Table 3 disturbance
NOISE_FORMS = ("force", "multiplicative", "position")
#: what the disturbance fraction is taken of (``force``/``position``) or applied to (``multiplicative``)
NOISE_SIGNALS = ("mean_abs_u_ff", "rms_u_ff", "max_abs_u_ff", "mean_abs_x_d_si", "mean_abs_x_d_mm", "control")
#: the inputs of the feedforward's friction estimate
FEEDFORWARD_INPUTS = ("reference", "measured")
#: the parameters a loop reading may set
LOOP_PARAMETERS = ("period", "substeps", "plant", "friction_substeps", "gain_limited")
#: the parameters each point's readings may set
_ALLOWED = {"loop": set(LOOP_PARAMETERS), "noise": {"form", "signal"}, "feedforward": {"input"}}
#: which families each point changes
_FAMILIES = {"loop": FAMILIES, "noise": ("table3",), "feedforward": ("table2", "table3")}
#: the plant-table name of the LuGre benchmark (a row the readings add, :func:`frictionlib.book.plants.register`)
LUGRE_PLANT = "lugre"

if LUGRE_PLANT not in PLANTS:
    register_plant(PlantKind(
        key=LUGRE_PLANT, params_file="lugre_canudas1995.json", params_type=LuGreParams, model=LuGre, population=None,
        description="the LuGre benchmark (Canudas de Wit et al. 1995): one deterministic surface with presliding "
                    "damping sigma1 (chapter 3b's reading of a damped presliding plant)"))

@dataclass(frozen=True)
class Reading:
    """One reading: ``id``, plain-text ``label``, ``points`` it answers, the paper's ``sentence``, ``why``
    it is plausible, and the ``parameters`` it changes (see ``data/readings.json``)."""

    id: str
    label: str
    points: tuple
    sentence: str
    why: str
    parameters: MappingProxyType

    def get(self, name: str, default=None):
        return self.parameters.get(name, default)

    @property
    def families(self) -> tuple:
        return families(self)


@dataclass(frozen=True)
class Readings:
    """The declared readings, in file order, and the number of references each runs."""

    readings: tuple
    references: int

    def __iter__(self):
        return iter(self.readings)

    def __len__(self):
        return len(self.readings)

    @property
    def ids(self) -> tuple:
        return tuple(r.id for r in self.readings)

    def get(self, reading_id: str) -> Reading:
        for r in self.readings:
            if r.id == reading_id:
                return r
        raise KeyError(f"no reading {reading_id!r}; the readings are {self.ids}")

    def of_point(self, point: str) -> tuple:
        """The readings of ``point`` (the book's first)."""
        if point not in POINTS:
            raise ValueError(f"point must be one of {POINTS}, got {point!r}")
        return tuple(r for r in self.readings if point in r.points)

    def labels(self) -> dict:
        return {r.id: r.label for r in self.readings}


def _text(where: str, name: str, value) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"{where}: {name} must be a non-empty string, got {value!r}")
    return value


def _check_parameters(where: str, points: tuple, params: dict) -> dict:
    allowed = set().union(*(_ALLOWED[p] for p in points))
    unknown = sorted(set(params) - allowed)
    if unknown:
        raise ValueError(f"{where}: parameters {unknown} are not parameters of the point(s) {list(points)} "
                         f"(allowed: {sorted(allowed)})")
    if "period" in params:
        positive(f"{where}: period", params["period"])
    for name in ("substeps", "friction_substeps"):
        if name in params:
            positive_int(f"{where}: {name}", params[name])
    if "plant" in params and not (isinstance(params["plant"], str) and params["plant"]):
        raise ValueError(f"{where}: plant must name a parameter file stem, got {params['plant']!r}")
    if "gain_limited" in params and not isinstance(params["gain_limited"], bool):
        raise TypeError(f"{where}: gain_limited must be true or false, got {params['gain_limited']!r}")
    if "form" in params and params["form"] not in NOISE_FORMS:
        raise ValueError(f"{where}: form must be one of {NOISE_FORMS}, got {params['form']!r}")
    if "signal" in params and params["signal"] not in NOISE_SIGNALS:
        raise ValueError(f"{where}: signal must be one of {NOISE_SIGNALS}, got {params['signal']!r}")
    if ("form" in params) != ("signal" in params):
        raise ValueError(f"{where}: a noise reading names both form and signal")
    if params.get("form") == "multiplicative" and params.get("signal") != "control":
        raise ValueError(f"{where}: a multiplicative noise multiplies the control (signal 'control')")
    if params.get("form") in ("force", "position") and params.get("signal") == "control":
        raise ValueError(f"{where}: signal 'control' is for the multiplicative form only")
    if "input" in params and params["input"] not in FEEDFORWARD_INPUTS:
        raise ValueError(f"{where}: input must be one of {FEEDFORWARD_INPUTS}, got {params['input']!r}")
    if points != POINTS and not params:
        raise ValueError(f"{where}: a reading other than the book's must change something (parameters)")
    return params


def parse_readings(raw) -> Readings:
    """Validate the raw JSON of ``data/readings.json`` (see the module docstring)."""
    if not isinstance(raw, dict) or not isinstance(raw.get("readings"), list):
        raise ValueError("readings.json must hold a list 'readings'")
    n = positive_int("references", raw.get("references"))
    if n < 2:
        raise ValueError(f"references must be at least 2 (an interval needs two), got {n}")
    out, seen = [], set()
    for i, entry in enumerate(raw["readings"]):
        where = f"readings[{i}]"
        if not isinstance(entry, dict):
            raise ValueError(f"{where} must be an object, got {entry!r}")
        rid = _text(where, "id", entry.get("id"))
        where = f"reading {rid!r}"
        if not rid.isidentifier() or rid in seen:
            raise ValueError(f"{where}: id must be a unique identifier")
        seen.add(rid)
        label = _text(where, "label", entry.get("label"))
        if any(c in label for c in "$\\{}"):
            raise ValueError(f"{where}: label must be plain text (no TeX), got {label!r}")
        point = entry.get("point")
        points = tuple(point) if isinstance(point, list) else (point,)
        if not points or any(p not in POINTS for p in points) or len(set(points)) != len(points):
            raise ValueError(f"{where}: point must be one of {POINTS} or a list of them, got {point!r}")
        if (rid == BOOK) != (set(points) == set(POINTS)):
            raise ValueError(f"{where}: the book's reading (id {BOOK!r}) and only it answers every point")
        params = entry.get("parameters")
        if not isinstance(params, dict):
            raise ValueError(f"{where}: parameters must be an object, got {params!r}")
        if rid == BOOK and params:
            raise ValueError(f"{where}: the book's reading changes nothing (parameters must be empty)")
        _check_parameters(where, points, params)
        out.append(Reading(rid, label, points, _text(where, "sentence", entry.get("sentence")),
                           _text(where, "why", entry.get("why")), MappingProxyType(dict(params))))
    if BOOK not in seen:
        raise ValueError(f"readings.json must hold the book's own reading (id {BOOK!r})")
    if out[0].id != BOOK:
        raise ValueError("the book's reading comes first")
    return Readings(tuple(out), n)


def load_readings(config) -> Readings:
    """The readings of the configuration (``data/readings.json``)."""
    return parse_readings(config.section(SECTION))


def families(reading: Reading) -> tuple:
    """The claim families (:data:`FAMILIES`) the reading changes; the book's reading runs them all."""
    changed = set()
    for p in reading.points:
        changed.update(_FAMILIES[p])
    if reading.get("gain_limited") and set(reading.parameters) == {"gain_limited"}:
        changed.discard("bl")        # the SMC and its layer keep the book's loop
    return tuple(f for f in FAMILIES if f in changed)


# ---------------------------------------------------------------------------------------------
# the loop of a reading

@dataclass(frozen=True, eq=False)
class LoopVariant:
    """What a loop reading runs: the configuration (setup and plant changed) and the parameter sets."""

    config: object
    tuned: dict
    changes: dict


def gain_margin_gain(margin: float, mass: float, viscous: float, period: float, substeps: int,
                     upper: float = 1e6) -> float:
    """The pure-P gain [N/m] that leaves the sampled linear loop a gain margin ``margin``: the critical gain
    (spectral radius 1, :func:`frictionlib.stability.spectral_radius`) over ``margin``."""
    margin = positive("margin", margin)
    if margin < 1:
        raise ValueError(f"margin must be >= 1, got {margin}")
    loop = {"mass": mass, "viscous": viscous, "period": period, "substeps": substeps}
    radius = lambda kp: float(stability.spectral_radius(kp, 0.0, **loop)) - 1.0  # noqa: E731
    low = 1e-6
    if radius(upper) <= 0:
        raise ValueError(f"the sampled P loop is stable up to {upper:g} N/m: no critical gain below it")
    if radius(low) >= 0:
        raise ValueError("the sampled P loop is unstable at every gain")
    critical = scipy.optimize.brentq(radius, low, upper, xtol=1e-9, rtol=1e-12)
    return critical / margin


def loop_variant(config, tuned: dict, reading: Reading, gain_margin: float) -> LoopVariant:
    """The configuration and the parameter sets of a loop reading (the book's for any other reading).

    ``period``/``substeps`` replace ``setup.json``'s; ``plant`` (a file stem) takes the LuGre benchmark of that
    file as the plant; ``friction_substeps`` replaces the feedforward's steps; ``gain_limited`` sets P's and
    P+FF's gain to :func:`gain_margin_gain` of ``gain_margin`` on the loop's linear model.
    """
    setup, changes = config.setup, {}
    if "period" in reading.parameters or "substeps" in reading.parameters:
        period = float(reading.get("period", setup.control_period))
        substeps = int(reading.get("substeps", setup.substeps))
        if period / substeps > setup.plant_step * (1 + 1e-12):
            raise ValueError(f"reading {reading.id!r}: the plant step {period / substeps:g} s is coarser than "
                             f"the book's {setup.plant_step:g} s")
        setup = dataclasses.replace(setup, control_period=period, substeps=substeps)
        changes.update(period=period, substeps=substeps)
    plant_params = config.plant
    if "plant" in reading.parameters:
        stem = reading.get("plant")
        plant_params = LuGreParams.from_dict(config.section(stem), source=f"{stem}.json")
        setup = dataclasses.replace(setup, plant=LUGRE_PLANT)
        changes["plant"] = stem
    variant = config.variant(setup=setup, plant=plant_params)
    out = dict(tuned)
    if "friction_substeps" in reading.parameters:
        n = int(reading.get("friction_substeps"))
        for key, params in tuned.items():
            if isinstance(params, PFeedforwardParams):
                out[key] = dataclasses.replace(params, friction_substeps=n)
        changes["friction_substeps"] = n
    if reading.get("gain_limited"):
        viscous = variant.friction_model().viscous_coefficient()
        gain = gain_margin_gain(gain_margin, setup.plant_mass, float(np.ravel(viscous)[0]), setup.control_period,
                                setup.substeps)
        for key in ("P", "P_feedforward"):
            out[key] = dataclasses.replace(tuned[key], proportional_gain=gain)
        changes["proportional_gain"] = gain
    for key in ("P", "P_feedforward"):
        if key in out and not isinstance(out[key], (PDParams, PFeedforwardParams)):
            raise TypeError(f"the tuned {key!r} must be a P parameter set")
    return LoopVariant(variant, out, changes)

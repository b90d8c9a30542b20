"""The tribometer record identified: GMS and LuGre on each half, validated on both; the element count; the SMC
variables; chapter 4's design rule with the record's presliding distance (see the package docstring)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.datasets import load_tribometer
from frictionlib.friction.gms import GMSParams
from frictionlib.friction.lugre import LuGreParams
from frictionlib.identification import MotionRecord, RecordSettings, fit_gms, identify_record, segment_record, validate
from frictionlib.identification.record_smc import RecordIdentification
from frictionlib.uncertainty_band import equivalent_sinusoid
from frictionlib.validation import instance, one_of, positive_int
from frictionlib.book.ch09_real_friction.settings import RealDataSettings, estimate_row
from frictionlib.friction.gms import GMS
from frictionlib.friction.lugre import LuGre
from frictionlib.references import filtered_random

__all__ = ["EMPTY_WEIGHT", "MODELS_FILE", "tribometer_file", "tribometer_record", "record_summary", "parts",
           "TribometerIdentification", "identify_tribometer", "element_table", "model_parameter_table",
           "models_json", "StoredModel", "stored_model", "overlay_windows", "v1_design_table"]

#: a GMS element with a smaller weight carries no force of the record (empty)
EMPTY_WEIGHT = 1e-3
MODELS_FILE = "real_models.json"


def tribometer_file(config, data: RealDataSettings):
    """The checked tribometer file (:class:`~frictionlib.datasets.TribometerRecord`)."""
    path = config.external_path(*data.tribometer_file.split("/"))
    return load_tribometer(path, expected_samples=data.tribometer_samples)


def tribometer_record(config, data: RealDataSettings) -> MotionRecord:
    """The loaded part of the tribometer record (the test proper), as a record with measured friction."""
    return tribometer_file(config, data).motion_record(name="tribometer")


def record_summary(config, data: RealDataSettings, settings: RecordSettings) -> dict:
    """What the tribometer record is (SI): samples, sampling period, the loaded part (start, stop, duration,
    median normal force), irregular steps, position resolution, strokes, reversals, dwells, the median stroke
    and the speed scale (95th percentile of ``|v|``)."""
    file = tribometer_file(config, data)
    start, stop = file.loaded_interval()
    record = file.motion_record(name="tribometer")
    seg = segment_record(record, settings)
    s = seg.strokes
    x = record.position
    travel = [abs(x[int(s.stop[k]) - 1] - x[int(s.onset[k])]) for k in range(s.n)]
    loaded = file.data[(file.data["time_s"] >= start) & (file.data["time_s"] <= stop)]
    return {"samples": file.n_samples, "period": file.nominal_period, "irregular_steps": len(file.irregular_steps),
            "start": start, "stop": stop, "duration": record.duration, "normal_force":
            float(loaded["normal_force_N"].median()), "resolution": record.resolution, "strokes": s.n,
            "reversals": seg.n_reversals, "dwells": len(seg.dwells), "stroke": float(np.median(travel)),
            "speed_scale": seg.speed_scale, "friction_ratio": float(np.median(np.abs(s.plateau))) /
            float(loaded["normal_force_N"].median())}


def parts(record: MotionRecord, data: RealDataSettings) -> dict:
    """``{"first half": ..., "second half": ...}``: the record cut at ``holdout_fraction`` of its samples."""
    first, second = record.split(data.holdout_fraction)
    return {"first half": dataclasses.replace(first, name="first half"),
            "second half": dataclasses.replace(second, name="second half")}


@dataclass(frozen=True, eq=False)
class TribometerIdentification:
    """The tribometer identified (module docstring).

    record : the loaded part; parts : its two halves; whole : the identification of the whole record
    (no model fits); fits : part -> :class:`RecordIdentification` with the GMS and LuGre fits (the first
    half's with bootstrap intervals); validations : (model, fitted on, validated on) -> Validation
    """

    record: MotionRecord
    parts: dict
    whole: RecordIdentification
    fits: dict
    validations: dict

    def model(self, kind: str, part: str):
        """The GMS or LuGre :class:`~frictionlib.identification.model_fit.ModelFit` fitted on ``part``."""
        ident = self.fits[part]
        return ident.gms if kind == "GMS" else ident.lugre

    def validation_table(self) -> pd.DataFrame:
        """Normalised RMS error of each fit on each half, overall and per regime."""
        rows = []
        for (kind, fitted, on), v in self.validations.items():
            for regime in (None, "sliding", "transition", "dwell"):
                rms, nrmse, n = v.errors(regime)
                rows.append({"model": kind, "fitted on": fitted, "validated on": on, "samples": regime or "all",
                             "n": n, "rms_N": rms, "nrmse": nrmse})
        return pd.DataFrame(rows).astype({c: object for c in ("model", "fitted on", "validated on", "samples")})

    def smc_rows(self) -> list[dict]:
        """The SMC variables and the presliding distance of the whole record and of each half."""
        rows = []
        for name, ident in (("tribometer", self.whole), *((f"tribometer {p}", self.fits[p]) for p in self.parts)):
            smc = ident.smc
            for var, e, unit in (("F_s", smc.static_friction, "N"), ("f_p", smc.sliding_uncertainty, "N"),
                                 ("f_s", smc.presliding_uncertainty, "N"), ("d", smc.presliding_distance, "m"),
                                 ("kappa", smc.kappa, "m^0.5")):
                rows.append(estimate_row(name, var, e, unit))
        return rows


def identify_tribometer(record: MotionRecord, data: RealDataSettings,
                        settings: RecordSettings) -> TribometerIdentification:
    """Identify the whole record (maps, SMC variables) and each half (with GMS and LuGre fits; intervals of the
    fits on the first half only, ``settings.n_model_bootstrap``); validate every fit on both halves."""
    instance("record", record, MotionRecord)
    instance("settings", settings, RecordSettings)
    halves = parts(record, data)
    whole = identify_record(record, dataclasses.replace(settings, fit_models=False))
    fits, validations = {}, {}
    for i, (name, part) in enumerate(halves.items()):
        part_settings = settings if i == 0 else dataclasses.replace(settings, n_model_bootstrap=0)
        fits[name] = identify_record(part, part_settings)
    for fitted, ident in fits.items():
        for fit in (ident.gms, ident.lugre):
            for on, part in halves.items():
                validations[(fit.kind, fitted, on)] = validate(fit, part, settings)
    return TribometerIdentification(record=record, parts=halves, whole=whole, fits=fits, validations=validations)


def element_table(tribo: TribometerIdentification, counts, settings: RecordSettings) -> pd.DataFrame:
    """GMS fits with each element count on the first half: normalised RMS error on both halves and the
    number of elements that carry force (weight above :data:`EMPTY_WEIGHT`)."""
    first_name, second_name = list(tribo.parts)
    first, second = tribo.parts[first_name], tribo.parts[second_name]
    ident = tribo.fits[first_name]
    rows = []
    for n in counts:
        if n == settings.n_elements:
            fit = ident.gms
        else:
            fit = fit_gms(first, ident.maps, dataclasses.replace(settings, n_elements=n, n_model_bootstrap=0),
                          ident.segmentation)
        rows.append({"elements": n, "carrying force": int(np.sum(fit.params.alpha > EMPTY_WEIGHT)),
                     "nrmse first half": validate(fit, first, settings).nrmse,
                     "nrmse second half": validate(fit, second, settings).nrmse})
    return pd.DataFrame(rows)


def model_parameter_table(tribo: TribometerIdentification) -> pd.DataFrame:
    """Every parameter of the GMS and LuGre fits of both halves, with the bootstrap intervals where computed."""
    frames = []
    for part in tribo.parts:
        for kind in ("GMS", "LuGre"):
            t = tribo.model(kind, part).table()
            t.insert(1, "fitted on", part)
            frames.append(t)
    out = pd.concat(frames, ignore_index=True).drop(columns=["bootstrap std"])
    return out.rename(columns={"ci low": "low", "ci high": "high"}).astype({"fitted on": object})


def models_json(tribo: TribometerIdentification) -> dict:
    """The fitted models as JSON: ``{"<kind> <part>": {"kind", "params", "offset", "nrmse"}}``."""
    out = {"description": ("GMS and LuGre fitted to each half of the tribometer's loaded record by "
                           "frictionlib.identification.model_fit (simulation-error minimisation along the measured "
                           "position); 'offset' is the constant force fitted with the model (the mean of the "
                           "forces held in the dwells, not friction that follows the motion); 'nrmse' on the "
                           "fitted half.")}
    for part in tribo.parts:
        for kind in ("GMS", "LuGre"):
            fit = tribo.model(kind, part)
            out[f"{kind} {part}"] = {"kind": kind, "params": fit.params.to_dict(), "offset": fit.offset,
                                     "nrmse": fit.nrmse}
    return out


@dataclass(frozen=True)
class StoredModel:
    """A fitted model read back from ``real_models.json``: ``kind``, ``params``, ``offset`` [N]."""

    kind: str
    params: object
    offset: float

    @property
    def model(self):
        return GMS(self.params) if self.kind == "GMS" else LuGre(self.params)

    def predict(self, position, period: float) -> np.ndarray:
        """The model's force plus its offset along ``position``, from a virgin state."""
        return self.model.drive(np.asarray(position, dtype=float), period) + self.offset


def stored_model(store, kind: str, part: str) -> StoredModel:
    """The ``kind`` ("GMS" or "LuGre") fitted on ``part`` ("first half", "second half"), from the results."""
    one_of("kind", kind, ("GMS", "LuGre"))
    entry = store.read_json(MODELS_FILE, f"{kind} {part}")
    cls = GMSParams if kind == "GMS" else LuGreParams
    return StoredModel(kind, cls.from_dict(entry["params"], source=f"{MODELS_FILE}[{kind} {part}]"),
                       float(entry["offset"]))


def overlay_windows(config, data: RealDataSettings, settings: RecordSettings, models: dict,
                    stroke: int = 10) -> list[dict]:
    """Measured friction and the ``models`` (name -> :class:`StoredModel`) driven along each half of the record
    (from a virgin state at the half's start), cut to stroke ``stroke`` of each half and the dwell after it
    (``time``, ``position``, ``measured``, and one array per model), with a ``title`` per half."""
    record = tribometer_record(config, data)
    out = []
    for name, part in parts(record, data).items():
        seg = segment_record(part, settings)
        s = seg.strokes
        k = positive_int("stroke", stroke)
        if k + 2 >= s.n:
            raise ValueError(f"stroke must leave two more strokes in the {name} ({s.n} strokes), got {stroke}")
        a, b = int(s.onset[k]), int(s.onset[k + 2])
        window = {"title": f"{name} ({'fitted' if name == 'first half' else 'held out'})",
                  "time": part.time[a:b], "position": part.position[a:b], "measured": part.friction[a:b]}
        for model_name, model in models.items():
            window[model_name] = model.predict(part.position, part.period)[a:b]
        out.append(window)
    return out



def v1_design_table(config, tribo: TribometerIdentification, part: str = "second half") -> pd.DataFrame:
    """Chapter 4's rule ``v1 = kappa f sqrt(A)`` with the presliding distance of ``part``, at each seed of the
    book's reference (equivalent sinusoid, method ``"rms"``), with the interval from the bootstrap of ``d``."""

    ref = filtered_random(config.reference, period=config.setup.control_period)
    smc = tribo.fits[part].smc
    v1, intervals = smc.designed_v1(ref.position, ref.period, ref.velocity, ref.acceleration, method="rms")
    amplitude, frequency = equivalent_sinusoid(ref.position, ref.period, ref.velocity, ref.acceleration, "rms")
    return pd.DataFrame({"seed": list(config.reference.seeds), "amplitude_m": amplitude, "frequency_Hz": frequency,
                         "v1": v1, "low": [e.ci_low for e in intervals], "high": [e.ci_high for e in intervals]})

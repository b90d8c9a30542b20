"""A record identified end to end, as a short report: what ``python -m frictionlib.identify`` prints and writes.

:func:`identification_report` runs the identification of a record as a user
of a new stage would:

1. :func:`~frictionlib.identification.record_smc.identify_record` on the
   whole record without the models: the mass (given or estimated), the static
   maps (which map and why), the SMC variables;
2. GMS and LuGre fitted on the first ``holdout`` share of the record (with
   the whole record's mass) and validated on the rest, the held-out part
   (:func:`~frictionlib.identification.model_fit.validate`);

and returns a JSON-ready dict: every identified quantity with its interval
and unit, and for every quantity not identified the reason, plus the
warnings and a note on what the intervals cover. It holds no file path and
no wall-clock time, so the same record gives the same report.
:func:`format_report` renders it as text.
"""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from .map_selection import DIRECTION_MODELS
from .model_fit import validate
from .motion_record import MotionRecord
from .outcomes import IdentificationWarning, identified, warn
from .record_smc import RecordIdentification, identify_record
from .records import RecordSettings, check_settings
from ..validation import instance

#: what every interval of the report covers (the outcomes module docstring)
INTERVAL_NOTE = ("intervals are bootstrap intervals over the record's noise and strokes; they do not cover the "
                 "choice of the smoothing window or of the model, nor drift over time: compare two parts or records")


def _number(x) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def _estimate(e, unit: str) -> dict:
    if not identified(e):
        out = {"identified": False, "reason": e.reason, "unit": unit}
        if getattr(e, "bound", None) is not None:
            out["at most"] = _number(e.bound)
        return out
    return {"identified": True, "value": _number(e.value), "ci": [_number(e.ci_low), _number(e.ci_high)],
            "unit": unit}


def _maps(ident: RecordIdentification, fu: str, su: str) -> dict:
    maps = ident.maps
    viscous = maps.points.viscous_unit
    groups = {}
    for group in maps.groups():
        if group in maps.stribeck:
            params = {name: _estimate(e, {"Fc": fu, "Fs": fu, "Vs": su, "sigma2": viscous}[name])
                      for name, e in maps.stribeck[group].items()}
            kind = "Stribeck"
        else:
            cv = maps.coulomb_viscous[group]
            params = {"Fc": _estimate(cv["Fc"], fu)}
            if np.isfinite(cv["sigma2"].value):
                params["sigma2"] = _estimate(cv["sigma2"], viscous)
            kind = "Coulomb + viscous"
        groups[group] = {"map": kind, "parameters": params}
    out = {"model": maps.model_name, "why": maps.explanation(), "direction model": maps.direction_model,
           "groups": groups, "points": int(maps.points.speed.size)}
    if "dFc" in maps.asymmetry:
        out["Fc+ - Fc-"] = _estimate(maps.asymmetry["dFc"], fu)
        # the per-direction fits' difference, shown also where the selection kept one map for both directions
        out["asymmetry selected"] = maps.direction_model != DIRECTION_MODELS[0]
    return out


def _fit(fit, held_out, fitted) -> dict:
    params = {k: _number(v) for k, v in fit.values().items()}
    return {"identified": True, "parameters": params, "nrmse fitted part": _number(fitted.nrmse),
            "nrmse held-out part": _number(held_out.nrmse), "rms held-out part": _number(held_out.rms)}


def identification_report(record: MotionRecord, settings: RecordSettings | None = None,
                          holdout: float = 0.5) -> dict:
    """The report of ``record`` (module docstring); ``holdout``: the share of the samples the models are fitted
    on (the rest validates them). ``settings.fit_models=False`` leaves the models out."""
    instance("record", record, MotionRecord)
    settings = check_settings(settings)
    holdout = float(holdout)
    if not 0 < holdout < 1:
        raise ValueError(f"holdout must be in (0, 1), the share of the record the models are fitted on, got {holdout}")
    notes: list = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IdentificationWarning)
        ident = identify_record(record, dataclasses.replace(settings, fit_models=False))
    for w in caught:
        warn(str(w.message), notes)
    fu, su, xu = record.force_unit, record.speed_unit, record.position_unit
    not_identified = dict(ident.not_identified)
    smc_units = dict(zip(ident.smc.quantities(), (fu, fu, fu, su, xu, f"{xu}^0.5")))
    report = {
        "record": {"name": record.name, "samples": record.n_samples, "period_s": record.period,
                   "duration_s": record.duration, "position unit": xu, "force unit": fu,
                   "measured friction": record.has_measured_friction},
        "friction basis": ident.friction_basis,
        "segmentation": {row["item"]: int(row["count"]) for _, row in ident.segmentation.table().iterrows()},
        "mass": (_estimate(ident.mass_estimate.estimate, record.mass_unit) if ident.mass_estimate is not None else
                 {"identified": False, "reason": not_identified["mass"], "unit": record.mass_unit}
                 if "mass" in not_identified else
                 {"given": _number(ident.mass), "unit": record.mass_unit} if ident.mass is not None else
                 {"needed": False, "reason": "the record holds a measured friction force"}),
        "maps": _maps(ident, fu, su),
        "smc": {name: _estimate(q, smc_units[name]) for name, q in ident.smc.quantities().items()},
        "models": {},
    }
    if settings.fit_models:
        _models(record, settings, ident, holdout, report, not_identified, notes)
    report["not identified"] = not_identified
    report["warnings"] = list(dict.fromkeys(notes))
    report["note"] = INTERVAL_NOTE
    return report


def _models(record, settings, ident, holdout, report, not_identified, notes) -> None:
    first, second = record.split(holdout)
    mass = ident.mass if not record.has_measured_friction else None
    if not record.has_measured_friction and mass is None:
        for kind in ("GMS", "LuGre"):
            not_identified[kind] = "needs the mass (not identified)"
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IdentificationWarning)
        try:
            part = identify_record(first, dataclasses.replace(settings, mass=mass, fit_models=True))
        except ValueError as exc:
            for kind in ("GMS", "LuGre"):
                not_identified[kind] = f"the fitted part ({holdout:.0%} of the record) is not identified: {exc}"
            return
    for w in caught:
        warn(f"fitted part: {w.message}", notes)
    for kind, fit in (("GMS", part.gms), ("LuGre", part.lugre)):
        if fit is None:
            not_identified[kind] = part.not_identified.get(kind, "not fitted")
            continue
        try:
            report["models"][kind] = _fit(fit, validate(fit, second, settings), validate(fit, first, settings))
        except ValueError as exc:
            report["models"][kind] = {"identified": True, "parameters": {k: _number(v) for k, v in
                                                                         fit.values().items()},
                                      "nrmse fitted part": _number(fit.nrmse),
                                      "held-out validation": f"not possible: {exc}"}


def _line(name: str, q: dict) -> str:
    if q.get("identified") is False:
        bound = f" (at most {q['at most']:.4g} {q['unit']})" if q.get("at most") is not None else ""
        return f"  {name}: not identified{bound}: {q['reason']}"
    if "value" in q:
        lo, hi = q["ci"]
        ci = f"  [{lo:.4g}, {hi:.4g}]" if lo is not None and hi is not None else "  (no interval)"
        return f"  {name} = {q['value']:.4g} {q['unit']}{ci}"
    if "given" in q:
        return f"  {name} = {q['given']:.4g} {q['unit']} (given)"
    return f"  {name}: {q.get('reason', '')}"


def format_report(report: dict) -> str:
    """The report as text: record, mass, maps (chosen and why), SMC variables, models, what is not identified."""
    r = report["record"]
    lines = [f"record {r['name']!r}: {r['samples']} samples at {r['period_s']:g} s ({r['duration_s']:g} s); "
             f"friction: {report['friction basis']}",
             "segmentation: " + ", ".join(f"{k} {v}" for k, v in report["segmentation"].items()),
             "mass:", _line("m", report["mass"]),
             f"static map: {report['maps']['model']}"]
    for group, g in report["maps"]["groups"].items():
        lines.append(f"  {group}: {g['map']}")
        lines += ["  " + _line(name, q) for name, q in g["parameters"].items()]
    if "Fc+ - Fc-" in report["maps"]:
        name = "Fc+ - Fc-" if report["maps"]["asymmetry selected"] else "Fc+ - Fc- (per-direction fits, not selected)"
        lines.append("  " + _line(name, report["maps"]["Fc+ - Fc-"]))
    lines.append(f"  why: {report['maps']['why']}")
    lines.append("SMC variables:")
    lines += [_line(name, q) for name, q in report["smc"].items()]
    if report["models"]:
        lines.append("models (fitted on the first part, validated on the held-out rest):")
        for kind, m in report["models"].items():
            held = m.get("nrmse held-out part")
            check = f"held-out nrmse {held:.3g}" if held is not None else m.get("held-out validation", "")
            lines.append(f"  {kind}: fitted nrmse {m['nrmse fitted part']:.3g}, {check}; Fc = "
                         f"{m['parameters']['Fc']:.4g}, offset = {m['parameters']['offset']:.4g}")
    missing = report["not identified"]
    lines.append("not identified:" + ("" if missing else " nothing"))
    lines += [f"  {name}: {reason}" for name, reason in missing.items()]
    if report["warnings"]:
        lines.append("warnings:")
        lines += [f"  {w}" for w in report["warnings"]]
    lines.append(f"note: {report['note']}")
    return "\n".join(lines)


__all__ = ["INTERVAL_NOTE", "format_report", "identification_report"]

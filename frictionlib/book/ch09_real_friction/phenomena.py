"""The book's asperity plant (chapter 2) driven along the tribometer's measured path and identified the same way:
which of its phenomena the real contact shows (definitions in the package docstring)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from frictionlib import stats
from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.identification import MotionRecord, RecordSettings
from frictionlib.identification.record_smc import RecordIdentification
from frictionlib.validation import instance, nonnegative, positive_int

__all__ = ["PEAK_WINDOW", "PARTIAL_STROKE", "asperity_along", "phenomena_numbers", "PHENOMENA", "EVIDENCE",
           "phenomena_table", "transition_curves", "dwell_curves"]

#: a break-away peak window, in presliding distances from the onset
PEAK_WINDOW = 1.5
#: a stroke shorter than this share of the median stroke is partial (a minor loop)
PARTIAL_STROKE = 0.9


def asperity_along(params: AsperityParams, record: MotionRecord, substeps: int) -> MotionRecord:
    """The book's asperity plant driven along the record's measured position (linearly interpolated to
    ``substeps`` steps per sample, from a virgin contact), sampled like the record: a record of the plant."""
    instance("params", params, AsperityParams)
    instance("record", record, MotionRecord)
    substeps = positive_int("substeps", substeps)
    x = record.position - record.position[0]
    fine = np.interp(np.arange((x.size - 1) * substeps + 1) / substeps, np.arange(x.size), x)
    force = AsperityModel(params).drive(fine, record.period / substeps)[::substeps]
    return MotionRecord(time=record.time, position=record.position, friction=force, name="asperity plant",
                        position_resolution=record.position_resolution)


def _phenomena_numbers(ident: RecordIdentification, record: MotionRecord) -> dict:
    """The per-stroke evidence of :func:`phenomena_table` for one identified record (module docstring)."""
    seg, smc = ident.segmentation, ident.smc
    s = seg.strokes
    F, x = seg.friction, record.position
    d = smc.presliding_distance.value
    level = abs(smc.static_friction.value)
    use = [k for k in range(s.n) if s.after_reversal[k] and s.reaches_sliding[k]]
    peaks = []
    for k in use:
        a, b = int(s.onset[k]), int(s.stop[k])
        near = np.abs(x[a:b] - x[a]) <= PEAK_WINDOW * d
        peaks.append(np.max(F[a:b][near] * s.direction[k]) / s.plateau[k] - 1.0)
    half = seg.window // 2                       # the smoother reaches this far into the motion on each side
    drift = [abs(F[b - 1 - half] - F[a + half]) / level for a, b in zip(seg.dwells["start"], seg.dwells["stop"])]
    travel = np.array([abs(x[int(s.stop[k]) - 1] - x[int(s.onset[k])]) for k in range(s.n)])
    speeds = np.abs(seg.sliding["speed"].to_numpy())
    return {"d": smc.presliding_distance, "peak": np.array(peaks), "drift": np.array(drift), "partial": int(np.sum(travel < PARTIAL_STROKE * np.median(travel))),
            "speed_ratio": float(speeds.max() / speeds.min()), "strokes": s.n}


def phenomena_numbers(real: RecordIdentification, real_record: MotionRecord, plant: RecordIdentification,
                      plant_record: MotionRecord) -> pd.DataFrame:
    """The evidence behind :func:`phenomena_table`, one row per quantity and record: mean and 95 % interval
    over the strokes (segments, dwells), or a count."""
    rows = []
    for name, ident, rec in (("tribometer", real, real_record), ("asperity plant", plant, plant_record)):
        n = _phenomena_numbers(ident, rec)
        d = n["d"]
        rows.append({"record": name, "quantity": "presliding distance", "value": d.value, "low": d.ci_low,
                     "high": d.ci_high, "unit": "m"})
        for key, unit in (("peak", "-"), ("drift", "-")):
            mean, low, high = stats.interval(n[key])
            rows.append({"record": name, "quantity": key, "value": mean, "low": low, "high": high, "unit": unit})
        for key in ("partial", "speed_ratio", "strokes"):
            rows.append({"record": name, "quantity": key, "value": float(n[key]), "low": np.nan, "high": np.nan,
                         "unit": "-"})
    return pd.DataFrame(rows).astype({"record": object, "quantity": object, "unit": object})


#: the phenomena of chapter 2 and how a record shows them: (phenomenon, evidence quantity, display scale,
#: unit, rule); rules in :func:`phenomena_table`
PHENOMENA = (
    ("presliding transition after a reversal", "presliding distance", 1e6, "µm", "positive"),
    ("break-away peak above the sliding level after a dwell", "peak", 100.0, "%", "interval"),
    ("force held at rest in a dwell", "drift", 100.0, "% of $F_s$", "held"),
    ("Stribeck curve and viscous rise", "speed_ratio", 1.0, "-", "speeds"),
    ("frictional lag (force against a varying sliding speed)", "speed_ratio", 1.0, "-", "speeds"),
    ("non-local memory (minor loops)", "partial", 1.0, "-", "partial"),
    ("break-away force against the rate of the applied force", None, 1.0, "-", "imposed"),
    ("stick-slip behind a spring", None, 1.0, "-", "imposed"),
)
#: what the evidence quantities are, for the table
EVIDENCE = {"presliding distance": "presliding distance $d$", "peak": "break-away peak",
            "drift": "change over the dwell", "speed_ratio": "fastest over slowest sliding segment",
            "partial": "strokes shorter than the others", None: "motion imposed, no applied force"}


def phenomena_table(numbers: pd.DataFrame, settings: RecordSettings, peak_threshold: float) -> pd.DataFrame:
    """Which of chapter 2's phenomena each record shows (evidence from :func:`phenomena_numbers`).

    Rules: ``positive``: shown if the quantity is > 0; ``interval``: shown if its 95 % interval lies above
    ``peak_threshold`` (a fraction of the plateau: the smoother alone makes a peak of a fraction of a per cent
    at the knee of a record without one);
    ``held``: shown if the upper end of the interval of the drift is below ``settings.transition_tolerance``
    (the force stays within the tolerance that defines the sliding level); ``speeds``: testable only if the
    sliding speeds span ``settings.stribeck_min_speed_ratio``; ``partial``: testable only with partial
    strokes; ``imposed``: not testable on a record of imposed motion.
    """
    instance("settings", settings, RecordSettings)
    peak_threshold = nonnegative("peak_threshold", peak_threshold)

    def get(record, quantity):
        return numbers[(numbers["record"] == record) & (numbers["quantity"] == quantity)].iloc[0]

    def verdict(record, quantity, rule) -> str:
        if rule == "imposed":
            return "not testable"
        row = get(record, quantity)
        if rule == "positive":
            return "shown" if row["value"] > 0 else "not shown"
        if rule == "interval":
            return "shown" if row["low"] > peak_threshold else "not shown"
        if rule == "held":
            return "shown" if row["high"] < settings.transition_tolerance else "not shown"
        if rule == "speeds":
            return "testable" if row["value"] >= settings.stribeck_min_speed_ratio else "not testable"
        return "testable" if row["value"] > 0 else "not testable"        # partial strokes

    out = []
    for phenomenon, quantity, scale, unit, rule in PHENOMENA:
        values = {r: (get(r, quantity)["value"] * scale if quantity else np.nan)
                  for r in ("asperity plant", "tribometer")}
        out.append({"phenomenon": phenomenon, "evidence": EVIDENCE[quantity], "unit": unit,
                    "asperity plant": values["asperity plant"], "tribometer": values["tribometer"],
                    "asperity plant shows it": verdict("asperity plant", quantity, rule),
                    "tribometer shows it": verdict("tribometer", quantity, rule)})
    return pd.DataFrame(out).astype({c: object for c in ("phenomenon", "evidence", "unit", "asperity plant shows it",
                                                        "tribometer shows it")})


def transition_curves(ident: RecordIdentification, record: MotionRecord, points: int = 120) -> pd.DataFrame:
    """The force after each reversal against the travel since the onset, ``F*direction`` over the stroke's
    plateau: per record its median and its 10 % and 90 % quantiles over the strokes that reach sliding, on a
    common travel grid (to the shortest of them)."""
    seg = ident.segmentation
    s = seg.strokes
    x, F = record.position, seg.friction
    use = [k for k in range(s.n) if s.after_reversal[k] and s.reaches_sliding[k]]
    reach = min(np.max(np.abs(x[int(s.onset[k]):int(s.stop[k])] - x[int(s.onset[k])])) for k in use)
    grid = np.linspace(0.0, reach, points)
    curves = []
    for k in use:
        a, b = int(s.onset[k]), int(s.stop[k])
        travel = np.maximum.accumulate(np.abs(x[a:b] - x[a]))
        keep = np.concatenate([[True], np.diff(travel) > 0])
        curves.append(np.interp(grid, travel[keep], F[a:b][keep] * s.direction[k] / s.plateau[k]))
    q = np.quantile(np.array(curves), [0.1, 0.5, 0.9], axis=0)
    return pd.DataFrame({"record": record.name, "travel_m": grid, "q10": q[0], "median": q[1],
                         "q90": q[2]}).astype({"record": object})


def dwell_curves(ident: RecordIdentification, record: MotionRecord, points: int = 100) -> pd.DataFrame:
    """The friction during each dwell after a stroke, ``(F - F_start)*direction`` over that stroke's plateau,
    against the time since the dwell began (half a smoothing window in: the smoothed force there still holds
    the motion): per record its median and 10 % and 90 % quantiles over the dwells on a common grid (to the
    shortest dwell)."""
    seg = ident.segmentation
    s = seg.strokes
    starts, stops = seg.dwells["start"].to_numpy(), seg.dwells["stop"].to_numpy()
    after = starts > 0                                    # the lead-in is no dwell after a stroke
    half = seg.window // 2                       # the smoother reaches this far into the motion on each side
    starts, stops = starts[after] + half, stops[after] - half
    length = int(np.min(stops - starts))
    grid = np.linspace(0.0, (length - 1) * record.period, points)
    curves = []
    for a in starts:
        k = int(np.searchsorted(s.stop, a - half, side="right")) - 1   # the stroke the dwell follows
        f = (seg.friction[a:a + length] - seg.friction[a]) * s.direction[k] / s.plateau[k]
        curves.append(np.interp(grid, np.arange(length) * record.period, f))
    q = np.quantile(np.array(curves), [0.1, 0.5, 0.9], axis=0)
    return pd.DataFrame({"record": record.name, "time_s": grid, "q10": q[0], "median": q[1],
                         "q90": q[2]}).astype({"record": object})

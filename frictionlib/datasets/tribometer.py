"""The reciprocating tribometer record (``data/external/tribometer/test_data_2.txt``).

Provenance, licence and the quirks of the file are in the README beside it.
The file is tab-separated with one header line, ``Time [s]``, ``Normal [uN]``,
``Position [mm]``, ``Friction [uN]``, and one sample per line.

:func:`load_tribometer` checks, and reports every failure as a
:class:`~frictionlib.datasets.DataFileError` naming the file and the line:

- the header: four columns with these names; each unit is read from its
  brackets and converted to SI (s; m from mm, um or m; N from uN, mN or N),
  an unknown unit or one of the wrong kind is an error;
- every row: four finite numbers (a truncated last line is an error);
- the sample count, when the caller states it (``expected_samples``) and when the ``manifest.json`` beside
  the file lists it (its provenance: the row count and the SHA-256 of the file's bytes, so a copy truncated
  at a line boundary, or edited in any other way, is refused; the checksum is checked last, after the
  checks that say more);
- plausibility for a tribometer: the position spans at most ``max_stroke`` (0.1 m: mm data under a header
  that says m span hundreds of mm), the normal force stays below ``MAX_NORMAL_FORCE`` and the friction
  below ``MAX_FRICTION_COEFFICIENT`` times the largest normal force (a force column in the wrong unit);
- time: strictly increasing; the sampling period is the median step, which
  must equal ``nominal_period`` (200 Hz for this record). Steps that differ
  from it by more than 1 % are kept, reported in
  :attr:`TribometerRecord.irregular_steps` (line, time, step) and must not
  exceed ``max_irregular_fraction`` of the steps; no step may exceed ``MAX_STEP_FACTOR`` periods (a gap:
  rows cut out of the middle). In ``test_data_2.txt``
  179 steps (0.4 %) between 2.0 s and 3.79 s, while the normal load is
  applied and before the first motion, are 10 ms (one is 9 ms);
  :meth:`TribometerRecord.regular_part` returns the longest stretch sampled at
  the nominal period.

Sign convention of the returned force: ``friction_force_N`` is the friction
force *on the moving specimen* in the direction that resists positive motion,
so in steady sliding it has the sign of the velocity, as the book's
``m*xddot + f = u`` expects. The file's ``Friction`` column has the opposite
sign (its source's example script flips it for the same reason), so the
loader negates it. ``position_m`` keeps the file's origin and sign.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..validation import fraction as check_fraction
from ..validation import nonnegative, positive, positive_int
from ._files import DataFileError, as_path, check_manifest, manifest_entry, parse_float, read_lines, unit_factor

#: column names of the file (without their units) and the quantity each holds
COLUMNS = (("Time", "time"), ("Normal", "force"), ("Position", "length"), ("Friction", "force"))
#: the names of the returned columns (SI)
SI_COLUMNS = ("time_s", "normal_force_N", "position_m", "friction_force_N")
#: the nominal sampling period of the record (200 Hz, stated in its provenance)
NOMINAL_PERIOD = 0.005
#: relative deviation from the nominal period above which a step is irregular
STEP_TOLERANCE = 0.01
#: no step may be longer than this many nominal periods (the record's own irregular steps are 2)
MAX_STEP_FACTOR = 4.0
#: the longest stroke (position span) a reciprocating tribometer record may show [m]; the record's is 0.24 mm
MAX_STROKE = 0.1
#: the largest normal force [N] and friction coefficient (largest |friction| over largest normal force) that
#: are plausible for a tribometer; the record's are 5 N and 0.51
MAX_NORMAL_FORCE = 1e4
MAX_FRICTION_COEFFICIENT = 3.0
SIGN_CONVENTION = ("friction_force_N: friction force on the specimen, positive when it resists positive motion "
                   "(the sign of the velocity in steady sliding); the file's Friction column negated")


@dataclass(frozen=True, eq=False)
class TribometerRecord:
    """A loaded tribometer file (SI units).

    data : DataFrame with columns ``time_s``, ``normal_force_N``, ``position_m``,
        ``friction_force_N`` (one row per sample, file order)
    file_name : the file's name (the folder is not kept, so outputs do not depend on where it lies)
    nominal_period : sampling period [s] the record was checked against
    irregular_steps : DataFrame ``line``, ``time_s``, ``step_s`` of the steps off the nominal period
        (``line`` is the file line of the sample that ends the step)
    sign_convention : how the force is signed (see the module docstring)
    """

    data: pd.DataFrame
    file_name: str
    nominal_period: float
    irregular_steps: pd.DataFrame
    sign_convention: str = SIGN_CONVENTION

    @property
    def n_samples(self) -> int:
        return len(self.data)

    def regular_part(self) -> pd.DataFrame:
        """The longest run of samples whose steps are all the nominal period (a copy, index reset)."""
        time = self.data["time_s"].to_numpy()
        regular = np.abs(np.diff(time) - self.nominal_period) <= STEP_TOLERANCE * self.nominal_period
        # runs of regular steps: run [a, b) of steps covers samples a .. b
        edges = np.flatnonzero(np.diff(np.concatenate([[0], regular.astype(int), [0]])))
        starts, stops = edges[::2], edges[1::2]
        if starts.size == 0:
            raise ValueError(f"{self.file_name}: no two consecutive samples are {self.nominal_period:g} s apart")
        best = int(np.argmax(stops - starts))
        return self.data.iloc[starts[best]:stops[best] + 1].reset_index(drop=True)

    def loaded_interval(self, fraction: float = 0.98) -> tuple[float, float]:
        """First and last time [s] of the regular part at which the normal force is at least ``fraction`` of
        its median over the regular part (the test proper, without loading and unloading)."""
        fraction = positive("fraction", fraction)
        if fraction >= 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        part = self.regular_part()
        normal = part["normal_force_N"].to_numpy()
        loaded = np.flatnonzero(normal >= fraction * np.median(normal))
        time = part["time_s"].to_numpy()
        return float(time[loaded[0]]), float(time[loaded[-1]])

    def motion_record(self, start: float | None = None, stop: float | None = None, name: str | None = None):
        """The regular part between times ``start`` and ``stop`` [s] (default: :meth:`loaded_interval`) as a
        :class:`~frictionlib.identification.records.MotionRecord` (position, measured friction; no drive force)."""
        from ..identification.records import MotionRecord

        part = self.regular_part()
        time = part["time_s"].to_numpy()
        if start is None or stop is None:
            loaded = self.loaded_interval()
            start = loaded[0] if start is None else start
            stop = loaded[1] if stop is None else stop
        keep = (time >= nonnegative("start", start)) & (time <= nonnegative("stop", stop))
        if keep.sum() < 3:
            raise ValueError(f"start={start!r}, stop={stop!r} select fewer than 3 samples of the regular part "
                             f"({time[0]:g} s to {time[-1]:g} s)")
        return MotionRecord(time=time[keep], position=part["position_m"].to_numpy()[keep],
                            friction=part["friction_force_N"].to_numpy()[keep],
                            name=name or self.file_name)


def _parse_header(path, line: str) -> list[float]:
    fields = line.split("\t")
    if len(fields) != len(COLUMNS):
        raise DataFileError(path, 1, f"header has {len(fields)} tab-separated columns, expected {len(COLUMNS)}: "
                                     + ", ".join(f"'{n} [unit]'" for n, _ in COLUMNS))
    factors = []
    for k, ((name, quantity), field) in enumerate(zip(COLUMNS, fields), start=1):
        text = field.strip()
        if not (text.startswith(name + " [") and text.endswith("]")):
            raise DataFileError(path, 1, f"header column {k} is {text!r}, expected '{name} [unit]'")
        unit = text[len(name) + 2:-1]
        factors.append(unit_factor(path, 1, text, quantity, unit))
    return factors


def _check_plausible(path, values: np.ndarray, names: list, max_stroke: float) -> None:
    """Positions and forces (SI) within what a tribometer measures (a column in the wrong unit is not)."""
    position, normal, friction = values[:, 2], np.abs(values[:, 1]), np.abs(values[:, 3])
    stroke = float(position.max() - position.min())
    if stroke > max_stroke:
        raise DataFileError(path, 1, f"the position spans {stroke:.4g} m, more than the {max_stroke:g} m stroke a "
                                     f"tribometer allows: is the unit of {names[2]!r} right?")
    if normal.max() > MAX_NORMAL_FORCE:
        raise DataFileError(path, 1, f"the normal force reaches {normal.max():.4g} N, more than {MAX_NORMAL_FORCE:g} "
                                     f"N: is the unit of {names[1]!r} right?")
    if friction.max() > MAX_FRICTION_COEFFICIENT * normal.max():
        raise DataFileError(path, 1, f"the friction force reaches {friction.max():.4g} N, more than "
                                     f"{MAX_FRICTION_COEFFICIENT:g} times the largest normal force "
                                     f"({normal.max():.4g} N): are the units of {names[3]!r} and {names[1]!r} right?")


def load_tribometer(path, nominal_period: float = NOMINAL_PERIOD, expected_samples: int | None = None,
                    max_irregular_fraction: float = 0.01, max_stroke: float = MAX_STROKE) -> TribometerRecord:
    """Read and check a tribometer file; return it in SI units (checks and sign convention in the module docstring).

    Parameters
    ----------
    path : the file (the book's configuration passes ``data/external/tribometer/test_data_2.txt``)
    nominal_period : the sampling period the median time step must equal [s]
    expected_samples : the number of samples the file must hold (``None``: only the manifest's count, if any)
    max_irregular_fraction : largest share of steps allowed off the nominal period, in [0, 1)
    max_stroke : the longest position span the instrument allows [m]

    Raises
    ------
    DataFileError
        a check of the module docstring failed (the message names the file and line)
    TypeError, ValueError
        an argument out of range
    """
    path = as_path("path", path)
    nominal_period = positive("nominal_period", nominal_period)
    fraction = check_fraction("max_irregular_fraction", max_irregular_fraction, inclusive=True)
    if fraction == 1:
        raise ValueError("max_irregular_fraction must be in [0, 1), got 1.0")
    max_stroke = positive("max_stroke", max_stroke)
    if expected_samples is not None and positive_int("expected_samples", expected_samples) < 2:
        raise ValueError(f"expected_samples must be an integer >= 2 or None, got {expected_samples!r}")
    lines = read_lines(path)
    manifest = manifest_entry(path)
    if not lines:
        raise DataFileError(path, 1, "the file is empty (no header)")
    factors = _parse_header(path, lines[0])
    names = [f.strip() for f in lines[0].split("\t")]
    rows = lines[1:]
    while rows and not rows[-1].strip():       # a final empty line is not a sample
        rows.pop()
    values = np.empty((len(rows), len(COLUMNS)))
    for i, text in enumerate(rows):
        line_no = i + 2
        fields = text.split("\t")
        if len(fields) != len(COLUMNS):
            raise DataFileError(path, line_no, f"{len(fields)} fields, expected {len(COLUMNS)} "
                                               f"(truncated or malformed row {text!r})")
        for k, field in enumerate(fields):
            values[i, k] = parse_float(path, line_no, names[k], field)
    n = len(rows)
    if n < 2:
        raise DataFileError(path, None, f"{n} samples; a record needs at least 2")
    if expected_samples is not None and n != expected_samples:
        raise DataFileError(path, n + 1, f"{n} samples, expected {int(expected_samples)} (truncated or extended file)")
    if manifest is not None and n != manifest["samples"]:
        raise DataFileError(path, n + 1, f"{n} samples, but the manifest beside the file states {manifest['samples']} "
                                         "(truncated or extended file)")
    values *= np.array(factors)
    values[:, 3] = -values[:, 3]                # to the book's sign convention (module docstring)
    time = values[:, 0]
    steps = np.diff(time)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise DataFileError(path, k + 2, f"time {time[k]:g} s does not increase (previous sample {time[k - 1]:g} s)")
    median = float(np.median(steps))
    if abs(median - nominal_period) > STEP_TOLERANCE * nominal_period:
        raise DataFileError(path, None, f"the median time step is {median * 1e3:g} ms, not the nominal sampling "
                                        f"period {nominal_period * 1e3:g} ms")
    off = np.flatnonzero(np.abs(steps - nominal_period) > STEP_TOLERANCE * nominal_period)
    if off.size > fraction * steps.size:
        raise DataFileError(path, int(off[0]) + 3, f"{off.size} of {steps.size} time steps differ from the nominal "
                                                   f"period {nominal_period * 1e3:g} ms (more than "
                                                   f"{fraction:.1%}); the first ends on this line")
    gaps = np.flatnonzero(steps > MAX_STEP_FACTOR * nominal_period)
    if gaps.size:
        k = int(gaps[0])
        raise DataFileError(path, k + 3, f"a gap of {steps[k]:g} s after {time[k]:g} s, more than {MAX_STEP_FACTOR:g} "
                                         f"sampling periods: rows missing?")
    _check_plausible(path, values, names, max_stroke)
    check_manifest(path, manifest)
    irregular = pd.DataFrame({"line": off + 3, "time_s": time[off + 1], "step_s": steps[off]})
    data = pd.DataFrame(values, columns=list(SI_COLUMNS))
    data.attrs["sign_convention"] = SIGN_CONVENTION
    return TribometerRecord(data=data, file_name=path.name, nominal_period=nominal_period, irregular_steps=irregular)

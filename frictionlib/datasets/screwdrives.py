"""The screw-drive experiments (``data/external/screwdrives/experiments/``).

Three drives of A. Mablekos-Alexiou, L. da Cruz and C. Bergeles (provenance,
licence and quirks in the README beside the data): ``driveNo1`` a simple lead
screw, ``driveNo2`` an anti-backlash lead screw (both 2 mm lead), ``driveNo3``
a worm drive. Every file is an export of the Maxon EPOS Studio data recorder:

- a metadata block of ``Key:;value[;value...]`` lines (``Date``, ``Firmware
  Version``, ``EPOS Studio Version``, ``Index``, ``Subindex``, ``Max. samples``,
  ``Recorded samples``, ``Sampling period`` in ms, zero to two ``Scale`` lines,
  ``Trigger``, ``TriggerAttributes``); the ``Trigger`` line is sometimes wrapped
  in CSV quotes;
- the column-name line ``;Velocity actual value averaged;Torque actual value averaged``;
- the unit line ``ms;rpm;%`` (time, motor velocity, motor torque in percent
  of the nominal torque);
- ``Recorded samples`` rows ``time;velocity;torque``.

Three ``driveNo3`` files (``steady_state/0.096kg/1.csv``, ``2.csv``,
``n1.csv``) were re-saved by a spreadsheet: every line ends in ``,,`` and
their first sample row carries a hand note in a third comma field,
e.g. ``0.000;0;-1200,,was -8.9``: the torque cell holds a value far outside
the record and the note gives the value it replaced. The loaders read every
line as one comma-separated record (the EPOS content is its first field) and
handle a row with a note as ``annotated_rows`` says: ``"drop"`` (default; the
sample is left out), ``"restore"`` (the torque noted after ``was`` is put back)
or ``"raise"``. Each annotated row is reported in the returned object
(:class:`AnnotatedRow`: line, raw text, note, action); a note anywhere else is
an error.

Every check failure (metadata, names, units, sample count, sampling period,
uniform and increasing time, numbers) raises a
:class:`~frictionlib.datasets.DataFileError` naming the file and the line.

Units and signs of the returned data: time [s], motor angular velocity
[rad/s], motor torque [N m] (``%/100 * nominal_torque``, 9.84 mN m per 100 %,
the value of the source repository). Signs follow the source repository's
loader, which negates both recorded channels: a positive velocity is the
direction of the runs whose file name has no ``n`` prefix, and in steady
motion the torque has the sign of the velocity (the motor drives against
friction). For the two lead screws the linear equivalents through the lead
``p`` are added: nut velocity ``omega*p/(2 pi)`` [m/s] and the equivalent
nut force ``2 pi T/p`` [N] of a loss-free screw (so the friction seen at the
nut includes the screw's own losses). The worm drive has no such equivalent.
"""
from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.integrate import cumulative_trapezoid

from ..validation import one_of
from ._files import DataFileError, as_path, check_uniform_time, parse_float, read_lines, unit_factor

#: the recorder's percentage unit: 100 % is the motor's nominal torque [N m] (source repository)
NOMINAL_TORQUE = 9.84e-3
RPM = 2.0 * np.pi / 60.0
#: metadata keys of an EPOS recorder export; the first four must be present
REQUIRED_KEYS = ("Date", "Max. samples", "Recorded samples", "Sampling period")
OPTIONAL_KEYS = ("Firmware Version", "EPOS Studio Version", "Index", "Subindex", "Scale", "Trigger",
                 "TriggerAttributes")
COLUMN_NAMES = ("Velocity actual value averaged", "Torque actual value averaged")
UNITS = ("ms", "rpm", "%")
ANNOTATION_ACTIONS = ("drop", "restore", "raise")
SIGN_CONVENTION = ("source repository's convention (both recorded channels negated): positive velocity is the "
                   "direction of the runs whose file name has no 'n'; torque has the sign of the velocity in "
                   "steady motion")
#: a run "moves" in a direction on the samples faster than this fraction of its peak speed, that way ...
MOVING_FRACTION = 0.5
#: ... and a start-stop run moves both ways on at least this share of its samples each (14 % to 25 % in the
#: six exports), while a steady-state run moves against its commanded direction on none (0 in all 108 runs)
DIRECTION_SHARE = 0.05
_NOTE_VALUE = re.compile(r"^\s*was\s+(-?\d+(?:\.\d+)?)\s*$")
_RUN_NAME = re.compile(r"^(n?)(\d+)\.csv$")


@dataclass(frozen=True)
class ScrewDrive:
    """One drive of the set: ``name`` (its folder), ``kind``, screw ``lead`` [m] (``None``: no
    linear equivalent) and the motor's ``nominal_torque`` [N m] (100 % of the recorder)."""

    name: str
    kind: str
    lead: float | None
    nominal_torque: float = NOMINAL_TORQUE


DRIVES = {
    "driveNo1": ScrewDrive("driveNo1", "simple lead screw", 2e-3),
    "driveNo2": ScrewDrive("driveNo2", "anti-backlash lead screw", 2e-3),
    "driveNo3": ScrewDrive("driveNo3", "worm drive", None),
}


def screw_drive(drive) -> ScrewDrive:
    """A :class:`ScrewDrive` from itself or its name (``"driveNo1"``, ``"driveNo2"``, ``"driveNo3"``)."""
    if isinstance(drive, ScrewDrive):
        return drive
    if isinstance(drive, str) and drive in DRIVES:
        return DRIVES[drive]
    raise ValueError(f"drive must be a ScrewDrive or one of {sorted(DRIVES)}, got {drive!r}")


@dataclass(frozen=True)
class AnnotatedRow:
    """A sample row with a hand note: file ``line``, the ``raw`` line text, the ``note`` and the ``action`` taken."""

    file_name: str
    line: int
    raw: str
    note: str
    action: str


@dataclass(frozen=True, eq=False)
class EposRecord:
    """One checked EPOS recorder export, in the recorder's own units and signs.

    metadata : key -> tuple of the values after the key (``Scale`` may repeat: its values are joined)
    time_ms, velocity_rpm, torque_percent : the kept samples (after ``annotated_rows``)
    sampling_period_ms : the stated ``Sampling period``
    recorded_samples : the stated ``Recorded samples`` (rows in the file, annotated ones included)
    annotations : the :class:`AnnotatedRow` of the file
    """

    file_name: str
    metadata: dict
    time_ms: np.ndarray
    velocity_rpm: np.ndarray
    torque_percent: np.ndarray
    sampling_period_ms: float
    recorded_samples: int
    annotations: tuple


def _split(path, line_no: int, text: str) -> tuple[str, str]:
    """(EPOS content, note) of one line read as a comma-separated record."""
    try:
        fields = next(csv.reader([text]))
    except csv.Error as exc:
        raise DataFileError(path, line_no, f"unreadable line ({exc})") from None
    if not fields:
        return "", ""
    extra = [f for f in fields[1:] if f.strip()]
    return fields[0], ",".join(extra)


def _int_value(path, line_no: int, key: str, values) -> int:
    if len(values) != 1 or not values[0].strip().isdigit():
        raise DataFileError(path, line_no, f"{key!r} must hold one non-negative integer, got {';'.join(values)!r}")
    return int(values[0])


def read_epos(path, annotated_rows: str = "drop") -> EposRecord:
    """Read and check one EPOS recorder export (format and checks in the module docstring)."""
    path = as_path("path", path)
    one_of("annotated_rows", annotated_rows, ANNOTATION_ACTIONS)
    lines = read_lines(path)
    metadata, meta_lines = {}, {}
    k = 0
    while True:
        if k >= len(lines):
            raise DataFileError(path, k + 1, "end of file inside the metadata block: no column-name line "
                                             f"';{';'.join(COLUMN_NAMES)}'")
        content, note = _split(path, k + 1, lines[k])
        if note:
            raise DataFileError(path, k + 1, f"unexpected note {note!r} outside the sample rows")
        if content.startswith(";"):
            break
        key, sep, rest = content.partition(":;")
        if not sep or key not in REQUIRED_KEYS + OPTIONAL_KEYS:
            raise DataFileError(path, k + 1, f"not a metadata line of an EPOS recorder export: {content!r}")
        values = tuple(rest.split(";"))
        metadata[key] = metadata.get(key, ()) + values
        meta_lines[key] = k + 1
        k += 1
    missing = [key for key in REQUIRED_KEYS if key not in metadata]
    if missing:
        raise DataFileError(path, k + 1, f"the metadata block lacks {missing}")
    names = tuple(content.split(";")[1:])
    if names != COLUMN_NAMES:
        raise DataFileError(path, k + 1, f"column names {names}, expected {COLUMN_NAMES}")
    if k + 1 >= len(lines):
        raise DataFileError(path, k + 2, f"end of file: no unit line {';'.join(UNITS)!r}")
    unit_line, note = _split(path, k + 2, lines[k + 1])
    units = tuple(unit_line.split(";"))
    if note or len(units) != 3:
        raise DataFileError(path, k + 2, f"unit line {lines[k + 1]!r}, expected {';'.join(UNITS)!r}")
    for column, unit, expected in zip(("time",) + COLUMN_NAMES, units, UNITS):
        if unit != expected:
            raise DataFileError(path, k + 2, f"column {column!r} has unit {unit!r}, expected {expected!r}")
    unit_factor(path, k + 2, "time", "time", units[0])
    recorded = _int_value(path, meta_lines["Recorded samples"], "Recorded samples", metadata["Recorded samples"])
    max_samples = _int_value(path, meta_lines["Max. samples"], "Max. samples", metadata["Max. samples"])
    if recorded > max_samples:
        raise DataFileError(path, meta_lines["Recorded samples"], f"Recorded samples {recorded} > Max. samples "
                                                                  f"{max_samples}")
    period_values = metadata["Sampling period"]
    if len(period_values) != 1:
        raise DataFileError(path, meta_lines["Sampling period"], f"Sampling period must be one number [ms], got "
                                                                 f"{';'.join(period_values)!r}")
    period = parse_float(path, meta_lines["Sampling period"], "Sampling period", period_values[0])
    if period <= 0:
        raise DataFileError(path, meta_lines["Sampling period"], f"Sampling period must be > 0 ms, got {period:g}")
    first = k + 3                                  # file line of the first sample
    rows = lines[k + 2:]
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) != recorded:
        raise DataFileError(path, first + len(rows) - 1 if rows else first,
                            f"{len(rows)} sample rows, but the metadata states Recorded samples: {recorded} "
                            "(truncated or extended file)")
    values, keep, annotations = np.empty((recorded, 3)), np.ones(recorded, dtype=bool), []
    for i, text in enumerate(rows):
        line_no = first + i
        content, note = _split(path, line_no, text)
        fields = content.split(";")
        if len(fields) != 3:
            raise DataFileError(path, line_no, f"{len(fields)} fields, expected 3 (time;velocity;torque): {text!r}")
        for j, (column, field) in enumerate(zip(("time",) + COLUMN_NAMES, fields)):
            values[i, j] = parse_float(path, line_no, column, field)
        if note:
            if annotated_rows == "raise":
                raise DataFileError(path, line_no, f"annotated sample row {text!r} (annotated_rows='raise')")
            if annotated_rows == "drop":
                keep[i] = False
                action = "dropped: the sample is left out (its torque cell was edited by hand)"
            else:
                match = _NOTE_VALUE.match(note)
                if not match:
                    raise DataFileError(path, line_no, f"note {note!r} does not read 'was <torque>': cannot restore")
                action = f"restored: torque {values[i, 2]:g} % replaced by the noted {match.group(1)} %"
                values[i, 2] = float(match.group(1))
            annotations.append(AnnotatedRow(file_name=path.name, line=line_no, raw=text, note=note, action=action))
    time_ms = values[:, 0]
    tolerance = 1.1e-3 + 1e-6 * period            # the recorder prints 3 decimals of ms
    check_uniform_time(path, first, time_ms * 1e-3, period * 1e-3, tolerance * 1e-3)
    return EposRecord(file_name=path.name, metadata=metadata, time_ms=time_ms[keep], velocity_rpm=values[keep, 1],
                      torque_percent=values[keep, 2], sampling_period_ms=period, recorded_samples=recorded,
                      annotations=tuple(annotations))


def _check_drive_path(path: Path, drive: ScrewDrive) -> None:
    named = [part for part in path.parts if part in DRIVES]
    if named and named[-1] != drive.name:
        raise ValueError(f"path {str(path)!r} lies in the folder of {named[-1]}, but drive is {drive.name}")


def _si_table(record: EposRecord, drive: ScrewDrive) -> pd.DataFrame:
    omega = -record.velocity_rpm * RPM                          # sign convention: module docstring
    torque = -record.torque_percent / 100.0 * drive.nominal_torque
    table = pd.DataFrame({"time_s": record.time_ms * 1e-3, "motor_velocity_rad_s": omega, "motor_torque_Nm": torque})
    if drive.lead is not None:
        table["nut_velocity_m_s"] = omega * drive.lead / (2.0 * np.pi)
        table["nut_force_equivalent_N"] = torque * 2.0 * np.pi / drive.lead
    table.attrs["sign_convention"] = SIGN_CONVENTION
    return table


@dataclass(frozen=True, eq=False)
class DriveRun:
    """One loaded run of a screw drive (SI, signs of the module docstring).

    drive : the :class:`ScrewDrive`
    kind : ``"steady_state"`` or ``"start_stop"``
    commanded_speed_rpm : the motor speed in the file name (signed for steady-state runs: ``n`` = negative;
        the magnitude for start-stop runs, which move both ways)
    data : DataFrame ``time_s``, ``motor_velocity_rad_s``, ``motor_torque_Nm`` (+ ``nut_velocity_m_s``,
        ``nut_force_equivalent_N`` for a lead screw; + ``motor_angle_rad``, ``nut_position_m`` for start-stop runs)
    record : the checked :class:`EposRecord` in the recorder's units
    """

    drive: ScrewDrive
    kind: str
    commanded_speed_rpm: float
    data: pd.DataFrame
    record: EposRecord
    sign_convention: str = SIGN_CONVENTION

    @property
    def file_name(self) -> str:
        return self.record.file_name

    @property
    def annotations(self) -> tuple:
        return self.record.annotations

    @property
    def sampling_period(self) -> float:
        return self.record.sampling_period_ms * 1e-3

    def motion_record(self, linear: bool = False, name: str | None = None):
        """A start-stop run as a :class:`~frictionlib.identification.records.MotionRecord`: motor angle [rad] and
        torque [N m], or with ``linear`` the nut position [m] and equivalent force [N] (lead screws only)."""
        from ..identification.records import MotionRecord

        if self.kind != "start_stop":
            raise ValueError(f"{self.file_name}: only start-stop runs are motion records (this is {self.kind})")
        if linear and self.drive.lead is None:
            raise ValueError(f"linear=True needs a lead screw; {self.drive.name} ({self.drive.kind}) has no lead")
        columns = ("nut_position_m", "nut_force_equivalent_N") if linear else ("motor_angle_rad", "motor_torque_Nm")
        units = ("m", "N") if linear else ("rad", "N m")
        return MotionRecord(time=self.data["time_s"].to_numpy(), position=self.data[columns[0]].to_numpy(),
                            drive_force=self.data[columns[1]].to_numpy(), position_unit=units[0],
                            force_unit=units[1], name=name or f"{self.drive.name}/start_stop/{self.file_name}")


def _run_speed(path: Path) -> float:
    match = _RUN_NAME.match(path.name)
    if not match:
        raise ValueError(f"{path}: a run's file name must be '<rpm>.csv' or 'n<rpm>.csv', got {path.name!r}")
    return (-1.0 if match.group(1) else 1.0) * float(match.group(2))


def _direction_shares(data: pd.DataFrame) -> tuple[float, float]:
    """Shares of the samples moving forward / backward faster than ``MOVING_FRACTION`` of the peak speed."""
    v = data["motor_velocity_rad_s"].to_numpy()
    peak = float(np.max(np.abs(v)))
    if peak == 0:
        return 0.0, 0.0
    return float(np.mean(v > MOVING_FRACTION * peak)), float(np.mean(v < -MOVING_FRACTION * peak))


def load_steady_state_run(path, drive, annotated_rows: str = "drop") -> DriveRun:
    """One constant-speed run (``steady_state/<load>/<rpm>.csv``) of ``drive`` (a :class:`ScrewDrive` or its name).

    Beyond the file checks of :func:`read_epos`, the mean recorded velocity
    must have the sign of the speed in the file name (after the sign convention), and the run must not
    move against it on more than ``DIRECTION_SHARE`` of its samples (a start-stop run does).
    """
    path, drive = as_path("path", path), screw_drive(drive)
    _check_drive_path(path, drive)
    commanded = _run_speed(path)
    record = read_epos(path, annotated_rows)
    data = _si_table(record, drive)
    mean_rpm = float(data["motor_velocity_rad_s"].mean()) / RPM
    if mean_rpm * commanded <= 0:
        raise DataFileError(path, None, f"mean velocity {mean_rpm:.3g} rpm does not have the sign of the commanded "
                                        f"{commanded:g} rpm of the file name")
    forward, backward = _direction_shares(data)
    against = backward if commanded > 0 else forward
    if against > DIRECTION_SHARE:
        raise DataFileError(path, None, f"the run moves against its commanded direction on {against:.0%} of its "
                                        f"samples (a steady-state run: at most {DIRECTION_SHARE:.0%}); a start-stop "
                                        "run? (load_start_stop_run)")
    return DriveRun(drive=drive, kind="steady_state", commanded_speed_rpm=commanded, data=data, record=record)


def load_start_stop_run(path, drive, annotated_rows: str = "drop") -> DriveRun:
    """One start-stop run (``start_stop/<rpm>.csv``) of ``drive``; adds the motor angle [rad] (and the nut
    position [m] of a lead screw) integrated from the averaged velocity (trapezoidal rule, 0 at the start):
    the recorder logs no position. The run must move both ways, each on at least ``DIRECTION_SHARE`` of its
    samples (a steady-state run moves one way only)."""
    path, drive = as_path("path", path), screw_drive(drive)
    _check_drive_path(path, drive)
    speed = _run_speed(path)
    if speed < 0:
        raise ValueError(f"{path}: start-stop runs are named by their speed magnitude, got {path.name!r}")
    record = read_epos(path, annotated_rows)
    data = _si_table(record, drive)
    shares = _direction_shares(data)
    if min(shares) < DIRECTION_SHARE:
        raise DataFileError(path, None, f"a start-stop run moves both ways, this one on {shares[0]:.0%} of its samples "
                                        f"forward and {shares[1]:.0%} backward (at least {DIRECTION_SHARE:.0%} each "
                                        "expected); a steady-state run? (load_steady_state_run)")
    data["motor_angle_rad"] = cumulative_trapezoid(data["motor_velocity_rad_s"], data["time_s"], initial=0.0)
    if drive.lead is not None:
        data["nut_position_m"] = data["motor_angle_rad"] * drive.lead / (2.0 * np.pi)
    return DriveRun(drive=drive, kind="start_stop", commanded_speed_rpm=speed, data=data, record=record)


@dataclass(frozen=True, eq=False)
class SteadyStateFolder:
    """A drive's steady-state folder: ``table`` (one row per run, sorted by commanded speed), the ``runs``
    in that order and every :class:`AnnotatedRow` of the folder in ``annotations``."""

    drive: ScrewDrive
    table: pd.DataFrame
    runs: tuple
    annotations: tuple
    sign_convention: str = SIGN_CONVENTION

    def annotation_table(self) -> pd.DataFrame:
        """The annotated rows (file, line, raw text, note, action)."""
        return pd.DataFrame([a.__dict__ for a in self.annotations],
                            columns=["file_name", "line", "raw", "note", "action"]).astype(object)


def load_steady_state_folder(folder, drive, annotated_rows: str = "drop") -> SteadyStateFolder:
    """Every ``*.csv`` run of a steady-state folder (e.g. ``.../driveNo1/steady_state/0.096kg``) as one tidy table.

    Columns: ``file``, ``commanded_speed_rpm`` (signed), ``direction`` (+1/-1), ``n_samples``,
    ``mean_velocity_rad_s``, ``std_velocity_rad_s``, ``mean_torque_Nm``, ``std_torque_Nm`` (standard
    deviations over the run's samples), and for a lead screw ``mean_nut_velocity_m_s`` and
    ``mean_nut_force_equivalent_N``.
    """
    folder, drive = as_path("folder", folder), screw_drive(drive)
    if not folder.is_dir():
        raise ValueError(f"folder {str(folder)!r} is not a directory")
    files = sorted(folder.glob("*.csv"), key=lambda p: (_run_speed(p), p.name))
    if not files:
        raise ValueError(f"folder {str(folder)!r} holds no *.csv run")
    runs = tuple(load_steady_state_run(f, drive, annotated_rows) for f in files)
    rows = []
    for run in runs:
        d = run.data
        row = {"file": run.file_name, "commanded_speed_rpm": run.commanded_speed_rpm,
               "direction": int(np.sign(run.commanded_speed_rpm)), "n_samples": len(d),
               "mean_velocity_rad_s": d["motor_velocity_rad_s"].mean(),
               "std_velocity_rad_s": d["motor_velocity_rad_s"].std(ddof=1),
               "mean_torque_Nm": d["motor_torque_Nm"].mean(), "std_torque_Nm": d["motor_torque_Nm"].std(ddof=1)}
        if drive.lead is not None:
            row["mean_nut_velocity_m_s"] = d["nut_velocity_m_s"].mean()
            row["mean_nut_force_equivalent_N"] = d["nut_force_equivalent_N"].mean()
        rows.append(row)
    table = pd.DataFrame(rows).astype({"file": object})
    table.attrs["sign_convention"] = SIGN_CONVENTION
    return SteadyStateFolder(drive=drive, table=table, runs=runs,
                             annotations=tuple(a for run in runs for a in run.annotations))

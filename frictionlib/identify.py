"""Identify the friction of your own stage from a log: ``python -m frictionlib.identify RECORD.csv ...``.

The log is a delimited text table (comma, semicolon or tab; the separator is
detected) with a header row. Name its columns (or give their 0-based
numbers): ``--time``, ``--position`` and either ``--force`` (the drive force
or motor torque ``u``) or ``--friction`` (a directly measured friction
force). ``--time-scale``, ``--position-scale`` and ``--force-scale``
multiply the columns into SI (s, m, N; with ``--rotary`` rad and N m): for a
position in mm give ``--position-scale 1e-3``. ``--mass`` gives the moving
mass (else it is estimated); ``--start``/``--stop`` cut the record [s, after
scaling]. The report (:func:`frictionlib.identification.report.identification_report`)
is printed and, with ``--out``, written as JSON. Bad input (a missing
column, a non-uniform time, a flipped sign, an implausible unit) ends with
one line naming the problem and exit status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from .identification.motion_record import MotionRecord
from .identification.outcomes import IdentificationWarning
from .identification.records import RecordSettings
from .identification.report import format_report, identification_report

__all__ = ["main", "read_record"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m frictionlib.identify",
                                description="Identify mass, friction maps, GMS/LuGre and the SMC variables from a "
                                            "servo log (a delimited text table with a header row).")
    p.add_argument("record", help="the log: a delimited text table (comma, semicolon or tab) with a header row")
    p.add_argument("--time", required=True, help="time column (name or 0-based number)")
    p.add_argument("--position", required=True, help="position column (name or 0-based number)")
    force = p.add_mutually_exclusive_group(required=True)
    force.add_argument("--force", help="drive force (motor torque with --rotary) column")
    force.add_argument("--friction", help="measured friction force column (instead of --force)")
    for name, what in (("time", "s"), ("position", "m (rad with --rotary)"), ("force", "N (N m with --rotary)")):
        p.add_argument(f"--{name}-scale", type=float, default=1.0, metavar="FACTOR",
                       help=f"multiplies the {name} column into {what} (default 1)")
    p.add_argument("--rotary", action="store_true", help="the record is rotary: rad and N m (mass in kg m^2)")
    p.add_argument("--mass", type=float, help="moving mass [kg] (kg m^2 with --rotary); default: estimated")
    p.add_argument("--start", type=float, help="first time kept [s, after --time-scale]")
    p.add_argument("--stop", type=float, help="last time kept [s, after --time-scale]")
    p.add_argument("--holdout", type=float, default=0.5,
                   help="share of the record GMS and LuGre are fitted on; the rest validates them (default 0.5)")
    p.add_argument("--no-models", action="store_true", help="skip the GMS and LuGre fits")
    p.add_argument("--bootstrap", type=int, default=200, help="bootstrap replicates of the intervals (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    p.add_argument("--name", help="the record's name in the report (default: the file name)")
    p.add_argument("--out", help="write the report as JSON to this file")
    return p


def _column(table: pd.DataFrame, option: str, key: str) -> np.ndarray:
    if key in table.columns:
        series = table[key]
    elif key.isdigit() and int(key) < table.shape[1]:
        series = table.iloc[:, int(key)]
    else:
        raise ValueError(f"--{option} {key!r} is not a column of the record; its columns are "
                         + ", ".join(repr(str(c)) for c in table.columns))
    values = pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise ValueError(f"--{option} {key!r}: {bad.size} rows are not numbers (first: data row {bad[0] + 1}, "
                         f"{series.iloc[bad[0]]!r})")
    return values


def _scale(option: str, value: float) -> float:
    if not math.isfinite(value) or value == 0:
        raise ValueError(f"--{option} must be a finite, non-zero factor, got {value!r}")
    return value


def read_record(args) -> MotionRecord:
    """The record the arguments describe, in SI."""
    path = Path(args.record)
    if not path.is_file():
        raise ValueError(f"no such file: {args.record}")
    try:
        table = pd.read_csv(path, sep=None, engine="python")
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"{path.name} is not a delimited text table with a header row: {exc}") from exc
    time = _column(table, "time", args.time) * _scale("time-scale", args.time_scale)
    if time.size > 1 and np.all(np.diff(time) < 0):
        raise ValueError(f"--time {args.time!r} decreases throughout: is it the time column?")
    position = _column(table, "position", args.position) * _scale("position-scale", args.position_scale)
    kind = "force" if args.force is not None else "friction"
    force = _column(table, kind, getattr(args, kind)) * _scale("force-scale", args.force_scale)
    keep = np.ones(time.size, dtype=bool)
    if args.start is not None:
        keep &= time >= args.start
    if args.stop is not None:
        keep &= time <= args.stop
    if keep.sum() < 3:
        raise ValueError(f"--start {args.start} and --stop {args.stop} keep {int(keep.sum())} samples of the record "
                         f"({time[0]:g} s to {time[-1]:g} s)")
    units = ("rad", "N m") if args.rotary else ("m", "N")
    return MotionRecord(time=time[keep], position=position[keep], drive_force=force[keep] if kind == "force" else None,
                        friction=force[keep] if kind == "friction" else None, position_unit=units[0],
                        force_unit=units[1], name=args.name or path.name)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    warnings.simplefilter("ignore", IdentificationWarning)      # they are in the report
    try:
        record = read_record(args)
        settings = RecordSettings(mass=args.mass, fit_models=not args.no_models, n_bootstrap=args.bootstrap,
                                  bootstrap_seed=args.seed)
        report = identification_report(record, settings, holdout=args.holdout)
    except (ValueError, TypeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    # the library names its settings; the command names its options
    report = json.loads(json.dumps(report, allow_nan=False).replace("settings.mass", "--mass"))
    print(format_report(report))
    if args.out:
        Path(args.out).write_text(json.dumps(report, indent=1, allow_nan=False) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

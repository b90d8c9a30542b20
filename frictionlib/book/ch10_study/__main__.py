"""``python -m frictionlib.book.ch10_study``: the full study into ``data/study/`` (``make study``), with a progress bar."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from frictionlib.book.ch10_study.engine import CONNECT_TIMEOUT, SCHEDULER_ENV, SERIAL, SchedulerUnreachable, check_scheduler
from frictionlib.book.ch10_study.report import run_study
from frictionlib.book.ch10_study.validation import validate_stored
from frictionlib.book.config import BookConfig

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):       # one line, no usage block
        self.exit(2, f"{self.prog}: error: {message}\n")


def _count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return n


def _seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = 0.0
    if not 0 < x < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text!r}")
    return x


def _folder(text: str) -> Path:
    path = Path(text)
    for p in (path, *path.parents):             # the folder, or the first of its parents that exists
        if p.exists():
            if not p.is_dir():
                raise argparse.ArgumentTypeError(f"must name a folder, but {str(p)!r} is a file")
            break
    return path


def main(argv=None) -> None:
    parser = _Parser(prog="python -m frictionlib.book.ch10_study", description=__doc__)
    parser.add_argument("--out", type=_folder, default=None, help="the study folder (default: the configuration's study folder, data/study)")
    parser.add_argument("--scheduler", default=None,
                        help=f"a dask scheduler address, or 'serial' (default: ${SCHEDULER_ENV}, else a LocalCluster)")
    parser.add_argument("--connect-timeout", type=_seconds, default=CONNECT_TIMEOUT,
                        help=f"seconds to wait for the scheduler to answer (default {CONNECT_TIMEOUT:g})")
    parser.add_argument("--workers", type=_count, default=2, help="LocalCluster worker processes (default 2)")
    parser.add_argument("--setups", type=_count, default=None, help="sample size (default: the space file's)")
    parser.add_argument("--no-inverse", action="store_true", help="skip the inverse search")
    parser.add_argument("--no-validation", action="store_true",
                        help="skip the validation of the shortcuts (validation.csv)")
    parser.add_argument("--validation-only", action="store_true",
                        help="only the validation, on the study already stored in --out")
    args = parser.parse_args(argv)
    address = args.scheduler or os.environ.get(SCHEDULER_ENV)
    if address and address != SERIAL:
        try:
            check_scheduler(address, args.connect_timeout)
        except SchedulerUnreachable as exc:
            sys.exit(f"{parser.prog}: error: {exc}")
    config = BookConfig.load()
    out = config.study if args.out is None else args.out
    if args.validation_only:
        print(validate_stored(config, out, scheduler=args.scheduler, workers=args.workers, progress=True))
        return
    manifest = run_study(config, out, scheduler=args.scheduler, workers=args.workers, progress=True,
                         n_setups=args.setups, inverse=not args.no_inverse,
                         validation=not args.no_validation)
    print(f"study: {manifest['n_setups']} setups in {out}")


if __name__ == "__main__":
    main()

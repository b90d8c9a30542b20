"""``python -m frictionlib.book.ch10_study``: the full study into ``data/study/`` (``make study``), with a progress bar."""
from __future__ import annotations

import argparse

from frictionlib.book.config import BookConfig
from frictionlib.book.ch10_study.engine import SCHEDULER_ENV
from frictionlib.book.ch10_study.report import run_study

__all__ = []


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m frictionlib.book.ch10_study", description=__doc__)
    parser.add_argument("--out", default=None, help="the study folder (default: the configuration's study folder, data/study)")
    parser.add_argument("--scheduler", default=None,
                        help=f"a dask scheduler address, or 'serial' (default: ${SCHEDULER_ENV}, else a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    parser.add_argument("--setups", type=int, default=None, help="sample size (default: the space file's)")
    parser.add_argument("--no-inverse", action="store_true", help="skip the inverse search")
    parser.add_argument("--no-validation", action="store_true",
                        help="skip the validation of the shortcuts (validation.csv)")
    parser.add_argument("--validation-only", action="store_true",
                        help="only the validation, on the study already stored in --out")
    args = parser.parse_args(argv)
    config = BookConfig.load()
    out = config.study if args.out is None else args.out
    if args.validation_only:
        from frictionlib.book.ch10_study.validation import validate_stored
        print(validate_stored(config, out, scheduler=args.scheduler, workers=args.workers, progress=True))
        return
    manifest = run_study(config, out, scheduler=args.scheduler, workers=args.workers, progress=True,
                         n_setups=args.setups, inverse=not args.no_inverse,
                         validation=not args.no_validation)
    print(f"study: {manifest['n_setups']} setups in {out}")


if __name__ == "__main__":
    main()

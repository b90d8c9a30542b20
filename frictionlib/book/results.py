"""The derived results of the book: one folder, written only by the pipeline, read by the chapters.

A :class:`ResultStore` is a folder (the repository's ``data/results/``, or any
other, e.g. a temporary folder when the tests regenerate everything). Pipeline
steps (:mod:`frictionlib.book.pipeline`) write their products through it; chapters
and later steps read them through it. Reading a product that is not there
raises :class:`MissingResultError`, which names the file, the pipeline step
that produced it (from the folder's manifest, :mod:`frictionlib.book.manifest`)
and the command to run; nothing falls back to a default.

Formats, stated once: tables are CSV written with ``float_format="%.10g"``
(ten significant figures: far below every interval the book prints, and a
stable text form for the regeneration check); parameter sets and small
records are indented JSON; figures are PNG.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from frictionlib.book import manifest
from frictionlib.params import read_json, write_json

__all__ = ["CSV_FLOAT_FORMAT", "MissingResultError", "ResultStore"]

#: text form of the floats in result tables
CSV_FLOAT_FORMAT = "%.10g"


class MissingResultError(FileNotFoundError):
    """A derived result that has not been produced (yet) in this store."""


class ResultStore:
    """Read and write the derived results in ``folder`` (see the module docstring)."""

    def __init__(self, folder: str | Path):
        if not isinstance(folder, (str, Path)) or (isinstance(folder, str) and not folder):
            raise TypeError(f"folder must be a folder path (str or Path), got {folder!r}")
        self.folder = Path(folder)

    def __repr__(self) -> str:
        return f"ResultStore({str(self.folder)!r})"

    def path(self, name: str) -> Path:
        """Where the product ``name`` lives (it may not exist)."""
        if not isinstance(name, str) or not name or Path(name).is_absolute() or ".." in Path(name).parts:
            raise ValueError(f"name must be a file name inside the results folder, got {name!r}")
        return self.folder / name

    def exists(self, name: str) -> bool:
        return self.path(name).is_file()

    def require(self, name: str) -> Path:
        """The path of ``name``, or :class:`MissingResultError` naming the step (from the folder's manifest)
        and the command that produce it."""
        path = self.path(name)
        if path.is_file():
            return path
        step = manifest.producer(self.folder, name)
        made_by = f"; it is produced by the pipeline step {step!r}" if step else ""
        raise MissingResultError(
            f"{path} is missing{made_by}: run `make results` "
            f"(or `python -m frictionlib.book.pipeline --results {self.folder}`)")

    # -- generic readers and writers ------------------------------------------------------
    def read_json(self, name: str, key: str | None = None):
        return read_json(self.require(name), key)

    def write_json(self, name: str, d) -> Path:
        return write_json(self.path(name), d)

    def read_csv(self, name: str) -> pd.DataFrame:
        path = self.require(name)
        try:
            return pd.read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise ValueError(f"{path}: not a readable CSV table ({exc})") from None

    def write_csv(self, name: str, df: pd.DataFrame) -> Path:
        if not isinstance(df, pd.DataFrame):
            raise TypeError(f"df must be a pandas DataFrame, got {type(df).__name__}")
        path = self.path(name)
        path.parent.mkdir(parents=True, exist_ok=True)
        df.to_csv(path, index=False, float_format=CSV_FLOAT_FORMAT, lineterminator="\n")
        return path

    def read_params(self, name: str, cls, key: str | None = None):
        """A :class:`~frictionlib.params.ParameterSet` stored as JSON (optionally under ``key``)."""
        source = name if key is None else f"{name}[{key!r}]"
        return cls.from_dict(self.read_json(name, key), source=source)

    def write_params(self, name: str, params, description: str | None = None) -> Path:
        d = params.to_dict()
        if description:
            d = {"description": description, **d}
        return self.write_json(name, d)

    def figure_path(self, name: str) -> Path:
        """Where a figure product is written (the folder is created)."""
        path = self.path(name)
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    # -- the products several chapters share ----------------------------------------------
    def identified_gms(self):
        """The GMS identified from the plant (chapter 2): :class:`~frictionlib.friction.GMSParams`."""
        from frictionlib.friction.gms import GMSParams
        return self.read_params("gms_identified.json", GMSParams)

    def presliding_range(self) -> float:
        """The plant's presliding range [m] (chapter 2): the displacement after a reversal at which its friction
        is back within the v1 tolerance of its sliding level (``presliding_range.json``; the scan over reversal
        speeds and the protocol are in the same file, ``read_json("presliding_range.json")``)."""
        from frictionlib.validation import positive
        return positive("distance", self.read_json("presliding_range.json", "distance"))

    def v1_law(self):
        """The fitted design law ``v1(A, f)`` (chapter 4): :class:`~frictionlib.uncertainty_band.V1Law`."""
        from frictionlib.uncertainty_band import V1Law
        return self.read_params("v1_law.json", V1Law)

    def v1_calibration_record(self):
        """The whole closed-loop calibration record of chapter 4 (step ``v1_closed_loop``):
        :class:`~frictionlib.uncertainty_band.V1Calibration` (the factor, the design method it applies
        to, the seeds, and the paired RMS ratio to the design with its interval); :meth:`v1_calibration`
        gives the factor alone."""
        from frictionlib.uncertainty_band import V1Calibration
        return self.read_params("v1_calibration.json", V1Calibration)

    def tuned_controllers(self) -> dict:
        """The tuned controller parameter sets (chapter 3), ``{name: ParameterSet}``."""
        from frictionlib.controllers import load_parameter_sets
        return load_parameter_sets(self.require("controllers_tuned.json"))

    def tuned(self, key: str):
        """One tuned controller parameter set (chapter 3)."""
        sets = self.tuned_controllers()
        if key not in sets:
            raise KeyError(f"{self.path('controllers_tuned.json')} has no parameter set {key!r}; "
                           f"it holds {sorted(sets)}")
        return sets[key]

    def v1_calibration(self) -> float:
        """The closed-loop calibration of the band (chapter 4's step ``v1_closed_loop``): the factor
        ``v1 / designed v1`` with the least mean RMS tracking error on the paper's reference,
        ``v1_calibration.json`` key ``"factor"`` (a positive number)."""
        name = "v1_calibration.json"
        factor = self.read_json(name, "factor")
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not factor > 0:
            raise ValueError(f"{self.path(name)}: 'factor' must be a number > 0, got {factor!r}")
        return float(factor)

    def identified_smc(self):
        """The SMC whose friction variables were identified from measurements (chapter 7):
        :class:`~frictionlib.controllers.SlidingModeParams` from ``smc_identified.json`` entry ``"SMC"``."""
        from frictionlib.controllers import SlidingModeParams
        name = "smc_identified.json"
        entry = self.read_json(name, "SMC")
        if not isinstance(entry, dict) or entry.get("type") != "SlidingMode":
            raise ValueError(f"{self.path(name)}: entry 'SMC' must be a SlidingMode parameter set")
        entry = {k: v for k, v in entry.items() if k != "type"}
        return SlidingModeParams.from_dict(entry, source=f"{name}['SMC']")

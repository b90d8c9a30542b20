"""Chapter 9's settings: which real records are used and how (the input section ``data/real_friction.json``)."""
from __future__ import annotations

from dataclasses import dataclass

from frictionlib.datasets import DRIVES
from frictionlib.identification import RecordSettings
from frictionlib.identification.smc_variables import Estimate
from frictionlib.params import ParameterSet
from frictionlib.validation import fraction, instance, one_of, positive, positive_int

__all__ = ["SECTION", "RECORD_SETTINGS", "RealDataSettings", "load_settings", "estimate_row"]

SECTION = "real_friction"


@dataclass(frozen=True)
class RealDataSettings(ParameterSet):
    """Which records are used and how (``data/real_friction.json``, entry ``data``; its description)."""

    tribometer_file: str
    tribometer_samples: int
    holdout_fraction: float = 0.5
    element_counts: tuple = (1, 2, 3)
    asperity_substeps: int = 10
    drives: tuple = ("driveNo1", "driveNo2", "driveNo3")
    payload_folder: str = "0.096kg"
    payload_mass: float = 0.096
    gravity: float = 9.81
    annotated_rows: str = "drop"
    curve_points: int = 60
    peak_threshold: float = 0.01

    def __post_init__(self):
        instance("tribometer_file", self.tribometer_file, str)
        positive_int("tribometer_samples", self.tribometer_samples)
        object.__setattr__(self, "holdout_fraction", fraction("holdout_fraction", self.holdout_fraction))
        counts = tuple(positive_int("element_counts", n) for n in self.element_counts)
        if not counts or len(set(counts)) != len(counts):
            raise ValueError(f"element_counts must be distinct positive integers, got {self.element_counts!r}")
        object.__setattr__(self, "element_counts", counts)
        positive_int("asperity_substeps", self.asperity_substeps)
        drives = tuple(self.drives)
        for d in drives:
            one_of("drives", d, tuple(DRIVES))
        object.__setattr__(self, "drives", drives)
        instance("payload_folder", self.payload_folder, str)
        object.__setattr__(self, "payload_mass", positive("payload_mass", self.payload_mass))
        object.__setattr__(self, "gravity", positive("gravity", self.gravity))
        one_of("annotated_rows", self.annotated_rows, ("drop", "restore", "raise"))
        object.__setattr__(self, "peak_threshold", fraction("peak_threshold", self.peak_threshold))
        if positive_int("curve_points", self.curve_points) < 2:
            raise ValueError(f"curve_points must be >= 2, got {self.curve_points}")


#: the identification settings of each use of the real records (keys of ``real_friction.json``)
RECORD_SETTINGS = {"tribometer": "tribometer_identification", "drive": "drive_identification",
                   "start_stop": "start_stop_identification"}


def load_settings(config) -> tuple[RealDataSettings, dict]:
    """``(data settings, {use: RecordSettings})`` from the configuration's ``real_friction`` section;
    the uses are ``tribometer``, ``drive`` and ``start_stop``."""
    data = config.section(SECTION, RealDataSettings, key="data")
    records = {use: config.section(SECTION, RecordSettings, key=key) for use, key in RECORD_SETTINGS.items()}
    if data.element_counts and records["tribometer"].n_elements not in data.element_counts:
        raise ValueError(f"{SECTION}.json: tribometer_identification.n_elements "
                         f"({records['tribometer'].n_elements}) must be one of data.element_counts "
                         f"{data.element_counts}")
    return data, records


def estimate_row(group: str, name: str, e: Estimate, unit: str, **extra) -> dict:
    return {"set": group, "variable": name, "value": e.value, "low": e.ci_low, "high": e.ci_high, "unit": unit,
            **extra}



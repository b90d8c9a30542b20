"""Loaders of the real friction measurements in ``data/external/`` (provenance and licences beside the data).

- :mod:`~frictionlib.datasets.tribometer`: the reciprocating tribometer record
  (time, normal force, position, friction force).
- :mod:`~frictionlib.datasets.screwdrives`: the three screw drives' EPOS recorder
  exports (steady-state runs, start-stop runs) and a drive's steady-state folder as
  one table.

Every loader takes the file or folder as an explicit argument, returns SI units
with the sign convention stated in the returned object, and raises
:class:`DataFileError` (a ``ValueError``) naming the file and line of any problem.
"""
from ._files import DataFileError
from .screwdrives import (DRIVES, AnnotatedRow, DriveRun, EposRecord, ScrewDrive, SteadyStateFolder,
                          load_start_stop_run, load_steady_state_folder, load_steady_state_run, read_epos,
                          screw_drive)
from .tribometer import TribometerRecord, load_tribometer

__all__ = ["DRIVES", "AnnotatedRow", "DataFileError", "DriveRun", "EposRecord", "ScrewDrive", "SteadyStateFolder",
           "TribometerRecord", "load_start_stop_run", "load_steady_state_folder", "load_steady_state_run",
           "load_tribometer", "read_epos", "screw_drive"]

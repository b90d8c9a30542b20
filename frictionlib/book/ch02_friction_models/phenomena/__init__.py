"""Friction phenomena of the asperity-level plant (chapter 2): computation only.

One function per figure or table, taking the plant's parameters (``config.plant``
or a variant of it) and its settings as arguments; each returns a small frozen
dataclass with the data behind the figure and the numbers the chapter and the
tests quote (``table()`` where the chapter shows a table). The drawing is in
:mod:`frictionlib.book.ch02_friction_models.figures`.

- :mod:`.presliding`: hysteresis with non-local memory (:func:`presliding_memory`),
  the plant's presliding range (:func:`book_presliding_range`), friction
  against velocity at small displacement, the paper's Figure 2
  (:func:`presliding_band`, :func:`figure2`);
- :mod:`.sliding`: the Stribeck curve from contact ageing (:func:`steady_sliding`),
  frictional lag, break-away against the force rate, static friction against
  dwell time;
- :mod:`.stick_slip`: the spring-driven slider (:func:`stick_slip`);
- :mod:`.step_size`: the plant step (:func:`step_size_convergence`);
- :mod:`.steps`: the pipeline step ``friction_phenomena`` (presliding range,
  scorecard check of the paper's Figure 2).

Two ways of moving the contact are used: prescribed motion (``model.drive``)
for curves that are functions of the displacement or of a prescribed speed,
and the 1 kg mass under a force or pulled through a spring, with the plant
integrator's scheme (:mod:`frictionlib.plant`).
"""
from frictionlib.plant import advance, simulate_open_loop, simulate_spring_drive  # noqa: F401 (moved to plant)
from frictionlib.book.ch02_friction_models.phenomena.common import check_plant, parameter_table, piecewise_path, population_seeds  # noqa: F401
from frictionlib.book.ch02_friction_models.phenomena.presliding import Figure2Settings, PreslidingBand, PreslidingMemory, PreslidingRangeSettings, book_presliding_range, figure2, figure2_surfaces, presliding_band, presliding_memory, presliding_range_table, v1_tolerance
from frictionlib.book.ch02_friction_models.phenomena.sliding import BreakAway, DwellTime, FrictionalLag, SteadySliding, break_away_vs_rate, dwell_time, frictional_lag, steady_sliding
from frictionlib.book.ch02_friction_models.phenomena.step_size import StepSizeConvergence, step_size_convergence  # noqa: F401
from frictionlib.book.ch02_friction_models.phenomena.stick_slip import DRIVE_SPEEDS, StickSlip, stick_slip  # noqa: F401
from frictionlib.book.ch02_friction_models.phenomena import steps  # noqa: F401,E402  (declares the pipeline step)

__all__ = ["advance", "simulate_open_loop", "simulate_spring_drive", "check_plant", "parameter_table",
           "piecewise_path", "population_seeds", "Figure2Settings", "PreslidingBand", "PreslidingMemory",
           "PreslidingRangeSettings", "book_presliding_range", "figure2", "figure2_surfaces",
           "presliding_band", "presliding_memory", "presliding_range_table", "v1_tolerance", "BreakAway",
           "DwellTime", "FrictionalLag", "SteadySliding", "break_away_vs_rate", "dwell_time",
           "frictional_lag", "steady_sliding", "StepSizeConvergence", "step_size_convergence",
           "DRIVE_SPEEDS", "StickSlip", "stick_slip", "steps"]

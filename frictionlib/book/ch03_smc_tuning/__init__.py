"""Chapter 3 (``chapters/03_smc_tuning.ipynb``): tuning the controllers, the paper's Figure 7 and Table 2.

The loop is the book's shared setup (:class:`frictionlib.book.loop.TrackingLoop`,
built from the configuration): the book's plant, a digital controller sampled
with a zero-order hold, the plant integrated with ``substeps`` steps per
period, the filtered random reference; the compared schemes are the scheme
table's (:mod:`frictionlib.book.schemes`). Errors are measured after the
reference's transient window. Modules:

- :mod:`.smc_design`: the SMC's friction variables from the plant's friction;
- :mod:`.tuning`: the tuning protocol and the batched searches (step ``tuning``);
- :mod:`.table2`: the paper's Table 2 over many references, the step-size check;
- :mod:`.checks`: the Figure 7 run, the initial-offset check, the feedforward
  check, the linear loop at the tuned gains;
- :mod:`.steps`: the pipeline steps ``tuning`` and ``table2`` and their products.

The drawing is :mod:`frictionlib.book.ch03_smc_tuning.figures`.
"""
from frictionlib.book.ch03_smc_tuning import checks  # noqa: F401
from frictionlib.book import loop
from frictionlib.book.ch03_smc_tuning import smc_design
from frictionlib.book.ch03_smc_tuning import steps
from frictionlib.book.ch03_smc_tuning import table2
from frictionlib.book.ch03_smc_tuning import tables
from frictionlib.book.ch03_smc_tuning import tuning
from frictionlib.book.ch03_smc_tuning.checks import FigureRun, feedforward_check, figure_run, largest_settling_offset, offset_sweep, pure_p_linear_stability, tuned_parameter_table
from frictionlib.book.loop import TrackingLoop, error_measures, run_guarded  # noqa: F401
from frictionlib.book.ch03_smc_tuning.smc_design import SMCVariables, derive_smc_variables, plant_smc_variables  # noqa: F401
from frictionlib.book.ch03_smc_tuning.steps import read_smc_variables, tracking_loop  # noqa: F401
from frictionlib.book.ch03_smc_tuning.table2 import Table2Settings, band_statistics, control_table, run_schemes, step_precision, step_size_check, summary
from frictionlib.book.ch03_smc_tuning.tuning import CandidateRuns, TuningProtocol, tune_all  # noqa: F401

__all__ = ["checks", "loop", "smc_design", "steps", "table2", "tables", "tuning", "FigureRun",
           "feedforward_check", "figure_run", "largest_settling_offset", "offset_sweep",
           "pure_p_linear_stability", "tuned_parameter_table", "TrackingLoop", "error_measures",
           "run_guarded", "SMCVariables", "derive_smc_variables", "plant_smc_variables",
           "read_smc_variables", "tracking_loop", "Table2Settings", "band_statistics", "control_table",
           "run_schemes", "step_precision", "step_size_check", "summary", "CandidateRuns", "TuningProtocol",
           "tune_all"]

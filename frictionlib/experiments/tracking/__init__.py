"""Chapter 3: tuning the controllers, the paper's Figure 7 and Table 2.

The loop is the book's shared setup (:class:`.loop.TrackingLoop`, built from
the configuration): a 1 kg mass on the asperity plant, a digital controller at
``T = 1 ms`` with a zero-order hold, the plant integrated with ``substeps``
steps per period, the filtered random reference. Errors are measured after
the reference's transient window. Modules:

- :mod:`.loop`: the schemes and their labels, the loop, guarded batched runs;
- :mod:`.smc_design`: the SMC's friction variables from the plant's friction;
- :mod:`.tuning`: the tuning protocol and the batched searches (step ``tuning``);
- :mod:`.table2`: the paper's Table 2 over many references, the step-size check;
- :mod:`.checks`: the Figure 7 run, the initial-offset check, the feedforward
  check, the linear loop at the tuned gains;
- :mod:`.steps`: the pipeline steps ``tuning`` and ``table2`` and their products.

The drawing is :mod:`frictionlib.figures.tracking`.
"""
from . import checks, loop, smc_design, steps, table2, tables, tuning  # noqa: F401
from .checks import (FigureRun, feedforward_check, figure_run, largest_settling_offset, offset_sweep,  # noqa: F401
                     pure_p_linear_stability, tuned_parameter_table)
from .loop import LABELS, PAPER_SCHEMES, SCHEMES, TrackingLoop, error_measures, run_guarded  # noqa: F401
from .smc_design import SMCVariables, derive_smc_variables, plant_smc_variables  # noqa: F401
from .steps import read_smc_variables, tracking_loop  # noqa: F401
from .table2 import (Table2Settings, band_statistics, control_table, run_schemes, step_precision,  # noqa: F401
                     step_size_check, summary)
from .tuning import CandidateRuns, TuningProtocol, tune_all  # noqa: F401

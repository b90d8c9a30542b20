"""Chapter 5: robustness to an input disturbance and to measurement noise.

The paper's second simulation adds a Gaussian force to the control input and
reports (its Table 3 and Figure 8) that the P+feedforward loses about a factor
of five in RMS error while the sliding mode controller is hardly affected.
This package repeats it on the book's plant with the tuned controllers of
chapter 3, over a Monte Carlo of paired references and disturbances, and asks
what the paper leaves open: how far the verdict depends on the size and the
spectrum of the disturbance, and what a measured, quantised position does.

Modules (computation only; the drawing is :mod:`frictionlib.book.ch05_noise_robustness.figures`):

- :mod:`.common`: the settings (``data/noise_robustness.json``), the loop and
  its Monte Carlo pairs built from the configuration (:func:`noise_loop`), our
  reading of "5 %", the batched runs and the paired intervals;
- :mod:`.table3`: the paper's Table 3 and Figure 8 (pipeline step ``table3``);
- :mod:`.sweeps`: the disturbance level and bandwidth sweep and the SMC's gain
  margin (steps ``noise_sweeps``, ``noise_gain_margin``);
- :mod:`.estimation`: velocity estimators behind a measured position (step
  ``noise_estimators``).

The chapter reads the products of these steps through ``config.results`` and
reruns only the example pair behind its figures.
"""
from frictionlib.book.ch05_noise_robustness.common import SCHEMES, SECTION, WHITE, NoiseExperimentSettings, NoiseLoop, RunBlock, check_seeds, disturbance_cells, noise_loop, nominal_control_force, paired_ratios, regime_misjudgement, run_blocks, scaled_smc_parameters, setup_table, summarise, switching_gains
from frictionlib.book.ch05_noise_robustness.estimation import VELOCITY_SOURCES, VelocityTraces, estimator_comparison, estimator_runs, estimator_table, make_estimator, sensor_label, velocity_traces
from frictionlib.book.ch05_noise_robustness.sweeps import claim_cells, claim_table, disturbance_sweep, gain_margin_sweep, onset_cells, onset_table, sweep_cells
from frictionlib.book.ch05_noise_robustness.table3 import MEASURES, READINGS, Figure8Runs, Table3Result, disturbance_readings, example_ratios, figure8_runs, paper_table3, readings_table, scheme_ratio, scheme_runs, scorecard_rows, table3_display, table3_runs, table3_summary

__all__ = [name for name in dir() if not name.startswith("_")]

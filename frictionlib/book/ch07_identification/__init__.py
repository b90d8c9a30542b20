"""Chapter 7: identifying the SMC variables ``F_s, f_p, f_s`` and the ``v1`` law from simulated measurements.

- :mod:`.protocol`: the settings (``data/identification.json`` with chapter 4's
  ``v1`` tolerance and design method, the setup's mass and loop) and the simulated
  experiments, recorded with the book's measurement model;
- :mod:`.study`: the identification of every repeat, the tables, the premise
  check and the consistent band, the closed loop with identified variables;
- :mod:`.products`: the pipeline step ``identification`` and :func:`load_results`,
  which the chapter calls; the drawing is :mod:`frictionlib.book.ch07_identification.figures`.
"""
from frictionlib.book.ch07_identification import report  # noqa: F401
from frictionlib.book.ch07_identification.products import IdentificationResults, load_results, paired_ratios, produce_identification  # noqa: F401
from frictionlib.book.ch07_identification.protocol import ChapterSettings, ExperimentRecords, IdentificationExperiments, experiment_runs, load_settings, run_protocol, surface_seeds
from frictionlib.book.ch07_identification.study import CONSISTENT, MODEL, STEADY, VARIANTS, IdentificationStudy, PremiseCheck, break_away_table, comparison_table, identification_study, identified_smc, identify_records, loop_record, premise_check, protocol_table, ramp_traces, sliding_runs_table, smc_comparison, speed_range_table, uncertainty_check, v1_points

__all__ = ["report", "IdentificationResults", "load_results", "paired_ratios", "produce_identification",
           "ChapterSettings", "ExperimentRecords", "IdentificationExperiments", "experiment_runs",
           "load_settings", "run_protocol", "surface_seeds", "CONSISTENT", "MODEL", "STEADY", "VARIANTS",
           "IdentificationStudy", "PremiseCheck", "break_away_table", "comparison_table",
           "identification_study", "identified_smc", "identify_records", "loop_record", "premise_check",
           "protocol_table", "ramp_traces", "sliding_runs_table", "smc_comparison", "speed_range_table",
           "uncertainty_check", "v1_points"]

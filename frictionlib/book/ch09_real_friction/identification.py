"""The pipeline step ``real_friction_identification``: the real data sets identified (chapter 9)."""
from __future__ import annotations

import dataclasses

import pandas as pd

from frictionlib.book import pipeline
from frictionlib.identification import identify_record
from frictionlib.book.ch09_real_friction.drives import asymmetry_table, drive_curves, drive_map_table, drive_points, drive_runs, drive_smc_rows, identify_drive, start_stop_attempts
from frictionlib.book.ch09_real_friction.phenomena import asperity_along, dwell_curves, phenomena_numbers, phenomena_table, transition_curves
from frictionlib.book.ch09_real_friction.settings import estimate_row, load_settings
from frictionlib.book.ch09_real_friction.tribometer import MODELS_FILE, element_table, identify_tribometer, model_parameter_table, models_json, tribometer_record, v1_design_table

__all__ = ["IDENTIFICATION_PRODUCTS", "produce_real_identification"]

IDENTIFICATION_PRODUCTS = (
    MODELS_FILE, "real_model_parameters.csv", "real_validation.csv", "real_elements.csv", "real_smc_variables.csv",
    "real_transitions.csv", "real_phenomena_numbers.csv", "real_phenomena.csv", "real_v1_design.csv",
    "real_drive_maps.csv", "real_drive_points.csv", "real_drive_curves.csv", "real_drive_asymmetry.csv",
    "real_start_stop.csv", "real_tribometer_regimes.csv", "real_dwells.csv",
    "real_drive_runs.csv")


@pipeline.step("real_friction_identification", produces=list(IDENTIFICATION_PRODUCTS))
def produce_real_identification(config) -> None:
    """Identify the real data sets (chapter 9): maps, fits, validations, SMC variables, the asperity comparison."""
    data, settings = load_settings(config)
    store = config.results
    record = tribometer_record(config, data)
    tribo = identify_tribometer(record, data, settings["tribometer"])
    store.write_json(MODELS_FILE, models_json(tribo))
    store.write_csv("real_model_parameters.csv", model_parameter_table(tribo))
    store.write_csv("real_validation.csv", tribo.validation_table())
    store.write_csv("real_elements.csv", element_table(tribo, data.element_counts, settings["tribometer"]))
    regimes = tribo.whole.segmentation.table()
    store.write_csv("real_tribometer_regimes.csv", regimes)
    # the asperity plant along the same path, identified the same way
    plant_record = asperity_along(config.plant, record, data.asperity_substeps)
    plant = identify_record(plant_record, dataclasses.replace(settings["tribometer"], fit_models=False))
    numbers = phenomena_numbers(tribo.whole, record, plant, plant_record)
    store.write_csv("real_phenomena_numbers.csv", numbers)
    store.write_csv("real_phenomena.csv", phenomena_table(numbers, settings["tribometer"], data.peak_threshold))
    store.write_csv("real_transitions.csv", pd.concat([transition_curves(tribo.whole, record),
                                                       transition_curves(plant, plant_record)], ignore_index=True))
    store.write_csv("real_dwells.csv", pd.concat([dwell_curves(tribo.whole, record),
                                                  dwell_curves(plant, plant_record)], ignore_index=True))
    store.write_csv("real_v1_design.csv", v1_design_table(config, tribo))
    # the screw drives
    drives = [identify_drive(config, data, settings["drive"], name) for name in data.drives]
    store.write_csv("real_drive_runs.csv", drive_runs(drives))
    store.write_csv("real_drive_maps.csv", drive_map_table(drives))
    store.write_csv("real_drive_points.csv", drive_points(drives))
    store.write_csv("real_drive_curves.csv", drive_curves(drives, data.curve_points))
    store.write_csv("real_drive_asymmetry.csv", asymmetry_table(drives, data))
    store.write_csv("real_start_stop.csv", start_stop_attempts(config, data, settings["start_stop"]))
    rows = tribo.smc_rows()
    rows += [estimate_row("asperity plant (tribometer path)", var, e, unit) for var, e, unit in (
        ("F_s", plant.smc.static_friction, "N"), ("f_p", plant.smc.sliding_uncertainty, "N"),
        ("f_s", plant.smc.presliding_uncertainty, "N"), ("d", plant.smc.presliding_distance, "m"),
        ("kappa", plant.smc.kappa, "m^0.5"))]
    rows += drive_smc_rows(drives)
    store.write_csv("real_smc_variables.csv", pd.DataFrame(rows).astype({"set": object, "variable": object,
                                                                         "unit": object}))

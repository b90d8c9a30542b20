"""The GMS identified from the asperity plant (chapter 2): data and figures.

:func:`gms_fit_report` returns everything the chapter shows: the identified
parameters (loaded from ``data/gms_identified.json``, or identified afresh by
:func:`frictionlib.identification.gms_fit.identify_gms_from_plant`), the
responses of the plant and of the identified GMS to the same identification
protocol, and the residual table. One plot helper per figure, each ending
with :func:`frictionlib.plotting.show`:

- :func:`plot_virgin_curve`: virgin presliding curves;
- :func:`plot_steady_sliding_fit`: steady-sliding force vs speed;
- :func:`plot_speed_step`: force after a step of the sliding speed;
- :func:`plot_hysteresis_loop`: presliding loops that were not used in the fit.
"""
from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .. import plotting
from ..friction.gms import GMS, GMSParams
from ..identification.gms_fit import (IDENTIFIED_FILE, ExperimentData, GMSExperimentSettings,
                                      identify_gms_from_plant, load_plant, residual_table, run_experiments)
from ..params import data_path

UM = 1e6   # m -> um for axis labels and table columns
MM = 1e3   # m/s -> mm/s
MS = 1e3   # s -> ms


@dataclass(frozen=True, eq=False)
class GMSFitReport:
    """The identified GMS against the plant.

    params: the identified :class:`GMSParams`. plant, gms: responses of the plant and
    of the identified GMS to the protocol of ``settings``. residuals: RMS residual
    per experiment (N) and relative to the plant's peak-to-peak force in it.
    """

    params: GMSParams
    settings: GMSExperimentSettings
    plant: ExperimentData
    gms: ExperimentData
    residuals: pd.DataFrame

    def element_table(self) -> pd.DataFrame:
        """One row per GMS element: stiffness, weight, and break point at the ramp speed."""
        p = self.params
        level = abs(float(p.stribeck(self.settings.ramp_speed)))
        return pd.DataFrame({"element": np.arange(1, p.n_elements + 1), "k (N/m)": p.k, "alpha": p.alpha,
                             "break point (um)": p.alpha * level / p.k * UM})

    def parameter_table(self) -> pd.DataFrame:
        """The scalar GMS parameters with units (speeds in mm/s)."""
        p = self.params
        rows = [("sum k_i", p.stiffness, "N/m"), ("Fc", p.Fc, "N"), ("Fs", p.Fs, "N"),
                ("Vs", p.Vs * MM, "mm/s"), ("delta", p.delta, "-"), ("C", p.C, "N/s"),
                ("sigma2", p.sigma2, "N s/m")]
        table = pd.DataFrame(rows, columns=["parameter", "value", "unit"])
        # object dtype for the text columns (display.table cannot test pandas' string dtype)
        return table.astype({"parameter": object, "unit": object})


def gms_fit_report(refit: bool = False, settings: GMSExperimentSettings | None = None,
                   name: str = IDENTIFIED_FILE) -> GMSFitReport:
    """Identified GMS vs the plant on the identification protocol.

    With ``refit=False`` (the default) the stored parameters ``data/<name>`` are
    used if the file exists; otherwise (or with ``refit=True``) the
    identification runs and rewrites the file. The plant and the GMS are then
    both run through the protocol, so the figures and the residual table show
    what the stored parameters do.
    """
    settings = settings or GMSExperimentSettings()
    if refit or not data_path(name).exists():
        result = identify_gms_from_plant(settings=settings, name=name)
        return GMSFitReport(params=result.params, settings=settings, plant=result.plant_data,
                            gms=result.model_data, residuals=result.residuals)
    params = GMSParams.load(name)
    plant_data = run_experiments(load_plant(), settings)
    gms_data = run_experiments(GMS(params), settings)
    return GMSFitReport(params=params, settings=settings, plant=plant_data, gms=gms_data,
                        residuals=residual_table(plant_data, gms_data))


def plot_virgin_curve(report: GMSFitReport) -> None:
    """Force along the slow ramp from rest: plant and identified GMS."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    ax.plot(report.plant.virgin_x * UM, report.plant.virgin_force, color="k", label="asperity plant")
    ax.plot(report.gms.virgin_x * UM, report.gms.virgin_force, color="C3", ls="--",
            label=f"GMS, {report.params.n_elements} elements")
    ax.set_xlabel("displacement from rest (um)")
    ax.set_ylabel("friction force (N)")
    ax.set_title(f"virgin curve at {report.settings.ramp_speed * MM:g} mm/s")
    ax.legend(loc="lower right")
    fig.tight_layout()
    plotting.show(fig)


def plot_steady_sliding_fit(report: GMSFitReport) -> None:
    """Steady-sliding force vs speed: plant means (with the junction-noise band) and the GMS curve."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    plant = report.plant
    order = np.argsort(np.abs(plant.sliding_speed))
    v = np.abs(plant.sliding_speed[order])
    f = np.sign(plant.sliding_speed[order]) * plant.sliding_force[order]
    spread = plant.sliding_spread[order]
    ax.fill_between(v * MM, f - spread, f + spread, color="0.6", alpha=0.3, label="plant +-1 std")
    ax.semilogx(v * MM, f, "ko", ms=4, label="asperity plant (mean)")
    dense = np.geomspace(v.min(), v.max(), 200)
    ax.semilogx(dense * MM, report.params.steady_sliding(dense), color="C3",
                label="GMS: s(v) + sigma2 v")
    ax.set_xlabel("sliding speed (mm/s)")
    ax.set_ylabel("friction force (N)")
    ax.set_title("steady sliding")
    ax.legend()
    fig.tight_layout()
    plotting.show(fig)


def plot_speed_step(report: GMSFitReport) -> None:
    """Force after a step of the sliding speed, up and down (plant averaged over the repeats)."""
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.6), sharey=True)
    v0, v1 = report.settings.step_speeds
    t = report.plant.step_time
    for row, ax, (a, b) in zip((0, 1), axes, ((v0, v1), (v1, v0))):
        ax.plot(t * MS, report.plant.step_force[row], color="k", lw=0.8, label="asperity plant")
        ax.plot(t * MS, report.gms.step_force[row], color="C3", ls="--", label="GMS")
        ax.set_xlabel("time from the step (ms)")
        ax.set_title(f"{a * MM:g} -> {b * MM:g} mm/s")
    axes[0].set_ylabel("friction force (N)")
    axes[0].legend()
    fig.tight_layout()
    plotting.show(fig)


def plot_hysteresis_loop(report: GMSFitReport) -> None:
    """Presliding loops under a decaying sinusoid (not used in the fit): plant and GMS."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    ax.plot(report.plant.loop_x * UM, report.plant.loop_force, color="k", lw=0.9, label="asperity plant")
    ax.plot(report.gms.loop_x * UM, report.gms.loop_force, color="C3", ls="--", lw=0.9, label="GMS")
    ax.set_xlabel("displacement (um)")
    ax.set_ylabel("friction force (N)")
    ax.set_title("presliding loops (validation)")
    ax.legend(loc="lower right")
    fig.tight_layout()
    plotting.show(fig)


# ---------------------------------------------------------------------------------------------
# pipeline

from .. import pipeline  # noqa: E402  (the step declaration sits next to the computation it runs)


@pipeline.step("gms_identified", produces=["gms_identified.json"])
def produce_identified_gms(config) -> None:
    """The GMS the feedforward uses, identified from the book's plant (chapter 2)."""
    from ..friction.asperity import AsperityModel
    from ..identification.gms_fit import DEFAULT_N_ELEMENTS, identify_gms

    result = identify_gms(AsperityModel(config.plant), DEFAULT_N_ELEMENTS, GMSExperimentSettings())
    table = result.residuals.set_index("experiment")
    description = (
        f"GMS identified from the asperity plant by frictionlib.identification.gms_fit.identify_gms "
        f"(n_elements={DEFAULT_N_ELEMENTS}, default GMSExperimentSettings): steady sliding -> Fc, Fs, Vs, "
        "delta, sigma2; virgin presliding curve -> k, alpha; speed step -> C. Relative RMS residuals: "
        + ", ".join(f"{exp} {row.relative:.3g}" for exp, row in table.iterrows()))
    config.results.write_params("gms_identified.json", result.params, description=description)

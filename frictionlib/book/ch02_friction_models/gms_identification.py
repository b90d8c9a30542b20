"""The GMS identified from the asperity plant (chapter 2): its report, and what the GMS clamp changes.

- The pipeline step ``gms_identified`` identifies the GMS that the feedforward
  uses (:func:`frictionlib.identification.gms_fit.identify_gms` on the plant)
  and stores it; everything else reads it from the store
  (``config.results.identified_gms()``).
- :func:`gms_fit_report` runs the plant and a given GMS (the stored one)
  through the identification protocol, for the chapter's figures and the
  residual table; it identifies nothing.
- :func:`clamp_comparison` runs the GMS with the book's clamp and with the two
  literal readings of the published equations (:data:`frictionlib.friction.gms.AGAINST_MOTION`):
  through a fast reversal after slow sliding, where they differ, and along
  every reference of the book as the P+FF's feedforward, where the book uses it.

The drawing is in :mod:`frictionlib.book.ch02_friction_models.figures_gms`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.book import pipeline
from frictionlib.controllers import PFeedforward, PFeedforwardParams
from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.friction.base import FrictionModel
from frictionlib.friction.gms import AGAINST_MOTION, GMS, GMSParams
from frictionlib.identification.gms_fit import DEFAULT_N_ELEMENTS, ExperimentData, GMSExperimentSettings, identify_gms, residual_table, run_experiments
from frictionlib.references import Reference
from frictionlib.units import MM, UM
from frictionlib.validation import instance, positive

__all__ = ["GMSFitReport", "gms_fit_report", "ClampComparison", "clamp_comparison", "clamp_feedforward",
           "produce_identified_gms"]


@dataclass(frozen=True, eq=False)
class GMSFitReport:
    """A GMS against the plant on the identification protocol.

    params: the :class:`GMSParams` (the identified one). plant, gms: responses of the plant and
    of the GMS to the protocol of ``settings``. residuals: RMS residual per experiment (N) and
    relative to the plant's peak-to-peak force in it. plant_stiffness: the plant's initial
    presliding stiffness ``sum k_i`` (N/m).
    """

    params: GMSParams
    settings: GMSExperimentSettings
    plant: ExperimentData
    gms: ExperimentData
    residuals: pd.DataFrame
    plant_stiffness: float

    def element_table(self) -> pd.DataFrame:
        """One row per GMS element: stiffness, weight, and break point at the ramp speed (µm)."""
        p = self.params
        level = abs(float(p.stribeck(self.settings.ramp_speed)))
        return pd.DataFrame({"element $i$": np.arange(1, p.n_elements + 1), "$k_i$ (N/m)": p.k,
                             "$\\alpha_i$": p.alpha, "break point $\\alpha_i|s(v)|/k_i$ (µm)": p.alpha * level / p.k * UM})

    def parameter_table(self) -> pd.DataFrame:
        """The scalar GMS parameters with units (speeds in mm/s)."""
        p = self.params
        rows = [("$\\sum k_i$", "initial presliding stiffness", p.stiffness, "N/m"),
                ("$F_c$", "Coulomb level", p.Fc, "N"), ("$F_{\\mathrm{st}}$", "static level", p.Fs, "N"),
                ("$V_s$", "Stribeck velocity", p.Vs * MM, "mm/s"), ("$\\xi$", "Stribeck exponent", p.delta, "–"),
                ("$C$", "attraction parameter", p.C, "N/s"), ("$\\sigma_2$", "viscous coefficient", p.sigma2, "N s/m")]
        return pd.DataFrame(rows, columns=["symbol", "parameter", "value", "unit"]).astype(
            {"symbol": object, "parameter": object, "unit": object})

    def residual_table(self) -> pd.DataFrame:
        """The residuals as the reader reads them."""
        r = self.residuals
        return pd.DataFrame({"experiment": r["experiment"].to_numpy(dtype=object),
                             "used in the fit": r["fitted"].to_numpy(),
                             "samples": r["n_samples"].to_numpy(),
                             "RMS residual (N)": r["rms_N"].to_numpy(),
                             "relative to the plant's range": r["relative"].to_numpy()})

    def residual(self, experiment: str, column: str = "relative") -> float:
        """One residual (``column`` of :attr:`residuals`) of the named experiment."""
        table = self.residuals.set_index("experiment")
        if experiment not in table.index:
            raise KeyError(f"no experiment {experiment!r}; the experiments are {list(table.index)}")
        return float(table.loc[experiment, column])


def gms_fit_report(plant: AsperityParams | FrictionModel, params: GMSParams,
                   settings: GMSExperimentSettings | None = None) -> GMSFitReport:
    """The plant and the GMS ``params`` (read by the caller from ``config.results.identified_gms()``)
    run through the identification protocol of ``settings`` (default: the protocol of the identification)."""
    model = AsperityModel(plant) if isinstance(plant, AsperityParams) else instance("plant", plant, FrictionModel)
    params = instance("params", params, GMSParams)
    settings = instance("settings", GMSExperimentSettings() if settings is None else settings,
                        GMSExperimentSettings)
    plant_data = run_experiments(model, settings)
    gms_data = run_experiments(GMS(params), settings)
    stiffness = model.presliding_stiffness()
    return GMSFitReport(params=params, settings=settings, plant=plant_data, gms=gms_data,
                        residuals=residual_table(plant_data, gms_data),
                        plant_stiffness=float("nan") if stiffness is None else float(stiffness[0]))


# ---------------------------------------------------------------------------------------------
# what the clamp changes

@dataclass(frozen=True, eq=False)
class ClampComparison:
    """The GMS with the clamp and with the two literal readings (``readings``, :data:`AGAINST_MOTION`).

    Reversal (prescribed): sliding at ``-slow_speed``, then the velocity ramps
    linearly to ``+fast_speed`` within ``ramp`` seconds; ``t`` [s] and
    ``displacement`` [m] from the reversal (where the velocity crosses zero),
    ``force[r]`` [N] for reading ``r``. ``reversal_difference[r]``: the largest
    ``|F_r - F_clamp|`` over the run [N]. Feedforward: the P+FF's friction
    feedforward along every reference run (``feedforward_runs`` of them), with the
    GMS in each reading; ``feedforward_difference[r]`` is the largest
    ``|f_r - f_clamp|`` over every run and sample [N], ``feedforward_rms`` the RMS
    of the clamp's feedforward force [N]. ``faster_difference[r]``: the same with
    the attraction parameter ``C`` multiplied by ``relaxation_factor`` (a GMS whose
    slipping elements follow their capacity ``relaxation_factor`` times faster).
    """

    readings: tuple
    slow_speed: float
    fast_speed: float
    ramp: float
    t: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    reversal_difference: np.ndarray
    feedforward_runs: int
    feedforward_difference: np.ndarray
    feedforward_rms: float
    relaxation_factor: float
    faster_difference: np.ndarray

    def difference(self, reading: str, where: str = "reversal") -> float:
        """The largest difference [N] of ``reading`` from the clamp: ``where`` = "reversal", "feedforward"
        or "faster" (the feedforward with the faster relaxation)."""
        if reading not in self.readings:
            raise ValueError(f"reading must be one of {self.readings}, got {reading!r}")
        values = {"reversal": self.reversal_difference, "feedforward": self.feedforward_difference,
                  "faster": self.faster_difference}
        if where not in values:
            raise ValueError(f"where must be one of {tuple(values)}, got {where!r}")
        return float(values[where][self.readings.index(reading)])


def _reversal_motion(slow: float, fast: float, ramp: float, h: float, slide: float, after: float):
    """Positions of the reversal (from rest) and the sample where the velocity crosses zero."""
    n_slide, n_ramp, n_after = (int(round(d)) for d in (slide / slow / h, ramp / h, after / fast / h))
    v = np.concatenate([np.full(n_slide, -slow), np.linspace(-slow, fast, n_ramp), np.full(n_after, fast)])
    x = np.concatenate([[0.0], np.cumsum(v * h)])
    zero = n_slide + int(np.argmax(v[n_slide:] > 0))     # first step with a positive velocity
    return x, zero


def clamp_comparison(params: GMSParams, reference: Reference, feedforward: PFeedforwardParams,
                     slow_speed: float = 3e-4, fast_speed: float = 3e-3, ramp: float = 1e-3,
                     h: float = 1e-5, slide: float = 0.2e-3, after: float = 0.1e-3,
                     shown_before: float = 5e-3, relaxation_factor: float = 10.0) -> ClampComparison:
    """The three readings of an element that saturates against the motion (see :class:`ClampComparison`).

    ``reference``: the book's references (``filtered_random(config.reference)``),
    ``feedforward``: the P+FF parameters whose friction sub-steps drive the
    estimate along them (:func:`clamp_feedforward`). The
    reversal record is kept from ``shown_before`` seconds before the reversal.
    The feedforward is also run with ``C`` times ``relaxation_factor``, to show
    what keeps the case away from the book's references.
    """
    params = instance("params", params, GMSParams)
    reference = instance("reference", reference, Reference)
    feedforward = instance("feedforward", feedforward, PFeedforwardParams)
    slow, fast = positive("slow_speed", slow_speed), positive("fast_speed", fast_speed)
    ramp, h = positive("ramp", ramp), positive("h", h)
    slide, after = positive("slide", slide), positive("after", after)
    shown_before = positive("shown_before", shown_before)
    relaxation_factor = positive("relaxation_factor", relaxation_factor)
    if ramp < 10 * h:
        raise ValueError(f"ramp ({ramp} s) must span at least 10 steps h ({h} s)")
    x, zero = _reversal_motion(slow, fast, ramp, h, slide, after)
    force = np.array([GMS(params, r).drive(x, h) for r in AGAINST_MOTION])
    keep = slice(max(zero - int(round(shown_before / h)), 0), None)

    def feedforward_forces(gms_params):
        forces = []
        for r in AGAINST_MOTION:
            controller = PFeedforward(feedforward, GMS(gms_params, r))
            controller.reset(reference.batch, reference)
            forces.append(controller.friction_feedforward)
        return np.array(forces)

    ff = feedforward_forces(params)
    faster = feedforward_forces(dataclasses.replace(params, C=params.C * relaxation_factor))
    return ClampComparison(readings=AGAINST_MOTION, slow_speed=slow, fast_speed=fast, ramp=ramp,
                           t=(np.arange(x.size) - zero)[keep] * h, displacement=(x - x[zero])[keep],
                           force=force[:, keep], reversal_difference=np.abs(force - force[0]).max(axis=1),
                           feedforward_runs=int(reference.batch),
                           feedforward_difference=np.abs(ff - ff[0]).max(axis=(1, 2)),
                           feedforward_rms=float(np.sqrt(np.mean(ff[0] ** 2))),
                           relaxation_factor=relaxation_factor,
                           faster_difference=np.abs(faster - faster[0]).max(axis=(1, 2)))


def clamp_feedforward(config) -> PFeedforwardParams:
    """The P+FF of the clamp comparison: its gains and friction sub-steps from ``friction_phenomena.json``
    (entry ``clamp_comparison``), the model mass from ``setup.json``."""
    d = config.section("friction_phenomena", key="clamp_comparison")
    entry = {k: v for k, v in d.items() if k != "description"}
    return PFeedforwardParams.from_dict({**entry, "mass": config.setup.plant_mass},
                                        source="friction_phenomena.json['clamp_comparison']")


# ---------------------------------------------------------------------------------------------
# pipeline


@pipeline.step("gms_identified", produces=["gms_identified.json"])
def produce_identified_gms(config) -> None:
    """The GMS the feedforward uses, identified from the book's plant (chapter 2)."""
    # the simulated experiments step at the book's plant step (setup.json: control period / sub-steps)
    settings = GMSExperimentSettings(h=config.setup.plant_step)
    result = identify_gms(config.friction_model(), DEFAULT_N_ELEMENTS, settings)
    table = result.residuals.set_index("experiment")
    description = (
        f"GMS identified from the {config.setup.plant} plant by frictionlib.identification.gms_fit.identify_gms "
        f"(n_elements={DEFAULT_N_ELEMENTS}, GMSExperimentSettings at the plant step of setup.json): steady sliding -> Fc, Fs, Vs, "
        "delta, sigma2; virgin presliding curve -> k, alpha; speed step -> C. Relative RMS residuals: "
        + ", ".join(f"{exp} {row.relative:.3g}" for exp, row in table.iterrows()))
    config.results.write_params("gms_identified.json", result.params, description=description)

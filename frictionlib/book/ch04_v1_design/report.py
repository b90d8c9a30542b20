"""Chapter 4's results read back from the result store, the tables the chapter shows.

:func:`load_results` reads the products of the pipeline steps ``v1_law`` and
``v1_closed_loop`` (:mod:`~frictionlib.book.ch04_v1_design.design`, :mod:`~frictionlib.book.ch04_v1_design.closed_loop`); the methods of
:class:`V1Results` turn them into the chapter's tables (display units in the
headers); :mod:`.numbers` computes the numbers its prose glues. :func:`panel_loops` is the
chapter's one live computation: the loops of the paper's Figure 5 panels,
driven again for drawing (the same runs the sweep measured).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import uncertainty_band as ub
from frictionlib.stats import interval
from frictionlib.book.display import interval_cell
from frictionlib.units import MM, UM
from frictionlib.validation import one_of, positive_int
from frictionlib.book.ch02_friction_models import phenomena as fp
from frictionlib.book.ch04_v1_design.closed_loop import SWEEP, ClosedLoopV1Sweep
from frictionlib.book.ch04_v1_design.design import FITS, PLANTS, PRESLIDING, REFERENCE_DESIGN, SCORECARD, SINUSOIDS, TOLERANCE_SCAN, LawFits, V1DesignParams, _run_index, drive_sinusoids, grid_max_speed, settings, sliding_curve

__all__ = ["PRESLIDING_RANGE", "V1Results", "load_results", "PanelLoops", "panel_loops"]


#: chapter 2's product with the book's presliding range (ResultStore.presliding_range reads its distance)
PRESLIDING_RANGE = "presliding_range.json"


@dataclass(frozen=True, eq=False)
class V1Results:
    """The products of the two steps, read from the store (see :func:`load_results`)."""

    design: V1DesignParams
    law: ub.V1Law
    sinusoids: pd.DataFrame
    fits: dict
    tolerance_scan: pd.DataFrame
    presliding: dict
    reference_design: pd.DataFrame
    closed_loop: ClosedLoopV1Sweep | None
    calibration: ub.V1Calibration | None
    scorecard: pd.DataFrame
    presliding_range: dict   # chapter 2's presliding_range.json (the book's presliding range and its scan)

    def runs(self, plant: str = "plant") -> pd.DataFrame:
        """The sinusoid runs of one plant (``"plant"`` or ``"no_ageing"``)."""
        return self.sinusoids[self.sinusoids["plant"] == one_of("plant", plant, PLANTS)].reset_index(drop=True)

    def v1(self, amplitude: float, frequency: float, plant: str = "plant") -> float:
        runs = self.runs(plant)
        return float(runs["v1_m_per_s"].iloc[_run_index(runs["amplitude_m"], runs["frequency_Hz"], amplitude,
                                                          frequency)])

    def row(self, which: str, plant: str = "plant") -> pd.DataFrame:
        """The frequency row (``which="frequency"``, at ``row_amplitude``) or the amplitude row, sorted."""
        runs = self.runs(plant)
        if one_of("which", which, ("frequency", "amplitude")) == "frequency":
            keep = np.isclose(runs["amplitude_m"], self.design.row_amplitude, rtol=1e-12, atol=0)
            return runs[keep].sort_values("frequency_Hz")
        keep = np.isclose(runs["frequency_Hz"], self.design.row_frequency, rtol=1e-12, atol=0)
        return runs[keep].sort_values("amplitude_m")


    # -- the chapter's tables (display units in the headers) ----------------------------------
    def tolerance_table(self) -> pd.DataFrame:
        """The tolerance scan: the kinematic law, its distance, the free exponents and the branch spread."""
        s = self.tolerance_scan
        return pd.DataFrame({"tolerance (N)": s["tolerance_N"], "γ (mm$^{1/2}$)": s["kappa_m05"] * np.sqrt(MM),
                             "R² (kinematic)": s["r_squared_kinematic"], "$d$ (µm)": s["presliding_distance_m"] * UM,
                             "$p$": s["frequency_exponent"], "$q$": s["amplitude_exponent"],
                             "R² (free)": s["r_squared_power"], "branch spread": s["max_branch_spread"]})

    def fits_table(self) -> pd.DataFrame:
        """The four fits for the plant and without ageing: value [95 % interval], R² (mm-based units).

        A fit to exact data (an interval narrower than 1e-9 of the value: rounding residue) shows its value alone."""
        rows = []
        for label, unit, get in (
                ("$a$ of $v_1 = a f$", "mm", lambda f: (f.frequency_fit, "slope", MM, f.frequency_fit.r_squared)),
                (r"$c$ of $v_1 = c\sqrt{A}$", "mm$^{1/2}$/s",
                 lambda f: (f.amplitude_fit, "slope", np.sqrt(MM), f.amplitude_fit.r_squared)),
                (r"γ of $v_1 = \gamma f\sqrt{A}$", "mm$^{1/2}$", lambda f: (f.law, "kappa", np.sqrt(MM), f.law.r_squared)),
                ("$p$ of $v_1 = \\gamma' f^p A^q$", "–", lambda f: (f.power, "frequency_exponent", 1.0, f.power.r_squared)),
                ("$q$ of $v_1 = \\gamma' f^p A^q$", "–", lambda f: (f.power, "amplitude_exponent", 1.0, f.power.r_squared))):
            row = {"coefficient": label, "unit": unit}
            for name, head in (("plant", "plant"), ("no_ageing", "no ageing")):
                fit, attr, scale, r2 = get(self.fits[name])
                low, high = fit.interval() if attr == "slope" else fit.interval(attr)
                value, low, high = getattr(fit, attr) * scale, low * scale, high * scale
                exact = (high - low) / 2 <= 1e-9 * abs(value)
                row[head] = interval_cell(value) if exact else interval_cell(value, min(low, value), max(high, value))
                row[f"{head}: R²"] = r2
            rows.append(row)
        return pd.DataFrame(rows).astype({"coefficient": object, "unit": object, "plant": object, "no ageing": object})

    def presliding_table(self) -> pd.DataFrame:
        """The law's presliding distance against the sweep's runs and the virgin curve, both plants (µm)."""
        labels = [("law_distance_m", "fitted law, κ²/(8π²)"), ("run_min", "sweep runs (exact kinematics), least"),
                  ("run_max", "sweep runs (exact kinematics), largest"),
                  ("virgin_distance_m", "virgin curve within half the tolerance of $V_{max}$"),
                  ("masing_distance_m", "twice that (Masing's rule for a reversal)"),
                  ("full_yield_m", "virgin curve, every junction yielded"),
                  ("range_m", "presliding range (chapter 2)")]
        out = {"presliding distance": [text for _, text in labels]}
        for name, head in (("plant", "plant"), ("no_ageing", "no ageing")):
            values = dict(self.presliding[name])
            d = self.runs(name)["presliding_distance_m"]
            # chapter 2 measures the presliding range of the book's plant only
            values.update(run_min=float(d.min()), run_max=float(d.max()),
                          range_m=self.presliding_range["distance"] if name == "plant" else np.nan)
            col = np.array([values[key] for key, _ in labels])
            out[f"{head} (µm)"] = col * UM
            out[f"{head}: law / this"] = values["law_distance_m"] / col
        return pd.DataFrame(out).astype({"presliding distance": object})

    def design_summary(self) -> pd.DataFrame:
        """The designed band for the reference: mean [95 % interval], least and largest over the seeds."""
        d = self.reference_design
        rows = [("amplitude $A$ (mm)", d["amplitude_m"] * MM)]
        for method in ub.DESIGN_METHODS:
            rows += [(f"{method}: frequency $f$ (Hz)", d[f"frequency_{method}_Hz"]),
                     (f"{method}: $v_1$ (mm/s)", d[f"v1_{method}_m_per_s"] * MM)]
        out = []
        for label, values in rows:
            mean, low, high = interval(values.to_numpy(float))
            out.append({"equivalent sinusoid": label, "mean [interval]": interval_cell(mean, low, high),
                        "least": values.min(), "largest": values.max()})
        return pd.DataFrame(out).astype({"equivalent sinusoid": object, "mean [interval]": object})

    def residuals(self, plant: str) -> pd.DataFrame:
        """The sweep's runs on ``plant`` with the law's relative residual ``v1 / law - 1`` (column ``residual``)."""
        runs = self.runs(plant)
        law = self.fits[plant].law
        return runs.assign(residual=runs["v1_m_per_s"] / law(runs["amplitude_m"], runs["frequency_Hz"]) - 1.0)


def load_results(config, closed_loop: bool = True) -> V1Results:
    """The chapter's products from ``config.results`` (a missing one names its step and ``make results``)."""
    store = config.results
    fits = {name: LawFits.from_dict(d, source=f"{FITS}[{name!r}]") for name, d in store.read_json(FITS).items()}
    sweep = ClosedLoopV1Sweep.from_table(store.read_csv(SWEEP)) if closed_loop else None
    return V1Results(design=settings(config), law=store.v1_law(), sinusoids=store.read_csv(SINUSOIDS), fits=fits,
                     tolerance_scan=store.read_csv(TOLERANCE_SCAN), presliding=store.read_json(PRESLIDING),
                     reference_design=store.read_csv(REFERENCE_DESIGN), closed_loop=sweep,
                     calibration=store.v1_calibration_record() if closed_loop else None,
                     scorecard=store.read_csv(SCORECARD).set_index("quantity"),
                     presliding_range={**store.read_json(PRESLIDING_RANGE), "distance": store.presliding_range()})


@dataclass(frozen=True, eq=False)
class PanelLoops:
    """The loops of the paper's Figure 5 panels, run live (the chapter's one computation).

    ``rows``: per row (frequency row, then amplitude row) the panels' run indices;
    ``velocity``/``friction`` (P, n) of the last ``periods_shown`` periods;
    ``amplitude``, ``frequency``, ``v1`` (P,) with ``v1`` read from the stored sweep.
    """

    amplitude: np.ndarray
    frequency: np.ndarray
    v1: np.ndarray
    velocity: np.ndarray
    friction: np.ndarray
    rows: tuple
    sliding: fp.SteadySliding
    tolerance: float

    def overshoot(self) -> float:
        """The largest excess of the force over the sliding curve in the direction of motion [N], on the
        accelerating parts of the loops beyond the band (``|v| >= v1``): the post-reversal overshoot."""
        v, force = self.velocity, self.friction
        speed = np.abs(v)
        accelerating = np.zeros_like(speed, dtype=bool)
        accelerating[:, 1:] = speed[:, 1:] > speed[:, :-1]
        beyond = accelerating & (speed >= self.v1[:, None])
        excess = np.sign(v) * (force - self.sliding.curve(v))
        return float(np.max(np.where(beyond, excess, -np.inf)))


def panel_loops(config, results: V1Results, periods_shown: int = 2) -> PanelLoops:
    """Drive the plant along the Figure 5 panels' sinusoids (the same runs the sweep measured)."""
    d = results.design
    pairs = [(d.row_amplitude, f) for f in d.panel_frequencies] + [(a, d.row_frequency) for a in d.panel_amplitudes]
    amplitude, frequency = (np.array(v) for v in zip(*pairs))
    velocity, friction, _ = drive_sinusoids(config.plant, amplitude, frequency, d)
    n_show = positive_int("periods_shown", periods_shown) * d.samples_per_period
    n_f = len(d.panel_frequencies)
    return PanelLoops(amplitude=amplitude, frequency=frequency,
                      v1=np.array([results.v1(a, f) for a, f in pairs]),
                      velocity=velocity[:, -n_show:], friction=friction[:, -n_show:],
                      rows=(tuple(range(n_f)), tuple(range(n_f, len(pairs)))),
                      sliding=sliding_curve(config.plant, grid_max_speed(d), d), tolerance=d.tolerance)

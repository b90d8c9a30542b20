"""Chapter 4's results read back from the result store, the tables and numbers the chapter shows.

:func:`load_results` reads the products of the pipeline steps ``v1_law`` and
``v1_closed_loop`` (:mod:`~frictionlib.book.ch04_v1_design.design`, :mod:`~frictionlib.book.ch04_v1_design.closed_loop`); the methods of
:class:`V1Results` turn them into the chapter's tables (display units in the
headers) and the numbers its prose glues. :func:`panel_loops` is the
chapter's one live computation: the loops of the paper's Figure 5 panels,
driven again for drawing (the same runs the sweep measured).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib import uncertainty_band as ub
from frictionlib.stats import CONFIDENCE, interval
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
        return pd.DataFrame({"tolerance (N)": s["tolerance_N"], "κ (mm$^{1/2}$)": s["kappa_m05"] * np.sqrt(MM),
                             "R² (kinematic)": s["r_squared_kinematic"], "$d$ (µm)": s["presliding_distance_m"] * UM,
                             "$p$": s["frequency_exponent"], "$q$": s["amplitude_exponent"],
                             "R² (free)": s["r_squared_power"], "branch spread": s["max_branch_spread"]})

    def fits_table(self) -> pd.DataFrame:
        """The four fits for the plant and without ageing: value, 95 % half-width, R² (mm-based units)."""
        rows = []
        for label, unit, get in (
                ("$a$ of $v_1 = a f$", "mm", lambda f: (f.frequency_fit, "slope", MM, f.frequency_fit.r_squared)),
                (r"$c$ of $v_1 = c\sqrt{A}$", "mm$^{1/2}$/s",
                 lambda f: (f.amplitude_fit, "slope", np.sqrt(MM), f.amplitude_fit.r_squared)),
                (r"κ of $v_1 = \kappa f\sqrt{A}$", "mm$^{1/2}$", lambda f: (f.law, "kappa", np.sqrt(MM), f.law.r_squared)),
                ("$p$ of $v_1 = \\kappa f^p A^q$", "–", lambda f: (f.power, "frequency_exponent", 1.0, f.power.r_squared)),
                ("$q$ of $v_1 = \\kappa f^p A^q$", "–", lambda f: (f.power, "amplitude_exponent", 1.0, f.power.r_squared))):
            row = {"coefficient": label, "unit": unit}
            for name, head in (("plant", "plant"), ("no_ageing", "no ageing")):
                fit, attr, scale, r2 = get(self.fits[name])
                low, high = fit.interval() if attr == "slope" else fit.interval(attr)
                value, half = getattr(fit, attr) * scale, (high - low) / 2 * scale
                row[head] = value
                row[f"{head}: ± 95 %"] = half if half > 1e-9 * abs(value) else 0.0   # exact data: rounding residue
                row[f"{head}: R²"] = r2
            rows.append(row)
        return pd.DataFrame(rows).astype({"coefficient": object, "unit": object})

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
        """The designed band for the reference: mean with its 95 % interval, least and largest over the seeds."""
        d = self.reference_design
        rows = [("amplitude $A$ (mm)", d["amplitude_m"] * MM)]
        for method in ub.DESIGN_METHODS:
            rows += [(f"{method}: frequency $f$ (Hz)", d[f"frequency_{method}_Hz"]),
                     (f"{method}: $v_1$ (mm/s)", d[f"v1_{method}_m_per_s"] * MM)]
        out = []
        for label, values in rows:
            mean, low, high = interval(values.to_numpy(float))
            out.append({"equivalent sinusoid": label, "mean": mean, "± 95 %": (high - low) / 2,
                        "least": values.min(), "largest": values.max()})
        return pd.DataFrame(out).astype({"equivalent sinusoid": object})

    # -- the numbers the prose glues (name -> value, SI or the unit the name says) -------------
    def _residuals(self, plant: str) -> pd.DataFrame:
        runs = self.runs(plant)
        law = self.fits[plant].law
        return runs.assign(residual=runs["v1_m_per_s"] / law(runs["amplitude_m"], runs["frequency_Hz"]) - 1.0)

    def sweep_numbers(self) -> dict:
        """The sweep's setup and the tolerance scan's findings."""
        d, scan = self.design, self.tolerance_scan
        below, above = scan[scan["tolerance_N"] < d.tolerance], scan[scan["tolerance_N"] >= d.tolerance]
        worst = scan.loc[scan["tolerance_N"].idxmin()]
        return {"tolerance": d.tolerance, "sliding_speeds": d.sliding_speeds, "n_freq": len(d.frequencies),
                "f_min": min(d.frequencies), "f_max": max(d.frequencies), "n_amp": len(d.amplitudes),
                "a_min": min(d.amplitudes) * MM, "a_max": max(d.amplitudes) * MM,
                "n_runs": len(d.frequencies) * len(d.amplitudes), "samples_per_period": d.samples_per_period,
                "row_amplitude": d.row_amplitude * MM, "row_frequency": d.row_frequency,
                "monotonic": "yes" if self.scorecard.loc["fig5.monotonic", "value"] == 1.0 else "no",
                "spread_below": 100 * float(below["max_branch_spread"].min()),
                "spread_above": 100 * float(above["max_branch_spread"].max()),
                "tol_worst": float(worst["tolerance_N"]), "r2_worst": float(worst["r_squared_kinematic"]),
                "confidence": 100 * CONFIDENCE}

    def law_numbers(self) -> dict:
        """The fitted laws of both plants (mm-based coefficients, 95 % half-widths)."""
        f, f0, d = self.fits["plant"], self.fits["no_ageing"], self.design
        half = lambda bounds: (bounds[1] - bounds[0]) / 2  # noqa: E731
        agreement = max(abs(f.frequency_fit.slope / (f.law.kappa * np.sqrt(d.row_amplitude)) - 1),
                        abs(f.amplitude_fit.slope / (f.law.kappa * d.row_frequency) - 1))
        return {"a_mm": f.frequency_fit.slope * MM, "a_r2": f.frequency_fit.r_squared,
                "c_mm": f.amplitude_fit.slope * np.sqrt(MM), "c_r2": f.amplitude_fit.r_squared,
                "kappa_mm": f.law.kappa * np.sqrt(MM), "kappa_si": f.law.kappa, "kappa_r2": f.law.r_squared,
                "row_agreement": 100 * agreement,
                "p": f.power.frequency_exponent, "p_ci": half(f.power.interval("frequency_exponent")),
                "q": f.power.amplitude_exponent, "q_ci": half(f.power.interval("amplitude_exponent")),
                "p0": f0.power.frequency_exponent, "q0": f0.power.amplitude_exponent,
                "kappa0_r2": f0.law.r_squared}

    def presliding_numbers(self, plant_params) -> dict:
        """The law's distance against the virgin curve, and where the plant leaves the laws (µm, ms, %)."""
        p, p0 = self.presliding["plant"], self.presliding["no_ageing"]
        runs, runs0 = self.runs("plant"), self.runs("no_ageing")
        res, res0 = self._residuals("plant"), self._residuals("no_ageing")
        top = res.loc[res["residual"].idxmax()]
        # the grid points around the reference's mean equivalent sinusoid (rms method)
        a_lo, a_hi = _bracket(self.design.amplitudes, self.reference_design["amplitude_m"].mean())
        f_lo, f_hi = _bracket(self.design.frequencies, self.reference_design["frequency_rms_Hz"].mean())
        near = res[res["amplitude_m"].between(a_lo, a_hi) & res["frequency_Hz"].between(f_lo, f_hi)]
        scan = self.presliding_range
        return {"d_law": p["law_distance_m"] * UM, "presliding_range": scan["distance"] * UM,
                "range_speed": scan["speed"] * MM, "range_scan_min": min(scan["distances"]) * UM,
                "range_scan_max": max(scan["distances"]) * UM, "full_yield": p["full_yield_m"] * UM,
                "d_virgin": p["virgin_distance_m"] * UM, "d_masing": p["masing_distance_m"] * UM,
                "masing_ratio": p["law_distance_m"] / p["masing_distance_m"],
                "masing_ratio0": p0["law_distance_m"] / p0["masing_distance_m"],
                "d_run_min": runs["presliding_distance_m"].min() * UM,
                "d_run_max": runs["presliding_distance_m"].max() * UM,
                "d0_min": runs0["presliding_distance_m"].min() * UM, "d0_max": runs0["presliding_distance_m"].max() * UM,
                "dwell_min": runs["dwell_s"].min() * 1e3, "dwell_max": runs["dwell_s"].max() * 1e3,
                "resid_max": 100 * top["residual"], "resid_max_f": top["frequency_Hz"],
                "resid0_max": 100 * res0["residual"].abs().max(),
                "resid_near_min": 100 * near["residual"].min(), "resid_near_max": 100 * near["residual"].max(),
                "aging_time": plant_params.aging_time * 1e3, "initial_age": plant_params.initial_age}

    def design_numbers(self) -> dict:
        """The designed band for the reference (mm/s, %)."""
        d = self.reference_design
        out = {"n_seeds": len(d)}
        for method, tag in (("rms", "rms"), ("reversal", "rev")):
            mean, low, high = interval(d[f"v1_{method}_m_per_s"].to_numpy(float) * MM)
            out[f"v1_{tag}"], out[f"v1_{tag}_ci"] = mean, (high - low) / 2
        out["method_gap"] = 100 * float((d["v1_reversal_m_per_s"] / d["v1_rms_m_per_s"] - 1).mean())
        return out

    def closed_loop_numbers(self) -> dict:
        """The SMC around the design: the optimum, its gain, and the shape of the curve (µm, mm/s, %)."""
        c = self.closed_loop
        rms, mx = c.rms_error.mean(axis=0) * UM, c.max_error.mean(axis=0) * UM
        i, j = c.optimum_index, c.design_index
        ratio, low, high = c.ratio_to(j)
        worse = c.factors[(c.factors > 0) & (c.factors < 1) & (rms > rms[0])]
        k = int(np.argmin(mx))
        verr = c.velocity_error_rms.mean(axis=0) * MM
        gap = (c.v1[:, i] - c.v1[:, j]).mean() * MM
        return {"optimum": c.optimum_factor, "optimum_v1": c.v1[:, i].mean() * MM, "rms_opt": rms[i],
                "rms_design": rms[j], "ratio": ratio, "ratio_low": low, "ratio_high": high,
                "same_optimum": int(np.sum(np.isclose(c.seed_optimum_factor, c.optimum_factor))),
                "worse_lo": float(worse.min()) if worse.size else 0.0, "worse_hi": float(worse.max()) if worse.size else 0.0,
                "rms_zero": rms[0], "factor_max": float(c.factors[-1]), "rms_max_factor": rms[-1],
                "max_err_factor": float(c.factors[k]), "maxerr_design": mx[j], "maxerr_at": mx[k],
                "verr_min": float(verr.min()), "verr_max": float(verr.max()), "opt_gap": gap,
                "opt_gap_ratio": gap / verr[j], "share_design": 100 * c.presliding_fraction[:, j].mean(),
                "share_opt": 100 * c.presliding_fraction[:, i].mean(), "n_closed": c.seeds.size}


def _bracket(grid, value: float) -> tuple[float, float]:
    """The two neighbouring grid values around ``value`` (the end values if it lies outside)."""
    g = np.sort(np.asarray(grid, dtype=float))
    k = int(np.clip(np.searchsorted(g, value), 1, g.size - 1))
    return float(g[k - 1]), float(g[k])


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

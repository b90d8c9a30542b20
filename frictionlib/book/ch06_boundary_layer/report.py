"""Chapter 6's results read back from the result store: the tables and numbers the chapter shows.

:func:`load_results` reads the products of the pipeline step ``boundary_layer``
(:mod:`frictionlib.book.ch06_boundary_layer.experiments`); the methods of
:class:`BoundaryLayerResults` turn them into the chapter's tables (display
units in the headers); :mod:`.numbers` computes the numbers its prose glues. The analyses of the
chapter's live Figure 9 runs (:func:`switching_band_table`, :func:`bound_breach`)
are here too.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.stats import interval, paired_ratio
from frictionlib.units import MM, UM
from frictionlib.validation import one_of, positive
from frictionlib.book.display import interval_cell
from frictionlib.book.paper import as_printed
from frictionlib.book.ch06_boundary_layer.experiments import BOUND, COMPARISON, CONDITIONS, SCORECARD, SWEEP, BoundaryLayerSettings, Figure9Result, _scalar, after, paper_boundary_layer, paper_thickness, recommended_boundary_layer, regime_velocity, sampling_step, settings, switching_gains, switching_smc

__all__ = ["SHORT_LABELS", "pareto_mask", "BoundaryLayerResults", "load_results", "switching_band_table",
           "BoundBreach", "bound_breach"]

#: the measurement conditions in a table cell
SHORT_LABELS = {"true_state": "true state", "kalman": "noisy, Kalman"}
#: the per-width means of these columns appear in the chapter: column -> (header, display scale)
_SHOWN = {"rms_error_m": ("RMS error (µm)", UM), "max_error_m": ("max error (µm)", UM),
          "control_tv_N_per_s": ("control TV (N/s)", 1.0), "control_hf_power_N2": ("power > $f_c$ (N²)", 1.0)}


def pareto_mask(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Points not dominated in (x, y), both to be minimised."""
    keep = np.ones(x.size, dtype=bool)
    for i in range(x.size):
        dominated = (x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i]))
        keep[i] = not dominated.any()
    return keep


@dataclass(frozen=True, eq=False)
class BoundaryLayerResults:
    """The products of the step ``boundary_layer`` with the SMC and settings they were made with."""

    settings: BoundaryLayerSettings
    params: object           # SlidingModeParams, the switching law
    period: float
    paper_width: float
    paper: dict              # the paper's Figure 9 numbers (data/paper_results.json)
    sweep: pd.DataFrame
    comparison: pd.DataFrame
    bound: pd.DataFrame
    scorecard: pd.DataFrame

    @property
    def lam(self) -> float:
        return _scalar("bandwidth", self.params.bandwidth)

    @property
    def steps(self) -> dict:
        return sampling_step(self.params, self.period)

    @property
    def recommended(self) -> float:
        return recommended_boundary_layer(self.params, self.period)

    @property
    def widths(self) -> np.ndarray:
        layer = self.sweep[self.sweep["controller"] == "layer"]
        return np.sort(layer["boundary_layer_m_per_s"].unique())

    def grouped(self, condition: str):
        """Per-width mean, min and max over the seeds of the layer runs, and the switching law's means."""
        one_of("condition", condition, CONDITIONS)
        runs = self.sweep[self.sweep["condition"] == condition]
        numeric = [c for c in runs.columns if c not in ("condition", "controller", "seed")]
        layer = runs.loc[runs["controller"] == "layer", numeric].groupby("boundary_layer_m_per_s")
        switching = runs.loc[runs["controller"] == "switching", numeric].drop(columns="boundary_layer_m_per_s")
        return layer.mean(), layer.min(), layer.max(), switching.mean()

    def law_runs(self, law: str) -> pd.DataFrame:
        """The comparison's runs of one law (``"switching"``, ``"paper"``, ``"recommended"``), by seed."""
        return self.comparison[self.comparison["law"] == law].sort_values("seed")

    # -- tables ----------------------------------------------------------------------------
    def design_table(self) -> pd.DataFrame:
        """The SMC variables used, and the derived gains, sampling steps and layers."""
        p, K, step = self.params, switching_gains(self.params), self.steps
        tuned, derived = "tuned (chapter 3)", "derived"
        rows = [
            ("model mass $m$", _scalar("mass", p.mass), "kg", tuned),
            ("surface slope λ", self.lam, "1/s", tuned),
            ("reaching rate η", _scalar("reaching_rate", p.reaching_rate), "m/s²", tuned),
            ("friction estimate $F_s$, sliding", _scalar("static_friction", p.static_friction), "N", tuned),
            ("band $f_p$, sliding", _scalar("sliding_uncertainty", p.sliding_uncertainty), "N", tuned),
            ("band $f_s$, presliding", _scalar("presliding_uncertainty", p.presliding_uncertainty), "N", tuned),
            ("switching speed $v_1$", MM * _scalar("presliding_velocity", p.presliding_velocity), "mm/s", tuned),
            ("control period $T$", MM * self.period, "ms", "setup"),
            ("gain $K_{\\mathrm{sl}} = f_p + m\\eta$", K["sliding"], "N", derived),
            ("gain $K_{\\mathrm{pre}} = f_s + m\\eta$", K["presliding"], "N", derived),
            ("sampling step $\\delta_p$", MM * step["sliding"], "mm/s", derived),
            ("sampling step $\\delta_s$", MM * step["presliding"], "mm/s", derived),
            ("paper's layer $\\Phi$ = λ × its thickness", MM * self.paper_width, "mm/s", "the paper, derived"),
            ("paper's layer / $\\delta_p$", self.paper_width / step["sliding"], "–", derived),
            ("paper's layer / $\\delta_s$", self.paper_width / step["presliding"], "–", derived),
            ("recommended layer $\\Phi = \\delta_s$", MM * self.recommended, "mm/s", derived),
            ("recommended layer in the error, $\\delta_s$/λ", UM * self.recommended / self.lam, "µm", derived)]
        return pd.DataFrame(rows, columns=["quantity", "value", "unit", "from"]).astype(
            {"quantity": object, "unit": object, "from": object})

    def figure9_table(self) -> pd.DataFrame:
        """The paper's Figure 9 numbers (mm, as the paper prints them) beside ours (µm; mean [95 % interval] over
        the comparison seeds), the control's total variation (N/s), and the paired ratios to the switching law."""
        paper, sw = self.paper, self.law_runs("switching")
        rows = []
        for law, label, key in (("switching", "sign(s)", "switching"), ("paper", "paper's layer", "boundary_layer"),
                                ("recommended", "$\\Phi = \\delta_s$", None)):
            runs = self.law_runs(law)
            cells = {"law": label}
            for col, short in (("rms_error_m", "RMS"), ("max_error_m", "max")):
                cells[f"paper {short} (mm)"] = as_printed(paper[key][f"{short.lower()}_error_mm"], None) if key \
                    else np.nan
                cells[f"ours {short} (µm)"] = interval_cell(*interval(UM * runs[col].to_numpy()))
            cells["ours TV (N/s)"] = interval_cell(*interval(runs["control_tv_N_per_s"].to_numpy()))
            rows.append(cells)
        for law, label, key in (("paper", "paper's / sign(s)", "boundary_layer"),
                                ("recommended", "$\\delta_s$ / sign(s)", None)):
            runs = self.law_runs(law)
            cells = {"law": label}
            for col, short in (("rms_error_m", "RMS"), ("max_error_m", "max")):
                name = f"{short.lower()}_error_mm"
                cells[f"paper {short} (mm)"] = paper[key][name] / paper["switching"][name] if key else np.nan
                cells[f"ours {short} (µm)"] = interval_cell(*paired_ratio(runs[col].to_numpy(), sw[col].to_numpy()))
            cells["ours TV (N/s)"] = interval_cell(*paired_ratio(runs["control_tv_N_per_s"].to_numpy(),
                                                          sw["control_tv_N_per_s"].to_numpy()))
            rows.append(cells)
        return pd.DataFrame(rows).astype({"law": object, "paper RMS (mm)": object, "paper max (mm)": object,
                                          "ours RMS (µm)": object, "ours max (µm)": object, "ours TV (N/s)": object})

    def sweep_table(self) -> pd.DataFrame:
        """Means over the seeds per width, both conditions side by side, the switching law first."""
        out = []
        means = {c: self.grouped(c) for c in CONDITIONS}
        widths = [np.nan] + list(means["true_state"][0].index)
        for phi in widths:
            row = {"Φ (mm/s)": MM * phi, "Φ/λ (µm)": UM * phi / self.lam}
            for condition, tag in (("true_state", "true"), ("kalman", "noisy")):
                mean, _, _, switching = means[condition]
                data = switching if np.isnan(phi) else mean.loc[phi]
                for col, short in (("rms_error_m", "RMS"), ("max_error_m", "max")):
                    row[f"{short} (µm), {tag}"] = UM * data[col]
                row[f"TV (N/s), {tag}"] = data["control_tv_N_per_s"]
            out.append(row)
        table = pd.DataFrame(out)
        order = ["Φ (mm/s)", "Φ/λ (µm)"] + [f"{q}, {t}" for q in ("RMS (µm)", "max (µm)", "TV (N/s)")
                                             for t in ("true", "noisy")]
        return table[order]

    def sweep_rule_width(self, condition: str) -> float:
        """The empirical pick: the least mean RMS error among the widths whose mean control total variation
        is at most ``chatter_tolerance_factor`` times the sweep's smallest."""
        mean = self.grouped(condition)[0]
        tv = mean["control_tv_N_per_s"]
        allowed = mean[tv <= self.settings.chatter_tolerance_factor * tv.min()]
        return float(allowed["rms_error_m"].idxmin())

    def recommended_table(self) -> pd.DataFrame:
        """Per condition: the recommended width, the empirical pick, and the switching law (means over seeds)."""
        rows = []
        c = self.settings.chatter_tolerance_factor
        for condition in CONDITIONS:
            mean, _, _, switching = self.grouped(condition)
            rec = mean.index[np.isclose(mean.index.to_numpy(), self.recommended, rtol=1e-9, atol=0.0)][0]
            pick = self.sweep_rule_width(condition)
            for name, phi, data in (("recommended, $\\Phi = \\delta_s$", rec, mean.loc[rec]),
                                    (f"sweep rule, TV ≤ {c:g} × least", pick, mean.loc[pick]),
                                    ("switching sign(s)", np.nan, switching)):
                rows.append({"condition": SHORT_LABELS[condition], "law": name, "Φ (mm/s)": MM * phi,
                             **{label: scale * data[col] for col, (label, scale) in _SHOWN.items()}})
        return pd.DataFrame(rows).astype({"condition": object, "law": object})

    def bound_table(self) -> pd.DataFrame:
        """``max |e|/(Phi/lambda)`` per width: frictionless plant with two disturbance levels, and the plant."""
        mean = self.grouped("true_state")[0]
        out = pd.DataFrame({"Φ (mm/s)": MM * mean.index.to_numpy(),
                            "$\\delta_p/\\Phi$": self.steps["sliding"] / mean.index.to_numpy()})
        for fraction, rows in self.bound.groupby("disturbance_fraction"):
            values = rows.set_index("boundary_layer_m_per_s").loc[mean.index, "max_error_over_bound"]
            out[f"$|d| \\le {fraction:g}K$"] = values.to_numpy()
        out["plant"] = mean["max_error_over_bound"].to_numpy()
        out["plant: share outside"] = mean["fraction_error_outside_bound"].to_numpy()
        out["plant: share $|f - \\hat f| > K$"] = mean["fraction_band_violated"].to_numpy()
        return out


def load_results(config) -> BoundaryLayerResults:
    """The chapter's products from ``config.results`` (a missing one names its step and ``make results``)."""
    store, params = config.results, switching_smc(config)
    return BoundaryLayerResults(settings=settings(config), params=params, period=config.setup.control_period,
                                paper_width=paper_boundary_layer(params, paper_thickness(config)),
                                paper=dict(config.paper["figure9"]), sweep=store.read_csv(SWEEP),
                                comparison=store.read_csv(COMPARISON), bound=store.read_csv(BOUND),
                                scorecard=store.read_csv(SCORECARD).set_index("quantity"))


# --------------------------------------------------------------------------------------------
# the live Figure 9 runs
# --------------------------------------------------------------------------------------------

def switching_band_table(result: Figure9Result) -> pd.DataFrame:
    """How close the sampled switching law holds ``s`` to 0, by regime, in units of the sampling step.

    From the switching run after the transient: the share of time in each regime of the
    regime velocity and the median, 90 % and 99 % quantiles of ``|s| / delta``.
    """
    r, p = result.switching, result.params
    T = r.period
    s = np.abs(after(r.sliding_variable[0], T, result.transient))
    sliding = np.abs(after(regime_velocity(r, p)[0], T, result.transient)) >= _scalar("presliding_velocity",
                                                                                       p.presliding_velocity)
    step = sampling_step(p, T)
    rows = []
    for name, regime, mask in (("sliding, $|v| \\ge v_1$", "sliding", sliding),
                               ("presliding, $|v| < v_1$", "presliding", ~sliding)):
        q = np.quantile(s[mask], [0.5, 0.9, 0.99]) / step[regime] if mask.any() else np.full(3, np.nan)
        rows.append({"regime": name, "share of time": float(mask.mean()), "δ (mm/s)": MM * step[regime],
                     "median": q[0], "90 %": q[1], "99 %": q[2]})
    return pd.DataFrame(rows).astype({"regime": object})


@dataclass(frozen=True, eq=False)
class BoundBreach:
    """The window around the largest excursion of ``|e|`` beyond ``Phi/lambda`` in the paper-width run.

    ``t`` [s] relative to the excursion; ``error_ratio`` = ``|e| lambda / Phi``; ``s_ratio`` = ``s/Phi``;
    ``mismatch`` = ``|f - f_hat| / K``; ``velocity`` [m/s]; ``v1`` the switching speed;
    ``at`` the time of the excursion [s]; ``since_crossing`` the time from the last crossing of
    ``|v| = v1`` before it [s]; ``violation`` how long ``|f - f_hat| > K`` lasts around it [s].
    """

    t: np.ndarray
    error_ratio: np.ndarray
    s_ratio: np.ndarray
    mismatch: np.ndarray
    velocity: np.ndarray
    v1: float
    boundary_layer: float
    at: float
    since_crossing: float
    violation: float


def bound_breach(result: Figure9Result, window: float = 0.08) -> BoundBreach:
    """Around the largest excursion of the layer run: the error against the bound, ``s``, the friction mismatch."""
    r, p, phi = result.layer, result.params, result.boundary_layer
    T = r.period
    start = int(np.ceil(result.transient / T - 1e-9))
    ratio = np.abs(r.error[0]) * _scalar("bandwidth", p.bandwidth) / phi
    k = start + int(np.argmax(ratio[start:]))
    half = int(round(positive("window", window) / (2 * T)))
    sl = slice(max(k - half, 0), min(k + half + 1, r.t.size))
    w = regime_velocity(r, p)[0]
    estimate, gain = p.estimate_and_band(w)
    mismatch = np.abs(r.friction[0] - estimate) / gain
    v1 = _scalar("presliding_velocity", p.presliding_velocity)
    sliding = np.abs(w) >= v1
    crossings = np.flatnonzero(sliding[1:k + 1] != sliding[:k]) + 1
    since = (k - crossings[-1]) * T if crossings.size else np.nan
    # the stretch of |f - f_hat| > K that ends last before (or at) the excursion, within the window
    over = mismatch > 1.0
    before = np.flatnonzero(over[sl.start:k + 1])
    violation = 0.0
    if before.size:
        b = a = sl.start + int(before[-1])
        while a > 0 and over[a - 1]:
            a -= 1
        while b + 1 < over.size and over[b + 1]:
            b += 1
        violation = (b - a + 1) * T
    return BoundBreach(t=r.t[sl] - r.t[k], error_ratio=ratio[sl], s_ratio=r.sliding_variable[0, sl] / phi,
                       mismatch=mismatch[sl], velocity=w[sl], v1=v1, boundary_layer=phi, at=float(r.t[k]),
                       since_crossing=float(since), violation=float(violation))

"""Identify the sliding-mode controller's friction variables from measured data (chapter 7).

The SMC of the seed paper needs four friction numbers: the friction estimate
``F_s`` used in sliding, the sliding uncertainty ``f_p``, the presliding
uncertainty ``f_s`` and the band ``v1`` where the controller switches between
them (a law ``v1(A, f)`` designed for each reference). This module estimates
all of them from records a user can take on a real stage, with bootstrap
uncertainty :cite:p:`efron1979bootstrap`, through :func:`identify_smc_variables`.

Inputs
------
Each experiment is a :class:`~frictionlib.identification.designed_runs.MeasuredRuns`: ``position`` [m] and ``force`` [N]
as arrays of shape ``(n,)`` (one run) or ``(R, n)`` (R runs of one length,
e.g. several speeds or repeats), sampled every ``period`` seconds; or a list
of them when the runs have different lengths or periods. ``force``
is the force that drives the moving mass: the control input ``u`` of the
stage (or a force-sensor reading). The mass ``m`` [kg] of the moving part
must be known (``IdentificationSettings.mass``).

1. **constant-velocity runs** (``sliding``): one run per speed, both
   directions, slow to fast over the speed range the controller will see,
   from a stiff velocity or position loop (or prescribed motion). Each run
   must travel at least ``settle_travel`` before the samples that count, and
   then long enough for ``sliding_blocks`` blocks of at least one smoothing
   window each; its speed must be constant there (within 10 % from block to
   block).
2. **force ramps** (``break_away``): from rest, the drive force ramps up
   until the mass breaks away and has moved more than
   ``breakaway_displacement``; at least two ramps (both directions if the
   controller works in both).
3. **sinusoidal motions** (``sinusoids``): ``x = A sin(2 pi f t)`` over a grid
   of amplitudes and frequencies that brackets the references (amplitudes
   beyond the presliding range, so every half cycle reaches sliding), at
   least three reversals per run. ``A`` and ``f`` are the commanded values, or
   are estimated from the measured position (:func:`~frictionlib.uncertainty_band.equivalent_sinusoid`).

Friction from position and force
--------------------------------
``friction = S0[u] - m * S2[x]``: ``S_k`` is the ``k``-th derivative of a
Savitzky-Golay smoother (local least-squares polynomial of order
``smoothing_order``, default 2, over an odd number of samples spanning
``smoothing_window`` seconds, default 11 ms; ``scipy.signal.savgol_filter``,
polynomial fit at the record ends). The same smoother is applied to ``u``, so
the estimate is the friction seen through one linear filter; the velocity is
``S1[x]``. For white position noise of standard deviation ``sigma`` the
acceleration noise of the quadratic smoother over ``N`` samples is
``sigma/T^2 * sqrt(720/(N (N^2-1) (N^2-4)))``
(:func:`~frictionlib.identification.designed_runs.acceleration_noise_std`);
a longer window lowers the noise and smears fast friction changes after reversals.

Definitions (what is estimated)
-------------------------------
- Sliding band: in every constant-velocity run the friction magnitude
  ``|F|`` over the steady part has a lower and upper quantile
  (``band_quantile`` and ``1 - band_quantile``). Over the speed range
  ``[speed_min, speed_max]`` the band edges are the smallest lower and the
  largest upper quantile of the runs inside it (edges interpolated in
  ``log|v|`` at the range ends). ``F_s`` is the band's centre and ``f_p`` its
  half width, so ``|F - F_s sign(v)| <= f_p`` holds in sliding over the range
  with the smallest ``f_p`` (the minimax choice). ``speed_min`` should be the
  ``v1`` of the reference (see :meth:`SMCIdentification.for_reference`).
- ``f_s``: in presliding the controller's friction estimate is 0, so ``f_s``
  must bound ``|F|`` below ``v1``: it is the largest break-away friction
  over the ramps, the peak of ``|S0[u] - m S2[x]|`` before the displacement
  from the start passes ``breakaway_displacement``. The quadratic smoother's
  second derivative averages the acceleration with a positive kernel, half
  of it after the peak: if the friction drops by ``dF`` within half a window
  after break-away, the estimated peak is low by up to ``dF/2``; a gradual
  break-away (as on the book's plant) loses far less.
- ``v1``: :func:`~frictionlib.uncertainty_band.measure_v1` on the sinusoids'
  estimated friction and velocity, against the sliding curve of the
  constant-velocity runs (their mean friction, interpolated in ``log|v|``,
  odd in ``v``, held constant below the slowest run) with tolerance
  ``v1_tolerance`` N, median over branches, accelerating part. The law
  ``v1 = kappa f^p A^q`` is fitted by :func:`~frictionlib.uncertainty_band.fit_v1_law`
  (``v1_form``: ``"fixed"`` p = 1, q = 1/2, or ``"power"``).

Uncertainty
-----------
A stratified bootstrap with ``n_bootstrap`` replicates from
``bootstrap_seed``. Each replicate resamples, with replacement and
independently per stratum: the ``sliding_blocks`` contiguous blocks of the
steady part of every constant-velocity run (blocks longer than the smoothing
window, so neighbouring blocks are close to independent), the ramps, and the
branches of every sinusoid run, and for the law also the sinusoid runs
themselves (``law_resampling="cases"``: case resampling over the ``(A, f)``
points, each drawn run with its resampled branches, so the law's misfit
counts; ``"branches"``: the runs are kept); it then recomputes the band edges, ``f_s`` and the
law. Reported: the estimate on the data, the replicates' standard deviation
and their percentile interval. The sliding curve used to measure ``v1`` and
the tolerance are held at their values on the data. Repeating the whole
protocol on fresh stretches of the surface is the independent check of
these uncertainties (chapter 7 does it).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import uncertainty_band as ub
from .bootstrap import Estimate, estimate_table
# the inputs and the estimates per experiment live in their own modules; their names stay importable from here
from .designed_runs import (FrictionEstimate, IdentificationSettings, MeasuredRuns, _as_groups,  # noqa: F401
                            acceleration_noise_std, check_shared_settings, estimate_friction)
from .smc_estimation import (RANGE_SLACK, SPEED_CONSTANCY, BreakAwayRuns, SinusoidRuns, SlidingRuns,  # noqa: F401
                             _break_away_runs, _law_replicates, _sinusoid_runs, _sliding_runs, block_statistics)

__all__ = ["SMCIdentification", "ReferenceVariables", "identify_smc_variables"]


# ---------------------------------------------------------------------------------------------
# the result

@dataclass(frozen=True, eq=False)
class SMCIdentification:
    """Everything :func:`identify_smc_variables` found (see the module docstring).

    ``law``: the fitted :class:`~frictionlib.uncertainty_band.V1Law`; ``law_replicates``: its
    coefficients per bootstrap replicate; ``sliding``, ``break_away``, ``sinusoids``: per-run data.
    """

    settings: IdentificationSettings
    sliding: SlidingRuns
    break_away: BreakAwayRuns
    sinusoids: SinusoidRuns
    law: ub.V1Law
    law_replicates: dict

    def _conf(self) -> float:
        return self.settings.confidence

    def sliding_estimates(self, speed_min: float | None = None, speed_max: float | None = None):
        """``(F_s, f_p)`` as :class:`~frictionlib.identification.bootstrap.Estimate` over the sliding speed range
        (default: the runs' range)."""
        return self.sliding.estimates(self._conf(), speed_min, speed_max)

    @property
    def presliding_uncertainty(self) -> Estimate:
        """``f_s``: the largest break-away friction over the ramps."""
        return Estimate.from_replicates(self.break_away.peak.max(), self.break_away.boot_fs, self._conf())

    def law_estimates(self) -> dict:
        """The law's coefficients as :class:`~frictionlib.identification.bootstrap.Estimate` (kappa; the exponents for
        the power form)."""
        return {name: Estimate.from_replicates(getattr(self.law, name), reps, self._conf())
                for name, reps in self.law_replicates.items()}

    def designed_v1(self, reference_position, period: float, velocity=None, acceleration=None,
                    method: str = "rms") -> tuple[np.ndarray, np.ndarray]:
        """Designed ``v1`` per reference run (B,) on the data, and per replicate (n_bootstrap, B)."""
        return ub.design_v1_replicates(self.law, self.law_replicates, reference_position, period, velocity,
                                       acceleration, method)

    def for_reference(self, reference_position, period: float, velocity=None, acceleration=None,
                      method: str = "rms", per_run: bool = True) -> "ReferenceVariables":
        """The SMC variables for a reference, ``(n,)`` or ``(B, n)`` [m] every ``period`` s.

        ``v1`` per reference run from the law at its equivalent sinusoid
        (``method`` of :func:`~frictionlib.uncertainty_band.design_v1`), or with
        ``per_run=False`` one ``v1`` for every run, the largest of them; ``F_s``
        and ``f_p`` over the sliding speeds from the smallest ``v1`` used to the
        reference's largest speed (an error if that is outside the
        constant-velocity runs); ``f_s``.
        """
        v1, boot = self.designed_v1(reference_position, period, velocity, acceleration, method)
        if not per_run:
            v1 = np.full_like(v1, v1.max())
            boot = np.repeat(boot.max(axis=1, keepdims=True), v1.size, axis=1)
        x = np.atleast_2d(np.asarray(reference_position, dtype=float))
        speed = np.gradient(x, period, axis=1) if velocity is None else np.atleast_2d(velocity)
        speed_min, speed_max = float(np.min(v1)), float(np.max(np.abs(speed)))
        F_s, f_p = self.sliding_estimates(speed_min, speed_max)
        return ReferenceVariables(v1=v1, v1_estimates=tuple(Estimate.from_replicates(v, boot[:, i], self._conf())
                                                            for i, v in enumerate(v1)),
                                  speed_min=speed_min, speed_max=speed_max,
                                  speed_min_estimate=Estimate.from_replicates(speed_min, boot.min(axis=1),
                                                                              self._conf()),
                                  static_friction=F_s, sliding_uncertainty=f_p,
                                  presliding_uncertainty=self.presliding_uncertainty)

    def sinusoid_check(self, static_friction: float, sliding_uncertainty: float) -> pd.DataFrame:
        """Do the sinusoids keep to the controller's assumptions? Per run (after the first reversal):

        ``presliding_max_N``: largest ``|F|`` at ``|v|`` < the run's v1 (should be <= f_s);
        ``band_excess_N``: largest ``|F - F_s sign(v)| - f_p`` at ``|v| >= v1`` (<= 0 inside the band);
        ``outside_fraction``: share of those samples outside the band.
        """
        s = self.sinusoids
        rows = []
        for r in range(s.v1.size):
            v, F = s.velocity[r], s.friction[r]
            first = np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))
            keep = np.arange(v.size) > (first[0] if first.size else v.size)
            slow, fast = keep & (np.abs(v) < s.v1[r]), keep & (np.abs(v) >= s.v1[r])
            dev = np.abs(F[fast] - static_friction * np.sign(v[fast])) - sliding_uncertainty
            rows.append({"amplitude_m": s.amplitude[r], "frequency_Hz": s.frequency[r], "v1_m_per_s": s.v1[r],
                         "presliding_max_N": float(np.abs(F[slow]).max()) if np.any(slow) else np.nan,
                         "band_excess_N": float(dev.max()) if dev.size else np.nan,
                         "outside_fraction": float(np.mean(dev > 0)) if dev.size else np.nan})
        return pd.DataFrame(rows)

    def table(self, speed_min: float | None = None, speed_max: float | None = None) -> pd.DataFrame:
        """Estimates with bootstrap std and interval (F_s and f_p over ``[speed_min, speed_max]``)."""
        F_s, f_p = self.sliding_estimates(speed_min, speed_max)
        rows = [("F_s", F_s, "N"), ("f_p", f_p, "N"), ("f_s", self.presliding_uncertainty, "N")]
        units = {"kappa": "m^0.5" if self.law.form == "fixed" else "SI", "frequency_exponent": "-",
                 "amplitude_exponent": "-"}
        rows += [(name, e, units[name]) for name, e in self.law_estimates().items()]
        return estimate_table(rows)


@dataclass(frozen=True, eq=False)
class ReferenceVariables:
    """SMC variables designed for one set of reference runs (:meth:`SMCIdentification.for_reference`)."""

    v1: np.ndarray
    v1_estimates: tuple
    speed_min: float
    speed_max: float
    speed_min_estimate: Estimate
    static_friction: Estimate
    sliding_uncertainty: Estimate
    presliding_uncertainty: Estimate

    def sliding_mode_params(self, template, per_run_v1: bool = True):
        """``template`` (a :class:`~frictionlib.controllers.sliding_mode.SlidingModeParams`) with the identified
        ``F_s, f_s, f_p`` and ``v1`` (one per reference run, or their median if ``per_run_v1`` is False)."""
        v1 = self.v1 if per_run_v1 else float(np.median(self.v1))
        return dataclasses.replace(template, static_friction=self.static_friction.value,
                                   sliding_uncertainty=self.sliding_uncertainty.value,
                                   presliding_uncertainty=self.presliding_uncertainty.value,
                                   presliding_velocity=v1)

    def table(self) -> pd.DataFrame:
        rows = [("F_s", self.static_friction, "N"), ("f_p", self.sliding_uncertainty, "N"),
                ("f_s", self.presliding_uncertainty, "N"), ("min v1 over the runs", self.speed_min_estimate, "m/s")]
        return estimate_table(rows)


# ---------------------------------------------------------------------------------------------
# the user-facing function

def identify_smc_variables(sliding, break_away, sinusoids, settings: IdentificationSettings | None = None,
                           amplitude=None, frequency=None) -> SMCIdentification:
    """Estimate ``F_s``, ``f_p``, ``f_s`` and the law ``v1(A, f)`` from measured records, with bootstrap uncertainty.

    Parameters
    ----------
    sliding, break_away, sinusoids
        the three experiments, each a :class:`~frictionlib.identification.designed_runs.MeasuredRuns` (position [m],
        drive force [N], sampling period [s]) or a list of them (groups of runs with their own length or
        period); what each must contain is in the module docstring
    settings
        :class:`~frictionlib.identification.designed_runs.IdentificationSettings` (mass, smoothing, definitions,
        bootstrap)
    amplitude, frequency
        of the sinusoid runs ([m], [Hz], one per run in group order); estimated from the measured position if
        not given

    ``F_s`` and ``f_p`` depend on the sliding speed range: use
    :meth:`SMCIdentification.for_reference` for a reference (range from its
    designed ``v1`` to its largest speed), or :meth:`SMCIdentification.sliding_estimates`.
    """
    settings = IdentificationSettings() if settings is None else settings
    if not isinstance(settings, IdentificationSettings):
        raise ValueError(f"settings must be IdentificationSettings, got {type(settings).__name__}")
    groups = {name: _as_groups(name, runs) for name, runs in
              (("sliding", sliding), ("break_away", break_away), ("sinusoids", sinusoids))}
    rng = np.random.default_rng(settings.bootstrap_seed)
    slide = _sliding_runs(groups["sliding"], settings, rng)
    ramps = _break_away_runs(groups["break_away"], settings, rng)
    sines = _sinusoid_runs(groups["sinusoids"], slide.curve, settings, rng, amplitude, frequency)
    needed = 2 if settings.v1_form == "fixed" else 4
    if sines.v1.size < needed:
        raise ValueError(f"sinusoids: {sines.v1.size} runs are too few for the {settings.v1_form} law "
                         f"(need {needed})")
    law = ub.fit_v1_law(sines.amplitude, sines.frequency, sines.v1, form=settings.v1_form)
    reps = _law_replicates(sines, settings.v1_form, settings.law_resampling, rng)
    return SMCIdentification(settings=settings, sliding=slide, break_away=ramps, sinusoids=sines, law=law,
                             law_replicates=reps)

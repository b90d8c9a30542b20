"""Step size: the plant integrator's loops of the 1 kg mass at halved plant steps."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.plant import simulate_open_loop
from frictionlib.validation import as_finite_array, positive, positive_int
from frictionlib.book.ch02_friction_models.phenomena.common import check_plant

__all__ = ["MS", "StepSizeConvergence", "step_size_convergence"]

#: s -> ms
MS = 1e3


@dataclass(frozen=True)
class StepSizeConvergence:
    """Loops of the 1 kg mass under ``u = U sin(2 pi f t)``, simulated at several plant steps.

    ``t`` common sample times; ``x``/``force`` have shape
    ``(n_steps, n_amplitudes, n_t)``. ``loop_change[i, a]``: largest
    ``|x_i - x_{i+1}|`` relative to the peak-to-peak displacement of amplitude
    ``a``, between step ``steps[i]`` and the next (smaller) one.
    """

    steps: np.ndarray
    force_amplitudes: np.ndarray
    frequency: float
    t: np.ndarray
    u: np.ndarray
    x: np.ndarray
    force: np.ndarray
    loop_change: np.ndarray

    def table(self) -> pd.DataFrame:
        """One row per halving (coarser step in ms), one column of ``loop_change`` (in %) per force amplitude."""
        change = pd.DataFrame(100 * self.loop_change,
                              columns=[f"change of the loop (%), $U$ = {u:g} N" for u in self.force_amplitudes])
        change.insert(0, "step $h$ halved from (ms)", self.steps[:-1] * MS)
        return change


def step_size_convergence(params: AsperityParams, steps=(2e-4, 1e-4, 5e-5, 2.5e-5),
                          force_amplitudes=(1.2, 3.0), frequency: float = 2.0, periods: int = 2,
                          mass: float = 1.0) -> StepSizeConvergence:
    """Halve the plant step and compare the hysteresis loops (presliding and sliding amplitudes).

    The force rises smoothly, ``u = U sin(2 pi f t) (1 - exp(-20 f t))``, so
    the lightly damped presliding resonance (``sqrt(sum k / m)``) is hardly
    excited. One batched simulation (over amplitudes) per step size;
    different steps cannot share a batch.
    """
    params = check_plant(params)
    steps = as_finite_array("steps", steps, ndim=1)
    if steps.size < 2 or np.any(steps <= 0) or np.any(np.diff(steps) >= 0):
        raise ValueError("steps must be > 0 and decreasing, at least two")
    if not np.allclose(steps[0] / steps, np.round(steps[0] / steps)):
        raise ValueError("steps must divide the first (coarsest) step")
    amps = as_finite_array("force_amplitudes", force_amplitudes, ndim=1)
    if np.any(amps <= 0):
        raise ValueError("force_amplitudes must be > 0")
    frequency = positive("frequency", frequency)
    duration = positive_int("periods", periods) / frequency
    t = np.arange(int(round(duration / steps[0])) + 1) * steps[0]
    model = AsperityModel(params)

    def force_history(time):
        return amps[:, None] * (np.sin(2 * np.pi * frequency * time) * (1 - np.exp(-20 * frequency * time)))

    xs, fs = [], []
    for h in steps:
        every = int(round(steps[0] / h))
        th = np.arange((t.size - 1) * every) * h   # u held over the step starting at th
        r = simulate_open_loop(model, force_history(th), mass, h)
        zero = np.zeros((amps.size, 1))
        xs.append(np.concatenate([zero, r["x"][:, every - 1::every]], axis=1))
        fs.append(np.concatenate([zero, r["f"][:, every - 1::every]], axis=1))
    x, force = np.array(xs), np.array(fs)
    span = x[-1].max(axis=-1) - x[-1].min(axis=-1)
    change = np.max(np.abs(np.diff(x, axis=0)), axis=-1) / span[None, :]
    return StepSizeConvergence(steps=steps, force_amplitudes=amps, frequency=frequency, t=t,
                               u=force_history(t), x=x, force=force, loop_change=change)

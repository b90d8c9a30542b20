"""Chapter 7's settings and its simulated experiments, recorded the way a stage records them.

The experiments are the ones a user can run on a real stage, simulated on the
book's asperity plant (``config.plant``) at the loop of the book
(``config.setup``: control period = recording period, plant sub-steps) and
recorded as a stage records them: the position from the encoder (the white
noise and quantisation of ``config.noise``, the library's one measurement
model) and the drive force with additive white noise (``force_noise_std``).

- constant-velocity runs at ``sliding_speeds`` in both directions,
  prescribed motion (a stiff position loop), drive force = friction;
- force ramps from rest, ``ramps_per_direction`` per direction, on the
  mass (:func:`frictionlib.plant.simulate_open_loop`, the ramp held over each
  control period as a digital controller applies it);
- sinusoids ``A sin(2 pi f t)`` over the grid ``sinusoid_amplitudes`` x
  ``sinusoid_frequencies``, prescribed motion, drive force ``m*xddot + F``.

The whole protocol is repeated ``repeats`` times. Runs of one length form a
group (one per sliding speed, the ramps, one per sinusoid frequency), and each
group is ONE batched simulation holding all repeats. Every run has its own
stretch of surface and its own noise: run ``j`` (numbered in simulation order:
the sliding groups by speed, the ramps, the sinusoid groups by frequency;
repeat-major within a group) uses the junction population ``plant seed +
surface_seed_offset + j`` and the noise seeds ``position_noise_seed_start + j``
and ``force_noise_seed_start + j``.

Settings (:func:`load_settings`): ``data/identification.json`` keys
``experiments`` (:class:`IdentificationExperiments`) and ``analysis`` (the
:class:`~frictionlib.identification.smc_variables.IdentificationSettings`
without the two numbers that belong elsewhere: the moving mass is the plant
mass of ``config.setup``, and the tolerance of the ``v1`` definition is chapter
4's, ``data/v1_design.json`` ``tolerance``, as is the design method).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frictionlib.disturbances import gaussian_input_disturbance, position_noise, quantize
from frictionlib.identification.smc_variables import IdentificationSettings, MeasuredRuns
from frictionlib.params import ParameterSet
from frictionlib.plant import simulate_open_loop
from frictionlib.validation import as_finite_array, nonnegative, one_of, positive, positive_int, seed, seeds

__all__ = ["SECTION", "BORROWED", "IdentificationExperiments", "ChapterSettings", "load_settings",
           "ExperimentRecords", "experiment_runs", "surface_seeds", "run_protocol"]

#: the chapter's input section (``data/identification.json``)
SECTION = "identification"
#: what the analysis section must not hold, and where each value comes from
BORROWED = {"mass": "setup.json plant_mass", "v1_tolerance": "v1_design.json tolerance"}


def _tuple(name: str, value, minimum: int = 1) -> tuple:
    arr = as_finite_array(name, value, ndim=1)
    if arr.size < minimum or np.any(arr <= 0) or np.unique(arr).size != arr.size:
        raise ValueError(f"{name} must hold at least {minimum} distinct values > 0, got {value!r}")
    return tuple(float(a) for a in arr)


@dataclass(frozen=True)
class IdentificationExperiments(ParameterSet):
    """The simulated protocol (SI units; ``data/identification.json``, key ``experiments``).

    sliding_speeds : constant-velocity speeds [m/s], each run in both directions
    sliding_travel, sliding_min_duration : a run lasts ``max(sliding_travel/speed, sliding_min_duration)`` [m], [s]
    ramp_rate, ramp_duration, ramps_per_direction : force ramps [N/s], their length [s], count per sign
    sinusoid_amplitudes, sinusoid_frequencies, sinusoid_periods : the sinusoid grid [m], [Hz], periods per run
    force_noise_std : white noise of the recorded drive force [N]
    repeats : independent repetitions of the whole protocol (>= 2: the check of the bootstrap)
    surface_seed_offset, position_noise_seed_start, force_noise_seed_start : seeds (module docstring)
    speed_min_scan : lower ends of the sliding speed range for the F_s/f_p sensitivity table [m/s]
    smc_key : the tuned SMC set (chapter 3) the identified variables are compared with and copied into
    closed_loop_seeds : reference seeds of the closed-loop comparison (the paper's reference type)
    figure_amplitude, figure_frequency : the sinusoid shown in the friction-velocity figure (on the grid)
    premise_bins : equal bins of |v|/v1 in the premise profile
    """

    sliding_speeds: tuple
    sliding_travel: float
    sliding_min_duration: float
    ramp_rate: float
    ramp_duration: float
    ramps_per_direction: int
    sinusoid_amplitudes: tuple
    sinusoid_frequencies: tuple
    sinusoid_periods: int
    force_noise_std: float
    repeats: int
    surface_seed_offset: int
    position_noise_seed_start: int
    force_noise_seed_start: int
    speed_min_scan: tuple
    smc_key: str
    closed_loop_seeds: tuple
    figure_amplitude: float
    figure_frequency: float
    premise_bins: int = 30

    def __post_init__(self):
        for name in ("sliding_travel", "sliding_min_duration", "ramp_rate", "ramp_duration",
                     "figure_amplitude", "figure_frequency"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("sliding_speeds", "sinusoid_amplitudes", "sinusoid_frequencies", "speed_min_scan"):
            object.__setattr__(self, name, _tuple(name, getattr(self, name), 2 if name != "speed_min_scan" else 1))
        object.__setattr__(self, "force_noise_std", nonnegative("force_noise_std", self.force_noise_std))
        for name in ("ramps_per_direction", "repeats", "sinusoid_periods", "premise_bins"):
            object.__setattr__(self, name, positive_int(name, getattr(self, name)))
        if self.sinusoid_periods < 2:
            raise ValueError(f"sinusoid_periods must be >= 2 (complete branches), got {self.sinusoid_periods}")
        if self.repeats < 2:
            raise ValueError(f"repeats must be >= 2 (the spread over repeats checks the bootstrap), "
                             f"got {self.repeats}")
        for name in ("surface_seed_offset", "position_noise_seed_start", "force_noise_seed_start"):
            object.__setattr__(self, name, seed(name, getattr(self, name)))
        object.__setattr__(self, "closed_loop_seeds", seeds("closed_loop_seeds", self.closed_loop_seeds))
        if len(self.closed_loop_seeds) < 2:
            raise ValueError("closed_loop_seeds must hold at least 2 seeds (an interval over runs)")
        if not isinstance(self.smc_key, str) or not self.smc_key:
            raise ValueError(f"smc_key must be a non-empty string, got {self.smc_key!r}")
        if self.figure_amplitude not in self.sinusoid_amplitudes or \
                self.figure_frequency not in self.sinusoid_frequencies:
            raise ValueError("figure_amplitude and figure_frequency must be on the sinusoid grid")

    @property
    def ramp_signs(self) -> np.ndarray:
        return np.tile([1.0, -1.0], self.ramps_per_direction)

    def sliding_duration(self, speed: float) -> float:
        return max(self.sliding_travel / speed, self.sliding_min_duration)


@dataclass(frozen=True)
class ChapterSettings:
    """Everything chapter 7 reads from the inputs: the protocol, the analysis, chapter 4's design method,
    and the loop it is recorded at (control period [s], plant sub-steps)."""

    experiments: IdentificationExperiments
    analysis: IdentificationSettings
    design_method: str
    period: float
    substeps: int

    @property
    def plant_step(self) -> float:
        return self.period / self.substeps


def load_settings(config) -> ChapterSettings:
    """The chapter's settings from the configuration (see the module docstring for what comes from where)."""
    exp = config.section(SECTION, IdentificationExperiments, key="experiments")
    raw = dict(config.section(SECTION, key="analysis"))
    for name, home in BORROWED.items():
        if name in raw:
            raise ValueError(f"{SECTION}.json['analysis'] must not set {name!r}: it is {home} (one source)")
    design = config.section("v1_design")
    for key in ("tolerance", "design_method"):
        if key not in design:
            raise KeyError(f"{config.inputs / 'v1_design.json'} has no {key!r} (chapter 4's definition of v1)")
    raw.update(mass=config.setup.plant_mass, v1_tolerance=positive("v1_design.json tolerance", design["tolerance"]))
    analysis = IdentificationSettings.from_dict(
        raw, source=f"{SECTION}.json['analysis'] with setup.json plant_mass and v1_design.json tolerance")
    method = one_of("v1_design.json design_method", design["design_method"], ("rms", "reversal"))
    return ChapterSettings(exp, analysis, method, config.setup.control_period, config.setup.substeps)


# ---------------------------------------------------------------------------------------------
# the simulated experiments

@dataclass(frozen=True, eq=False)
class ExperimentRecords:
    """One group of runs of an experiment over all repeats, (repeats * runs_per_repeat, n) at the
    sample period: true position, true drive force, the plant's friction, the measured (noisy)
    position and force. ``commanded``: per run of one repeat, the commanded speed [m/s], ramp
    sign, or (amplitude [m], frequency [Hz]); ``surface_seeds``: the junction population of every run."""

    position: np.ndarray
    force: np.ndarray
    friction: np.ndarray
    measured_position: np.ndarray
    measured_force: np.ndarray
    period: float
    runs_per_repeat: int
    commanded: dict
    surface_seeds: np.ndarray

    def runs(self, repeat: int, noisy: bool = True) -> MeasuredRuns:
        sel = slice(repeat * self.runs_per_repeat, (repeat + 1) * self.runs_per_repeat)
        if noisy:
            return MeasuredRuns(self.measured_position[sel], self.measured_force[sel], self.period)
        return MeasuredRuns(self.position[sel], self.force[sel], self.period)


def experiment_runs(groups: list, repeat: int, noisy: bool = True) -> list:
    """The :class:`MeasuredRuns` of every group of one experiment for one repeat."""
    return [g.runs(repeat, noisy) for g in groups]


def surface_seeds(plant, exp: IdentificationExperiments, first: int, n: int) -> np.ndarray:
    """Junction-population seeds of runs ``first .. first + n - 1`` (module docstring)."""
    return plant.seed + exp.surface_seed_offset + first + np.arange(n)


def _measure(position, force, exp: IdentificationExperiments, noise, period: float, first: int):
    B, n = position.shape
    run = first + np.arange(B)
    x = quantize(position + position_noise(noise.position_noise_std, n, exp.position_noise_seed_start + run),
                 noise.encoder_resolution)
    if exp.force_noise_std == 0:
        return x, force.copy()
    u = force + gaussian_input_disturbance(exp.force_noise_std, n, period, exp.force_noise_seed_start + run)
    return x, u


def run_protocol(config, settings: ChapterSettings) -> dict:
    """Simulate every experiment for every repeat: one batched call per group of runs of one length
    (one per sliding speed, one for the ramps, one per sinusoid frequency), all repeats in it.

    Returns ``{"sliding", "break_away", "sinusoids"}`` -> list of :class:`ExperimentRecords`.
    """
    exp, plant, noise = settings.experiments, config.plant, config.noise
    mass = config.setup.plant_mass
    T, every = settings.period, settings.substeps
    h = settings.plant_step
    R = exp.repeats
    out = {"sliding": [], "break_away": [], "sinusoids": []}
    first = 0

    def surface(n):      # the book's plant, one independent surface per run (the plant table's population)
        return config.friction_model(surface_seeds(plant, exp, first, n))

    def record(name, xs, us, fs, commanded):
        nonlocal first
        per = xs.shape[0] // R
        out[name].append(ExperimentRecords(xs, us, fs, *_measure(xs, us, exp, noise, T, first), T, per, commanded,
                                           surface_seeds(plant, exp, first, xs.shape[0])))
        first += xs.shape[0]

    # constant velocity, prescribed motion, drive force = friction
    for speed in exp.sliding_speeds:
        signed = np.tile([speed, -speed], R)
        n = int(round(exp.sliding_duration(speed) / T)) * every + 1
        x = signed[:, None] * (h * np.arange(n))[None, :]
        f = surface(signed.size).drive(x, h)
        record("sliding", x[:, ::every], f[:, ::every], f[:, ::every], {"speed": signed[:2]})

    # force ramps on the mass, held over each control period
    signs = np.tile(exp.ramp_signs, R)
    n_ctrl = int(round(exp.ramp_duration / T))
    u = signs[:, None] * np.repeat(exp.ramp_rate * T * np.arange(n_ctrl), every)[None, :]
    sim = simulate_open_loop(surface(signs.size), u, mass, h)
    zero = np.zeros((signs.size, 1))
    xs = np.concatenate([zero, sim["x"][:, every - 1::every]], axis=1)[:, :n_ctrl]
    fs = np.concatenate([zero, sim["f"][:, every - 1::every]], axis=1)[:, :n_ctrl]
    record("break_away", xs, u[:, ::every], fs, {"sign": exp.ramp_signs})

    # sinusoids, prescribed motion, drive force = m*xddot + friction
    amps = np.array(exp.sinusoid_amplitudes)
    for freq in exp.sinusoid_frequencies:
        amp = np.tile(amps, R)
        n = int(round(exp.sinusoid_periods / freq / T)) * every + 1
        t = h * np.arange(n)
        omega = 2 * np.pi * freq
        x = amp[:, None] * np.sin(omega * t)[None, :]
        f = surface(amp.size).drive(x, h)
        xs, fs = x[:, ::every], f[:, ::every]
        record("sinusoids", xs, mass * (-omega ** 2 * xs) + fs, fs,
               {"amplitude": amps, "frequency": np.full(amps.size, freq)})
    return out

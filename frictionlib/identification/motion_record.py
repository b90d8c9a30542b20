"""The record a friction identification starts from: :class:`MotionRecord`.

A uniformly sampled log of a moving part: time, position and the drive force
``u`` (or a directly measured friction force). Sign convention ``u = m*xddot + F``
with the friction ``F`` resisting motion. Units: SI for a linear record (m, N,
kg); a rotary record is in rad, N m and kg m^2 (``position_unit`` and
``force_unit`` label the tables; other labels are refused).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import as_finite_array, nonnegative, positive

#: the units a record may be in, (position unit, force unit) -> the unit of its mass
UNITS = {("m", "N"): "kg", ("rad", "N m"): "kg m^2"}
#: the sampling period, the position's span and the largest force must lie in this range (in the record's
#: units): far outside it a unit or a scale factor is wrong (a position in nm read as m, a force in uN as N)
MAGNITUDE_LIMITS = (1e-12, 1e12)
#: the record's time steps may differ from their median by this fraction
TIME_STEP_TOLERANCE = 1e-3


@dataclass(frozen=True, eq=False)
class MotionRecord:
    """A uniformly sampled record of a moving part.

    Parameters
    ----------
    time
        (n,) increasing, uniform [s]
    position
        (n,) [m] (or [rad])
    drive_force
        (n,) the force that drives the part, ``u`` [N] (or motor torque [N m]); ``None`` if absent
    friction
        (n,) a directly measured friction force [N], same sign convention as the module's; ``None`` if absent
    position_unit, force_unit
        labels of the units ("m", "N" or "rad", "N m")
    name
        a label for tables
    position_resolution
        the position's quantisation step; ``None``: read from the record (:attr:`resolution`)

    At least one of ``drive_force`` and ``friction`` is needed.
    """

    time: object
    position: object
    drive_force: object = None
    friction: object = None
    position_unit: str = "m"
    force_unit: str = "N"
    name: str = "record"
    position_resolution: float | None = None

    def __post_init__(self):
        time = as_finite_array("time", self.time, ndim=1)
        if time.size < 3:
            raise ValueError(f"time must hold at least 3 samples, got {time.size}")
        steps = np.diff(time)
        if np.any(steps <= 0):
            k = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise ValueError(f"time must increase: sample {k} ({time[k]:g} s) follows {time[k - 1]:g} s")
        period = float(np.median(steps))
        off = np.flatnonzero(np.abs(steps - period) > TIME_STEP_TOLERANCE * period)
        if off.size:
            k = int(off[0]) + 1
            raise ValueError(f"time must be uniformly sampled: step {k} is {steps[k - 1]:g} s, the period "
                             f"{period:g} s ({off.size} irregular steps; resample or cut the record)")
        arrays = {"time": time}
        for name in ("position", "drive_force", "friction"):
            value = getattr(self, name)
            if value is None:
                arrays[name] = None
                continue
            arr = as_finite_array(name, value, ndim=1)
            if arr.shape != time.shape:
                raise ValueError(f"{name} must have the shape of time {time.shape}, got {arr.shape}")
            arrays[name] = arr
        if arrays["position"] is None:
            raise ValueError("position is required")
        if arrays["drive_force"] is None and arrays["friction"] is None:
            raise ValueError("drive_force or friction is required (the force that drives the part, or a measured "
                             "friction force)")
        for name, arr in arrays.items():
            if arr is not None:
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)
        for name in ("position_unit", "force_unit", "name"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"{name} must be a str, got {type(getattr(self, name)).__name__}")
        if (self.position_unit, self.force_unit) not in UNITS:
            raise ValueError(f"position_unit and force_unit must be one of "
                             f"{', '.join(f'{x!r} with {f!r}' for x, f in UNITS)} (SI, linear or rotary), got "
                             f"{self.position_unit!r} with {self.force_unit!r}: convert the record to SI")
        self._check_magnitudes(period)
        if self.position_resolution is not None:
            object.__setattr__(self, "position_resolution", nonnegative("position_resolution",
                                                                        self.position_resolution))

    def _check_magnitudes(self, period: float) -> None:
        lo, hi = MAGNITUDE_LIMITS
        checks = [("the sampling period", period, "s", "time"),
                  ("the position's span", float(np.ptp(self.position)), self.position_unit, "position")]
        for name in ("drive_force", "friction"):
            arr = getattr(self, name)
            if arr is not None:
                checks.append((f"the largest |{name}|", float(np.max(np.abs(arr))), self.force_unit, name))
        for what, value, unit, column in checks:
            if value != 0 and not lo <= value <= hi:
                raise ValueError(f"record {self.name!r}: {what} is {value:.3g} {unit}, outside {lo:g} to {hi:g} "
                                 f"{unit}: check the unit (scale factor) of {column}; the record must be in SI "
                                 f"({', '.join(' and '.join(k) for k in UNITS)})")

    @property
    def mass_unit(self) -> str:
        """The unit of the record's mass, kg (linear) or kg m^2 (rotary)."""
        return UNITS[(self.position_unit, self.force_unit)]

    @property
    def resolution(self) -> float:
        """The position's quantisation step, ``position_resolution`` if given, else the smallest non-zero
        position step when at least 95 % of the non-zero steps are whole multiples of it (within 1 %), else 0."""
        if self.position_resolution is not None:
            return self.position_resolution
        steps = np.abs(np.diff(self.position))
        steps = steps[steps > 0]
        if steps.size == 0:
            return 0.0
        q = float(steps.min())
        ratio = steps / q
        return q if np.mean(np.abs(ratio - np.round(ratio)) < 0.01) >= 0.95 else 0.0

    @property
    def period(self) -> float:
        return float(np.median(np.diff(self.time)))

    @property
    def n_samples(self) -> int:
        return int(self.time.size)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    @property
    def speed_unit(self) -> str:
        return f"{self.position_unit}/s"

    @property
    def has_measured_friction(self) -> bool:
        return self.friction is not None

    def take(self, index, name: str | None = None) -> "MotionRecord":
        """The samples ``index`` (a slice or contiguous indices) as a new record."""
        pick = lambda a: None if a is None else a[index]  # noqa: E731
        return MotionRecord(time=self.time[index], position=self.position[index],
                            drive_force=pick(self.drive_force), friction=pick(self.friction),
                            position_unit=self.position_unit, force_unit=self.force_unit,
                            name=name or self.name, position_resolution=self.position_resolution)

    def part(self, start: float, stop: float, name: str | None = None) -> "MotionRecord":
        """The samples with ``start <= time <= stop`` [s]."""
        keep = np.flatnonzero((self.time >= float(start)) & (self.time <= float(stop)))
        if keep.size < 3:
            raise ValueError(f"start={start!r}, stop={stop!r} select {keep.size} samples of {self.name} "
                             f"({self.time[0]:g} s to {self.time[-1]:g} s); at least 3 are needed")
        return self.take(slice(keep[0], keep[-1] + 1), name)

    def split(self, fraction: float = 0.5) -> tuple["MotionRecord", "MotionRecord"]:
        """The record cut in two at ``fraction`` of its samples: ``(first, second)``."""
        fraction = positive("fraction", fraction)
        if fraction >= 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        k = int(round(fraction * self.n_samples))
        return (self.take(slice(0, k), f"{self.name} (first {fraction:.0%})"),
                self.take(slice(k, None), f"{self.name} (last {1 - fraction:.0%})"))


__all__ = ["MotionRecord", "UNITS"]

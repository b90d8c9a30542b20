"""The controller interface, the registry of controller types, and the compiled form of a control law.

Every controller follows :class:`Controller`::

    controller.reset(batch, reference)            # allocate per-run state
    u = controller(k, position, velocity, reference)

``k`` is the control-step index (``0 <= k < reference.n_samples``, checked),
``position`` and ``velocity`` are the state the controller sees (measured or
estimated, shape ``(B,)``, finite), and the returned force ``u`` (shape
``(B,)``) is held over the next control period (zero-order hold, applied by
:func:`frictionlib.simulate.simulate`).

Registry
--------
A controller type is one class in one file plus one registration line::

    @register("PD", PDParams)
    class PD(Controller): ...

``"PD"`` is the ``"type"`` of its parameter sets in a controllers file (the
tuned sets of ``controllers_tuned.json``); :func:`load_parameter_sets` picks the
parameter class by that type and :func:`build_controller` builds the controller of a parameter set (each class
may take extra context in :meth:`Controller.from_params`, e.g. the
feedforward's friction estimate).

Compiled form
-------------
A library controller also describes its law, after :meth:`Controller.reset`,
as a :class:`LawTable`: per-run numbers in fixed columns, which the compiled
closed loop (:mod:`frictionlib.loop`) evaluates at compiled speed. Two laws
cover every library controller: ``PD_LAW`` (P/PD plus an optional
precomputed feedforward force, :mod:`.pd`, :mod:`.feedforward`) and
``SMC_LAW`` (switching or boundary-layer sliding mode with an optional
per-sample band schedule, :mod:`.sliding_mode`, :mod:`.adaptive`). A
controller without a table (user-written) runs in the Python loop.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass, field, fields

import numpy as np

from .. import params as _params
from ..references import Reference
from ..validation import as_finite_array, positive_int

__all__ = ["Controller", "LawTable", "register", "registered_types", "parameter_class", "build_controller",
           "load_parameter_sets", "PD_LAW", "SMC_LAW", "REAL_COLUMNS", "FLAG_COLUMNS", "RC", "FC"]

# --------------------------------------------------------------------------------------------
# parameter handling: scalars or 1-D arrays (one value per run)


def _gain(name: str, value, symbol: str | None = None, strictly_positive: bool = False):
    """A scalar (returned as float) or a 1-D array (read-only float array), >= 0 (or > 0)."""
    label = f"{name} ({symbol})" if symbol else name
    arr = as_finite_array(label, value)
    if arr.ndim > 1:
        raise ValueError(f"{label} must be a scalar or a 1-D array (one value per run), got shape {arr.shape}")
    if arr.ndim == 1 and arr.shape[0] == 0:
        raise ValueError(f"{label} must not be empty")
    if strictly_positive and np.any(arr <= 0):
        raise ValueError(f"{label} must be > 0, got {value!r}")
    if np.any(arr < 0):
        raise ValueError(f"{label} must be >= 0, got {value!r}")
    if arr.ndim == 0:
        return float(arr)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def _param_rows(params) -> int:
    """1 if every field is scalar, else the common length of the array fields (checked)."""
    lengths = {f.name: np.shape(getattr(params, f.name))[0] for f in fields(params)
               if isinstance(getattr(params, f.name), np.ndarray)}
    if not lengths:
        return 1
    if len(set(lengths.values())) > 1:
        raise ValueError(f"{type(params).__name__}: per-run parameter arrays have different lengths {lengths}")
    return next(iter(lengths.values()))


# --------------------------------------------------------------------------------------------
# the compiled form of a law

#: the law flag of a P/PD run (plus an optional precomputed feedforward) in a :class:`LawTable`
PD_LAW = 0
#: the law flag of a sliding-mode run in a :class:`LawTable`
SMC_LAW = 1
#: the float columns of a :class:`LawTable` (its array ``real``)
REAL_COLUMNS = ("proportional_gain", "derivative_gain", "mass", "bandwidth", "reaching_rate", "static_friction",
                "presliding_uncertainty", "sliding_uncertainty", "presliding_velocity", "boundary_layer",
                "divergence_limit", "force_limit")
#: the integer columns of a :class:`LawTable` (its array ``flags``)
FLAG_COLUMNS = ("law", "feedforward_row", "band_row", "reference_regime")
#: column index of each name of :data:`REAL_COLUMNS`
RC = {name: i for i, name in enumerate(REAL_COLUMNS)}
#: column index of each name of :data:`FLAG_COLUMNS`
FC = {name: i for i, name in enumerate(FLAG_COLUMNS)}


@dataclass(eq=False)
class LawTable:
    """The laws of a batch, one row per run, as the compiled loop reads them.

    Attributes
    ----------
    real
        (B, len(REAL_COLUMNS)) floats (``boundary_layer`` 0 = ``sign(s)``;
        ``divergence_limit`` inf = no guard; ``force_limit`` inf = no actuator saturation)
    flags
        (B, len(FLAG_COLUMNS)) ints: the law (``PD_LAW``/``SMC_LAW``), the
        row of ``feedforward`` and of ``band`` the run reads (-1 = none),
        1 if the SMC regime follows the reference velocity
    feedforward
        (R, n) precomputed feedforward forces [N]
    band
        (R, n) per-sample presliding band v1 [m/s] (the adaptive SMC)
    owners
        (controller, first run, end run): each receives its runs' final divergence flags and
        sliding variable after a compiled run (:meth:`Controller.finish_compiled`)
    """

    real: np.ndarray
    flags: np.ndarray
    feedforward: np.ndarray | None = None
    band: np.ndarray | None = None
    owners: list = field(default_factory=list)

    @classmethod
    def empty(cls, batch: int, law: int) -> "LawTable":
        """A table of ``batch`` runs of the law ``law`` with every number 0, no guard and no per-sample rows."""
        real = np.zeros((batch, len(REAL_COLUMNS)))
        real[:, RC["divergence_limit"]] = np.inf
        real[:, RC["force_limit"]] = np.inf
        flags = np.full((batch, len(FLAG_COLUMNS)), -1, dtype=np.int64)
        flags[:, FC["law"]] = law
        flags[:, FC["reference_regime"]] = 0
        return cls(real, flags)

    def set(self, name: str, value) -> None:
        """Set the float column ``name`` (one of :data:`REAL_COLUMNS`) for every run."""
        self.real[:, RC[name]] = value

    @property
    def batch(self) -> int:
        """The number of runs (rows)."""
        return self.real.shape[0]

    @staticmethod
    def concatenate(tables) -> "LawTable":
        """The tables of consecutive groups of runs as one table (rows of the per-sample arrays renumbered)."""
        tables = list(tables)
        out = LawTable(np.concatenate([t.real for t in tables]), np.concatenate([t.flags for t in tables]))
        start = 0
        for name, column in (("feedforward", FC["feedforward_row"]), ("band", FC["band_row"])):
            parts, offset, row = [], 0, 0
            for t in tables:
                rows = out.flags[row:row + t.batch, column]
                arr = getattr(t, name)
                if arr is not None:
                    rows[rows >= 0] += offset
                    parts.append(arr)
                    offset += arr.shape[0]
                row += t.batch
            setattr(out, name, np.concatenate(parts) if parts else None)
        for t in tables:
            out.owners.extend((c, a + start, b + start) for c, a, b in t.owners)
            start += t.batch
        return out


# --------------------------------------------------------------------------------------------
# the interface

class Controller(abc.ABC):
    """Digital controller: ``reset(batch, reference)``, then ``u = controller(k, x, v, reference)`` per period."""

    #: last sliding variable s (B,) for sliding-mode controllers, None otherwise
    sliding_variable: np.ndarray | None = None

    def __init__(self, params):
        self.params = params
        #: number of per-run parameter rows (1 = shared by any batch)
        self.n_param_rows = _param_rows(params)
        self._batch = None
        self._n_samples = None

    @classmethod
    def from_params(cls, params, **context) -> "Controller":
        """The controller of a parameter set (the registry's builder; ``context`` is for types that need more)."""
        if context:
            raise TypeError(f"{cls.__name__} takes no context, got {sorted(context)}")
        return cls(params)

    def reset(self, batch: int, reference: Reference) -> None:
        """Prepare for ``batch`` runs following ``reference`` (which must hold 1 or ``batch`` runs)."""
        batch = positive_int("batch", batch)
        if self.n_param_rows not in (1, batch):
            raise ValueError(f"{type(self).__name__} holds {self.n_param_rows} parameter rows; "
                             f"batch must be 1 or {self.n_param_rows}, got {batch}")
        if not isinstance(reference, Reference):
            raise ValueError(f"reference must be a Reference, got {type(reference).__name__}")
        if reference.batch not in (1, batch):
            raise ValueError(f"reference holds {reference.batch} runs, batch is {batch}")
        self._batch = batch
        self._n_samples = reference.n_samples

    def __call__(self, k: int, position, velocity, reference: Reference) -> np.ndarray:
        if self._batch is None:
            raise RuntimeError(f"{type(self).__name__}.reset(batch, reference) must be called first")
        if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)):
            raise TypeError(f"k (the control-step index) must be an int, got {type(k).__name__}")
        if not 0 <= k < reference.n_samples:
            raise ValueError(f"k (the control-step index) must be in [0, {reference.n_samples}), got {k}")
        x = as_finite_array("position", position)
        v = as_finite_array("velocity", velocity)
        if x.shape != (self._batch,) or v.shape != (self._batch,):
            raise ValueError(f"position {x.shape} and velocity {v.shape} must have shape ({self._batch},)")
        return self._control(int(k), x, v, reference)

    @abc.abstractmethod
    def _control(self, k: int, x: np.ndarray, v: np.ndarray, reference: Reference) -> np.ndarray:
        """The control law for step ``k`` (inputs checked)."""

    def law_table(self) -> LawTable | None:
        """The compiled form of the law after :meth:`reset` (None: this controller runs in Python only)."""
        return None

    def finish_compiled(self, diverged: np.ndarray, sliding_variable: np.ndarray) -> None:
        """After a compiled run: take the final state a Python run would leave (flags and ``s`` of the last step)."""

    def _own_law(self, cls) -> bool:
        """True if the law is ``cls``'s own (a subclass that overrides ``_control`` has no compiled form)."""
        return type(self)._control is cls._control and self._batch is not None


# --------------------------------------------------------------------------------------------
# the registry

_REGISTRY: dict[str, tuple[type, type]] = {}


def register(type_name: str, params_class: type):
    """Class decorator: ``type_name`` (the JSON ``"type"``) -> (``params_class``, the controller class)."""
    def decorate(controller_class):
        if type_name in _REGISTRY and _REGISTRY[type_name][1] is not controller_class:
            raise ValueError(f"controller type {type_name!r} is already registered")
        _REGISTRY[type_name] = (params_class, controller_class)
        return controller_class
    return decorate


def registered_types() -> tuple[str, ...]:
    """The registered controller types (the JSON ``"type"`` names), sorted."""
    return tuple(sorted(_REGISTRY))


def parameter_class(type_name: str) -> type:
    """The parameter class registered for the controller type ``type_name`` (ValueError if unknown)."""
    if type_name not in _REGISTRY:
        raise ValueError(f"controller type must be one of {registered_types()}, got {type_name!r}")
    return _REGISTRY[type_name][0]


def build_controller(params, **context) -> Controller:
    """The controller of a parameter set, looked up by its class in the registry."""
    for params_class, controller_class in _REGISTRY.values():
        if type(params) is params_class:
            return controller_class.from_params(params, **context)
    names = ", ".join(p.__name__ for p, _ in _REGISTRY.values())
    raise TypeError(f"params must be one of {names}, got {type(params).__name__}")


def load_parameter_sets(path) -> dict:
    """Every parameter set of a controllers file, ``{name: ParameterSet}`` (class from each entry's ``"type"``).

    ``path`` is the file itself (the configuration names it); errors name the file and the entry.
    """
    from pathlib import Path

    path = Path(path)
    entries = _params.read_json(path)
    if not isinstance(entries, dict):
        raise ValueError(f"{path}: expected a JSON object of parameter sets")
    out = {}
    for key, entry in entries.items():
        if key == "description":
            continue
        if not isinstance(entry, dict):
            raise ValueError(f"{path}: entry {key!r} must be a JSON object")
        entry = dict(entry)
        kind = entry.pop("type", None)
        try:
            params_class = parameter_class(kind)
        except ValueError as exc:
            raise ValueError(f"{path}: entry {key!r}: {exc}") from None
        out[key] = params_class.from_dict(entry, source=f"{path.name}[{key!r}]")
    return out

"""The book's scheme table: the controllers it compares, in one vocabulary.

A *scheme* is a controller the book compares with the others: P, PD, P+FF,
PD+FF, the SMC and the SMC with a boundary layer. Its key (``"P_feedforward"``)
is the one name code uses everywhere: the key of its tuned parameter set in
``controllers_tuned.json``, of its rows in every result table, of its colour.
Its label (``"P+FF"``) is what the reader reads, in tables, legends and the
scorecard's quantity names. Chapters, figures, the study and the scorecard take
keys, labels, colours and the order of the comparison from here.

A new controller compared everywhere is its controller file (a
:class:`~frictionlib.controllers.Controller` registered with
:func:`frictionlib.controllers.register`) plus one row here (or one
:func:`register` call): its parameters either come from the tuning
(``params=None``: the tuned set under its key) or are given in the row.
"""
from __future__ import annotations

from dataclasses import dataclass

from frictionlib.params import ParameterSet

__all__ = ["Scheme", "SCHEMES", "register", "scheme", "label", "colour", "labels", "table2_keys",
           "PAPER_KEYS", "parameters"]


@dataclass(frozen=True)
class Scheme:
    """One row of the scheme table.

    key : the code's name (the tuned set's key); label : the reader's name; colour : a matplotlib colour,
    the same in every figure; in_table2 : compared in Table 2 (and the real plant's comparison);
    in_paper : one of the paper's own schemes (its Table 2 rows); params : the parameter set when the row
    fixes it (None: the tuned set of ``controllers_tuned.json`` under ``key``); description : one sentence.
    """

    key: str
    label: str
    colour: str
    in_table2: bool
    in_paper: bool
    params: ParameterSet | None = None
    description: str = ""

    def __post_init__(self):
        for name in ("key", "label", "colour"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ValueError(f"{name} must be a non-empty string, got {value!r}")
        if self.params is not None and not isinstance(self.params, ParameterSet):
            raise TypeError(f"params must be a ParameterSet or None, got {type(self.params).__name__}")


#: the schemes, in the order of every comparison
SCHEMES: dict[str, Scheme] = {}


def register(row: Scheme) -> Scheme:
    """Add a scheme to the table (a key is registered once; labels are unique too)."""
    if not isinstance(row, Scheme):
        raise TypeError(f"row must be a Scheme, got {type(row).__name__}")
    if row.key in SCHEMES and SCHEMES[row.key] != row:
        raise ValueError(f"a scheme with key {row.key!r} is already registered")
    if any(s.label == row.label and s.key != row.key for s in SCHEMES.values()):
        raise ValueError(f"the label {row.label!r} is taken")
    SCHEMES[row.key] = row
    return row


def scheme(key: str) -> Scheme:
    """The row of ``key``; an error naming the known keys otherwise."""
    if key not in SCHEMES:
        raise ValueError(f"scheme must be one of {tuple(SCHEMES)}, got {key!r}")
    return SCHEMES[key]


def label(key: str) -> str:
    """What the reader reads for the scheme ``key``."""
    return scheme(key).label


def colour(key: str) -> str:
    """The scheme's colour in every figure."""
    return scheme(key).colour


def labels(keys=None) -> dict[str, str]:
    """``{key: label}`` for ``keys`` (default: every scheme)."""
    return {k: label(k) for k in (SCHEMES if keys is None else keys)}


def table2_keys() -> tuple[str, ...]:
    """The schemes of Table 2, in table order."""
    return tuple(k for k, s in SCHEMES.items() if s.in_table2)


def parameters(key: str, tuned) -> ParameterSet:
    """The parameter set of ``key``: the row's own, or the tuned set under ``key`` in ``tuned``."""
    row = scheme(key)
    if row.params is not None:
        return row.params
    if key not in tuned:
        raise KeyError(f"no tuned parameter set {key!r}; the tuned sets are {sorted(tuned)}")
    return tuned[key]


for _row in (
        Scheme("P", "P", "C3", True, True, description="pure proportional feedback"),
        Scheme("PD", "PD", "C4", True, False, description="proportional-derivative feedback"),
        Scheme("P_feedforward", "P+FF", "C1", True, True,
               description="P plus the inverse-model feedforward with the GMS friction estimate"),
        Scheme("PD_feedforward", "PD+FF", "C5", True, False, description="PD plus the same feedforward"),
        Scheme("SMC", "SMC", "C0", True, True, description="the switching sliding mode controller"),
        Scheme("SMC_boundary_layer", "SMC, boundary layer", "C2", False, False,
               description="the SMC with sat(s/Phi) in a boundary layer"),
):
    register(_row)

#: the paper's own schemes (its Table 2 rows), by key
PAPER_KEYS = tuple(k for k, s in SCHEMES.items() if s.in_paper)

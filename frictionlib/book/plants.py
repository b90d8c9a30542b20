"""The book's plant table: which friction model the book's mass slides on.

``data/setup.json`` names the plant (``"plant": "asperity"``); this table says
what that name means: the input file of its parameters, their class, and how
to build the friction model of one surface or of several independent surfaces
(one per seed). Every chapter that simulates *the book's plant* builds it from
the configuration (:meth:`frictionlib.book.config.BookConfig.friction_model`,
:meth:`~frictionlib.book.config.BookConfig.book_plant`), never from a model
class of its own, so a new plant book-wide is its model file (a
:class:`~frictionlib.friction.base.FrictionModel`) plus one row here (or one
:func:`register` call) and its parameter file in ``data/``.

Chapter 2 studies the asperity-level model itself (its junctions, ageing and
population): its experiments take :class:`~frictionlib.friction.asperity.AsperityParams`
and say so when the book's plant is another model.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from frictionlib.friction.asperity import AsperityModel, AsperityParams
from frictionlib.friction.base import FrictionModel
from frictionlib.params import ParameterSet

__all__ = ["PlantKind", "PLANTS", "register", "plant_kind"]


@dataclass(frozen=True)
class PlantKind:
    """One row of the plant table.

    key : the name ``setup.json`` uses; params_file : the input file of its parameters;
    params_type : their :class:`~frictionlib.params.ParameterSet` class;
    model : ``model(params) -> FrictionModel``, one surface shared by every run of a batch;
    population : ``population(params, seeds) -> FrictionModel``, one independent surface per seed
        (None for a deterministic model: the one surface serves every run);
    description : what the plant is, for the reader.
    """

    key: str
    params_file: str
    params_type: type
    model: Callable[[ParameterSet], FrictionModel]
    population: Callable[[ParameterSet, list], FrictionModel] | None
    description: str

    def __post_init__(self):
        if not isinstance(self.key, str) or not self.key.isidentifier():
            raise ValueError(f"key must be an identifier, got {self.key!r}")
        if not isinstance(self.params_file, str) or not self.params_file.endswith(".json"):
            raise ValueError(f"params_file must name a .json input file, got {self.params_file!r}")
        if not (isinstance(self.params_type, type) and issubclass(self.params_type, ParameterSet)):
            raise TypeError(f"params_type must be a ParameterSet class, got {self.params_type!r}")
        if not callable(self.model) or (self.population is not None and not callable(self.population)):
            raise TypeError("model (and population, when given) must be callable")

    def build(self, params, seeds=None) -> FrictionModel:
        """The friction model of ``params``: one surface, or one per seed where the plant has populations."""
        if not isinstance(params, self.params_type):
            raise TypeError(f"the plant {self.key!r} needs {self.params_type.__name__}, got {type(params).__name__}")
        if seeds is None or self.population is None:
            return self.model(params)
        return self.population(params, list(seeds))


#: the plants the book knows, by the name ``setup.json`` uses
PLANTS: dict[str, PlantKind] = {}


def register(kind: PlantKind) -> PlantKind:
    """Add a plant to the table (a name is registered once)."""
    if not isinstance(kind, PlantKind):
        raise TypeError(f"kind must be a PlantKind, got {type(kind).__name__}")
    if kind.key in PLANTS and PLANTS[kind.key] != kind:
        raise ValueError(f"a plant named {kind.key!r} is already registered")
    PLANTS[kind.key] = kind
    return kind


def plant_kind(key: str) -> PlantKind:
    """The row of ``key``; an error listing the known plants otherwise."""
    if key not in PLANTS:
        raise ValueError(f"plant must be one of {sorted(PLANTS)}, got {key!r}")
    return PLANTS[key]


register(PlantKind(
    key="asperity", params_file="plant_asperity.json", params_type=AsperityParams,
    model=AsperityModel, population=AsperityModel.from_seeds,
    description="the asperity-level plant: elastic-plastic junctions that rupture, re-form and age "
                "(our reconstruction, chapter 2)"))

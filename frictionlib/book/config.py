"""The book's explicit configuration: everything an experiment needs that is not computed.

One :class:`BookConfig` is built once (``BookConfig.load()``) and passed into
every experiment function and every pipeline step. It names the folders
(``inputs``: the input parameter sets; ``results``: the derived results, a
:class:`~frictionlib.book.results.ResultStore`; ``external``: the real measured data
sets) and holds the shared setup parsed and validated at load time:

- ``setup``: the loop of the book (the plant's name, its mass, the control period, plant sub-steps),
  ``data/setup.json``;
- ``plant``: the parameters of the book's plant, from the file the plant table names for it
  (:mod:`frictionlib.book.plants`; the asperity-level plant, ``data/plant_asperity.json``);
  :meth:`BookConfig.friction_model` and :meth:`BookConfig.book_plant` build it;
- ``reference``: the paper's filtered random reference and its seeds, ``data/reference_random.json``;
- ``noise``: sensor imperfections, disturbance level and the Monte Carlo seeds, ``data/noise.json``;
- ``paper``: the paper's published numbers, ``data/paper_results.json`` (a target to compare
  against, never an input of a computation);
- every other ``*.json`` of the inputs folder as a *section* (a chapter's settings),
  parsed by its owner with :meth:`BookConfig.section`.

The folders: ``inputs`` (the parameter sets), ``results`` (the pipeline's
derived results, default ``<inputs>/results``), ``external`` (the real data
sets, default ``<inputs>/external``) and ``study`` (the study's store of
chapter 10, default ``<inputs>/study``); each can be given to :meth:`BookConfig.load`.

Nothing in an experiment reads ``data/`` on its own: a file that is missing is
an error at load time (inputs) or at first use (derived results, with the
command that produces them).

While an :func:`access_log` is open, every configuration notes what is asked of
it: the input files behind each attribute taken (``sources``), each section, each
real data set (``external_path``). The pipeline records that for each step, so
that editing one input file reruns only the steps that read it.
"""
from __future__ import annotations

import contextlib
import dataclasses
import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from frictionlib.book.paper import validate_paper
from frictionlib.book.plants import PlantKind, plant_kind
from frictionlib.book.results import ResultStore
from frictionlib.disturbances import NoiseParams
from frictionlib.friction.base import FrictionModel
from frictionlib.params import PACKAGE_DATA, ParameterSet, read_json
from frictionlib.plant import Plant
from frictionlib.references import FilteredRandomParams
from frictionlib.validation import positive, positive_int

__all__ = ["REQUIRED_INPUTS", "Setup", "BookConfig", "AccessLog", "access_log"]

#: input files every configuration needs (file -> what it is); the plant's own file is named by setup.json
REQUIRED_INPUTS = {
    "setup.json": "the shared loop: the plant's name, its mass, control period, plant sub-steps",
    "reference_random.json": "the paper's filtered random reference and its seeds",
    "noise.json": "sensor imperfections, disturbance level, Monte Carlo seeds",
    "paper_results.json": "the paper's published numbers",
}


@dataclass(frozen=True)
class Setup(ParameterSet):
    """The shared loop of the book.

    plant : the book's plant, a name of the plant table (:mod:`frictionlib.book.plants`)
    plant_mass : the sliding mass [kg]
    control_period : sampling period of the digital controller ``T`` [s]
    substeps : plant integration steps per control period (``h = T/substeps``)
    """

    plant: str
    plant_mass: float
    control_period: float
    substeps: int

    def __post_init__(self):
        plant_kind(self.plant)  # an error naming the known plants
        object.__setattr__(self, "plant_mass", positive("plant_mass", self.plant_mass))
        object.__setattr__(self, "control_period", positive("control_period", self.control_period))
        object.__setattr__(self, "substeps", positive_int("substeps", self.substeps))

    @property
    def plant_step(self) -> float:
        """``h = T / substeps`` [s]."""
        return self.control_period / self.substeps


#: the attributes whose taking an access log notes (the parsed inputs and the raw sections)
_LOGGED = frozenset({"setup", "plant", "reference", "noise", "paper", "sections"})


def _frozen(d: dict) -> Mapping:
    return types.MappingProxyType(dict(d))


class AccessLog:
    """What the configurations were asked for while the log was open: input file names, real data paths."""

    def __init__(self):
        self.inputs: set[str] = set()
        self.external: set[str] = set()


_OPEN_LOGS: list[AccessLog] = []


@contextlib.contextmanager
def access_log():
    """Log what every :class:`BookConfig` is asked for inside the ``with`` block (yields the :class:`AccessLog`)."""
    log = AccessLog()
    _OPEN_LOGS.append(log)
    try:
        yield log
    finally:
        _OPEN_LOGS.remove(log)


def _note(kind: str, names) -> None:
    for log in _OPEN_LOGS:
        getattr(log, kind).update(names)


@dataclass(frozen=True, eq=False)
class BookConfig:
    """The explicit configuration of the book (see the module docstring). Build it with :meth:`load`."""

    inputs: Path
    results: ResultStore
    external: Path
    study: Path
    setup: Setup
    plant: ParameterSet      # the book's plant's parameters (its class: the plant table's row)
    reference: FilteredRandomParams
    noise: NoiseParams
    paper: Mapping           # the paper's numbers (read-only)
    sections: Mapping = field(repr=False)  # file stem -> raw JSON of every other input file
    #: attribute -> the input files it was read from (what an access log notes when it is taken)
    sources: Mapping = field(repr=False, default_factory=lambda: _frozen({}))

    def __getattribute__(self, name):
        if _OPEN_LOGS and name in _LOGGED:
            sources = object.__getattribute__(self, "sources")
            if name == "sections":   # the raw sections taken whole: every section file counts as read
                _note("inputs", (f"{stem}.json" for stem in object.__getattribute__(self, "sections")))
            else:
                _note("inputs", sources.get(name, ()))
        return object.__getattribute__(self, name)

    @classmethod
    def load(cls, inputs: str | Path | None = None, results: str | Path | None = None,
             external: str | Path | None = None, study: str | Path | None = None) -> "BookConfig":
        """Read and validate every input file of ``inputs``.

        inputs : folder of the input parameter sets (default: the package data,
            i.e. the repository's ``data/``)
        results : folder of the derived results (default: ``<inputs>/results``)
        external : folder of the real measured data sets (default: ``<inputs>/external``)
        study : folder of the study's store (chapter 10; default: ``<inputs>/study``)
        """
        for name, folder in (("inputs", inputs), ("results", results), ("external", external), ("study", study)):
            if folder is not None and not isinstance(folder, (str, Path)):
                raise TypeError(f"{name} must be a folder (str or Path) or None, got {type(folder).__name__}")
        inputs = Path(PACKAGE_DATA if inputs is None else inputs).resolve()
        if not inputs.is_dir():
            raise FileNotFoundError(f"inputs folder {inputs} does not exist")
        missing = [name for name in REQUIRED_INPUTS if not (inputs / name).is_file()]
        if missing:
            raise FileNotFoundError(f"inputs folder {inputs} lacks " + ", ".join(
                f"{name} ({REQUIRED_INPUTS[name]})" for name in missing))
        results = Path(inputs / "results" if results is None else results)
        external = Path(inputs / "external" if external is None else external)
        study = Path(inputs / "study" if study is None else study)
        raw = {p.stem: read_json(p) for p in sorted(inputs.glob("*.json"))}
        setup = Setup.from_dict(raw["setup"], source="setup.json")
        kind = plant_kind(setup.plant)
        stem = kind.params_file[:-len(".json")]
        if stem not in raw:
            raise FileNotFoundError(f"inputs folder {inputs} lacks {kind.params_file} (the parameters of the "
                                    f"plant {setup.plant!r} that setup.json names)")
        own = set(REQUIRED_INPUTS) | {kind.params_file}
        sections = {name: d for name, d in raw.items() if name + ".json" not in own}
        return cls(
            inputs=inputs,
            results=ResultStore(results),
            external=external,
            study=study,
            setup=setup,
            plant=kind.params_type.from_dict(raw[stem], source=kind.params_file),
            reference=FilteredRandomParams.from_dict(raw["reference_random"], source="reference_random.json"),
            noise=NoiseParams.from_dict(raw["noise"], source="noise.json"),
            paper=validate_paper(raw["paper_results"]),
            sections=_frozen(sections),
            sources=_frozen({"setup": ("setup.json",), "plant": ("setup.json", kind.params_file),
                             "reference": ("reference_random.json",), "noise": ("noise.json",),
                             "paper": ("paper_results.json",)}),
        )

    def with_results(self, results: str | Path) -> "BookConfig":
        """The same configuration writing and reading derived results in another folder."""
        return self.variant(results=ResultStore(Path(results)))

    def variant(self, **changes) -> "BookConfig":
        """A copy with the fields ``changes`` replaced (``dataclasses.replace`` would take every field,
        so an access log would note every input file as read). Taking the copy reads nothing; what its
        user then takes from it is logged as usual. An unknown field is a TypeError naming it."""
        values = {f.name: object.__getattribute__(self, f.name) for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - set(values))
        if unknown:
            raise TypeError(f"BookConfig has no field(s) {unknown}")
        values.update(changes)
        return type(self)(**values)

    @property
    def plant_kind(self) -> PlantKind:
        """The plant table's row of the book's plant (``setup.json``'s ``plant``)."""
        return plant_kind(self.setup.plant)

    def friction_model(self, seeds=None) -> FrictionModel:
        """The book's friction model: one surface, or one independent surface per seed where the plant has
        populations (the asperity plant's junctions)."""
        return self.plant_kind.build(self.plant, seeds)

    def book_plant(self, seeds=None) -> Plant:
        """The book's plant: ``setup.json``'s mass on :meth:`friction_model`."""
        return Plant(self.setup.plant_mass, self.friction_model(seeds))

    def section(self, name: str, cls=None, key: str | None = None):
        """A chapter's settings: the input file ``<name>.json`` (optionally its entry ``key``).

        With ``cls`` (a :class:`~frictionlib.params.ParameterSet`) the entry is
        parsed and validated into it; without, the raw JSON is returned.
        """
        _note("inputs", (f"{name}.json",))
        sections = object.__getattribute__(self, "sections")   # this one section, not all of them
        if name not in sections:
            raise KeyError(f"the inputs folder {self.inputs} has no {name}.json")
        d = sections[name]
        source = f"{name}.json"
        if key is not None:
            if not isinstance(d, dict) or key not in d:
                raise KeyError(f"{self.inputs / source} has no entry {key!r}")
            d, source = d[key], f"{source}[{key!r}]"
        return d if cls is None else cls.from_dict(d, source=source)

    def external_path(self, *parts: str) -> Path:
        """A file or folder of the real data sets; an error naming it if it is missing."""
        path = self.external.joinpath(*parts)
        _note("external", (Path(*parts).as_posix(),))
        if not path.exists():
            raise FileNotFoundError(f"{path} does not exist (the real data sets live in {self.external})")
        return path

"""Readings: the named ways of filling a hole in a paper's text, and each paper's reproduction plan.

A *hole* is a point where a paper is ambiguous, garbled or truncated and the choice can change an outcome. Each of its
*readings* sets scenario fields (``--set`` paths) and carries the text it rests on and the argument for it. One
reading per hole is the default: the one the text supports best (where two are equally supported, the one under which
the paper's claims hold; ``Hole.decided_by`` says which argument decided). Vehicle modules register their paper's
holes and reproduction plan beside their scenarios (experiments.registry looks them up by paper); schemes and plants
only ever see the resulting options.

Readings are keyed by paper: a scheme declares the paper it implements (a class attribute ``paper``, the paper id the
holes and plans are registered under; baselines and plug-ins declare none), and only that paper's readings apply to a
scenario run with it (experiments.registry.scheme_paper).

A *reproduction plan* lists the rows `mjtestbed reproduce` runs: a paper setup (a registered scenario) under a
combination of readings (holes not named take their default), on each plant that serves it, plus extra ``--set``
overrides for runs that isolate a cause. ``Reproduction.compare`` turns a row's metrics into the paper's printed
figures and ours, keyed alike, from which the report computes ours/paper and a verdict.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from mjtestbed.errors import ConfigError


class LazyOptions(Mapping):
    """A reading's options computed on first use by make() -> {set-path: value}: options that take a computation
    (e.g. a model's trim) cost nothing when the vehicle's module is only imported (`mjtestbed describe`, `list`)."""

    def __init__(self, make: Callable[[], dict[str, Any]]):
        self._make, self._data = make, None

    def _get(self) -> dict[str, Any]:
        if self._data is None:
            self._data = dict(self._make())
        return self._data

    def __getitem__(self, key: str) -> Any:
        return self._get()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._get())

    def __len__(self) -> int:
        return len(self._get())


@dataclass(frozen=True)
class Reading:
    """One way of filling a hole. options: {set-path: value} (value as it would be parsed from ``--set``), or a
    zero-argument function giving them, called on first use (LazyOptions)."""

    name: str
    options: Mapping[str, Any]
    equation: str          # where in the paper, e.g. "eq. (6)"
    quote: str             # a short quote of the text it rests on
    argument: str          # why this reading

    def __post_init__(self):
        if callable(self.options):
            object.__setattr__(self, "options", LazyOptions(self.options))


@dataclass(frozen=True)
class Hole:
    """An ambiguity of one paper (its id, which the schemes implementing it declare as `paper`) with its readings;
    default names one of them."""

    paper: str
    name: str
    question: str
    readings: tuple[Reading, ...]
    default: str
    decided_by: str        # which argument decided the default

    def __post_init__(self):
        names = [r.name for r in self.readings]
        if len(set(names)) != len(names) or self.default not in names:
            raise ConfigError(f"readings: hole {self.paper}/{self.name}: default {self.default!r} must be one of "
                              f"distinct readings {names}")

    def reading(self, name: str) -> Reading:
        for r in self.readings:
            if r.name == name:
                return r
        raise ConfigError(f"reading: {self.paper}/{self.name} has no reading {name!r}; "
                          f"allowed: {', '.join(r.name for r in self.readings)}")


@dataclass(frozen=True)
class ReproRow:
    """One setup under one combination of readings, on the plants listed (every plant of the setup if empty).

    readings: {hole: reading name}; holes not named take their default. overrides: extra ``--set`` strings (runs
    that isolate a cause). label: how the row's reading column reads (default: the non-default readings, joined).
    """

    setup: str
    readings: dict[str, str] = field(default_factory=dict)
    plants: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()
    duration: float | None = None
    scheme: str | None = None
    label: str | None = None

    @property
    def reading_label(self) -> str:
        if self.label:
            return self.label
        parts = [f"{h}={r}" for h, r in self.readings.items()] + list(self.overrides)
        return ", ".join(parts) if parts else "default"


@dataclass(frozen=True)
class Finding:
    """A claim in words and the rows (indices into the plan's rows, any plant) that isolate its cause.

    claim: text, or a callable of the finished rows (the paper's list of row dicts as in reproduce.json, every row
    of the plan on every plant, in plan order) returning the text, so that figures quoted in a claim come from the
    runs. reproduce.json lists evidence as indices into that list (each plan row's rows on all its plants).
    """

    claim: str | Callable[[list[dict]], str]
    evidence: tuple[int, ...]


@dataclass(frozen=True)
class Reproduction:
    """A paper's reproduction plan.

    compare(metrics, scenario) -> (ours, paper): dicts with the same keys (e.g. "MSE x", "events X %"), the paper's
    printed figure beside ours; paper may lack keys it does not print. units: {key: unit} of compare's keys whose
    name does not end in its unit ("V RMSE (ft/s)", "events X %"; see figure_unit).
    """

    paper: str
    citation: str
    rows: tuple[ReproRow, ...]
    compare: Callable[[dict, Any], tuple[dict, dict]]
    findings: tuple[Finding, ...] = ()
    units: dict[str, str] = field(default_factory=dict)

    def figure_unit(self, key: str) -> str:
        """Unit of one of compare's figures: declared in units, else the name's trailing '(unit)' or '%', else
        '?'."""
        if key in self.units:
            return self.units[key]
        m = re.search(r"\(([^()]+)\)$", key)
        return m.group(1) if m else "%" if key.endswith("%") else "?"


# Filled by the vehicle modules; looked up by paper through experiments.registry, which imports them first.
HOLES: dict[str, dict[str, Hole]] = {}
PLANS: dict[str, Reproduction] = {}


def register_hole(hole: Hole) -> Hole:
    HOLES.setdefault(hole.paper, {})[hole.name] = hole
    return hole


def register_reproduction(plan: Reproduction) -> Reproduction:
    PLANS[plan.paper] = plan
    return plan


def hole_options(holes: dict[str, Hole], chosen: dict[str, str], paper: str) -> dict[str, Any]:
    """{set-path: value} of every hole of a paper's holes: the chosen reading where named, else the default."""
    unknown = set(chosen) - set(holes)
    if unknown:
        raise ConfigError(f"reading: {paper} has no hole {', '.join(sorted(unknown))}; "
                          f"allowed: {', '.join(holes) or 'none'}")
    out: dict[str, Any] = {}
    for name, hole in holes.items():
        out.update(hole.reading(chosen.get(name, hole.default)).options)
    return out


def as_overrides(options: dict[str, Any]) -> list[str]:
    """``--set`` strings for {path: value} (JSON values, which `apply_overrides` parses back exactly)."""
    return [f"{path}={json.dumps(value)}" for path, value in options.items()]


def _get(obj: Any, path: str) -> Any:
    for key in path.split("."):
        obj = getattr(obj, key)
    return obj


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def in_force(scenario: Any, holes: dict[str, Hole]) -> dict[str, str]:
    """{hole: reading name} for the given holes: the first reading (in the hole's order) whose options all match the
    scenario's fields, 'custom' where none does (so a reading with no options goes last). Recorded in config.json
    so a run states the interpretation it was made under."""
    out = {}
    for name, hole in holes.items():
        match = "custom"
        for r in hole.readings:
            try:
                if all(_same(_get(scenario, p), v) for p, v in r.options.items()):
                    match = r.name
                    break
            except AttributeError:
                continue
        out[name] = match
    return out

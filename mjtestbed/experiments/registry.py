"""Lookups by name: scenarios, vehicle records and papers, found by importing the vehicle modules.

Vehicle modules are the modules of mjtestbed.experiments.scenarios and the plug-ins of the `mjtestbed.plugins`
entry-point group; each registers its Vehicle record, scenarios, holes and reproduction plan (experiments.vehicle,
experiments.readings). Nothing here lists them: a lookup imports the package's modules lazily until the name is
known, those whose name begins the wanted one first (`uuv` for `uuv-s1`, so that a run imports its own vehicle's
modules only), then loads the entry points, then the rest. A name is unknown only once every module is imported.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import pkgutil
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import plugins, readings, scenarios
from mjtestbed.experiments import vehicle as records
from mjtestbed.experiments.scenario import Scenario, apply_overrides, set_field
from mjtestbed.experiments.vehicle import Case, Vehicle
from mjtestbed.models.actuators import actuated

__all__ = ["get_scenario", "scenario_from_options", "build_case", "check_choices", "prepare", "scenario_names",
           "vehicle", "vehicles", "load_all", "papers", "plan_papers", "has_holes", "holes", "reproduction",
           "reading_options", "scheme_paper", "readings_in_force", "scenario_dict", "vehicle_view",
           "standard_signals"]

_imported: set[str] = set()         # modules of the scenarios package imported so far


@functools.lru_cache(maxsize=None)
def _modules() -> tuple[str, ...]:
    """The modules of the scenarios package, by name (listed once: its files do not change in a process)."""
    return tuple(sorted(info.name for info in pkgutil.iter_modules(scenarios.__path__)))


def _import(module: str) -> None:
    if module not in _imported:
        importlib.import_module(f"{scenarios.__name__}.{module}")      # a module that fails fails every lookup
        _imported.add(module)


def _find(table: Callable[[], dict], name: str) -> None:
    """Import vehicle modules until table() (a registry of experiments.vehicle) knows name, or all of them."""
    if name not in table():
        key = name.replace("-", "_")
        for module in _modules():
            if key == module or key.startswith(module + "_"):
                _import(module)
    plugins.load_entry_points()     # once; after the built-in vehicle, which plug-ins may extend
    if name not in table():
        load_all()


def load_all() -> None:
    """Import every vehicle module and load the entry points (each once)."""
    for module in _modules():
        _import(module)
    plugins.load_entry_points()


def scenario_names() -> list[str]:
    load_all()
    return sorted(records.SCENARIOS)


def get_scenario(name: str) -> Scenario:
    """The registered scenario, or ConfigError listing the known names."""
    _find(lambda: records.SCENARIOS, name)
    if name not in records.SCENARIOS:
        raise ConfigError(f"scenario: unknown scenario {name!r}; known: {', '.join(sorted(records.SCENARIOS))}")
    return plugins.with_extras(records.SCENARIOS[name]())


def vehicle(name: str) -> Vehicle:
    """The registered vehicle record, or ConfigError listing the known vehicles."""
    _find(lambda: records.VEHICLES, name)
    if name not in records.VEHICLES:
        raise ConfigError(f"vehicle: unknown vehicle {name!r}; known: {', '.join(sorted(records.VEHICLES))}")
    return records.VEHICLES[name]


def standard_signals(name: str) -> tuple:
    """The vehicle's standard signals (Vehicle.signals: experiments.standard.StandardSignal records)."""
    return vehicle(name).signals


def vehicles() -> list[Vehicle]:
    """Every registered vehicle record, by name."""
    load_all()
    return [records.VEHICLES[n] for n in sorted(records.VEHICLES)]


def scenario_from_options(name: str, *, plant: str | None = None, scheme: str | None = None,
                          duration: float | None = None, seed: int | None = None, overrides: Sequence[str] = (),
                          values: Mapping[str, object] | None = None) -> Scenario:
    """The registered scenario `name` with, in this order: plant, scheme, duration (s) and seed where not None;
    `values` ({dotted field path: value}); `overrides` ('PATH=VALUE' text, as `--set` takes it). This is how
    `mjtestbed run`, mjtestbed.scenario() and every sweep sample build a scenario; ConfigError names a bad path or
    value."""
    scn = get_scenario(name)
    for path, value in (("plant", plant), ("scheme", scheme), ("duration", duration), ("seed", seed)):
        if value is not None:
            scn = set_field(scn, path, value)
    scn = _declared(scn)            # a user scheme's own parameters, before its fields are set
    for path, value in (values or {}).items():
        scn = set_field(scn, path, value)
    return _declared(apply_overrides(scn, list(overrides)))


def _declared(scn: Scenario) -> Scenario:
    """The scenario with scheme_params of the kind its plug-in scheme's factory declares (plugins.with_params)."""
    e = plugins.entry("scheme", scn.vehicle, scn.scheme)
    return plugins.with_params(scn, e.factory) if e is not None else scn


def vehicle_view(scn: Scenario) -> Scenario:
    """The scenario as its vehicle's own code reads it: where scheme_params holds a plug-in scheme's declared
    parameters, the registered scenario's own scheme_params in their place (the vehicle's own scheme, analysis,
    figures and requirements read those)."""
    if scn.name not in records.SCENARIOS:
        return scn
    own = get_scenario(scn.name).scheme_params
    if type(scn.scheme_params) is type(own):
        return scn
    return dataclasses.replace(scn, scheme_params=own)


def first_scenario(name: str) -> str | None:
    """The vehicle's first registered scenario that is not its actuated copy (None: it has none)."""
    rec = vehicle(name)
    skip = rec.actuators.scenario if rec.actuators is not None else None
    own = [n for n in records.SCENARIOS if n != skip and get_scenario(n).vehicle == name]
    return own[0] if own else None


def requirements(scenario: Scenario, extra: Sequence = ()) -> tuple:
    """The requirements a run of the scenario is judged by: its vehicle's (Vehicle.requirements(scenario)), then
    `extra` (Requirement objects, e.g. a user's). ConfigError for a vehicle's function returning anything but
    Requirements, or two requirements of one name."""
    from mjtestbed.experiments.requirements import Requirement

    make = vehicle(scenario.vehicle).requirements
    own = tuple(make(vehicle_view(scenario))) if make is not None else ()
    reqs = own + tuple(extra)
    bad = [type(r).__name__ for r in reqs if not isinstance(r, Requirement)]
    if bad:
        raise ConfigError(f"requirements of {scenario.name}: expected Requirement objects, got {', '.join(bad)}")
    names = [r.name for r in reqs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ConfigError(f"requirements of {scenario.name}: {', '.join(twice)} given twice (the vehicle's: "
                          f"{', '.join(r.name for r in own) or 'none'})")
    return reqs


def draws(scenario: Scenario) -> tuple[str, ...]:
    """What a run of the scenario draws from its seed (its vehicle's Vehicle.draws; () : nothing). ConfigError for a
    vehicle's function returning anything but strings."""
    make = vehicle(scenario.vehicle).draws
    out = tuple(make(scenario)) if make is not None else ()
    if not all(isinstance(d, str) and d for d in out):
        raise ConfigError(f"draws of {scenario.name}: expected non-empty strings, got {out!r}")
    return out


def build_case(scenario: Scenario) -> Case:
    """The case of a scenario: its vehicle's own, with registered or `module:Factory` schemes and plants swapped in
    where the scenario names one (experiments.plugins.build), and its actuators before the plant."""
    case = plugins.build(scenario, vehicle_build=vehicle(scenario.vehicle).build, own=vehicle_view(scenario))
    case.plant = actuated(case.plant, scenario.actuators)
    return case


def _is_object(x) -> bool:
    """A scheme/plant given as an instance or a factory (rather than a registered name or 'module:Factory')."""
    return x is not None and not isinstance(x, str)


def _instance(x, scn: Scenario, what: str):
    """An instance from an object (used as is) or a factory (class or function of the scenario; UserCodeError
    naming `what` when it raises)."""
    if isinstance(x, type) or (callable(x) and not hasattr(x, "step")):
        return plugins.call_factory(x, scn, what)
    return x


def check_choices(scn: Scenario) -> Scenario:
    """ConfigError now (not mid-run) if the scenario's scheme or plant names a plug-in that does not load."""
    for kind in ("scheme", "plant"):
        plugins.entry(kind, scn.vehicle, getattr(scn, kind))
    return scn


def prepare(scn: Scenario, *, scheme=None, plant=None) -> tuple[Scenario, Case]:
    """(scenario, case) for a scheme/plant given as a name, a 'module:Factory' string, an instance or a factory.

    Objects are recorded in the scenario (config.json, metrics.json) as 'module:QualName' of their class.
    """
    if not isinstance(scn, Scenario):
        raise ConfigError(f"scenario: expected a Scenario or a scenario name, got {type(scn).__name__}")
    named = {k: v for k, v in (("scheme", scheme), ("plant", plant)) if isinstance(v, str)}
    if named:
        scn = dataclasses.replace(scn, **named)
    check_choices(scn)
    objects = {k: v for k, v in (("scheme", scheme), ("plant", plant)) if _is_object(v)}
    provenance = {k: plugins.object_provenance(v) for k, v in objects.items()}
    if "scheme" in objects:
        scn = plugins.with_params(scn, objects["scheme"])
    case = build_case(scn)
    for kind in ("plant", "scheme"):      # the plant first: the scheme is checked against its input size
        if kind in objects:
            made = _instance(objects[kind], plugins.scheme_view(scn) if kind == "scheme" else scn,
                             f"{kind} {provenance[kind]['name']}")
            plugins.install(case, kind, made, provenance[kind])
    if provenance:
        scn = dataclasses.replace(scn, **{k: p["name"] for k, p in provenance.items()})
    return scn, case


# ------------------------------------------------------------------------------------------------ papers

def papers() -> list[str]:
    """Every paper with holes or a reproduction plan."""
    load_all()
    return sorted(set(readings.HOLES) | set(readings.PLANS))


def plan_papers() -> list[str]:
    """The papers that have a reproduction plan."""
    load_all()
    return sorted(readings.PLANS)


def has_holes(paper: str) -> bool:
    load_all()
    return paper in readings.HOLES


def holes(paper: str) -> dict[str, readings.Hole]:
    """{hole name: Hole} of one paper, or ConfigError naming the papers that have readings."""
    if not has_holes(paper):
        raise ConfigError(f"paper: no readings for {paper!r}; known: {', '.join(sorted(readings.HOLES))}")
    return readings.HOLES[paper]


def reproduction(paper: str) -> readings.Reproduction:
    load_all()
    if paper not in readings.PLANS:
        raise ConfigError(f"paper: no reproduction plan for {paper!r}; known: {', '.join(sorted(readings.PLANS))}")
    return readings.PLANS[paper]


def reading_options(paper: str, chosen: dict[str, str]) -> dict[str, Any]:
    """{set-path: value} of every hole of the paper (none if it has none): the chosen reading where named, else the
    default."""
    load_all()
    return readings.hole_options(readings.HOLES.get(paper, {}), chosen, paper)


def scheme_paper(vehicle_name: str, scheme: Any) -> str | None:
    """The paper a vehicle's scheme implements, None where it declares none (baselines, plug-ins). scheme: a
    scenario's scheme name (the `paper` of the vehicle's own scheme class, Vehicle.scheme, or of a plug-in's
    factory) or the scheme object itself (its `paper`)."""
    own = vehicle(vehicle_name).scheme          # loads the vehicle (its schemes, holes and plan) first
    if not isinstance(scheme, str):
        return getattr(scheme, "paper", None)
    e = plugins.entry("scheme", vehicle_name, scheme)
    return getattr(e.factory if e is not None else own, "paper", None)


def readings_in_force(scenario: Scenario, scheme: Any = None) -> dict[str, str]:
    """{hole: reading name} for the paper the scenario's scheme implements (none for a scheme that implements
    none; scheme: the scheme object run, default the one the scenario names), as readings.in_force matches them.
    Recorded in config.json so a run states the interpretation it was made under."""
    paper = scheme_paper(scenario.vehicle, scenario.scheme if scheme is None else scheme)
    if paper is not None and paper not in readings.HOLES:
        load_all()                          # a paper registered by another vehicle's module
    return readings.in_force(scenario, readings.HOLES.get(paper, {}))


def scenario_dict(scenario: Scenario, scheme: Any = None) -> dict:
    """scenario.to_dict() plus "readings": the readings in force (config.json; scheme: the scheme object run,
    default the one the scenario names)."""
    d = scenario.to_dict() if hasattr(scenario, "to_dict") else dataclasses.asdict(scenario)
    d["readings"] = readings_in_force(scenario, scheme)
    return d

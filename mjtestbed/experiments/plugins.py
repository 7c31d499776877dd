"""Schemes, plants and scenarios from outside the vehicle modules: registered extras (baselines), `module:Factory`
references, and third-party plug-ins from the `mjtestbed.plugins` entry-point group.

A scheme factory is called as ``factory(scenario) -> Scheme`` and a plant factory as ``factory(scenario) -> Plant``
(a class whose constructor takes the scenario qualifies). The scenario gives dt (s), the vehicle, its parameters and
its setup. A scheme factory is handed the scenario as a scheme sees it (`scheme_view`): its `nominal` model in place
of the true `plant_params`. A scheme factory may declare its parameters as a dataclass, its `params` attribute
(`declared_params`): the scenario's `scheme_params` is then an instance of it, which `--set scheme_params.*`, sweeps
and envelopes set and vary field by field, validated (`check_params`). A plug-in scheme or plant replaces the
vehicle's own in the case the vehicle builds; references, disturbances, initial state, noise and analysis stay the
scenario's, so results compare like with like.

Entry points: each object in the group ``mjtestbed.plugins`` is loaded once; a callable is called with no arguments.
Whatever it registers (``mjtestbed.register_scheme``/``register_plant``/``register_scenario``/``register_vehicle``)
is recorded with its distribution's name and version, which every run's manifest.json repeats.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import numpy as np

from mjtestbed.errors import ConfigError, UserCodeError, in_one_line
from mjtestbed.experiments import lean

GROUP = "mjtestbed.plugins"


@dataclass(frozen=True)
class Entry:
    """A registered scheme or plant: name, the vehicle it serves, its factory, a label and where it comes from."""

    kind: str                  # "scheme" or "plant"
    vehicle: str
    name: str
    factory: Callable
    label: str = ""
    source: str = ""
    module: str = ""
    distribution: str | None = None
    version: str | None = None

    def provenance(self) -> dict:
        """Name, label, source, module and the distribution (name, version) providing it; for an extra registered
        outside an entry point the distribution is looked up now, when a run uses it, not at registration."""
        dist, version = (self.distribution, self.version) if self.distribution else _module_version(self.module)
        return {"name": self.name, "label": self.label, "source": self.source, "module": self.module,
                "distribution": dist, "version": version}


_ENTRIES: dict[tuple[str, str, str], Entry] = {}    # (kind, vehicle, name) -> Entry
_current_dist: list[tuple[str | None, str | None]] = [(None, None)]
_SCENARIO_DISTS: dict[str, tuple[str | None, str | None]] = {}


def is_reference(name: str) -> bool:
    """True for a `package.module:Factory` reference (as opposed to a registered name)."""
    return isinstance(name, str) and ":" in name


@functools.lru_cache(maxsize=None)
def _packages_distributions() -> dict:
    """importlib.metadata.packages_distributions(), read once: it scans every installed distribution (~0.5 s)."""
    return metadata.packages_distributions()


def _module_version(module: str) -> tuple[str | None, str | None]:
    """(distribution, version) that provides the top-level package of `module`, or (None, None)."""
    top = module.split(".")[0]
    try:
        dists = _packages_distributions().get(top) or []
    except Exception:  # noqa: BLE001 - a broken environment must not stop a run
        dists = []
    for d in dists:
        try:
            return d, metadata.version(d)
        except metadata.PackageNotFoundError:
            continue
    return None, None


def _register(kind: str, vehicle: str, name: str, factory: Callable, label: str, source: str) -> Entry:
    if not isinstance(name, str) or not name or is_reference(name) or name != name.strip():
        raise ConfigError(f"{kind} name: {name!r} must be a non-empty name without ':' or surrounding spaces")
    if not callable(factory):
        raise ConfigError(f"{kind} {name!r}: the factory must be callable (factory(scenario) -> {kind}), "
                          f"got {type(factory).__name__}")
    dist, version = _current_dist[-1]
    module = getattr(factory, "__module__", "") or ""
    old = _ENTRIES.get((kind, vehicle, name))
    if old is not None and old.factory is not factory:
        raise ConfigError(f"{kind} {name!r} for vehicle {vehicle!r} is registered twice "
                          f"({old.module} and {module}); choose another name")
    entry = Entry(kind, vehicle, name, factory, label, source, module, dist, version)
    _ENTRIES[(kind, vehicle, name)] = entry
    return entry


def register_scheme(vehicle: str, name: str, factory: Callable, *, label: str = "", source: str = "") -> Entry:
    """Make `name` a scheme of every scenario of `vehicle`: factory(scenario) -> Scheme."""
    return _register("scheme", vehicle, name, factory, label, source)


def register_plant(vehicle: str, name: str, factory: Callable, *, label: str = "", source: str = "") -> Entry:
    """Make `name` a plant of every scenario of `vehicle`: factory(scenario) -> Plant."""
    return _register("plant", vehicle, name, factory, label, source)


def scheme_view(scenario):
    """The scenario as a scheme (and its factory) sees it: `plant_params` is the nominal model (scenario.nominal,
    None for a vehicle that declares none), so that no scheme is handed the true plant."""
    if scenario.plant_params is scenario.nominal:
        return scenario
    return dataclasses.replace(scenario, plant_params=scenario.nominal)


def declared_params(factory) -> type | None:
    """The dataclass a scheme factory (a function, a class or a Scheme object) declares its parameters with, its
    `params` attribute; None when it declares none. ConfigError when `params` is not a dataclass class whose fields
    all have defaults."""
    params = getattr(factory, "params", None)
    if params is None:
        return None
    name = getattr(factory, "__qualname__", type(factory).__name__)
    if not (isinstance(params, type) and dataclasses.is_dataclass(params)):
        raise ConfigError(f"scheme {name}: params must be a dataclass class (its parameters with their defaults), "
                          f"got {params!r}")
    try:
        params()
    except TypeError as e:
        raise ConfigError(f"scheme {name}: params {params.__qualname__} needs a default for every field ({e})") \
            from None
    return params


def with_params(scenario, factory):
    """The scenario with scheme_params an instance of the factory's declared parameters (their defaults where it
    holds another kind), checked by check_params; unchanged when the factory declares none."""
    params = declared_params(factory)
    if params is None:
        return scenario
    if not isinstance(scenario.scheme_params, params):
        scenario = dataclasses.replace(scenario, scheme_params=params())
    check_params(scenario.scheme_params)
    return scenario


def check_params(obj, path: str = "scheme_params") -> None:
    """ConfigError naming the field for a value of a user's parameter dataclass (nested dataclasses, tuples and
    lists walked) that is a non-finite number or not of its annotated type (float, int, bool, str)."""
    import math
    import typing

    try:
        hints = typing.get_type_hints(type(obj))
    except (NameError, TypeError):          # annotations naming what its module does not hold: types unchecked
        hints = {}
    for f in dataclasses.fields(obj):
        v, where = getattr(obj, f.name), f"{path}.{f.name}"
        if dataclasses.is_dataclass(v):
            check_params(v, where)
            continue
        hint = hints.get(f.name)
        kinds = {float: (int, float), int: (int,), bool: (bool,), str: (str,)}
        if hint in kinds and (not isinstance(v, kinds[hint]) or (hint is not bool and isinstance(v, bool))):
            raise ConfigError(f"{where}: expected {hint.__name__}, got {v!r}")
        for i, x in enumerate(v if isinstance(v, (tuple, list)) else (v,)):
            if isinstance(x, float) and not math.isfinite(x):
                at = f"{where}[{i}]" if isinstance(v, (tuple, list)) else where
                raise ConfigError(f"{at}: must be a finite number, got {x!r}")


def extra_names(kind: str, vehicle: str) -> tuple[str, ...]:
    return tuple(name for (k, v, name) in _ENTRIES if k == kind and v == vehicle)


def load_object(ref: str, what: str):
    """The object named by `package.module:Attr` (dots after ':' walk attributes); ConfigError naming `what`."""
    module_name, _, attr = ref.partition(":")
    if not module_name or not attr:
        raise ConfigError(f"{what} {ref!r}: expected package.module:Factory")
    if os.getcwd() not in sys.path:     # like `python -m`: modules beside the working directory resolve
        sys.path.append(os.getcwd())
    try:
        obj = importlib.import_module(module_name)
    except ImportError as e:
        raise ConfigError(f"{what} {ref!r}: cannot import module {module_name!r} ({e})") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ConfigError(f"{what} {ref!r}: module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise ConfigError(f"{what} {ref!r}: {attr} is not callable (need factory(scenario))")
    return obj


def entry(kind: str, vehicle: str, name: str) -> Entry | None:
    """The registered entry, or an entry made from a `module:Factory` reference; None for the vehicle's own."""
    if (kind, vehicle, name) in _ENTRIES:
        return _ENTRIES[(kind, vehicle, name)]
    if is_reference(name):
        factory = load_object(name, f"--{kind}")
        dist, version = _module_version(name.partition(":")[0])
        return Entry(kind, vehicle, name, factory, _label(factory), "", name.partition(":")[0], dist, version)
    return None


# ------------------------------------------------------------------------------------------------ entry points

_loaded_entry_points = False


def load_entry_points() -> None:
    """Load every `mjtestbed.plugins` entry point once (ConfigError naming the one that fails)."""
    global _loaded_entry_points
    if _loaded_entry_points:
        return
    _loaded_entry_points = True
    for ep in metadata.entry_points(group=GROUP):
        dist = getattr(ep, "dist", None)
        key = (dist.name if dist else None, dist.version if dist else None)
        _current_dist.append(key)
        try:
            try:
                obj = ep.load()
            except Exception as e:  # noqa: BLE001 - a broken plug-in is reported by name
                raise ConfigError(f"plug-in {ep.name!r} ({ep.value}, group {GROUP}): cannot load: "
                                  f"{type(e).__name__}: {e}") from None
            if callable(obj) and not inspect.ismodule(obj):
                obj()
        finally:
            _current_dist.pop()


def scenario_registered(name: str) -> None:
    """Remember which plug-in distribution (if any) registered scenario `name`."""
    if _current_dist[-1] != (None, None):
        _SCENARIO_DISTS[name] = _current_dist[-1]


def scenario_provenance(name: str) -> dict | None:
    if name not in _SCENARIO_DISTS:
        return None
    dist, version = _SCENARIO_DISTS[name]
    return {"name": name, "distribution": dist, "version": version}


# ------------------------------------------------------------------------------------------------ building

def with_extras(scenario):
    """The scenario with the registered extra schemes and plants of its vehicle among its choices."""
    schemes = scenario.schemes + tuple(n for n in extra_names("scheme", scenario.vehicle) if n not in scenario.schemes)
    plants = scenario.plants + tuple(n for n in extra_names("plant", scenario.vehicle) if n not in scenario.plants)
    if schemes == scenario.schemes and plants == scenario.plants:
        return scenario
    return dataclasses.replace(scenario, schemes=schemes, plants=plants)


def _own(scenario, kind: str) -> str:
    """The vehicle's own default for a scheme/plant slot that a plug-in fills."""
    chosen, choices = getattr(scenario, kind), getattr(scenario, kind + "s")
    if chosen in choices and not _ENTRIES.get((kind, scenario.vehicle, chosen)):
        return chosen
    own = [c for c in choices if (kind, scenario.vehicle, c) not in _ENTRIES]
    return own[0]


def build(scenario, vehicle_build: Callable, own=None):
    """The case of `scenario`: the vehicle's own, with a plug-in scheme or plant swapped in where chosen. own: the
    scenario as the vehicle's own code reads it (registry.vehicle_view; default the scenario)."""
    scheme_entry = entry("scheme", scenario.vehicle, scenario.scheme)
    plant_entry = entry("plant", scenario.vehicle, scenario.plant)
    base = scenario if own is None else own
    if scheme_entry or plant_entry:     # the vehicle builds its own case; the plug-ins then take their slots
        base = dataclasses.replace(base, scheme=_own(scenario, "scheme"), plant=_own(scenario, "plant"))
    case = vehicle_build(base)
    if plant_entry:
        install(case, "plant", _call(plant_entry, scenario), plant_entry.provenance())
    if scheme_entry:
        install(case, "scheme", _call(scheme_entry, scheme_view(with_params(scenario, scheme_entry.factory))),
                scheme_entry.provenance())
    if scenario_provenance(scenario.name):
        case.plugins["scenario"] = scenario_provenance(scenario.name)
    case.analysis = tolerant(case.analysis)
    return case


def install(case, kind: str, obj, provenance: dict) -> None:
    """Put a plug-in plant or scheme object into a built case (checked against the contract), with its provenance."""
    if kind == "plant":
        check_plant(obj, case.plant.spec, provenance["name"])
        case.plant = obj
    else:
        case.scheme = adapt_scheme(obj, case.plant.spec.nu, provenance["name"])
    case.plugins[kind] = provenance


def object_provenance(obj) -> dict:
    """Provenance of a scheme/plant object or factory handed over in Python: 'module:QualName' and its package."""
    target = obj if callable(obj) and not hasattr(obj, "step") or isinstance(obj, type) else type(obj)
    module = getattr(target, "__module__", "") or ""
    name = f"{module}:{getattr(target, '__qualname__', type(target).__name__)}"
    dist, version = _module_version(module)
    return {"name": name, "label": _label(obj), "source": "", "module": module, "distribution": dist,
            "version": version}


def _label(obj) -> str:
    """An object's `label` attribute, else the first line of its docstring, else ''."""
    doc = (getattr(obj, "__doc__", None) or "").strip()
    return getattr(obj, "label", "") or (doc.splitlines()[0] if doc else "")


def call_factory(factory, scenario, what: str):
    """factory(scenario); an exception it raises, ConfigError (bad input) aside, becomes UserCodeError naming `what`
    ('--scheme NAME'), the exception and where it was raised."""
    try:
        return factory(scenario)
    except ConfigError:
        raise
    except Exception as err:  # noqa: BLE001 - the user's code raised: said in one line, the exception kept as cause
        raise UserCodeError(f"{what}: the factory raised {in_one_line(err)}") from err


def _call(e: Entry, scenario):
    try:
        return call_factory(e.factory, scenario, f"--{e.kind} {e.name}")
    except UserCodeError as err:
        if not isinstance(err.__cause__, TypeError):
            raise
        raise ConfigError(f"--{e.kind} {e.name}: the factory must take the scenario, factory(scenario) -> "
                          f"{e.kind} ({err.__cause__})") from None


def check_plant(plant, spec, name: str) -> None:
    """ConfigError unless `plant` has the Plant methods and the vehicle's state/input/output sizes."""
    missing = [m for m in ("reset", "step", "state", "output", "pose") if not callable(getattr(plant, m, None))]
    if missing or not hasattr(plant, "spec"):
        raise ConfigError(f"--plant {name}: not a Plant; missing {', '.join(missing or ['spec'])} "
                          "(see mjtestbed.Plant)")
    for attr in ("nx", "nu", "ny"):
        if getattr(plant.spec, attr) != getattr(spec, attr):
            raise ConfigError(f"--plant {name}: spec.{attr} = {getattr(plant.spec, attr)}, but this vehicle's "
                              f"references and schemes need {getattr(spec, attr)} "
                              f"(state {spec.state_names}, input {spec.input_names}, output {spec.output_names})")


class _Adapted:
    """A user scheme made whole: signals() defaults to none, and the first input is checked for shape (nu,)."""

    def __init__(self, scheme, nu: int, name: str):
        self.inner, self.nu, self.name = scheme, nu, name
        self._signals = getattr(scheme, "signals", None)
        self._checked = False

    def reset(self, t0, y0):
        self._checked = False
        self.inner.reset(t0, y0)

    def step(self, t, y, ref):
        u = self.inner.step(t, y, ref)
        if not self._checked:
            u = np.asarray(u, dtype=float)
            if u.shape != (self.nu,):
                raise ConfigError(f"scheme {self.name}: step() returned shape {u.shape}; the plant input needs "
                                  f"({self.nu},)")
            self._checked = True
        return u

    def signals(self):
        return self._signals() if self._signals is not None else {}

    def __getattr__(self, item):
        return getattr(self.inner, item)


def adapt_scheme(scheme, nu: int, name: str):
    """`scheme` checked against the Scheme contract (reset and step required, signals optional). One that offers
    the kernel interface (experiments/lean.py) and its signals is taken as it is, so that a compiled loop can run
    it."""
    missing = [m for m in ("reset", "step") if not callable(getattr(scheme, m, None))]
    if missing:
        raise ConfigError(f"scheme {name}: not a Scheme; missing {', '.join(missing)} (see mjtestbed.Scheme)")
    if lean.kernel_of(scheme) is not None and callable(getattr(scheme, "signals", None)):
        return scheme
    return _Adapted(scheme, nu, name)


# ------------------------------------------------------------------------------------------------ tolerant analysis

class _Provided(dict):
    """The timeseries as an analysis sees it: a missing scheme signal ('sig/...') reads as NaN and is remembered."""

    def __init__(self, ts: dict):
        super().__init__(ts)
        self.missing: list[str] = []
        self._n = len(ts["t"]) if "t" in ts else 0

    def __missing__(self, key):
        if not key.startswith("sig/"):
            raise KeyError(key)
        if key not in self.missing:
            self.missing.append(key)
        return np.full((self._n, 64), np.nan)


def _finite_entry(v) -> bool:
    arrays = v if isinstance(v, tuple) else (v,)
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


def tolerant(analysis):
    """The Analysis with every function reading only the signals the run provides: an entry that needs a missing
    scheme signal is dropped, and `analysis.skipped` names {part: [missing signals]} (written to metrics.json)."""
    if analysis.skipped is not None:
        return analysis
    skipped: dict[str, list[str]] = {}

    def wrap(part: str, fn: Callable, empty: Callable, filter_entries: bool,
             discard: Callable = lambda out, args: None):
        def call(ts, *args):
            view = _Provided(ts)
            try:
                out = fn(view, *args)
            except Exception:
                if not view.missing:
                    raise
                out = empty()
            else:
                if view.missing:
                    discard(out, args)
                    out = ({k: v for k, v in out.items() if _finite_entry(v)} if filter_entries and out
                           else empty())
            if view.missing:
                skipped[part] = sorted(set(skipped.get(part, [])) | set(view.missing))
            return out
        return call

    def figure(fn):
        """A figure entry that keeps nothing drawn from NaN stand-ins: a VehicleFigure's draw(ts, scenario, plt)
        gives None (its figure closed), a function's files (ts, scenario, out_dir) are removed."""
        if dataclasses.is_dataclass(fn) and callable(getattr(fn, "draw", None)):      # a VehicleFigure record
            return dataclasses.replace(fn, draw=wrap("plots", fn.draw, lambda: None, False,
                                                     lambda fig, args: fig is not None and args[-1].close(fig)))
        return wrap("plots", fn, list, False,
                    lambda paths, args: [Path(p).unlink(missing_ok=True) for p in paths or []])

    new = dataclasses.replace(
        analysis,
        tracking=wrap("tracking", analysis.tracking, dict, True),
        estimation=wrap("estimation", analysis.estimation, dict, True),
        events=wrap("events", analysis.events, dict, False),
        path3d=wrap("path3d", analysis.path3d, lambda: None, False),
        extra=wrap("extra", analysis.extra, dict, False),
        plots=None if analysis.plots is None else tuple(figure(fn) for fn in analysis.figures()),
        skipped=skipped)
    return new

"""The Vehicle record, the case a vehicle builds for a scenario, and their registration.

A vehicle module (mjtestbed/experiments/scenarios/, or a plug-in from the `mjtestbed.plugins` entry-point group)
declares one `Vehicle` record and its scenarios, and registers them here with `register_vehicle` and
`register_scenario`. Shared code (limits, render, envelope, sweep, environments, the command line) reads the
record; none of it knows a vehicle by name. Lookups by name (which import the vehicle modules first) are in
experiments.registry. See docs/architecture.md.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from mjtestbed.controllers.base import Scheme
from mjtestbed.errors import ConfigError
from mjtestbed.experiments import plugins
from mjtestbed.experiments.requirements import Requirement
from mjtestbed.experiments.scenario import Scenario, rng
from mjtestbed.experiments.standard import StandardSignal
from mjtestbed.experiments.view import VehicleView
from mjtestbed.models.actuators import ActuatorParams
from mjtestbed.models.base import Plant


@dataclass
class Analysis:
    """How to read a finished run: functions of the timeseries dict (see runner.Recorder.arrays()).

    tracking(ts) -> {signal: (actual (n,), reference (n,))}
    estimation(ts) -> {signal: (estimate (n,), truth (n,))}
    events(ts) -> {channel: bool (n,)}   (True at the ticks where the channel's input was transmitted)
    path3d(ts) -> (actual (n, 3), reference (n, 3)) or None
    extra(ts, scenario) -> dict of vehicle-specific metrics (JSON-ready)
    plots: the vehicle-specific figures beyond the generic ones: a tuple of VehicleFigure records or of functions
        (ts, scenario, out_dir) -> list of PNG paths written, or one such entry, or None. render.plots draws them;
        separate entries are drawn side by side (render.painters).
    units: {signal: unit} for tracked or estimated signals that are not plant states, outputs or inputs ("-" for
        dimensionless), used by the generic figures
    skipped: {part: [scheme signals it needed that the run lacks]}, filled as the parts are read once the case is
        built (plugins.tolerant; written to metrics.json); None before that.
    """

    tracking: Callable[[dict], dict]
    estimation: Callable[[dict], dict]
    events: Callable[[dict], dict]
    path3d: Callable[[dict], tuple | None] = lambda ts: None
    extra: Callable[[dict, Scenario], dict] = lambda ts, scn: {}
    plots: tuple | Callable | VehicleFigure | None = None
    units: dict = field(default_factory=dict)
    skipped: dict[str, list[str]] | None = None

    def figures(self) -> tuple:
        """The vehicle's figure entries (plots as a tuple)."""
        return () if self.plots is None else tuple(self.plots) if isinstance(self.plots, (tuple, list)) \
            else (self.plots,)


@dataclass(frozen=True)
class VehicleFigure:
    """One vehicle figure of Analysis.plots: draw(ts, scenario, plt) -> matplotlib Figure (or None: nothing to
    draw), saved as out_dir/name by render.plots.draw_vehicle_figure. panels: its axes, for sharing figures between
    processes (render.plots.plot_jobs). layout: render.plots.fixed_layout's margins and gaps (inches) for a figure of
    one subplot grid, or None for save_figure's tight layout (which draws the figure twice: about twice the cost).
    Nothing is drawn for a run of fewer than two samples."""

    name: str
    draw: Callable
    panels: int = 4
    layout: dict | None = None


@dataclass
class Case:
    """Everything the runner needs for one scenario.

    reference(t) -> flat array (scenario layout; names in reference_names, units in reference_units), recorded as
    "r".
    disturbance(t) -> array applied by the plant over the tick (names in disturbance_names, units in
    disturbance_units), or None.
    reference_units, disturbance_units: one unit per name ("-" for dimensionless), written with the names into
    timeseries.npz (results.signal_meta) for exports and metrics; () leaves them undeclared (exported as "[?]").
    noise_std: (ny,) standard deviation of additive Gaussian output noise, or None.
    reference_position(r) -> (3,) world position (z-up, render frame) of a reference sample, for drawing the
    reference path in videos; None when the reference is not a path.
    compiled(scenario, case, recorder, y0, noise) -> a compiled loop or None: the vehicle's lean path for a scheme
    and plant that offer its kernels (experiments/lean.py; runner.simulate; noise: the sensor's standard normals,
    (n_ticks + 1, ny), or None). The loop offers run(k0, k1) -> (ticks recorded, '' or the divergence kind) and
    progress() -> (tick in progress, ticks recorded).
    world: {name: (array (n_ticks, ...), unit)}: signals of the world the plant is in, one row per tick (the wind
    at the tick's start), recorded as sig/<name> beside the scheme's signals; empty when the world is still.
    """

    plant: Plant
    scheme: Scheme
    x0: np.ndarray
    reference: Callable[[float], np.ndarray]
    reference_names: tuple[str, ...]
    disturbance: Callable[[float], np.ndarray] | None
    disturbance_names: tuple[str, ...]
    noise_std: np.ndarray | None
    analysis: Analysis
    reference_position: Callable[[np.ndarray], np.ndarray] | None = None
    plugins: dict = field(default_factory=dict)     # provenance of plug-in scheme/plant/scenario (manifest.json)
    compiled: Callable | None = None
    reference_units: tuple[str, ...] = ()
    disturbance_units: tuple[str, ...] = ()
    world: dict = field(default_factory=dict)

    def __post_init__(self):
        for group in ("reference", "disturbance"):
            names, units = getattr(self, f"{group}_names"), getattr(self, f"{group}_units")
            if units and len(units) != len(names):
                raise ConfigError(f"case: {len(units)} {group}_units for {len(names)} {group}_names {tuple(names)}")


@dataclass(frozen=True)
class Bound:
    """What an envelope cell must meet: max over channels of metrics[metric][channel] <= limit for every seed."""

    metric: str                    # dotted path into metrics.json, e.g. tracking.rmse_after_transient
    channels: tuple[str, ...]      # () = every channel under that path
    limit: float
    units: str
    source: str

    def value(self, metrics: dict) -> float | None:
        """The worst channel's value in one run's metrics, or None when the metric or a channel is missing."""
        node = metrics
        for key in self.metric.split("."):
            if not isinstance(node, dict) or key not in node:
                return None
            node = node[key]
        if not isinstance(node, dict):
            return float(node) if isinstance(node, (int, float)) else None
        vals = [node.get(c) for c in (self.channels or tuple(node))]
        if any(v is None for v in vals) or not vals:
            return None
        return float(max(vals))

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class TellingAxis:
    """The envelope axis that tells most about a vehicle's paper: scenario, axis 'PATH=LO:HI:N' or 'PATH=a,b,...'
    (studies.envelope.parse_axis), what it shows (one line for the report)."""

    scenario: str
    axis: str
    what: str


@dataclass(frozen=True)
class Actuated:
    """A vehicle's scenario with actuators between scheme and plant (models.actuators): its name, the registered
    scenario it copies, the actuator model (every number with its source in params.source), and the base's plants
    the actuators fit (their inputs are the actuator model's channels); () : all of the base's plants."""

    scenario: str
    base: str
    params: ActuatorParams
    plants: tuple[str, ...] = ()

    def __post_init__(self):
        if isinstance(self.plants, str):
            raise ConfigError(f"actuated scenario {self.scenario}: plants must be a tuple of plant names, "
                              f"got {self.plants!r}")


@dataclass(frozen=True)
class EnvSpec:
    """A vehicle's Gymnasium environment (envs.tracking): env id, scenario, tracked (state index, reference index,
    scale), bounds(scenario) -> (lo (nu,), hi (nu,)) for the action space where the plant has no actuator limits
    (None: the plant must have them), and a note on what is tracked."""

    id: str
    scenario: str
    tracked: tuple[tuple[int, int, float], ...]
    bounds: Callable[[Scenario], tuple[np.ndarray, np.ndarray]] | None = None
    note: str = ""


@dataclass(frozen=True)
class InputCase:
    """One open-loop experiment of a vehicle's twins. u(t) -> (nu,) input held over [t, t + dt); x0 (nx,) initial
    state; duration (s)."""

    name: str
    description: str
    x0: np.ndarray
    u: Callable[[float], np.ndarray]
    duration: float
    amplitude: float | None = None        # attitude-amplitude study: the commanded amplitude (rad)
    accept: bool = True                   # counted in the acceptance (False: reported against it only)


@dataclass(frozen=True)
class Acceptance:
    """Pass when |position error| (first three states, m) at the end of every counted case (or at its last tick
    inside the plant's envelope, if a plant leaves it) is below limit_m."""

    limit_m: float
    source: str


@dataclass(frozen=True)
class PlantConfig:
    """One open-loop configuration: label (report key), physics step (s), further plant_params fields, acceptance."""

    label: str
    timestep: float
    options: dict = field(default_factory=dict)
    acceptance: Acceptance | None = None


@dataclass(frozen=True)
class AttitudeStudy:
    """Open-loop cases of growing attitude amplitude: cases(seed) -> InputCases, each with its amplitude (rad), run
    with the first plant configuration. heading and what: the report's section title and paragraph; figure_title:
    the amplitude figure's title."""

    cases: Callable[[int], list[InputCase]]
    heading: str
    what: str
    figure_title: str


@dataclass(frozen=True)
class Twins:
    """A vehicle's MuJoCo plant and its analytic twin, as `mjtestbed crosscheck` holds them against each other
    (studies.crosscheck).

    description: the two plants, in words. plants(timestep, options) -> (mujoco plant, analytic plant) built with
    that physics step (s) and further plant_params fields. dt: the control tick (input hold, s).
    cases(seed) -> the standard open-loop InputCases. floors: (nx,) normalisation floors in state units;
    tolerance: the normalised-error threshold of the divergence horizon. configs: the plant configurations the open
    loop runs with (PlantConfig). closed_loop: scenario names (those registered are run on mujoco and the
    scenario's other plant). study: an attitude-amplitude study (AttitudeStudy) or None. notes: paragraphs for the
    report. counted, envelope: the cases counted in the acceptance and the plant's envelope, in words (the report).
    """

    description: str
    plants: Callable[[float, dict], tuple]
    dt: float
    cases: Callable[[int], list[InputCase]]
    floors: tuple[float, ...]
    tolerance: float
    configs: tuple[PlantConfig, ...]
    closed_loop: tuple[str, ...]
    study: AttitudeStudy | None = None
    notes: tuple[str, ...] = ()
    counted: str = ""
    envelope: str = ""


@dataclass(frozen=True)
class Assumed:
    """One bound of the space a paper's proof assumes: lo <= the value at the `--set` path `path` <= hi (the
    path's units), and the equation or statement of the paper that assumes it."""

    path: str
    lo: float
    hi: float
    equation: str

    def __post_init__(self):
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo < self.hi):
            raise ConfigError(f"assumed bound {self.path}: needs finite lo < hi, got {self.lo!r}, {self.hi!r}")


@dataclass(frozen=True)
class Claim:
    """A paper's main claim for `falsify` and `reproduce --falsify`: the requirement (a name of the vehicle's
    requirements) on a scenario, and the space the proof assumes (Assumed bounds; `falsify --within-assumptions`
    searches it; a search without --space searches it too). budget: the simulations `reproduce --falsify` gives
    it."""

    scenario: str
    requirement: str
    assumptions: tuple[Assumed, ...]
    budget: int = 48
    source: str = ""

    def space(self) -> list[str]:
        """The assumed space as `falsify --space` specs, PATH=LO:HI."""
        return [f"{a.path}={a.lo!r}:{a.hi!r}" for a in self.assumptions]


def piecewise_random(seed: int, purpose: str, hold: float, duration: float, lo, hi) -> Callable[[float], np.ndarray]:
    """Seeded piecewise-constant input u(t): a new uniform draw in [lo, hi] (arrays) every `hold` seconds."""
    g = rng(seed, purpose)
    n = int(math.ceil(duration / hold)) + 1
    table = g.uniform(np.asarray(lo, float), np.asarray(hi, float), size=(n, len(lo)))
    return lambda t: table[min(int(t / hold), n - 1)]


def chirp(t: float, f0: float, f1: float, duration: float, phase: float = 0.0) -> float:
    """Linear chirp sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T)) + phase), f0 to f1 Hz over T = duration s."""
    return math.sin(2.0 * math.pi * (f0 * t + 0.5 * (f1 - f0) * t * t / duration) + phase)


@dataclass(frozen=True)
class Channels:
    """One group of a vehicle's signals as `mjtestbed describe` shows them: names, one unit per name ("-" for
    dimensionless), the frame or coordinates they are given in, and a note (e.g. what changes the group)."""

    names: tuple[str, ...]
    units: tuple[str, ...]
    frame: str
    note: str = ""

    def __post_init__(self):
        if len(self.names) != len(self.units):
            raise ConfigError(f"channels {self.names}: {len(self.units)} units for {len(self.names)} names")


@dataclass(frozen=True)
class Interface:
    """What a vehicle's schemes and plants exchange (the layouts of the Plant and Scheme contracts, docs/api.md):
    the true state x, the output y a scheme measures, the input u it returns, the reference r(t) it is handed and
    the disturbance d(t) the plant applies (None: none)."""

    states: Channels
    outputs: Channels
    inputs: Channels
    references: Channels
    disturbances: Channels | None = None


@dataclass(frozen=True)
class Vehicle:
    """Everything shared code knows about one vehicle, declared once beside its scenarios.

    name: what its scenarios give as Scenario.vehicle.
    build(scenario) -> Case: the plant, scheme, reference, disturbance and analysis of one of its scenarios (the
        registry swaps registered or `module:Factory` schemes and plants in and puts the scenario's actuators
        before the plant).
    scheme: the class of its own schemes (the scenario scheme names that are not plug-ins), whose `paper` says
        whose readings apply to them (registry.scheme_paper); None: its own schemes implement no paper.
    view: how render draws it (experiments.view.VehicleView); None: `--video` and `render` refuse its runs
        (ConfigError).
    papers: ids of the papers its scenarios reproduce, as readings keys them (Hole.paper, Reproduction.paper;
        `reproduce --envelope` maps them along the telling_axis).
    abbreviations: {abbreviation: meaning} of those its scenarios' descriptions, sources and schemes use
        (`mjtestbed list` explains the ones it prints).
    input_limits(scenario) -> [(lo, hi)] per plant input (input units) or None: the limits of its own plants
        where neither the plant object nor the scenario's actuators give any (experiments.limits). None (the
        field): its plants have no actuator limits.
    bound: what an envelope cell meets by default (`envelope --bound`); None: `envelope` needs --bound.
    telling_axis: what `reproduce --envelope` maps for its papers (TellingAxis); None: nothing (said in the log).
    variations: {scenario name: `--vary` specs} a sweep draws by default; a scenario BASE-X without an entry takes
        BASE's, one with neither gets the fallback (studies.sweep_spec.fallback_variations).
    actuators: its `*-actuated` scenario (Actuated), registered with the record; None: none.
    env: its Gymnasium environment (EnvSpec); None: none.
    twins: its MuJoCo plant and analytic twin for `crosscheck` (Twins); None: `crosscheck` refuses it.
    nominal: the class of its nominal model (a frozen dataclass, each field's unit and source beside it), of which
        every scenario's `nominal` is an instance: the only model its schemes see (their factories are handed the
        scenario with plant_params replaced by it, plugins.scheme_view), built from the scenario's nominal
        parameters, never from plant_params (the truth, the plant's alone). `mjtestbed describe` lists its fields.
        None: its schemes get no model.
    interface: its states, outputs, inputs, references and disturbances with their units and frames (Interface),
        shown by `mjtestbed describe` without building anything; None: not declared.
    requirements(scenario) -> tuple of experiments.requirements.Requirement: what a run of that scenario must meet,
        judged once at the end of every run (metrics.json: requirements, verdict). A function of the scenario so
        that constants the scenario holds (its transient, dt, funnel gains, actuator limits) fill the formulas;
        it reads the scenario only (it builds no case: `mjtestbed requirements` lists them without running).
        First the paper's claims, each citing its theorem or equation, then practical requirements, each bound
        sourced or "assumed: why". A requirement over a scheme signal that a run lacks is not judged there.
        None: no requirements.
    signals: its standard signals (experiments.standard.StandardSignal): what any scheme's observer reports as
        sig/<name> in a documented layout and units, each component scored against a true disturbance channel or
        state (metrics.json: estimation.standard; registry.standard_signals). (): none.
    claim: its paper's main claim and the space its proof assumes (Claim), for `falsify`; None: none declared.
    draws(scenario) -> tuple of str: what a run of that scenario draws from its seed ('sensor noise', 'initial
        fuzzy weights', ...; () : nothing, so every seed gives the same run). Read from the scenario only, like
        requirements; compare, envelope and reproduce judge a scenario with draws over many seeds
        (studies.draws). None: its runs draw nothing.
    baseline: its strongest standard baseline scheme (a name among its scenarios' schemes), against which
        reproduce and compare judge its paper's scheme under the same requirements; None: none.
    """

    name: str
    build: Callable[[Scenario], Case]
    scheme: type | None = None
    view: VehicleView | None = None
    papers: tuple[str, ...] = ()
    abbreviations: Mapping[str, str] = field(default_factory=dict)
    input_limits: Callable[[Scenario], list[tuple[float, float]] | None] | None = None
    bound: Bound | None = None
    telling_axis: TellingAxis | None = None
    variations: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    actuators: Actuated | None = None
    env: EnvSpec | None = None
    twins: Twins | None = None
    nominal: type | None = None
    interface: Interface | None = None
    requirements: Callable[[Scenario], tuple[Requirement, ...]] | None = None
    signals: tuple[StandardSignal, ...] = ()
    claim: Claim | None = None
    draws: Callable[[Scenario], tuple[str, ...]] | None = None
    baseline: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or self.name != self.name.strip():
            raise ConfigError(f"vehicle name: {self.name!r} must be a non-empty name without surrounding spaces")
        if not callable(self.build):
            raise ConfigError(f"vehicle {self.name}: build must be callable (build(scenario) -> Case)")
        if self.requirements is not None and not callable(self.requirements):
            raise ConfigError(f"vehicle {self.name}: requirements must be a function scenario -> tuple of "
                              f"Requirement, got {type(self.requirements).__name__}")
        if self.nominal is not None and not (isinstance(self.nominal, type) and dataclasses.is_dataclass(self.nominal)):
            raise ConfigError(f"vehicle {self.name}: nominal must be a dataclass class (its nominal model), got "
                              f"{self.nominal!r}")
        if not isinstance(self.signals, tuple) or not all(isinstance(s, StandardSignal) for s in self.signals) or \
                len({s.name for s in self.signals}) != len(self.signals):
            raise ConfigError(f"vehicle {self.name}: signals must be a tuple of StandardSignal of distinct names")
        if self.draws is not None and not callable(self.draws):
            raise ConfigError(f"vehicle {self.name}: draws must be a function scenario -> tuple of str, got "
                              f"{type(self.draws).__name__}")
        if isinstance(self.papers, str):
            raise ConfigError(f"vehicle {self.name}: papers must be a tuple of paper ids, got {self.papers!r}")


def field_notes(cls: type) -> dict[str, str]:
    """{field: the comment beside it in the class's source} of a dataclass (units and sources, the house's
    convention for parameters); {} where the source cannot be read."""
    import inspect
    import re

    try:
        lines = inspect.getsource(cls).splitlines()
    except (OSError, TypeError):
        return {}
    names = {f.name for f in dataclasses.fields(cls)}
    out = {}
    for line in lines:
        m = re.match(r"\s+(\w+)\s*:[^#]*#\s*(.*)$", line)
        if m and m.group(1) in names and m.group(1) not in out:
            out[m.group(1)] = m.group(2).strip()
    return out


UNIT_SYMBOLS = frozenset("m s kg N rad deg ft slug lbf Hz Pa W J K mm cm km ms ticks".split())


def note_unit(note: str) -> str | None:
    """The unit a field's comment (field_notes) opens with, by the house's convention 'UNIT, source ...' (also
    'UNIT (...)' and 'UNIT: ...'): 'm/s', 'slug ft^2/ft', '-' or '1' for dimensionless; None when the comment opens
    with anything else (a symbol, an equation, a source)."""
    import re

    head = re.split(r",|;|: | \(", note, maxsplit=1)[0].strip()
    if head in ("-", "1"):
        return head
    tokens = re.split(r"[ */]", head)
    ok = all(re.fullmatch(r"\(?([A-Za-z]+)(\^-?\d+)?\)?(\^-?\d+)?", t) and
             re.sub(r"[^A-Za-z]", "", t) in UNIT_SYMBOLS for t in tokens)
    return head if head and ok else None


def path_unit(obj, path: str) -> str | None:
    """The declared unit (note_unit of its field's comment) of a --set path of obj (a Scenario: 'setup.wind.w20',
    'plant_params.mass'), or None when a part of the path is no dataclass field or its field declares none."""
    *parents, name = path.split(".")
    for part in parents:
        if not dataclasses.is_dataclass(obj) or not hasattr(obj, part):
            return None
        obj = getattr(obj, part)
    if not dataclasses.is_dataclass(obj):
        return None
    return note_unit(field_notes(type(obj)).get(name, ""))


def _default(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None


def _plain(v):
    """A JSON-ready form of a value: dataclasses as dicts, tuples as lists, other objects as their repr."""
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return {k: _plain(x) for k, x in dataclasses.asdict(v).items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    return v if isinstance(v, (int, float, str, bool, type(None))) else repr(v)


def describe(vehicle: Vehicle) -> dict:
    """What a vehicle's schemes and plants exchange, as plain data, read from its record alone (nothing is built,
    run or compiled): {"vehicle", "papers", "interface": {group: {"frame", "note", "channels": [{"name",
    "unit"}]}} for states, outputs, inputs, references and disturbances (None: not declared), "signals": the
    record's standard signals as they are held, "nominal": {"class", "doc", "fields": [{"name", "type",
    "default", "note"}]} or None}."""
    iface = vehicle.interface
    groups = {}
    for group in ("states", "outputs", "inputs", "references", "disturbances"):
        ch = getattr(iface, group) if iface is not None else None
        groups[group] = None if ch is None else {
            "frame": ch.frame, "note": ch.note,
            "channels": [{"name": n, "unit": u} for n, u in zip(ch.names, ch.units)]}
    nominal = None
    if vehicle.nominal is not None:
        cls, notes = vehicle.nominal, field_notes(vehicle.nominal)
        doc = (cls.__doc__ or "").strip()
        nominal = {"class": f"{cls.__module__}.{cls.__qualname__}", "doc": doc.splitlines()[0] if doc else "",
                   "fields": [{"name": f.name, "type": f.type if isinstance(f.type, str) else repr(f.type),
                               "default": _plain(_default(f)), "note": notes.get(f.name, "")}
                              for f in dataclasses.fields(cls)]}
    return {"vehicle": vehicle.name, "papers": list(vehicle.papers), "interface": groups,
            "signals": [s.to_dict() for s in vehicle.signals], "nominal": nominal}


# Filled by register_vehicle / register_scenario; read through experiments.registry, which imports the vehicle
# modules first.
VEHICLES: dict[str, Vehicle] = {}
SCENARIOS: dict[str, Callable[[], Scenario]] = {}


def register_vehicle(vehicle: Vehicle) -> Vehicle:
    """Register a vehicle record (and its actuated scenario, if it has one). ConfigError when another module has
    registered a vehicle of that name."""
    if not isinstance(vehicle, Vehicle):
        raise ConfigError(f"register_vehicle: needs a Vehicle record, got {type(vehicle).__name__}")
    old = VEHICLES.get(vehicle.name)
    if old is not None and _module(old) != _module(vehicle):
        raise ConfigError(f"vehicle {vehicle.name!r} is registered twice ({_module(old)} and {_module(vehicle)}); "
                          "choose another name")
    VEHICLES[vehicle.name] = vehicle
    if vehicle.actuators is not None:
        register_scenario(vehicle.actuators.scenario)(_actuated(vehicle.actuators))
    return vehicle


def _module(vehicle: Vehicle) -> str:
    return getattr(vehicle.build, "__module__", "") or ""


def _actuated(act: Actuated) -> Callable[[], Scenario]:
    def factory() -> Scenario:
        if act.base not in SCENARIOS:
            raise ConfigError(f"scenario {act.scenario}: its base scenario {act.base!r} is not registered")
        base = plugins.with_extras(SCENARIOS[act.base]())
        unknown = [p for p in act.plants if p not in base.plants]
        if unknown:
            raise ConfigError(f"scenario {act.scenario}: plants {', '.join(unknown)} are not plants of its base "
                              f"scenario {act.base} ({', '.join(base.plants)})")
        plants = act.plants or base.plants
        return dataclasses.replace(base, name=act.scenario, actuators=act.params, plants=plants,
                                   plant=base.plant if base.plant in plants else plants[0],
                                   description=f"{base.description} With actuators: {act.params.source}.")

    return factory


def register_scenario(name: str) -> Callable:
    """Decorator: register a zero-argument factory returning the named Scenario (which names its vehicle)."""

    def deco(factory: Callable[[], Scenario]) -> Callable[[], Scenario]:
        SCENARIOS[name] = factory
        plugins.scenario_registered(name)
        return factory

    return deco

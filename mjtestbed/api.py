"""The public Python API (docs/api.md): scenario(), run(), load(), compare() and the Run they return, and one call
per other command (sweep, envelope, falsify, crosscheck, reproduce, readings, export, render).

    import mjtestbed
    scn = mjtestbed.scenario("quadrotor-tuned", duration=5.0, plant="analytic")
    run = mjtestbed.run(scn, scheme="cascaded-pid", out="runs/pid")
    run.metrics["tracking"]["rmse"]["z"], run.timeseries["x/z"], run.timeseries.units["x/z"]

Every `mjtestbed` command (mjtestbed/cli) is a thin layer over these calls.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import plugins
from mjtestbed.experiments.registry import check_choices
from mjtestbed.experiments.scenario import PLANT_ALIASES, Scenario  # noqa: F401 - PLANT_ALIASES is public


def scenario(name: str, *, plant: str | None = None, scheme: str | None = None, duration: float | None = None,
             seed: int | None = None, overrides: Sequence[str] = (), **values) -> Scenario:
    """The registered scenario `name` with options applied and validated, as `mjtestbed run` applies them.

    plant, scheme, duration (s), seed: None keeps the scenario's. values: field paths with '.' or '__' between
    parts, set in order: scenario("quadrotor", duration=5, seed=1, scheme_params__rho=0.02,
    **{"setup.initial_position": (1, 2, 0.5)}). overrides: 'PATH=VALUE' text as `--set` takes it, applied last.
    ConfigError names a bad path or value.
    """
    from mjtestbed.experiments.registry import scenario_from_options

    return scenario_from_options(name, plant=plant, scheme=scheme, duration=duration, seed=seed, overrides=overrides,
                                 values={key.replace("__", "."): value for key, value in values.items()})


def is_scenario_file(name) -> bool:
    """Whether a scenario argument names a scenario file (FILE.toml) rather than a registered scenario."""
    from mjtestbed.experiments.scenario_file import is_scenario_file as _is

    return _is(name)


def read_scenario_file(path):
    """A scenario file read and checked (experiments.scenario_file.ScenarioFile: base, plant, scheme, duration,
    seed, overrides, requirements); ConfigError 'FILE:LINE: FIELD: ...'. The schema is in docs/api.md."""
    from mjtestbed.experiments.scenario_file import read

    return read(path)


def scenario_from_file(path, *, overrides: Sequence[str] = ()) -> Scenario:
    """The scenario a scenario file describes, with `overrides` ('PATH=VALUE') applied after the file's."""
    f = read_scenario_file(path)
    return scenario(f.base, plant=f.plant, scheme=f.scheme, duration=f.duration, seed=f.seed,
                    overrides=[*f.overrides, *overrides])


def save_scenario(config, path, *, requirements: Sequence[str] = (), force: bool = False) -> Path:
    """Write a run's scenario as a scenario file that rebuilds it exactly. config: a run directory, a Run or its
    config.json dict; requirements: 'NAME[UNIT]=FORMULA' text for [require]. An existing file is refused
    (ConfigError) unless force."""
    from mjtestbed.experiments.results import read_json, write_text
    from mjtestbed.experiments.scenario_file import dumps

    if isinstance(config, Run):
        config = config.config
    elif not isinstance(config, dict):
        config = read_json(Path(config) / "config.json")
    path = Path(path)
    if path.exists() and not force:
        raise ConfigError(f"{path}: exists; pass --force (force=True) to replace it")
    write_text(path, dumps(config, requirements))
    return path


def scenario_names() -> list[str]:
    """Every registered scenario's name, sorted (built-in and plug-in ones)."""
    from mjtestbed.experiments.registry import scenario_names as _names

    return _names()


def abbreviations() -> dict[str, str]:
    """{abbreviation: meaning} of what the scenarios' descriptions, sources and schemes abbreviate: every vehicle
    record's `abbreviations`."""
    from mjtestbed.experiments.registry import vehicles

    return {k: m for v in vehicles() for k, m in v.abbreviations.items()}


class Timeseries(Mapping):
    """A run's recorded signals as named 1-D arrays (n,) with units: ts["x/z"], ts.units["x/z"] == "m", ts.t.

    Names are ``group/name`` (x state, y output, u input, r reference, d disturbance, pose, sig scheme signals;
    array signals one name per element, ``sig/d_hat[0]``); see mjtestbed.experiments.table. `arrays` and `meta`
    hold the file's raw arrays (t, x (n, nx), ..., sig/<name>) and their names and units.
    """

    def __init__(self, arrays: dict, meta: dict):
        from mjtestbed.experiments.table import columns

        self.arrays, self.meta = arrays, meta
        cols = columns(arrays, meta)
        self._values = {name: values for name, _, values in cols}
        self.units = {name: unit for name, unit, _ in cols}

    @property
    def t(self) -> np.ndarray:
        return self._values["t"]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._values[name]
        except KeyError:
            raise KeyError(f"{name!r}: no such signal; recorded: {', '.join(self._values)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)


@dataclasses.dataclass
class Run:
    """A finished run read back from its directory: metrics.json, config.json, manifest.json and the timeseries
    (timeseries.npz, read on first use)."""

    dir: Path
    metrics: dict
    config: dict
    manifest: dict

    @functools.cached_property
    def timeseries(self) -> Timeseries:
        from mjtestbed.experiments.results import load_timeseries

        return Timeseries(*load_timeseries(self.dir / "timeseries.npz"))

    @property
    def status(self) -> str:
        return self.metrics.get("status", "")

    def to_pandas(self):
        """The timeseries as a pandas DataFrame, one column 'name [unit]' per signal (needs mjtestbed[pandas])."""
        try:
            import pandas as pd
        except ImportError:
            raise ConfigError("to_pandas: pandas is not installed; pip install 'mjtestbed[pandas]'") from None
        from mjtestbed.experiments.table import header

        ts = self.timeseries
        return pd.DataFrame({header(n, ts.units[n]): ts[n] for n in ts})


def load(run_dir) -> Run:
    """Read a run directory (ConfigError naming the missing or unreadable file; the timeseries' arrays are read when
    first used)."""
    from mjtestbed.experiments.results import check_timeseries, read_json

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"run directory {run_dir}: no such directory")
    check_timeseries(run_dir / "timeseries.npz")
    return Run(run_dir, read_json(run_dir / "metrics.json"), read_json(run_dir / "config.json"),
               read_json(run_dir / "manifest.json"))


def prepare(scn: Scenario | str, *, scheme=None, plant=None):
    """(scenario, case) for a scheme/plant given as a name, a 'module:Factory' string, an instance or a factory.

    Objects are recorded in the scenario (config.json, metrics.json) as 'module:QualName' of their class.
    """
    from mjtestbed.experiments.registry import prepare as _prepare

    return _prepare(scenario(scn) if isinstance(scn, str) else scn, scheme=scheme, plant=plant)


def run(scn: Scenario | str, *, scheme=None, plant=None, out=None, force: bool = True, video: bool = False,
        fps: float = 30.0, size: tuple[int, int] = (640, 480), camera: str | None = None, progress: bool = False,
        timeseries: str = "compact", requirements: Sequence = (), figure_format: str = "png",
        dpi: float | None = None) -> Run:
    """Run a scenario in closed loop and write its run directory; returns the Run read back from it.

    scheme / plant: None (the scenario's), a registered name ("cascaded-pid"), "package.module:Factory", a
    factory called as factory(scenario), or an instance (mjtestbed.Scheme / mjtestbed.Plant protocol).
    out: run directory (default runs/SCENARIO-PLANT-TIMESTAMP); an existing one is replaced, or with force=False
    refused (ConfigError) unless empty. video: render video.mp4 at fps frames per simulated second, size
    (width, height) pixels, from `camera` (default: the vehicle's). timeseries: how
    timeseries.npz keeps the float64 recording: "compact" (float32 where no value moves by more than 1e-6 of its
    column's range over the run) or "exact" (every bit).
    requirements: more requirements to judge the run by, besides its vehicle's: Requirement objects or
    'NAME=FORMULA' / 'NAME[UNIT]=FORMULA' text (`--require`; ConfigError naming the column of a bad formula).
    The Run's metrics then hold "requirements" and "verdict" (docs/api.md).
    An exception in the scheme's or plant's code during the run does not raise here: the Run has status "error",
    its reason names the exception and file:line, and RUN_DIR/traceback.txt holds the traceback (a factory that
    raises before the run: UserCodeError).
    figure_format, dpi: how its figures are written ("png", "pdf" or "svg"; dots per inch, None: 640 px wide).
    """
    from mjtestbed.experiments.results import check_output_dir, check_storage
    from mjtestbed.studies.execute import run_to_directory

    check_storage(timeseries)
    extra = _requirements(requirements)
    if out is not None:
        out = check_output_dir(Path(out), force)
    scn, case = prepare(scn, scheme=scheme, plant=plant)
    out = out or Path("runs") / f"{scn.name}-{scn.plant}-{time.strftime('%Y%m%d-%H%M%S')}"
    with _figures(figure_format, dpi):
        run_to_directory(scn, out, video=video, fps=fps, size=size, camera=camera, progress=progress, case=case,
                         timeseries=timeseries, requirements=extra)
    return load(out)


def _requirements(items: Sequence) -> tuple:
    """Requirement objects from Requirement objects or 'NAME[UNIT]=FORMULA' text."""
    from mjtestbed.experiments.requirements import Requirement, parse_require

    if isinstance(items, (str, Requirement)):
        items = (items,)
    return tuple(r if isinstance(r, Requirement) else parse_require(r) for r in items)


def requirements(name: str | None = None) -> dict[str, dict]:
    """The requirements runs are judged by, without running or building anything: {vehicle: {"scenario": the
    scenario they are made from, "requirements": [Requirement, ...], "claim": the vehicle's main claim for
    falsify (experiments.vehicle.Claim) or None}}. name: a scenario (its vehicle's
    requirements for it), a vehicle or paper (made from its first scenario), or None: every vehicle's.
    ConfigError naming the known names."""
    from mjtestbed.experiments.registry import first_scenario, get_scenario, scenario_names, vehicles
    from mjtestbed.experiments.registry import requirements as made

    known = {v.name: v for v in vehicles()}
    names = scenario_names()
    if name is not None and name not in names and name not in known:
        papers = {p: v.name for v in known.values() for p in v.papers}
        if name not in papers:
            raise ConfigError(f"requirements: unknown scenario, vehicle or paper {name!r}; vehicles: "
                              f"{', '.join(known)}; scenarios: {', '.join(names)}")
        name = papers[name]
    out = {}
    for vname in known if name is None else [name if name in known else get_scenario(name).vehicle]:
        chosen = name if name in names else first_scenario(vname)
        if chosen is not None:
            out[vname] = {"scenario": chosen, "requirements": list(made(get_scenario(chosen))),
                          "claim": known[vname].claim}
    return out


def describe(vehicle: str) -> dict:
    """What a vehicle's schemes and plants exchange, without building, running or compiling anything: its states,
    outputs, inputs, references and disturbances (names, units, frames), its standard signals and the fields of
    its nominal model (experiments.vehicle.describe gives the layout). vehicle: a vehicle's name; ConfigError
    naming the known vehicles."""
    from mjtestbed.experiments import registry
    from mjtestbed.experiments.vehicle import describe as described

    return described(registry.vehicle(vehicle))
def standard_signals(vehicle: str) -> tuple:
    """The vehicle's standard signals, without running anything: StandardSignal records (name, recorded as
    sig/<name>; truth, the true channel each component is scored against, 'd/<disturbance>' or 'x/<state>';
    units per component; frame; what). A scheme returning one from signals() has it scored against the truth
    (metrics["estimation"]["standard"], standard_estimation.png). ConfigError naming the known vehicles."""
    from mjtestbed.experiments.registry import standard_signals as declared

    return declared(vehicle)


def register_scheme(vehicle: str, name: str, factory: Callable, *, label: str = "", source: str = ""):
    """Make `name` a scheme of every scenario of `vehicle` (factory(scenario) -> Scheme); for plug-ins."""
    from mjtestbed.experiments.registry import load_all

    load_all()
    return plugins.register_scheme(vehicle, name, factory, label=label, source=source)


def register_plant(vehicle: str, name: str, factory: Callable, *, label: str = "", source: str = ""):
    """Make `name` a plant of every scenario of `vehicle` (factory(scenario) -> Plant); for plug-ins."""
    from mjtestbed.experiments.registry import load_all

    load_all()
    return plugins.register_plant(vehicle, name, factory, label=label, source=source)


def export(run_dir, fmt: str = "csv", out=None, *, force: bool = False) -> Path:
    """A run's timeseries as one wide table, `t [s]` and every signal as `name [unit]`: fmt "csv", "parquet"
    (needs mjtestbed[pandas]) or "npz" (one float64 array per column, for np.load), written to out (default
    RUN_DIR/timeseries.FMT, for npz RUN_DIR/timeseries-table.npz); returns its path. An existing out is
    kept (ConfigError) unless force."""
    from mjtestbed.studies.export import export_run

    return export_run(run_dir, fmt, out, force=force)


def render(run_dir, *, camera: str | None = None, size: tuple[int, int] | None = None, fps: float | None = None,
           out=None, force: bool = False, progress: bool = False) -> tuple[Path, dict]:
    """Re-render a run directory to an MP4 without simulating (default RUN_DIR/video-CAMERA-WxH.mp4; camera, size
    (width, height) and fps default to the run's video, else the vehicle's camera, 640x480, 30 fps); an existing
    output is kept (ConfigError) unless force. Returns (path, summary: frames, size, fps, camera, GL, timing)."""
    from mjtestbed.render.replay import render_run

    return render_run(run_dir, camera=camera, size=size, fps=fps, out=out, progress=progress, force=force)


def render_still(run_dir, t: float, out=None, *, camera: str | None = None, size: tuple[int, int] | None = None,
                 fps: float | None = None, colors: int = 0, force: bool = False) -> Path:
    """The frame at simulated time t (s; trails included) of a run directory as a PNG (default
    RUN_DIR/still-Ts.png); colors > 0 quantises to that many colours. Returns its path."""
    from mjtestbed.render.replay import render_still as _still

    out = out if out is not None else Path(run_dir) / f"still-{t:g}s.png"
    return _still(run_dir, t, out, camera=camera, size=size, fps=fps, colors=colors, force=force)


def _figures(figure_format: str, dpi: float | None):
    """The block in which figures are written as figure_format at dpi (render.plots.figure_output; ConfigError for
    a format or dpi it does not allow, before any work)."""
    from mjtestbed.render.plots import figure_output

    return figure_output(figure_format, dpi)


def _with_overrides(scn: Scenario | str, overrides: Sequence[str]) -> Scenario:
    """A scenario (or the registered one of that name) with 'PATH=VALUE' overrides applied (again: applying them
    twice changes nothing)."""
    from mjtestbed.experiments.scenario import apply_overrides

    return apply_overrides(scn if isinstance(scn, Scenario) else scenario(scn), list(overrides))


def compare(scenario: Scenario | str, schemes: list, *, plant=None, seeds: int | None = None, out, force: bool = False,
            progress: bool = False, envelope: str | None = None, overrides: Sequence[str] = (),
            workers: int | None = 1, figure_format: str = "png", dpi: float | None = None) -> dict:
    """Run several schemes on the same scenario and seeds and write compare.json/.md/.html (docs/api.md).

    schemes: names, 'module:Factory' strings, factories or instances (as run takes). seeds: None: 20 when the setup
    has random draws (registry.draws), else 1. workers: local worker
    processes for the runs (1: all in this process; None: one per core; see docs/api.md). envelope: 'PATH=LO:HI:N' to
    also map every (named) scheme along that axis into OUT/envelope and add the maps to the reports; its samples
    are rebuilt from the scenario's name, plant, duration and seed with `overrides` ('PATH=VALUE', applied to the
    scenario here). Returns the compare.json content.
    figure_format, dpi: how its figures are written ("png", "pdf" or "svg"; dots per inch, None: 640 px wide).
    """
    from mjtestbed.studies import compare as study

    base = _with_overrides(scenario, overrides)
    with _figures(figure_format, dpi):
        report = study.compare(base, schemes, plant=plant, seeds=seeds, out=out, force=force, progress=progress,
                               workers=workers)
        if envelope:
            report = study.attach_envelope(report, base, envelope, Path(out), schemes=schemes, seeds=seeds,
                                           base_overrides=overrides, progress=progress)
    return report


def sweep(scn: Scenario | str, *, samples: int, out, vary: Sequence[str] = (), overrides: Sequence[str] = (),
          default_vary: bool = True, timeseries: bool = False, plots: bool = False, workers: int | None = None,
          scheduler: str | None = None, connect_timeout_s: float = 5.0, retry_failed: bool = False,
          progress: bool = False, log=print, figure_format: str = "png", dpi: float | None = None):
    """A Monte Carlo sweep of the scenario into out (resumable: a finished sample is not run again); returns the
    studies.sweep.SweepReport (ran, skipped, stats, wall and simulated time).

    vary: 'PATH=DIST' variations (besides the scenario's declared ones unless default_vary=False). Samples are
    rebuilt from the scenario's name, plant, scheme, duration and seed (the sweep's seed) with `overrides`
    ('PATH=VALUE', applied to the scenario here) and their sampled values. workers: local processes (default: the
    cores); scheduler: a dask.distributed address instead.
    figure_format, dpi: how its figures (and with plots the samples') are written ("png", "pdf" or "svg"; dots per
    inch, None: 640 px wide).
    """
    from mjtestbed.studies.sweep import plan_sweep, run_sweep

    base = check_choices(_with_overrides(scn, overrides))
    with _figures(figure_format, dpi):
        plan = plan_sweep(base, samples=samples, vary=list(vary), base_overrides=list(overrides),
                          sweep_seed=base.seed, use_defaults=default_vary, timeseries=timeseries, plots=plots,
                          out_dir=out)
        return run_sweep(plan, Path(out), workers=workers, scheduler=scheduler, retry_failed=retry_failed,
                         progress=progress, log=log, connect_timeout_s=connect_timeout_s)


def envelope(scn: Scenario | str, *, axes: Sequence[str], out, schemes: Sequence[str] = (), seeds: int | None = None,
             bound: str = "", overrides: Sequence[str] = (), workers: int | None = None, scheduler: str | None = None,
             connect_timeout_s: float = 5.0, progress: bool = False, log=print, figure_format: str = "png",
             dpi: float | None = None) -> dict:
    """Map survival and the bound metric over a grid of 'PATH=LO:HI:N' (or 'PATH=v1,v2,...') axes for each scheme
    (default: the scenario's) into out, resumably; returns envelope.json's content {"definition", "schemes"}.

    bound: 'METRIC<=LIMIT' (default: the vehicle's). Samples are rebuilt as in sweep (from `overrides`). A bound
    after the transient on runs that end before it is refused (ConfigError) before anything runs.
    figure_format, dpi: how its figures are written ("png", "pdf" or "svg"; dots per inch, None: 640 px wide).
    """
    from mjtestbed.studies.envelope import run_study

    base = check_choices(_with_overrides(scn, overrides))
    with _figures(figure_format, dpi):
        return run_study(base, axes=list(axes), out_dir=Path(out), schemes=list(schemes), seeds=seeds, bound=bound,
                         base_overrides=list(overrides), workers=workers, scheduler=scheduler,
                         connect_timeout_s=connect_timeout_s, progress=progress, log=log)


def crosscheck_vehicles() -> list[str]:
    """The vehicles with a MuJoCo plant and an analytic twin to cross-check, sorted."""
    from mjtestbed.studies.crosscheck import vehicles

    return vehicles()


def crosscheck(vehicle: str, out, *, force: bool = False, seed: int = 0, duration: float | None = None,
               open_loop_duration: float | None = None, scenarios: Sequence[str] | None = None,
               closed_loop: bool = True, log=print) -> dict:
    """The vehicle's MuJoCo plant against its analytic twin, open loop (seeded input sequences of
    open_loop_duration s) and closed loop (`scenarios`, default the twins', for duration s); writes report.md,
    crosscheck.json and figures into out (new or empty unless force). Returns crosscheck.json's content."""
    from mjtestbed.experiments.results import check_output_dir
    from mjtestbed.studies.crosscheck import run_crosscheck

    out = check_output_dir(Path(out), force)
    return run_crosscheck(vehicle, out, seed=seed, closed_loop_duration=duration,
                          scenarios=tuple(scenarios) if scenarios else None, with_closed_loop=closed_loop,
                          open_loop_duration=open_loop_duration, log=log)


def readings(paper: str | None = None) -> str:
    """The holes of a paper's text and the readings that fill them, as Markdown: one paper's (a vehicle name;
    ConfigError naming the known ones) or every paper's with readings ("" when none is registered)."""
    from mjtestbed.studies.reproduce_report import papers_readings_markdown

    return papers_readings_markdown(paper)


def reproduce(paper: str, out, *, workers: int | None = None, duration: float | None = None, force: bool = False,
              envelope: bool = False, falsify: bool = False, report_dir=None, progress: bool = False,
              seeds: int | None = None, report_only: bool = False, log=print, figure_format: str = "png",
              dpi: float | None = None) -> dict:
    """Each paper's setups (`paper` a vehicle name, or "all") under each reading on every plant, beside the
    paper's figures: runs the rows not yet recorded in out (every row with force), a row with random draws on
    `seeds` seeds (None: 20), and the vehicle's strongest baseline beside each row of the paper's scheme; writes
    reproduce.json, report.md and report.html there (copied into report_dir when given) and returns
    reproduce.json's content. envelope: also map each paper's scheme along its most telling axis into
    OUT/envelopes/PAPER. falsify: also search for a counterexample to each paper's main claim within its
    assumptions into OUT/falsify/PAPER, as a finding. report_only: run nothing; rewrite the reports of out from
    its reproduce.json. figure_format, dpi: how its figures are written ("png", "pdf" or "svg"; dots per inch, None:
    640 px wide).
    """
    from mjtestbed.studies.reproduce import reproduce as _reproduce

    with _figures(figure_format, dpi):
        return _reproduce(paper, Path(out), workers=workers, duration=duration, force=force, envelope=envelope,
                          falsify=falsify, report_dir=report_dir, progress=progress, seeds=seeds,
                          report_only=report_only, log=log)


def falsify(scn: Scenario | str, *, out, require: str | None = None, space: Sequence[str] = (), budget: int = 200,
            methods: Sequence[str] = ("cma",), seeds: int = 1, seed: int = 0, overrides: Sequence[str] = (),
            within_assumptions: bool = False, workers: int | None = None, scheduler: str | None = None,
            connect_timeout_s: float = 5.0, progress: bool = False, reports: bool = True, log=print,
            figure_format: str = "png", dpi: float | None = None) -> dict:
    """Search the box of 'PATH=LO:HI' `space` for a sample that breaks the requirement `require` (a requirement
    name, 'NAME[UNIT]=FORMULA', or None: the vehicle's main claim; no space: the space its paper's proof assumes)
    into out, resumably; returns falsify.json's content (docs/api.md).

    methods: "cma", "tpe", "random", each run with `seeds` search seeds from `seed`, each stopping at its first
    counterexample or after `budget` simulations. within_assumptions: cut the space to the paper's assumed bounds.
    Samples are rebuilt from the scenario's name, plant, scheme, duration and seed with `overrides` ('PATH=VALUE',
    applied to the scenario here). reports: write the counterexample's run directory, figures, falsify.md/.html.
    figure_format, dpi: how its figures are written ("png", "pdf" or "svg"; dots per inch, None: 640 px wide).
    """
    from mjtestbed.studies.falsify import plan, run_study

    base = check_choices(_with_overrides(scn, overrides))
    problem = plan(base, require=require, space=list(space), overrides=list(overrides),
                   within_assumptions=within_assumptions)
    with _figures(figure_format, dpi):
        return run_study(problem, Path(out), budget=budget, methods=list(methods), seeds=seeds, seed=seed,
                         workers=workers, scheduler=scheduler, connect_timeout_s=connect_timeout_s,
                         progress=progress, reports=reports, log=log)

"""Conformance, dm_control style: every registered scenario and vehicle, whatever registers it (the built-in vehicles
and the test plug-in's toy vehicle, tests/plugins), is held to the same contract. The parameters are what the
registry lists, not a list kept here: a new vehicle or scenario is checked the day it is registered.

Per scenario: well formed (choices, texts, a JSON-ready config with its readings, overrides round-trip, default
sweep variations that parse); on every plant it lists, it builds and a short run (0.2 s simulated) finishes inside
the envelope, with recorded arrays of the plant's and reference's sizes, finite metrics for every tracked signal,
and input limits that are None or one finite (lo < hi) pair per input. Per vehicle, its record (experiments.vehicle.Vehicle): a view whose scene compiles with
its default camera; input limits None or a function; a default bound that a short run's metrics give a value; a
telling axis over one of its scenarios; sweep variations that parse; its actuated scenario on its own vehicle, on
plants of its base; an environment whose tracked pairs index its state and reference; papers whose readings apply to
each of its scenarios (a reading of a plant the scenario does not offer is refused, naming its plants) and whose
reproduction plan expands; abbreviations its texts use, each explained by `mjtestbed list`; twins, where it has them,
whose two plants build in every configuration and take every input case. And a short run of its first scenario
writes a run directory whose every figure passed the figure check, with no text past the canvas, no text over other
text, no legend over a plotted point and a title that names the scenario, scheme and plant.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from PIL import Image

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import readings, registry
from mjtestbed.experiments.limits import input_limits
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides
from mjtestbed.experiments.vehicle import Actuated, Bound, EnvSpec, TellingAxis, Twins
from mjtestbed.experiments.view import VehicleView
from mjtestbed.render.plots import CHECK_KEY
from mjtestbed.studies.execute import run_to_directory
from mjtestbed.studies.sweep_spec import declared_variations, parse_variation
from tests import figures, toyplugin

with toyplugin.installed():
    SCENARIOS = {name: registry.get_scenario(name) for name in registry.scenario_names()}
    VEHICLES = {}                    # vehicle -> its first scenario (in name order)
    for _name, _scn in SCENARIOS.items():
        VEHICLES.setdefault(_scn.vehicle, _name)
    TWINNED = sorted(v for v in VEHICLES if registry.vehicle(v).twins is not None)   # crosscheck refuses the others

PLANT_CASES = [pytest.param(n, p, id=f"{n}-{p}") for n, s in SCENARIOS.items() for p in s.plants]


@pytest.fixture(scope="module", autouse=True)
def toy():
    with toyplugin.installed():
        yield


def test_the_registry_lists_every_vehicle_and_the_plugin():
    assert {"quadrotor", "uuv", "fahv", "nsv", toyplugin.VEHICLE} <= set(VEHICLES)
    assert toyplugin.SCENARIO in SCENARIOS


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_scenario_is_well_formed(name):
    scn = registry.get_scenario(name)
    assert scn.name == name and scn.vehicle in VEHICLES
    assert scn.description.strip() and scn.source.strip()
    assert scn.plant in scn.plants and scn.scheme in scn.schemes
    assert len(set(scn.plants)) == len(scn.plants) and len(set(scn.schemes)) == len(scn.schemes)
    assert 0 < scn.dt <= scn.duration and 0 <= scn.transient and scn.n_ticks >= 1
    config = json.loads(json.dumps(registry.scenario_dict(scn)))
    assert config["name"] == name and config["vehicle"] == scn.vehicle and isinstance(config["readings"], dict)
    assert apply_overrides(scn, [f"seed={scn.seed}", f"duration={scn.duration!r}"]) == scn
    specs, _ = declared_variations(scn)                 # what a sweep of it draws by default
    assert [parse_variation(v, scn).text for v in specs] == list(specs)


@pytest.mark.parametrize("name,plant", PLANT_CASES)
def test_every_plant_of_the_scenario_builds_and_a_short_run_finishes(name, plant):
    scn = dataclasses.replace(registry.get_scenario(name), plant=plant, transient=0.0)
    scn = dataclasses.replace(scn, duration=max(0.2, 2 * scn.dt))
    case = registry.build_case(scn)
    spec = case.plant.spec
    assert len(case.x0) == spec.nx and len(spec.state_units) == spec.nx and len(spec.envelope) == spec.nx
    assert len(spec.input_units) == spec.nu and len(spec.output_units) == spec.ny
    assert np.shape(case.reference(0.0)) == (len(case.reference_names),)
    if case.disturbance is not None:
        assert np.shape(case.disturbance(0.0)) == (len(case.disturbance_names),)
    assert case.noise_std is None or np.shape(case.noise_std) == (spec.ny,)
    limits = input_limits(scn, case.plant)
    assert limits is None or (len(limits) == spec.nu and all(math.isfinite(lo) and math.isfinite(hi) and lo < hi
                                                            for lo, hi in limits))

    res = simulate(scn, case=case)
    assert res.status == "ok", res.reason
    ts, n = res.timeseries, scn.n_ticks
    assert ts["x"].shape == (n, spec.nx) and ts["u"].shape == (n, spec.nu) and ts["y"].shape == (n, spec.ny)
    assert ts["r"].shape == (n, len(case.reference_names)) and ts["pose"].shape == (n, 7)
    assert all(np.all(np.isfinite(ts[k])) for k in ("x", "y", "u", "r", "pose"))
    m = json.loads(json.dumps(compute_metrics(res)))
    tracked = case.analysis.tracking(ts)
    assert tracked and set(m["tracking"]["rmse"]) == set(tracked)
    assert all(v is not None and math.isfinite(v) for v in m["tracking"]["rmse"].values())
    assert set(m["estimation"]["mse_after_transient"]) == set(case.analysis.estimation(ts))


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_a_short_run_draws_every_figure_checked_and_with_its_text_inside(vehicle, tmp_path):
    """The vehicle's first scenario on its default plant for 0.3 s: every PNG marked as checked by save_figure, 640 px
    wide or more, and no label or tick label cut off by the edge (fixed-margin layouts included)."""
    scn = dataclasses.replace(registry.get_scenario(VEHICLES[vehicle]), duration=0.3, transient=0.15)
    with figures.canvas() as drawn:
        _, metrics, out = run_to_directory(scn, tmp_path / "run")
    assert metrics["status"] == "ok", metrics["reason"]
    assert {"config.json", "metrics.json", "timeseries.npz", "manifest.json"} <= {p.name for p in out.iterdir()}
    pngs = sorted(out.glob("*.png"))
    assert len(pngs) >= 4 and len(drawn) == len(pngs)
    assert sorted(json.loads((out / "manifest.json").read_text())["plots"]) == [p.name for p in pngs]
    for p in pngs:
        with Image.open(p) as im:
            assert im.info.get(CHECK_KEY) == "passed", p.name
            assert im.size[0] >= 640, p.name
    problems = [f"{name}: {p}" for name, found, _ in drawn for p in found]
    assert not problems, "\n".join(problems)
    assert not [name for name, _, t in drawn if scn.scheme not in t or scn.plant not in t or scn.name not in t]
    from mjtestbed.cli.run import summary

    printed = summary(metrics)              # the terminal's tables: every row has its unit
    assert "estimation" in printed and not [ln for ln in printed.splitlines() if " ? " in ln or ln.endswith(" ?")]
    bound = registry.vehicle(vehicle).bound
    value = bound.value(metrics)
    assert value is not None and math.isfinite(value), f"{bound.metric} {bound.channels} not in the run's metrics"


# ------------------------------------------------------------------------------------------------ the records

def _scenarios_of(vehicle: str) -> list[str]:
    return [n for n, s in SCENARIOS.items() if s.vehicle == vehicle]


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_the_record_has_a_view_whose_scene_compiles_with_its_cameras(vehicle):
    from mjtestbed.render.scenes import GHOSTS, build_scene

    view = registry.vehicle(vehicle).view
    assert isinstance(view, VehicleView)
    scene = build_scene(vehicle)
    assert view.camera in scene.cameras and "fixed" in scene.cameras and scene.camera_name(None) == view.camera
    assert scene.camera_name(view.camera.split("/")[-1]) == view.camera         # short names resolve
    assert all(f"{vehicle}/{name}" in scene.cameras for name, _, _ in view.cameras)
    with pytest.raises(ConfigError, match="unknown camera"):
        scene.camera_name("nope")
    assert set(scene.ghost_adr) == set(GHOSTS) and scene.surface_adr.shape == (3, len(view.surfaces))
    # the vehicle's geoms are in the visible groups, the ghosts' in their own
    assert len(scene.vehicle_geoms) > 0 and set(scene.model.geom_group[scene.vehicle_geoms]) <= {0, 1, 2}


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_the_record_fields_are_valid(vehicle):
    from mjtestbed.studies.envelope import parse_axis

    rec = registry.vehicle(vehicle)
    own = _scenarios_of(vehicle)
    assert rec.name == vehicle and own
    assert rec.input_limits is None or callable(rec.input_limits)          # None: its plants have no limits
    assert isinstance(rec.bound, Bound) and rec.bound.limit >= 0 and rec.bound.source.strip()
    assert isinstance(rec.telling_axis, TellingAxis) and rec.telling_axis.scenario in own
    path, values = parse_axis(rec.telling_axis.axis)
    scn = registry.get_scenario(rec.telling_axis.scenario)
    for v in values:
        apply_overrides(scn, [f"{path}={json.dumps(v)}"])
    for name, specs in rec.variations.items():
        assert name in own, f"variations for {name!r}, not a scenario of {vehicle}"
        for spec in specs:
            parse_variation(spec, registry.get_scenario(name))
    if rec.actuators is not None:
        assert isinstance(rec.actuators, Actuated) and {rec.actuators.scenario, rec.actuators.base} <= set(own)
        actuated, base = (registry.get_scenario(n) for n in (rec.actuators.scenario, rec.actuators.base))
        assert actuated.actuators == rec.actuators.params
        assert actuated.plants == (rec.actuators.plants or base.plants) and set(actuated.plants) <= set(base.plants)
    assert all(isinstance(k, str) and k and isinstance(m, str) and m.strip() for k, m in rec.abbreviations.items())
    assert rec.requirements is None or callable(rec.requirements)
    assert isinstance(rec.signals, tuple)
    if rec.claim is not None:                           # its paper's main claim and the space its proof assumes
        from mjtestbed.studies.falsify import plan

        assert rec.claim.scenario in own and rec.claim.assumptions and rec.claim.budget >= 1
        assert all(a.equation.strip() for a in rec.claim.assumptions)
        plan(registry.get_scenario(rec.claim.scenario), require=rec.claim.requirement, space=[], overrides=[],
             within_assumptions=True)                   # the requirement exists, every bound's corners are valid
    if rec.build.__module__.startswith("mjtestbed."):    # a built-in vehicle: its paper's claims, sourced bounds
        reqs = registry.requirements(registry.get_scenario(own[0]))
        assert any(r.source.startswith("Theorem") for r in reqs), vehicle
        assert all(r.source.strip() and r.unit.strip() for r in reqs), vehicle
        assert rec.claim is not None, vehicle


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_every_requirement_of_the_vehicle_is_judged_on_a_short_run_of_its_first_scenario(vehicle):
    """Every signal a requirement reads exists in the run (evaluate raises for a missing one) and each is judged."""
    from mjtestbed.experiments.requirements import evaluate
    from mjtestbed.experiments.results import signal_meta

    scn = dataclasses.replace(registry.get_scenario(VEHICLES[vehicle]), duration=0.3, transient=0.15)
    result = simulate(scn)
    reqs = registry.requirements(scn)
    for req in reqs:
        out = evaluate(req, result.timeseries, signal_meta(result))
        assert out.passed in (True, False) and (out.first_violation_s is None) == out.passed, req.name
    metrics = compute_metrics(result)
    assert list(metrics["requirements"]) == [r.name for r in reqs]
    assert not [n for n, e in metrics["requirements"].items() if e.get("skipped")]
    assert metrics["verdict"] in ("pass", "fail", "diverged")
    # the vehicle's own scheme emits its standard signals: every component scored against the truth
    scored = metrics["estimation"]["standard"]["rmse_after_transient"]
    assert set(scored) == {c for s in registry.standard_signals(scn.vehicle) for c in s.components}, vehicle
    assert all(v is not None for v in scored.values()), scored


def test_the_mujoco_vehicles_declare_twins():
    assert {"quadrotor", "uuv"} <= set(TWINNED)


@pytest.mark.parametrize("vehicle", TWINNED)
def test_the_record_twins_build_both_plants_and_take_their_input_cases(vehicle):
    tw = registry.vehicle(vehicle).twins
    assert isinstance(tw, Twins) and tw.description.strip() and tw.dt > 0 and 0 < tw.tolerance
    assert tw.configs and len({c.label for c in tw.configs}) == len(tw.configs)
    assert tw.closed_loop and set(tw.closed_loop) <= set(_scenarios_of(vehicle))
    cases = tw.cases(0) + ([] if tw.study is None else tw.study.cases(0))
    assert cases and all(c.amplitude is not None for c in cases[len(tw.cases(0)):])
    for cfg in tw.configs:
        mj, an = tw.plants(cfg.timestep, dict(cfg.options))
        assert mj.spec.nx == an.spec.nx == len(tw.floors) and mj.spec.nu == an.spec.nu
        assert mj.spec.state_names == an.spec.state_names and mj.spec.state_units == an.spec.state_units
    for c in cases:
        assert c.x0.shape == (mj.spec.nx,) and c.duration > 0
        assert np.shape(c.u(0.0)) == (mj.spec.nu,) and np.all(np.isfinite(c.u(c.duration)))


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_the_record_environment_tracks_its_state_and_reference(vehicle):
    pytest.importorskip("gymnasium")
    from mjtestbed.envs.tracking import TrackingEnv

    env_spec = registry.vehicle(vehicle).env
    assert isinstance(env_spec, EnvSpec) and env_spec.scenario in _scenarios_of(vehicle)
    env = TrackingEnv(env_spec.id, duration=0.05)
    spec, n_ref = env.plant.spec, len(env.case.reference_names)
    assert env_spec.tracked and all(0 <= i < spec.nx and 0 <= j < n_ref and s > 0 for i, j, s in env_spec.tracked)
    assert np.all(np.isfinite(env.action_space.low)) and np.all(env.action_space.low < env.action_space.high)
    obs, _ = env.reset(seed=0)
    obs, reward, *_ = env.step((env.action_space.low + env.action_space.high) / 2)
    assert obs.shape == env.observation_space.shape and np.all(np.isfinite(obs)) and math.isfinite(reward)


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_the_record_papers_have_readings_that_apply_and_a_plan_that_expands(vehicle):
    from mjtestbed.studies import reproduce

    rec = registry.vehicle(vehicle)
    assert rec.papers and set(rec.papers) <= set(registry.papers())
    for paper in rec.papers:
        holes = readings.HOLES.get(paper, {})
        for name in _scenarios_of(vehicle):
            scn = registry.get_scenario(name)
            for hole in holes.values():
                for r in hole.readings:
                    plant = r.options.get("plant")
                    if plant is None or plant in scn.plants:
                        apply_overrides(scn, readings.as_overrides(r.options))
                        continue
                    # a reading of a plant the scenario does not offer (quadrotor-actuated: rotors cannot drive
                    # the decoupled plant) is refused, naming the scenario's plants
                    with pytest.raises(ConfigError, match=f"allowed: {', '.join(scn.plants)}"):
                        apply_overrides(scn, readings.as_overrides(r.options))
            assert set(registry.readings_in_force(scn)) == {h for p in rec.papers for h in readings.HOLES.get(p, {})}
        if paper in registry.plan_papers():
            tasks = reproduce.expand(paper)
            assert tasks and {t.scenario for t in tasks} <= set(_scenarios_of(vehicle))


def test_every_declared_abbreviation_is_explained_by_mjtestbed_list(capsys):
    from mjtestbed.cli import main

    assert main(["list"]) == 0
    explained = capsys.readouterr().out.partition("\nabbreviations:\n")[2]
    declared = {k: m for v in VEHICLES for k, m in registry.vehicle(v).abbreviations.items()}
    assert {k for k, m in declared.items() if f"  {k:<10} {m}" in explained} == set(declared)

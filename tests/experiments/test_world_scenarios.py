"""The world and sensor models in scenarios: uuv-s1-current on both plants and both loops, the `*-sensors` variants
of every vehicle run by each of their schemes to a verdict, and a quadrotor measured by a noise-free IMU whose bias
walks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import build_case, get_scenario, scenario_from_options
from mjtestbed.experiments.results import signal_meta
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import rng
from mjtestbed.experiments.sensors import Channel, SensorModel, SensorSet, register_sensor_set
from mjtestbed.experiments.table import columns

SENSORS = ("quadrotor-tuned-sensors", "uuv-s1-sensors", "fahv-nominal-tuned-sensors", "nsv-nominal-sensors")


@pytest.mark.parametrize("plant", ["mujoco", "fossen"])
def test_uuv_current_is_recorded_and_both_loops_agree(plant):
    scn = scenario_from_options("uuv-s1-current", plant=plant, duration=0.5)
    case = build_case(scn)
    fast = simulate(scn, case=case)
    slow = simulate(scn, case=replace(build_case(scn), compiled=None))
    cur = fast.timeseries["sig/current"]
    assert cur.shape == (50, 3) and np.array_equal(cur, case.world["current"][0])
    speed = np.hypot(cur[:, 0], cur[:, 1])
    assert 0.2 < speed.mean() < 0.8 and np.ptp(speed) > 0.0 and np.all(cur[:, 2] == 0.0)
    units = {name: unit for name, unit, _ in columns(fast.timeseries, signal_meta(fast))}
    assert units["sig/current[0]"] == "m/s" and "sig/current[2]" in units          # exports carry it
    assert np.array_equal(fast.timeseries["x"], slow.timeseries["x"])
    calm = simulate(scenario_from_options("uuv-s1", plant=plant, duration=0.5))
    assert np.max(np.abs(fast.timeseries["x"][:, :3] - calm.timeseries["x"][:, :3])) > 1e-3


def test_current_fields_are_settable_and_checked():
    scn = scenario_from_options("uuv-s1", overrides=["setup.current.speed=0.3", "setup.current.direction_std=0.1"])
    assert scn.setup.current.speed == 0.3 and scn.setup.current.on
    assert not get_scenario("uuv-s1").setup.current.on
    with pytest.raises(ConfigError, match="setup.current.speed_std"):
        scenario_from_options("uuv-s1", overrides=["setup.current.speed_std=-1"])


@pytest.mark.parametrize("name", SENSORS)
def test_sensors_variant_runs_every_scheme_to_a_verdict(name):
    base = get_scenario(name)
    assert base.sensors.on and not get_scenario(name.removesuffix("-sensors")).sensors.on
    for scheme in base.schemes:
        scn = scenario_from_options(name, scheme=scheme, duration=max(0.3, 30 * base.dt))
        result = simulate(scn)
        m = compute_metrics(result)
        assert m["verdict"] in ("pass", "fail", "diverged", "unjudged"), (scheme, m["verdict"])
        ts = result.timeseries
        assert np.any(ts["y"][1:] != ts["x"][1:, :ts["y"].shape[1]]), scheme        # measured through the sensors


def test_unknown_sensor_set_names_the_known_ones():
    with pytest.raises(ConfigError, match="imu-mocap"):
        simulate(scenario_from_options("quadrotor-tuned", duration=0.01, overrides=["sensors.set=nope"]))


register_sensor_set("quadrotor", SensorSet("test-imu-walk", "a noise-free IMU whose angle bias walks",
                                           {a: Channel(walk=0.02) for a in ("phi", "theta", "psi")}))


def test_a_noise_free_imu_with_a_bias_walk_drifts_in_a_quadrotor_run():
    """Measured minus true attitude is exactly the bias walk b_k = sum_j 0.02 sqrt(dt) n_j (the run's own draws),
    it drifts to tens of mrad within 2 s, and the closed loop flies differently for it."""
    scn = scenario_from_options("quadrotor-tuned", plant="analytic", duration=2.0,
                                overrides=["sensors.set=test-imu-walk"])
    ts = simulate(scn).timeseries
    clean = simulate(scenario_from_options("quadrotor-tuned", plant="analytic", duration=2.0)).timeseries
    model = SensorModel({a: Channel(walk=0.02) for a in ("phi", "theta", "psi")}, ("x", "y", "z", "phi", "theta",
                        "psi"), scn.dt, scn.n_ticks, rng(scn.seed, "sensors"))
    walk = np.vstack([np.zeros(3), np.cumsum(0.02 * np.sqrt(scn.dt) * model.normals[1:scn.n_ticks, :, 0], axis=0)])
    drift = ts["y"][:, 3:6] - ts["x"][:, 3:6]
    assert np.allclose(drift, walk, rtol=0, atol=1e-12)
    assert np.max(np.abs(drift[-1])) > 0.01
    assert np.array_equal(ts["y"][:, :3], ts["x"][:, :3])
    assert np.max(np.abs(ts["x"][:, 3:6] - clean["x"][:, 3:6])) > 1e-3

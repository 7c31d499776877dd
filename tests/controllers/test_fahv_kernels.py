"""The compiled FAHV scheme and plant against fixtures recorded from the pure-Python code before the port
(tests/fixtures/record_fahv.py): per-tick replay to 1e-9 relative, closed-loop metrics within 2 %."""

import re
from pathlib import Path

import numpy as np
import pytest

from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.runner import simulate
from tests.fixtures.record_fahv import CASES
from tests.replay import RTOL, fixture, replay_scheme, scenario

FIXTURES = np.load(Path(__file__).parents[1] / "fixtures" / "fahv_replay.npz")
CASE = {c[0]: c[1:] for c in CASES}


@pytest.mark.parametrize("label", CASE)
def test_scheme_replays_recorded_ticks(label):
    """The recorded y and r through the compiled scheme give the recorded u and every signal, tick by tick."""
    scn = scenario(*CASE[label])
    replay_scheme(build_case(scn).scheme, fixture(FIXTURES, label), scn.dt)


@pytest.mark.parametrize("label", CASE)
def test_plant_replays_recorded_ticks(label):
    """From each recorded state with the recorded input, one compiled RK4 tick lands on the next recorded state, and
    the output is the recorded measurement less its noise."""
    scn = scenario(*CASE[label])
    case = build_case(scn)
    plant = case.plant
    x, u, y = (FIXTURES[f"{label}/{k}"] for k in ("x", "u", "y"))
    scale = np.abs(x).max(axis=0)
    for k in range(len(x) - 1):
        plant.reset(x[k])
        plant.step(u[k], scn.dt)
        assert np.all(np.abs(plant.state() - x[k + 1]) <= RTOL * scale), k
    if case.noise_std is None:
        plant.reset(x[-1])
        np.testing.assert_array_equal(plant.output(), y[-1])


@pytest.mark.parametrize("label", CASE)
def test_closed_loop_metrics_agree_with_the_pure_python_run(label):
    """Full-length runs: the same outcome; RMSE after the transient (V, h, gamma and alpha estimates) and the time at
    the actuator limits within 2 %; a departure at the same time (within one tick)."""
    res = simulate(scenario(*CASE[label]))
    full = fixture(FIXTURES, label + "/full")
    assert (res.status == "ok") == bool(full["status_ok"]), res.reason
    assert abs(len(res.timeseries["t"]) - int(full["n_ticks"])) <= 1
    extra = res.case.analysis.extra(res.timeseries, res.scenario)
    if res.status == "ok":
        after = extra["after_transient"]
        got = [after[k] for k in ("V_rmse", "h_rmse", "gamma_obs_rmse", "alpha_obs_rmse")]
        np.testing.assert_allclose(got, full["rmse"], rtol=0.02)
    else:
        t_fail = [float(re.search(r"t=([0-9.]+)", str(r)).group(1)) for r in (res.reason, full["reason"])]
        assert abs(t_fail[0] - t_fail[1]) <= 1.01 * res.scenario.dt, (res.reason, full["reason"])
    limit = extra["time_at_limit_s"]
    np.testing.assert_allclose([limit["phi"], limit["delta_e"]], full["time_at_limit_s"], rtol=0.02, atol=0.02)

"""The compiled NSV scheme and plant against fixtures recorded from the pure-Python code before the port
(tests/fixtures/record_nsv.py): per-tick replay to 1e-9 relative, closed-loop metrics within 2 %."""

import re
from pathlib import Path

import numpy as np
import pytest

from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.runner import simulate
from tests.fixtures.record_nsv import CASES, scenario
from tests.replay import RTOL, fixture, replay_scheme

FIXTURES = np.load(Path(__file__).parents[1] / "fixtures" / "nsv_replay.npz")

LABELS = [c[0] for c in CASES]


def _case(label):
    _, name, scheme, overrides = CASES[LABELS.index(label)]
    return name, scheme, overrides


@pytest.mark.parametrize("label", LABELS)
def test_scheme_replays_recorded_ticks(label):
    """The recorded y and r through the compiled scheme give the recorded u and every signal, tick by tick."""
    scn = scenario(*_case(label))
    scheme = build_case(scn).scheme
    replay_scheme(scheme, _fixture(label), scn.dt)


def _fixture(label):
    """The fixture under today's signal names: the moment-form estimate, recorded as M_hat, is the standard d_hat."""
    f = fixture(FIXTURES, label)
    if "sig/M_hat" in f:                 # recorded before the standard signal
        f["sig/d_hat"] = f.pop("sig/M_hat")
    return f


@pytest.mark.parametrize("label", LABELS)
def test_plant_replays_recorded_ticks(label):
    """From each recorded state with the recorded input and disturbance, one compiled RK4 tick lands on the next
    recorded state (the plant time set to the tick's, as in the closed loop)."""
    scn = scenario(*_case(label))
    plant = build_case(scn).plant
    x, u, d = (FIXTURES[f"{label}/{k}"] for k in ("y", "u", "d"))
    scale = np.abs(x).max(axis=0)
    for k in range(len(x) - 1):
        plant.reset(x[k])
        plant.t = k * scn.dt
        plant.step(u[k], scn.dt, d[k])
        assert np.all(np.abs(plant.state() - x[k + 1]) <= RTOL * scale), k


@pytest.mark.parametrize("label", LABELS)
def test_closed_loop_metrics_agree_with_the_pure_python_run(label):
    """Full-length runs: the same outcome; tracking RMSE after the transient and the time in saturation within 2 %;
    a divergence at the same time (within one tick)."""
    res = simulate(scenario(*_case(label)))
    full = {k.split("/full/")[1]: FIXTURES[k] for k in FIXTURES.files if k.startswith(label + "/full/")}
    assert (res.status == "ok") == bool(full["status_ok"]), res.reason
    extra = res.case.analysis.extra(res.timeseries, res.scenario)
    assert abs(len(res.timeseries["t"]) - int(full["n_ticks"])) <= 1
    if res.status == "ok":
        np.testing.assert_allclose(extra["tracking_deg"]["rmse_after_transient"], full["rmse_deg"], rtol=0.02)
    else:
        t_fail = [float(re.search(r"t=([0-9.]+)", str(r)).group(1)) for r in (res.reason, full["reason"])]
        assert abs(t_fail[0] - t_fail[1]) <= 1.01 * res.scenario.dt, (res.reason, full["reason"])
    np.testing.assert_allclose(extra["surfaces"]["time_in_saturation_s"], full["saturated_s"], rtol=0.02,
                               atol=0.02)

"""The compiled quadrotor scheme and plants against fixtures recorded from the numpy scheme and Python plants before
the port (tests/fixtures/record_quadrotor.py): per-tick replay to 1e-9 relative, closed-loop metrics within 2 %."""

import re
from pathlib import Path

import numpy as np
import pytest

from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.runner import simulate
from tests.fixtures.record_quadrotor import CASES, scenario
from tests.replay import RTOL, fixture, replay_scheme

FIXTURES = np.load(Path(__file__).parents[1] / "fixtures" / "quadrotor_replay.npz")
LABELS = [c[0] for c in CASES]
FULL = [c[0] for c in CASES if c[4]]


def _scenario(label, duration=None):
    _, name, plant, overrides, _ = CASES[LABELS.index(label)]
    return scenario(name, plant, overrides, duration)


def _fixture(label):
    """The fixture under today's signal names: the NNDO estimate per channel, recorded as d_hat, is D_hat; the
    standard d_hat is D_hat + actor in the disturbance layout (d_x, ..., d_psi), from the recorded values."""
    f = fixture(FIXTURES, label)
    f.setdefault("x", f["y"])            # noise-free cases store y = x once
    if "sig/D_hat" not in f:             # recorded before the standard signal
        f["sig/D_hat"] = f.pop("sig/d_hat")
        f["sig/d_hat"] = (f["sig/D_hat"] + f["sig/actor"])[:, [4, 5, 3, 0, 1, 2]]
    return f


@pytest.mark.parametrize("label", LABELS)
def test_scheme_replays_recorded_ticks(label):
    """The recorded y and r through the compiled scheme give the recorded u and every signal, tick by tick."""
    scn = _scenario(label)
    replay_scheme(build_case(scn).scheme, _fixture(label), scn.dt)


@pytest.mark.parametrize("label", LABELS)
def test_plant_replays_recorded_ticks(label):
    """From each recorded state with the recorded input and disturbance, one tick of the compiled plant (RK4, or the
    MuJoCo input and state conversions around mj_step) lands on the next recorded state."""
    case = build_case(_scenario(label))
    plant, dt = case.plant, case.scheme.dt
    f = _fixture(label)
    x, u, d = f["x"], f["u"], f["d"]
    scale = np.abs(x).max(axis=0)
    for k in range(len(x) - 1):
        plant.reset(x[k])
        plant.step(u[k], dt, d[k])
        err = np.abs(plant.state() - x[k + 1])
        assert np.all(err <= RTOL * scale), (k, err.max())


@pytest.mark.parametrize("label", FULL)
def test_closed_loop_metrics_agree_with_the_pre_port_run(label):
    """Full-length runs: the same outcome; tracking RMSE after the transient and over the whole run, the NNDO MSEs
    and the event counts per channel within 2 %; a divergence at the same time (within one tick)."""
    res = simulate(_scenario(label))
    full = fixture(FIXTURES, f"{label}/full")
    assert (res.status == "ok") == bool(full["status_ok"]), res.reason
    assert abs(len(res.timeseries["t"]) - int(full["n_ticks"])) <= 1
    m = compute_metrics(res)
    if res.status != "ok":
        t_fail = [float(re.search(r"t=([0-9.]+)", str(r)).group(1)) for r in (res.reason, full["reason"])]
        assert abs(t_fail[0] - t_fail[1]) <= 1.01 * res.scenario.dt, (res.reason, full["reason"])
    else:
        np.testing.assert_allclose(list(m["tracking"]["rmse_after_transient"].values()), full["rmse"], rtol=0.02)
        np.testing.assert_allclose(list(m["estimation"]["mse_after_transient"].values()), full["mse"], rtol=0.02)
    np.testing.assert_allclose(list(m["tracking"]["rmse"].values()), full["rmse_all"], rtol=0.02)
    np.testing.assert_allclose(list(m["events"]["count"].values()), full["events"], rtol=0.02)

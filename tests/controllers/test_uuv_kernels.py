"""The compiled UUV scheme, observer and plants against fixtures recorded from the numpy code and the
Python-stepped MuJoCo plant before the port (tests/fixtures/record_uuv.py): per-tick replay to 1e-9 relative,
closed-loop metrics within 2 % (event counts within 2 %)."""

from pathlib import Path

import numpy as np
import pytest

from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.runner import simulate
from tests.fixtures.record_uuv import CASES, full_metrics, scenario
from tests.replay import RTOL, fixture, replay_scheme

FIXTURES = np.load(Path(__file__).parents[1] / "fixtures" / "uuv_replay.npz")

LABELS = [c[0] for c in CASES]
FULL = [c[0] for c in CASES if c[5]]


def _scn(label, duration=None):
    _, name, plant, scheme, overrides, _ = CASES[LABELS.index(label)]
    return scenario(name, plant, scheme, overrides, duration)


def _fixture(label):
    return fixture(FIXTURES, label)


@pytest.mark.parametrize("label", LABELS)
def test_scheme_replays_recorded_ticks(label):
    """The recorded y and r through the compiled scheme give the recorded u and every signal, tick by tick."""
    scn = _scn(label)
    scheme = build_case(scn).scheme
    replay_scheme(scheme, _fixture(label), scn.dt)


@pytest.mark.parametrize("label", ["s1-mujoco", "s1-fossen-former", "s1-mujoco-sf"])
def test_plants_replay_recorded_states(label):
    """The compiled plants (MuJoCo steps with MuJoCo's C API from compiled code; the twin's RK4) driven by the
    recorded inputs from the recorded initial state land on every recorded state."""
    scn = _scn(label)
    plant = build_case(scn).plant
    f = _fixture(label)
    x, u = f["x"], f["u"]
    scale = np.abs(x).max(axis=0)
    plant.reset(x[0])
    for k in range(len(x) - 1):
        plant.step(u[k], scn.dt)
        assert np.all(np.abs(plant.state() - x[k + 1]) <= RTOL * scale), k


@pytest.mark.parametrize("label", FULL)
def test_closed_loop_metrics_agree_with_the_numpy_run(label):
    """Full-length runs (lean path): the same outcome (a divergence at the same time, same reason); steady position
    MSE and the surge-estimate MSE within 2 %; the event count within 2 % on the twin.

    On the MuJoCo plant the loop amplifies rounding: 1-ulp changes of beta(0) (8 runs per setup) move the event
    count by up to 3.8 % peak to peak and the position MSEs by up to 1.4 %; in the numpy code one such change moved
    the five smaller velocity-estimate MSEs (1e-5 and below, transient-dominated) by up to 41 %. There the event
    count is held to 3 % and those five MSEs to a factor 1.5."""
    res = simulate(_scn(label))
    f = _fixture(label)
    want = {k.split("full/")[1]: f[k] for k in f if k.startswith("full/")}
    got = full_metrics(res)
    twin = res.scenario.plant == "fossen"
    assert bool(got["status_ok"]) == bool(want["status_ok"]), res.reason
    assert abs(int(got["n_ticks"]) - int(want["n_ticks"])) <= 1
    assert abs(int(got["events"]) - int(want["events"])) <= (0.02 if twin else 0.03) * int(want["events"])
    if not want["status_ok"]:
        assert str(got["reason"]) == str(want["reason"])
        return
    np.testing.assert_allclose(got["position_mse"], want["position_mse"], rtol=0.02)
    np.testing.assert_allclose(got["chi2_mse"][0], want["chi2_mse"][0], rtol=0.02, atol=1e-12)
    if twin:
        np.testing.assert_allclose(got["chi2_mse"], want["chi2_mse"], rtol=0.02, atol=1e-12)
    else:
        ratio = got["chi2_mse"][1:] / want["chi2_mse"][1:]
        assert np.all((ratio > 1 / 1.5) & (ratio < 1.5)), ratio

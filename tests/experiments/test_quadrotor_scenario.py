"""Closed loop of the quadrotor scheme on both plants; determinism; divergence guard; events."""

import dataclasses

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides


def _scenario(name="quadrotor-tuned", **changes):
    return dataclasses.replace(get_scenario(name), **changes)


@pytest.fixture(scope="module", params=["mujoco", "analytic"])
def tuned_run(request):
    res = simulate(_scenario(plant=request.param, duration=16.0))
    return res, compute_metrics(res)


def test_closed_loop_meets_the_tracking_bounds(tuned_run):
    res, m = tuned_run
    assert m["status"] == "ok", m["reason"]
    after = m["tracking"]["rmse_after_transient"]
    for axis in ("x", "y", "z"):
        assert after[axis] < 0.05, (axis, after)
    for angle in ("phi", "theta", "psi"):
        assert after[angle] < 0.05, (angle, after)


def test_events_are_sparse_and_never_zeno(tuned_run):
    res, m = tuned_run
    ev = m["events"]
    for ch, count in ev["count"].items():
        assert 0 < count < res.scenario.n_ticks
        assert ev["min_interval_s"][ch] >= res.scenario.dt - 1e-12     # > 0: at most one event per tick
    # The held input changes only at recorded event ticks.
    u, events = res.timeseries["sig/u"], res.timeseries["sig/events"].astype(bool)
    changed = np.any(np.diff(u, axis=0) != 0, axis=0)
    assert changed.all()
    moved = np.diff(u, axis=0) != 0
    assert not np.any(moved & ~events[1:])


def test_nndo_estimation_is_reported_against_ground_truth(tuned_run):
    res, m = tuned_run
    mse = m["estimation"]["mse_after_transient"]
    for ch in ("phi", "theta", "psi", "z", "x", "y"):
        assert np.isfinite(mse[f"D_{ch}"]) and np.isfinite(mse[f"lumped_{ch}"])
    # In the horizontal channels Dhat follows the lumped term of (10) (what (19) estimates: the disturbance plus the
    # attitude-realisation error of U5, U6) much better than the external disturbance alone.
    for ch in ("x", "y"):
        assert mse[f"lumped_{ch}"] < 0.5 * mse[f"D_{ch}"], (ch, mse)
    assert m["paper"]["table2_nndo_mse"]["D_phi"] == 0.0120


def test_same_seed_gives_bit_identical_timeseries():
    scn = apply_overrides(_scenario(plant="mujoco", duration=1.0), ["setup.noise_std=0.001,0.001,0.001,1e-4,1e-4,1e-4"])
    a, b = simulate(scn).timeseries, simulate(scn).timeseries
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    c = simulate(dataclasses.replace(scn, seed=1)).timeseries
    assert not np.array_equal(a["y"], c["y"])


def test_diverging_run_stops_and_keeps_its_data():
    # A plant ten times lighter than the controller's model: the lift overshoots and the vehicle leaves the envelope.
    scn = apply_overrides(_scenario(plant="analytic", duration=20.0), ["plant_params.mass=0.2"])
    res = simulate(scn)
    assert res.status == "diverged"
    assert "diverged at t=" in res.reason and "state" in res.reason
    n = len(res.timeseries["t"])
    assert 10 < n < scn.n_ticks
    assert np.all(np.isfinite(res.timeseries["x"]))
    m = compute_metrics(res)
    assert m["status"] == "diverged" and m["duration_s"] < 20.0


def test_arithmetic_failure_in_the_scheme_counts_as_divergence():
    from mjtestbed.experiments.registry import build_case

    scn = _scenario(plant="analytic", duration=1.0)
    case = build_case(scn)
    step = case.scheme.step

    def failing(t, y, ref):
        if t >= 0.25:
            raise ZeroDivisionError("float division by zero")
        return step(t, y, ref)

    case.scheme.step = failing
    res = simulate(scn, case=case)
    assert res.status == "diverged" and "ZeroDivisionError" in res.reason and "t=0.25" in res.reason
    assert len(res.timeseries["t"]) == 250


def test_paper_gains_violate_their_own_theorem_and_diverge():
    """Finding: Theorem 1 needs 2/sigma - 9 > 0 (eq. (52)), i.e. sigma < 0.222 s; Sec. 4 sets sigma = 0.5, and the
    cascade (attitude as slow as position) diverges on eq. (1)."""
    scn = _scenario("quadrotor", plant="analytic", duration=5.0)
    assert 2 / scn.scheme_params.sigma[0] - 9 < 0
    res = simulate(scn)
    assert res.status == "diverged"


def test_bad_overrides_are_refused():
    scn = _scenario()
    with pytest.raises(ConfigError, match="unknown field 'nope'"):
        apply_overrides(scn, ["scheme_params.nope=1"])
    with pytest.raises(ConfigError, match="gamma1"):
        apply_overrides(scn, ["scheme_params.gamma1=0.001"])
    with pytest.raises(ConfigError, match="setup.initial_position"):
        apply_overrides(scn, ["setup.initial_position=1,2"])
    with pytest.raises(ConfigError, match="dt"):
        dataclasses.replace(scn, dt=-1.0)


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_nndo_and_actor_recover_a_constant_disturbance_on_the_true_plant(plant):
    """Hover at a fixed point under constant d_x = 0.3, d_z = 0.2 m/s^2, d_theta = 0.5 rad/s^2 (cos(0 t) channels):
    once the loop settles, F_i and varsigma_i/sigma_i vanish, so (17)-(19) give Fa_i + Dhat_i -> d_i in the directly
    actuated channels (theta; z through the inverse lift). In x the estimate also carries the attitude-realisation
    error of U5, U6 (the residual tilt error times g), a few hundredths of a m/s^2."""
    scn = apply_overrides(_scenario(plant=plant, duration=12.0), [
        "setup.radius=0", "setup.climb_rate=0", "setup.initial_position=0.2,-0.1,0.3",
        "setup.disturbance_frequency=0,0,0,0,0,0", "setup.disturbance_amplitude=0.3,0,0.2,0,0.5,0"])
    ts = simulate(scn).timeseries
    late = ts["t"] > 10.0
    total = (ts["sig/d_hat"] + ts["sig/actor"])[late].mean(axis=0)   # channels (phi, theta, psi, z, x, y)
    np.testing.assert_allclose(total[[0, 1, 2, 3]], [0.0, 0.5, 0.0, 0.2], atol=0.02)
    np.testing.assert_allclose(total[[4, 5]], [0.3, 0.0], atol=0.06)

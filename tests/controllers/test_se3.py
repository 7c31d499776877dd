"""The geometric SE(3) tracking controller (scheme `se3-geometric`): its attitude error on constructed rotations,
hover and helix tracking on both coupled plants, and bounds that fail when its gains or its attitude error slip."""

import dataclasses
import math

import numpy as np
import pytest

import mjtestbed
from mjtestbed.controllers import se3
from mjtestbed.controllers.se3 import QuadrotorSE3, SE3Gains, attitude_error, attitude_error_function
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import build_case, vehicle
from mjtestbed.experiments.runner import simulate
from mjtestbed.models.rotations import euler_to_matrix, hat

COUPLED = ("mujoco", "analytic")
# The vehicle's practical bound: position RMSE after the transient within 5 cm per axis (its record's `bound`).
BOUND = vehicle("quadrotor").bound.limit
# z climbs at 1/6 m/s against the uncompensated drag a_z = 0.6 N s/m: 0.1 N over k_x = 32 N/m is a 3 mm offset.
BOUND_Z = 0.01


def _rotation(axis, angle):
    """Rodrigues' formula: the rotation by angle (rad) about the unit vector axis."""
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.eye(3) + math.sin(angle) * hat(n) + (1.0 - math.cos(angle)) * hat(n) @ hat(n)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, -2, 0.5)])
@pytest.mark.parametrize("angle", [0.1, 1.0, 2.5, -0.7])
def test_attitude_error_is_sin_of_the_angle_along_the_axis(axis, angle):
    R_d = euler_to_matrix(0.3, -0.2, 1.1)
    R = R_d @ _rotation(axis, angle)
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    np.testing.assert_allclose(attitude_error(R, R_d), math.sin(angle) * n, atol=1e-12)
    assert np.linalg.norm(attitude_error(R, R_d)) == pytest.approx(abs(math.sin(angle)), abs=1e-12)
    assert attitude_error_function(R, R_d) == pytest.approx(1.0 - math.cos(angle), abs=1e-12)


def test_attitude_error_vanishes_at_the_desired_attitude_and_psi_is_two_when_upside_down():
    R_d = euler_to_matrix(-0.4, 0.25, 2.0)
    assert np.all(attitude_error(R_d, R_d) == 0.0) and attitude_error_function(R_d, R_d) == pytest.approx(0.0)
    flipped = R_d @ _rotation((1, 0, 0), math.pi)
    assert attitude_error_function(flipped, R_d) == pytest.approx(2.0)       # the maximum of Psi
    assert np.linalg.norm(attitude_error(flipped, R_d)) == pytest.approx(0.0, abs=1e-12)


def _run(plant, duration, scheme=None, **values):
    scn = mjtestbed.scenario("quadrotor-tuned", scheme="se3-geometric", plant=plant, duration=duration, **values)
    case = build_case(scn)
    if scheme is not None:
        case = dataclasses.replace(case, scheme=scheme(scn))
    return simulate(scn, case=case)


@pytest.mark.parametrize("plant", COUPLED)
def test_hover_holds_from_a_small_offset(plant):
    """Reference fixed at the origin (radius and climb zero), yaw 0.1 rad; start 0.1 m off on every axis and
    0.05 rad off in roll and pitch, under the setup's disturbances. Position loop w_n = 4 rad/s, zeta = 0.7:
    overshoot under 5 %, so the error never grows past the start (0.17 m) by more than 1 cm, and within 4 s the
    error is below 1 cm."""
    res = _run(plant, 5.0, **{"setup.radius": 0.0, "setup.climb_rate": 0.0, "setup.yaw": 0.1,
                              "setup.initial_position": (0.1, -0.1, 0.1), "setup.initial_attitude": (0.05, -0.05, 0)})
    assert res.status == "ok", res.reason
    ts = res.timeseries
    err = np.linalg.norm(ts["x"][:, :3] - ts["r"][:, :3], axis=1)
    assert np.all(ts["r"][:, :3] == 0.0)
    assert err.max() <= err[0] + 0.01, err.max()
    assert err[ts["t"] >= 4.0].max() < 0.01
    assert np.abs(ts["x"][ts["t"] >= 4.0, 5] - 0.1).max() < 0.01        # the heading settles too


def _tracking_rmse(res):
    assert res.status == "ok", res.reason
    rmse = compute_metrics(res)["tracking"]["rmse_after_transient"]
    return np.array([rmse["x"], rmse["y"], rmse["z"]])


@pytest.mark.parametrize("plant", COUPLED)
def test_it_tracks_the_tuned_helix_within_the_vehicle_bound(plant):
    """quadrotor-tuned's helix from its 1 m, 0.5 m, 0.6 rad initial offsets; 12 s, RMSE over t >= 6 s (the
    position loop's 4 rad/s, damping 0.7, settles the initial offsets within about 2 s; the window spans a quarter
    of the helix's 20 s period on each horizontal axis)."""
    rmse = _tracking_rmse(_run(plant, 12.0, transient=6.0))
    assert np.all(rmse[:2] < BOUND) and rmse[2] < BOUND_Z, rmse


def _flipped_attitude_error(R, R_d):
    return -0.5 * se3.vee(R_d.T @ R - R.T @ R_d)


@pytest.mark.parametrize("slip", ["k_x*0.01", "k_R*0.01", "e_R sign"])
def test_the_tracking_bound_fails_when_a_gain_or_the_attitude_error_slips(slip, monkeypatch):
    if slip == "e_R sign":
        monkeypatch.setattr(se3, "attitude_error", _flipped_attitude_error)
        gains = SE3Gains()
    else:
        name = slip.split("*")[0]
        gains = dataclasses.replace(SE3Gains(), **{name: getattr(SE3Gains(), name) * 0.01})
    res = _run("analytic", 8.0, transient=4.0, scheme=lambda scn: QuadrotorSE3(gains, scn.nominal, scn.dt))
    if res.status == "ok":
        rmse = _tracking_rmse(res)
        assert not (np.all(rmse[:2] < BOUND) and rmse[2] < BOUND_Z), rmse
    else:
        assert res.status == "diverged"


def test_the_scheme_is_registered_with_its_source_on_every_quadrotor_scenario():
    for name in ("quadrotor", "quadrotor-tuned", "quadrotor-actuated"):
        assert "se3-geometric" in mjtestbed.scenario(name).schemes
    case = build_case(mjtestbed.scenario("quadrotor", scheme="se3-geometric"))
    assert "Lee, Leok and McClamroch" in case.plugins["scheme"]["source"]
    assert "k_R=8.81" in case.plugins["scheme"]["source"]


def test_the_nominal_model_comes_from_the_nominal_not_the_plant():
    scn = mjtestbed.scenario("quadrotor-tuned", scheme="se3-geometric", **{"plant_params.mass": 2.4,
                                                                          "nominal.mass": 2.2})
    scheme = build_case(scn).scheme
    assert scheme.m == 2.2 and scheme.k_x == pytest.approx(16.0 * 2.2)

"""Ocean current (models.current, Fossen 2021, Sec. 8.3): the Gauss-Markov closed forms, and a torpedo drifting with
a constant current on both plants (hydrodynamics on nu_r = nu - nu_c)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.models.current import CurrentParams, gauss_markov_series
from mjtestbed.models.rotations import euler_to_matrix
from mjtestbed.models.uuv import TorpedoFossen, TorpedoMujoco, UUVParams


def test_gauss_markov_variance_and_correlation_time():
    """Stationary variance sigma^2 and correlation time T (autocorrelation exp(-lag/T)) within 5 %."""
    sigma, T, h, n = 0.2, 5.0, 0.5, 400_000
    x = gauss_markov_series(n, h, sigma, T, np.random.default_rng(1))
    assert abs(x.var() / sigma**2 - 1.0) < 0.05
    for lag in (1, 10):                       # 0.5 s and 5 s
        rho = np.mean(x[:-lag] * x[lag:]) / x.var()
        T_est = -lag * h / math.log(rho)
        assert abs(T_est / T - 1.0) < 0.05, (lag, T_est)


def test_current_series_constant_and_seeded():
    c = CurrentParams(speed=0.5, direction=math.pi / 2)
    s = c.series(4, 0.1, np.random.default_rng(0))
    assert np.allclose(s, [[0.0, 0.5, 0.0]] * 4, atol=1e-15)
    gm = replace(c, speed_std=0.1, direction_std=0.2)
    a, b = (gm.series(50, 0.1, np.random.default_rng(3)) for _ in range(2))
    assert np.array_equal(a, b) and np.ptp(a[:, 0]) > 0.0
    assert not CurrentParams().on and gm.on
    with pytest.raises(ConfigError, match="setup.current.speed_time"):
        CurrentParams(speed_time=0.0)


def _neutral():
    p = UUVParams(timestep=0.001)
    return replace(p, buoyancy=p.weight)


def _drift(plant, vc, x0, seconds=20.0, dt=0.1):
    plant.set_current(np.asarray(vc, dtype=float)[None, :])
    plant.reset(x0)
    for _ in range(int(round(seconds / dt))):
        plant.step(np.zeros(3), dt)
        plant.state()
    return plant.state()


def _nu_r(x, vc):
    return x[6:9] - euler_to_matrix(*x[3:6]).T @ np.asarray(vc)


def test_torpedo_drifts_with_a_constant_current_on_both_plants():
    """Zero thrust, level trim, neutral buoyancy, from rest in a 0.5 m/s current 53 degrees off the bow: the relative
    velocity decays (nu_r -> 0) and the MuJoCo plant and the Fossen twin agree within 1 cm over 20 s."""
    vc = (0.3, 0.4, 0.0)
    xs = [_drift(P(_neutral()), vc, np.zeros(12)) for P in (TorpedoMujoco, TorpedoFossen)]
    assert np.linalg.norm(xs[0][:3] - xs[1][:3]) < 0.01
    for x in xs:
        assert np.linalg.norm(_nu_r(x, vc)) < 0.2 * np.linalg.norm(vc)
        assert np.linalg.norm(x[:2]) > 5.0                       # carried about 6 m downstream


def test_torpedo_moving_with_the_current_stays_with_it():
    """nu_r = 0 at t = 0 (any heading): the torpedo moves with the current, nu_r stays 0 and p(t) = p0 + V_c t."""
    vc = np.array([0.3, -0.4, 0.0])
    x0 = np.zeros(12)
    x0[5] = 0.7
    x0[6:9] = euler_to_matrix(*x0[3:6]).T @ vc
    for P in (TorpedoMujoco, TorpedoFossen):
        x = _drift(P(_neutral()), vc, x0, seconds=5.0)
        assert np.max(np.abs(_nu_r(x, vc))) < 1e-6
        assert np.allclose(x[:3], 5.0 * vc, atol=1e-5)


@pytest.mark.parametrize("kw,tol", [(dict(timestep=0.001), 0.01), (dict(timestep=0.002, integrator="heun"), 0.001)])
def test_plants_agree_in_a_gauss_markov_current(kw, tol):
    """5 N thrust for 20 s in a wandering current (0.5 m/s, speed and direction Gauss-Markov with 5 s correlation
    times, held per 0.1 s tick): the MuJoCo plant lands within tol of the Fossen twin after about 11 m."""
    p = replace(UUVParams(**kw), buoyancy=UUVParams().weight)
    series = CurrentParams(speed=0.5, direction=0.9, speed_std=0.1, direction_std=0.2, speed_time=5.0,
                           direction_time=5.0).series(201, 0.1, np.random.default_rng(0))
    xs = []
    for P in (TorpedoMujoco, TorpedoFossen):
        plant = P(p)
        plant.set_current(series)
        plant.reset(np.zeros(12))
        for _ in range(200):
            plant.step(np.array([5.0, 0.0, 0.0]), 0.1)
            plant.state()
        xs.append(plant.state())
    assert np.linalg.norm(xs[1][:3]) > 10.0
    assert np.linalg.norm(xs[0][:3] - xs[1][:3]) < tol

"""Wind and turbulence against closed forms: the Dryden spectra (Welch), the 1 - cos gust, a quadrotor hovering in a
constant wind on both plants, the FAHV's and NSV's air-relative angles."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize
import scipy.signal

from mjtestbed.errors import ConfigError
from mjtestbed.models import turbulence as T
from mjtestbed.models.quadrotor import QuadrotorAnalytic, QuadrotorMujoco, QuadrotorParams


@pytest.mark.parametrize("axis", T.AXES)
def test_dryden_spectrum_matches_the_analytic_psd(axis):
    """Welch's estimate of the sampled filter output, averaged in 8 log bands over a decade around the corner
    frequency V/L, is within 10 % of the analytic Dryden PSD; the variance is sigma^2 within 3 %."""
    sigma, L, V, h = 1.5, 20.0, 20.0, 0.1
    y = T.dryden_series(axis, sigma, L, V, h, 2**19, np.random.default_rng(3))
    f, p = scipy.signal.welch(y, fs=1 / h, nperseg=2048)
    om = 2 * np.pi * f
    ref = T.psd(axis, om, sigma, L, V) * 2 * np.pi          # per rad/s -> per Hz
    edges = np.geomspace(0.3 * V / L, 3 * V / L, 9)
    for lo, hi in zip(edges[:-1], edges[1:]):
        band = (om >= lo) & (om < hi)
        assert band.sum() >= 3
        assert p[band].mean() == pytest.approx(ref[band].mean(), rel=0.10), (axis, lo)
    assert y.var() == pytest.approx(sigma**2, rel=0.03)


def test_dryden_parameters_low_and_high_altitude():
    w = T.WindParams(w20=10.0)
    s, L = T.dryden_parameters(w, 100 * T.FT)
    k = 0.177 + 0.000823 * 100
    assert s[2] == pytest.approx(1.0) and s[0] == pytest.approx(1.0 / k**0.4) and s[1] == s[0]
    assert L[2] == pytest.approx(100 * T.FT) and L[0] == pytest.approx(100 / k**1.2 * T.FT)
    hi = T.WindParams(exceedance=1e-3)
    s, L = T.dryden_parameters(hi, 15000 * T.FT)
    assert np.allclose(s, 8.0 * T.FT) and np.allclose(L, 1750 * T.FT)
    s, _ = T.dryden_parameters(hi, 100000 * T.FT)          # above the table: its 80 000 ft value
    assert np.allclose(s, 0.0)
    s, _ = T.dryden_parameters(T.WindParams(exceedance=1e-5), 100000 * T.FT)
    assert np.allclose(s, 5.1 * T.FT)
    with pytest.raises(ConfigError, match="exceedance"):
        T.WindParams(exceedance=0.3)


@pytest.mark.parametrize("shape", ["ramp", "bump"])
def test_gust_is_one_minus_cosine(shape):
    g = T.GustParams(amplitude=(1.0, -2.0, 3.0), start=0.5, length=0.8, shape=shape)
    w = T.wind_series(T.WindParams(gust=g), 400, 0.005, 1.0, 10.0, np.random.default_rng(0))
    t = 0.005 * np.arange(400)
    tau = t - 0.5
    period = 0.8 if shape == "bump" else 1.6
    shape_ = np.where(tau < 0, 0.0, np.where(tau <= 0.8, 0.5 * (1 - np.cos(2 * np.pi * tau / period)),
                                             0.0 if shape == "bump" else 1.0))
    np.testing.assert_array_equal(w, shape_[:, None] * np.array([1.0, -2.0, 3.0]))


def _tilt_equilibrium(p: QuadrotorParams, wind: float) -> float:
    """Pitch (rad) at which thrust, rotor and body drag (aero_force) balance the weight at rest in a wind along +x."""
    kd, kz = p.rotor_drag
    cx, _, cz = p.body_drag

    def residual(z):
        th, T_ = z
        bx, bz = -wind * math.cos(th), -wind * math.sin(th)
        om = 4 * math.sqrt(T_ / 4 / p.thrust_coefficient)
        fx, fz = -(om * kd + wind * cx) * bx, -(om * kz + wind * cz) * bz + T_
        return [math.cos(th) * fx + math.sin(th) * fz, -math.sin(th) * fx + math.cos(th) * fz - p.mass * p.gravity]

    return float(scipy.optimize.fsolve(residual, [0.0, p.mass * p.gravity], xtol=1e-13)[0])


@pytest.mark.parametrize("plant_cls", [QuadrotorAnalytic, QuadrotorMujoco])
def test_quadrotor_hovering_in_constant_wind_settles_at_the_drag_tilt(plant_cls):
    p = QuadrotorParams()
    wind = 6.0
    plant = plant_cls(p)
    plant.set_wind(np.array([[wind, 0.0, 0.0]]))          # one row, held beyond
    plant.reset()
    m, g, L, (ix, iy, iz) = p.mass, p.gravity, p.arm, p.inertia
    dt = 0.01
    for _ in range(1500):
        x = plant.state()
        ax = -2.0 * x[0] - 3.0 * x[6]
        ay = -2.0 * x[1] - 3.0 * x[7]
        az = -2.0 * x[2] - 3.0 * x[8]
        th_d, ph_d = math.atan2(ax, g + az), math.atan2(-ay, g + az)
        ul = m * (g + az) / (math.cos(x[3]) * math.cos(x[4]))
        kp, kd = 100.0, 20.0
        u = [ul, ix / L * (kp * (ph_d - x[3]) - kd * x[9]), iy / L * (kp * (th_d - x[4]) - kd * x[10]),
             iz / L * (-kp * x[5] - kd * x[11])]
        plant.step(u, dt)
    x = plant.state()
    assert np.abs(x[6:12]).max() < 1e-3
    want = _tilt_equilibrium(p, wind)
    assert want < -0.05
    assert x[4] == pytest.approx(want, rel=0.01)
    assert abs(x[3]) < 1e-6


def test_vertical_gust_changes_the_fahv_angle_of_attack_by_w_over_v():
    """At the first instant of a gust the air-relative angle of attack is alpha - w_g/V (w_g body z, down: an
    updraft raises it) to second order, and the forces are those at that angle, turned onto the flight path."""
    from mjtestbed.models import fahv_kernels as FK
    from mjtestbed.models.fahv import FahvPlant, table1_state

    plant = FahvPlant()
    x = table1_state()
    V, alpha = x[0], x[3]
    wg = -30.0                                                # ft/s, an updraft
    Va, aa = plant.air_data(x, [0.0, 0.0, wg])
    assert aa - alpha == pytest.approx(-wg * math.cos(alpha) / V, rel=1e-3)
    assert aa - alpha == pytest.approx(-wg / V, rel=2e-3)
    u = [0.2, 0.1]
    still, gust = plant.derivative(x, u), plant.derivative(x, u, [0.0, 0.0, wg])
    f = np.zeros(8)
    FK.forces(plant.kp, Va, x[1], aa, u[0], u[1], x[5], x[7], x[9], f)
    d = aa - alpha
    lift = f[1] * math.cos(d) + f[2] * math.sin(d)
    p = plant.params
    gdot = (lift + f[3] * math.sin(alpha)) / (p.mass * V) - p.g * math.cos(x[2]) / V
    assert gust[2] == pytest.approx(gdot, rel=1e-12) and gust[2] > still[2]


def test_nsv_air_angles_in_a_gust():
    """Body-axis gusts change the NSV's air-relative alpha by -w/V and beta by -v/V (first order);
    the airspeed is the norm of the relative velocity."""
    from mjtestbed.models.nsv import NSVPlant

    plant = NSVPlant()
    V = plant.params.velocity
    x = np.array([0.04, 0.0, 0.0, 0.0, 0.0, 0.0])
    va, a, b = plant.air_data(x, [0.0, -20.0, -30.0])
    assert a - x[0] == pytest.approx(30.0 * math.cos(x[0]) / V, rel=1e-3)
    assert b == pytest.approx(20.0 / V, rel=1e-3)
    assert va == pytest.approx(math.sqrt(V**2 + 20.0**2 + 30.0**2 + 2 * 30.0 * V * math.sin(x[0])), rel=1e-9)

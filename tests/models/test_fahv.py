"""FAHV plant: trim equilibrium, rigid curve-fit forces, flexible modes, refusals (units ft, slug, lbf, rad)."""

import dataclasses
import math

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.models.fahv import (
    FahvPlant,
    atmosphere,
    calibrate_modal_loads,
    parker_rigid_forces,
    table1_state,
    trim,
)
from mjtestbed.models.fahv_params import TABLE1_ETA, FahvParams, n_aero_entries, perturbed

V0, H0 = 7846.4, 85000.0


def test_spec_states_units_at_the_boundary():
    spec = FahvPlant().spec
    assert spec.state_names[:5] == ("V", "h", "gamma", "alpha", "q")
    assert spec.state_units[:5] == ("ft/s", "ft", "rad", "rad", "rad/s")
    assert spec.output_names == ("V", "h", "q") and spec.output_units == ("ft/s", "ft", "rad/s")
    assert spec.input_names == ("phi", "delta_e") and spec.input_units == ("-", "rad")


@pytest.mark.parametrize("flexible", [True, False])
def test_trim_is_an_equilibrium(flexible):
    p = FahvParams(flexible=flexible)
    tr = trim(V0, H0, p)
    d = FahvPlant(p).derivative(tr.x, tr.u)
    assert np.max(np.abs(d)) < 1e-8, d
    # and it stays put when integrated (1 s; the short-period mode is unstable, so drift grows from ~1e-15)
    plant = FahvPlant(p)
    plant.reset(tr.x)
    for _ in range(100):
        plant.step(tr.u, 0.01)
    assert np.max(np.abs(plant.state() - tr.x)[2:5]) < 1e-9
    assert abs(plant.state()[0] - V0) < 1e-6 and abs(plant.state()[1] - H0) < 1e-6


def test_trim_modal_equilibrium_matches_table1():
    """The stored n_i are the calibration's output: the trim reproduces TP Table 1's eta."""
    tr = trim(V0, H0)
    assert np.allclose(tr.eta, TABLE1_ETA, rtol=1e-5, atol=1e-7)
    n = calibrate_modal_loads()
    assert np.allclose(n, FahvParams().modal_load_per_CL, rtol=1e-5)


def test_trim_report_and_rigid_cfm_trim_matches_reference_sheet():
    tr = trim(V0, H0)
    # the trim is within the admissible inputs and near the paper's regime (paper alpha = 0.021 rad; see docs)
    lo, hi = FahvParams().phi_limits
    assert lo < tr.phi < hi and abs(tr.delta_e) < FahvParams().de_limit
    assert 0.0 < tr.alpha < 0.1
    # rigid CFM (no canard, no flexibility): RS §8 table 3 gives alpha = 1.554 deg, delta_e = 12.33 deg at 7846.4
    rig = trim(V0, H0, FahvParams(flexible=False, k_ec=0.0))
    assert math.degrees(rig.alpha) == pytest.approx(1.554, abs=0.002)
    assert math.degrees(rig.delta_e) == pytest.approx(12.33, abs=0.01)


def test_rigid_only_model_reproduces_curve_fit_forces_at_reference_point():
    """At Parker's operating point (qbar = 2000 psf, RS §7) the q̄S thrust form equals Parker's dimensional form,
    and L, D, T, M equal RS §8's numbers (8755, 1560, 1665 lbf/ft; M = +9.6e3 lbf ft/ft)."""
    p = FahvParams(flexible=False, k_ec=0.0)
    V, a, phi, de = 7702.0808, math.radians(1.5153), 0.2514, math.radians(11.4635)
    x = np.zeros(11)
    x[0], x[1], x[3] = V, H0, a
    f = FahvPlant(p).forces(x, [phi, de])
    assert f.qbar == pytest.approx(2000.0, rel=1e-5)
    L, D, T, M = parker_rigid_forces(V, H0, a, phi, de, p)
    assert (f.L, f.D, f.T, f.M) == pytest.approx((L, D, T, M), rel=1e-5)
    assert (f.L, f.D, f.T) == pytest.approx((8755, 1560, 1665), abs=1.0)
    assert f.M == pytest.approx(9.6e3, abs=60.0)
    assert f.T * math.cos(a) - f.D == pytest.approx(104.5, abs=0.5)
    # and eq. (1) from these forces
    d = FahvPlant(p).derivative(x, [phi, de])
    assert d[0] == pytest.approx((f.T * math.cos(a) - f.D) / 300.0, rel=1e-9)
    assert d[4] == pytest.approx(f.M / 5e5, rel=1e-9)


def test_rigid_only_freezes_flexible_states():
    p = FahvParams(flexible=False)
    tr = trim(V0, H0, p)
    x0 = tr.x.copy()
    x0[5::2] = TABLE1_ETA
    x0[6] = 0.3
    f_with = FahvPlant(p).forces(x0, tr.u)
    f_without = FahvPlant(p).forces(tr.x, tr.u)
    assert f_with == f_without
    plant = FahvPlant(p)
    plant.reset(x0)
    plant.step(tr.u, 0.1)
    assert np.array_equal(plant.state()[5:], x0[5:])


@pytest.mark.parametrize("mode", [0, 1, 2])
def test_flexible_modes_oscillate_at_their_frequency_and_decay_at_their_damping(mode):
    """With the eta couplings into the rigid forces switched off, a displaced mode about the trim is the damped
    oscillator of eq. (6): frequency omega sqrt(1 - zeta^2) and log decrement 2 pi zeta / sqrt(1 - zeta^2)."""
    p = FahvParams(CL_eta=(0, 0, 0), CD_eta=(0, 0, 0), CM_eta=(0, 0, 0), CT_eta=(0, 0, 0), timestep=0.0005)
    tr = trim(V0, H0, p)
    w, z = p.omega[mode], p.zeta[mode]
    wd = w * math.sqrt(1 - z * z)
    x0 = tr.x.copy()
    x0[5 + 2 * mode] += 0.05
    plant = FahvPlant(p)
    plant.reset(x0)
    dt = 0.0005
    n = int(round(8 * 2 * math.pi / wd / dt))
    dev = np.empty(n)
    for k in range(n):
        dev[k] = plant.state()[5 + 2 * mode] - tr.x[5 + 2 * mode]
        plant.step(tr.u, dt)
    t = np.arange(n) * dt
    # zero crossings (interpolated) -> damped period
    s = np.sign(dev)
    idx = np.where(s[:-1] * s[1:] < 0)[0]
    tz = t[idx] - dev[idx] * dt / (dev[idx + 1] - dev[idx])
    period = 2 * np.mean(np.diff(tz))
    assert 2 * math.pi / period == pytest.approx(wd, rel=2e-3)
    # peaks -> logarithmic decrement
    pk = [np.max(dev[(t >= 2 * math.pi / wd * j) & (t < 2 * math.pi / wd * (j + 1))]) for j in range(7)]
    delta = np.mean(np.log(np.array(pk[:-1]) / np.array(pk[1:])))
    zeta_est = delta / math.sqrt(4 * math.pi**2 + delta**2)
    assert zeta_est == pytest.approx(z, rel=0.03)


def test_pose_is_earth_fixed_z_up_and_pitches_nose_up():
    plant = FahvPlant()
    x = table1_state()
    x[2] = 0.05
    plant.reset(x)
    pos, quat = plant.pose()
    assert np.allclose(pos, 0.0)
    w, qx, qy, qz = quat
    # body x axis in the world: R[:, 0]; its z component is sin(theta) > 0 for nose-up theta = gamma + alpha
    bx_z = 2 * (qx * qz - w * qy)
    assert bx_z == pytest.approx(math.sin(0.05 + 0.021), rel=1e-9)
    tr = trim(V0, H0)
    plant.reset(tr.x)
    plant.step(tr.u, 1.0)
    pos, _ = plant.pose()
    assert pos[0] == pytest.approx(V0 * 1e-3, rel=1e-6) and abs(pos[2]) < 1e-6


def test_bad_inputs_are_refused():
    p = FahvParams()
    with pytest.raises(ConfigError, match="altitude"):
        atmosphere(30000.0)
    with pytest.raises(ConfigError, match="altitude"):
        atmosphere(float("nan"))
    with pytest.raises(ConfigError, match="altitude"):
        trim(V0, 160000.0)
    with pytest.raises(ConfigError, match="trim V"):
        trim(-1.0, H0)
    plant = FahvPlant(p)
    x = table1_state()
    x[1] = 200000.0
    with pytest.raises(ConfigError, match="outside the atmosphere"):
        plant.reset(x)
    x[1] = float("nan")
    with pytest.raises(ConfigError, match="finite"):
        plant.reset(x)
    plant.reset()
    with pytest.raises(ConfigError, match="finite"):
        plant.step([float("nan"), 0.0], 0.01)
    with pytest.raises(ConfigError, match="finite"):
        plant.step([0.3, float("inf")], 0.01)
    with pytest.raises(ConfigError, match="multiple"):
        plant.step([0.3, 0.2], 0.0123)
    with pytest.raises(ConfigError, match="plant_params.mass"):
        FahvParams(mass=-1.0)
    with pytest.raises(ConfigError, match="phi_limits"):
        FahvParams(phi_limits=(1.0, 0.5))


def test_leaving_the_atmosphere_range_makes_the_state_nonfinite():
    p = FahvParams(h_min=84990.0)
    plant = FahvPlant(p)
    tr = trim(V0, H0)
    x = tr.x.copy()
    x[2] = -0.01       # descending at ~78 ft/s
    plant.reset(x)
    for _ in range(50):
        plant.step(tr.u, 0.01)
    assert math.isnan(plant.state()[1])


def test_inputs_saturate_to_actuator_limits():
    p = FahvParams()
    plant = FahvPlant(p)
    assert plant.saturate(np.array([5.0, -1.0])) == (p.phi_limits[1], -p.de_limit)
    assert plant.saturate(np.array([-1.0, 1.0])) == (p.phi_limits[0], p.de_limit)


def test_perturbed_scales_every_aerodynamic_coefficient_entry_by_its_own_delta():
    """Delta_i = 0.01 (i + 1): every scalar entry (the three entries of each eta vector included) gets its own."""
    from mjtestbed.models.fahv_params import AERO_FIELDS

    p = FahvParams()
    n = n_aero_entries()
    assert n == 36                      # 28 coefficients, four of them 3-vectors (CL_eta, CD_eta, CM_eta, CT_eta)
    d = 0.01 * np.arange(1, n + 1)
    q = perturbed(p, d)
    k = 0
    for name in AERO_FIELDS:
        nominal, new = getattr(p, name), getattr(q, name)
        if isinstance(nominal, tuple):
            assert new == pytest.approx(tuple(c * (1 + d[k + i]) for i, c in enumerate(nominal)), rel=1e-14), name
            k += len(nominal)
        else:
            assert new == pytest.approx(nominal * (1 + d[k]), rel=1e-14), name
            k += 1
    assert k == n
    # pinned positions: CL_alpha first, CL_eta entries 5..7, CT_eta the last three
    assert q.CL_alpha == pytest.approx(1.01 * p.CL_alpha)
    assert q.CL_eta == pytest.approx((1.05 * p.CL_eta[0], 1.06 * p.CL_eta[1], 1.07 * p.CL_eta[2]))
    assert q.CT_eta == pytest.approx((1.34 * p.CT_eta[0], 1.35 * p.CT_eta[1], 1.36 * p.CT_eta[2]))
    assert q.kec == pytest.approx(p.kec) and q.mass == p.mass and q.omega == p.omega
    with pytest.raises(ConfigError):
        perturbed(p, [0.1])
    assert dataclasses.replace(p) == p


def test_hdot_sensor_output_is_eq2_and_extends_the_spec():
    """measure_hdot adds hdot = V sin(gamma) (eq. (2)) as a fourth output; without it the output stays [V, h, q]."""
    x = table1_state()
    x[2] = 0.01
    plant = FahvPlant(measure_hdot=True)
    plant.reset(x)
    assert plant.spec.output_names == ("V", "h", "q", "hdot") and plant.spec.output_units[-1] == "ft/s"
    y = plant.output()
    assert y.shape == (4,) and y[3] == pytest.approx(V0 * math.sin(0.01), rel=1e-12)
    assert y[3] == pytest.approx(plant.derivative(x, [0.2, 0.1])[1], rel=1e-12)
    bare = FahvPlant()
    bare.reset(x)
    assert bare.output().shape == (3,)

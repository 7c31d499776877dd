"""NSV schemes `fuzzy-ado-tsm` and `tsm`: gains validation, allocation, symmetry (sign-preserving powers),
closed-loop tracking bound, finite-time reaching of the sliding variables, determinism, what the observers buy."""

from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.controllers.nsv_tsm import NSVGains, NSVTerminalSliding
from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.models.nsv import DEG, NSVModel, NSVParams, NSVPlant

# Stated closed-loop bound (docs/assumptions/nsv.md, "What must hold"): after the 5 s transient of nsv-nominal,
# |alpha - alpha_c| <= 0.1 deg, |beta - beta_c| <= 0.05 deg, |mu - mu_c| <= 0.5 deg.
BOUND_DEG = np.array([0.1, 0.05, 0.5])


@pytest.mark.parametrize("kwargs", [dict(q1=2), dict(p1=3, q1=5), dict(tau=9, delta=7), dict(c1=-1.0),
                                    dict(zeta2=0.0), dict(delta_limit_deg=25.0), dict(slow_basis_span=(0.1, 0.0, 1.0)),
                                    dict(theta_rate=-1.0), dict(fuzzy_sets=1)])
def test_gains_refuse_bad_values(kwargs):
    with pytest.raises(ConfigError, match="scheme_params"):
        NSVGains(**kwargs)


def test_control_jacobian_matches_finite_differences():
    m = NSVModel(NSVParams())
    for a in (1.0, 3.0, 6.0):
        x = np.array([a * DEG, 0, 0, 0, 0, 0])
        jac = m.control_jacobian(x[0], np.zeros((3, 3)))
        m0 = m.forces_moments(x, np.zeros(3))[3:].copy()
        for j in range(3):
            dl = np.zeros(3)
            dl[j] = 1e-7
            fd = (m.forces_moments(x, dl)[3:] - m0) / 1e-7
            np.testing.assert_allclose(jac[:, j], fd, rtol=1e-4, atol=1e-3 * np.abs(jac).max())


def test_controller_terms_match_direct_model_evaluation():
    """The scheme's batched evaluation equals the model's direct forces/moments and Jacobian."""
    m = NSVModel(NSVParams(aero_scale=(0.9, 1.1, 1.2, 0.8, 1.3, 0.7)))
    rng = np.random.default_rng(2)
    for _ in range(10):
        x = np.r_[rng.uniform(0, 8) * DEG, rng.uniform(-3, 3, 2) * DEG, rng.uniform(-0.3, 0.3, 3)]
        dl = rng.uniform(-20, 20, 3) * DEG
        fm_prev, m0, rows = m.controller_terms(x.tolist(), dl.tolist())
        np.testing.assert_allclose(fm_prev, m.forces_moments(x, dl), rtol=1e-12, atol=1e-6)
        np.testing.assert_allclose(m0, m.forces_moments(x, np.zeros(3))[3:], rtol=1e-12, atol=1e-6)
        np.testing.assert_allclose(rows, m.control_jacobian(x[0], np.zeros((3, 3))), rtol=1e-10, atol=1e-3)


def _mirror_x(x):
    return np.array([x[0], -x[1], -x[2], -x[3], x[4], -x[5]])


def _mirror_ref(r):
    s = np.array([1, -1, -1, 1, -1, -1, 1, -1, -1.0])
    return r * s


@pytest.mark.parametrize("compensate", [True, False])
def test_lateral_mirror_symmetry(compensate):
    """Mirroring beta, mu, p, r (and the references) swaps the elevons and flips the rudder. The sign-preserving
    fractional powers are what make the lateral channels odd functions; |x|^(q/p) without the sign would break it
    by far more than the tolerance. The plant itself is mirror-symmetric only up to the rudder-drag fit's linear
    term (C_D,dr = ... - 1.83e-6 d, K05), a pitch moment of a few hundred N m: hence atol 2e-3 rad, not 1e-12."""
    par = NSVParams()
    plants = [NSVPlant(par), NSVPlant(par)]
    schemes = [NSVTerminalSliding(NSVGains(), 0.01, par, compensate=compensate) for _ in range(2)]
    x0 = np.array([2.0 * DEG, 0.5 * DEG, 3.0 * DEG, 0.01, 0.0, -0.02])
    ref = np.array([2.6 * DEG, 0.0, 1.0 * DEG, 0.0, 0.0, 0.0, 2.6 * DEG, 0.0, 1.0 * DEG])
    plants[0].reset(x0)
    plants[1].reset(_mirror_x(x0))
    schemes[0].reset(0.0, plants[0].output())
    schemes[1].reset(0.0, plants[1].output())
    for k in range(300):
        u0 = schemes[0].step(k * 0.01, plants[0].output(), ref)
        u1 = schemes[1].step(k * 0.01, plants[1].output(), _mirror_ref(ref))
        np.testing.assert_allclose(u1, [u0[1], u0[0], -u0[2]], atol=2e-3)
        plants[0].step(u0, 0.01)
        plants[1].step(u1, 0.01)
    np.testing.assert_allclose(plants[1].state(), _mirror_x(plants[0].state()), atol=1e-4)


def test_allocation_saturates_and_flags():
    par = NSVParams()
    sch = NSVTerminalSliding(NSVGains(), 0.01, par)
    y = np.array([2.0 * DEG, 3.0 * DEG, 10 * DEG, 0.5, 0.0, 0.5])      # far off: huge moment demand
    sch.reset(0.0, y)
    u = sch.step(0.0, y, np.array([2.6 * DEG, 0, 0, 0, 0, 0, 2.6 * DEG, 0, 0]))
    assert np.all(np.abs(u) <= 20 * DEG + 1e-15)
    assert sch.signals()["saturated"].any()


def _nominal(scheme, duration=12.0):
    return replace(get_scenario("nsv-nominal"), scheme=scheme, duration=duration)


@pytest.mark.parametrize("scheme", ["fuzzy-ado-tsm", "tsm"])
def test_closed_loop_tracks_within_bound_and_sliding_variables_reach(scheme):
    scn = _nominal(scheme)
    res = simulate(scn)
    assert res.status == "ok", res.reason
    ts = res.timeseries
    after = ts["t"] >= scn.transient
    err = np.abs(ts["x"][after, :3] - ts["r"][after, :3]) / DEG
    assert np.all(err.max(axis=0) <= BOUND_DEG), err.max(axis=0)
    extra = res.case.analysis.extra(ts, scn)["sliding"]
    for reach, bound in zip(extra["t_reach_slow_s"], extra["t_r_bound_slow_s"]):
        assert reach is not None and reach <= bound
    for reach, bound in zip(extra["t_reach_fast_s"], extra["t_r_bound_fast_s"]):
        assert reach is not None and reach <= bound


def test_determinism_bit_identical():
    a = simulate(_nominal("fuzzy-ado-tsm", 3.0)).timeseries
    b = simulate(_nominal("fuzzy-ado-tsm", 3.0)).timeseries
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.slow
def test_observers_improve_tracking_under_perturbation():
    """nsv-perturbed-tuned (anti-windup variant): with the observers' compensation the attitude RMSE after the
    transient is lower than with the bare terminal sliding-mode laws."""
    rmse = {}
    for scheme in ("fuzzy-ado-tsm", "tsm"):
        scn = replace(get_scenario("nsv-perturbed-tuned"), scheme=scheme)
        res = simulate(scn)
        assert res.status == "ok", res.reason
        ts = res.timeseries
        after = ts["t"] >= scn.transient
        rmse[scheme] = np.sqrt(np.mean((ts["x"][after, :3] - ts["r"][after, :3]) ** 2, axis=0))
    assert np.all(rmse["fuzzy-ado-tsm"] < rmse["tsm"]), rmse

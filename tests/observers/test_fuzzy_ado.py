"""Fuzzy basis, sign-preserving powers, Lemma 1's finite-time bound, and the slow/fast adaptive disturbance
observers of the NSV paper on known disturbances (synthetic systems and the true NSV plant)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenarios.nsv import true_lumped
from mjtestbed.models.nsv import DEG, NSVModel
from mjtestbed.observers.fuzzy_ado import (FastADO, SlowADO, check_odd_ratio, lemma1_time, sig_pow,
                                           theorem2_time)
from mjtestbed.observers.fuzzy_basis import GaussianFuzzyBasis, grid_basis


def test_sig_pow_is_sign_preserving_odd_root():
    x = np.array([-8.0, -1.0, 0.0, 1.0, 8.0])
    np.testing.assert_allclose(sig_pow(x, 1, 3), [-2.0, -1.0, 0.0, 1.0, 2.0])
    out = np.empty(5)
    sig_pow(x, 3, 5, out=out)
    np.testing.assert_allclose(out, np.sign(x) * np.abs(x) ** 0.6)
    assert np.all(np.isfinite(out))


@pytest.mark.parametrize("num, den", [(2, 5), (3, 4), (5, 3), (0, 3), (-1, 3)])
def test_odd_ratio_refused(num, den):
    with pytest.raises(ConfigError, match="odd"):
        check_odd_ratio("x", "q/p", num, den)


def test_fuzzy_basis_partition_of_unity_and_norm():
    b = grid_basis((0.1, 0.05, 0.3), 3)
    rng = np.random.default_rng(0)
    for _ in range(10):
        x = rng.normal(size=3) * 0.2
        xi = b.evaluate(x).copy()
        assert xi.shape == (27,)
        assert xi.sum() == pytest.approx(1.0)
        assert np.all(xi > 0)
        assert b.norm(x) == pytest.approx(np.linalg.norm(xi))
        mu = np.exp(-(b.centres - x[:, None]) ** 2 * b.inv_2w2[:, None])
        mu /= mu.sum(axis=1, keepdims=True)
        np.testing.assert_allclose(xi, np.kron(np.kron(mu[0], mu[1]), mu[2]), rtol=1e-12)   # rule-grid order
        b5 = grid_basis((0.1, 0.05, 0.3), 5)
        assert b5.norm(x) == pytest.approx(np.linalg.norm(b5.evaluate(x)))
    # far outside the grid the basis stays finite and normalised
    assert b.evaluate(np.array([1e3, -1e3, 50.0])).sum() == pytest.approx(1.0)
    with pytest.raises(ConfigError):
        GaussianFuzzyBasis(np.zeros((2, 3)), np.array([1.0, -1.0]))


def _integrate_lemma(h0, a, b, q, p, extra=0.0, max_step=1e-3):
    """Integrate h' = -(a + extra) h - b sig(h)^(q/p) with RK4, step min(max_step, 0.02 |h / h'|) (the right-hand
    side is not Lipschitz at 0), until |h| <= 1e-40 |h0| (the time left from there is below 1e-3 s for these
    constants); returns that time."""
    f = lambda h: -(a + extra) * h - b * math.copysign(abs(h) ** (q / p), h)  # noqa: E731
    t, h, tol = 0.0, h0, 1e-40 * abs(h0)
    while abs(h) > tol and h * h0 > 0:
        k1 = f(h)
        step = min(max_step, 0.02 * abs(h / k1))
        k2 = f(h + 0.5 * step * k1)
        k3 = f(h + 0.5 * step * k2)
        k4 = f(h + step * k3)
        h = h + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += step
        if t > 100:
            return math.inf
    return t


@pytest.mark.parametrize("h0, a, b, q, p", [(1.0, 2.0, 0.5, 3, 5), (0.3, 1.0, 1.0, 1, 3), (-2.0, 0.5, 0.2, 7, 9),
                                          (0.05, 10.0, 0.2, 3, 5)])
def test_lemma1_bound_is_tight_for_equality_and_holds_for_inequality(h0, a, b, q, p):
    t_r = lemma1_time(abs(h0), a, b, q, p)
    # equality case: the solution reaches zero exactly at t_r (closed form, eq. (21))
    assert _integrate_lemma(h0, a, b, q, p) == pytest.approx(t_r, rel=2e-3)
    # strict inequality (an extra decay term): zero is reached before t_r
    assert _integrate_lemma(h0, a, b, q, p, extra=0.5) < t_r


def test_theorem2_time_is_lemma1_with_its_constants():
    v0, zeta1, pm = 0.02, 2.0, 0.01
    assert theorem2_time(v0, zeta1, pm) == pytest.approx(lemma1_time(v0, 2 * zeta1, math.sqrt(2) * pm, 1, 2))


def _drive(observer, disturbance, known_fn, x0, dt=0.01, t_end=8.0, substeps=20):
    """True system x' = known_fn(x) + D(t) (fine RK4), observer fed x_k and known_fn(x_k) each tick."""
    x = np.array(x0, dtype=float)
    observer.reset(x)
    n = int(round(t_end / dt))
    est, truth, err = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    h = dt / substeps
    for k in range(n):
        t = k * dt
        est[k] = observer.measure(x, x)
        truth[k] = disturbance(t)
        err[k] = np.linalg.norm(observer.varpi)
        observer.integrate(dt, known_fn(x))
        for i in range(substeps):
            ti = t + i * h
            f = lambda tt, xx: known_fn(xx) + disturbance(tt)  # noqa: E731
            k1 = f(ti, x)
            k2 = f(ti + h / 2, x + h / 2 * k1)
            k3 = f(ti + h / 2, x + h / 2 * k2)
            k4 = f(ti + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return est, truth, err


def test_fast_observer_converges_on_known_disturbance_and_respects_theorem3_bound():
    d = lambda t: np.array([0.1 * math.sin(t), 0.05, -0.08 * math.cos(2 * t)])  # noqa: E731  rad/s^2
    known = lambda w: -0.5 * w + np.array([0.0, 0.02, 0.0])  # noqa: E731
    obs = FastADO(grid_basis((0.3, 0.1, 0.1)), alpha=1.0, beta=0.1, tau=7, delta=9, r1=9e-3, r2=2e-3, w1=1.0,
                  w2=1.0, k1=1.0, k2=1.0, lambda0=0.3, rho0=0.1)
    est, truth, err = _drive(obs, d, known, [0.05, -0.02, 0.0])
    after = slice(200, None)                                     # t >= 2 s
    rms_err = np.sqrt(np.mean((est[after] - truth[after]) ** 2, axis=0))
    rms_d = np.sqrt(np.mean(truth[after] ** 2, axis=0))
    assert np.all(rms_err < 0.15 * rms_d), (rms_err, rms_d)
    # Theorem 3's ultimate bound with theta = theta* = 0 (rho = 0) and lambda = lambda0 >= sup ||D||:
    bound = math.sqrt((2 * 9e-3 + 2 * 2e-3 + 1.0 * 0.1**2) / (2 * 1.0))
    assert np.max(err[after]) < bound


def test_fast_observer_without_compensation_terms_does_not_estimate():
    """Control experiment: with lambda0 = rho0 tiny and no adaptation the estimate stays near zero, so the previous
    test's agreement comes from the (42)-(43) terms."""
    d = lambda t: np.array([0.1, 0.05, -0.08])  # noqa: E731
    obs = FastADO(grid_basis((0.3, 0.1, 0.1)), alpha=1.0, beta=0.1, tau=7, delta=9, r1=9e-3, r2=2e-3, w1=1e-9,
                  w2=1e-9, k1=1.0, k2=1.0, lambda0=1e-4, rho0=1e-4)
    est, truth, _ = _drive(obs, d, lambda w: -0.5 * w, [0.0, 0.0, 0.0], t_end=4.0)
    assert np.max(np.abs(est[200:])) < 0.01


def test_slow_observer_converges_on_known_disturbance():
    d = lambda t: np.array([5e-4, -3e-4 * math.sin(0.5 * t), 8e-4])  # noqa: E731   rad/s
    known = lambda x: -0.2 * x  # noqa: E731
    obs = SlowADO(grid_basis((0.1, 0.05, 0.3)), sigma=1.0, a1=4e-8, a2=4e-8, gamma1=1.0, gamma2=1.0, h1=1.0,
                  h2=1.0, pi0=1e-3, ups0=1e-3)
    est, truth, err = _drive(obs, d, known, [2 * DEG, 0.0, 0.0])
    after = slice(200, None)
    assert np.all(np.sqrt(np.mean((est[after] - truth[after]) ** 2, axis=0)) < 0.1 * 8e-4)
    # Theorem 1's ultimate bound (after (34)) with theta0 = theta* = 0 (upsilon = 0) and pi = pi0 >= sup ||D||:
    bound = math.sqrt((2 * 4e-8 + 2 * 4e-8 + 1.0 * 1e-3**2) / (2 * 1.0))
    assert np.max(err[after]) < bound


def test_observers_converge_on_known_disturbance_moment_with_true_plant():
    """Nominal NSV plant, known external moments, scheme `tsm` (estimates recorded, not fed back) started at trim:
    the fast estimate I_nom d_f follows the applied moment and the exact lumped term."""
    scn = get_scenario("nsv-nominal")
    trim_alpha = NSVModel(scn.plant_params).trim()[0] / DEG
    scn = replace(scn, scheme="tsm", duration=8.0, transient=2.0,
                  setup=replace(scn.setup, initial_angles_deg=(trim_alpha, 0.0, 0.0), alpha_t=(0.0,),
                                alpha_deg=(trim_alpha,), mu_t=(0.0,), mu_deg=(0.0,),
                                disturbance_amplitude=(2e5, 3e5, 2e5), disturbance_bias=(1e5, 3e5, 2e5),
                                disturbance_bias_time=3.0))
    res = simulate(scn)
    assert res.status == "ok"
    ts = res.timeseries
    after = ts["t"] >= 2.0
    _, fast = true_lumped(ts, scn)
    for i in range(3):
        e_lumped = ts["sig/d_hat_f"][after, i] - fast[after, i]
        assert np.sqrt(np.mean(e_lumped**2)) < 0.1 * np.sqrt(np.mean(fast[after, i] ** 2))
        e_moment = ts["sig/d_hat"][after, i] - ts["d"][after, i]
        assert np.sqrt(np.mean(e_moment**2)) < 0.15 * np.sqrt(np.mean(ts["d"][after, i] ** 2))

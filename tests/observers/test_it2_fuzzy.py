"""IT2 fuzzy system of TP eq. (17): convexity of the output, normalisation, membership ordering, approximation."""

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.observers.it2_fuzzy import AdaptiveIT2, IT2FuzzySystem


def _sys():
    return IT2FuzzySystem([7500.0, -0.09, -0.05], [9000.0, 0.17, 0.05])


def test_normalised_firing_strengths_sum_to_one_and_output_between_extreme_consequents():
    s = _sys()
    assert s.M == 125
    r = np.random.default_rng(1)
    for _ in range(200):
        x = r.uniform([7000, -0.2, -0.1], [9500, 0.3, 0.1])
        theta = r.uniform(-3, 5, s.M)
        phi = s.basis(x).copy()
        assert s.xi_l.sum() == pytest.approx(1.0, abs=1e-12)
        assert s.xi_r.sum() == pytest.approx(1.0, abs=1e-12)
        assert phi.sum() == pytest.approx(1.0, abs=1e-12) and np.all(phi >= 0)
        y = s.output(theta, x)
        assert theta.min() - 1e-12 <= y <= theta.max() + 1e-12


def test_lower_membership_below_upper_and_lower_height_is_0_9():
    s = _sys()
    lo, up = s.memberships(np.array([8000.0, 0.0, 0.01]))
    assert np.all(lo <= up + 1e-15)
    lo_c, up_c = s.memberships(s.centres[:, 2])
    assert lo_c[:, 2] == pytest.approx(0.9) and up_c[:, 2] == pytest.approx(1.0)
    # non-trivial footprint of uncertainty: xi_l differs from xi_r away from the centres
    s.basis(np.array([7700.0, 0.03, 0.02]))
    assert np.max(np.abs(s.xi_l - s.xi_r)) > 1e-3


def test_rule_weight_peaks_at_its_centre():
    s = IT2FuzzySystem([0.0, 0.0], [4.0, 8.0])
    c = s.rule_centres()
    for i in (0, 7, 12, 24):
        assert int(np.argmax(s.basis(c[i]))) == i


def test_approximates_a_smooth_function_by_least_squares():
    s = IT2FuzzySystem([7500.0, -0.09], [9000.0, 0.17])
    r = np.random.default_rng(2)
    X = r.uniform([7500, -0.09], [9000, 0.17], size=(400, 2))
    f = lambda x: 1e-4 * (x[0] - 8000) * 0.05 + np.sin(20 * x[1])  # noqa: E731
    Phi = np.array([s.basis(x).copy() for x in X])
    F = np.array([f(x) for x in X])
    theta, *_ = np.linalg.lstsq(Phi, F, rcond=None)
    Xt = r.uniform([7600, -0.08], [8900, 0.16], size=(200, 2))
    err = np.array([s.output(theta, x) - f(x) for x in Xt])
    assert np.max(np.abs(err)) < 0.05 * np.ptp(F)


def test_sigma_modification_pulls_theta_to_theta_prime_at_rate_sigma():
    s = IT2FuzzySystem([0.0], [1.0])
    a = AdaptiveIT2(s, np.ones(5), np.zeros(5), beta=0.5, sigma=1.5, scale=2.0)
    assert a.evaluate([0.3]) == pytest.approx(2.0)
    dt = 1e-4
    for _ in range(10000):
        a.adapt(0.0, dt)
    assert a.theta == pytest.approx(np.full(5, np.exp(-1.5)), rel=1e-3)
    # the gradient term moves the output toward reducing the error sign
    b = AdaptiveIT2(s, np.zeros(5), np.zeros(5), beta=1.0, sigma=0.0)
    b.evaluate([0.5])
    b.adapt(1.0, 0.1)
    assert b.evaluate([0.5]) > 0


def test_bad_configuration_and_inputs_are_refused():
    with pytest.raises(ConfigError):
        IT2FuzzySystem([1.0], [0.0])
    with pytest.raises(ConfigError):
        IT2FuzzySystem([0.0], [1.0], n_sets=1)
    with pytest.raises(ConfigError):
        IT2FuzzySystem([0.0], [1.0], lower_scale=1.5)
    s = IT2FuzzySystem([0.0, 0.0], [1.0, 1.0])
    with pytest.raises(ConfigError):
        s.basis([np.nan, 0.0])
    with pytest.raises(ConfigError):
        s.basis([0.0])
    with pytest.raises(ConfigError):
        AdaptiveIT2(s, np.zeros(3), np.zeros(25), beta=1, sigma=1)


def test_unchecked_fast_path_equals_the_validated_basis():
    s = IT2FuzzySystem([7500.0, -0.09, -0.05], [9000.0, 0.17, 0.05])
    r = np.random.default_rng(3)
    for _ in range(50):
        x = r.uniform([7000, -0.2, -0.1], [9500, 0.3, 0.1])
        a = s.basis(x).copy()
        xl, xr = s.xi_l.copy(), s.xi_r.copy()
        b = s.basis_unchecked(tuple(x))
        assert np.allclose(a, b, rtol=1e-12, atol=1e-15)
        assert np.allclose(xl, s.xi_l, rtol=1e-12, atol=1e-15) and np.allclose(xr, s.xi_r, rtol=1e-12, atol=1e-15)


def test_bank_equals_independent_approximators_sharing_a_basis():
    from mjtestbed.observers.it2_fuzzy import AdaptiveIT2Bank

    s = IT2FuzzySystem([7500.0, -0.09], [9000.0, 0.17])
    r = np.random.default_rng(5)
    th0, thp, sc = r.uniform(-1, 1, (3, 25)), r.uniform(-1, 1, (3, 25)), np.array([2.0, 0.5, 3.0])
    bank = AdaptiveIT2Bank(s, th0, thp, beta=0.5, sigma=1.5, scales=sc)
    singles = [AdaptiveIT2(s, th0[i], thp[i], beta=0.5, sigma=1.5, scale=sc[i]) for i in range(3)]
    for _ in range(20):
        x = r.uniform([7500, -0.09], [9000, 0.17])
        phi = s.basis(x).copy()
        yb = bank.evaluate_basis(phi).copy()
        ys = [a.evaluate_basis(phi) for a in singles]
        assert np.allclose(yb, ys, rtol=1e-13)
        e = r.normal(size=3)
        bank.adapt(e, 0.01)
        for a, ei in zip(singles, e):
            a.adapt(ei, 0.01)
    assert np.allclose(bank.theta, [a.theta for a in singles], rtol=1e-13)
    assert np.allclose(bank.norms(), [np.linalg.norm(a.theta) for a in singles])


def test_extended_basis_equals_the_full_basis():
    s2 = IT2FuzzySystem([7500.0, -0.09], [9000.0, 0.17])
    s3 = IT2FuzzySystem([7500.0, -0.09, -0.05], [9000.0, 0.17, 0.05])
    assert s3.extends(s2) and not s3.extends(IT2FuzzySystem([7000.0, -0.09], [9000.0, 0.17]))
    r = np.random.default_rng(6)
    for _ in range(50):
        x = r.uniform([7000, -0.2, -0.1], [9500, 0.3, 0.1])
        full = s3.basis(x).copy()
        xl = s3.xi_l.copy()
        s2.basis_unchecked(tuple(x[:2]))
        ext = s3.basis_extend(s2, float(x[2]))
        assert np.allclose(ext, full, rtol=1e-12, atol=1e-15) and np.allclose(s3.xi_l, xl, rtol=1e-12, atol=1e-15)

"""Compiled arithmetic of the NSV paper's fuzzy adaptive disturbance observers and their fuzzy basis (numba).

The only implementation of the fuzzy basis (22), the slow observer (23)-(25), (30)-(31) and the fast observer
(38)-(43) (equations in observers/fuzzy_ado.py's docstring); `SlowADO`, `FastADO` and `GaussianFuzzyBasis` own the
buffers and call these. All states advance with forward Euler at the control period.

Slow state S (float64, (NS,)), parameters SP: indices below. Fast state F (NF,), parameters FP. theta (r, 3): fuzzy
weights; xi (r,): the basis at the last update (used by the theta_rate extension only).
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit

# slow observer state / parameters
S_MU, S_W, S_D = 0, 3, 6
S_PI, S_UPS, S_VN, S_XN, S_KE, S_KT = 9, 10, 11, 12, 13, 14
NS = 15
SIGMA, A1, A2, GAMMA1, GAMMA2, H1, H2, PI0, UPS0, S_RATE, S_LEAK = range(11)
# fast observer state / parameters
F_MU, F_W, F_WP, F_D = 0, 3, 6, 9
F_LAM, F_RHO, F_NN, F_XN, F_KE, F_KT = 12, 13, 14, 15, 16, 17
NF = 18
ALPHA, BETA, EXPO, R1, R2, W1, W2, K1, K2, LAMBDA0, RHO0, F_RATE, F_LEAK = range(13)


@njit(cache=True)
def pw(v, e):
    """Sign-preserving fractional power sign(v) |v|^e (= v^(q/p) for odd q, p) of one float."""
    return v ** e if v >= 0.0 else -((-v) ** e)


@njit(cache=True)
def basis_norm(x, centres, inv_2w2):
    """||xi(x)||_2 of the grid fuzzy basis (22) without forming xi (separable: for each input, ||mu_j|| / sum mu_j
    of its Gaussian memberships, multiplied over the inputs). centres (n_inputs, n_sets), inv_2w2 (n_inputs,)."""
    out = 1.0
    n_in, n_sets = centres.shape
    for j in range(n_in):
        m = -1e300
        for i in range(n_sets):
            e = -(x[j] - centres[j, i]) ** 2 * inv_2w2[j]
            m = e if e > m else m
        s1 = s2 = 0.0
        for i in range(n_sets):
            u = math.exp(-(x[j] - centres[j, i]) ** 2 * inv_2w2[j] - m)
            s1 += u
            s2 += u * u
        out *= math.sqrt(s2) / s1
    return out


@njit(cache=True)
def basis_eval(x, centres, inv_2w2, mu, out):
    """xi(x) (r,) of (22): products of the normalised memberships over the rule grid, index (i_0 n + i_1) n + ...;
    mu (n_inputs, n_sets) scratch. Memberships shifted by their maximum (guards exp underflow far off the grid)."""
    n_in, n_sets = centres.shape
    for j in range(n_in):
        m = -1e300
        for i in range(n_sets):
            mu[j, i] = -(centres[j, i] - x[j]) ** 2 * inv_2w2[j]
            m = mu[j, i] if mu[j, i] > m else m
        s = 0.0
        for i in range(n_sets):
            mu[j, i] = math.exp(mu[j, i] - m)
            s += mu[j, i]
        for i in range(n_sets):
            mu[j, i] /= s
    r = out.shape[0]
    for l in range(r):
        v, rest = 1.0, l
        for j in range(n_in - 1, -1, -1):
            v *= mu[j, rest % n_sets]
            rest //= n_sets
        out[l] = v


@njit(cache=True)
def basis_terms(x, centres, inv_2w2, mu, theta, xi, rate, fz):
    """(||xi||, theta^T xi into fz (3,)) at basis input x: the norm alone while the weights are constant (rate = 0,
    the paper's design); with the gradient extension the full basis, kept in xi."""
    if rate == 0.0:
        fz[0] = fz[1] = fz[2] = 0.0
        return basis_norm(x, centres, inv_2w2)
    basis_eval(x, centres, inv_2w2, mu, xi)
    n2 = 0.0
    for c in range(3):
        fz[c] = 0.0
    for l in range(xi.shape[0]):
        n2 += xi[l] * xi[l]
        for c in range(3):
            fz[c] += xi[l] * theta[l, c]
    return math.sqrt(n2)


@njit(cache=True)
def _robust_gains(p, u, n, xn, a1, a2):
    """The gains of the robust terms, one form for both loops: (p^2 / (p n + a1), u^2 xn^2 / (u n xn + a2)), slow
    loop (24), (25) with (pi_hat, upsilon_hat, ||varpi_s||, a1, a2), fast loop (42), (43) with (lambda_hat,
    rho_hat, N, r1, r2)."""
    return p * p / (p * n + a1), u * u * xn * xn / (u * n * xn + a2)


@njit(cache=True)
def _bounds_step(b1, b2, dt, n, xn, g1, g2, h1, h2, b01, b02):
    """One forward-Euler step of a loop's two adaptive bounds (b1, b2) -> their new values, one form for both
    loops: b1' = g1 (n - h1 (b1 - b01)), b2' = g2 (n xn - h2 (b2 - b02)); slow loop (30), (31) with (pi_hat,
    upsilon_hat, ||varpi_s||), fast loop (40), (41) with (lambda_hat, rho_hat, N). (Values, not buffer indices:
    a module constant passed as an index is a literal type, and each one compiled a specialisation.)"""
    return b1 + dt * g1 * (n - h1 * (b1 - b01)), b2 + dt * g2 * (n * xn - h2 * (b2 - b02))


@njit(cache=True)
def slow_update(S, SP, x0, x1, x2, xn, fz):
    """varpi_s = x - mu_s, chi_eps (24), chi_theta (25) and d_s = theta0^T xi + chi_theta + chi_eps (into S[S_D:])
    for the measured slow state x, ||xi|| = xn and theta0^T xi = fz (3,)."""
    w0, w1, w2 = x0 - S[S_MU], x1 - S[S_MU + 1], x2 - S[S_MU + 2]
    S[S_W], S[S_W + 1], S[S_W + 2] = w0, w1, w2
    vn = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    ke, kt = _robust_gains(S[S_PI], S[S_UPS], vn, xn, SP[A1], SP[A2])                          # (24), (25)
    S[S_VN], S[S_XN], S[S_KE], S[S_KT] = vn, xn, ke, kt
    k = ke + kt
    S[S_D], S[S_D + 1], S[S_D + 2] = fz[0] + k * w0, fz[1] + k * w1, fz[2] + k * w2


@njit(cache=True)
def slow_advance(S, SP, dt, k0, k1, k2, theta, xi):
    """Advance by dt with known = (k0, k1, k2) = f_s + g_s omega, the model part of (23); bounds by (30), (31);
    weights by theta_dot = rate (xi varpi^T - leak theta) when SP[S_RATE] > 0 (mjtestbed extension)."""
    s = SP[SIGMA]
    S[S_MU] += dt * (s * S[S_W] + k0 + S[S_D])                                                 # (23)
    S[S_MU + 1] += dt * (s * S[S_W + 1] + k1 + S[S_D + 1])
    S[S_MU + 2] += dt * (s * S[S_W + 2] + k2 + S[S_D + 2])
    S[S_PI], S[S_UPS] = _bounds_step(S[S_PI], S[S_UPS], dt, S[S_VN], S[S_XN], SP[GAMMA1], SP[GAMMA2], SP[H1],
                                     SP[H2], SP[PI0], SP[UPS0])                                # (30), (31)
    if SP[S_RATE] != 0.0:
        _weights(theta, xi, S[S_W:S_W + 3], dt * SP[S_RATE], SP[S_LEAK])


@njit(cache=True)
def fast_update(F, FP, w0_, w1_, w2_, xn, fz):
    """varpi = w - mu_f, sig(varpi)^(tau/delta), N = ||varpi|| + ||sig(varpi)^(tau/delta)||, th_eps (42),
    th_theta (43) and d_f = theta^T zeta + th_theta + th_eps (into F[F_D:])."""
    e = FP[EXPO]
    v0, v1, v2 = w0_ - F[F_MU], w1_ - F[F_MU + 1], w2_ - F[F_MU + 2]
    p0, p1, p2 = pw(v0, e), pw(v1, e), pw(v2, e)
    F[F_W], F[F_W + 1], F[F_W + 2] = v0, v1, v2
    F[F_WP], F[F_WP + 1], F[F_WP + 2] = p0, p1, p2
    nn = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2) + math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    ke, kt = _robust_gains(F[F_LAM], F[F_RHO], nn, xn, FP[R1], FP[R2])                         # (42), (43)
    F[F_NN], F[F_XN], F[F_KE], F[F_KT] = nn, xn, ke, kt
    k = ke + kt
    F[F_D], F[F_D + 1], F[F_D + 2] = fz[0] + k * (v0 + p0), fz[1] + k * (v1 + p1), fz[2] + k * (v2 + p2)


@njit(cache=True)
def fast_advance(F, FP, dt, k0, k1, k2, theta, xi):
    """Advance by dt with known = (k0, k1, k2) = f_f + g_f u (u the applied control), (38); bounds by (40), (41);
    weights as slow_advance."""
    al, be = FP[ALPHA], FP[BETA]
    F[F_MU] += dt * (al * F[F_W] + be * F[F_WP] + k0 + F[F_D])                                 # (38)
    F[F_MU + 1] += dt * (al * F[F_W + 1] + be * F[F_WP + 1] + k1 + F[F_D + 1])
    F[F_MU + 2] += dt * (al * F[F_W + 2] + be * F[F_WP + 2] + k2 + F[F_D + 2])
    F[F_LAM], F[F_RHO] = _bounds_step(F[F_LAM], F[F_RHO], dt, F[F_NN], F[F_XN], FP[W1], FP[W2], FP[K1],
                                      FP[K2], FP[LAMBDA0], FP[RHO0])                           # (40), (41)
    if FP[F_RATE] != 0.0:
        _weights(theta, xi, F[F_W:F_W + 3], dt * FP[F_RATE], FP[F_LEAK])


@njit(cache=True)
def _weights(theta, xi, w, step, leak):
    """theta += step (xi w^T - leak theta) (the gradient extension of the weights)."""
    for l in range(theta.shape[0]):
        for c in range(3):
            theta[l, c] += step * (xi[l] * w[c] - leak * theta[l, c])

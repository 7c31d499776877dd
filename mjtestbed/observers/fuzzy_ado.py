"""Fuzzy adaptive disturbance observers (ADO) of the NSV paper ("Research of NSV based on observer", NP), Sec. 3.

Slow loop (Omega = [alpha, beta, mu]), eqs. (23)-(27), (30)-(31):
    varpi_s = Omega - mu_s                                                         observation error
    chi_eps   = pi_hat^2 varpi_s / (pi_hat ||varpi_s|| + a1)                          (24)
    chi_theta = ups_hat^2 ||xi||^2 varpi_s / (ups_hat ||varpi_s|| ||xi|| + a2)        (25)
    mu_s_dot  = sigma varpi_s + f_s + g_s omega + theta0^T xi + chi_theta + chi_eps   (23)
    pi_hat_dot  = gamma1 (||varpi_s|| - h1 (pi_hat - pi0))                            (30)
    ups_hat_dot = gamma2 (||varpi_s|| ||xi|| - h2 (ups_hat - ups0))                   (31)
    disturbance estimate (what (35) subtracts): d_s = theta0^T xi + chi_theta + chi_eps
Fast loop (omega = [p, q, r]), eqs. (38)-(43), with sig^(tau/delta) the sign-preserving power:
    varpi = omega - mu_f,   s = varpi + sig(varpi)^(tau/delta),   N = ||varpi|| + ||sig(varpi)^(tau/delta)||
    th_eps   = lambda_hat^2 s / (lambda_hat N + r1)                                  (42)
    th_theta = rho_hat^2 ||zeta||^2 s / (rho_hat N ||zeta|| + r2)                      (43)
    mu_f_dot = f_f + g_f u + alpha varpi + beta sig(varpi)^(tau/delta) + th_theta + th_eps + theta^T zeta   (38)
    lambda_hat_dot = w1 (N - k1 (lambda_hat - lambda0))                              (40)
    rho_hat_dot    = w2 (N ||zeta|| - k2 (rho_hat - rho0))                            (41)
    disturbance estimate (what (45) subtracts): d_f = theta^T zeta + th_theta + th_eps

The paper gives no update law for the fuzzy weights theta0 / theta (only for the bounds pi, ups, lambda, rho; its
Lyapunov functions (32), (44) contain no theta-tilde term), so the weights are constant as written
(`theta_rate = 0`). `theta_rate > 0` switches on a gradient law theta_dot = theta_rate (xi varpi^T - leak theta):
an mjtestbed extension, labelled as such in the scenarios that use it.
All states advance with forward Euler at the control period (the scheme's ZOH tick). The per-tick arithmetic runs
on Python floats (3 channels: numpy call overhead would dominate); the array methods wrap it.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.observers.fuzzy_basis import GaussianFuzzyBasis


def sig_pow(x, num: int, den: int, out=None):
    """Sign-preserving fractional power sign(x) |x|^(num/den) (= x^(num/den) for odd num, den), elementwise."""
    if out is None:
        return np.sign(x) * np.abs(x) ** (num / den)
    np.abs(x, out=out)
    np.power(out, num / den, out=out)
    out *= np.sign(x)
    return out


def check_odd_ratio(owner: str, name: str, num: int, den: int) -> None:
    """ConfigError unless num, den are positive odd integers with num < den (Lemma 1, (28), (38))."""
    if not (isinstance(num, int) and isinstance(den, int) and num > 0 and den > 0 and num % 2 == 1
            and den % 2 == 1 and num < den):
        raise ConfigError(f"{owner}.{name}: need positive odd integers num < den, got {num}/{den}")


def lemma1_time(h0: float, a: float, b: float, num: int, den: int, t0: float = 0.0) -> float:
    """Settling-time bound t_r of Lemma 1, eq. (21), for h_dot <= -a h - b h^(q/p), q/p = num/den, h(t0) = h0 >= 0:
    t_r = t0 + p/(a (p - q)) ln((a h0^((p - q)/p) + b) / b)."""
    if h0 < 0 or a <= 0 or b <= 0:
        raise ConfigError(f"lemma1_time: need h0 >= 0, a > 0, b > 0, got {h0}, {a}, {b}")
    p, q = den, num
    return t0 + p / (a * (p - q)) * math.log((a * h0 ** ((p - q) / p) + b) / b)


def theorem2_time(v0: float, zeta1: float, margin: float) -> float:
    """t_1 of Theorem 2 (after (37)): (1/zeta1) ln((2 zeta1 V0^(1/2) + sqrt(2) p) / (sqrt(2) p)), p = margin."""
    return math.log((2.0 * zeta1 * math.sqrt(v0) + math.sqrt(2.0) * margin) / (math.sqrt(2.0) * margin)) / zeta1


class SlowADO:
    """Slow-loop fuzzy adaptive disturbance observer, eqs. (23)-(25), (30)-(31); channels (3,).

    Hot path on Python floats: update(x, xi_norm, fuzzy) -> d_s (tuple of 3), advance(dt, known). The array API
    measure(x, basis_input) / integrate(dt, known) wraps it (fills varpi, chi_eps, chi_theta, d_hat arrays)."""

    def __init__(self, basis: GaussianFuzzyBasis, *, sigma: float, a1: float, a2: float, gamma1: float,
                 gamma2: float, h1: float, h2: float, pi0: float, ups0: float, theta_rate: float = 0.0,
                 theta_leak: float = 0.0, n: int = 3):
        if n != 3:
            raise ConfigError(f"slow observer: three channels (alpha, beta, mu) are implemented, got n = {n}")
        self.basis = basis
        self.sigma, self.a1, self.a2 = sigma, a1, a2
        self.gamma1, self.gamma2, self.h1, self.h2 = gamma1, gamma2, h1, h2
        self.pi0, self.ups0 = pi0, ups0
        self.theta_rate, self.theta_leak = theta_rate, theta_leak
        self.theta = np.zeros((basis.r, n))
        self.pi_hat, self.ups_hat = pi0, ups0
        self._mu = (0.0,) * n
        self._w = (0.0,) * n
        self._d = (0.0,) * n
        self._vn = self._xn = 0.0
        self._xi = None
        self.varpi, self.d_hat, self.chi_eps, self.chi_theta = (np.zeros(n) for _ in range(4))

    @property
    def mu(self) -> np.ndarray:
        return np.array(self._mu)

    def reset(self, x) -> None:
        """mu_s = Omega (zero observation error), bounds at their initial values, theta0 = 0."""
        self._mu = tuple(float(v) for v in x)
        self.theta[:] = 0.0
        self.pi_hat, self.ups_hat = self.pi0, self.ups0
        self.measure(np.asarray(x, dtype=float), np.asarray(x, dtype=float))

    def update(self, x, xn: float, fuzzy=(0.0, 0.0, 0.0)):
        """Observation error varpi_s = x - mu_s, chi_eps (24), chi_theta (25) and d_s = theta0^T xi + chi_theta +
        chi_eps for the measured slow state x (3 floats), ||xi|| = xn and theta0^T xi = fuzzy."""
        m0, m1, m2 = self._mu
        w0, w1, w2 = x[0] - m0, x[1] - m1, x[2] - m2
        self._w = (w0, w1, w2)
        vn = self._vn = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        self._xn = xn
        p, u = self.pi_hat, self.ups_hat
        ke = p * p / (p * vn + self.a1)
        kt = u * u * xn * xn / (u * vn * xn + self.a2)
        self._ke, self._kt = ke, kt
        k = ke + kt
        d = self._d = (fuzzy[0] + k * w0, fuzzy[1] + k * w1, fuzzy[2] + k * w2)
        return d

    def advance(self, dt: float, known) -> None:
        """Advance by dt: known = f_s + g_s omega (3 floats), the model part of (23); (30), (31)."""
        s, w = self.sigma, self._w
        (m0, m1, m2), (w0, w1, w2), (d0, d1, d2) = self._mu, w, self._d
        self._mu = (m0 + dt * (s * w0 + known[0] + d0), m1 + dt * (s * w1 + known[1] + d1),
                    m2 + dt * (s * w2 + known[2] + d2))
        vn, xn = self._vn, self._xn
        self.pi_hat += dt * self.gamma1 * (vn - self.h1 * (self.pi_hat - self.pi0))
        self.ups_hat += dt * self.gamma2 * (vn * xn - self.h2 * (self.ups_hat - self.ups0))
        if self.theta_rate and self._xi is not None:
            self.theta += dt * self.theta_rate * (np.multiply.outer(self._xi, w) - self.theta_leak * self.theta)

    def measure(self, x: np.ndarray, basis_input: np.ndarray) -> np.ndarray:
        """Array form of update (evaluates the fuzzy basis); returns d_hat (3,)."""
        xi = self.basis.evaluate(basis_input)
        self._xi = xi.copy()
        d = self.update([float(v) for v in x], float(math.sqrt(xi @ xi)), (xi @ self.theta).tolist())
        self.varpi[:] = self._w
        self.chi_eps[:] = np.multiply(self._w, self._ke)
        self.chi_theta[:] = np.multiply(self._w, self._kt)
        self.d_hat[:] = d
        return self.d_hat

    def integrate(self, dt: float, known) -> None:
        self.advance(dt, [float(v) for v in known])


class FastADO:
    """Fast-loop fuzzy adaptive disturbance observer with the nonlinear exponential term, eqs. (38)-(43).

    Hot path on Python floats: update(w, xi_norm, fuzzy) -> d_f, advance(dt, known); array API as SlowADO."""

    def __init__(self, basis: GaussianFuzzyBasis, *, alpha: float, beta: float, tau: int, delta: int, r1: float,
                 r2: float, w1: float, w2: float, k1: float, k2: float, lambda0: float, rho0: float,
                 theta_rate: float = 0.0, theta_leak: float = 0.0, n: int = 3):
        check_odd_ratio("fast observer", "tau/delta", tau, delta)
        if n != 3:
            raise ConfigError(f"fast observer: three channels (p, q, r) are implemented, got n = {n}")
        self.basis = basis
        self.alpha, self.beta, self.tau, self.delta = alpha, beta, tau, delta
        self._e = tau / delta
        self.r1, self.r2, self.w1, self.w2, self.k1, self.k2 = r1, r2, w1, w2, k1, k2
        self.lambda0, self.rho0 = lambda0, rho0
        self.theta_rate, self.theta_leak = theta_rate, theta_leak
        self.theta = np.zeros((basis.r, n))
        self.lambda_hat, self.rho_hat = lambda0, rho0
        self._mu = (0.0,) * n
        self._w = (0.0,) * n
        self._wp = (0.0,) * n
        self._d = (0.0,) * n
        self._nn = self._xn = 0.0
        self._xi = None
        self.varpi, self.varpi_pow, self.s, self.d_hat, self.th_eps, self.th_theta = (np.zeros(n) for _ in range(6))

    @property
    def mu(self) -> np.ndarray:
        return np.array(self._mu)

    def reset(self, w) -> None:
        self._mu = tuple(float(v) for v in w)
        self.theta[:] = 0.0
        self.lambda_hat, self.rho_hat = self.lambda0, self.rho0
        self.measure(np.asarray(w, dtype=float), np.asarray(w, dtype=float))

    def update(self, w, xn: float, fuzzy=(0.0, 0.0, 0.0)):
        """varpi = w - mu_f, sig(varpi)^(tau/delta), s = varpi + sig(varpi)^(tau/delta), N, th_eps (42),
        th_theta (43) and d_f = theta^T zeta + th_theta + th_eps (3 floats)."""
        e = self._e
        m0, m1, m2 = self._mu
        v0, v1, v2 = w[0] - m0, w[1] - m1, w[2] - m2
        p0 = v0 ** e if v0 >= 0.0 else -((-v0) ** e)
        p1 = v1 ** e if v1 >= 0.0 else -((-v1) ** e)
        p2 = v2 ** e if v2 >= 0.0 else -((-v2) ** e)
        self._w, self._wp = (v0, v1, v2), (p0, p1, p2)
        nn = self._nn = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2) + math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        self._xn = xn
        lam, rho = self.lambda_hat, self.rho_hat
        ke = lam * lam / (lam * nn + self.r1)
        kt = rho * rho * xn * xn / (rho * nn * xn + self.r2)
        self._ke, self._kt = ke, kt
        k = ke + kt
        d = self._d = (fuzzy[0] + k * (v0 + p0), fuzzy[1] + k * (v1 + p1), fuzzy[2] + k * (v2 + p2))
        return d

    def advance(self, dt: float, known) -> None:
        """Advance by dt: known = f_f + g_f u (3 floats) with u the applied control, (38); (40), (41)."""
        al, be = self.alpha, self.beta
        (m0, m1, m2), (v0, v1, v2), (p0, p1, p2), (d0, d1, d2) = self._mu, self._w, self._wp, self._d
        self._mu = (m0 + dt * (al * v0 + be * p0 + known[0] + d0), m1 + dt * (al * v1 + be * p1 + known[1] + d1),
                    m2 + dt * (al * v2 + be * p2 + known[2] + d2))
        nn, xn = self._nn, self._xn
        self.lambda_hat += dt * self.w1 * (nn - self.k1 * (self.lambda_hat - self.lambda0))
        self.rho_hat += dt * self.w2 * (nn * xn - self.k2 * (self.rho_hat - self.rho0))
        if self.theta_rate and self._xi is not None:
            self.theta += dt * self.theta_rate * (np.multiply.outer(self._xi, self._w)
                                                  - self.theta_leak * self.theta)

    def measure(self, w: np.ndarray, basis_input: np.ndarray) -> np.ndarray:
        """Array form of update (evaluates the fuzzy basis); returns d_hat (3,)."""
        xi = self.basis.evaluate(basis_input)
        self._xi = xi.copy()
        d = self.update([float(v) for v in w], float(math.sqrt(xi @ xi)), (xi @ self.theta).tolist())
        self.varpi[:] = self._w
        self.varpi_pow[:] = self._wp
        self.s[:] = np.add(self._w, self._wp)
        self.th_eps[:] = np.multiply(self.s, self._ke)
        self.th_theta[:] = np.multiply(self.s, self._kt)
        self.d_hat[:] = d
        return self.d_hat

    def integrate(self, dt: float, known) -> None:
        self.advance(dt, [float(v) for v in known])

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
All states advance with forward Euler at the control period (the scheme's ZOH tick).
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
    """Slow-loop fuzzy adaptive disturbance observer, eqs. (23)-(25), (30)-(31); channels (3,)."""

    def __init__(self, basis: GaussianFuzzyBasis, *, sigma: float, a1: float, a2: float, gamma1: float,
                 gamma2: float, h1: float, h2: float, pi0: float, ups0: float, theta_rate: float = 0.0,
                 theta_leak: float = 0.0, n: int = 3):
        self.basis = basis
        self.sigma, self.a1, self.a2 = sigma, a1, a2
        self.gamma1, self.gamma2, self.h1, self.h2 = gamma1, gamma2, h1, h2
        self.pi0, self.ups0 = pi0, ups0
        self.theta_rate, self.theta_leak = theta_rate, theta_leak
        self.mu = np.zeros(n)
        self.theta = np.zeros((basis.r, n))
        self.pi_hat = pi0
        self.ups_hat = ups0
        self.varpi = np.zeros(n)
        self.d_hat = np.zeros(n)
        self.chi_eps = np.zeros(n)
        self.chi_theta = np.zeros(n)
        self.fuzzy = np.zeros(n)
        self._xi = np.zeros(basis.r)
        self._xi_norm = 0.0

    def reset(self, omega_meas: np.ndarray) -> None:
        """mu_s = Omega (zero observation error), bounds at their initial values, theta0 = 0."""
        self.mu[:] = omega_meas
        self.theta[:] = 0.0
        self.pi_hat, self.ups_hat = self.pi0, self.ups0
        self.measure(omega_meas, omega_meas)

    def measure(self, x: np.ndarray, basis_input: np.ndarray) -> np.ndarray:
        """Observation error and the disturbance estimate d_s (3,) for the measured slow state x (3,)."""
        np.subtract(x, self.mu, out=self.varpi)
        xi = self.basis.evaluate(basis_input)
        self._xi = xi
        xn = self._xi_norm = float(math.sqrt(xi @ xi))
        vn = float(math.sqrt(self.varpi @ self.varpi))
        self._vn = vn
        p, u = self.pi_hat, self.ups_hat
        np.multiply(self.varpi, p * p / (p * vn + self.a1), out=self.chi_eps)
        np.multiply(self.varpi, u * u * xn * xn / (u * vn * xn + self.a2), out=self.chi_theta)
        np.dot(xi, self.theta, out=self.fuzzy)
        np.add(self.fuzzy, self.chi_eps, out=self.d_hat)
        self.d_hat += self.chi_theta
        return self.d_hat

    def integrate(self, dt: float, known: np.ndarray) -> None:
        """Advance by dt: known = f_s + g_s omega (3,), the model part of (23)."""
        self.mu += dt * (self.sigma * self.varpi + known + self.d_hat)
        vn, xn = self._vn, self._xi_norm
        self.pi_hat += dt * self.gamma1 * (vn - self.h1 * (self.pi_hat - self.pi0))
        self.ups_hat += dt * self.gamma2 * (vn * xn - self.h2 * (self.ups_hat - self.ups0))
        if self.theta_rate:
            self.theta += dt * self.theta_rate * (np.multiply.outer(self._xi, self.varpi)
                                                  - self.theta_leak * self.theta)


class FastADO:
    """Fast-loop fuzzy adaptive disturbance observer with the nonlinear exponential term, eqs. (38)-(43)."""

    def __init__(self, basis: GaussianFuzzyBasis, *, alpha: float, beta: float, tau: int, delta: int, r1: float,
                 r2: float, w1: float, w2: float, k1: float, k2: float, lambda0: float, rho0: float,
                 theta_rate: float = 0.0, theta_leak: float = 0.0, n: int = 3):
        check_odd_ratio("fast observer", "tau/delta", tau, delta)
        self.basis = basis
        self.alpha, self.beta, self.tau, self.delta = alpha, beta, tau, delta
        self.r1, self.r2, self.w1, self.w2, self.k1, self.k2 = r1, r2, w1, w2, k1, k2
        self.lambda0, self.rho0 = lambda0, rho0
        self.theta_rate, self.theta_leak = theta_rate, theta_leak
        self.mu = np.zeros(n)
        self.theta = np.zeros((basis.r, n))
        self.lambda_hat, self.rho_hat = lambda0, rho0
        self.varpi = np.zeros(n)
        self.varpi_pow = np.zeros(n)
        self.s = np.zeros(n)
        self.d_hat = np.zeros(n)
        self.th_eps = np.zeros(n)
        self.th_theta = np.zeros(n)
        self.fuzzy = np.zeros(n)
        self._xi = np.zeros(basis.r)
        self._xi_norm = 0.0
        self._nn = 0.0

    def reset(self, w_meas: np.ndarray) -> None:
        self.mu[:] = w_meas
        self.theta[:] = 0.0
        self.lambda_hat, self.rho_hat = self.lambda0, self.rho0
        self.measure(w_meas, w_meas)

    def measure(self, w: np.ndarray, basis_input: np.ndarray) -> np.ndarray:
        """Observation error, s = varpi + varpi^(tau/delta) and the estimate d_f (3,) for the measured rates w."""
        np.subtract(w, self.mu, out=self.varpi)
        sig_pow(self.varpi, self.tau, self.delta, out=self.varpi_pow)
        np.add(self.varpi, self.varpi_pow, out=self.s)
        nn = self._nn = float(math.sqrt(self.varpi @ self.varpi) + math.sqrt(self.varpi_pow @ self.varpi_pow))
        xi = self.basis.evaluate(basis_input)
        self._xi = xi
        xn = self._xi_norm = float(math.sqrt(xi @ xi))
        lam, rho = self.lambda_hat, self.rho_hat
        np.multiply(self.s, lam * lam / (lam * nn + self.r1), out=self.th_eps)
        np.multiply(self.s, rho * rho * xn * xn / (rho * nn * xn + self.r2), out=self.th_theta)
        np.dot(xi, self.theta, out=self.fuzzy)
        np.add(self.fuzzy, self.th_eps, out=self.d_hat)
        self.d_hat += self.th_theta
        return self.d_hat

    def integrate(self, dt: float, known: np.ndarray) -> None:
        """Advance by dt: known = f_f + g_f u (3,), the model part of (38), with u the applied control."""
        self.mu += dt * (self.alpha * self.varpi + self.beta * self.varpi_pow + known + self.d_hat)
        nn, xn = self._nn, self._xi_norm
        self.lambda_hat += dt * self.w1 * (nn - self.k1 * (self.lambda_hat - self.lambda0))
        self.rho_hat += dt * self.w2 * (nn * xn - self.k2 * (self.rho_hat - self.rho0))
        if self.theta_rate:
            self.theta += dt * self.theta_rate * (np.multiply.outer(self._xi, self.varpi)
                                                  - self.theta_leak * self.theta)

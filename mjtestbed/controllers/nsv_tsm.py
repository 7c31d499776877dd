"""Schemes `fuzzy-ado-tsm` (the NSV paper's observer-controller) and `tsm` (the same laws without compensation).

Per control tick (period dt), with Omega = [alpha, beta, mu], omega = [p, q, r] measured:
  model terms (nominal parameters, last applied deflections): f_s, g_s (NP (13)); f_f = inertial coupling +
      I^-1 M_aero(x, delta = 0), g_f = I^-1 (NP (14)); the control moment M_c is the deflections' moment increment.
  slow loop: Omega_e = Omega - Omega_c, integral terminal sliding surface (28)
      Pi = Omega_e + int (c1 Omega_e + c2 sig(Omega_e)^(q1/p1)),
      omega_c = g_s^-1 (-f_s - d_s - c1 Omega_e - c2 sig(Omega_e)^(q1/p1) + Omega_c_dot - zeta1 Pi
                        - zeta2 sig(Pi)^(tau1/delta1))                                          (35)
      d_s = theta0^T xi + chi_theta + chi_eps from the slow ADO (23)-(25), (30)-(31); d_s = 0 for `tsm`.
  command filter (assumed, the paper is silent on how omega_d and its derivative are formed):
      omega_d_dot = (omega_c - omega_d) / tau_cf.
  fast loop: omega_e = omega - omega_d, surface S = omega_e + int (b1 omega_e + b2 sig(omega_e)^(q1/p1)),
      M_c = g_f^-1 (-f_f - d_f + omega_d_dot - b1 omega_e - b2 sig(omega_e)^(q1/p1) - j1 S
                    - j2 sig(S)^(tau1/delta1))                                                  (45), reconstructed
      d_f = theta^T zeta + th_theta + th_eps from the fast ADO (38)-(43); d_f = 0 for `tsm`.
      The printed (45) shows only "-b1 omega_e"; its where-clause names b1, b2, j1, j2 and delta1 > tau1 and says
      the proof is "similar to Theorem 2", so (45) is completed as the fast-loop twin of (35) (docs/assumptions).
  allocation: M_c -> [delta_a, delta_e, delta_r] through the nominal moment Jacobian B(alpha) (reference §5.2),
      one correction step about the last deflections: delta = delta_prev + B^-1 (M_c - (M(delta_prev) - M(0))),
      then saturation at +/-delta_limit. The observers are fed the moment of the applied (saturated) deflections.
The observers run in both schemes (their estimates are recorded); only `fuzzy-ado-tsm` feeds them back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.scenario import check_positive
from mjtestbed.models.nsv import DEG, NSVModel, NSVParams, kinematic_inverse
from mjtestbed.observers.fuzzy_ado import FastADO, SlowADO, check_odd_ratio, sig_pow
from mjtestbed.observers.fuzzy_basis import grid_basis

SCHEMES = ("fuzzy-ado-tsm", "tsm")
_F3 = tuple[float, float, float]


@dataclass(frozen=True)
class NSVGains:
    """Design parameters. The paper prints none; each is chosen from its stated constraints (docs/assumptions/nsv.md,
    section "Design parameters")."""

    # slow loop: surface (28) and law (35)
    c1: float = 1.0               # 1/s
    c2: float = 0.05              # rad^(1 - q1/p1)/s
    q1: int = 3
    p1: int = 5
    zeta1: float = 2.0            # 1/s
    zeta2: float = 0.02           # rad^(1 - tau1/delta1)/s
    tau1: int = 3
    delta1: int = 5
    # slow observer (23)-(25), (30)-(31)
    sigma: float = 1.0            # 1/s
    a1: float = 4e-8              # rad^2/s: linear-region gain pi0^2/a1 = 25 1/s
    a2: float = 4e-8
    gamma1: float = 1.0
    gamma2: float = 1.0
    h1: float = 1.0
    h2: float = 1.0
    pi0: float = 1e-3             # rad/s
    ups0: float = 1e-3            # rad/s
    # fast loop: surface and law (45)
    b1: float = 10.0              # 1/s
    b2: float = 0.5
    j1: float = 10.0              # 1/s
    j2: float = 0.2
    # fast observer (38)-(43)
    alpha: float = 1.0            # 1/s
    beta: float = 0.1
    tau: int = 7                  # tau/delta = 7/9 (3/5 chatters at dt = 0.01 s, docs/assumptions)
    delta: int = 9
    r1: float = 9e-3              # (rad/s^2)^2 / (rad/s): linear-region gain lambda0^2/r1 = 10 1/s
    r2: float = 2e-3
    w1: float = 1.0
    w2: float = 1.0
    k1: float = 1.0
    k2: float = 1.0
    lambda0: float = 0.3          # rad/s^2, above the largest expected lumped fast disturbance
    rho0: float = 0.1             # rad/s^2
    theta_rate: float = 0.0       # 0: fuzzy weights constant, as the paper writes; > 0: mjtestbed gradient extension
    theta_leak: float = 0.1
    # fuzzy bases (22): 3 Gaussian sets per input on [-span, span]
    slow_basis_span: _F3 = (0.1, 0.05, 0.3)     # rad, about the commanded attitude range
    fast_basis_span: _F3 = (0.3, 0.1, 0.1)      # rad/s
    fuzzy_sets: int = 3
    # command filter for omega_d (assumed)
    tau_cf: float = 0.03          # s
    delta_limit_deg: float = 20.0  # allocation saturation (reference §6)
    anti_windup: bool = False     # mjtestbed extension: freeze both surface integrals while a surface saturates

    def __post_init__(self):
        check_positive("scheme_params", c1=self.c1, c2=self.c2, zeta1=self.zeta1, zeta2=self.zeta2,
                       sigma=self.sigma, a1=self.a1, a2=self.a2, gamma1=self.gamma1, gamma2=self.gamma2,
                       h1=self.h1, h2=self.h2, pi0=self.pi0, ups0=self.ups0, b1=self.b1, b2=self.b2, j1=self.j1,
                       j2=self.j2, alpha=self.alpha, beta=self.beta, r1=self.r1, r2=self.r2, w1=self.w1,
                       w2=self.w2, k1=self.k1, k2=self.k2, lambda0=self.lambda0, rho0=self.rho0,
                       tau_cf=self.tau_cf, delta_limit_deg=self.delta_limit_deg)
        check_odd_ratio("scheme_params", "q1/p1", self.q1, self.p1)
        check_odd_ratio("scheme_params", "tau1/delta1", self.tau1, self.delta1)
        check_odd_ratio("scheme_params", "tau/delta", self.tau, self.delta)
        if self.theta_rate < 0 or self.theta_leak < 0:
            raise ConfigError(f"scheme_params.theta_rate/theta_leak: must be >= 0, got {self.theta_rate}, "
                              f"{self.theta_leak}")
        for name in ("slow_basis_span", "fast_basis_span"):
            v = getattr(self, name)
            if len(v) != 3 or min(v) <= 0:
                raise ConfigError(f"scheme_params.{name}: three positive spans needed, got {v}")
        if self.fuzzy_sets < 2:
            raise ConfigError(f"scheme_params.fuzzy_sets: at least 2, got {self.fuzzy_sets}")
        if self.delta_limit_deg > 20.0:
            raise ConfigError(f"scheme_params.delta_limit_deg: at most 20 deg (fits' range), got "
                              f"{self.delta_limit_deg}")


class NSVTerminalSliding:
    """Scheme `fuzzy-ado-tsm` (compensate=True) or `tsm` (compensate=False). Reference layout (9,):
    [alpha_c, beta_c, mu_c, alpha_c_dot, beta_c_dot, mu_c_dot, raw commands (3)] (rad, rad/s)."""

    def __init__(self, gains: NSVGains, dt: float, model_params: NSVParams, *, compensate: bool = True):
        self.g = gains
        self.dt = dt
        self.compensate = compensate
        self.model = NSVModel(model_params.nominal())
        self.inertia = self.model.inertia
        self.lim = gains.delta_limit_deg * DEG
        g = gains
        self.slow_obs = SlowADO(grid_basis(g.slow_basis_span, g.fuzzy_sets), sigma=g.sigma, a1=g.a1, a2=g.a2,
                                gamma1=g.gamma1, gamma2=g.gamma2, h1=g.h1, h2=g.h2, pi0=g.pi0, ups0=g.ups0,
                                theta_rate=g.theta_rate, theta_leak=g.theta_leak)
        self.fast_obs = FastADO(grid_basis(g.fast_basis_span, g.fuzzy_sets), alpha=g.alpha, beta=g.beta,
                                tau=g.tau, delta=g.delta, r1=g.r1, r2=g.r2, w1=g.w1, w2=g.w2, k1=g.k1, k2=g.k2,
                                lambda0=g.lambda0, rho0=g.rho0, theta_rate=g.theta_rate, theta_leak=g.theta_leak)
        self._omega_trim = None
        z3 = lambda: np.zeros(3)  # noqa: E731
        self.sig = {name: z3() for name in (
            "Omega_c", "Omega_e", "Pi", "omega_c", "omega_d", "omega_d_dot", "omega_e", "S", "d_hat_s",
            "d_hat_f", "M_hat", "M_c", "M_applied", "delta_cmd", "f_s", "f_f", "known_s", "known_f")}
        self.sig["saturated"] = np.zeros(3, dtype=bool)
        for name in ("pi_hat", "ups_hat", "lambda_hat", "rho_hat"):
            self.sig[name] = np.zeros(1)
        self._int_s = z3()
        self._int_f = z3()
        self._omega_d = z3()
        self._delta = z3()
        self._B = np.zeros((3, 3))
        self._tmp = [z3() for _ in range(6)]
        self._u = z3()
        self._first = True

    # -- Scheme interface ------------------------------------------------------------------------------------------
    def reset(self, t0: float, y0: np.ndarray) -> None:
        y0 = np.asarray(y0, dtype=float)
        self._int_s[:] = 0.0
        self._int_f[:] = 0.0
        self._delta[:] = 0.0
        self.slow_obs.reset(y0[:3])
        self.fast_obs.reset(y0[3:])
        self._first = True
        for v in self.sig.values():
            v[...] = 0

    def signals(self):
        return self.sig

    def step(self, t: float, y: np.ndarray, ref: np.ndarray) -> np.ndarray:
        g, m, sig, dt = self.g, self.model, self.sig, self.dt
        om, w = y[:3], y[3:6]
        alpha, beta = float(y[0]), float(y[1])
        # nominal model terms
        fm = m.forces_moments(y, self._delta)
        lift, side = fm[1], fm[2]
        m_prev = fm[3:6].copy()
        f_s = m.f_slow(y, lift, side, sig["f_s"])
        ca, sa, tb, cb = math.cos(alpha), math.sin(alpha), math.tan(beta), math.cos(beta)
        pr = w[0] * ca + w[2] * sa
        known_s = sig["known_s"]
        known_s[0] = f_s[0] + w[1] - tb * pr
        known_s[1] = f_s[1] + w[0] * sa - w[2] * ca
        known_s[2] = f_s[2] + pr / cb
        m0 = m.forces_moments(y, np.zeros(3))[3:6]
        f_f = m.f_fast_inertial(w, sig["f_f"])
        f_f += m.moment_accel(m0, self._tmp[0])
        # slow loop
        d_s = self.slow_obs.measure(om, om)
        om_c = ref[0:3]
        om_e = np.subtract(om, om_c, out=sig["Omega_e"])
        sig["Omega_c"][:] = om_c
        pw_e = sig_pow(om_e, g.q1, g.p1)
        pi = np.add(om_e, self._int_s, out=sig["Pi"])
        pw_pi = sig_pow(pi, g.tau1, g.delta1)
        v = -f_s - g.c1 * om_e - g.c2 * pw_e + ref[3:6] - g.zeta1 * pi - g.zeta2 * pw_pi
        if self.compensate:
            v -= d_s
        omega_c = kinematic_inverse(alpha, beta, v, sig["omega_c"])
        if self._first:
            self._omega_d[:] = omega_c
            self._first = False
        omega_d = self._omega_d
        sig["omega_d"][:] = omega_d
        wd_dot = np.multiply(omega_c - omega_d, 1.0 / g.tau_cf, out=sig["omega_d_dot"])
        # fast loop
        d_f = self.fast_obs.measure(w, w)
        w_e = np.subtract(w, omega_d, out=sig["omega_e"])
        pw_we = sig_pow(w_e, g.q1, g.p1)
        s_f = np.add(w_e, self._int_f, out=sig["S"])
        pw_s = sig_pow(s_f, g.tau1, g.delta1)
        acc = -f_f + wd_dot - g.b1 * w_e - g.b2 * pw_we - g.j1 * s_f - g.j2 * pw_s
        if self.compensate:
            acc -= d_f
        m_c = np.dot(self.inertia, acc, out=sig["M_c"])
        # allocation: one correction step about the last deflections, then saturation
        B = m.control_jacobian(alpha, self._B)
        dm_prev = m_prev - m0
        delta_cmd = self._delta + np.linalg.solve(B, m_c - dm_prev)
        sig["delta_cmd"][:] = delta_cmd
        u = np.clip(delta_cmd, -self.lim, self.lim, out=self._u)
        np.greater(np.abs(delta_cmd), self.lim, out=sig["saturated"])
        m_app = np.add(dm_prev, B @ (u - self._delta), out=sig["M_applied"])
        # record, then advance the integrators (forward Euler over the tick)
        sig["d_hat_s"][:] = d_s
        sig["d_hat_f"][:] = d_f
        np.dot(self.inertia, d_f, out=sig["M_hat"])
        sig["pi_hat"][0], sig["ups_hat"][0] = self.slow_obs.pi_hat, self.slow_obs.ups_hat
        sig["lambda_hat"][0], sig["rho_hat"][0] = self.fast_obs.lambda_hat, self.fast_obs.rho_hat
        known_f = np.add(f_f, m.moment_accel(m_app, self._tmp[1]), out=sig["known_f"])
        self.slow_obs.integrate(dt, known_s)
        self.fast_obs.integrate(dt, known_f)
        if not (g.anti_windup and sig["saturated"].any()):
            self._int_s += dt * (g.c1 * om_e + g.c2 * pw_e)
            self._int_f += dt * (g.b1 * w_e + g.b2 * pw_we)
        omega_d += dt * wd_dot
        self._delta[:] = u
        return u.copy()

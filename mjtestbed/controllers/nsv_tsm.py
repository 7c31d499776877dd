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
      the proof is "similar to Theorem 2", so by default (45) is completed as the fast-loop twin of (35). Readings
      (gains fields): fast_law = "printed" keeps M_c = g_f^-1 (-f_f - d_f + omega_d_dot - b1 omega_e), no surface;
      the completion adds -b2 sig(omega_e)^e - j1 S - j2 sig(S)^(tau1/delta1), whose j1 S carries the integral
      action -j1 int (b1 omega_e + b2 sig(omega_e)^e) (fast_integral = False drops it); fast_exponent picks
      e = q1/p1 (the twin of (28)) or tau/delta.
  allocation: M_c -> [delta_a, delta_e, delta_r] through the nominal moment Jacobian B(alpha) (reference §5.2),
      one correction step about the last deflections: delta = delta_prev + B^-1 (M_c - (M(delta_prev) - M(0))),
      then saturation at +/-delta_limit. The observers are fed the moment of the applied (saturated) deflections.
The observers run in both schemes (their estimates are recorded); only `fuzzy-ado-tsm` feeds them back (in the
loops named by `compensation`). `anti_windup` (mjtestbed extension) freezes the integrals of the loops named by
`anti_windup_loops` while any surface saturates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjtestbed.controllers import nsv_kernels as K
from mjtestbed.errors import ConfigError, check_positive
from mjtestbed.models.nsv import DEG, NSVModel, NSVParams
from mjtestbed.observers.fuzzy_ado import FastADO, SlowADO, check_odd_ratio
from mjtestbed.observers.fuzzy_basis import grid_basis

SCHEMES = ("fuzzy-ado-tsm", "tsm")
FAST_LAWS = ("completed", "printed")
FAST_EXPONENTS = ("q1/p1", "tau/delta")
LOOPS = ("both", "slow", "fast")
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
    # readings of the truncated fast law (45) (registered holes, mjtestbed.experiments.scenarios.nsv):
    fast_law: str = "completed"   # "printed": -b1 omega_e only; "completed": fast twin of (35) (module docstring)
    fast_exponent: str = "q1/p1"  # exponent on omega_e in the completed law: "q1/p1" (as (28)) or "tau/delta"
    fast_integral: bool = True    # completed law: False drops the integral from S (S = omega_e), isolating runs
    anti_windup: bool = False     # mjtestbed extension: freeze surface integrals while a surface saturates
    anti_windup_loops: str = "both"  # which loops' integrals anti_windup freezes: "both", "slow" or "fast"
    compensation: str = "both"    # fuzzy-ado-tsm: which loops subtract their estimate (isolating runs: "slow", "fast")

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
        for name, allowed in (("fast_law", FAST_LAWS), ("fast_exponent", FAST_EXPONENTS),
                              ("anti_windup_loops", LOOPS), ("compensation", LOOPS)):
            if getattr(self, name) not in allowed:
                raise ConfigError(f"scheme_params.{name}: {getattr(self, name)!r} is not one of "
                                  f"{', '.join(allowed)}")
        if self.delta_limit_deg > 20.0:
            raise ConfigError(f"scheme_params.delta_limit_deg: at most 20 deg (fits' range), got "
                              f"{self.delta_limit_deg}")


class NSVTerminalSliding:
    """Scheme `fuzzy-ado-tsm` (compensate=True) or `tsm` (compensate=False). Reference layout (9,):
    [alpha_c, beta_c, mu_c, alpha_c_dot, beta_c_dot, mu_c_dot, raw commands (3)] (rad, rad/s).

    The tick is compiled (controllers/nsv_kernels.py: scheme_step); this object owns its state X, gains G, the
    signal buffer (signals() are views of it) and the observers' and nominal model's buffers; `kernel_args` is what
    scheme_step takes after (y, ref) (the kernel interface, experiments/lean.py)."""

    paper = "nsv"        # the paper it implements: whose readings apply (experiments/readings.py)
    kernel = staticmethod(K.scheme_step)

    def __init__(self, gains: NSVGains, dt: float, model_params: NSVParams, *, compensate: bool = True):
        self.g = gains
        self.dt = dt
        self.compensate = compensate
        self.model = NSVModel(model_params)       # the nominal model, used as given
        self.inertia = self.model.inertia
        self.lim = gains.delta_limit_deg * DEG
        g = gains
        self.slow_obs = SlowADO(grid_basis(g.slow_basis_span, g.fuzzy_sets), sigma=g.sigma, a1=g.a1, a2=g.a2,
                                gamma1=g.gamma1, gamma2=g.gamma2, h1=g.h1, h2=g.h2, pi0=g.pi0, ups0=g.ups0,
                                theta_rate=g.theta_rate, theta_leak=g.theta_leak)
        self.fast_obs = FastADO(grid_basis(g.fast_basis_span, g.fuzzy_sets), alpha=g.alpha, beta=g.beta,
                                tau=g.tau, delta=g.delta, r1=g.r1, r2=g.r2, w1=g.w1, w2=g.w2, k1=g.k1, k2=g.k2,
                                lambda0=g.lambda0, rho0=g.rho0, theta_rate=g.theta_rate, theta_leak=g.theta_leak)
        self._buf = np.zeros(K.NSIG)     # every float signal is a view into this buffer
        self.layout = {name: slice(3 * i, 3 * i + 3) for i, name in enumerate(K.SIGNAL_VECTORS)}
        n3 = 3 * len(K.SIGNAL_VECTORS)
        self.layout.update({name: slice(n3 + i, n3 + i + 1) for i, name in enumerate(K.SIGNAL_SCALARS)})
        self.sig = {name: self._buf[sl] for name, sl in self.layout.items()}
        self.sig["saturated"] = np.zeros(3, dtype=bool)
        completed = gains.fast_law == "completed"
        aw = gains.anti_windup
        G = np.zeros(K.NG)
        G[:K.INERTIA] = (g.c1, g.c2, g.zeta1, g.zeta2, g.b1, g.b2, g.j1, g.j2, g.q1 / g.p1, g.tau1 / g.delta1,
                         g.q1 / g.p1 if g.fast_exponent == "q1/p1" else g.tau / g.delta, 1.0 / g.tau_cf, self.lim,
                         dt, completed, completed and g.fast_integral,
                         compensate and g.compensation in ("both", "slow"),
                         compensate and g.compensation in ("both", "fast"),
                         aw and g.anti_windup_loops in ("both", "slow"), aw and g.anti_windup_loops in ("both", "fast"))
        G[K.INERTIA:] = self.inertia.ravel()
        self.G = G
        self.X = np.zeros(K.NX)
        self.u = np.zeros(3)
        so, fo, m = self.slow_obs, self.fast_obs, self.model
        # scheme_step's arguments after (y, ref): the buffers it reads and writes
        self.kernel_args = (self.X, self.G, self._buf, self.sig["saturated"], self.u,
                            so.S, so.SP, so.theta, so.xi, so.basis.centres, so.basis.inv_2w2, so.basis._mu,
                            fo.F, fo.FP, fo.theta, fo.xi, fo.basis.centres, fo.basis.inv_2w2, fo.basis._mu,
                            m.kp, m.aero.big, m.aero.zero_slope, m.cnt, m._pre, np.zeros(160), np.zeros((3, 3)))
        self._reset_state()

    def _reset_state(self) -> None:
        self.X[:] = 0.0
        self.X[K.X_FIRST] = 1.0

    # -- Scheme interface ------------------------------------------------------------------------------------------
    def reset(self, t0: float, y0: np.ndarray) -> None:
        y0 = np.asarray(y0, dtype=float)
        self._reset_state()
        self.slow_obs.reset(y0[:3])
        self.fast_obs.reset(y0[3:])
        self._buf[:] = 0.0
        self.sig["saturated"][:] = False

    def signals(self):
        return self.sig

    def step(self, t: float, y: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """One tick of (35) and (45) with the observers and the allocation (module docstring), compiled."""
        K.scheme_step(np.asarray(y, dtype=float), np.asarray(ref, dtype=float), *self.kernel_args)
        return self.u.copy()

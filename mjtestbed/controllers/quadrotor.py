"""Scheme `actor-critic-nndo-etc`: Wang et al. (RIMNI 2026), Sec. 3, for all six channels at once.

Channels i = 1..6 are (phi, theta, psi, z, x, y) as in eq. (2); every per-channel array has shape (6,).
Per control tick (period dt):
    E1 = X1 - r,  v1 = -kappa1 E1 + rdot (25),  varsigma = vc - v1,  E2 = X2 - vc (8)
    Dhat from the NNDO (19), Fa = W_a^T S(Z) (16),  omega = [||W_c||, ||W_a||] (from (33))
    v2 = -G^-1 (kappa2 E2 + E2/2 + Fa + Dhat + E2 Lambda_hat^T omega)       (35)
    U_bar = -(1 + rho) (v2 tanh(E2 G v2 / tau) + gamma1 tanh(E2 G gamma1 / tau))   (37)
    U = U_bar(t_k), events by the relative threshold (38)-(39)
then the filter (9), SPEM/NNDO (17)/(19), actor-critic (23)-(24) and Lambda_hat (36) advance by dt (forward Euler).
Plant input: u_l = (U4 + m g)/(cos phi cos theta) (the inverse of U4's definition in (2); `lift="norm"` uses
||(U4 + m g, U5, U6)|| instead), (u_phi, u_theta, u_psi) = (U1, U2, U3); attitude references from (4). For the
decoupled plant (eq. (3)) the plant input is U itself (`channel_inputs=True`).
The per-tick arithmetic is compiled: controllers/quadrotor_kernels.py, with the RBF, NNDO, actor-critic and trigger
kernels beside their objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.controllers import quadrotor_kernels as K
from mjtestbed.controllers.event_trigger import RelativeThresholdTrigger
from mjtestbed.errors import ConfigError, check_positive
from mjtestbed.models.quadrotor import QuadrotorParams
from mjtestbed.observers.actor_critic import ActorCritic
from mjtestbed.observers.nndo import SerialParallelNNDO
from mjtestbed.observers.rbf import GaussianRBF, diagonal_centres

CHANNELS = ("phi", "theta", "psi", "z", "x", "y")
_SIX = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class QuadrotorGains:
    """Sec. 4 gains (per channel in the order phi, theta, psi, z, x, y) and the choices the paper leaves open."""

    sigma: _SIX = (0.5,) * 6                          # filter (9)
    p1: _SIX = (6.0, 6.0, 6.0, 4.0, 4.0, 4.0)          # SPEM (17)
    p2: _SIX = (10.0, 10.0, 10.0, 5.0, 5.0, 5.0)
    c: _SIX = (10.0, 10.0, 10.0, 5.0, 5.0, 5.0)        # NNDO (19)
    gamma_a: _SIX = (20.0,) * 6                        # Gamma_ai = diag{20, ...}
    gamma_c: _SIX = (10.0,) * 6                        # Gamma_ci = diag{10, ...}
    upsilon: _SIX = (10.0,) * 6                        # Upsilon_i = diag{10, ...}
    eta1: float = 2.0
    eta2: float = 2.0
    eta3: float = 1.0
    kappa1: _SIX = (2.5, 2.5, 2.5, 2.0, 2.0, 2.0)      # (25)
    kappa2: _SIX = (30.0, 30.0, 30.0, 5.0, 5.0, 5.0)   # (35)
    rho: float = 0.01                                  # (37)-(39)
    tau: float = 0.1
    gamma1: float = 0.11
    gamma2: float = 0.01
    # Open in the paper (docs/assumptions.md):
    rbf_nodes: int = 6             # six weights per network, read from the size of Gamma_ai = diag{20 x 6}
    rbf_span: float = 2.5          # centres on the diagonal of [-span, span]^3 of Z = [E1, E2, varsigma]
    rbf_width: float = 2.0
    ref_derivative_tau: float = 0.02   # s, dirty-derivative time constant for r_phi, r_theta from (4)
    # r_phi, r_theta at tick 0: "eq4": (4) with the first inputs U4..U6 (which do not depend on them); "zero": zero,
    # (4) from tick 1 on (a step of about -1 rad at tick 1, a ~50 rad/s kick through the dirty derivative).
    attitude_reference_start: str = "eq4"
    lift: str = "inverse"      # u_l = (U4 + m g)/(cos phi cos theta), the inverse of (2); "norm": ||(U4 + m g, U5, U6)||
    # The controller's model (mass, gravity, arm, inertia) is the scenario's nominal model, not a gain.

    def __post_init__(self):
        for name in ("sigma", "p1", "p2", "c", "gamma_a", "gamma_c", "upsilon", "kappa1", "kappa2"):
            v = getattr(self, name)
            if len(v) != 6 or not all(math.isfinite(x) and x > 0 for x in v):
                raise ConfigError(f"scheme_params.{name}: six positive values needed (phi, theta, psi, z, x, y), "
                                  f"got {v}")
        check_positive("scheme_params", eta1=self.eta1, eta2=self.eta2, eta3=self.eta3, tau=self.tau,
                       gamma1=self.gamma1, gamma2=self.gamma2, rbf_span=self.rbf_span, rbf_width=self.rbf_width,
                       ref_derivative_tau=self.ref_derivative_tau)
        if not 0 < self.rho < 1:
            raise ConfigError(f"scheme_params.rho: must lie in (0, 1), got {self.rho}")
        if not self.gamma1 > self.gamma2 / (1 - self.rho):
            raise ConfigError(f"scheme_params.gamma1: must exceed gamma2/(1 - rho) = "
                              f"{self.gamma2 / (1 - self.rho):.6g} (paper, after (39)), got {self.gamma1}")
        if self.attitude_reference_start not in ("eq4", "zero"):
            raise ConfigError(f"scheme_params.attitude_reference_start: 'eq4' or 'zero', got "
                              f"{self.attitude_reference_start!r}")
        if self.lift not in ("inverse", "norm"):
            raise ConfigError(f"scheme_params.lift: 'inverse' or 'norm', got {self.lift!r}")
        if not (isinstance(self.rbf_nodes, int) and self.rbf_nodes >= 1):
            raise ConfigError(f"scheme_params.rbf_nodes: must be a positive integer, got {self.rbf_nodes}")


class _Arena:
    """Zeroed float arrays cut from one contiguous block (the tick's data in few cache lines: the physics step in
    between evicts it); past the block's end, arrays of their own."""

    def __init__(self, size: int):
        self.mem, self.at = np.zeros(size), 0

    def __call__(self, shape) -> np.ndarray:
        n = math.prod(np.atleast_1d(shape))
        if self.at + n > self.mem.size:
            return np.zeros(shape)
        self.at += n
        return self.mem[self.at - n:self.at].reshape(shape)


class ActorCriticNNDOETC:
    """The paper's observer-controller. Input y: the full state (12,) of mjtestbed.models.quadrotor.

    ref: [r_x, r_y, r_z, r_psi, rdot_x, rdot_y, rdot_z, rdot_psi] (m, rad, m/s, rad/s).
    Output: [u_l, u_phi, u_theta, u_psi] in N, or with channel_inputs the channel inputs U (6,) in N (the decoupled
    plant of eq. (3)).
    The tick is compiled (controllers/quadrotor_kernels.py: scheme_step); this object owns its state X, constants
    P, the signal buffer (signals() are views of it, `layout` maps names to its slices) and the RBF, NNDO,
    actor-critic and trigger objects whose buffers the kernel advances; `kernel_args` is what scheme_step takes
    after (y, ref) (the kernel interface, experiments/lean.py).
    model: the nominal model of eq. (2), mass (kg), gravity (m/s^2), arm (m), inertia (3,) (kg m^2) of a
    QuadrotorParams (the scenario's `nominal`; the plant may differ).
    """

    paper = "quadrotor"        # the paper it implements: whose readings apply (experiments/readings.py)
    kernel = staticmethod(K.scheme_step)

    def __init__(self, gains: QuadrotorGains, dt: float, channel_inputs: bool = False, *,
                 model: QuadrotorParams = QuadrotorParams()):
        g, m = gains, model
        self.gains, self.model, self.dt, self.channel_inputs = g, m, dt, channel_inputs
        ix, iy, iz = m.inertia
        self.G = np.array([m.arm / ix, m.arm / iy, m.arm / iz, 1 / m.mass, 1 / m.mass, 1 / m.mass])  # eq. (2)
        self.mg = m.mass * m.gravity
        arr = lambda v: np.asarray(v, dtype=float)  # noqa: E731
        n = g.rbf_nodes
        alloc = _Arena(K.NP + K.NX + K.NSIG + 18 + 6 + 4 * n + 6 * n + 54 + 24 + 12 * n + 12 + 19)
        P = self.P = alloc(K.NP)
        for at, row in ((K.P_G, self.G), (K.P_KAPPA1, arr(g.kappa1)), (K.P_KAPPA2_HALF, arr(g.kappa2) + 0.5),
                        (K.P_MINUS_INV_G, -1.0 / self.G), (K.P_G_OVER_TAU, self.G / g.tau),
                        (K.P_DT_OVER_SIGMA, dt / arr(g.sigma)), (K.P_DT_OVER_UPSILON, dt / arr(g.upsilon)),
                        (K.P_LAM_DECAY, 1.0 - dt * g.eta3 / arr(g.upsilon))):
            P[at:at + 6] = row
        P[K.P_MG:] = (self.mg, g.gamma1, g.rho, g.ref_derivative_tau, dt, g.attitude_reference_start == "eq4",
                      g.lift == "norm", channel_inputs)
        self.rbf = GaussianRBF(diagonal_centres(n, 3, g.rbf_span), g.rbf_width, 6, alloc)
        self.nndo = SerialParallelNNDO(g.p1, g.p2, g.c, alloc)
        self.nn = ActorCritic(6, n, g.gamma_a, g.gamma_c, (g.eta1,) * 6, (g.eta2,) * 6, dt, alloc)
        self.trigger = RelativeThresholdTrigger(np.full(6, g.rho), np.full(6, g.gamma2), alloc)
        X = self.X = alloc(K.NX)
        self.vc, self.v1 = X[K.X_VC:K.X_VC + 6], X[K.X_V1:K.X_V1 + 6]
        self.lam = X[K.X_LAM:K.X_LAM + 12].reshape(6, 2)
        self.omega = X[K.X_OMEGA:K.X_OMEGA + 12].reshape(6, 2)
        self.r, self.rdot = X[K.X_R:K.X_R + 6], X[K.X_RDOT:K.X_RDOT + 6]
        self.r_att_filtered = X[K.X_RATT_F:K.X_RATT_F + 2]
        self.z_in = alloc((6, 3))
        self.s = self.rbf._out
        self.u_plant = alloc(6 if channel_inputs else 4)
        self._buf = alloc(K.NSIG)
        self.layout, at = {}, 0
        for name, width in K.SIGNALS:
            self.layout[name] = slice(at, at + width)
            at += width
        self._sig = {name: self._buf[sl] for name, sl in self.layout.items()}
        rbf, nn, tr = self.rbf, self.nn, self.trigger
        # scheme_step's arguments after (y, ref): the buffers it reads and writes
        self.kernel_args = (X, P, self._buf, self.z_in, self.s, rbf._two_c_over_b2, rbf._c2_over_b2, rbf.inv_b2,
                            self.nndo.S, self.nndo.Q, nn.W, nn.O, nn.R, tr.rho, tr.gamma2, tr.held, tr.fired,
                            tr.first, self.u_plant)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.trigger.reset()
        self.nn.reset()
        self.X[:] = 0.0            # started = 0: v_c and the NNDO start from the first tick's errors
        self._buf[:] = 0.0

    def step(self, t: float, y: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """One tick of (4), (25), (9), (35), (37)-(39) with the NNDO and actor-critic (module docstring), compiled."""
        K.scheme_step(np.asarray(y, dtype=float), np.asarray(ref, dtype=float), *self.kernel_args)
        return self.u_plant.copy()

    def signals(self):
        return self._sig

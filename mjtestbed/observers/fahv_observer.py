"""Reduced-order observer of the FAHV's flight-path angle and angle of attack, TP eqs. (27)-(28).

    gamma_hat' = F_gamma + g_gamma alpha_hat + l_gamma (hdot / V - gamma_hat)                 (27)
    alpha_hat' = F_alpha - g_gamma alpha_hat + g_alpha q + l_alpha (hdot / V - gamma_hat)     (28)

F_gamma, F_alpha come from the caller: IT2 fuzzy approximations (TP's scheme) or the nominal model (this project's
Luenberger-type baseline), or the true model terms (tests). Units: rad, rad/s, ft/s, ft.

TP does not say where hdot comes from (only V, h, q are measured): here a second-order low-pass differentiator of
the measured h (HdotFilter) provides it (docs/assumptions/fahv.md).

The updates are compiled (observers/fahv_observer_kernels.py); the objects own their coefficient and state buffers.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.observers import fahv_observer_kernels as K


@functools.lru_cache(maxsize=64)
def _zoh(omega: float, zeta: float, dt: float) -> np.ndarray:
    """expm([[A, B], [0, 0]] dt) (3, 3) of the filter x1'' = -2 zeta w x1' - w^2 (x1 - u): its exact ZOH
    discretisation, computed once per (omega, zeta, dt) (read-only; the same few filters are built for every run)."""
    from scipy.linalg import expm       # here: scipy's import is most of the FAHV scenarios' build time

    A = np.array([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]])
    B = np.array([[0.0], [omega * omega]])
    E = expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    E.setflags(write=False)
    return E


class SecondOrderFilter:
    """x1'' = -2 zeta w x1' - w^2 (x1 - u): output (x1, x1'), discretised exactly for u held over dt (ZOH).

    Used as the command filters of the backstepping design and as the altitude differentiator. Scalar channel.
    Coefficients `coef` (6,) and state `s` = [x1, x2] for observers/fahv_observer_kernels.py; state: a float64
    buffer of at least 2 to hold s in (a view, e.g. into a scheme's state vector), None: its own.
    """

    def __init__(self, omega: float, zeta: float, dt: float, state: np.ndarray | None = None):
        if not (math.isfinite(omega) and omega > 0 and math.isfinite(zeta) and zeta > 0):
            raise ConfigError(f"second-order filter: omega > 0 and zeta > 0 needed, got {omega}, {zeta}")
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError(f"second-order filter: dt must be positive, got {dt}")
        E = _zoh(float(omega), float(zeta), float(dt))
        self.Phi = E[:2, :2].copy()
        self.Gam = E[:2, 2].copy()
        self.coef = np.r_[self.Phi.ravel(), self.Gam]
        self.s = np.zeros(2) if state is None else state

    @property
    def x1(self) -> float:
        return float(self.s[0])

    @property
    def x2(self) -> float:
        return float(self.s[1])

    def reset(self, x1: float, x2: float = 0.0) -> None:
        self.s[0], self.s[1] = x1, x2

    def update(self, u: float) -> None:
        """Advance one dt with input u held."""
        K.filter_update(self.coef, self.s, float(u))


class HdotFilter:
    """Altitude rate from measured altitude samples: backward difference (h_k - h_{k-1}) / dt through a
    second-order low-pass (omega rad/s, zeta), discretised exactly. Exact for ramps (delay dt/2 + 2 zeta/omega).

    (Differentiating h with the x2 state of a second-order filter fed the sampled h is not: with omega dt ~ 1 the
    filter settles inside each held sample and its sampled x2 underestimates hdot, by 31 % at omega = 200 rad/s,
    dt = 10 ms.) Output `value` (ft/s). State `s` = [x1, x2, h_prev] (state: a buffer of at least 3 to hold it).
    """

    def __init__(self, omega: float, zeta: float, dt: float, state: np.ndarray | None = None):
        self.s = np.zeros(3) if state is None else state
        self.lp = SecondOrderFilter(omega, zeta, dt, state=self.s[:2])
        self.dt = float(dt)

    def reset(self, h0: float, hdot0: float = 0.0) -> None:
        self.s[2] = h0
        self.lp.reset(hdot0, 0.0)

    @property
    def value(self) -> float:
        return self.lp.x1

    def update(self, h: float) -> None:
        """Take the sample h (ft) of the current tick; value then estimates hdot at this tick."""
        K.hdot_update(self.lp.coef, self.s, self.dt, float(h))


class ReducedOrderObserver:
    """TP eqs. (27)-(28), forward Euler over the control period. State `x` = [gamma_hat, alpha_hat] (rad; state: a
    buffer of at least 2 to hold it).

    L = (l_gamma, l_alpha) (1/s), e.g. TP eq. (63) or mjtestbed.controllers.lmi.design_observer_gain().
    """

    def __init__(self, L, gamma_hat0: float = 0.0, alpha_hat0: float = 0.0, state: np.ndarray | None = None):
        L = np.asarray(L, dtype=float)
        if L.shape != (2,) or not np.all(np.isfinite(L)):
            raise ConfigError(f"observer L: expected two finite gains, got {L.tolist()}")
        self.L = L.copy()
        self.l_gamma, self.l_alpha = float(L[0]), float(L[1])
        self.gamma_hat0, self.alpha_hat0 = float(gamma_hat0), float(alpha_hat0)
        self.x = np.zeros(2) if state is None else state
        self.reset()

    @property
    def gamma_hat(self) -> float:
        return float(self.x[0])

    @property
    def alpha_hat(self) -> float:
        return float(self.x[1])

    def reset(self) -> None:
        self.x[0], self.x[1] = self.gamma_hat0, self.alpha_hat0

    def innovation(self, hdot: float, V: float) -> float:
        """hdot / V - gamma_hat (rad)."""
        return hdot / V - self.gamma_hat

    def derivative(self, F_gamma, F_alpha, g_gamma, g_alpha, q, nu) -> tuple[float, float]:
        """(gamma_hat', alpha_hat') of eqs. (27)-(28) for innovation nu = hdot/V - gamma_hat."""
        return K.observer_derivative(self.L, self.x, float(F_gamma), float(F_alpha), float(g_gamma),
                                     float(g_alpha), float(q), float(nu))

    def step(self, dt, F_gamma, F_alpha, g_gamma, g_alpha, q, nu) -> None:
        K.observer_step(self.L, self.x, float(dt), float(F_gamma), float(F_alpha), float(g_gamma), float(g_alpha),
                        float(q), float(nu))

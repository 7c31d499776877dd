"""Reduced-order observer of the FAHV's flight-path angle and angle of attack, TP eqs. (27)-(28).

    gamma_hat' = F_gamma + g_gamma alpha_hat + l_gamma (hdot / V - gamma_hat)                 (27)
    alpha_hat' = F_alpha - g_gamma alpha_hat + g_alpha q + l_alpha (hdot / V - gamma_hat)     (28)

F_gamma, F_alpha come from the caller: IT2 fuzzy approximations (TP's scheme) or the nominal model (this project's
Luenberger-type baseline), or the true model terms (tests). Units: rad, rad/s, ft/s, ft.

TP does not say where hdot comes from (only V, h, q are measured): here a second-order low-pass differentiator of
the measured h (HdotFilter) provides it (docs/assumptions/fahv.md).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from mjtestbed.errors import ConfigError


class SecondOrderFilter:
    """x1'' = -2 zeta w x1' - w^2 (x1 - u): output (x1, x1'), discretised exactly for u held over dt (ZOH).

    Used as the command filters of the backstepping design and as the altitude differentiator. Scalar channel.
    """

    def __init__(self, omega: float, zeta: float, dt: float):
        if not (math.isfinite(omega) and omega > 0 and math.isfinite(zeta) and zeta > 0):
            raise ConfigError(f"second-order filter: omega > 0 and zeta > 0 needed, got {omega}, {zeta}")
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigError(f"second-order filter: dt must be positive, got {dt}")
        A = np.array([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]])
        B = np.array([[0.0], [omega * omega]])
        E = expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
        self.Phi = E[:2, :2]
        self.Gam = E[:2, 2]
        (self._a, self._b), (self._c, self._d) = self.Phi.tolist()
        self._g0, self._g1 = self.Gam.tolist()
        self.x1 = 0.0
        self.x2 = 0.0

    def reset(self, x1: float, x2: float = 0.0) -> None:
        self.x1, self.x2 = float(x1), float(x2)

    def update(self, u: float) -> None:
        """Advance one dt with input u held."""
        x1, x2 = self.x1, self.x2
        self.x1 = self._a * x1 + self._b * x2 + self._g0 * u
        self.x2 = self._c * x1 + self._d * x2 + self._g1 * u


class HdotFilter:
    """Altitude rate from measured altitude samples: backward difference (h_k - h_{k-1}) / dt through a
    second-order low-pass (omega rad/s, zeta), discretised exactly. Exact for ramps (delay dt/2 + 2 zeta/omega).

    (Differentiating h with the x2 state of a second-order filter fed the sampled h is not: with omega dt ~ 1 the
    filter settles inside each held sample and its sampled x2 underestimates hdot, by 31 % at omega = 200 rad/s,
    dt = 10 ms.) Output `value` (ft/s).
    """

    def __init__(self, omega: float, zeta: float, dt: float):
        self.lp = SecondOrderFilter(omega, zeta, dt)
        self.dt = float(dt)
        self._h_prev = 0.0

    def reset(self, h0: float, hdot0: float = 0.0) -> None:
        self._h_prev = float(h0)
        self.lp.reset(hdot0, 0.0)

    @property
    def value(self) -> float:
        return self.lp.x1

    def update(self, h: float) -> None:
        """Take the sample h (ft) of the current tick; value then estimates hdot at this tick."""
        self.lp.update((h - self._h_prev) / self.dt)
        self._h_prev = h


class ReducedOrderObserver:
    """TP eqs. (27)-(28), forward Euler over the control period. State [gamma_hat, alpha_hat] (rad).

    L = (l_gamma, l_alpha) (1/s), e.g. TP eq. (63) or mjtestbed.controllers.lmi.design_observer_gain().
    """

    def __init__(self, L, gamma_hat0: float = 0.0, alpha_hat0: float = 0.0):
        L = np.asarray(L, dtype=float)
        if L.shape != (2,) or not np.all(np.isfinite(L)):
            raise ConfigError(f"observer L: expected two finite gains, got {L.tolist()}")
        self.l_gamma, self.l_alpha = float(L[0]), float(L[1])
        self.gamma_hat0, self.alpha_hat0 = float(gamma_hat0), float(alpha_hat0)
        self.gamma_hat, self.alpha_hat = self.gamma_hat0, self.alpha_hat0

    def reset(self) -> None:
        self.gamma_hat, self.alpha_hat = self.gamma_hat0, self.alpha_hat0

    def innovation(self, hdot: float, V: float) -> float:
        """hdot / V - gamma_hat (rad)."""
        return hdot / V - self.gamma_hat

    def derivative(self, F_gamma, F_alpha, g_gamma, g_alpha, q, nu) -> tuple[float, float]:
        """(gamma_hat', alpha_hat') of eqs. (27)-(28) for innovation nu = hdot/V - gamma_hat."""
        return (F_gamma + g_gamma * self.alpha_hat + self.l_gamma * nu,
                F_alpha - g_gamma * self.alpha_hat + g_alpha * q + self.l_alpha * nu)

    def step(self, dt, F_gamma, F_alpha, g_gamma, g_alpha, q, nu) -> None:
        dg, da = self.derivative(F_gamma, F_alpha, g_gamma, g_alpha, q, nu)
        self.gamma_hat += dt * dg
        self.alpha_hat += dt * da

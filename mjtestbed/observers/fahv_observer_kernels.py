"""Compiled FAHV observer and filters (numba): the reduced-order observer TP (27)-(28), the second-order filter's
exact (ZOH) update and the altitude differentiator. The only implementation of these updates; the objects of
observers/fahv_observer.py own the buffers and call them.

Filter coefficients c (6,) = [Phi_00, Phi_01, Phi_10, Phi_11, Gamma_0, Gamma_1]; filter state s = [x1, x2]
(a differentiator's: [x1, x2, h_prev]); observer state xh = [gamma_hat, alpha_hat], gains L = [l_gamma, l_alpha].
"""

from __future__ import annotations

from mjtestbed.kernels import njit


@njit(cache=True)
def filter_update(c, s, u):
    """Advance the filter x1'' = -2 zeta w x1' - w^2 (x1 - u) one period with u held: s[:2] <- Phi s[:2] + Gamma u."""
    x1, x2 = s[0], s[1]
    s[0] = c[0] * x1 + c[1] * x2 + c[4] * u
    s[1] = c[2] * x1 + c[3] * x2 + c[5] * u


@njit(cache=True)
def hdot_update(c, s, dt, h):
    """Altitude differentiator: the backward difference (h - h_prev) / dt through the filter; s[2] <- h."""
    filter_update(c, s, (h - s[2]) / dt)
    s[2] = h


@njit(cache=True)
def observer_derivative(L, xh, F_gamma, F_alpha, g_gamma, g_alpha, q, nu):
    """(gamma_hat', alpha_hat') of TP (27)-(28) for the innovation nu = hdot / V - gamma_hat."""
    ah = xh[1]
    return (F_gamma + g_gamma * ah + L[0] * nu,                       # (27)
            F_alpha - g_gamma * ah + g_alpha * q + L[1] * nu)         # (28)


@njit(cache=True)
def observer_step(L, xh, dt, F_gamma, F_alpha, g_gamma, g_alpha, q, nu):
    """One forward-Euler step of TP (27)-(28) over dt, in place."""
    dg, da = observer_derivative(L, xh, F_gamma, F_alpha, g_gamma, g_alpha, q, nu)
    xh[0] += dt * dg
    xh[1] += dt * da

"""Compiled SPEM (17) and NNDO (19) of Wang et al. (RIMNI 2026) (numba): the only implementation of
SerialParallelNNDO's arithmetic (observers/nndo.py).

State S (6, channels), rows E1hat, E2hat, varpi, Z1, Z2, Dhat; gains Q (3, channels), rows p1, p2, c.
"""

from __future__ import annotations

from mjtestbed.kernels import njit

E1_HAT, E2_HAT, VARPI, Z1, Z2, D_HAT = range(6)
P1, P2, C = range(3)


@njit(cache=True)
def measure(S, Q, e1, e2):
    """Z1 = E1 - E1hat, Z2 = E2 - E2hat, Dhat = c E2 + varpi (19) for the current errors e1, e2 (channels,)."""
    for i in range(S.shape[1]):
        S[Z1, i] = e1[i] - S[E1_HAT, i]
        S[Z2, i] = e2[i] - S[E2_HAT, i]
        S[D_HAT, i] = Q[C, i] * e2[i] + S[VARPI, i]


@njit(cache=True)
def reset(S, Q, e1, e2):
    """Zero prediction errors and zero disturbance estimate: E1hat = E1, E2hat = E2, varpi = -c E2."""
    for i in range(S.shape[1]):
        S[E1_HAT, i] = e1[i]
        S[E2_HAT, i] = e2[i]
        S[VARPI, i] = -Q[C, i] * e2[i]
    measure(S, Q, e1, e2)


@njit(cache=True)
def integrate(S, Q, dt, e2, varsigma, v1_minus_rdot, g_u, fa):
    """Forward Euler over dt of
    (17)  dE1hat = p1 Z1 + E2 + varsigma + v1 - rdot,   dE2hat = p2 Z2 + G U + Fa + Dhat,
    (19)  dvarpi = Z2 + E2 - c (varpi + c E2 + G U + Fa),
    with the applied input term g_u = G U and the actor output fa (channels,)."""
    for i in range(S.shape[1]):
        c = Q[C, i]
        d_e1 = Q[P1, i] * S[Z1, i] + e2[i] + varsigma[i] + v1_minus_rdot[i]
        d_e2 = Q[P2, i] * S[Z2, i] + g_u[i] + fa[i] + S[D_HAT, i]
        d_varpi = S[Z2, i] + e2[i] - c * (S[VARPI, i] + c * e2[i] + g_u[i] + fa[i])
        S[E1_HAT, i] += dt * d_e1
        S[E2_HAT, i] += dt * d_e2
        S[VARPI, i] += dt * d_varpi

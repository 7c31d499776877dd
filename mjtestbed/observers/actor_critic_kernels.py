"""Compiled actor and critic networks of Wang et al. (RIMNI 2026), eqs. (16), (22)-(24) (numba): the only
implementation of ActorCritic's arithmetic (observers/actor_critic.py).

Weights W (2, channels, n): W[0] = W_a, W[1] = W_c; outputs O (2, channels): O[0] = Fa, O[1] = W_c^T S; rates
R (4, channels): dt Gamma_a, dt Gamma_c, 1 - dt Gamma_a eta1, 1 - dt Gamma_c eta2.
"""

from __future__ import annotations

from mjtestbed.kernels import njit


@njit(cache=True)
def actor(W, O, s):
    """Fa = W_a^T S (16) per channel into O[0]; s (channels, n)."""
    for i in range(s.shape[0]):
        acc = 0.0
        for j in range(s.shape[1]):
            acc += W[0, i, j] * s[i, j]
        O[0, i] = acc


@njit(cache=True)
def integrate(W, O, R, s, z2, e2):
    """Forward Euler over dt of both weight sets (the actor output O[0] from the last `actor` call):
    zeta_hat = Z2 + E2^2 W_c^T S                      (22)
    dW_a = Gamma_a [(zeta_hat + E2) S - eta1 W_a]      (23)
    dW_c = -Gamma_c [E2^2 S (W_a^T S) + eta2 W_c]       (24)"""
    for i in range(s.shape[0]):
        e2sq = e2[i] * e2[i]
        acc = 0.0
        for j in range(s.shape[1]):
            acc += W[1, i, j] * s[i, j]
        O[1, i] = acc
        zeta_hat = z2[i] + e2sq * acc
        learn_a = R[0, i] * (zeta_hat + e2[i])
        learn_c = R[1, i] * e2sq * O[0, i]
        for j in range(s.shape[1]):
            W[0, i, j] = W[0, i, j] * R[2, i] + learn_a * s[i, j]
            W[1, i, j] = W[1, i, j] * R[3, i] - learn_c * s[i, j]

"""Actor and critic RBF networks with the update laws of Wang et al. (RIMNI 2026), eqs. (16), (22)-(24).

Vectorised over channels: weights have shape (channels, n), the shared basis S(Z) has shape (channels, n).
"""

from __future__ import annotations

import numpy as np


class ActorCritic:
    """Actor Fa = W_a^T S (16); critic signal zeta_hat = Z2 + E2^2 W_c^T S (22);

    dW_a = Gamma_a [(zeta_hat + E2) S - eta1 W_a]   (23)
    dW_c = -Gamma_c [E2^2 S (W_a^T S) + eta2 W_c]    (24)
    The critic uses the actor's basis (assumed; the paper does not distinguish them). Forward Euler at dt.
    """

    def __init__(self, channels: int, n: int, gamma_a, gamma_c, eta1, eta2):
        self.gamma_a = np.asarray(gamma_a, dtype=float)[:, None]
        self.gamma_c = np.asarray(gamma_c, dtype=float)[:, None]
        self.eta1 = np.asarray(eta1, dtype=float)[:, None]
        self.eta2 = np.asarray(eta2, dtype=float)[:, None]
        self.w_a = np.zeros((channels, n))
        self.w_c = np.zeros((channels, n))
        self.fa = np.zeros(channels)
        self.critic = np.zeros(channels)

    def reset(self) -> None:
        self.w_a[:] = 0.0
        self.w_c[:] = 0.0
        self.fa[:] = 0.0
        self.critic[:] = 0.0

    def actor(self, s: np.ndarray) -> np.ndarray:
        """Actor output W_a^T S, shape (channels,)."""
        np.vecdot(self.w_a, s, out=self.fa)
        return self.fa

    def integrate(self, dt: float, s: np.ndarray, z2: np.ndarray, e2: np.ndarray) -> None:
        """Advance both weight sets by dt (uses the actor output from the last `actor` call)."""
        e2sq = e2 * e2
        np.vecdot(self.w_c, s, out=self.critic)
        zeta_hat = z2 + e2sq * self.critic                            # (22)
        g_a, g_c = dt * self.gamma_a, dt * self.gamma_c
        self.w_a *= 1.0 - g_a * self.eta1                              # (23): leakage
        self.w_a += (g_a[:, 0] * (zeta_hat + e2))[:, None] * s         # (23): learning
        self.w_c *= 1.0 - g_c * self.eta2                              # (24): leakage
        self.w_c -= (g_c[:, 0] * e2sq * self.fa)[:, None] * s          # (24): learning

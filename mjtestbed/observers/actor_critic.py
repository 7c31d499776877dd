"""Actor and critic RBF networks with the update laws of Wang et al. (RIMNI 2026), eqs. (16), (22)-(24).

Vectorised over channels: weights have shape (channels, n), the shared basis S(Z) has shape (channels, n).
"""

from __future__ import annotations

import numpy as np


class ActorCritic:
    """Actor Fa = W_a^T S (16); critic signal zeta_hat = Z2 + E2^2 W_c^T S (22);

    dW_a = Gamma_a [(zeta_hat + E2) S - eta1 W_a]   (23)
    dW_c = -Gamma_c [E2^2 S (W_a^T S) + eta2 W_c]    (24)
    The critic uses the actor's basis (assumed; the paper does not distinguish them). Forward Euler at the fixed
    step dt (s); gains are per channel, shape (channels,).
    """

    def __init__(self, channels: int, n: int, gamma_a, gamma_c, eta1, eta2, dt: float):
        g_a = dt * np.asarray(gamma_a, dtype=float)
        g_c = dt * np.asarray(gamma_c, dtype=float)
        self._rate_a, self._rate_c = g_a, g_c                                   # dt Gamma
        self._keep_a = (1.0 - g_a * np.asarray(eta1, dtype=float))[:, None]     # 1 - dt Gamma_a eta1 (leakage)
        self._keep_c = (1.0 - g_c * np.asarray(eta2, dtype=float))[:, None]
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

    def integrate(self, s: np.ndarray, z2: np.ndarray, e2: np.ndarray) -> None:
        """Advance both weight sets by dt (uses the actor output from the last `actor` call)."""
        e2sq = e2 * e2
        np.vecdot(self.w_c, s, out=self.critic)
        zeta_hat = z2 + e2sq * self.critic                            # (22)
        self.w_a *= self._keep_a                                       # (23): leakage
        self.w_a += (self._rate_a * (zeta_hat + e2))[:, None] * s      # (23): learning
        self.w_c *= self._keep_c                                       # (24): leakage
        self.w_c -= (self._rate_c * e2sq * self.fa)[:, None] * s       # (24): learning

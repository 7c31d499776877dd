"""Actor and critic RBF networks with the update laws of Wang et al. (RIMNI 2026), eqs. (16), (22)-(24).

Vectorised over channels: weights have shape (channels, n), the shared basis S(Z) has shape (channels, n).
"""

from __future__ import annotations

import numpy as np

from mjtestbed.observers import actor_critic_kernels as K


class ActorCritic:
    """Actor Fa = W_a^T S (16); critic signal zeta_hat = Z2 + E2^2 W_c^T S (22);

    dW_a = Gamma_a [(zeta_hat + E2) S - eta1 W_a]   (23)
    dW_c = -Gamma_c [E2^2 S (W_a^T S) + eta2 W_c]    (24)
    The critic uses the actor's basis (assumed; the paper does not distinguish them). Forward Euler at the fixed
    step dt (s); gains are per channel, shape (channels,). Compiled (observers/actor_critic_kernels.py) over the
    weights W = [W_a, W_c], outputs O = [Fa, W_c^T S] and rates R. alloc(shape) -> zeroed float array: where the
    buffers live (default: their own arrays).
    """

    def __init__(self, channels: int, n: int, gamma_a, gamma_c, eta1, eta2, dt: float, alloc=np.zeros):
        g_a = dt * np.asarray(gamma_a, dtype=float)
        g_c = dt * np.asarray(gamma_c, dtype=float)
        self.R, self.W, self.O = alloc((4, channels)), alloc((2, channels, n)), alloc((2, channels))
        # dt Gamma (learning rates), 1 - dt Gamma eta (leakage)
        self.R[:] = (g_a, g_c, 1.0 - g_a * np.asarray(eta1, dtype=float), 1.0 - g_c * np.asarray(eta2, dtype=float))
        self.w_a, self.w_c = self.W
        self.fa, self.critic = self.O

    def reset(self) -> None:
        self.W[:] = 0.0
        self.O[:] = 0.0

    def actor(self, s: np.ndarray) -> np.ndarray:
        """Actor output W_a^T S, shape (channels,)."""
        K.actor(self.W, self.O, np.asarray(s, dtype=float))
        return self.fa

    def integrate(self, s: np.ndarray, z2: np.ndarray, e2: np.ndarray) -> None:
        """Advance both weight sets by dt (uses the actor output from the last `actor` call)."""
        K.integrate(self.W, self.O, self.R, np.asarray(s, dtype=float), np.asarray(z2, dtype=float),
                    np.asarray(e2, dtype=float))

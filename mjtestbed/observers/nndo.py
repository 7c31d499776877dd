"""Serial-parallel estimator (SPEM) and nonlinear NN disturbance observer (NNDO) of Wang et al. (RIMNI 2026).

Vectorised over channels: every array has shape (channels,).
"""

from __future__ import annotations

import numpy as np


class SerialParallelNNDO:
    """SPEM, eq. (17), and NNDO, eq. (19).

    SPEM:  dE1hat = p1 Z1 + E2 + varsigma + v1 - rdot,   dE2hat = p2 Z2 + G U + Fa + Dhat,   Z_j = E_j - E_jhat.
    NNDO:  dvarpi = Z2 + E2 - c (varpi + c E2 + G U + Fa),   Dhat = varpi + c E2.
    Fa = W_a^T S_a(Z) is the actor-NN output (eq. (16)). Integrated with forward Euler at the control period.
    """

    def __init__(self, p1, p2, c):
        self.p1, self.p2, self.c = (np.asarray(v, dtype=float) for v in (p1, p2, c))
        n = self.c.shape[0]
        self.e1_hat, self.e2_hat, self.varpi = np.zeros(n), np.zeros(n), np.zeros(n)
        self.z1, self.z2, self.d_hat = np.zeros(n), np.zeros(n), np.zeros(n)

    def reset(self, e1: np.ndarray, e2: np.ndarray) -> None:
        """Start with zero prediction errors and zero disturbance estimate."""
        self.e1_hat[:] = e1
        self.e2_hat[:] = e2
        self.varpi[:] = -self.c * e2
        self.measure(e1, e2)

    def measure(self, e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
        """Prediction errors Z1, Z2 and the estimate Dhat (eq. (19)) for the current errors; returns Dhat."""
        np.subtract(e1, self.e1_hat, out=self.z1)
        np.subtract(e2, self.e2_hat, out=self.z2)
        np.multiply(self.c, e2, out=self.d_hat)
        self.d_hat += self.varpi
        return self.d_hat

    def integrate(self, dt: float, e2, varsigma, v1_minus_rdot, g_u, fa) -> None:
        """Advance the SPEM and NNDO states by dt with the applied input term g_u = G U."""
        c = self.c
        d_e1 = self.p1 * self.z1 + e2 + varsigma + v1_minus_rdot
        d_e2 = self.p2 * self.z2 + g_u + fa + self.d_hat
        d_varpi = self.z2 + e2 - c * (self.varpi + c * e2 + g_u + fa)
        self.e1_hat += dt * d_e1
        self.e2_hat += dt * d_e2
        self.varpi += dt * d_varpi

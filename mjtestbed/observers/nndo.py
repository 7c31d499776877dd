"""Serial-parallel estimator (SPEM) and nonlinear NN disturbance observer (NNDO) of Wang et al. (RIMNI 2026).

Vectorised over channels: every array has shape (channels,).
"""

from __future__ import annotations

import numpy as np

from mjtestbed.observers import nndo_kernels as K


class SerialParallelNNDO:
    """SPEM, eq. (17), and NNDO, eq. (19).

    SPEM:  dE1hat = p1 Z1 + E2 + varsigma + v1 - rdot,   dE2hat = p2 Z2 + G U + Fa + Dhat,   Z_j = E_j - E_jhat.
    NNDO:  dvarpi = Z2 + E2 - c (varpi + c E2 + G U + Fa),   Dhat = varpi + c E2.
    Fa = W_a^T S_a(Z) is the actor-NN output (eq. (16)). Integrated with forward Euler at the control period;
    compiled (observers/nndo_kernels.py) over the state S (rows e1_hat, e2_hat, varpi, z1, z2, d_hat) and gains Q.
    alloc(shape) -> zeroed float array: where the buffers live (default: their own arrays).
    """

    def __init__(self, p1, p2, c, alloc=np.zeros):
        q = np.array([np.asarray(v, dtype=float) for v in (p1, p2, c)])
        self.Q, self.S = alloc(q.shape), alloc((6, q.shape[1]))
        self.Q[:] = q
        self.p1, self.p2, self.c = self.Q
        self.e1_hat, self.e2_hat, self.varpi, self.z1, self.z2, self.d_hat = self.S

    def reset(self, e1: np.ndarray, e2: np.ndarray) -> None:
        """Start with zero prediction errors and zero disturbance estimate."""
        K.reset(self.S, self.Q, np.asarray(e1, dtype=float), np.asarray(e2, dtype=float))

    def measure(self, e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
        """Prediction errors Z1, Z2 and the estimate Dhat (eq. (19)) for the current errors; returns Dhat."""
        K.measure(self.S, self.Q, np.asarray(e1, dtype=float), np.asarray(e2, dtype=float))
        return self.d_hat

    def integrate(self, dt: float, e2, varsigma, v1_minus_rdot, g_u, fa) -> None:
        """Advance the SPEM and NNDO states by dt with the applied input term g_u = G U."""
        f = lambda v: np.asarray(v, dtype=float)  # noqa: E731
        K.integrate(self.S, self.Q, float(dt), f(e2), f(varsigma), f(v1_minus_rdot), f(g_u), f(fa))

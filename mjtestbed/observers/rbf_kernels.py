"""Compiled Gaussian RBF basis (numba): the only implementation of GaussianRBF.evaluate (observers/rbf.py)."""

from __future__ import annotations

import math

from mjtestbed.kernels import njit


@njit(cache=True)
def evaluate(z, two_c_over_b2, c2_over_b2, inv_b2, out):
    """S_j(Z_i) = exp(-||Z_i - c_j||^2 / b^2) into out (channels, n) for z (channels, m), evaluated as
    exp(Z . (2 c_j / b^2) - ||Z||^2 / b^2 - ||c_j||^2 / b^2); two_c_over_b2 (m, n), c2_over_b2 (n,), inv_b2 = 1/b^2."""
    ch, m = z.shape
    for i in range(ch):
        zz = 0.0
        for k in range(m):
            zz += z[i, k] * z[i, k]
        for j in range(out.shape[1]):
            s = 0.0
            for k in range(m):
                s += z[i, k] * two_c_over_b2[k, j]
            out[i, j] = math.exp(s - inv_b2 * zz - c2_over_b2[j])

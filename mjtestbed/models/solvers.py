"""Small root finders shared by the trim solvers."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def newton_fd(residual: Callable[[np.ndarray], np.ndarray], z0, *, tol: float, step: float,
              max_iter: int = 50) -> np.ndarray:
    """Newton iteration on residual(z) = 0 with a central-difference Jacobian (perturbation `step` per variable).

    Stops when max |residual| < tol, after max_iter steps, or at a singular Jacobian; returns the last iterate
    (the caller checks whether it is a solution).
    """
    z = np.array(z0, dtype=float)
    n = z.size
    jac = np.empty((n, n))
    for _ in range(max_iter):
        r = residual(z)
        if np.max(np.abs(r)) < tol:
            break
        for j in range(n):
            dz = np.zeros(n)
            dz[j] = step
            jac[:, j] = (residual(z + dz) - residual(z - dz)) / (2.0 * step)
        try:
            z = z - np.linalg.solve(jac, r)
        except np.linalg.LinAlgError:
            break
    return z

"""Gaussian radial-basis-function networks, vectorised over independent channels."""

from __future__ import annotations

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.observers import rbf_kernels as K


class GaussianRBF:
    """Basis S_j(Z) = exp(-||Z - c_j||^2 / b^2), j = 1..n, for `channels` independent inputs Z of dimension m.

    centres: (n, m) shared by all channels; width b > 0. evaluate(Z (channels, m)) -> S (channels, n), written into
    a preallocated buffer (the same array is returned each call); compiled (observers/rbf_kernels.py).
    alloc(shape) -> zeroed float array: where the buffers live (default: their own arrays).
    """

    def __init__(self, centres: np.ndarray, width: float, channels: int, alloc=np.zeros):
        centres = np.asarray(centres, dtype=float)
        if centres.ndim != 2:
            raise ConfigError(f"rbf centres: expected shape (n, m), got {centres.shape}")
        if not (np.isfinite(width) and width > 0):
            raise ConfigError(f"rbf width: must be positive, got {width}")
        self.centres = centres
        self.inv_b2 = 1.0 / width**2
        # ||Z - c_j||^2 / b^2 = ||Z||^2 / b^2 - Z . (2 c_j / b^2) + ||c_j||^2 / b^2, evaluated as one matrix product.
        n, m = centres.shape
        self._two_c_over_b2, self._c2_over_b2, self._out = alloc((m, n)), alloc(n), alloc((channels, n))
        self._two_c_over_b2[:] = (2.0 * self.inv_b2) * centres.T
        self._c2_over_b2[:] = self.inv_b2 * np.sum(centres**2, axis=1)

    @property
    def n(self) -> int:
        return self.centres.shape[0]

    def evaluate(self, z: np.ndarray) -> np.ndarray:
        K.evaluate(np.asarray(z, dtype=float), self._two_c_over_b2, self._c2_over_b2, self.inv_b2, self._out)
        return self._out


def diagonal_centres(n: int, dim: int, span: float) -> np.ndarray:
    """n centres evenly spaced on the diagonal of [-span, span]^dim, shape (n, dim)."""
    return np.repeat(np.linspace(-span, span, n)[:, None], dim, axis=1)

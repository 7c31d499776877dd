"""Type-1 fuzzy basis functions (singleton fuzzifier, product inference, centre-average defuzzifier).

y(x) = sum_l y^l prod_j mu_{A_j^l}(x_j) / sum_l prod_j mu_{A_j^l}(x_j) = theta^T xi(x)   (NSV paper eq. (22);
the standard Wang fuzzy basis). Rules form the full grid of `n_sets` Gaussian sets per input, so the basis is
separable: xi = kron(mu_1 / sum mu_1, ..., mu_n / sum mu_n), and sum_l xi_l = 1.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.errors import ConfigError


class GaussianFuzzyBasis:
    """xi(x) (r,), r = n_sets ** n_inputs, for x (n_inputs,).

    centres: (n_inputs, n_sets) Gaussian centres per input; widths: (n_inputs,) standard deviations (> 0).
    evaluate(x) writes into and returns a preallocated buffer (overwritten by the next call).
    """

    def __init__(self, centres, widths):
        centres = np.asarray(centres, dtype=float)
        widths = np.asarray(widths, dtype=float)
        if centres.ndim != 2 or centres.shape[1] < 1:
            raise ConfigError(f"fuzzy basis centres: expected shape (n_inputs, n_sets), got {centres.shape}")
        if widths.shape != (centres.shape[0],) or not np.all(np.isfinite(widths)) or np.any(widths <= 0):
            raise ConfigError(f"fuzzy basis widths: {centres.shape[0]} positive values needed, got {widths}")
        if not np.all(np.isfinite(centres)):
            raise ConfigError("fuzzy basis centres: must be finite")
        self.centres = centres
        self.inv_2w2 = 0.5 / widths**2
        self.n_inputs, self.n_sets = centres.shape
        self.r = self.n_sets**self.n_inputs
        self._mu = np.empty_like(centres)
        self._centres_py = centres.tolist()
        self._inv_py = self.inv_2w2.tolist()
        self._out = np.empty(self.r)

    def memberships(self, x: np.ndarray) -> np.ndarray:
        """Normalised memberships mu_j / sum mu_j, shape (n_inputs, n_sets) (internal buffer)."""
        mu = self._mu
        np.subtract(self.centres, np.asarray(x, dtype=float)[:, None], out=mu)
        np.square(mu, out=mu)
        mu *= -self.inv_2w2[:, None]
        mu -= mu.max(axis=1, keepdims=True)          # scale-free: guards exp underflow far outside the grid
        np.exp(mu, out=mu)
        mu /= mu.sum(axis=1, keepdims=True)
        return mu

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """xi(x), shape (r,): products of normalised memberships over the rule grid (sums to 1)."""
        mu = self.memberships(x)
        out = mu[0]
        for j in range(1, self.n_inputs):
            out = np.multiply.outer(out, mu[j]).ravel()
        self._out[:] = out
        return self._out

    def norm_py(self, x) -> float:
        """||xi(x)||_2 in pure Python floats (the hot path when the weights are constant): for each input,
        ||mu_j|| / sum(mu_j) of its memberships, multiplied over the inputs."""
        out = 1.0
        exp, sqrt = math.exp, math.sqrt
        if self.n_sets == 3:
            for xj, (c0, c1, c2), kj in zip(x, self._centres_py, self._inv_py):
                e0, e1, e2 = -(xj - c0) ** 2 * kj, -(xj - c1) ** 2 * kj, -(xj - c2) ** 2 * kj
                m = e0 if e0 > e1 else e1
                m = m if m > e2 else e2
                u0, u1, u2 = exp(e0 - m), exp(e1 - m), exp(e2 - m)
                out *= sqrt(u0 * u0 + u1 * u1 + u2 * u2) / (u0 + u1 + u2)
            return out
        for xj, cj, kj in zip(x, self._centres_py, self._inv_py):
            e = [-(xj - c) * (xj - c) * kj for c in cj]
            m = max(e)
            mu = [exp(v - m) for v in e]
            out *= sqrt(sum(v * v for v in mu)) / sum(mu)
        return out

    def norm(self, x: np.ndarray) -> float:
        """||xi(x)||_2 without forming xi (separability: the product of the per-input norms)."""
        mu = self.memberships(x)
        return float(np.prod(np.sqrt(np.einsum("ij,ij->i", mu, mu))))


def grid_basis(span, n_sets: int = 3, width_fraction: float = 0.5) -> GaussianFuzzyBasis:
    """n_sets evenly spaced sets on [-span_j, span_j] per input, width = width_fraction * spacing."""
    span = np.atleast_1d(np.asarray(span, dtype=float))
    if np.any(span <= 0) or n_sets < 2:
        raise ConfigError(f"fuzzy grid: positive spans and n_sets >= 2 needed, got {span}, {n_sets}")
    centres = np.stack([np.linspace(-s, s, n_sets) for s in span])
    widths = width_fraction * 2.0 * span / (n_sets - 1)
    return GaussianFuzzyBasis(centres, widths)

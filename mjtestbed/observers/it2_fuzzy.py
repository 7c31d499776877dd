"""Interval type-2 fuzzy logic systems (IT2-FLS) as linear-in-the-parameters approximators.

TP Sec. 4.1, eq. (17): singleton fuzzification, product inference, centre-of-sets type reduction with the closed form
the paper uses,

    xi_l^i = f_l^i / sum_i f_l^i,   xi_r^i = f_r^i / sum_i f_r^i,   phi(x) = (xi_l(x) + xi_r(x)) / 2,
    y = theta^T phi(x),

where f_l^i (f_r^i) is the product of the lower (upper) membership grades of rule i. Membership (TP Sec. 6.1):
upper mu(x) = exp(-(x - c)^2 / sigma_u^2), lower mu(x) = 0.9 exp(-(x - c)^2 / sigma_l^2), n_sets sets per input with
centres evenly spanning [low, high]. Rules: the full grid, M = n_sets^p, ordered as itertools.product (last input
fastest). Inputs are clipped to [low, high] (the approximator's compact set chi_k of eq. (19)).

Because both xi_l and xi_r are non-negative and sum to one, so does phi: y is a convex combination of the
consequents and lies between min(theta) and max(theta). The arithmetic is compiled (observers/it2_fuzzy_kernels.py).
"""

from __future__ import annotations

import itertools

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.observers import it2_fuzzy_kernels as K


class IT2FuzzySystem:
    """Basis phi(x) of TP eq. (17) for p inputs.

    lows, highs: (p,) input ranges (units of the inputs). n_sets: sets per input (TP: 5).
    sigma_upper, sigma_lower: widths as multiples of the centre spacing (TP gives none; assumed 1.0 and 0.75 so the
    footprint of uncertainty is non-trivial). lower_scale: height of the lower membership (TP: 0.9).
    """

    def __init__(self, lows, highs, *, n_sets: int = 5, sigma_upper: float = 1.0, sigma_lower: float = 0.75,
                 lower_scale: float = 0.9):
        lows = np.atleast_1d(np.asarray(lows, dtype=float))
        highs = np.atleast_1d(np.asarray(highs, dtype=float))
        if lows.shape != highs.shape or lows.ndim != 1 or lows.size == 0:
            raise ConfigError(f"it2 fuzzy: lows and highs must be equal-length vectors, got {lows.shape}, "
                              f"{highs.shape}")
        if not (np.all(np.isfinite(lows)) and np.all(np.isfinite(highs)) and np.all(highs > lows)):
            raise ConfigError(f"it2 fuzzy: need finite low < high for every input, got {lows}, {highs}")
        if not (isinstance(n_sets, int) and n_sets >= 2):
            raise ConfigError(f"it2 fuzzy: n_sets must be an integer >= 2, got {n_sets!r}")
        for name, v in (("sigma_upper", sigma_upper), ("sigma_lower", sigma_lower)):
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"it2 fuzzy: {name} must be positive, got {v}")
        if not 0 < lower_scale <= 1:
            raise ConfigError(f"it2 fuzzy: lower_scale must lie in (0, 1], got {lower_scale}")
        self.p = lows.size
        self.n_sets = n_sets
        self.lows, self.highs = lows, highs
        self.box = np.stack([lows, highs])                            # (2, p)
        self.centres = np.ascontiguousarray(np.linspace(lows, highs, n_sets).T)     # (p, n_sets)
        spacing = (highs - lows) / (n_sets - 1)
        self.inv_su2 = (1.0 / (sigma_upper * spacing) ** 2)[:, None]  # (p, 1)
        self.inv_sl2 = (1.0 / (sigma_lower * spacing) ** 2)[:, None]
        self.neg_inv = -np.stack([np.repeat(self.inv_sl2, n_sets, 1), np.repeat(self.inv_su2, n_sets, 1)])
        self.lower_scale = float(lower_scale)
        self.M = n_sets**self.p
        self._phi = np.empty(self.M)
        self.xi_l = np.empty(self.M)
        self.xi_r = np.empty(self.M)
        self._e = np.empty((2, self.p, n_sets))       # normalised grades of the last basis() (basis_extend reuses)

    def rule_centres(self) -> np.ndarray:
        """(M, p): the antecedent centre of each rule, in rule order."""
        return np.array(list(itertools.product(*self.centres)))

    def memberships(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) grades, each (p, n_sets), at x (p,) (clipped to the ranges)."""
        e = np.empty((2, self.p, self.n_sets))
        for j, v in enumerate(np.asarray(x, dtype=float).tolist()):
            K.membership(v, j, self.box, self.centres, self.neg_inv, self.lower_scale, e)
        return e[0], e[1]

    def basis(self, x) -> np.ndarray:
        """phi(x) (M,), TP eq. (17); also sets xi_l, xi_r. The same array is returned each call (copy to keep)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.p,) or not np.all(np.isfinite(x)):
            raise ConfigError(f"it2 fuzzy input: expected {self.p} finite values, got {x.tolist()}")
        return self.basis_unchecked(x)

    def basis_unchecked(self, x) -> np.ndarray:
        """basis(x) without input validation (x: p finite floats). Same array as basis()."""
        K.basis(np.asarray(x, dtype=float), self.box, self.centres, self.neg_inv, self.lower_scale, self._e,
                self.xi_l, self.xi_r, self._phi)
        return self._phi

    def extends(self, base: "IT2FuzzySystem") -> bool:
        """True if this system's first inputs and sets are exactly base's (then basis_extend() applies)."""
        k = base.p
        return (self.p == k + 1 and self.n_sets == base.n_sets and np.array_equal(self.centres[:k], base.centres)
                and np.array_equal(self.neg_inv[:, :k], base.neg_inv) and self.lower_scale == base.lower_scale)

    def basis_extend(self, base: "IT2FuzzySystem", x_last: float) -> np.ndarray:
        """basis([x_base..., x_last]) reusing base's last basis() grades (base's inputs come first; requires
        self.extends(base)). Same result as basis on the full input (tested)."""
        K.basis_extend(base._e, float(x_last), self.box, self.centres, self.neg_inv, self.lower_scale, self._e,
                       self.xi_l, self.xi_r, self._phi)
        return self._phi

    def output(self, theta: np.ndarray, x) -> float:
        """y = theta^T phi(x), TP eq. (17)."""
        out = np.empty(1)
        K.evaluate(np.asarray(theta, dtype=float).reshape(1, -1), np.ones(1), self.basis(x), out)
        return float(out[0])


class AdaptiveIT2:
    """F_hat(x | theta) = scale * theta^T phi(x) (TP eq. (18)) with the sigma-modified adaptive law of
    TP eqs. (43), (47), (51), (56):  theta' = beta e phi(x) - sigma (theta - theta_prime).

    theta is kept in normalised units (F_hat / scale); scale (units of F) is this project's output normalisation
    (TP is silent; see docs/assumptions/fahv.md). With scale = 1 it is the paper's law as written.
    theta0: (M,) initial consequents; theta_prime: (M,) the "desired centroids" theta'_k (TP Sec. 6.1).
    A bank of one channel (AdaptiveIT2Bank); theta, theta_prime are (M,) views of its (1, M) rows.
    """

    def __init__(self, system: IT2FuzzySystem, theta0, theta_prime, *, beta: float, sigma: float,
                 scale: float = 1.0):
        theta0, theta_prime = np.asarray(theta0, dtype=float), np.asarray(theta_prime, dtype=float)
        if theta0.shape != (system.M,) or theta_prime.shape != (system.M,):
            raise ConfigError(f"it2 fuzzy: theta0 and theta_prime need shape ({system.M},), got "
                              f"{theta0.shape}, {theta_prime.shape}")
        self.bank = AdaptiveIT2Bank(system, theta0[None], theta_prime[None], beta=beta, sigma=sigma, scales=[scale])
        self.system = system
        self.theta, self.theta_prime = self.bank.theta[0], self.bank.theta_prime[0]
        self.beta, self.sigma, self.scale = self.bank.beta, self.bank.sigma, float(scale)
        self.phi = self.bank.phi

    def evaluate(self, x) -> float:
        """F_hat(x) in units of F; keeps phi(x) for adapt()."""
        return self.evaluate_basis(self.system.basis(x))

    def evaluate_basis(self, phi: np.ndarray) -> float:
        """F_hat for a basis phi already computed (systems sharing their inputs share phi); keeps phi."""
        return float(self.bank.evaluate_basis(phi)[0])

    def adapt(self, error: float, dt: float) -> None:
        """One forward-Euler step of theta' = beta e phi - sigma (theta - theta_prime), phi from the last evaluate()."""
        self.bank.adapt(np.array([error], dtype=float), dt)


class AdaptiveIT2Bank:
    """c approximators that share one IT2 system (same inputs and sets), vectorised over the channels:
    F_hat_j = scale_j theta_j^T phi(x) and theta_j' = beta e_j phi - sigma (theta_j - theta'_j), j = 1..c
    (TP eq. (18) and the adaptive laws (43), (47), (51)). theta: (c, M) in normalised units."""

    def __init__(self, system: IT2FuzzySystem, theta0, theta_prime, *, beta: float, sigma: float, scales):
        self.system = system
        self.theta = np.array(theta0, dtype=float)
        self.theta_prime = np.array(theta_prime, dtype=float)
        self.scales = np.array(scales, dtype=float)
        c = self.scales.size
        if self.theta.shape != (c, system.M) or self.theta_prime.shape != (c, system.M):
            raise ConfigError(f"it2 fuzzy bank: theta0 and theta_prime need shape ({c}, {system.M}), got "
                              f"{self.theta.shape}, {self.theta_prime.shape}")
        if not (beta >= 0 and sigma >= 0 and np.all(self.scales > 0)):
            raise ConfigError(f"it2 fuzzy bank: beta, sigma >= 0 and scales > 0 needed, got {beta}, {sigma}, "
                              f"{self.scales}")
        self.beta, self.sigma = float(beta), float(sigma)
        self.phi = np.zeros(system.M)
        self._out = np.zeros(c)

    def evaluate_basis(self, phi: np.ndarray) -> np.ndarray:
        """(c,) outputs for a basis phi already computed; keeps phi for adapt(). Same array each call."""
        self.phi[:] = phi
        K.evaluate(self.theta, self.scales, self.phi, self._out)
        return self._out

    def adapt(self, errors: np.ndarray, dt: float) -> None:
        """One forward-Euler step of the adaptive laws with errors (c,) and phi from the last evaluate_basis()."""
        K.adapt(self.theta, self.theta_prime, self.beta, self.sigma, np.asarray(errors, dtype=float), self.phi,
                float(dt))

    def norms(self) -> np.ndarray:
        """(c,) Euclidean norms of the theta rows."""
        out = np.empty(self.scales.size)
        K.norms(self.theta, out)
        return out

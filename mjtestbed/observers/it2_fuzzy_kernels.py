"""Compiled interval type-2 fuzzy systems (numba): memberships, the basis of TP (17) and the sigma-modified adaptive
laws TP (43), (47), (51), (56). The only implementation of these equations; `IT2FuzzySystem`, `AdaptiveIT2` and
`AdaptiveIT2Bank` (observers/it2_fuzzy.py) own the buffers and call them, and the FAHV scheme's tick
(controllers/fahv_kernels.py) calls them directly.

A system with p inputs and n sets per input: box (2, p) = [lows; highs]; centres (p, n); neg_inv (2, p, n) =
-1 / width^2 of the lower (row 0) and upper (row 1) Gaussians; grades e (2, p, n); xi_l, xi_r, phi (M,), M = n^p,
rules ordered as itertools.product (last input fastest). Approximators: theta (c, M) (normalised units), scales (c,).
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit


@njit(cache=True)
def membership(v, j, box, centres, neg_inv, lower_scale, e):
    """Lower and upper grades of input j at v (clipped to the input's range) into e[:, j, :]:
    lower_scale exp(-(v - c)^2 / sigma_l^2), exp(-(v - c)^2 / sigma_u^2) (TP Sec. 6.1)."""
    lo, hi = box[0, j], box[1, j]
    v = lo if v < lo else (hi if v > hi else v)
    for k in range(centres.shape[1]):
        d = v - centres[j, k]
        d2 = d * d
        e[0, j, k] = lower_scale * math.exp(d2 * neg_inv[0, j, k])
        e[1, j, k] = math.exp(d2 * neg_inv[1, j, k])


@njit(cache=True)
def normalise(e, j):
    """Grades of input j divided by their sums (lower and upper separately)."""
    for r in range(2):
        s = 0.0
        for k in range(e.shape[2]):
            s += e[r, j, k]
        for k in range(e.shape[2]):
            e[r, j, k] /= s


@njit(cache=True)
def products(e, p, xi_l, xi_r, phi):
    """TP (17) from the normalised grades of the first p inputs: xi_l, xi_r (M,) the normalised lower and upper firing
    strengths (product inference is separable: sum_i f^i = prod_j sum_k mu_jk, so the normalised strengths are the
    products of the per-input normalised grades), phi = (xi_l + xi_r) / 2."""
    n = e.shape[2]
    for r in range(2):
        out = xi_l if r == 0 else xi_r
        for k in range(n):
            out[k] = e[r, 0, k]
        m = n
        for j in range(1, p):
            for i in range(m - 1, -1, -1):          # backwards: out[i] is read before out[i * n] is written
                f = out[i]
                for k in range(n):
                    out[i * n + k] = f * e[r, j, k]
            m *= n
    for i in range(phi.shape[0]):
        phi[i] = (xi_l[i] + xi_r[i]) * 0.5


@njit(cache=True)
def basis(x, box, centres, neg_inv, lower_scale, e, xi_l, xi_r, phi):
    """phi(x) (M,) of TP (17) for the input x (p,); also sets e (normalised grades), xi_l, xi_r."""
    p = x.shape[0]
    for j in range(p):
        membership(x[j], j, box, centres, neg_inv, lower_scale, e)
        normalise(e, j)
    products(e, p, xi_l, xi_r, phi)


@njit(cache=True)
def basis_extend(e_base, v, box, centres, neg_inv, lower_scale, e, xi_l, xi_r, phi):
    """phi of a system whose first p - 1 inputs and sets are those of a base system, at [x_base, v]: the base's
    normalised grades e_base (2, p - 1, n) from its last basis() are reused."""
    p = e.shape[1]
    for r in range(2):
        for j in range(p - 1):
            for k in range(e.shape[2]):
                e[r, j, k] = e_base[r, j, k]
    membership(v, p - 1, box, centres, neg_inv, lower_scale, e)
    normalise(e, p - 1)
    products(e, p, xi_l, xi_r, phi)


@njit(cache=True)
def evaluate(theta, scales, phi, out):
    """out (c,): F_hat_j = scale_j theta_j^T phi (TP (18))."""
    for j in range(theta.shape[0]):
        s = 0.0
        for i in range(theta.shape[1]):
            s += theta[j, i] * phi[i]
        out[j] = scales[j] * s


@njit(cache=True)
def adapt(theta, theta_prime, beta, sigma, err, phi, dt):
    """One forward-Euler step of theta_j' = beta e_j phi - sigma (theta_j - theta'_j), TP (43), (47), (51), (56)."""
    for j in range(theta.shape[0]):
        be = beta * err[j]
        for i in range(theta.shape[1]):
            theta[j, i] += dt * (be * phi[i] - sigma * (theta[j, i] - theta_prime[j, i]))


@njit(cache=True)
def norms(theta, out):
    """out (c,): Euclidean norms of the rows of theta."""
    for j in range(theta.shape[0]):
        s = 0.0
        for i in range(theta.shape[1]):
            s += theta[j, i] * theta[j, i]
        out[j] = math.sqrt(s)

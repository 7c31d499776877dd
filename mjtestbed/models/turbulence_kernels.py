"""Compiled wind arithmetic (numba): the shaped-noise recursion of the discretised Dryden filters
(models/turbulence.py) and the discrete 1 - cos gust of MIL-F-8785C §3.7.2.
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit


@njit(cache=True)
def shaped_noise(Phi, Lq, C, x0, e, out):
    """Exact sampled Dryden filter: x_{k+1} = Phi x_k + Lq e_k, out[k] = C x_k, x_0 = x0 (the stationary draw);
    Phi, Lq (n, n), C (n,), x0 (n,), e (N, n) standard normals -> out (N,)."""
    n = x0.shape[0]
    x = x0.copy()
    xn = x0.copy()
    for k in range(e.shape[0]):
        s = 0.0
        for i in range(n):
            s += C[i] * x[i]
        out[k] = s
        for i in range(n):
            a = 0.0
            for j in range(n):
                a += Phi[i, j] * x[j] + Lq[i, j] * e[k, j]
            xn[i] = a
        for i in range(n):
            x[i] = xn[i]


@njit(cache=True)
def gust(t, amplitude, start, length, bump):
    """The 1 - cos gust of MIL-F-8785C §3.7.2 at t (s): 0 before start; (A/2)(1 - cos(pi tau / length)), tau =
    t - start, while it rises; then A (bump = False), or the full 1 - cos (A/2)(1 - cos(2 pi tau / length)) over
    the length and 0 after it (bump = True)."""
    tau = t - start
    if tau < 0.0:
        return 0.0
    if bump:
        return 0.5 * amplitude * (1.0 - math.cos(2.0 * math.pi * tau / length)) if tau <= length else 0.0
    return 0.5 * amplitude * (1.0 - math.cos(math.pi * tau / length)) if tau <= length else amplitude

"""Ocean current for the torpedo: a constant current plus first-order Gauss-Markov speed and direction.

Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Sec. 8.3 (2-D irrotational
current): the current flows horizontally with speed V_c towards the direction beta_c (rad from north, NED),
    v_c^n = [V_c cos(beta_c), V_c sin(beta_c), 0],
with V_c = V_0 + dV and beta_c = beta_0 + dbeta, each deviation a first-order Gauss-Markov process
    dx/dt + x / T = w (white),
of stationary standard deviation sigma and correlation time T. Its exact discretisation over a step h is
    x_{k+1} = phi x_k + sigma sqrt(1 - phi^2) n_k,  phi = exp(-h / T),  n_k ~ N(0, 1),
so Var x = sigma^2 and E[x_k x_{k+j}] = sigma^2 exp(-j h / T) hold exactly at every step; x_0 is drawn from the
stationary distribution. Fossen's saturation of V_c is not applied (a negative V_c reverses the flow).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError, check_finite
from mjtestbed.kernels import njit


@njit(cache=True)
def gauss_markov(x0, phi, gain, normals, out):
    """out[0] = x0, out[k + 1] = phi out[k] + gain normals[k] for k < out.size - 1 (the exact discretisation)."""
    out[0] = x0
    for k in range(out.shape[0] - 1):
        out[k + 1] = phi * out[k] + gain * normals[k]


def gauss_markov_series(n: int, h: float, sigma: float, T: float, rng: np.random.Generator) -> np.ndarray:
    """n samples (n,) of a stationary first-order Gauss-Markov process (module docstring), step h (s), stationary
    std sigma, correlation time T (s); zeros when sigma = 0 (no draws)."""
    out = np.zeros(n)
    if sigma == 0.0 or n == 0:
        return out
    phi = math.exp(-h / T)
    normals = rng.standard_normal(n)
    gauss_markov(sigma * normals[0], phi, sigma * math.sqrt(1.0 - phi * phi), normals[1:], out)
    return out


@dataclass(frozen=True)
class CurrentParams:
    """The current (module docstring); off (no current) by default, as in the papers.

    speed: V_0, m/s. direction: beta_0, rad from north towards east (where the current flows to).
    speed_std, direction_std: stationary standard deviations of dV (m/s) and dbeta (rad); 0: constant.
    speed_time, direction_time: their correlation times T, s (assumed: 60 s, a slowly varying tidal current).
    """

    speed: float = 0.0                     # m/s
    direction: float = 0.0                 # rad
    speed_std: float = 0.0                 # m/s
    direction_std: float = 0.0             # rad
    speed_time: float = 60.0               # s
    direction_time: float = 60.0           # s

    def __post_init__(self):
        check_finite("setup.current", speed=self.speed, direction=self.direction, speed_std=self.speed_std,
                     direction_std=self.direction_std, speed_time=self.speed_time,
                     direction_time=self.direction_time)
        for name in ("speed_std", "direction_std"):
            if getattr(self, name) < 0:
                raise ConfigError(f"setup.current.{name}: must be >= 0, got {getattr(self, name)}")
        for name in ("speed_time", "direction_time"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"setup.current.{name}: must be a positive number of seconds, "
                                  f"got {getattr(self, name)}")

    @property
    def on(self) -> bool:
        """True unless the current is zero and constant."""
        return self.speed != 0.0 or self.speed_std > 0.0

    def series(self, n: int, h: float, rng: np.random.Generator) -> np.ndarray:
        """(n, 3) NED current v_c^n (m/s) at t = k h, k < n: speed then direction drawn from rng."""
        V = self.speed + gauss_markov_series(n, h, self.speed_std, self.speed_time, rng)
        beta = self.direction + gauss_markov_series(n, h, self.direction_std, self.direction_time, rng)
        return np.stack([V * np.cos(beta), V * np.sin(beta), np.zeros(n)], axis=1)

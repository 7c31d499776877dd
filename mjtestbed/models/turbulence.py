"""Wind: a mean wind, Dryden turbulence and discrete 1 - cos gusts (MIL-F-8785C §3.7; MIL-HDBK-1797 App. A).

Dryden spectra (MIL-F-8785C §3.7.2.2, spatial frequency Omega rad/m, one-sided), with the temporal PSD
Phi(omega) = Phi(Omega)/V at omega = Omega V (Taylor's frozen turbulence convected at the speed V):
    Phi_u(Omega) = sigma_u^2 (2 L_u/pi) / (1 + (L_u Omega)^2)
    Phi_v(Omega) = sigma_v^2 (L_v/pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2      (likewise w)
Shaping filters driven by unit-intensity white noise (E n(t) n(s) = delta(t - s), one-sided PSD 1/pi per rad/s):
    H_u(s) = sigma_u sqrt(2 L_u/V) / (1 + (L_u/V) s)
    H_v(s) = sigma_v sqrt(L_v/V) (1 + sqrt(3) (L_v/V) s) / (1 + (L_v/V) s)^2                (likewise w)
Discretisation: exact for the sampled process (Van Loan's method: x_{k+1} = Phi x_k + w_k with the exact transition
and the exact covariance of w_k; x_0 drawn from the stationary covariance), one sample per physics step h, held over
the step.

Intensities and scale lengths (MIL-F-8785C §3.7.2.1 and §3.7.2.2; MIL-HDBK-1797 Figs. 266-267):
    low altitude (h < 1000 ft): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (ft); sigma_w = 0.1 W20,
        sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, W20 the wind speed at 20 ft; h >= 10 ft (clamped);
    medium/high altitude (h > 2000 ft): isotropic, L = 1750 ft (533.4 m), sigma from the probability-of-exceedance
        curves of MIL-F-8785C Fig. 7 (POE_SIGMA_FTPS, linear in altitude, the 80 000 ft value above it), or given;
    1000-2000 ft: linear interpolation of sigma and L between the two.
The u, v, w axes are the vehicle's (models say which: the quadrotor's mean-wind axes, the FAHV's and NSV's body
axes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mjtestbed.errors import ConfigError, check_finite
from mjtestbed.models import turbulence_kernels as K

FT = 0.3048                     # m per ft
HIGH_ALTITUDE_L = 1750.0 * FT   # m, MIL-F-8785C §3.7.2.2 (Dryden, above 2000 ft)
# MIL-F-8785C Fig. 7: RMS turbulence sigma (ft/s) against altitude (ft) for each probability of exceedance
# (light 1e-2, moderate 1e-3, severe 1e-5), as tabulated in JSBSim (FGWinds.cpp) and the MathWorks Dryden block.
POE = (2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6)
POE_ALT_FT = (500, 1750, 3750, 7500, 15000, 25000, 35000, 45000, 55000, 65000, 75000, 80000)
POE_SIGMA_FTPS = (
    (3.2, 2.2, 1.5, 0, 0, 0, 0, 0, 0, 0, 0, 0),
    (4.2, 3.6, 3.3, 1.6, 0, 0, 0, 0, 0, 0, 0, 0),
    (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0, 0, 0, 0, 0),
    (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0, 0, 0),
    (11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1),
    (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
    (18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2),
)
AXES = ("u", "v", "w")
_F3 = tuple[float, float, float]


@dataclass(frozen=True)
class GustParams:
    """A discrete 1 - cos gust (MIL-F-8785C §3.7.2): per-axis amplitude (m/s, the vehicle's wind axes), start (s),
    length (s: the rise time d_m/V of the "ramp" shape, which then holds the amplitude, or the whole duration of the
    "bump" shape, which returns to zero)."""

    amplitude: _F3 = (0.0, 0.0, 0.0)      # m/s
    start: float = 0.0                     # s
    length: float = 1.0                    # s
    shape: str = "ramp"

    def __post_init__(self):
        check_finite("setup.wind.gust", amplitude=self.amplitude, start=self.start, length=self.length)
        if self.length <= 0 or self.start < 0:
            raise ConfigError(f"setup.wind.gust: need length > 0 s and start >= 0 s, got length={self.length}, "
                              f"start={self.start}")
        if self.shape not in ("ramp", "bump"):
            raise ConfigError(f"setup.wind.gust.shape: 'ramp' or 'bump', got {self.shape!r}")

    @property
    def on(self) -> bool:
        return any(a != 0.0 for a in self.amplitude)

    def value(self, t: float) -> np.ndarray:
        """(3,) gust velocity (m/s) at t (s)."""
        return np.array([K.gust(float(t), a, self.start, self.length, self.shape == "bump")
                         for a in self.amplitude])


@dataclass(frozen=True)
class WindParams:
    """Mean wind, Dryden turbulence and a discrete gust; everything zero (off) by default.

    mean (m/s, the vehicle's wind frame); w20 (m/s): wind speed at 20 ft, the low-altitude intensity; exceedance:
    probability of exceedance of the high-altitude intensity (one of POE; 0: none); sigma (m/s): a high-altitude
    RMS intensity given directly (replaces the exceedance table when > 0); height (m): where the intensities and
    scale lengths are taken (None: the vehicle's own altitude or, for the quadrotor, 5 m)."""

    mean: _F3 = (0.0, 0.0, 0.0)            # m/s
    w20: float = 0.0                       # m/s
    exceedance: float = 0.0                # 1
    sigma: float = 0.0                     # m/s
    height: float | None = None            # m
    gust: GustParams = field(default_factory=GustParams)

    def __post_init__(self):
        check_finite("setup.wind", mean=self.mean, w20=self.w20, exceedance=self.exceedance, sigma=self.sigma)
        if self.w20 < 0 or self.sigma < 0:
            raise ConfigError(f"setup.wind: w20 and sigma must be >= 0 m/s, got w20={self.w20}, sigma={self.sigma}")
        if self.exceedance != 0.0 and not any(math.isclose(self.exceedance, p) for p in POE):
            raise ConfigError(f"setup.wind.exceedance: one of {', '.join(map(str, POE))} (or 0: none), got "
                              f"{self.exceedance}")
        if self.height is not None and not (math.isfinite(self.height) and self.height > 0):
            raise ConfigError(f"setup.wind.height: a positive height in m (or null), got {self.height}")

    @property
    def turbulent(self) -> bool:
        return self.w20 > 0 or self.exceedance > 0 or self.sigma > 0

    @property
    def on(self) -> bool:
        return self.turbulent or self.gust.on or any(m != 0.0 for m in self.mean)


def high_altitude_sigma(exceedance: float, altitude_m: float) -> float:
    """sigma (m/s) of MIL-F-8785C Fig. 7 at the probability of exceedance and altitude (m), linear in altitude,
    held beyond the table's ends."""
    row = POE_SIGMA_FTPS[[math.isclose(exceedance, p) for p in POE].index(True)]
    return float(np.interp(altitude_m / FT, POE_ALT_FT, row)) * FT


def dryden_parameters(w: WindParams, height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """((sigma_u, sigma_v, sigma_w) m/s, (L_u, L_v, L_w) m) at height_m (module docstring)."""
    h = max(height_m / FT, 10.0)

    def low(hf):
        k = 0.177 + 0.000823 * hf
        s_w = 0.1 * w.w20
        return np.array([s_w / k**0.4] * 2 + [s_w]), np.array([hf / k**1.2] * 2 + [hf]) * FT

    def high():
        s = w.sigma if w.sigma > 0 else (high_altitude_sigma(w.exceedance, height_m) if w.exceedance > 0 else 0.0)
        return np.full(3, s), np.full(3, HIGH_ALTITUDE_L)

    if h <= 1000.0:
        return low(h)
    if h >= 2000.0:
        return high()
    (sl, ll), (sh, lh), f = low(1000.0), high(), (h - 1000.0) / 1000.0
    return sl + f * (sh - sl), ll + f * (lh - ll)


def psd(axis: str, omega, sigma: float, L: float, V: float) -> np.ndarray:
    """One-sided temporal PSD Phi(omega) ((m/s)^2 per rad/s) of the Dryden axis 'u', 'v' or 'w' at omega (rad/s)."""
    x = L * np.asarray(omega, dtype=float) / V
    if axis == "u":
        return sigma**2 * 2 * L / (math.pi * V) / (1 + x * x)
    return sigma**2 * L / (math.pi * V) * (1 + 3 * x * x) / (1 + x * x) ** 2


def shaping_filter(axis: str, sigma: float, L: float, V: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous state-space (A, B, C) of H_axis(s) (module docstring), input unit-intensity white noise."""
    T = L / V
    if axis == "u":
        return np.array([[-1 / T]]), np.array([[1 / T]]), np.array([sigma * math.sqrt(2 * L / V)])
    k = sigma * math.sqrt(L / V)
    # (1 + sqrt3 T s) / (1 + T s)^2 = (sqrt3 s / T + 1 / T^2) / (s^2 + 2 s / T + 1 / T^2), controllable form
    A = np.array([[0.0, 1.0], [-1 / T**2, -2 / T]])
    return A, np.array([[0.0], [1.0]]), k * np.array([1 / T**2, math.sqrt(3) / T])


def discretise(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact transition Phi = e^{A h} and covariance Qd = int_0^h e^{A s} B B^T e^{A^T s} ds (Van Loan 1978)."""
    import scipy.linalg                 # here: building a scenario imports no scipy

    n = A.shape[0]
    F = np.zeros((2 * n, 2 * n))
    F[:n, :n], F[:n, n:], F[n:, n:] = -A, B @ B.T, A.T
    E = scipy.linalg.expm(F * h)
    Phi = E[n:, n:].T
    return Phi, Phi @ E[:n, n:]


def dryden_series(axis: str, sigma: float, L: float, V: float, h: float, n: int, rng) -> np.ndarray:
    """(n,) samples (m/s) of the stationary Dryden process of one axis at the step h (s); zeros when sigma = 0."""
    out = np.zeros(n)
    if sigma == 0.0:
        return out
    A, B, C = shaping_filter(axis, sigma, L, V)
    import scipy.linalg

    Phi, Qd = discretise(A, B, h)
    P = scipy.linalg.solve_discrete_lyapunov(Phi, Qd)
    x0 = np.linalg.cholesky(P) @ rng.standard_normal(len(P))
    Lq = np.linalg.cholesky(Qd + 1e-300 * np.eye(len(Qd)))
    K.shaped_noise(Phi, Lq, C, x0, rng.standard_normal((n, len(P))), out)
    return out


def wind_series(w: WindParams, n: int, h: float, V: float, height_m: float, rng,
                axes: np.ndarray | None = None) -> np.ndarray:
    """(n, 3) wind (m/s) at the physics steps t_k = k h: mean + axes @ (u, v, w) Dryden turbulence + the gust, in
    the vehicle's wind frame; axes (3, 3): the turbulence axes' directions as columns (None: identity). V (m/s):
    the speed the turbulence is convected at (the airspeed); height_m where its parameters are taken."""
    sig, L = dryden_parameters(w, height_m)
    turb = np.zeros((n, 3))
    if w.turbulent:
        if not V > 0:
            raise ConfigError(f"setup.wind: turbulence needs a positive convection speed (airspeed), got {V}")
        for i, a in enumerate(AXES):
            turb[:, i] = dryden_series(a, float(sig[i]), float(L[i]), V, h, n, rng)
    if axes is not None:
        turb = turb @ np.asarray(axes, dtype=float).T
    t = h * np.arange(n)
    g = np.array([[K.gust(tk, a, w.gust.start, w.gust.length, w.gust.shape == "bump") for a in w.gust.amplitude]
                  for tk in t]) if w.gust.on else 0.0
    return np.asarray(w.mean, dtype=float) + turb + g


def realise(w: WindParams, n_ticks: int, n_sub: int, h: float, V: float, height_m: float, rng,
            axes: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The wind of a run of n_ticks control ticks of n_sub physics steps h (s): (series (n_ticks n_sub + 1, 3),
    one row per physics step, and its rows at the ticks' starts (n_ticks, 3)), by wind_series."""
    series = wind_series(w, n_ticks * n_sub + 1, h, V, height_m, rng, axes)
    return series, series[:n_ticks * n_sub:n_sub]


def wind_rows(wind, unit: str) -> np.ndarray:
    """A plant's wind input: (N, 3) finite float rows in `unit`, one per physics step (None: (0, 3), no wind);
    ConfigError naming the shape otherwise."""
    w = np.zeros((0, 3)) if wind is None else np.ascontiguousarray(wind, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3 or not np.isfinite(w).all():
        raise ConfigError(f"wind: expected finite (N, 3) {unit}, got shape {np.shape(w)}")
    return w

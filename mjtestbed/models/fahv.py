"""Longitudinal flexible air-breathing hypersonic vehicle (FAHV), TP eqs. (1)-(11), analytic, fixed-step RK4.

Units (the sources' units; docs/architecture.md, Conventions): ft, s, slug, lbf, psf, rad, per unit span width (Parker 2007).

State x, shape (11,), paper coordinates:
    [V ft/s, h ft, gamma rad, alpha rad, q rad/s, eta1, eta1_dot 1/s, eta2, eta2_dot 1/s, eta3, eta3_dot 1/s]
Input u, shape (2,): [phi (fuel equivalence ratio, —), delta_e rad]; the canard is ganged, delta_c = k_ec delta_e
    (TP Sec. 3). The plant saturates u to params.phi_limits and +/-params.de_limit (actuator limits).
Output y, shape (3,): [V ft/s, h ft, q rad/s] (TP Sec. 5: gamma and alpha are not measured); with
    measure_hdot=True, shape (4,): [V, h, q, hdot ft/s], hdot = V sin(gamma) of eq. (2) from its own sensor.
Disturbance: none (the argument must be None or empty). Wind: off unless `set_wind` is given a series (body-axis
    air velocity per physics step, ft/s; fahv_kernels.rhs_wind: the forces at the air-relative airspeed and angle of
    attack).
pose(): position in an earth-fixed frame, z up, x down-range, y to the left (right-handed), origin at the start point
    and h0 = 85 000 ft, scaled by POSE_SCALE (1 unit per 1000 ft); attitude: pitch theta = gamma + alpha nose-up.

The altitude must stay inside [params.h_min, params.h_max] where the exponential atmosphere is used: reset() and
atmosphere() refuse other altitudes with ConfigError; if a run leaves the range the altitude in state() becomes NaN
so that the runner stops with "diverged ... h=nan".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.models import fahv_kernels as K
from mjtestbed.models.base import PlantSpec, as_vector, substeps
from mjtestbed.models.fahv_params import QBAR_REF, TABLE1_ETA, TABLE1_RIGID, FahvParams
from mjtestbed.models.solvers import newton_fd
from mjtestbed.models.turbulence import wind_rows

STATE_NAMES = ("V", "h", "gamma", "alpha", "q", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot")
STATE_UNITS = ("ft/s", "ft", "rad", "rad", "rad/s", "-", "1/s", "-", "1/s", "-", "1/s")
INPUT_NAMES = ("phi", "delta_e")
INPUT_UNITS = ("-", "rad")
OUTPUT_NAMES = ("V", "h", "q")
OUTPUT_UNITS = ("ft/s", "ft", "rad/s")
HDOT_NAME, HDOT_UNIT = "hdot", "ft/s"
# |x| beyond this counts as divergence (h has its own range check, see module docstring).
ENVELOPE = (2.0e4, 2.0e5, 0.5, 0.5, 5.0, 100.0, 1.0e4, 100.0, 1.0e4, 100.0, 1.0e4)
POSE_SCALE = 1.0e-3     # rendering units per ft


def table1_state() -> np.ndarray:
    """TP Table 1 initial condition as a state vector (11,)."""
    x = np.zeros(11)
    x[:5] = TABLE1_RIGID
    x[5::2] = TABLE1_ETA
    return x


def atmosphere(h: float, params: FahvParams = FahvParams()) -> float:
    """Air density rho(h) = rho0 exp(-(h - h0)/hs) in slug/ft^3 (RS §3); h in ft within [h_min, h_max]."""
    if not (isinstance(h, (int, float, np.floating)) and math.isfinite(h)):
        raise ConfigError(f"altitude: must be a finite number of ft, got {h!r}")
    if not params.h_min <= h <= params.h_max:
        raise ConfigError(f"altitude: {h} ft is outside the atmosphere model's range [{params.h_min}, "
                          f"{params.h_max}] ft")
    return params.rho0 * math.exp(-(h - params.h0) / params.hs)


@dataclass(frozen=True)
class Forces:
    """Forces of TP eqs. (7)-(11) at one state/input, per unit span (lbf/ft, lbf ft/ft), qbar psf, N_i 1/s^2."""

    qbar: float
    L: float
    D: float
    T: float
    M: float
    N: tuple[float, float, float]


def params_vector(p: FahvParams) -> np.ndarray:
    """p packed for the kernels (models/fahv_kernels.py: P layout); the eta couplings zeroed for the rigid plant."""
    P = np.zeros(K.NP_)
    f = 1.0 if p.flexible else 0.0
    P[:K.CL_ETA] = (p.mass, p.Iyy, p.S, p.cbar, p.zT, p.g, p.rho0, p.h0, p.hs, p.h_min, p.h_max, p.kec, f,
                    p.CL_alpha, p.CL_de, p.CL_dc, p.CL_0,
                    p.CD_alpha2, p.CD_alpha, p.CD_de2, p.CD_de, p.CD_dc2, p.CD_dc, p.CD_0,
                    p.CM_alpha2, p.CM_alpha, p.CM_0, p.CM_de, p.CM_dc,
                    p.CT_phi_alpha3, p.CT_phi_alpha2, p.CT_phi_alpha, p.CT_phi, p.CT_3, p.CT_2, p.CT_1, p.CT_0,
                    p.phi_limits[0], p.phi_limits[1], p.de_limit)
    for at, v in ((K.CL_ETA, p.CL_eta), (K.CD_ETA, p.CD_eta), (K.CM_ETA, p.CM_eta), (K.CT_ETA, p.CT_eta)):
        P[at:at + 3] = [f * c for c in v]
    P[K.W2:K.W2 + 3] = [w * w for w in p.omega]
    P[K.C2ZW:K.C2ZW + 3] = [2.0 * z * w for z, w in zip(p.zeta, p.omega)]
    P[K.NMOD:K.NMOD + 3] = p.modal_load_per_CL
    return P


def _forces(P: np.ndarray, V, h, alpha, phi, de, e1, e2, e3) -> np.ndarray:
    """[qbar, L, D, T, M, N1, N2, N3] (8,), TP (7)-(11) (fahv_kernels.forces)."""
    out = np.empty(8)
    K.forces(P, float(V), float(h), float(alpha), float(phi), float(de), float(e1), float(e2), float(e3), out)
    return out


def _rhs(P: np.ndarray, x, phi, de) -> np.ndarray:
    """x' (11,) of TP (1)-(6) at the state x (11,) (fahv_kernels.rhs)."""
    x12 = np.zeros(K.NX)
    x12[:11] = x
    out = np.empty(K.NX)
    K.rhs(P, x12, float(phi), float(de), np.empty(8), out)
    return out[:11]


def _spec(params: FahvParams, measure_hdot: bool) -> PlantSpec:
    extra_n, extra_u = ((HDOT_NAME,), (HDOT_UNIT,)) if measure_hdot else ((), ())
    return PlantSpec(STATE_NAMES, STATE_UNITS, INPUT_NAMES, INPUT_UNITS, OUTPUT_NAMES + extra_n,
                     OUTPUT_UNITS + extra_u, ENVELOPE, params.timestep)


class FahvPlant:
    """TP eqs. (1)-(11) integrated with fixed-step RK4 (substeps of params.timestep); units ft, slug, lbf, rad.
    measure_hdot: the output also carries hdot = V sin(gamma) (an altitude-rate sensor; see module docstring).

    The arithmetic is compiled (models/fahv_kernels.py); this object owns the parameter vector `kp` and the state
    buffer (12,): the 11 states and the down-range distance (compiled loops hold it: it is written in place).
    The kernel interface (experiments/lean.py): kernel = fahv_kernels.rk4_tick; kernel_args = (x (12,), kp, work)
    of rk4_tick, [h0 ft, POSE_SCALE] of fahv_kernels.pose, and wind (N, 3), wk (1,) of rk4_tick_wind, the tick a
    loop runs instead when wind has rows."""

    kernel = staticmethod(K.rk4_tick)

    def __init__(self, params: FahvParams = FahvParams(), *, measure_hdot: bool = False):
        self.params = params
        self.measure_hdot = bool(measure_hdot)
        self.spec = _spec(params, self.measure_hdot)
        self.kp = params_vector(params)
        self.t = 0.0
        self._x = np.zeros(K.NX)
        self._x[:11] = table1_state()
        self._work = np.zeros(K.NWORK + 8)
        self._n_sub = {}
        self._wind = np.zeros((0, 3))
        self._wk = np.zeros(1, dtype=np.int64)
        self._pose_params = np.array([params.h0, POSE_SCALE])
        self.set_wind(None)

    def set_wind(self, wind) -> None:
        """Body-axis wind [u, v, w] (N, 3) ft/s, one row per physics step from reset (the last held beyond); None or
        0 rows: none. Takes effect for the next compiled loop built on the plant."""
        w = wind_rows(wind, "ft/s")
        self._wind = w
        self.kernel_args = (self._x, self.kp, self._work, self._pose_params, self._wind, self._wk)

    # --- Plant protocol ---
    def reset(self, x0=None) -> None:
        """x0: (11,) state (ft, rad, ...); default TP Table 1. Refuses non-finite values, V <= 0 and altitudes outside
        the atmosphere model's range."""
        x = table1_state() if x0 is None else as_vector(x0, 11, "x0")
        if x[0] <= 0:
            raise ConfigError(f"x0: velocity V must be positive (ft/s), got {x[0]}")
        atmosphere(float(x[1]), self.params)
        self._x[:11] = x
        self._x[11] = 0.0
        self._wk[0] = 0
        self.t = 0.0

    def saturate(self, u: np.ndarray) -> tuple[float, float]:
        return K.saturate(self.kp, float(u[0]), float(u[1]))

    def substeps(self, dt: float) -> int:
        """RK4 substeps per tick of dt s (substeps of params.timestep)."""
        n = self._n_sub.get(dt)
        if n is None:
            n = self._n_sub[dt] = substeps(dt, self.params.timestep)
        return n

    def step(self, u, dt: float, disturbance=None) -> None:
        """Advance dt seconds with u = [phi, delta_e] (held, saturated to the actuator limits). No disturbance input."""
        u = np.asarray(u, dtype=float)
        if u.shape != (2,) or not (math.isfinite(u[0]) and math.isfinite(u[1])):
            raise ConfigError(f"u: expected two finite values [phi, delta_e (rad)], got {u.tolist()}")
        if disturbance is not None and np.size(disturbance) != 0:
            raise ConfigError("disturbance: the FAHV plant takes none (pass None)")
        if self._wind.shape[0]:
            K.rk4_tick_wind(self.kp, self._x, u, dt, self.substeps(dt), self._work, self._wind, self._wk)
        else:
            K.rk4_tick(self.kp, self._x, u, dt, self.substeps(dt), self._work)
        self.t += dt

    def state(self) -> np.ndarray:
        return self._x[:11].copy()

    def output(self) -> np.ndarray:
        out = np.empty(4 if self.measure_hdot else 3)
        K.output(self._x, self.measure_hdot, out)
        return out

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,) in units of 1000 ft: [down-range, 0, h - h0]; quaternion w-first for pitch gamma+alpha:
        z-up, y left, so a nose-up pitch is a negative rotation about +y)."""
        out = np.empty(7)
        K.pose(self._x, self.params.h0, POSE_SCALE, out)
        return out[:3], out[3:]

    # --- model access (tests, trim, benchmarks) ---
    def derivative(self, x, u, wind=None) -> np.ndarray:
        """x' for state x (11,) and input u = [phi, delta_e] (not saturated), TP eqs. (1)-(6), in the body-axis
        wind [u, v, w] ft/s (None: still air; fahv_kernels.rhs_wind). Shape (11,)."""
        x = as_vector(x, 11, "x")
        u = as_vector(u, 2, "u")
        atmosphere(float(x[1]), self.params)
        if wind is None:
            return _rhs(self.kp, x, u[0], u[1])
        w = as_vector(wind, 3, "wind")
        xx, out = np.zeros(K.NX), np.zeros(K.NX)
        xx[:11] = x
        K.rhs_wind(self.kp, xx, float(u[0]), float(u[1]), float(w[0]), float(w[2]), np.zeros(8), out)
        return out[:11]

    def air_data(self, x, wind) -> tuple[float, float]:
        """(airspeed ft/s, angle of attack rad) relative to the air at state x (11,) in the body-axis wind (3,)
        ft/s (fahv_kernels.air_data)."""
        x, w = as_vector(x, 11, "x"), as_vector(wind, 3, "wind")
        return K.air_data(float(x[0]), float(x[3]), float(w[0]), float(w[2]))

    def forces(self, x, u) -> Forces:
        """Lift, drag, thrust, moment and modal forces, TP eqs. (7)-(11), at x (11,), u (2,)."""
        x = as_vector(x, 11, "x")
        u = as_vector(u, 2, "u")
        atmosphere(float(x[1]), self.params)
        qbar, L, D, T, M, N1, N2, N3 = _forces(self.kp, x[0], x[1], x[3], u[0], u[1], x[5], x[7], x[9]).tolist()
        return Forces(qbar, L, D, T, M, (N1, N2, N3))


@dataclass(frozen=True)
class Trim:
    """Trim (equilibrium) at given V, h, gamma = 0: state x (11,), input u = [phi, delta_e], delta_c, residual =
    max |x'| over the rigid states after scaling (V' ft/s^2, gamma' and alpha' rad/s, q' rad/s^2)."""

    V: float
    h: float
    alpha: float
    phi: float
    delta_e: float
    delta_c: float
    eta: tuple[float, float, float]
    x: np.ndarray
    u: np.ndarray
    residual: float


def _eta_equilibrium(p: FahvParams, P: np.ndarray, V, h, alpha, de, eta_fixed=None):
    if not p.flexible:
        return (0.0, 0.0, 0.0)
    if eta_fixed is not None:
        return tuple(eta_fixed)
    N = _forces(P, V, h, alpha, 0.0, de, 0.0, 0.0, 0.0)[5:]          # N_eta = 0: eta = N / omega^2
    return tuple((N / P[K.W2:K.W2 + 3]).tolist())


def trim(V: float, h: float, params: FahvParams = FahvParams(), *, eta_fixed=None, tol: float = 1e-9) -> Trim:
    """Solve TP eqs. (1), (3), (5) = 0 at gamma = 0, q = 0 for alpha, phi, delta_e; eta from eq. (6) at rest
    (eta_i = N_i / omega_i^2), or held at eta_fixed (used by the calibration). Newton iteration with a numerical
    Jacobian. Raises ConfigError for bad V or h, or if no equilibrium is found."""
    if not (isinstance(V, (int, float)) and math.isfinite(V) and V > 0):
        raise ConfigError(f"trim V: must be a positive finite speed in ft/s, got {V!r}")
    atmosphere(h, params)
    P = params_vector(params)

    def residual(z):
        alpha, phi, de = z
        e = _eta_equilibrium(params, P, V, h, alpha, de, eta_fixed)
        d = _rhs(P, [V, h, 0.0, alpha, 0.0, e[0], 0.0, e[1], 0.0, e[2], 0.0], phi, de)
        return np.array([d[0], d[2] * V, d[4] * 100.0]), e

    z = newton_fd(lambda v: residual(v)[0], [0.03, 0.3, 0.2], tol=tol, step=1e-7)
    r, e = residual(z)
    alpha, phi, de = (float(v) for v in z)
    x = np.zeros(11)
    x[0], x[1], x[3] = V, h, alpha
    x[5::2] = e
    d = _rhs(P, x, phi, de)
    res = float(max(abs(d[0]), abs(d[2]), abs(d[3]), abs(d[4])))
    if not (np.all(np.isfinite(z)) and res < 1e-6 and abs(alpha) < 0.5):
        raise ConfigError(f"trim: no equilibrium found at V={V} ft/s, h={h} ft (residual {res:.3g})")
    return Trim(V, h, alpha, phi, de, params.kec * de, tuple(float(v) for v in e), x, np.array([phi, de]), res)


def calibrate_modal_loads(params: FahvParams = FahvParams(), V: float = TABLE1_RIGID[0],
                          h: float = TABLE1_RIGID[1], eta=TABLE1_ETA) -> tuple[float, float, float]:
    """derived: the n_i of N_i = qbar S n_i C_L,rigid for which the trim at (V, h) has eta = `eta` (TP Table 1).

    Trim with eta held at `eta` (alpha, phi, delta_e), then n_i = omega_i^2 eta_i / (qbar S C_L,rigid)."""
    tr = trim(V, h, params, eta_fixed=eta)
    qS = 0.5 * atmosphere(h, params) * V * V * params.S
    CLr = params.CL_alpha * tr.alpha + (params.CL_de + params.CL_dc * params.kec) * tr.delta_e + params.CL_0
    return tuple(w * w * e / (qS * CLr) for w, e in zip(params.omega, eta))


def parker_rigid_forces(V: float, h: float, alpha: float, phi: float, de: float, params: FahvParams = FahvParams()):
    """Parker's rigid CFM with dimensional thrust (RS §4-§5), no canard, no eta: (L, D, T, M) in lbf/ft, lbf ft/ft.
    Reference for tests of the rigid-only plant (which uses the q̄S form of TP eq. (9) scaled at QBAR_REF)."""
    from mjtestbed.models.fahv_params import _BETA

    b = _BETA
    qS = 0.5 * atmosphere(h, params) * V * V * params.S
    CL = params.CL_alpha * alpha + params.CL_de * de + params.CL_0
    CD = (params.CD_alpha2 * alpha**2 + params.CD_alpha * alpha + params.CD_de2 * de**2 + params.CD_de * de
          + params.CD_0)
    CM = params.CM_alpha2 * alpha**2 + params.CM_alpha * alpha + params.CM_0 + params.CM_de * de
    T = ((b[0] * phi + b[1]) * alpha**3 + (b[2] * phi + b[3]) * alpha**2 + (b[4] * phi + b[5]) * alpha
         + (b[6] * phi + b[7]))
    return qS * CL, qS * CD, T, params.zT * T + qS * params.cbar * CM


__all__ = ["FahvPlant", "FahvParams", "Forces", "Trim", "trim", "atmosphere", "calibrate_modal_loads",
           "table1_state", "parker_rigid_forces", "QBAR_REF", "POSE_SCALE"]

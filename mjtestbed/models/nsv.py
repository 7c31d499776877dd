"""Near-space vehicle (NSV): analytic 6-DOF attitude model on NASA's winged-cone data (reference/nsv_parameters.md).

State x (paper coordinates), shape (6,): [alpha, beta, mu, p, q, r]  (rad, rad/s); output y = x (full state).
Input u, shape (3,): [delta_a (right elevon), delta_e (left elevon), delta_r (rudder)] in rad, |delta| <= 20 deg
(reference §6, §8 item 9); positive elevon = trailing edge up, positive rudder = trailing edge left (TM p. 6).
Disturbance, shape (3,): external moments [d_l, d_m, d_n] in N m about the c.g. in body axes, added to the aerodynamic
moments: they are the (l_T, m_T, n_T) slot of NP eqs. (10)-(12).

Equations (NP = the NSV paper; reference §5, §5.1):
    alpha, beta, mu kinematics: NP (7)-(9) with thrust T = 0 (unpowered, as every attitude-only code base: ZYK, CPP)
    body rates: omega_dot = I^-1 (M - omega x I omega), written with the inertia-combination coefficients of
    reference §5 (NP (10)-(12) without the self-rate terms I^p_pp p ..., which exist only for time-varying inertia;
    the inertia here is constant).
    Forces D, L, Y = qbar S C_{D,L,Y}; moments about the moment reference centre transferred to the c.g. with the
    report's signs (reference §4.1, §8 item 4): M = M_mrc - x_cg Z, Z = -D sin(alpha) - L cos(alpha);
    N = N_mrc + x_cg Y; rolling moment unchanged.
Translational states are held (attitude-only model): V, h (hence rho, Mach, qbar), gamma and chi are constants of the
flight condition; NP (1)-(6) are not integrated. pose() advances the position along the held velocity by NP (1)-(3).

Perturbations for robustness scenarios (the true plant differs from the controller's nominal model):
inertia_scale, mass_scale, density_scale, aero_scale (C_L, C_D, C_Y, C_l, C_m, C_n; ZYK pull-bias, reference §7) and
a time-varying multiplicative factor 1 + aero_sin_amplitude sin(t + k pi/3) on the six coefficients (ZYK, §7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError, check_finite, check_positive
from mjtestbed.models.base import PlantSpec, as_vector, substeps
from mjtestbed.models import nsv_aero
from mjtestbed.models import nsv_kernels as nk
from mjtestbed.models.nsv_aero import ALPHA_RANGE_DEG, FixedMachAero, us76
from mjtestbed.models.solvers import newton_fd
from mjtestbed.models.turbulence import wind_rows

STATE_NAMES = ("alpha", "beta", "mu", "p", "q", "r")
STATE_UNITS = ("rad", "rad", "rad", "rad/s", "rad/s", "rad/s")
INPUT_NAMES = ("delta_a", "delta_e", "delta_r")
DISTURBANCE_NAMES = ("d_l", "d_m", "d_n")
DISTURBANCE_UNITS = ("N m",) * 3
DEG = nk.DEG
FT = 0.3048                      # m per ft
SLUG_FT2 = 14.59390294 * FT**2   # kg m^2 per slug ft^2
# Divergence envelope: alpha beyond the fits' 12 deg (reference §4.1); |beta| 20 deg keeps tan(beta), sec(beta)
# tame; |mu| 90 deg; body rates 3 rad/s (far outside any attitude manoeuvre of this vehicle). Assumed.
ENVELOPE = (12.0 * DEG, 20.0 * DEG, 90.0 * DEG, 3.0, 3.0, 3.0)

_F3 = tuple[float, float, float]
_F6 = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class NSVParams:
    """Vehicle, flight condition and perturbation. Sources: reference/nsv_parameters.md (section numbers)."""

    # Mass set: gross (300,000 lb) vehicle, reference §2 "recommended sets": TM Fig. 33 plot readings (+/-5 %).
    # Chosen over the empty set because the Mach-15 / 110 kft point is the gross-weight cruise point (WS, AER, PYw)
    # and because with the empty set's c.g. (4.47 m aft of the mrc) the elevons trim only alpha in [-1, 2.5] deg
    # (docs/assumptions/nsv.md, A3).
    mass: float = 136078.0                      # kg, 300,000 lb (TM; K05; BW mass_full)
    inertia: _F3 = (0.97e6 * SLUG_FT2, 9.9e6 * SLUG_FT2, 9.9e6 * SLUG_FT2)  # I_xx, I_yy = I_zz, TM Fig. 33
    inertia_xz: float = 0.0                     # kg m^2, TM: products of inertia negligible
    x_cg: float = 9.45 * FT                     # m, mrc -> c.g., positive aft (TM Fig. 33 at 300 klb; BW 2.9 m)
    s_ref: float = 334.73                       # m^2, 3603 ft^2 (TM Table I)
    span: float = 18.288                        # m, 60 ft (TM Table I)
    chord: float = 24.384                       # m, 80 ft (TM Table I)
    # Flight condition: Mach 15, 110,000 ft (reference §3, winged-cone cruise point), US76 atmosphere.
    altitude: float = 33528.0                   # m, 110,000 ft
    velocity: float = 4590.3                    # m/s, 15,060 ft/s (WS, AER, PYw); M = 15.02 with US76 a
    gamma: float = 0.0                          # rad, flight-path angle, held (reference §3: gamma = 0)
    chi: float = 0.0                            # rad, heading, held (ZYK: chi = 0)
    gravity: float = 9.80665                    # m/s^2 (US76 g0)
    timestep: float = 0.01                      # s, RK4 substep (assumed; PYw uses dt = 0.01 s)
    delta_limit_deg: float = 20.0               # deg, reference §6 recommendation (TM data range)
    # Perturbation of the true plant against the nominal model (1 = nominal).
    inertia_scale: _F3 = (1.0, 1.0, 1.0)
    mass_scale: float = 1.0
    density_scale: float = 1.0
    aero_scale: _F6 = (1.0,) * 6                # on C_L, C_D, C_Y, C_l, C_m, C_n
    aero_sin_amplitude: float = 0.0             # ZYK: 0.2 -> factor 1 + 0.2 sin(t + k pi/3), k = 0..5

    def __post_init__(self):
        check_positive("plant_params", mass=self.mass, x_cg=self.x_cg, s_ref=self.s_ref, span=self.span,
                       chord=self.chord, velocity=self.velocity, gravity=self.gravity, timestep=self.timestep,
                       delta_limit_deg=self.delta_limit_deg, mass_scale=self.mass_scale,
                       density_scale=self.density_scale)
        check_finite("plant_params", inertia=self.inertia, inertia_xz=self.inertia_xz, gamma=self.gamma,
                     chi=self.chi, altitude=self.altitude, inertia_scale=self.inertia_scale,
                     aero_scale=self.aero_scale, aero_sin_amplitude=self.aero_sin_amplitude)
        if len(self.inertia) != 3 or min(self.inertia) <= 0:
            raise ConfigError(f"plant_params.inertia: three positive values (I_xx, I_yy, I_zz) needed, got "
                              f"{self.inertia}")
        if len(self.inertia_scale) != 3 or min(self.inertia_scale) <= 0:
            raise ConfigError(f"plant_params.inertia_scale: three positive factors needed, got {self.inertia_scale}")
        if len(self.aero_scale) != 6 or min(self.aero_scale) <= 0:
            raise ConfigError(f"plant_params.aero_scale: six positive factors (C_L, C_D, C_Y, C_l, C_m, C_n) "
                              f"needed, got {self.aero_scale}")
        if not 0 <= self.aero_sin_amplitude < 1:
            raise ConfigError(f"plant_params.aero_sin_amplitude: allowed 0 <= value < 1, got "
                              f"{self.aero_sin_amplitude}")
        if self.delta_limit_deg > nsv_aero.DELTA_LIMIT_DEG:
            raise ConfigError(f"plant_params.delta_limit_deg: the fits are valid to +/-{nsv_aero.DELTA_LIMIT_DEG}"
                              f" deg only, got {self.delta_limit_deg}")
        if abs(self.gamma) >= 1.2:
            raise ConfigError(f"plant_params.gamma: |gamma| must stay below 1.2 rad, got {self.gamma}")
        ix, iy, iz = (a * s for a, s in zip(self.inertia, self.inertia_scale))
        if ix * iz - self.inertia_xz**2 <= 0:
            raise ConfigError(f"plant_params.inertia_xz: I_xx I_zz - I_xz^2 must be positive, got I_xz = "
                              f"{self.inertia_xz}")
        if not (ix + iy > iz and iy + iz > ix and ix + iz > iy):
            raise ConfigError(f"plant_params.inertia: violates the triangle inequality: {(ix, iy, iz)}")
        us76(self.altitude)        # altitude range check
        nsv_aero.check_range(self.mach, 0.0)

    @property
    def mach(self) -> float:
        return self.velocity / us76(self.altitude)[1]

    def nominal(self) -> "NSVParams":
        """The same vehicle and flight condition without perturbation (the controller's model)."""
        from dataclasses import replace

        return replace(self, inertia_scale=(1.0, 1.0, 1.0), mass_scale=1.0, density_scale=1.0,
                       aero_scale=(1.0,) * 6, aero_sin_amplitude=0.0)


def inertia_coefficients(ixx: float, iyy: float, izz: float, ixz: float) -> np.ndarray:
    """Reference §5 table: [I^p_qr, I^p_pq, g^p_l, g^p_n, I^q_pr, I^q_(r2-p2), g^q_m, I^r_pq, I^r_qr, g^r_n]
    (Stevens-Lewis c1, c2, c3, c4, c5, c6, c7, c8, -c2, c9), shape (10,)."""
    gam = ixx * izz - ixz**2
    c2 = ixz * (ixx - iyy + izz) / gam
    return np.array([
        (iyy * izz - izz**2 - ixz**2) / gam, c2, izz / gam, ixz / gam,
        (izz - ixx) / iyy, ixz / iyy, 1.0 / iyy,
        (ixx**2 - ixx * iyy + ixz**2) / gam, -c2, ixx / gam,
    ])


class NSVModel:
    """Forces, moments and the two loops' terms f_s, g_s, f_f, g_f of NP (13)-(14) for one parameter set.

    Used by the plant (true parameters) and by the schemes (nominal parameters). The arithmetic is compiled
    (models/nsv_kernels.py); this object owns its parameter vector `kp`, the fit tensor `aero.big` and scratch.
    """

    def __init__(self, params: NSVParams):
        self.params = params
        rho, a, _, _ = us76(params.altitude)
        self.rho = rho * params.density_scale
        self.mach = params.velocity / a
        self.aero = FixedMachAero(self.mach)
        self.qbar = 0.5 * self.rho * params.velocity**2
        self.mass = params.mass * params.mass_scale
        ix, iy, iz = (v * s for v, s in zip(params.inertia, params.inertia_scale))
        self.inertia = np.array([[ix, 0.0, -params.inertia_xz], [0.0, iy, 0.0], [-params.inertia_xz, 0.0, iz]])
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.ic = inertia_coefficients(ix, iy, iz, params.inertia_xz)
        self.scale = np.asarray(params.aero_scale, dtype=float)
        self.sin_amp = params.aero_sin_amplitude
        self.alpha_lo, self.alpha_hi = ALPHA_RANGE_DEG
        qs = self.qbar * params.s_ref
        cg = math.cos(params.gamma)
        kp = np.zeros(nk.NP_)
        kp[[nk.QS, nk.QSB, nk.QSC, nk.XCG, nk.B2V, nk.C2V, nk.MV, nk.MGC, nk.GCV, nk.TG, nk.ALO, nk.AHI,
            nk.SIN_AMP]] = (qs, qs * params.span, qs * params.chord, params.x_cg, params.span / (2 * params.velocity),
                            params.chord / (2 * params.velocity), self.mass * params.velocity,
                            self.mass * params.gravity * cg, params.gravity * cg / params.velocity,
                            math.tan(params.gamma), self.alpha_lo, self.alpha_hi, self.sin_amp)
        kp[nk.SCALE:nk.SCALE + 6] = self.scale
        kp[nk.IC:nk.IC + 10] = self.ic
        self.kp = kp
        self._qs, self._cg = qs, cg
        self.cnt = np.zeros(1, dtype=np.int64)      # fit evaluations with alpha clamped into the validity range
        self._pre = np.empty((nk.NFIT, nk.NPOW))
        self._work = np.empty(128)
        self._f = np.empty(6)      # forces/moments buffer: [D, L, Y, l, m, n]

    @property
    def clamped(self) -> int:
        """Fit evaluations so far with alpha clamped into the fits' range."""
        return int(self.cnt[0])

    @clamped.setter
    def clamped(self, value: int) -> None:
        self.cnt[0] = value

    # -- aerodynamics --------------------------------------------------------------------------------------------
    def coefficients(self, alpha: float, beta: float, p: float, q: float, r: float, delta,
                     t: float = 0.0) -> tuple[float, float, float, float, float, float]:
        """Total (C_D, C_L, C_Y, C_l, C_m about mrc, C_n about mrc) by reference §4.1, perturbation applied
        (factor k of aero_scale and 1 + aero_sin_amplitude sin(t + k pi/3), k = 0..5 for C_L, C_D, C_Y, C_l, C_m,
        C_n). alpha, beta rad; rates rad/s; delta (3,) rad. alpha is clamped into the fits' range (counted in
        self.clamped); the plant refuses deflections out of range before calling this."""
        w = self._work
        nk.prepare(self.aero.big, np.asarray(delta, dtype=float) / DEG, self._pre)
        nk.fits(self._pre, nk.alpha_deg(float(alpha), self.kp, self.cnt), w[:28])
        nk.totals(w[:28], float(beta), float(p), float(q), float(r), float(t), self.kp, w[28:34])
        return tuple(w[28:34].tolist())

    def forces_moments(self, x, delta, t: float = 0.0) -> np.ndarray:
        """[D, L, Y (N), l, m, n (N m about the c.g.)] at state x (6,), deflections delta (3,) rad; shape (6,),
        an internal buffer. M = M_mrc - x_cg Z, Z = -D sin(alpha) - L cos(alpha); N = N_mrc + x_cg Y."""
        w = self._work
        nk.prepare(self.aero.big, np.asarray(delta, dtype=float) / DEG, self._pre)
        nk.fm_at(np.asarray(x, dtype=float), self._pre, float(t), self.kp, self.cnt, w[:28], w[28:34], self._f)
        return self._f

    def controller_terms(self, x, delta_prev):
        """What a model-based controller needs at state x with the last deflections delta_prev: ((D, L, Y, l, m, n)
        at delta_prev (6,), (l, m, n) at delta = 0 (3,), B = d(l, m, n)/d delta at delta = 0 (3, 3), N m/rad;
        reference §5.2 with the c.g. transfer), new arrays."""
        fm_prev, m0, B = np.empty(6), np.empty(3), np.empty((3, 3))
        nk.controller_terms(np.asarray(x, dtype=float), np.asarray(delta_prev, dtype=float), self.kp,
                            self.aero.big, self.aero.zero_slope, self.cnt, self._pre, self._work, fm_prev, m0, B)
        return fm_prev, m0, B

    # -- the two loops (NP (13)-(14)) ----------------------------------------------------------------------------
    def f_slow(self, x: np.ndarray, lift: float, side: float, out: np.ndarray) -> np.ndarray:
        """f_s of NP (13): the force and gravity terms of NP (7)-(9) with T = 0, (3,) rad/s into out."""
        nk.f_slow(np.asarray(x, dtype=float), float(lift), float(side), self.kp, out)
        return out

    def f_fast_inertial(self, w: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Inertial coupling of reference §5 (omega x I omega terms): (3,) rad/s^2 into out."""
        nk.f_fast_inertial(np.asarray(w, dtype=float), self.kp, out)
        return out

    def moment_accel(self, mom: np.ndarray, out: np.ndarray) -> np.ndarray:
        """I^-1 M via the g coefficients of reference §5: (3,) N m -> (3,) rad/s^2 into out."""
        nk.moment_accel(float(mom[0]), float(mom[1]), float(mom[2]), self.kp, out)
        return out

    def derivative(self, t: float, x, delta, dist) -> np.ndarray:
        """Right-hand side of NP (7)-(12) (T = 0, constant inertia): (6,) state derivative."""
        out = np.empty(6)
        nk.prepare(self.aero.big, np.asarray(delta, dtype=float) / DEG, self._pre)
        nk.derivative(float(t), np.asarray(x, dtype=float), self._pre, np.asarray(dist, dtype=float), self.kp,
                      self.cnt, self._work, out)
        return out

    def control_jacobian(self, alpha: float, out: np.ndarray) -> np.ndarray:
        """d[l, m, n]/d[delta_a, delta_e, delta_r] (N m/rad) at delta = 0, beta = 0 and rates 0, shape (3, 3) into
        out (the SCITE allocation form, reference §5.2, with the c.g. transfer). Perturbation factors applied."""
        a_deg = min(max(alpha / DEG, self.alpha_lo), self.alpha_hi)
        sl = np.empty(56)
        nk.fits(self.aero.zero_slope, a_deg, sl)
        nk.jacobian(float(alpha), sl[28:], self.kp, out)
        return out

    def trim(self, *, tol: float = 1e-12) -> tuple[float, float]:
        """Wings-level trim at the flight condition (beta = mu = p = q = r = 0, delta_a = delta_e, delta_r = 0):
        (alpha, delta) in rad solving L = m g cos(gamma) (alpha_dot = 0 with q = 0, NP (7)) and pitching moment
        about the c.g. = 0 (q_dot = 0, NP (11)). Newton iteration on the two residuals; ConfigError if no trim
        exists inside the fits' alpha range and the deflection limit."""
        x = np.zeros(6)
        dl = np.zeros(3)
        z = np.array([2.0 * DEG, 0.0])
        w = self.params.mass * self.params.mass_scale * self.params.gravity * self._cg

        def res(v):
            x[0] = v[0]
            dl[0] = dl[1] = v[1]
            fm = self.forces_moments(x, dl)
            return np.array([(fm[1] - w) / w, fm[4] / (self._qs * self.params.chord)])

        z = newton_fd(res, z, tol=tol, step=1e-6)
        a_deg, d_deg = z[0] / DEG, z[1] / DEG
        if not (np.max(np.abs(res(z))) < 1e-8 and self.alpha_lo <= a_deg <= self.alpha_hi
                and abs(d_deg) <= self.params.delta_limit_deg):
            raise ConfigError(f"no trim inside the fits' range at this flight condition (alpha {a_deg:.3f} deg, "
                              f"elevons {d_deg:.3f} deg)")
        return float(z[0]), float(z[1])




def _spec(timestep: float) -> PlantSpec:
    return PlantSpec(STATE_NAMES, STATE_UNITS, INPUT_NAMES, ("rad",) * 3, STATE_NAMES, STATE_UNITS, ENVELOPE,
                     timestep)


def pose_params(gamma: float, chi: float, velocity: float = 0.0, altitude: float = 0.0) -> np.ndarray:
    """nsv_kernels.pose's Q (9,) for the held flight path (gamma, chi rad; V m/s; h m): q_z(chi) q_y(gamma), V, h,
    cos(gamma) cos(chi), cos(gamma) sin(chi), sin(gamma)."""
    q_zy = nk.qmul(math.cos(chi / 2), 0.0, 0.0, math.sin(chi / 2), math.cos(gamma / 2), 0.0, math.sin(gamma / 2), 0.0)
    cg = math.cos(gamma)
    return np.r_[q_zy, velocity, altitude, cg * math.cos(chi), cg * math.sin(chi), math.sin(gamma)]


def attitude_quat(alpha: float, beta: float, mu: float, gamma: float, chi: float) -> np.ndarray:
    """z-up rendering quaternion (4,) of the body at aerodynamic angles (alpha, beta, mu) on the held flight path
    (gamma, chi), all rad: the attitude of NSVPlant.pose()."""
    out = np.empty(7)
    nk.pose(np.array([alpha, beta, mu, 0.0, 0.0, 0.0]), 0.0, pose_params(gamma, chi), out)
    return out[3:]


class NSVPlant:
    """The analytic NSV attitude plant behind the Plant interface, fixed-step RK4 (substeps of params.timestep).

    The kernel interface (experiments/lean.py): kernel = nsv_kernels.rk4_tick; kernel_args = (x (6,), P, BIG, cnt,
    pre, work) of rk4_tick, Q (9,) of nsv_kernels.pose, and wind (N, 3), wk (1,) of rk4_tick_wind, the tick a loop
    runs instead when wind has rows; x is the state buffer, written in place. Wind: off unless `set_wind` is given a series."""

    kernel = staticmethod(nk.rk4_tick)

    def __init__(self, params: NSVParams = NSVParams()):
        self.params = params
        self.model = NSVModel(params)
        self.spec = _spec(params.timestep)
        self.t = 0.0
        self._x = np.zeros(6)
        self._zero_d = np.zeros(3)
        self._lim = params.delta_limit_deg * DEG
        self._n_sub = {}
        self.pose_params = pose_params(params.gamma, params.chi, params.velocity, params.altitude)
        self._wk = np.zeros(1, dtype=np.int64)
        self.set_wind(None)

    def set_wind(self, wind) -> None:
        """Body-axis wind [u, v, w] (N, 3) m/s (x forward, z down), one row per physics step from reset (the last
        held beyond); None or 0 rows: none (nsv_kernels.derivative_wind). Takes effect for the next compiled loop
        built on the plant."""
        w = wind_rows(wind, "m/s")
        self._wind = w / self.params.velocity          # the kernels take it over V
        m = self.model
        self.kernel_args = (self._x, m.kp, m.aero.big, m.cnt, m._pre, m._work, self.pose_params, self._wind,
                            self._wk)

    def air_data(self, x, wind) -> tuple[float, float, float]:
        """(airspeed m/s, alpha rad, beta rad) relative to the air at state x (6,) in the body-axis wind (3,) m/s
        (nsv_kernels.air_data)."""
        x, w = as_vector(x, 6, "x"), as_vector(wind, 3, "wind")
        va, a, b = nk.air_data(float(x[0]), float(x[1]), w / self.params.velocity)
        return va * self.params.velocity, a, b

    def reset(self, x0=None) -> None:
        """x0 (6,) [alpha, beta, mu, p, q, r]; None: the wings-level trim (NSVModel.trim). ConfigError when alpha
        is outside the fits' range or x0 is outside the envelope."""
        if x0 is None:
            x = np.zeros(6)
            x[0] = self.model.trim()[0]
        else:
            x = as_vector(x0, 6, "initial state").copy()
        a_deg = x[0] / DEG
        if not ALPHA_RANGE_DEG[0] <= a_deg <= ALPHA_RANGE_DEG[1]:
            raise ConfigError(f"initial state: alpha {a_deg:.4g} deg outside the fits' range; allowed "
                              f"{ALPHA_RANGE_DEG[0]}..{ALPHA_RANGE_DEG[1]} deg")
        if np.any(np.abs(x) > np.asarray(ENVELOPE)):
            raise ConfigError(f"initial state: {x.tolist()} outside the envelope {ENVELOPE}")
        self._x[:] = x              # in place: compiled loops hold this buffer
        self._wk[0] = 0
        self.t = 0.0
        self.model.clamped = 0

    def step(self, u, dt: float, disturbance=None) -> None:
        """Advance dt s with deflections u (3,) rad and disturbance moments (3,) N m held (zero-order hold).
        ConfigError for non-finite u or |u_i| above the deflection limit (the fits are invalid beyond it: the
        scheme's allocation must saturate)."""
        ul = _checked3(u, "input [delta_a, delta_e, delta_r]")
        lim = self._lim + 1e-12
        if not all(-lim <= v <= lim for v in ul):
            raise ConfigError(f"input: deflections {[round(v / DEG, 4) for v in ul]} deg exceed the limit +/-"
                              f"{self.params.delta_limit_deg} deg")
        dl = self._zero_d if disturbance is None else np.array(_checked3(disturbance, "disturbance [d_l, d_m, d_n]"))
        n = self._n_sub.get(dt)
        if n is None:
            n = self._n_sub[dt] = substeps(dt, self.params.timestep)
        m = self.model
        if self._wind.shape[0]:
            nk.rk4_tick_wind(self._x, np.array(ul), dl, self.t, dt, n, m.kp, m.aero.big, m.cnt, m._pre, m._work,
                             self._wind, self._wk)
        else:
            nk.rk4_tick(self._x, np.array(ul), dl, self.t, dt, n, m.kp, m.aero.big, m.cnt, m._pre, m._work)
        self.t += dt

    def state(self) -> np.ndarray:
        return self._x.copy()

    def output(self) -> np.ndarray:
        return self._x.copy()

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """z-up world pose: world axes (North, West, Up) = diag(1, -1, -1) NED; body axes (forward, left, up).

        Attitude: R_ned<-body = R_ned<-wind(chi, gamma, mu) R_wind<-body(alpha, beta) with R_ned<-wind = Rz(chi)
        Ry(gamma) Rx(mu) (velocity frame banked by mu about the velocity vector) and R_wind<-body the standard
        stability/wind rotation ([1, 0, 0] in wind axes = [cos a cos b, sin b, sin a cos b] in body axes);
        the rendering rotation is T R_ned<-body T, T = diag(1, -1, -1). Position: NP (1)-(3) with V, gamma, chi
        held: distance V t along the held velocity, altitude h + V sin(gamma) t."""
        out = np.empty(7)
        nk.pose(self._x, self.t, self.pose_params, out)
        return out[:3], out[3:]


def _checked3(value, name: str) -> list:
    """value as a list of 3 finite floats, or the ConfigError of as_vector."""
    arr = np.asarray(value, dtype=float)
    vals = arr.tolist() if arr.shape == (3,) else None
    if vals is None or not all(math.isfinite(v) for v in vals):
        as_vector(value, 3, name)          # raises with the field name and what is allowed
    return vals

"""Torpedo UUV plants (REMUS 100, Prestero 2001): a MuJoCo free body with exact added mass, and the Fossen 6-DOF twin.

State (both plants, the UUV paper's coordinates, eq. (1)-(2)), shape (12,):
    [x, y, z, phi, theta, psi, u, v, w, p, q, r]
    NED position (m), ZYX Euler angles (rad), body-frame (FRD) linear (m/s) and angular (rad/s) velocities.
Input, shape (3,): [X, M, N] = the non-zero entries of the paper's tau = [eta_X, 0, 0, 0, eta_M, eta_N]
    (surge force N, pitch and yaw moments N m, FRD body frame at CB). The vehicle is underactuated.
Output, shape (6,): [x, y, z, phi, theta, psi] (Assumption 3: velocities are not measured); with
    UUVParams.measure_velocities the full state (12,) (used by the full-state comparison scheme only).
Disturbance (optional), shape (6,): body-frame generalised force [X, Y, Z, K, M, N] (FRD, at CB) added to tau.
Ocean current (optional, `set_current`): a NED current series, one row per control tick, held over the tick; the
hydrodynamics act on the relative velocity nu_r = nu - nu_c (uuv_kernels, Fossen 2021, Sec. 8.3).

Frames: the UUV model works in Fossen's NED world / FRD body frames. MuJoCo's world is z-up and its body axes FLU;
the two differ by the 180-degree rotation T = diag(1, -1, -1) about x, applied to world and body alike. The only
conversions are `ned_to_zup` (poses) and `_flip` (vectors), below.

Dynamics (Fossen 2011, eq. (7.190)):  M nudot + C_RB(nu) nu + C_A(nu) nu + D(nu) nu + g(eta) = tau,
M = M_RB + M_A (mjtestbed.models.uuv_params), D(nu) nu and C_A(nu) nu from mjtestbed.models.uuv_kernels.
"""

from __future__ import annotations

from importlib import resources

import mujoco
import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.models.base import PlantSpec, as_vector, substeps
from mjtestbed.models import uuv_kernels
from mjtestbed.models.hydrodynamics import TorpedoHydrodynamics
from mjtestbed.models.rotations import euler_to_matrix, euler_to_quat
from mjtestbed.models.uuv_params import UUVParams

__all__ = ["UUVParams", "TorpedoMujoco", "TorpedoFossen", "ned_to_zup", "STATE_NAMES", "INPUT_NAMES",
           "OUTPUT_NAMES", "DISTURBANCE_NAMES", "DISTURBANCE_UNITS", "load_torpedo_model"]

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
STATE_UNITS = ("m",) * 3 + ("rad",) * 3 + ("m/s",) * 3 + ("rad/s",) * 3
INPUT_NAMES = ("X", "M", "N")
INPUT_UNITS = ("N", "N m", "N m")
OUTPUT_NAMES = STATE_NAMES[:6]
DISTURBANCE_NAMES = ("X_d", "Y_d", "Z_d", "K_d", "M_d", "N_d")
DISTURBANCE_UNITS = ("N",) * 3 + ("N m",) * 3
# Divergence envelope: |theta| near pi/2 is the ZYX singularity of eq. (1); the rest are far outside any sane run.
ENVELOPE = (1e4, 1e4, 1e4, 1e3, 1.45, 1e4, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0)
_BUOYANCY_EPS_MASS = 1e-6   # kg, mass of the gravcomp child body carrying B (mujoco_notes.md §5.7)


def _flip(v) -> np.ndarray:
    """T v with T = diag(1, -1, -1): NED <-> z-up world vectors and FRD <-> FLU body vectors (T is its own inverse)."""
    return np.array([v[0], -v[1], -v[2]], dtype=float)


def ned_to_zup(position_ned, quat_ned) -> tuple[np.ndarray, np.ndarray]:
    """Pose of the FRD body in NED -> pose of the FLU body in MuJoCo's z-up world (and back: the map is an involution).

    position: T p. Orientation: R_zup = T R_ned T, i.e. conjugation by the 180-degree x rotation, which keeps w and x
    of the quaternion and negates y and z. Quaternions w-first.
    """
    q = np.asarray(quat_ned, dtype=float)
    return _flip(position_ned), np.array([q[0], q[1], -q[2], -q[3]])


def _spec(params: UUVParams) -> PlantSpec:
    outs = STATE_NAMES if params.measure_velocities else OUTPUT_NAMES
    units = STATE_UNITS[: len(outs)]
    return PlantSpec(STATE_NAMES, STATE_UNITS, INPUT_NAMES, INPUT_UNITS, outs, units, ENVELOPE, params.timestep)


def _initial_state(x0) -> np.ndarray:
    x = np.zeros(12) if x0 is None else as_vector(x0, 12, "initial state")
    if abs(x[4]) >= 1.45:
        raise ConfigError(f"initial state: |theta| must stay below 1.45 rad (ZYX singularity), got {x[4]}")
    return x


class _TorpedoBase:
    def __init__(self, params: UUVParams):
        if not isinstance(params, UUVParams):
            raise ConfigError(f"plant_params: expected UUVParams, got {type(params).__name__}")
        self.params = params
        self.spec = _spec(params)
        self.hydro = TorpedoHydrodynamics(params)
        self.t = 0.0
        self._tau = np.zeros(6)
        self.current = np.zeros(3)      # the NED current (m/s) of the tick, read by the kernels
        self.current_series = None
        self._tick = 0

    def set_current(self, series) -> None:
        """The NED current (m/s) per control tick, (n, 3) (models.current.CurrentParams.series), or None for none.
        Tick k (the k-th step after reset) holds row min(k, n - 1)."""
        self.current_series = None if series is None else np.ascontiguousarray(series, dtype=float)
        if self.current_series is not None and (self.current_series.ndim != 2 or self.current_series.shape[1] != 3):
            raise ConfigError(f"current: expected a (n, 3) NED series, got shape {self.current_series.shape}")
        self._hold_current(0)

    def _hold_current(self, k: int) -> None:
        self._tick = k
        if self.current_series is None:
            self.current[:] = 0.0
        else:
            self.current[:] = self.current_series[min(k, self.current_series.shape[0] - 1)]

    def _next_tick(self) -> None:
        if self.current_series is not None:
            self._hold_current(self._tick + 1)

    def _input(self, u, disturbance) -> np.ndarray:
        """tau (6,) FRD = [X, 0, 0, 0, M, N] + disturbance."""
        u = np.asarray(u, dtype=float)
        if u.shape != (3,):
            raise ConfigError(f"input: expected [X, M, N] of shape (3,), got shape {u.shape}")
        tau = self._tau
        tau[:] = 0.0
        tau[0], tau[4], tau[5] = u
        if disturbance is not None:
            tau += np.asarray(disturbance, dtype=float)
        return tau

    def output(self) -> np.ndarray:
        x = self.state()
        return x if self.params.measure_velocities else x[:6]


class TorpedoFossen(_TorpedoBase):
    """Analytic twin: eq. (1)-(2) in Fossen's form, integrated with fixed-step RK4 (substeps of params.timestep),
    compiled (uuv_kernels.rk4):

    nudot = M^-1 (tau - C_RB(nu) nu - C_A(nu) nu - D(nu) nu - g(eta));  pdot = R(Theta) v;  Thetadot = T(Theta) omega.

    The kernel interface (experiments/lean.py): kernel = uuv_kernels.rk4; kernel_args = (x (12,), c, M_A, M_RB,
    M^-1, (W, B, z_g), the NED current (3,), scratch (7, 12)): the state buffer (written in place) and rk4's other
    arguments.
    """

    kernel = staticmethod(uuv_kernels.rk4)

    def __init__(self, params: UUVParams = UUVParams()):
        super().__init__(params)
        self.M = params.mass_matrix()
        self.Minv = np.linalg.inv(self.M)
        self._mrb = params.rigid_body_mass_matrix()
        self._wbz = np.array([params.weight, params.buoyancy, params.z_g])
        self._args = (self.hydro.coefficients, self.hydro.MA, self._mrb, self.Minv, self._wbz, self.current,
                      np.zeros((7, 12)))
        self._x = np.zeros(12)
        self.kernel_args = (self._x,) + self._args

    def reset(self, x0=None) -> None:
        self._x[:] = _initial_state(x0)
        self._hold_current(0)
        self.t = 0.0

    def derivative(self, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """(12,) state, (6,) tau -> (12,) state derivative: [R(Theta) v, T(Theta) omega, M^-1 (tau + forces)]."""
        out = np.empty(12)
        uuv_kernels.derivative(np.asarray(x, dtype=float), np.asarray(tau, dtype=float), *self._args, out)
        return out

    def step(self, u, dt: float, disturbance=None) -> None:
        """Advance dt seconds with u (and the disturbance) held (zero-order hold)."""
        tau = self._input(u, disturbance)
        n = substeps(dt, self.params.timestep)
        uuv_kernels.rk4(self._x, tau, dt / n, n, *self._args)
        self.t += dt
        self._next_tick()

    def state(self) -> np.ndarray:
        return self._x.copy()

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        out = np.empty(7)
        uuv_kernels.twin_pose(self._x, out)
        return out[:3], out[3:]


def load_torpedo_model(params: UUVParams = UUVParams()) -> mujoco.MjModel:
    """Compile models/assets/torpedo.xml and write mass, CG, inertia, buoyancy, gravity, timestep from params."""
    xml = resources.files("mjtestbed.models").joinpath("assets/torpedo.xml").read_text()
    model = mujoco.MjModel.from_xml_string(xml)
    p = params
    m, zg, eps = p.mass, p.z_g, _BUOYANCY_EPS_MASS
    body, buoy = model.body("torpedo").id, model.body("buoyancy").id
    model.body_mass[body] = m - eps
    model.body_ipos[body] = (0.0, 0.0, -zg * m / (m - eps))   # composite CoM exactly z_g below CB (FLU: -z)
    ixx, iyy, izz = p.inertia                                   # about CB (Prestero) -> about the CG
    model.body_inertia[body] = (ixx - m * zg**2, iyy - m * zg**2, izz)
    model.body_mass[buoy] = eps
    model.body_gravcomp[buoy] = p.buoyancy / (eps * p.gravity)
    model.opt.gravity[:] = (0.0, 0.0, -p.gravity)
    model.opt.timestep = p.timestep
    model.opt.integrator = {"implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                            "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                            "Euler": mujoco.mjtIntegrator.mjINT_EULER,
                            "heun": mujoco.mjtIntegrator.mjINT_EULER}[p.integrator]   # heun: the plant's own
    return model


class TorpedoMujoco(_TorpedoBase):
    """MuJoCo free body; hydrodynamics applied in the plant's own step (no process-global callbacks).

    Each physics step (mujoco_notes.md §3, §10):
      1. mj_step1 (positions, velocities, M and its factorisation, gravity + gravcomp buoyancy);
      2. d.M += J^T M_A J with J = diag(R^T, I) (qvel = [world linear velocity at CB, body angular velocity]),
         i.e. blocks R A11 R^T, R A12, A21 R^T, A22 of the full added-mass matrix (FLU), then mj_factorM;
      3. qfrc_applied = J^T (drag + lift - C_A(nu_r) nu_r + M_A[:, :3] (omega x v_r) + disturbance), the last
         added-mass term being the frame correction of the world-frame translation with M_A nudot_c (`corr`,
         uuv_kernels.mujoco_hydro; nu_r = nu without a current);
      4. mj_step2 (site motors for [X, M, N], integration with implicitfast).
    With integrator="heun" each step is instead the plant's second-order step from two MuJoCo dynamics evaluations
    with the same force stage. Rigid-body Coriolis terms, gravity at the CG and buoyancy at CB are MuJoCo's own.
    The steps run compiled (uuv_kernels.physics_steps), calling MuJoCo's C API on this model and data.

    The kernel interface (experiments/lean.py): kernel = uuv_kernels.physics_steps; kernel_args = (md, dd, hp,
    heun, clock, work) of physics_steps (with model.opt.timestep; clock (1,): the time of the heun step, which a
    loop copies to data.time), then psi (1,) and rbuf (9,) of mujoco_state and the data's ctrl.
    """

    kernel = staticmethod(uuv_kernels.physics_steps)

    def __init__(self, params: UUVParams = UUVParams()):
        super().__init__(params)
        self.model = load_torpedo_model(params)
        self.data = mujoco.MjData(self.model)
        mujoco.mj_setConst(self.model, self.data)
        self._body = self.model.body("torpedo").id
        m = self.model
        if m.nv != 6 or int(m.M_rownnz.sum()) != 21:
            raise ConfigError("torpedo.xml: expected one free body with a full 21-entry mass matrix "
                              "(CoM offset from the joint origin)")
        rows, cols = np.tril_indices(6)
        self._rows, self._cols = rows, cols
        self._madr = np.array([m.M_rowadr[i] + list(m.M_colind[m.M_rowadr[i]:m.M_rowadr[i] + m.M_rownnz[i]]).index(j)
                               for i, j in zip(rows, cols)])
        T6 = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
        self.MA_flu = T6 @ self.hydro.MA @ T6
        self._added = self.hydro.has_added_mass
        self._madr_used = self._madr if self._added else self._madr[:0]
        self.corr = np.ascontiguousarray(self.hydro.MA[:, 0:3])      # frame correction M_A[:, 0:3] (omega x v)
        self._dist = np.zeros(6)
        self._heun = params.integrator == "heun"
        self._rbuf = np.zeros(9)
        self._psi = np.zeros(1)
        self._clock = np.zeros(1)
        self._work = np.zeros((5, 7))
        d = self.data
        self.md = (m._address, d._address)
        self.dd = (d.qpos, d.qvel, d.qacc, d.xmat, d.M, d.qfrc_applied)
        self.hp = (self._body, self.hydro.coefficients, self.hydro.MA, self.corr, self.MA_flu, self._madr_used,
                   self._rows, self._cols, self._dist, np.zeros((3, 6, 6)), self.current)
        self.kernel_args = (self.md, self.dd, self.hp, self._heun, self._clock, self._work, self._psi, self._rbuf,
                            d.ctrl)

    def reset(self, x0=None) -> None:
        x = _initial_state(x0)
        d = self.data
        mujoco.mj_resetData(self.model, d)
        pos, quat = ned_to_zup(x[:3], euler_to_quat(x[3], x[4], x[5]))
        d.qpos[:3], d.qpos[3:7] = pos, quat
        R_zup = euler_to_matrix(x[3], -x[4], -x[5])   # T R_ned T for ZYX angles: (phi, -theta, -psi)
        d.qvel[:3] = R_zup @ _flip(x[6:9])
        d.qvel[3:6] = _flip(x[9:12])
        mujoco.mj_forward(self.model, d)
        self._psi[0] = float(x[5])
        self._clock[0] = d.time
        self._dist[:] = 0.0          # no disturbance until a step applies one
        self._hold_current(0)
        self.t = 0.0

    def step(self, u, dt: float, disturbance=None) -> None:
        """Advance dt seconds: [X, M, N] through the site motors, everything else through the plant's force models
        (uuv_kernels.physics_steps: mj_step1 / forces / mj_step2, or the second-order 'heun' step)."""
        u = np.asarray(u, dtype=float)
        if u.shape != (3,):
            raise ConfigError(f"input: expected [X, M, N] of shape (3,), got shape {u.shape}")
        self.data.ctrl[:] = u
        if disturbance is None:
            self._dist[:] = 0.0
        else:
            self._dist[:] = disturbance
        n = substeps(dt, self.params.timestep)
        uuv_kernels.physics_steps(self.md, self.dd, self.hp, n, self.model.opt.timestep, self._heun, self._clock,
                                  self._work)
        if self._heun:
            self.data.time = self._clock[0]
        self.t += dt
        self._next_tick()

    def state(self) -> np.ndarray:
        out = np.empty(12)
        uuv_kernels.mujoco_state(self.data.qpos, self.data.qvel, self._psi, self._rbuf, out)
        return out

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.qpos[:3].copy(), self.data.qpos[3:7].copy()


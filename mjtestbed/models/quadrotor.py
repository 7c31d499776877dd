"""Quadrotor plants of Wang et al. (RIMNI 2026): a MuJoCo rigid body, the paper's eq. (1) (analytic, RK4) and its
channel form eq. (3) with every channel driven directly by its own input (decoupled, RK4).

State (all plants, paper coordinates), shape (12,):
    [x, y, z, phi, theta, psi, xdot, ydot, zdot, phidot, thetadot, psidot]   (m, rad, m/s, rad/s)
World frame z-up; ZYX Euler angles (mjtestbed.models.rotations).
Input of the coupled plants (MuJoCo, eq. (1)), shape (4,): [u_l, u_phi, u_theta, u_psi] in N. u_l is the total lift;
the body moments are L*u_phi, L*u_theta, L*u_psi (N m), as eq. (1) writes them.
Input of the decoupled plant (eq. (3)), shape (6,): the channel inputs [U_1..U_6] of eq. (2) in the channel order
(phi, theta, psi, z, x, y), in N: (u_phi, u_theta, u_psi, u_l cos phi cos theta - m g, u_l(...), u_l(...)).
Disturbance, shape (6,): [d_x, d_y, d_z, d_phi, d_theta, d_psi] in m/s^2 and rad/s^2, added to the accelerations of
eq. (1) / (3); the MuJoCo plant applies them as the world force m*d_xyz and the body torque I*d_angles.
Wind (off unless `set_wind` is given a series, models/turbulence.py): a world-frame air velocity per physics step,
acting through the airframe's aerodynamic force (rotor drag and body drag on the air-relative velocity,
quadrotor_kernels.aero_force) at the centre of mass, on every plant alike (the MuJoCo plant adds it to the applied
world force before each mj_step; the analytic plants to the translational accelerations of each RK4 stage). The
paper's linear drag a_x, a_y, a_z stays on the ground velocity, as eq. (1) writes it.
The arithmetic of every plant (derivatives, RK4, mixer, limits, MuJoCo conversions) is compiled in
models/quadrotor_kernels.py; the classes own the buffers and call it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources

import mujoco
import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.kernels import matvec
from mjtestbed.models import quadrotor_kernels as K
from mjtestbed.models.base import PlantSpec, as_vector, substeps
from mjtestbed.models.rotations import euler_rates_to_body_rates, euler_to_quat
from mjtestbed.models.turbulence import wind_rows

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "xdot", "ydot", "zdot", "phidot", "thetadot", "psidot")
STATE_UNITS = ("m",) * 3 + ("rad",) * 3 + ("m/s",) * 3 + ("rad/s",) * 3
INPUT_NAMES = ("u_l", "u_phi", "u_theta", "u_psi")
CHANNEL_INPUT_NAMES = ("U_phi", "U_theta", "U_psi", "U_z", "U_x", "U_y")   # eq. (2)'s U_1..U_6
DISTURBANCE_NAMES = ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")
DISTURBANCE_UNITS = ("m/s^2",) * 3 + ("rad/s^2",) * 3
# Out of this envelope the run counts as diverged: |phi|, |theta| near pi/2 is where eq. (4) and the ZYX angles break.
ENVELOPE = (1e3, 1e3, 1e3, 1.45, 1.45, 1e3, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0)


@dataclass(frozen=True)
class QuadrotorParams:
    """Physical parameters. Table 1 of the paper unless marked."""

    mass: float = 2.0            # kg, Table 1
    gravity: float = 9.8         # m/s^2, Table 1
    arm: float = 0.325           # L, m, Table 1
    inertia: tuple[float, float, float] = (0.082, 0.082, 0.149)   # Ix, Iy, Iz, kg m^2, Table 1
    drag: tuple[float, ...] = (0.6,) * 6   # a_x, a_y, a_z, a_phi, a_theta, a_psi, N s/rad, Table 1
    yaw_torque_per_thrust: float = 0.0201  # N m / N, assumed: the MuJoCo Menagerie Skydio X2 actuator gear
    timestep: float = 0.001      # physics step (MuJoCo) or RK4 substep (analytic), s; assumed
    rotor_thrust_limits: tuple[float, float] | None = None   # N per rotor; None: unlimited, as in the paper
    # Aerodynamics in wind (used only when a wind series is set). Source: RotorPy's AscTec Hummingbird parameters
    # (Folk et al. 2023, "RotorPy: A Python-based Multirotor Simulator with Aerodynamics for Education and
    # Research", hummingbird_params); assumed to carry over unscaled to this 2 kg airframe (the paper gives none).
    rotor_drag: tuple[float, float] = (1.19e-4, 2.32e-4)        # k_d, k_z, N/(rad/s m/s) per rotor
    thrust_coefficient: float = 5.57e-6                          # k_eta, N/(rad/s)^2: rotor speed sqrt(f / k_eta)
    body_drag: tuple[float, float, float] = (0.5e-2, 0.5e-2, 1.0e-2)   # c_Dx, c_Dy, c_Dz, N/(m/s)^2 (body axes)

    def __post_init__(self):
        for name in ("mass", "gravity", "arm", "yaw_torque_per_thrust", "timestep"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"plant_params.{name}: must be positive and finite, got {v}")
        if len(self.inertia) != 3 or not all(math.isfinite(v) and v > 0 for v in self.inertia):
            raise ConfigError(f"plant_params.inertia: three positive values (Ix, Iy, Iz) needed, got {self.inertia}")
        if len(self.drag) != 6 or not all(math.isfinite(v) and v >= 0 for v in self.drag):
            raise ConfigError(f"plant_params.drag: six non-negative values needed, got {self.drag}")
        aero = (*self.rotor_drag, self.thrust_coefficient, *self.body_drag)
        if len(aero) != 6 or not all(math.isfinite(v) and v >= 0 for v in aero) or not self.thrust_coefficient > 0:
            raise ConfigError(f"plant_params: rotor_drag (2), body_drag (3) must be non-negative and "
                              f"thrust_coefficient positive, got {self.rotor_drag}, {self.body_drag}, "
                              f"{self.thrust_coefficient}")
        if self.rotor_thrust_limits is not None:
            lo, hi = self.rotor_thrust_limits
            if not lo < hi:
                raise ConfigError(f"plant_params.rotor_thrust_limits: need min < max, got {self.rotor_thrust_limits}")


class Mixer:
    """Paper inputs [u_l, u_phi, u_theta, u_psi] (N) <-> rotor thrusts [f1..f4] (N), "+" configuration.

    u_l = f1 + f2 + f3 + f4,  u_phi = f2 - f4,  u_theta = f3 - f1,  u_psi = (k/L)(-f1 + f2 - f3 + f4),
    so that the roll, pitch and yaw moments are L*u_phi, L*u_theta, L*u_psi (eq. (1)).
    """

    def __init__(self, arm: float, yaw_torque_per_thrust: float):
        c = yaw_torque_per_thrust / arm
        self.matrix = np.array([[1.0, 1.0, 1.0, 1.0], [0.0, 1.0, 0.0, -1.0], [-1.0, 0.0, 1.0, 0.0], [-c, c, -c, c]])
        self.inverse = np.linalg.inv(self.matrix)

    def to_rotors(self, u: np.ndarray) -> np.ndarray:
        """(4,) paper inputs -> (4,) rotor thrusts."""
        out = np.empty(4)
        matvec(self.inverse, np.asarray(u, dtype=float), out)
        return out

    def to_inputs(self, f: np.ndarray) -> np.ndarray:
        """(4,) rotor thrusts -> (4,) paper inputs."""
        out = np.empty(4)
        matvec(self.matrix, np.asarray(f, dtype=float), out)
        return out

    def input_range(self, lo: np.ndarray, hi: np.ndarray) -> list[tuple[float, float]]:
        """(lo, hi) of each paper input over rotor thrusts lo <= f <= hi (N, (4,) each)."""
        a = self.matrix
        return [(float(np.minimum(r * lo, r * hi).sum()), float(np.maximum(r * lo, r * hi).sum())) for r in a]


def _spec(timestep: float, inputs: tuple[str, ...] = INPUT_NAMES) -> PlantSpec:
    return PlantSpec(STATE_NAMES, STATE_UNITS, inputs, ("N",) * len(inputs), STATE_NAMES, STATE_UNITS, ENVELOPE,
                     timestep)


def _initial_state(x0) -> np.ndarray:
    return np.zeros(12) if x0 is None else as_vector(x0, 12, "initial state")


class _QuadrotorBase:
    """What every quadrotor plant shares: parameters, mixer, rotor limits, disturbance buffer, wind series."""

    def __init__(self, params: QuadrotorParams, inputs: tuple[str, ...] = INPUT_NAMES):
        self.params = params
        self.spec = _spec(params.timestep, inputs)
        self.mixer = Mixer(params.arm, params.yaw_torque_per_thrust)
        self.t = 0.0
        self._zero_d = np.zeros(6)
        lim = params.rotor_thrust_limits
        self.kp = np.array([params.mass, params.gravity, params.arm, *params.inertia, *params.drag])  # kernels' P
        self.lim = np.array([0.0, 0.0, 0.0] if lim is None else [1.0, lim[0], lim[1]])
        self._work = np.zeros(K.NWORK)
        self.aero = np.array([*params.rotor_drag, params.thrust_coefficient, *params.body_drag])   # kernels' A
        self._wind = np.zeros((0, 3))
        self._wk = np.zeros(1, dtype=np.int64)

    def set_wind(self, wind) -> None:
        """World-frame wind (N, 3) m/s, one row per physics step from reset (the last row held beyond); None or
        0 rows: none. Takes effect for the next compiled loop built on the plant."""
        w = wind_rows(wind, "m/s")
        self._wind = w
        self._set_kernel_args()

    def output(self) -> np.ndarray:
        """Full state: the paper's controller uses state feedback."""
        return self.state()


class _RK4Plant(_QuadrotorBase):
    """An analytic quadrotor: `derivative(x, u, d)` integrated with fixed-step RK4 (substeps of params.timestep).
    Its kernel interface (experiments/lean.py), declared by each plant class: kernel = quadrotor_kernels.
    rk4_plant_step; kernel_args = (kind, P, lim, M, M^-1, x (12,), work (NWORK,), wind (N, 3), wk (1,), A) of
    rk4_plant_step, x the state buffer (written in place)."""

    kind = K.COUPLED

    def __init__(self, params: QuadrotorParams = QuadrotorParams(), inputs: tuple[str, ...] = INPUT_NAMES):
        super().__init__(params, inputs)
        self._x = np.zeros(12)
        self._set_kernel_args()

    def _set_kernel_args(self) -> None:
        self.kernel_args = (self.kind, self.kp, self.lim, self.mixer.matrix, self.mixer.inverse, self._x, self._work,
                            self._wind, self._wk, self.aero)

    def reset(self, x0=None) -> None:
        self._x[:] = _initial_state(x0)
        self._wk[0] = 0
        self.t = 0.0

    def derivative(self, x: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Right-hand side: (12,) state, input, (6,) disturbance -> (12,) state derivative."""
        out = np.empty(12)
        K.derivative(self.kind, self.kp, np.asarray(x, dtype=float), np.asarray(u, dtype=float),
                     np.asarray(d, dtype=float), out)
        return out

    def step(self, u, dt: float, disturbance=None) -> None:
        """Advance dt seconds with u and the disturbance held constant (zero-order hold)."""
        u = np.asarray(u, dtype=float)
        d = self._zero_d if disturbance is None else np.asarray(disturbance, dtype=float)
        K.rk4_plant_step(self.kind, self.kp, self.lim, self.mixer.matrix, self.mixer.inverse, self._x, u, d, dt,
                         substeps(dt, self.params.timestep), self._work, self._wind, self._wk, self.aero)
        self.t += dt

    def state(self) -> np.ndarray:
        return self._x.copy()

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self._x[:3].copy(), euler_to_quat(self._x[3], self._x[4], self._x[5])


class QuadrotorAnalytic(_RK4Plant):
    """Eq. (1) exactly as written: the lift u_l acts on x, y, z through the attitude (the coupled plant).
    `derivative(x, u (4,), d)`: its right-hand side (models/quadrotor_kernels.py: derivative_eq1)."""

    kind = K.COUPLED
    kernel = staticmethod(K.rk4_plant_step)


class QuadrotorDecoupled(_RK4Plant):
    """Eq. (3) as written: X_i2' = G_i U_i + F_i + D_i for the six channels (phi, theta, psi, z, x, y), with G_i and
    F_i of eq. (2) and the channel inputs U_i as the plant input (6,).

    The positions follow their own inputs: xddot = U_x/m - a_x xdot/m + d_x (likewise y; z with U_z = u_l cos phi
    cos theta - m g, so no separate g), independent of the attitude. The attitude rows are eq. (1)'s, including the
    gyroscopic products that eq. (2) puts in F_1..F_3. This is the plant the proof of Theorem 1 analyses; no lift
    or rotor realises U_4..U_6, so `rotor_thrust_limits` does not apply. `derivative(x, u (6,), d)`: its right-hand
    side (models/quadrotor_kernels.py: derivative_eq3).
    """

    kind = K.DECOUPLED
    kernel = staticmethod(K.rk4_plant_step)

    def __init__(self, params: QuadrotorParams = QuadrotorParams()):
        if params.rotor_thrust_limits is not None:
            raise ConfigError("plant_params.rotor_thrust_limits: the decoupled plant (eq. (3)) has no rotors; "
                              "use null")
        super().__init__(params, CHANNEL_INPUT_NAMES)


def load_quadrotor_model(params: QuadrotorParams = QuadrotorParams()) -> mujoco.MjModel:
    """Compile models/assets/quadrotor.xml and set mass, inertia, drag, arm, yaw gear and gravity from params."""
    xml = resources.files("mjtestbed.models").joinpath("assets/quadrotor.xml").read_text()
    model = mujoco.MjModel.from_xml_string(xml)
    body = model.body("quadrotor").id
    model.body_mass[body] = params.mass
    model.body_inertia[body] = params.inertia
    model.opt.gravity[:] = (0.0, 0.0, -params.gravity)
    model.opt.timestep = params.timestep
    a = np.asarray(params.drag)
    model.dof_damping[:] = np.concatenate([a[:3], a[3:] * params.arm])  # world-frame lin., body-frame ang.
    L = params.arm
    for i, pos in enumerate(((L, 0, 0), (0, L, 0), (-L, 0, 0), (0, -L, 0))):
        model.site_pos[model.site(f"rotor{i + 1}").id] = pos
        model.actuator_gear[i, 5] = (-1.0 if i % 2 == 0 else 1.0) * params.yaw_torque_per_thrust
    return model


class QuadrotorMujoco(_QuadrotorBase):
    """Full rigid body in MuJoCo: rotor thrusts through site motors, linear drag as free-joint damping.

    Frames: qvel[0:3] is the world-frame velocity, so joint damping a_x, a_y, a_z gives eq. (1)'s -a_x xdot exactly;
    qvel[3:6] is the body rate, so damping a_i L gives -a_i L [p, q, r], which equals eq. (1)'s -a_phi L phidot ... only
    when body rates equal Euler rates (small angles). Gyroscopic terms are the full omega x I omega.

    The kernel interface (experiments/lean.py): kernel = quadrotor_kernels.mujoco_input (then mj_step);
    kernel_args = (x (12,), psi (1,), M, M^-1, lim, m_i, work) of mujoco_input and mujoco_state, the model's and
    data's addresses for mj_step, the data's qpos, qvel, ctrl, qfrc_applied, and wind (N, 3), wk (1,), A of
    mujoco_steps (the physics steps with the wind's force). A loop that steps the data keeps x current
    (mujoco_state after each step).
    """

    kernel = staticmethod(K.mujoco_input)

    def __init__(self, params: QuadrotorParams = QuadrotorParams()):
        super().__init__(params)
        self.model = load_quadrotor_model(params)
        self.data = mujoco.MjData(self.model)
        mujoco.mj_setConst(self.model, self.data)
        self._psi = np.zeros(1)          # last psi, for unwrapping
        self._m_i = np.array([params.mass] * 3 + list(params.inertia))
        self._x = np.zeros(12)
        self._x_valid = False
        self._set_kernel_args()

    def _set_kernel_args(self) -> None:
        d = self.data
        self.kernel_args = (self._x, self._psi, self.mixer.matrix, self.mixer.inverse, self.lim, self._m_i,
                            self._work, self.model._address, d._address, d.qpos, d.qvel, d.ctrl, d.qfrc_applied,
                            self._wind, self._wk, self.aero)

    def reset(self, x0=None) -> None:
        x = _initial_state(x0)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:3] = x[:3]
        self.data.qpos[3:7] = euler_to_quat(x[3], x[4], x[5])
        self.data.qvel[:3] = x[6:9]
        self.data.qvel[3:6] = euler_rates_to_body_rates(x[3], x[4], x[9:12])
        mujoco.mj_forward(self.model, self.data)
        self._psi[0] = x[5]
        self._x_valid = False
        self._wk[0] = 0
        self.t = 0.0

    def step(self, u, dt: float, disturbance=None) -> None:
        """Advance dt seconds: rotor thrusts from the mixer, disturbance as world force m*d and body torque I*d."""
        d = self.data
        dist = self._zero_d if disturbance is None else np.asarray(disturbance, dtype=float)
        K.mujoco_input(np.asarray(u, dtype=float), dist, self.mixer.matrix, self.mixer.inverse, self.lim,
                       self._m_i, self._work, d.ctrl, d.qfrc_applied)
        n = substeps(dt, self.params.timestep)
        if self._wind.shape[0]:
            K.mujoco_steps(self.model._address, d._address, n, d.qpos, d.qvel, d.ctrl, d.qfrc_applied, dist,
                           self._m_i, self._wind, self._wk, self.aero, self._work)
        else:
            mujoco.mj_step(self.model, d, nstep=n)
        self._x_valid = False
        self.t += dt

    def state(self) -> np.ndarray:
        """MuJoCo's quaternion and body rates converted to the paper's ZYX angles and Euler rates (psi unwrapped).
        Converted once per step and cached."""
        if not self._x_valid:
            K.mujoco_state(self.data.qpos, self.data.qvel, self._psi, self._x)
            self._x_valid = True
        return self._x.copy()

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.qpos[:3].copy(), self.data.qpos[3:7].copy()

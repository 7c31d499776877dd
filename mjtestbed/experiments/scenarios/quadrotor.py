"""Scenario `quadrotor`: Sec. 4 of Wang et al. (RIMNI 2026) on the MuJoCo rigid body, on eq. (1) or on eq. (3);
the vehicle's record, the paper's readings (holes) and its reproduction plan."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.controllers.baselines import CascadedPIDGains, QuadrotorCascadedPID
from mjtestbed.controllers.quadrotor import CHANNELS, ActorCriticNNDOETC, QuadrotorGains
from mjtestbed.controllers.quadrotor_kernels import scheme_step
from mjtestbed.controllers.se3 import QuadrotorSE3, SE3Gains
from mjtestbed.errors import ConfigError, check_finite
from mjtestbed.experiments import lean
from mjtestbed.experiments.plugins import register_scheme
from mjtestbed.experiments.readings import (Finding, Hole, Reading, ReproRow, Reproduction, register_hole,
                                            register_reproduction)
from mjtestbed.experiments.requirements import Requirement, within_limits
from mjtestbed.experiments.scenario import Scenario, rng, world_draws
from mjtestbed.experiments.sensors import Channel, GYRO, SensorSet, gyro, measured_by, register_sensor_set
from mjtestbed.experiments.scenarios import quadrotor_kernels as K
from mjtestbed.experiments.standard import StandardSignal
from mjtestbed.experiments.scenarios.quadrotor_twins import TWINS
from mjtestbed.experiments.vehicle import (Actuated, Analysis, Assumed, Bound, Case, Channels, Claim, EnvSpec,
                                           Interface, TellingAxis, Vehicle, register_scenario, register_vehicle)
from mjtestbed.experiments.view import RunInfo, Sample, VehicleView, position_error_caption
from mjtestbed.models import quadrotor_kernels as plant_kernels
from mjtestbed.models.actuators import ActuatorParams
from mjtestbed.models.base import substeps
from mjtestbed.models.quadrotor import (CHANNEL_INPUT_NAMES, DISTURBANCE_NAMES, DISTURBANCE_UNITS, INPUT_NAMES,
                                       STATE_NAMES, STATE_UNITS, Mixer, QuadrotorAnalytic, QuadrotorDecoupled,
                                       QuadrotorMujoco, QuadrotorParams)
from mjtestbed.models.turbulence import GustParams, WindParams, realise

REFERENCE_NAMES = ("r_x", "r_y", "r_z", "r_psi", "rdot_x", "rdot_y", "rdot_z", "rdot_psi")
REFERENCE_UNITS = ("m", "m", "m", "rad", "m/s", "m/s", "m/s", "rad/s")
_SIX = tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class QuadrotorSetup:
    """Sec. 4: references r_x = A sin(w t), r_y = A cos(w t), r_z = climb t, r_psi; disturbances
    d_i = amp_i * trig(freq_i t) with trig = cos for x, z, theta and sin for y, phi, psi; initial state.
    d_theta's amplitude is 0.1 by default (hole `d_theta_amplitude`; Sec. 4 prints 1.0)."""

    radius: float = 2.0                     # m
    omega: float = math.pi / 10             # rad/s
    climb_rate: float = 1.0 / 6.0           # m/s
    yaw: float = math.pi / 4                # rad
    disturbance_amplitude: _SIX = (0.1,) * 6     # d_x, d_y, d_z, d_phi, d_theta, d_psi (hole d_theta_amplitude)
    disturbance_frequency: _SIX = (30.0, 20.0, 30.0, 30.0, 30.0, 20.0)  # rad/s
    initial_position: tuple[float, float, float] = (1.0, 2.0, 0.5)   # m
    initial_attitude: tuple[float, float, float] = (0.6, 0.1, 0.0)   # rad
    noise_std: _SIX = (0.0,) * 6            # on positions (m) and angles (rad); rates get none (assumed)
    wind: WindParams = WindParams()         # world frame (z up); off by default (the paper has none)

    def __post_init__(self):
        check_finite("setup", radius=self.radius, omega=self.omega, climb_rate=self.climb_rate, yaw=self.yaw,
                     disturbance_amplitude=self.disturbance_amplitude,
                     disturbance_frequency=self.disturbance_frequency, initial_position=self.initial_position,
                     initial_attitude=self.initial_attitude, noise_std=self.noise_std)
        if any(s < 0 for s in self.noise_std):
            raise ConfigError(f"setup.noise_std: must be non-negative, got {self.noise_std}")
        if any(abs(a) >= 1.45 for a in self.initial_attitude[:2]):
            raise ConfigError(f"setup.initial_attitude: |phi|, |theta| must stay below 1.45 rad, got "
                              f"{self.initial_attitude}")


def _wind(scn: Scenario, plant) -> dict:
    """Set the plant's wind series (models/turbulence.py) when setup.wind is on; the case's world signal 'wind'.

    Frames: mean and gust in the world frame; the Dryden u axis along the horizontal mean wind (world x when it
    has none), v to its left, w up; the turbulence is convected at the mean wind speed (W20 in calm air) and takes
    its low-altitude parameters at setup.wind.height (5 m when null: about the helix's mid height)."""
    w = scn.setup.wind
    if not w.on:
        return {}
    h = plant.params.timestep
    mean = np.asarray(w.mean, dtype=float)
    horiz = math.hypot(mean[0], mean[1])
    c, s = (mean[0] / horiz, mean[1] / horiz) if horiz > 0 else (1.0, 0.0)
    axes = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    series, ticks = realise(w, scn.n_ticks, substeps(scn.dt, h), h, float(np.linalg.norm(mean)) or w.w20,
                            5.0 if w.height is None else w.height, rng(scn.seed, "wind"), axes)
    plant.set_wind(series)
    return {"wind": (ticks, "m/s")}


def _reference(setup: QuadrotorSetup):
    """r(t) (8,), REFERENCE_NAMES (compiled: scenarios/quadrotor_kernels.py); `.params` for the lean loop."""
    out, refp = np.zeros(8), np.array([setup.radius, setup.omega, setup.climb_rate, setup.yaw])

    def reference(t: float) -> np.ndarray:
        K.reference(float(t), refp, out)
        return out

    reference.params = refp
    return reference


def _disturbance(setup: QuadrotorSetup):
    """d(t) (6,), DISTURBANCE_NAMES (compiled: scenarios/quadrotor_kernels.py); `.params` for the lean loop."""
    buf = np.zeros(6)
    amp, freq = (np.asarray(v, dtype=float) for v in (setup.disturbance_amplitude, setup.disturbance_frequency))

    def disturbance(t: float) -> np.ndarray:
        K.disturbance(float(t), amp, freq, buf)
        return buf

    disturbance.params = (amp, freq)
    return disturbance


# Channel order of the scheme (phi, theta, psi, z, x, y) -> index in the plant's disturbance (d_x, ..., d_psi).
_CHANNEL_TO_DISTURBANCE = [3, 4, 5, 2, 0, 1]
_CHANNEL_TO_STATE = [3, 4, 5, 2, 0, 1]


def _analysis(model: QuadrotorParams) -> Analysis:
    """model: the nominal model, whose eq. (2) gains turn the plant's disturbance into the channels' D_i."""
    g_vec = np.array([model.arm / model.inertia[0], model.arm / model.inertia[1], model.arm / model.inertia[2],
                      1 / model.mass, 1 / model.mass, 1 / model.mass])

    def tracking(ts):
        x, r, ra = ts["x"], ts["r"], ts["sig/r_att"]
        return {"x": (x[:, 0], r[:, 0]), "y": (x[:, 1], r[:, 1]), "z": (x[:, 2], r[:, 2]),
                "phi": (x[:, 3], ra[:, 0]), "theta": (x[:, 4], ra[:, 1]), "psi": (x[:, 5], r[:, 3])}

    def estimation(ts):
        """D_hat against the external disturbance (Table 2's comparison) and against the lumped term it estimates,
        Dbar - W_a^T S = dE2/dt - G U - Fa, with dE2/dt from the recorded E2 (central differences); per channel
        (phi, theta, psi, z, x, y). The standard signal sig/d_hat (SIGNALS) is scored in metrics."""
        d_hat, d = ts["sig/D_hat"], ts["d"]
        e2dot = np.gradient(ts["sig/e2"], ts["t"], axis=0) if len(ts["t"]) > 2 else np.zeros_like(d_hat)
        lumped = e2dot - g_vec * ts["sig/u"] - ts["sig/actor"]
        out = {}
        for i, ch in enumerate(CHANNELS):
            out[f"D_{ch}"] = (d_hat[:, i], d[:, _CHANNEL_TO_DISTURBANCE[i]])
        for i, ch in enumerate(CHANNELS):
            out[f"lumped_{ch}"] = (d_hat[:, i], lumped[:, i])
        return out

    def events(ts):
        ev = ts["sig/events"].astype(bool)
        return {ch: ev[:, i] for i, ch in enumerate(CHANNELS)}

    def path3d(ts):
        return ts["x"][:, :3], ts["r"][:, :3]

    # D enters the E2 (velocity-error) dynamics: an acceleration per channel
    units = {f"{kind}_{ch}": ("m/s^2" if ch in ("x", "y", "z") else "rad/s^2")
             for kind in ("D", "lumped") for ch in CHANNELS}
    return Analysis(tracking, estimation, events, path3d, units=units)


# The standard signal: what a scheme estimates of the disturbance d(t) the plant is driven by, in its layout and
# units (eqs. (1), (3)); the paper's scheme gives D_hat + Fa (its NNDO and actor together, (17)-(19)).
SIGNALS = (StandardSignal(
    "d_hat", tuple(f"d/{n}" for n in DISTURBANCE_NAMES), DISTURBANCE_UNITS,
    "the plant's disturbance layout (d_x, d_y, d_z, d_phi, d_theta, d_psi): world-frame accelerations of x, y, z "
    "and accelerations of the ZYX angles phi, theta, psi, added to the plant's accelerations",
    "the disturbance acceleration per channel"),)

_PLANTS = {"mujoco": QuadrotorMujoco, "analytic": QuadrotorAnalytic, "decoupled": QuadrotorDecoupled}
_COUPLED = ("mujoco", "analytic")            # the plants of rotor thrusts (4 inputs); decoupled takes 6 channel inputs


class CompiledLoop(lean.CompiledLoop):
    """The runner's lean path for a scheme and plant with the quadrotor kernels (the kernel interface,
    experiments/lean.py): ticks run inside quadrotor_kernels.run_mujoco (mj_step on the plant's own model and data)
    or run_rk4 (reference, scheme, disturbance, recording, guard, plant step, sensor per tick), on the objects' own
    buffers (their kernel_args)."""


    def __init__(self, scn: Scenario, case: Case, rec, y0: np.ndarray, noise: np.ndarray | None):
        plant = case.plant
        self.y = np.array(y0, dtype=float)
        prog, pt = np.zeros(2, dtype=np.int64), np.array([plant.t])
        std = np.zeros(12) if case.noise_std is None else np.asarray(case.noise_std, dtype=float)
        run = K.run_mujoco if lean.has_kernel(plant, plant_kernels.mujoco_input) else K.run_rk4
        plant.state()                    # the state of the reset (the MuJoCo plant converts it into its buffer x)
        args = (scn.dt, substeps(scn.dt, plant.params.timestep), np.asarray(plant.spec.envelope, dtype=float), std,
                np.zeros((0, 12)) if noise is None else noise, self.y, np.zeros(24), case.reference.params,
                case.disturbance.params, plant.kernel_args,
                lean.wind_or_none(plant.kernel_args[-3]), pt, case.scheme.kernel_args,
                (rec.t, rec.x, rec.y, rec.u, rec.r, rec.d, rec.pose, rec.flat), prog)
        super().__init__(run, args, plant, prog, pt)

    @classmethod
    def offer(cls, scn: Scenario, case: Case, rec, y0, noise):
        """A compiled loop when the scheme offers the kernel interface of the quadrotor scheme tick and the plant
        that of the MuJoCo input or the analytic plants' RK4 (lean.has_kernel), with the case's own reference and
        disturbance (else None: the Python path)."""
        plant_ok = any(lean.has_kernel(case.plant, k) for k in (plant_kernels.mujoco_input,
                                                                   plant_kernels.rk4_plant_step))
        ok = (lean.has_kernel(case.scheme, scheme_step) and plant_ok
              and hasattr(case.reference, "params") and hasattr(case.disturbance, "params")
              and rec.flat is not None and rec.sig.keys() == case.scheme.layout.keys())
        return cls(scn, case, rec, y0, noise) if ok else None


def build(scn: Scenario) -> Case:
    setup: QuadrotorSetup = scn.setup
    plant = _PLANTS[scn.plant](scn.plant_params)
    scheme = ActorCriticNNDOETC(scn.scheme_params, scn.dt, channel_inputs=scn.plant == "decoupled", model=scn.nominal)
    x0 = np.zeros(12)
    x0[:3], x0[3:6] = setup.initial_position, setup.initial_attitude
    noise = np.concatenate([setup.noise_std, np.zeros(6)])
    return Case(plant, scheme, x0, _reference(setup), REFERENCE_NAMES, _disturbance(setup), DISTURBANCE_NAMES,
                noise if np.any(noise > 0) else None, _analysis(scn.nominal),
                reference_position=lambda r: r[:3], compiled=CompiledLoop.offer, reference_units=REFERENCE_UNITS,
                disturbance_units=DISTURBANCE_UNITS, world=_wind(scn, plant))


def _input_limits(scn: Scenario) -> list[tuple[float, float]] | None:
    """Rotor thrust limits (plant_params.rotor_thrust_limits, N) through the mixer; None without them (the paper)."""
    p = scn.plant_params
    if p.rotor_thrust_limits is None:
        return None
    lo, hi = p.rotor_thrust_limits
    return Mixer(p.arm, p.yaw_torque_per_thrust).input_range(np.full(4, float(lo)), np.full(4, float(hi)))


def _env_bounds(scn: Scenario):
    """Rotor thrusts 0..T_max with thrust-to-weight ratio 2.5 (assumed, typical of small quadrotors), through
    the mixer of models.quadrotor: u_l in [0, 4 f], u_phi, u_theta in [-f, f], u_psi in [-2kf/L, 2kf/L]."""
    p = scn.plant_params
    f = 2.5 * p.mass * p.gravity / 4.0
    k = p.yaw_torque_per_thrust / p.arm
    return np.array([0.0, -f, -f, -2 * k * f]), np.array([4 * f, f, f, 2 * k * f])


def _view_reference(s: Sample, info: RunInfo):
    """The reference r_x, r_y, r_z: a world point (z up)."""
    return np.asarray(s.r[:3], dtype=float)


_VARIATIONS = (
    "plant_params.mass=pct(10)",                    # payload uncertainty (the schemes keep the nominal 2 kg)
    "plant_params.inertia=pct(10)",
    "plant_params.drag=pct(30)",                    # Table 1's drag coefficients are rough
    "setup.disturbance_amplitude=scale(0.5,1.5)",
    "setup.initial_position=shift(-0.5,0.5)",
    "setup.initial_attitude[0]=shift(-0.1,0.1)",
    "setup.initial_attitude[1]=shift(-0.1,0.1)",
)

_POSITION_ERROR = "sqrt((x/x - r/r_x) * (x/x - r/r_x) + (x/y - r/r_y) * (x/y - r/r_y) + (x/z - r/r_z) * (x/z - r/r_z))"


def _requirements(scn: Scenario) -> tuple[Requirement, ...]:
    """Theorem 1's claims, then the practical requirements (Vehicle.requirements)."""
    s, T = scn.setup, scn.transient
    tol = 0.05 * s.radius
    e0 = math.dist(s.initial_position, (0.0, s.radius, 0.0))         # r(0) = (0, A, 0) of the Sec. 4 helix
    claims = (Requirement(
        "theorem1_bounded_tracking", f"always[{T!r},inf] {_POSITION_ERROR} <= {max(e0, tol)!r}", "m",
        "Theorem 1: the tracking error is uniformly ultimately bounded (no bound printed). Assumed: after the "
        f"transient (scenario.transient, {T:g} s) the 3-D position error stays within where it started, "
        f"|p(0) - r(0)| = {e0:.4g} m for setup.initial_position (not below the practical {tol:g} m)"),) + tuple(
        Requirement(f"theorem1_no_zeno_{ch}", f"min_interval(sig/events[{i}]) > 0", "s",
                    "Theorem 1 and its proof: t_k+1 - t_k >= t* = gamma_i2/iota_i > 0, Zeno behaviour excluded. "
                    "t* is not evaluable (iota_i, the bound of |dU_i/dt|, is not printed), so the claim is checked "
                    f"as printed: a positive shortest inter-event time of the {ch} channel (margin: that time)")
        for i, ch in enumerate(CHANNELS))
    practical = (Requirement(
        "position_after_transient", f"always[{T!r},inf] {_POSITION_ERROR} <= {tol!r}", "m",
        f"assumed: 3-D position error within 5 % of the helix radius (setup.radius = {s.radius:g} m, Sec. 4), "
        f"{tol:g} m, after the transient (scenario.transient = {T:g} s)"),)
    if scn.plant in _COUPLED:
        from mjtestbed.experiments.limits import input_limits

        source = (scn.actuators.source if scn.actuators is not None else "plant_params.rotor_thrust_limits") + \
            ": rotor thrust limits through the mixer (models.quadrotor.Mixer), each input's range over them"
        practical += within_limits(INPUT_NAMES, ("N",) * 4, input_limits(scn), source)
    return claims + practical


# The space Theorem 1's proof assumes (Assumption 2, Remark 2, (15)): disturbances bounded with bounded rates,
# |dD_i/dt| <= d_i, the bounds d_i unknown. Taken at the size of Sec. 4's own disturbances, d_x = 0.1 cos(30 t),
# d_y = 0.1 sin(20 t), d_z = 0.1 cos(30 t): amplitudes up to 0.1 and frequencies up to 30 rad/s.
CLAIM = Claim("quadrotor-tuned", "theorem1_bounded_tracking", (
    Assumed("setup.disturbance_amplitude[0]", 0.0, 0.1, "Assumption 2, (15): bounded D_x; Sec. 4: d_x = 0.1 cos(30t)"),
    Assumed("setup.disturbance_amplitude[1]", 0.0, 0.1, "Assumption 2, (15): bounded D_y; Sec. 4: d_y = 0.1 sin(20t)"),
    Assumed("setup.disturbance_amplitude[2]", 0.0, 0.1, "Assumption 2, (15): bounded D_z; Sec. 4: d_z = 0.1 cos(30t)"),
    Assumed("setup.disturbance_frequency[0]", 0.0, 30.0,
            "Assumption 2, (15): |dD_x/dt| = 0.1 w bounded; Sec. 4: w = 30 rad/s"),
), source="Theorem 1: uniformly ultimately bounded tracking for every disturbance of Assumption 2")

_STATES = Channels(STATE_NAMES, STATE_UNITS, "world frame, z up (m, m/s); ZYX Euler angles of the body and their "
                   "rates (rad, rad/s)")
INTERFACE = Interface(
    states=_STATES,
    outputs=Channels(STATE_NAMES, STATE_UNITS, _STATES.frame, "the full state, measured"),
    inputs=Channels(INPUT_NAMES, ("N",) * 4, "eq. (1): u_l the total lift along the body z axis, u_phi, u_theta, "
                    "u_psi scaled by the arm L into body moments (N m)",
                    f"the decoupled plant (eq. (3)) takes the six channel inputs {', '.join(CHANNEL_INPUT_NAMES)} (N)"),
    references=Channels(REFERENCE_NAMES, REFERENCE_UNITS, "world frame, z up: position and yaw, their rates"),
    disturbances=Channels(DISTURBANCE_NAMES, DISTURBANCE_UNITS, "added to the accelerations of eq. (1): world "
                          "frame (m/s^2), Euler-angle accelerations (rad/s^2)"))

def _draws(scn: Scenario) -> tuple[str, ...]:
    """What a run draws from its seed: the sensor noise on positions and angles, and the world's draws
    (scenario.world_draws), where there are any."""
    return (("sensor noise",) if any(scn.setup.noise_std) else ()) + world_draws(scn)


VEHICLE = register_vehicle(Vehicle(
    name="quadrotor",
    build=build,
    scheme=ActorCriticNNDOETC,
    view=VehicleView(
        asset=("mjtestbed.models", "assets/quadrotor.xml"), arena="ground", camera="quadrotor/chase", length=0.9,
        extent=12.0, deck_cell=1.0, fixed_camera=((-7.0, -7.0, 6.0), (0.0, 0.0, 1.5)),
        cameras=(("chase", (-1.6, -1.9, 1.1), (0.0, 0.0, 0.0)), ("side", (0.0, -3.2, 0.3), (0.0, 0.0, 0.0))),
        reference=_view_reference, caption=position_error_caption),
    papers=("quadrotor",),
    abbreviations={
        "RIMNI": "Revista Internacional de Metodos Numericos para Calculo y Diseno en Ingenieria",
        "NN": "neural network", "NNDO": "neural-network disturbance observer", "ETC": "event-triggered control"},
    input_limits=_input_limits,
    bound=Bound("tracking.rmse_after_transient", ("x", "y", "z"), 0.05, "m",
                "position RMSE after the transient within 5 cm (the bound quadrotor-tuned meets on both plants)"),
    telling_axis=TellingAxis("quadrotor-tuned", "setup.noise_std=0:0.2:5",
                             "sensor noise on positions (m) and angles (rad), the same standard deviation on each"),
    variations={"quadrotor": _VARIATIONS, "quadrotor-tuned": _VARIATIONS},
    # Rotor thrusts in [0, 12.25] N (Table 1: 2 kg, L = 0.325 m), i.e. a thrust-to-weight ratio of 2.5 (the same
    # assumption as the Gymnasium environment's action space), and a motor-propeller time constant of 0.05 s.
    # Assumed: typical of a 2 kg airframe with ~10-inch propellers; the paper gives no motor data. Rotors sit on
    # the coupled plants only.
    actuators=Actuated("quadrotor-actuated", "quadrotor-tuned", ActuatorParams(
        coordinates="rotors", lower=(0.0,) * 4, upper=(12.25,) * 4, time_constant=(0.05,) * 4,
        source="assumed: thrust-to-weight 2.5 (12.25 N per rotor at m = 2 kg, Table 1), motor time constant "
               "0.05 s"), plants=_COUPLED),
    env=EnvSpec("mjtestbed/Quadrotor-v0", "quadrotor", ((0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0), (5, 3, 1.0)),
                _env_bounds, "x, y, z (m) and psi (rad) against r_x, r_y, r_z, r_psi"),
    twins=TWINS,
    nominal=QuadrotorParams,        # the schemes' model: mass, gravity, arm, inertia (and the rest) of Table 1
    interface=INTERFACE,
    requirements=_requirements,
    signals=SIGNALS,
    claim=CLAIM,
    draws=_draws,
    baseline="se3-geometric",
))


# ------------------------------------------------------------------------------------------------ baseline

def cascaded_pid(scenario: Scenario) -> QuadrotorCascadedPID:
    """Cascaded PID (position PID, attitude PD) with the scenario's nominal model (mass, gravity, arm, inertia,
    drag)."""
    m = scenario.nominal
    return QuadrotorCascadedPID(CascadedPIDGains(mass=m.mass, gravity=m.gravity, arm=m.arm, inertia=m.inertia,
                                                 drag=m.drag), scenario.dt)


register_scheme("quadrotor", "cascaded-pid", cascaded_pid, label=QuadrotorCascadedPID.label,
                source="Mahony, Kumar and Corke, IEEE Robotics & Automation Magazine 19(3), 2012 (near-hover "
                       "cascade); gains by pole placement, assumed by mjtestbed: " + repr(CascadedPIDGains()))


def se3_geometric(scenario: Scenario) -> QuadrotorSE3:
    """Lee, Leok and McClamroch's SE(3) tracking law with the scenario's nominal model (mass, gravity, arm,
    inertia) and the paper's Sec. V gains scaled to it."""
    return QuadrotorSE3(SE3Gains(), scenario.nominal, scenario.dt, channel_inputs=scenario.plant == "decoupled")


register_scheme("quadrotor", "se3-geometric", se3_geometric, label=QuadrotorSE3.label,
                source="Lee, Leok and McClamroch, Geometric tracking control of a quadrotor UAV on SE(3), IEEE CDC "
                       "2010, (15)-(16); gains of its Sec. V scaled to the nominal model (k_x, k_v per kg, k_R, "
                       "k_Omega by J_1 / 0.0820): " + repr(SE3Gains()))


@register_scenario("quadrotor")
def quadrotor() -> Scenario:
    return Scenario(
        name="quadrotor",
        vehicle="quadrotor",
        description="Helix tracking under sinusoidal disturbances; actor-critic NN + NNDO + event-triggered inputs",
        source="Wang et al., RIMNI 2026, Sec. 4 and Table 1 (duration and dt assumed: 40 s, 1 ms; d_theta amplitude "
               "0.1, reading d_theta_amplitude)",
        plants=("mujoco", "analytic", "decoupled"),
        schemes=("actor-critic-nndo-etc",),
        plant="mujoco",
        scheme="actor-critic-nndo-etc",
        duration=40.0,
        dt=0.001,
        transient=10.0,
        seed=0,
        plant_params=QuadrotorParams(),
        scheme_params=QuadrotorGains(),
        setup=QuadrotorSetup(),
        nominal=QuadrotorParams(),
        paper={"table2_nndo_mse": {"D_phi": 0.0120, "D_theta": 0.0143, "D_psi": 0.0962, "D_z": 0.0397,
                                   "D_x": 0.0052, "D_y": 0.0174}},
    )


@register_scenario("quadrotor-tuned")
def quadrotor_tuned() -> Scenario:
    """Tuned variant (this project's, not the paper's): faster filters (9) so the attitude loop is faster than the
    position loop it serves. With the paper's sigma_att = 0.5 the coupled plants diverge whatever sigma_pos is; the
    attitude filter alone decides (see docs/assumptions.md)."""
    base = quadrotor()
    from dataclasses import replace

    return replace(
        base,
        name="quadrotor-tuned",
        description="As `quadrotor` with faster command filters: sigma = 0.05 s (attitude), 0.1 s (position)",
        source=base.source + "; tuned by mjtestbed: sigma_1..3 = 0.05, sigma_4..6 = 0.1",
        scheme_params=replace(base.scheme_params, sigma=(0.05, 0.05, 0.05, 0.1, 0.1, 0.1)),
    )


# Sensor set "imu-mocap" (1 kHz control loop): motion capture for position and velocity, an IMU's attitude estimate
# and its gyro for the angles and rates. Assumed figures, where no part is named: motion capture at 100 Hz with
# 0.5 mm and 2 cm/s per-sample noise, 0.1 mm resolution, 10 ms latency (capture and radio link) and 1 % of frames
# lost (occlusion); the attitude estimate at 500 Hz with 2 mrad noise and an error walking with the gyro's angle
# random walk (3.39e-4 rad/sqrt(s), the gyro's noise density), 16-bit over +/-pi. Rates: the gyro (sensors.GYRO)
# on the Euler rates (equal to the body rates at hover).
_MOCAP = dict(rate=100.0, delay=0.01, dropout=0.01, source="assumed: a 100 Hz motion-capture system")
register_sensor_set("quadrotor", SensorSet(
    "imu-mocap", "motion capture (position, velocity), IMU attitude estimate and gyro",
    {**{a: Channel(density=5e-4 * 0.1, quantum=1e-4, **_MOCAP) for a in ("x", "y", "z")},
     **{a: Channel(density=0.02 * 0.1, **_MOCAP) for a in ("xdot", "ydot", "zdot")},
     **{a: Channel(rate=500.0, density=2e-3 * math.sqrt(0.002), walk=GYRO.density, quantum=2 * math.pi / 65536,
                   source="assumed: attitude estimate; walk: the ADIS16448 gyro's angle random walk (RotorS)")
        for a in ("phi", "theta", "psi")},
     **{a: gyro(sign=sg) for a, sg in (("phidot", 1.0), ("thetadot", -1.0), ("psidot", 1.0))}}))


@register_scenario("quadrotor-tuned-sensors")
def quadrotor_tuned_sensors() -> Scenario:
    return measured_by(quadrotor_tuned(), "quadrotor-tuned-sensors", "imu-mocap", "motion capture and an IMU",
                       "RotorS ADIS16448 gyro model, motion capture assumed")


@register_scenario("quadrotor-wind")
def quadrotor_wind() -> Scenario:
    """quadrotor-tuned in wind (this project's, not the paper's): a 4 m/s mean wind along x, light low-altitude
    Dryden turbulence (W20 = 4 m/s: sigma_w = 0.4 m/s) and a 3 m/s 1 - cos gust along y at 20 s, through the
    airframe's rotor and body drag, on top of the paper's disturbances."""
    from dataclasses import replace

    base = quadrotor_tuned()
    wind = WindParams(mean=(4.0, 0.0, 0.0), w20=4.0, gust=GustParams(amplitude=(0.0, 3.0, 0.0), start=20.0,
                                                                     length=2.0, shape="bump"))
    return replace(base, name="quadrotor-wind",
                   description="As `quadrotor-tuned` in a 4 m/s wind with Dryden turbulence and a 1 - cos gust",
                   source=base.source + "; wind assumed by mjtestbed: MIL-F-8785C Dryden low-altitude forms, "
                          "RotorPy drag coefficients", setup=replace(base.setup, wind=wind))


# ------------------------------------------------------------------------------------------------ readings

_PRINTED_AMPLITUDE = [0.1, 0.1, 0.1, 0.1, 1.0, 0.1]

register_hole(Hole(
    paper="quadrotor", name="plant_model",
    question="Which plant does the closed loop of Sec. 4 run on: eq. (1), whose lift reaches x, y, z only through "
             "the attitude, or eq. (3) read as six channels each driven directly by its own input U_i?",
    readings=(
        Reading("decoupled", {"plant": "decoupled"}, "eq. (3)",
                "X_i2' = G_i U_i + F_i + D_i, i = 1, 2, ..., 6",
                "The proof of Theorem 1 (26)-(53) treats every channel alone, with U_i as its input: the error of "
                "realising U_5, U_6 through the attitude never appears. The plant integrates (3) with U_1..U_6 as "
                "inputs, F_i of (2) (drag; gyroscopic products in the attitude rows), no lift."),
        Reading("coupled", {}, "eq. (1), Theorem 1",
                "the dynamic model (1) can be rewritten as (2); Theorem 1: \"Consider the QUAV system with six "
                "degree of freedom (1)\"",
                "(2)-(3) are introduced as a rewriting of (1), not as another model; Theorem 1 and (7) (\"applied "
                "to the system (1)\") name (1); and (4) only has a purpose if U_5, U_6 are realised by tilting. "
                "Runs on the MuJoCo rigid body and on eq. (1)."),
    ),
    default="coupled",
    decided_by="text: (3) is stated as a rewriting of (1) and Theorem 1 names (1); the physics plant is what the "
               "testbed is for. The paper's claims hold only under `decoupled`, which is run beside it.",
))

register_hole(Hole(
    paper="quadrotor", name="d_theta_amplitude",
    question="Is d_theta = cos(30 t) (amplitude 1.0, as printed) or 0.1 cos(30 t) like every other disturbance?",
    readings=(
        Reading("0.1", {"setup.disturbance_amplitude": [0.1] * 6}, "Sec. 4, Table 2",
                "d_phi = 0.1 sin(30t), d_theta = cos(30t); Table 2: D_1 0.0120, D_2 0.0143",
                "Every other disturbance has amplitude 0.1, and Table 2's D_2 MSE equals D_1's, whose channel has "
                "the same gains and frequency: an NNDO with c = 10 rad/s cannot follow 30 rad/s, so the MSE scales "
                "with the amplitude squared and amplitude 1.0 alone gives ~0.45 (measured on eq. (3)), 30x Table 2."),
        Reading("1.0", {"setup.disturbance_amplitude": _PRINTED_AMPLITUDE}, "Sec. 4",
                "d_theta = cos(30t)", "As printed."),
    ),
    default="0.1",
    decided_by="Table 2: the printed D_2 MSE is that of a 0.1 amplitude (the paper's own figures), against the "
               "printed coefficient of one disturbance",
))

register_hole(Hole(
    paper="quadrotor", name="reference_tick0",
    question="What are the attitude references r_phi, r_theta at t = 0, before any input has been applied?",
    readings=(
        Reading("eq4", {"scheme_params.attitude_reference_start": "eq4"}, "eq. (4), (9)",
                "the expected signals of roll and pitch angles are calculated by U_4, U_5, U_6 and psi",
                "(4) holds at every t, t = 0 included, and U_4..U_6 do not depend on r_phi, r_theta, so the first "
                "inputs give r_phi(0), r_theta(0) directly; (9) likewise starts v_c(0) = v(0) at t = 0."),
        Reading("zero", {"scheme_params.attitude_reference_start": "zero"}, "eq. (4)",
                "r_phi and r_theta are generated by (4)",
                "An implementation order: (4) uses the last applied input, and none exists at t = 0, so the "
                "references start at zero and jump to about -1 rad at the next tick (a ~50 rad/s kick through "
                "the reference derivative)."),
    ),
    default="eq4",
    decided_by="text: (4) defines the references at every t; zero at t = 0 is in no equation",
))

register_hole(Hole(
    paper="quadrotor", name="lift",
    question="How is the total lift u_l obtained from the channel inputs U_4..U_6 on the coupled plants?",
    readings=(
        Reading("inverse", {"scheme_params.lift": "inverse"}, "eq. (2)",
                "u_4 = u_l cos phi cos theta - Mg",
                "The exact inverse of (2)'s definition of U_4 at the measured attitude: u_l = (U_4 + m g)/"
                "(cos phi cos theta), so the vertical channel gets the input it asked for at any attitude."),
        Reading("norm", {"scheme_params.lift": "norm"}, "eq. (4)",
                "sqrt((U_4 + mg)^2 + U_5^2 + U_6^2)",
                "The denominator of (4): the lift that realises (U_4, U_5, U_6) once the attitude has reached "
                "r_phi, r_theta; away from it the vertical channel does not get U_4."),
    ),
    default="inverse",
    decided_by="text: (2) defines U_4 through u_l exactly; the norm of (4) equals it only at the reference "
               "attitude (the paper states neither as the lift law)",
))

register_hole(Hole(
    paper="quadrotor", name="mse_window",
    question="Over which window are Table 2's NNDO mean square errors taken?",
    readings=(
        Reading("t>=10", {"transient": 10.0}, "Table 2", "The observer's mean square errors (MSEs) are shown in "
                "Table 2", "After the initial transient: the run starts 1 m and 0.6 rad off the references, with "
                "r_theta(0) near -1 rad from (4), and the first seconds are the convergence of every loop."),
        Reading("whole", {"transient": 0.0}, "Table 2", "The observer's mean square errors (MSEs)",
                "The literal mean over the whole run, transient included."),
    ),
    default="t>=10",
    decided_by="the paper's claims: the text states no window; Table 2's magnitudes are reached only after the "
               "transient (on eq. (3): 0.038-6.8x Table 2 over t >= 10 s, 0.63-29x over the whole run, measured)",
))


# ------------------------------------------------------------------------------------------------ reproduction

CITATION = ("Wang B, Wu K, Wang Y, Chu Z, Liu K. Robust adaptive neural network tracking control for quadrotor "
            "unmanned aerial vehicle via reinforcement learning strategy. Revista Internacional de Métodos "
            "Numéricos para Cálculo y Diseño en Ingeniería (RIMNI). 2026. doi:10.23967/j.rimni.2026.10.72590")
_DECOUPLED = ("decoupled",)


def _sigma(att: float, pos: float) -> str:
    return "scheme_params.sigma=" + ",".join([f"{att:g}"] * 3 + [f"{pos:g}"] * 3)


_PLAN = {      # key -> row; findings name rows by key
    "printed": ReproRow("quadrotor", plants=_COUPLED, label="default (coupled)"),
    "tick0-zero": ReproRow("quadrotor", {"reference_tick0": "zero"}, _COUPLED),
    "d1.0": ReproRow("quadrotor", {"d_theta_amplitude": "1.0"}, _COUPLED),
    "decoupled": ReproRow("quadrotor", {"plant_model": "decoupled"}, _DECOUPLED),
    "decoupled-d1.0": ReproRow("quadrotor", {"plant_model": "decoupled", "d_theta_amplitude": "1.0"}, _DECOUPLED),
    "decoupled-whole": ReproRow("quadrotor", {"plant_model": "decoupled", "mse_window": "whole"}, _DECOUPLED),
    "s0.2/0.2": ReproRow("quadrotor", plants=_COUPLED, overrides=(_sigma(0.2, 0.2),),
                         label="sigma_att 0.2, sigma_pos 0.2"),
    "s0.05/0.5": ReproRow("quadrotor", plants=_COUPLED, overrides=(_sigma(0.05, 0.5),),
                          label="sigma_att 0.05, sigma_pos 0.5"),
    "s0.5/0.05": ReproRow("quadrotor", plants=_COUPLED, overrides=(_sigma(0.5, 0.05),),
                          label="sigma_att 0.5, sigma_pos 0.05"),
    "eta1=12": ReproRow("quadrotor", plants=_COUPLED, overrides=("scheme_params.eta1=12",), label="eta1 = 12"),
    "tuned": ReproRow("quadrotor-tuned", plants=_COUPLED, label="tuned: sigma_att 0.05, sigma_pos 0.1"),
    "tuned-norm": ReproRow("quadrotor-tuned", {"lift": "norm"}, _COUPLED, label="tuned, lift=norm"),
    "tuned-decoupled": ReproRow("quadrotor-tuned", {"plant_model": "decoupled"}, _DECOUPLED),
}
_ROWS = tuple(_PLAN.values())
_INDEX = {key: i for i, key in enumerate(_PLAN)}


def _compare(metrics: dict, scenario) -> tuple[dict, dict]:
    """Table 2's NNDO MSEs (window: t >= scenario.transient) beside ours; ours also the 3-D position RMSE (m) after
    the transient and the roll channel's events in % of ticks (the paper prints neither)."""
    mse = metrics["estimation"]["mse_after_transient"]
    table2 = metrics["paper"]["table2_nndo_mse"]
    ours = {f"MSE {k}": mse.get(k) for k in table2}
    paper = {f"MSE {k}": v for k, v in table2.items()}
    rmse = metrics["tracking"]["rmse_after_transient"]
    pos = [rmse.get(a) for a in ("x", "y", "z")]
    ours["position RMSE (m)"] = math.sqrt(sum(v * v for v in pos)) if None not in pos else None
    ratio = metrics["events"]["ratio"].get("phi")
    ours["events phi (%)"] = None if ratio is None else 100.0 * ratio
    return ours, paper


# Claims read the finished rows as reproduce.json has them: {"setup", "reading", "plant", "status",
# "metrics": {compare's keys..., "simulated_s"}, "paper_values": {...}, ...}.

def _find(rows: list[dict], key: str, plant: str) -> dict | None:
    """The finished row of plan row `key` on plant, or None."""
    want = _PLAN[key]
    for r in rows:
        if r.get("setup") == want.setup and r.get("reading") == want.reading_label and r.get("plant") == plant:
            return r
    return None


def _outcome(rows: list[dict], key: str, plant: str) -> str:
    """'diverges at 1.86 s', 'bounded over 40 s' or 'not run' for plan row `key` on plant."""
    r = _find(rows, key, plant)
    t = ((r or {}).get("metrics") or {}).get("simulated_s")
    if t is None:
        return "not run"
    return f"bounded over {t:.0f} s" if r.get("status") == "ok" else f"diverges at {t:.2f} s"


def _both(rows: list[dict], key: str) -> str:
    return f"{_outcome(rows, key, 'mujoco')} on MuJoCo, {_outcome(rows, key, 'analytic')} on eq. (1)"


def _mse(rows: list[dict], key: str, plant: str) -> dict:
    """{'D_phi': (our MSE, Table 2's), ...} of a finished row; empty if it did not finish."""
    r = _find(rows, key, plant)
    if r is None or r.get("status") != "ok":
        return {}
    ours, paper = r.get("metrics") or {}, r.get("paper_values") or {}
    return {k[4:]: (ours[k], v) for k, v in paper.items() if ours.get(k) is not None}


def _mse_text(rows: list[dict], key: str, plant: str) -> str:
    """'D_phi 0.0041 (0.012), ...': our NNDO MSEs with Table 2's in brackets."""
    pairs = _mse(rows, key, plant)
    return ", ".join(f"{k} {a:.2g} ({b:g})" for k, (a, b) in pairs.items()) or "no MSEs (run diverged or window empty)"


def _ratios(rows: list[dict], key: str, plant: str) -> str:
    """'0.038-6.8x': the span of ours/paper over the six MSEs."""
    r = [a / b for a, b in _mse(rows, key, plant).values()]
    return f"{min(r):.2g}-{max(r):.2g}x" if r else "-"


def _event_pct(rows: list[dict], key: str, plant: str) -> str:
    """The roll channel's events as a percentage of ticks, e.g. '2.1 %'."""
    v = (((_find(rows, key, plant) or {}).get("metrics")) or {}).get("events phi (%)")
    return "- %" if v is None else f"{v:.1f} %"


def _evidence(*keys: str) -> tuple[int, ...]:
    return tuple(_INDEX[k] for k in keys)


_FINDINGS = (
    Finding(lambda rows: f"With the printed gains both coupled plants diverge: {_both(rows, 'printed')} (the pitch "
                         "leaves +/-1.45 rad). The other readings do not change that: attitude references zero at "
                         f"tick 0 {_both(rows, 'tick0-zero')}; d_theta amplitude 1.0 {_both(rows, 'd1.0')}.",
            _evidence("printed", "tick0-zero", "d1.0")),
    Finding(lambda rows: "Theorem 1's sigma < 0.222 s (2/sigma - 9 > 0 in (52)) is not the cause, and neither is "
                         f"eta1 > c: sigma = 0.2 in every channel (meets it) {_both(rows, 's0.2/0.2')}; eta1 = 12 "
                         f"{_both(rows, 'eta1=12')}; sigma_att = 0.05 with sigma_pos = 0.5 (violates it in three "
                         f"channels) {_both(rows, 's0.05/0.5')}; sigma_att = 0.5 with sigma_pos = 0.05 "
                         f"{_both(rows, 's0.5/0.05')}. Only the attitude filter decides: with sigma_att = 0.5 the "
                         "attitude lags r_phi, r_theta of (4), so the lift's horizontal part lags U_5, U_6 and the "
                         "position loop closed through it diverges.",
            _evidence("s0.2/0.2", "s0.05/0.5", "s0.5/0.05", "eta1=12")),
    Finding(lambda rows: "On the decoupled plant (eq. (3), each channel driven by its own input) the printed gains "
                         f"are {_outcome(rows, 'decoupled', 'decoupled')}; the NNDO MSEs over t >= 10 s, Table 2 in "
                         f"brackets: {_mse_text(rows, 'decoupled', 'decoupled')}; ours/paper "
                         f"{_ratios(rows, 'decoupled', 'decoupled')}.", _evidence("decoupled")),
    Finding(lambda rows: "With d_theta = cos(30 t) as printed the decoupled plant is "
                         f"{_outcome(rows, 'decoupled-d1.0', 'decoupled')} but "
                         f"{_mse_text(rows, 'decoupled-d1.0', 'decoupled')}: an NNDO with c = 10 rad/s cannot "
                         "follow 30 rad/s, the D_theta MSE grows with the amplitude squared and lands ~30x above "
                         "Table 2, which fits the amplitude 0.1.", _evidence("decoupled-d1.0", "decoupled")),
    Finding(lambda rows: "The MSE window decides the numbers: over the whole run "
                         f"{_mse_text(rows, 'decoupled-whole', 'decoupled')} (ours/paper "
                         f"{_ratios(rows, 'decoupled-whole', 'decoupled')}), against "
                         f"{_ratios(rows, 'decoupled', 'decoupled')} over t >= 10 s.",
            _evidence("decoupled-whole", "decoupled")),
    Finding(lambda rows: "This project's tuned variant (sigma_att = 0.05 s, sigma_pos = 0.1 s, every other gain as "
                         f"printed) is {_both(rows, 'tuned')}; NNDO MSEs on MuJoCo "
                         f"{_mse_text(rows, 'tuned', 'mujoco')}. The fast attitude filter raises the roll and "
                         "pitch MSEs: the same gains on the decoupled plant give "
                         f"{_mse_text(rows, 'tuned-decoupled', 'decoupled')}, with roll inputs sent at "
                         f"{_event_pct(rows, 'tuned-decoupled', 'decoupled')} of ticks against "
                         f"{_event_pct(rows, 'decoupled', 'decoupled')} with the printed sigma_att = 0.5. With the "
                         f"lift from the norm of (4) instead of the inverse of (2) it {_both(rows, 'tuned-norm')}.",
            _evidence("tuned", "tuned-decoupled", "decoupled", "tuned-norm")),
)

register_reproduction(Reproduction(paper="quadrotor", citation=CITATION, rows=_ROWS, compare=_compare,
                                   findings=_FINDINGS, units={f"MSE D_{a}": u for a, u in (       # Table 2's MSEs
                                       ("phi", "(rad/s^2)^2"), ("theta", "(rad/s^2)^2"), ("psi", "(rad/s^2)^2"),
                                       ("z", "(m/s^2)^2"), ("x", "(m/s^2)^2"), ("y", "(m/s^2)^2"))}))

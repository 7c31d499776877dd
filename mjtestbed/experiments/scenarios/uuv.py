"""Scenarios `uuv-s1`, `uuv-s2`, `uuv-s3`: Sec. 4 and Table 1 of the UUV paper (Mathematics 2021, 9, 1144) on the
MuJoCo torpedo or the Fossen twin, with the paper's NN-observer scheme or the full-state comparison; the vehicle's
record, the paper's readings (holes) and its reproduction plan."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from mjtestbed.controllers.baselines import LOSPIDGains, TorpedoLOSPID
from mjtestbed.controllers.uuv_ppc import UUVPPCETC, UUVPPCGains
from mjtestbed.controllers.uuv_ppc_kernels import scheme_step
from mjtestbed.errors import ConfigError, check_finite
from mjtestbed.experiments import lean
from mjtestbed.experiments.plugins import register_scheme
from mjtestbed.experiments.readings import Finding, Hole, Reading, ReproRow, Reproduction, register_hole, \
    register_reproduction
from mjtestbed.experiments.scenario import Scenario, rng, world_draws
from mjtestbed.experiments.sensors import Channel, SensorSet, gyro, measured_by, register_sensor_set
from mjtestbed.experiments.requirements import Requirement, within_limits
from mjtestbed.experiments.scenarios import uuv_kernels as K
from mjtestbed.experiments.scenarios.uuv_twins import TWINS
from mjtestbed.experiments.standard import StandardSignal
from mjtestbed.experiments.vehicle import (Actuated, Analysis, Assumed, Bound, Case, Channels, Claim, EnvSpec,
                                           Interface, TellingAxis, Vehicle, VehicleFigure, register_scenario,
                                           register_vehicle)
from mjtestbed.experiments.view import RunInfo, Sample, VehicleView, position_error_caption
from mjtestbed.models import uuv_kernels as plant_kernels
from mjtestbed.models.actuators import ActuatorParams
from mjtestbed.models.base import substeps
from mjtestbed.models.current import CurrentParams
from mjtestbed.models.rotations import euler_to_quat
from mjtestbed.models.uuv import (DISTURBANCE_NAMES, DISTURBANCE_UNITS, INPUT_NAMES, INPUT_UNITS, OUTPUT_NAMES,
                                  STATE_NAMES, STATE_UNITS, TorpedoFossen, TorpedoMujoco, UUVParams, ned_to_zup)

REFERENCE_NAMES = ("x_d", "y_d", "z_d", "xdot_d", "ydot_d", "zdot_d", "xddot_d", "yddot_d", "zddot_d")
REFERENCE_UNITS = ("m",) * 3 + ("m/s",) * 3 + ("m/s^2",) * 3
PLANTS = ("mujoco", "fossen")
SCHEMES = ("nn-observer-ppc-etc", "state-feedback-ppc-etc")
_THREE = tuple[float, float, float]
_SIX = tuple[float, float, float, float, float, float]
STEADY_STATE_T = 10.0        # s: Table 2/3 "steady state" is t >= 10 s (Sec. 4)
# Both plants at a 2 ms physics step, 5 substeps of the paper's 10 ms tick: the twin with RK4, the MuJoCo body with
# the plant's second-order step. The first seconds are violent (rates to 12-55 rad/s, moments to ~1 kN m): replaying
# uuv-s1's first 3 s of closed-loop inputs, MuJoCo lands 4.7 cm from the twin at 0.2 ms (0.86 m at 10 ms), the twin
# 0.02 mm (2 mm at 10 ms); in closed loop 1 ms changes uuv-s1's MSE by < 1 % (docs/assumptions/uuv.md).
SCENARIO_PLANT = UUVParams(timestep=0.002, integrator="heun")
AXES = ("x", "y", "z")
INPUTS = ("X", "M", "N")
VEL = ("u", "v", "w", "p", "q", "r")


@dataclass(frozen=True)
class UUVSetup:
    """Table 1: beta(0), zeta(0), v(0), omega(0) and the desired trajectory
    beta_d,i(t) = A_i trig_i(w_i t) + c_i t + o_i with trig = (cos, sin, sin) for (x, y, z)."""

    initial_position: _THREE = (45.0, 5.0, 5.0)        # m, NED
    initial_attitude: _THREE = (0.0, 0.0, 0.0)         # rad
    initial_velocity: _THREE = (5.0, 5.0, 5.0)         # m/s, body
    initial_rates: _THREE = (5.0, 5.0, 5.0)            # rad/s, body
    amplitude: _THREE = (30.0, 30.0, 0.0)              # A_i, m
    frequency: _THREE = (0.225, 0.15, 0.0)             # w_i, rad/s
    rate: _THREE = (0.0, 0.0, 3.0)                     # c_i, m/s
    offset: _THREE = (0.0, 0.0, 0.0)                   # o_i, m
    noise_std: _SIX = (0.0,) * 6                       # on the outputs (m, rad); the paper has none
    current: CurrentParams = CurrentParams()           # ocean current (models.current); the paper has none

    def __post_init__(self):
        check_finite("setup", initial_position=self.initial_position, initial_attitude=self.initial_attitude,
                     initial_velocity=self.initial_velocity, initial_rates=self.initial_rates,
                     amplitude=self.amplitude, frequency=self.frequency, rate=self.rate, offset=self.offset,
                     noise_std=self.noise_std)
        if abs(self.initial_attitude[1]) >= 1.45:
            raise ConfigError(f"setup.initial_attitude: |theta| must stay below 1.45 rad, got {self.initial_attitude}")
        if any(s < 0 for s in self.noise_std):
            raise ConfigError(f"setup.noise_std: must be non-negative, got {self.noise_std}")

    def x0(self) -> np.ndarray:
        return np.array(self.initial_position + self.initial_attitude + self.initial_velocity + self.initial_rates)


def _reference_params(setup: UUVSetup) -> np.ndarray:
    """[A, w, c, o] (4, 3) of the desired trajectory (uuv_kernels.reference)."""
    return np.array([setup.amplitude, setup.frequency, setup.rate, setup.offset], dtype=float)


def reference_function(setup: UUVSetup):
    """r(t) = [beta_d, beta_d', beta_d''] (9,), one preallocated buffer (uuv_kernels.reference)."""
    refp = _reference_params(setup)
    out = np.zeros(9)

    def reference(t: float) -> np.ndarray:
        K.reference(float(t), refp, out)
        return out

    return reference


class CompiledLoop(lean.CompiledLoop):
    """The runner's lean path for a scheme and plant with the UUV kernels (the kernel interface,
    experiments/lean.py), on either torpedo plant: ticks run inside uuv_kernels.run_ticks (reference, scheme,
    recording, guard, physics, sensor per tick), on the objects' own buffers (their kernel_args); the MuJoCo
    plant's steps call MuJoCo's C API from the compiled code."""


    def __init__(self, scn: Scenario, case: Case, rec, y0: np.ndarray, noise: np.ndarray | None):
        plant, scheme = case.plant, case.scheme
        refp = _reference_params(scn.setup)
        r0 = np.zeros(9)
        K.reference(0.0, refp, r0)
        scheme.check_start(y0, r0)
        self.y = np.array(y0, dtype=float)
        prog, pt = np.zeros(2, dtype=np.int64), np.array([plant.t])
        on_mujoco = lean.has_kernel(plant, plant_kernels.physics_steps)
        n_sub = substeps(scn.dt, plant.params.timestep)
        ny = self.y.size
        std = np.zeros(ny) if case.noise_std is None else np.asarray(case.noise_std, dtype=float)
        z6, z66 = np.zeros(6), np.zeros((6, 6))
        self._clock = None               # the heun step's time, copied to data.time after each chunk
        if on_mujoco:
            self.x = plant.state()
            mj, twin = (plant.model.opt.timestep, plant.kernel_args), None
            heun, clock = plant.kernel_args[3:5]
            self._clock = clock if heun else None
        else:
            self.x = plant.kernel_args[0]
            mj = (0.0, ((0, 0), (np.zeros(7), z6, z6, np.zeros((1, 9)), z6, z6),
                        (0, np.zeros(18), z66, np.zeros((6, 3)), z66, np.zeros(0, dtype=np.int64),
                         np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), z6, np.zeros((3, 6, 6)),
                         np.zeros(3)),
                        False, np.zeros(1), np.zeros((5, 7)), np.zeros(1), np.zeros(9), z6))
            twin = (scn.dt / n_sub, plant.kernel_args[1:], np.zeros(6))
        args = (scn.dt, n_sub, np.asarray(plant.spec.envelope, dtype=float), std,
                np.zeros((0, ny)) if noise is None else noise, self.y, refp, self.x, pt, mj, twin,
                scheme.kernel_args, (rec.t, rec.x, rec.y, rec.u, rec.r, rec.pose, rec.flat, rec.sig["events"],
                                     rec.sig["outside"]), prog,
                (np.zeros((0, 3)) if plant.current_series is None else plant.current_series, plant.current))
        super().__init__(K.run_ticks, args, plant, prog, pt)

    @classmethod
    def offer(cls, scn: Scenario, case: Case, rec, y0, noise):
        """A compiled loop when the scheme offers the kernel interface of the UUV scheme tick and the plant that of
        the torpedo's physics steps or its twin's RK4 (lean.has_kernel), with no disturbance (else None: the
        Python path)."""
        plant_ok = any(lean.has_kernel(case.plant, k) for k in (plant_kernels.physics_steps, plant_kernels.rk4))
        ok = (lean.has_kernel(case.scheme, scheme_step) and plant_ok and case.disturbance is None
              and rec.flat is not None and rec.sig.keys() == case.scheme.signals().keys())
        return cls(scn, case, rec, y0, noise) if ok else None

    def run(self, k0: int, k1: int) -> tuple[int, str]:
        """Ticks k0..k1-1 -> (ticks recorded, '' or the kind of divergence: 'input', 'state', 'initial'); the
        MuJoCo clock follows the plant's second-order step."""
        out = super().run(k0, k1)
        if self._clock is not None:
            self._plant_obj.data.time = float(self._clock[0])
        return out


def _after(ts, t0=STEADY_STATE_T):
    return ts["t"] >= t0


def _mse(a, b, mask):
    e = np.asarray(a)[mask] - np.asarray(b)[mask]
    return float(np.mean(e**2)) if e.size else None


def _analysis(gains: UUVPPCGains) -> Analysis:
    def tracking(ts):
        x, r = ts["x"], ts["r"]
        return {ax: (x[:, i], r[:, i]) for i, ax in enumerate(AXES)}

    def estimation(ts):
        """Velocity estimates in the paper's transformed coordinates (chi2_ = Omega nu, Table 3) and in body
        velocities; the truth in transformed coordinates uses the scheme's own Omega."""
        x, om = ts["x"], ts["sig/Omega"][:, 0]
        c2h, nuh = ts["sig/chi2_hat"], ts["sig/nu_hat"]
        out = {f"chi2_{i + 1}": (c2h[:, i], om * x[:, 6 + i]) for i in range(6)}
        out.update({name: (nuh[:, i], x[:, 6 + i]) for i, name in enumerate(VEL)})
        return out

    def events(ts):
        ev = ts["sig/events"].astype(bool)
        return {name: ev[:, i] for i, name in enumerate(INPUTS)}

    def path3d(ts):
        """NED positions (the paper's frame): actual, desired."""
        return ts["x"][:, :3], ts["r"][:, :3]

    def outside_bounds(ts):
        """Samples where gamma_i leaves (-phi1 rho_i, phi2 rho_i), from the true state (not the scheme's clipping)."""
        rho, _ = gains.rho(ts["t"][:, None])
        gam = ts["x"][:, :3] - ts["r"][:, :3]
        out = (gam <= -np.asarray(gains.phi1) * rho) | (gam >= np.asarray(gains.phi2) * rho)
        return out

    def extra(ts, scn):
        after = _after(ts)
        x, r, t = ts["x"], ts["r"], ts["t"]
        pos_mse = {ax: _mse(x[:, i], r[:, i], after) for i, ax in enumerate(AXES)}
        est = estimation(ts)
        tr_mse = {k: _mse(a, b, after) for k, (a, b) in est.items() if k.startswith("chi2_")}
        body_mse = {k: _mse(a, b, after) for k, (a, b) in est.items() if not k.startswith("chi2_")}
        ev = ts["sig/events"][:, 0].astype(bool)
        times = t[ev]
        outside = outside_bounds(ts)
        rho_t = gains.rho(t[:, None])[0]
        paper = scn.paper
        key = "table2_proposed" if scn.scheme == "nn-observer-ppc-etc" else "table2_ref23"
        ratio = {ax: (pos_mse[ax] / paper[key][ax] if pos_mse[ax] is not None and key in paper else None)
                 for ax in AXES}
        out = {
            "steady_state_from_s": STEADY_STATE_T,
            "position_mse_ss": pos_mse,
            "velocity_estimate_mse_ss_transformed": tr_mse,
            "velocity_estimate_mse_ss_body": body_mse,
            "events": {"count": int(ev.sum()), "ticks": int(t.size), "ratio": float(ev.mean()) if t.size else None,
                       "min_inter_event_s": float(np.min(np.diff(times))) if times.size > 1 else None,
                       "mean_inter_event_s": float(np.mean(np.diff(times))) if times.size > 1 else None},
            "samples_outside_bounds": {ax: int(outside[:, i].sum()) for i, ax in enumerate(AXES)},
            "max_abs_error_over_bound": {ax: float(np.max(np.abs(x[:, i] - r[:, i]) / rho_t[:, i]))
                                         for i, ax in enumerate(AXES)},
            "omega_final": float(ts["sig/Omega"][-1, 0]),
            "max_abs_input": {name: float(np.max(np.abs(ts["u"][:, i]))) for i, name in enumerate(INPUTS)},
            "first_input": {name: float(ts["u"][0, i]) for i, name in enumerate(INPUTS)},
            "input_rms_ss": {name: (float(np.sqrt(np.mean(ts["u"][after, i] ** 2))) if after.any() else None)
                             for i, name in enumerate(INPUTS)},
            "max_abs_nn_output_t0": float(np.max(np.abs(ts["sig/nn"][0]))) if "sig/nn" in ts else None,
            "position_mse_ss_paper": paper.get(key),
            "position_mse_ss_over_paper": ratio,
            "events_paper": paper.get("events"),
        }
        if scn.scheme == "nn-observer-ppc-etc" and "table3" in paper:
            out["velocity_mse_transformed_over_paper"] = {
                k: (tr_mse[k] / paper["table3"][k] if tr_mse[k] is not None else None) for k in tr_mse}
        return out

    units = {f"chi2_{i + 1}": ("m/s", "rad/s")[i // 3] for i in range(6)}     # Omega nu, Omega dimensionless
    return Analysis(tracking, estimation, events, path3d, extra, FIGURES, units)


def _label(scn: Scenario) -> str:
    return scn.label


def _fig_path3d(ts, scn: Scenario, plt):
    """Fig. 2: the 3-D path against the desired one (NED; depth drawn downwards)."""
    x, r, label = ts["x"], ts["r"], _label(scn)
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(r[:, 0], r[:, 1], -r[:, 2], "k--", lw=1.2, label="desired")
    ax.plot(x[:, 0], x[:, 1], -x[:, 2], "tab:blue", lw=1.0, label="UUV")
    ax.scatter([x[0, 0]], [x[0, 1]], [-x[0, 2]], marker="s", color="tab:red", label="start")
    ax.set_xlabel("x (north) [m]")
    ax.set_ylabel("y (east) [m]")
    ax.set_zlabel("-z (up) [m]")
    ax.set_title(label, fontsize=9)
    ax.legend(fontsize=8)
    return fig


def _fig_errors_bounds(ts, scn: Scenario, plt):
    """Fig. 3: the errors gamma_i between their prescribed bounds -phi1 rho_i and phi2 rho_i, and the error phase
    portrait."""
    t, x, r, label, gains = ts["t"], ts["x"], ts["r"], _label(scn), scn.scheme_params
    rho = gains.rho(t[:, None])[0]
    gam = x[:, :3] - r[:, :3]
    fig = plt.figure(figsize=(8, 6.5))
    fig.suptitle(label, fontsize=9)
    for i, axn in enumerate(AXES):
        ax = fig.add_subplot(2, 2, i + 1)
        ax.plot(t, gam[:, i], "tab:blue", lw=0.9, label=f"gamma_{i + 1}")
        ax.plot(t, gains.phi2[i] * rho[:, i], "r--", lw=0.8, label="bounds")
        ax.plot(t, -gains.phi1[i] * rho[:, i], "r--", lw=0.8)
        ax.set_ylabel(f"gamma_{i + 1} ({axn}) [m]")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 2, 4, projection="3d")
    ax.plot(gam[:, 0], gam[:, 1], gam[:, 2], lw=0.8)
    ax.scatter([gam[0, 0]], [gam[0, 1]], [gam[0, 2]], marker="s", color="tab:red")
    ax.set_title("error phase portrait", fontsize=9)
    for axis, i in zip("xyz", range(3)):
        getattr(ax, f"set_{axis}label")(f"gamma_{i + 1} [m]", fontsize=8)
    return fig


def _fig_estimates(ts, scn: Scenario, plt):
    """Figs. 4-5: the observer's estimates and estimation errors."""
    t, x, label = ts["t"], ts["x"], _label(scn)
    fig, axes = plt.subplots(4, 2, figsize=(8, 10), sharex=True)
    fig.suptitle(label, fontsize=9)
    c1h, nuh, om = ts["sig/chi1_hat"], ts["sig/nu_hat"], ts["sig/Omega"][:, 0]
    names1 = ("x", "y", "z", "phi", "theta", "psi")
    for k in range(2):
        ax = axes[0, k]
        for i in range(3):
            j = 3 * k + i
            ax.plot(t, x[:, j], lw=1.0, label=names1[j])
            ax.plot(t, c1h[:, j], "--", lw=0.8, label=f"{names1[j]} hat")
        ax.set_ylabel(f"chi_1, chi_1 hat [{('m', 'rad')[k]}]")
        ax.legend(fontsize=8, ncol=2)
        ax = axes[1, k]
        for i in range(3):
            j = 3 * k + i
            ax.plot(t, x[:, 6 + j], lw=1.0, label=VEL[j])
            ax.plot(t, nuh[:, j], "--", lw=0.8, label=f"{VEL[j]} hat")
        ax.set_ylabel(f"nu, nu hat [{('m/s', 'rad/s')[k]}]")
        ax.legend(fontsize=8, ncol=2)
        ax = axes[2, k]
        for i in range(3):
            j = 3 * k + i
            ax.plot(t, x[:, j] - c1h[:, j], lw=0.8, label=f"{names1[j]} tilde")
        ax.set_ylabel(f"chi_1 tilde [{('m', 'rad')[k]}]")
        ax.legend(fontsize=8, ncol=2)
        ax = axes[3, k]
        for i in range(3):
            j = 3 * k + i
            ax.plot(t, om * x[:, 6 + j] - ts["sig/chi2_hat"][:, j], lw=0.8, label=f"chi2_{j + 1} tilde")
        ax.set_ylabel(f"chi_2 tilde [{('m/s', 'rad/s')[k]}]")
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=8, ncol=2)
    return fig


def _fig_nn_outputs(ts, scn: Scenario, plt):
    """Fig. 6: the NN outputs Phi_j^T Theta_j."""
    t, label = ts["t"], _label(scn)
    nn = ts["sig/nn"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for k in range(2):
        for i in range(3):
            j = 3 * k + i
            axes[k].plot(t, nn[:, j], lw=0.8, label=f"Phi_{j + 1} Theta_{j + 1}")
        axes[k].legend(fontsize=8, ncol=3)
        axes[k].set_ylabel(f"NN output [{('m/s^2', 'rad/s^2')[k]}]")
        axes[k].grid(alpha=0.3)
    fig.suptitle(label + " -- NN outputs", fontsize=9)
    axes[1].set_xlabel("t [s]")
    return fig


def _fig_inputs_events(ts, scn: Scenario, plt):
    """Fig. 7: the event-driven inputs, the inter-event times and the cumulative event count."""
    t, label = ts["t"], _label(scn)
    u, ev = ts["u"], ts["sig/events"][:, 0].astype(bool)
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for i, (nm, unit) in enumerate((("eta_X", "N"), ("eta_M", "N m"), ("eta_N", "N m"))):
        axes[i].step(t, u[:, i], where="post", lw=0.8)
        axes[i].set_ylabel(f"{nm} [{unit}]")
        axes[i].grid(alpha=0.3)
    te = t[ev]
    ax = axes[3]
    if te.size > 1:
        ax.stem(te[1:], np.diff(te), markerfmt=" ", basefmt=" ", linefmt="tab:blue")
    ax.set_ylabel("inter-event time [s]")
    ax2 = ax.twinx()
    ax2.plot(t, np.cumsum(ev), "tab:red", lw=1.0)
    ax2.set_ylabel("cumulative events [-]", color="tab:red")
    ax.set_xlabel("t [s]")
    fig.suptitle(f"{label} -- {int(ev.sum())} events of {t.size} ticks", fontsize=9)
    return fig


# Figures like the paper's Figs. 2-7, each drawn on its own (render.painters draws them side by side)
FIGURES = (VehicleFigure("uuv_path3d.png", _fig_path3d, 2, dict(left=0.3, right=0.3, bottom=0.3, top=0.4)),
           VehicleFigure("uuv_errors_bounds.png", _fig_errors_bounds, 5, dict(hspace=0.8)),
           VehicleFigure("uuv_estimates.png", _fig_estimates, 8, {}),
           VehicleFigure("uuv_nn_outputs.png", _fig_nn_outputs, 2, {}),
           VehicleFigure("uuv_inputs_events.png", _fig_inputs_events, 5, dict(right=0.95)))


def build(scn: Scenario) -> Case:
    setup: UUVSetup = scn.setup
    gains: UUVPPCGains = scn.scheme_params
    state_feedback = scn.scheme == "state-feedback-ppc-etc"
    params: UUVParams = scn.plant_params
    if params.measure_velocities != state_feedback:
        params = replace(params, measure_velocities=state_feedback)
    x0 = setup.x0()
    ref = reference_function(setup)
    gains.check_funnel(x0[:3] - ref(0.0)[:3])
    plant = (TorpedoMujoco if scn.plant == "mujoco" else TorpedoFossen)(params)
    scheme = UUVPPCETC(gains, scn.dt, scn.nominal.mass_matrix(), state_feedback=state_feedback)
    noise = np.asarray(setup.noise_std)
    if state_feedback:
        noise = np.concatenate([noise, np.zeros(6)])
    world = {}
    if setup.current.on:                           # the NED current per tick, recorded as sig/current
        world["current"] = (setup.current.series(scn.n_ticks, scn.dt, rng(scn.seed, "current")), "m/s")
        plant.set_current(world["current"][0])
    return Case(plant, scheme, x0, ref, REFERENCE_NAMES, None, DISTURBANCE_NAMES,
                noise if np.any(noise > 0) else None, _analysis(gains), compiled=CompiledLoop.offer,
                reference_units=REFERENCE_UNITS, disturbance_units=DISTURBANCE_UNITS, world=world)


# The standard signal: what a scheme estimates of the body velocities (the paper's scheme: nu_hat = Omega^-1
# chi2_hat, its observer's estimate; the full-state comparison: the measured velocities). The scenarios drive no
# disturbance, so no disturbance estimate is scored.
SIGNALS = (StandardSignal(
    "nu_hat", tuple(f"x/{n}" for n in VEL), ("m/s",) * 3 + ("rad/s",) * 3,
    "body frame (Fossen): surge, sway, heave velocities u, v, w and roll, pitch, yaw rates p, q, r",
    "the body velocities nu"),)


# ------------------------------------------------------------------------------------------------------ the record

_LEVEL = (1.0, 0.0, 0.0, 0.0)


def _view_reference(s: Sample, info: RunInfo):
    """The reference x_d, y_d, z_d (NED) as a z-up point."""
    i = info.index("r", "x_d")
    return None if i is None else ned_to_zup(s.r[i:i + 3], _LEVEL)[0]


def _view_estimate(s: Sample, info: RunInfo):
    """Ghost from the observer's estimate of chi_1 = eta = (NED x, y, z, phi, theta, psi): the scheme's chi1_hat
    (controllers.uuv_ppc; eta_hat accepted too). None for schemes without an observer (state feedback)."""
    eta = s.sig.get("chi1_hat", s.sig.get("eta_hat"))
    if eta is None or np.shape(eta)[0] < 6 or info.param("scheme", "").startswith("state-feedback"):
        return None
    pos, quat = ned_to_zup(eta[:3], euler_to_quat(float(eta[3]), float(eta[4]), float(eta[5])))
    return np.concatenate([pos, quat])


def _view_floor(info: RunInfo) -> float:
    """Sea floor 10 m below the deepest point of the run: the reference beta_d,z = A sin(w t) + c t + o
    (UUVSetup) over the duration, or the initial depth."""
    a, c, o = (info.param(f"setup.{k}", (0.0, 0.0, 0.0))[2] for k in ("amplitude", "rate", "offset"))
    z0 = info.param("setup.initial_position", (0.0, 0.0, 0.0))[2]
    T = float(info.param("duration", 0.0))
    depth = max(float(z0), max(o, o + c * T) + abs(a), 2.0)
    return -(depth + 10.0)


def _env_bounds(scn: Scenario):
    """Surge force +/-200 N (about twice the quadratic drag X_uu u|u| at the paper's ~7 m/s reference speed) and
    pitch/yaw moments +/-100 N m (the order of the fin moments of a REMUS 100 at that speed); assumed."""
    return np.array([-200.0, -100.0, -100.0]), np.array([200.0, 100.0, 100.0])


# The torpedo's hydrodynamic coefficients (uuv_parameters.md: the sources disagree by tens of per cent on drag and
# lift) and its added mass. The controller's model of M is the scheme's own business.
_VARIATIONS = tuple(f"plant_params.{c}=pct(20)" for c in (
    "X_uu", "Y_vv", "Z_ww", "M_qq", "N_rr", "K_pp", "Y_uv", "Z_uw", "M_uw", "N_uv", "Y_ur", "Z_uq", "M_uq", "N_ur",
)) + tuple(f"plant_params.{c}=pct(10)" for c in ("X_udot", "Y_vdot", "Z_wdot", "M_qdot", "N_rdot"))
_DEG = math.pi / 180.0

def _requirements(scn: Scenario) -> tuple[Requirement, ...]:
    """Theorem 1's prescribed funnel (15) and Zeno-freeness, then the practical requirements
    (Vehicle.requirements). The funnel's constants are the scenario's scheme_params (the paper's Sec. 4 values)."""
    from mjtestbed.experiments.limits import input_limits
    from mjtestbed.models.uuv import INPUT_UNITS

    g, T = scn.scheme_params, scn.transient
    out = ()
    if isinstance(g, UUVPPCGains):
        for i, ax in enumerate(AXES):
            rho = f"(({g.rho0[i]!r} - {g.rho_inf[i]!r}) * exp(-{g.g[i]!r} * t) + {g.rho_inf[i]!r})"
            gam = f"(x/{ax} - r/{ax}_d)"
            out += (Requirement(
                f"theorem1_funnel_{ax}", f"always ({gam} < {g.phi2[i]!r} * {rho} and {gam} > -{g.phi1[i]!r} * {rho})",
                "m", "Theorem 1, Lemma 2 and (15): -phi1 rho(t) < gamma(t) < phi2 rho(t) for all t >= 0, "
                     f"rho(t) = (rho0 - rho_inf) exp(-g t) + rho_inf; {ax}: rho0 = {g.rho0[i]:g} m, "
                     f"rho_inf = {g.rho_inf[i]:g} m, g = {g.g[i]:g} 1/s, phi1 = {g.phi1[i]:g}, "
                     f"phi2 = {g.phi2[i]:g} (Sec. 4, scheme_params)"),)
    out += (Requirement("theorem1_no_zeno", "min_interval(sig/events[0]) > 0", "s",
                        "Theorem 1: Zeno behaviour is excluded (a positive lower bound of the inter-event times, "
                        "not printed); checked as printed: a positive shortest inter-event time"),
            Requirement("position_after_transient",
                        f"always[{T!r},inf] sqrt((x/x - r/x_d) * (x/x - r/x_d) + (x/y - r/y_d) * (x/y - r/y_d) "
                        f"+ (x/z - r/z_d) * (x/z - r/z_d)) <= 1.6", "m",
                        "assumed: 3-D position error within one hull length of the REMUS 100 (1.6 m, Prestero "
                        f"2001) after the transient (scenario.transient = {T:g} s)"))
    return out + within_limits(INPUTS, INPUT_UNITS, input_limits(scn),
                               "the scenario's actuators (the paper's torpedo has no limits)")

# The admissible initial set Theorem 1 assumes: after (15), -phi1 rho_i(0) < gamma_i(0) < phi2 rho_i(0), with
# phi1 = phi2 = 1 and rho_1,0 = 25, rho_2,0 = rho_3,0 = 15 m for Scenario 1 (Sec. 4), read on the initial position
# error against the reference at t = 0, (30, 0, 0) m (Table 1, Scenario 1; zero initial attitude: body = NED axes).
CLAIM = Claim("uuv-s1", "theorem1_funnel_x", (
    Assumed("setup.initial_position[0]", 5.0, 55.0,
            "after (15): |gamma_1(0)| < phi rho_1,0 = 25 m about x_d(0) = 30 m"),
    Assumed("setup.initial_position[1]", -15.0, 15.0, "after (15): |gamma_2(0)| < phi rho_2,0 = 15 m about y_d(0) = 0"),
    Assumed("setup.initial_position[2]", -15.0, 15.0, "after (15): |gamma_3(0)| < phi rho_3,0 = 15 m about z_d(0) = 0"),
), source="Theorem 1 with Lemma 2: the error stays in the funnel (15) for every admissible initial condition")

_FRAME = ("Fossen's: position in the earth-fixed NED frame (m), ZYX Euler angles (rad); velocities u, v, w (m/s) "
          "and rates p, q, r (rad/s) in the body frame")
INTERFACE = Interface(
    states=Channels(STATE_NAMES, STATE_UNITS, _FRAME),
    outputs=Channels(OUTPUT_NAMES, STATE_UNITS[:6], _FRAME, "positions and angles (output feedback); the scheme "
                     "state-feedback-ppc-etc measures all twelve states"),
    inputs=Channels(INPUT_NAMES, INPUT_UNITS, "body frame: surge force X (N), pitch and yaw moments M, N (N m)"),
    references=Channels(REFERENCE_NAMES, REFERENCE_UNITS, "NED frame: beta_d(t) and its first two derivatives"),
    disturbances=Channels(DISTURBANCE_NAMES, DISTURBANCE_UNITS, "body frame: forces (N) and moments (N m)",
                          "none in the paper's scenarios"))

def _draws(scn: Scenario) -> tuple[str, ...]:
    """What a run draws from its seed: the output noise and the world's draws (scenario.world_draws), where there
    are any."""
    return (("sensor noise",) if any(scn.setup.noise_std) else ()) + world_draws(scn)

VEHICLE = register_vehicle(Vehicle(
    name="uuv",
    build=build,
    scheme=UUVPPCETC,
    view=VehicleView(
        asset=("mjtestbed.models", "assets/torpedo.xml"), arena="sea", camera="uuv/chase", length=1.6,
        cameras=(("chase", (-2.6, -2.4, 1.1), (-0.2, 0.0, 0.0)), ("side", (0.0, -3.6, 0.2), (0.0, 0.0, 0.0))),
        floor_z=-12.0, floor=_view_floor, deck_cell=4.0, extent=30.0,
        fixed_camera=((10.0, -38.0, 0.0), (36.0, 0.0, -12.0)), reference=_view_reference, estimate=_view_estimate,
        caption=position_error_caption),
    papers=("uuv",),
    abbreviations={
        "REMUS 100": "the REMUS 100 torpedo AUV (hydrodynamic coefficients from Prestero, MIT thesis, 2001)",
        "NN": "neural network", "PPC": "prescribed performance control", "ETC": "event-triggered control"},
    bound=Bound("extra.samples_outside_bounds", ("x", "y", "z"), 0.0, "samples",
                "prescribed performance (15): no sample of the position error outside its funnel"),
    telling_axis=TellingAxis("uuv-s1-actuated", "actuators.limit_scale=1,10,100,300,1000",
                             "REMUS 100 thrust, fin-angle and fin-rate limits scaled up from 1x"),
    variations={"uuv-s1": _VARIATIONS, "uuv-s2": _VARIATIONS, "uuv-s3": _VARIATIONS},
    # REMUS 100 propeller and fins. Thrust 0..4.0 N: Prestero's X_prop = 3.86 N at 1500 rpm scaled by (1525/1500)^2
    # to the 1525 rpm maximum (uuv_parameters.md §1, §5.5), no reverse thrust (assumed); fin angles +/-13.6 deg
    # (uuv_parameters.md §1, [XC]); fin rate 30 deg/s (assumed: no REMUS servo data in the sources).
    actuators=Actuated("uuv-s1-actuated", "uuv-s1", ActuatorParams(
        coordinates="fins", lower=(0.0, -13.6 * _DEG, -13.6 * _DEG), upper=(4.0, 13.6 * _DEG, 13.6 * _DEG),
        rate=(math.inf, 30 * _DEG, 30 * _DEG),
        source="REMUS 100: thrust 0..4.0 N (Prestero X_prop at 1525 rpm), fins +/-13.6 deg; fin rate 30 deg/s "
               "assumed")),
    env=EnvSpec("mjtestbed/Torpedo-v0", "uuv-s1", ((0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0)), _env_bounds,
                "x, y, z (m, NED) against x_d, y_d, z_d"),
    twins=TWINS,
    nominal=UUVParams,              # the schemes' model: its mass matrix (rigid body and added mass) and X_uu
    interface=INTERFACE,
    requirements=_requirements,
    signals=SIGNALS,
    claim=CLAIM,
    draws=_draws,
    baseline="los-pid",
))


def los_pid(scenario: Scenario) -> TorpedoLOSPID:
    """LOS guidance + PID on surge, pitch and yaw, on the measured positions and angles only; its model (mass
    matrix, surge drag X_uu) is the scenario's nominal model."""
    params = scenario.nominal
    return TorpedoLOSPID(LOSPIDGains(), scenario.dt, params.mass_matrix(), params.X_uu)


register_scheme("uuv", "los-pid", los_pid, label=TorpedoLOSPID.label,
                source="Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, 2011, Ch. 12 (decoupled "
                       "PID); gains assumed by mjtestbed: " + repr(LOSPIDGains()))

# Table 2 (steady-state position MSE, proposed and [23]), Table 3 (velocity-estimate MSE), event counts (Sec. 4).
_PAPER = {
    "uuv-s1": {"table2_proposed": {"x": 0.0048, "y": 0.003, "z": 0.0025},
               "table2_ref23": {"x": 0.0326, "y": 0.0059, "z": 0.0039},
               "table3": {"chi2_1": 5.18e-5, "chi2_2": 5.26e-7, "chi2_3": 3.97e-5, "chi2_4": 3.06e-5,
                          "chi2_5": 0.0019, "chi2_6": 1.07e-4},
               "events": {"count": 1275, "of": 6000, "ratio": 0.213}},
    "uuv-s2": {"table2_proposed": {"x": 0.0043, "y": 0.0021, "z": 0.0020},
               "table2_ref23": {"x": 0.0296, "y": 0.0098, "z": 0.0024},
               "table3": {"chi2_1": 1.17e-4, "chi2_2": 4.26e-6, "chi2_3": 1.87e-5, "chi2_4": 7.87e-5,
                          "chi2_5": 0.0013, "chi2_6": 5.67e-5},
               "events": {"count": 1462, "of": 6000, "ratio": 0.244}},
    "uuv-s3": {"table2_proposed": {"x": 0.0072, "y": 0.0019, "z": 4.13e-4},
               "table2_ref23": {"x": 0.0262, "y": 0.0038, "z": 0.0023},
               "table3": {"chi2_1": 6.49e-5, "chi2_2": 2.14e-6, "chi2_3": 6.32e-5, "chi2_4": 1.01e-4,
                          "chi2_5": 0.0041, "chi2_6": 1.14e-4},
               "events": {"count": 1288, "of": 6000, "ratio": 0.215}},
}

_SETUPS = {
    "uuv-s1": UUVSetup(),
    "uuv-s2": UUVSetup(initial_position=(35.0, 4.0, 4.0), initial_velocity=(4.0, 4.0, 4.0), amplitude=(20.0, 20.0, 0.0),
                       frequency=(0.2, 0.2, 0.0)),
    "uuv-s3": UUVSetup(initial_position=(40.0, 10.0, 10.0), initial_rates=(4.0, 4.0, 4.0), amplitude=(30.0, 20.0, 0.0),
                       frequency=(0.255, -0.15, 0.0), rate=(0.0, 0.0, 1.0), offset=(0.0, 0.0, 5.0)),
}
_FUNNELS = {
    "uuv-s1": dict(g=(0.35, 0.5, 0.5), rho0=(25.0, 15.0, 15.0), rho_inf=(3.0, 3.0, 3.0)),
    "uuv-s2": dict(g=(0.35, 0.5, 0.5), rho0=(25.0, 10.0, 10.0), rho_inf=(3.0, 2.0, 2.0)),
    "uuv-s3": dict(g=(0.5, 0.5, 0.5), rho0=(25.0, 15.0, 10.0), rho_inf=(3.0, 2.5, 2.5)),
}
_TRAJ = {"uuv-s1": "beta_d = [30 cos(0.225 t), 30 sin(0.15 t), 3 t]",
         "uuv-s2": "beta_d = [20 cos(0.2 t), 20 sin(0.2 t), 3 t]",
         "uuv-s3": "beta_d = [30 cos(0.255 t), 20 sin(-0.15 t), t + 5]"}


def _scenario(name: str) -> Scenario:
    n = name[-1]
    return Scenario(
        name=name,
        vehicle="uuv",
        description=f"Scenario {n} of the UUV paper: 3-D tracking, {_TRAJ[name]}; output feedback (positions and "
                    "angles only), NN velocity observer, prescribed performance, event-driven inputs",
        source="Mathematics 2021, 9(10), 1144, Sec. 4, Table 1 and the Sec. 4 gains; plant: REMUS 100 (Prestero 2001)"
               " since the paper's [30] is not identified",
        plants=PLANTS,
        schemes=SCHEMES,
        plant="mujoco",
        scheme="nn-observer-ppc-etc",
        duration=60.0,
        dt=0.01,
        transient=STEADY_STATE_T,
        seed=0,
        plant_params=SCENARIO_PLANT,
        nominal=SCENARIO_PLANT,
        scheme_params=UUVPPCGains(**_FUNNELS[name]),
        setup=_SETUPS[name],
        paper=_PAPER[name],
    )


for _name in _SETUPS:
    register_scenario(_name)(lambda _n=_name: _scenario(_n))

# Assumed: a 0.5 m/s tidal current (REMUS 100 cruises at 1.5 m/s) flowing towards north-east, its speed and direction
# wandering by 0.1 m/s and 0.2 rad with 60 s correlation times (models.current, Fossen 2021, Sec. 8.3).
CURRENT = CurrentParams(speed=0.5, direction=math.pi / 4, speed_std=0.1, direction_std=0.2)


# Sensor set "depth-ahrs-dvl" (100 Hz control loop). Assumed figures where no source is given: horizontal position
# from DVL-aided dead reckoning at 10 Hz with 5 cm noise and an error walking at 1 cm/sqrt(s); depth from a pressure
# sensor at 10 Hz, 1 cm noise, 1 mm resolution; roll and pitch (0.2 deg) and heading (0.5 deg) from an AHRS at
# 50 Hz with 0.01 deg resolution; body velocities from a DVL at 5 Hz with 3 mm/s single-ping noise, 1 mm/s
# resolution (Teledyne RDI's PD0 output unit), 5 % of pings lost (bottom lock); body rates from the gyro
# (sensors.GYRO) at 50 Hz. The DVL channels apply where the scheme measures velocities (state feedback).
_AHRS = dict(rate=50.0, quantum=math.radians(0.01), source="assumed: a MEMS AHRS")
_DVL = dict(rate=5.0, density=0.003 / math.sqrt(5.0), quantum=0.001, dropout=0.05,
            source="assumed: a 1.2 MHz DVL; resolution of Teledyne RDI's PD0 format")
register_sensor_set("uuv", SensorSet(
    "depth-ahrs-dvl", "dead-reckoned position, pressure depth, AHRS attitude, DVL velocities, gyro rates",
    {"x": Channel(rate=10.0, density=0.05 / math.sqrt(10.0), walk=0.01, source="assumed: DVL dead reckoning"),
     "y": Channel(rate=10.0, density=0.05 / math.sqrt(10.0), walk=0.01, source="assumed: DVL dead reckoning"),
     "z": Channel(rate=10.0, density=0.01 / math.sqrt(10.0), quantum=0.001, source="assumed: pressure sensor"),
     "phi": Channel(density=math.radians(0.2) / math.sqrt(50.0), **_AHRS),
     "theta": Channel(density=math.radians(0.2) / math.sqrt(50.0), **_AHRS),
     "psi": Channel(density=math.radians(0.5) / math.sqrt(50.0), **_AHRS),
     **{a: Channel(**_DVL) for a in ("u", "v", "w")},
     **{a: gyro(50.0, sg) for a, sg in (("p", 1.0), ("q", -1.0), ("r", 1.0))}}))


@register_scenario("uuv-s1-sensors")
def _s1_sensors() -> Scenario:
    base = _scenario("uuv-s1")
    return measured_by(base, "uuv-s1-sensors", "depth-ahrs-dvl", "navigation sensors",
                       "assumed, gyro from the RotorS ADIS16448 model")


@register_scenario("uuv-s1-current")
def _s1_current() -> Scenario:
    base = _scenario("uuv-s1")
    return replace(base, name="uuv-s1-current", setup=replace(base.setup, current=CURRENT),
                   description=base.description + "; in an ocean current (0.5 m/s towards north-east, Gauss-Markov "
                                                  "speed and direction)",
                   source=base.source + "; current: assumed (models.current, Fossen 2021, Sec. 8.3)")


# ------------------------------------------------------------------------------------------------------ readings

CITATION = ("Nonlinear-Observer-Based Design Approach for Adaptive Event-Driven Tracking of Uncertain Underactuated "
            "Underwater Vehicles. Mathematics 2021, 9(10), 1144. https://doi.org/10.3390/math9101144 (School of "
            "Electrical and Electronics Engineering, Chung-Ang University, Seoul)")

register_hole(Hole(
    "uuv", "norm", "Which matrix norm is ||R^T|| in the scaling law Omega' and in the observer (6)?",
    (Reading("spectral", {"scheme_params.norm": "spectral"}, "Sec. 3.1, eqs. (3), (6), (11)",
             "Omega' = -(L2 + ||R^T||^2/4) Omega + L3 ... the Frobenius norm is defined as ||.||_F",
             "The paper marks the Frobenius norm where it means it (||Phi||_F, ||Phi_tilde||_F in (5), (12)) and "
             "writes a bare ||.|| for R^T, the vectors and E_eta; a bare matrix norm is the one induced by the "
             "vector 2-norm. The Young step of (11) (||chi2_tilde||^2 ||R^T||^2/4) holds with it. ||R||^2 = "
             "1/(1 - |sin theta|): 1 at level attitude."),
     Reading("frobenius", {"scheme_params.norm": "frobenius"}, "Sec. 3.1, eqs. (3), (6), (11)",
             "Omega' = -(L2 + ||R^T||^2/4) Omega + L3",
             "The Frobenius norm bounds the induced one, so (11) holds as well; ||R||_F^2 = 5 + tan^2 theta + "
             "sec^2 theta: 6 at level attitude. The text does not name it for R.")),
    default="spectral",
    decided_by="the paper's notation (||.||_F where Frobenius is meant, a bare ||.|| for R^T); both readings keep "
               "the proof's inequality (11) valid, so the notation decides"))

register_hole(Hole(
    "uuv", "nn_init", "Where do the NN weights of (7) start: Phi_hat(0) = 0, or the auxiliary Gamma(0) = 0?",
    (Reading("phi0", {"scheme_params.nn_init": "phi0"}, "eqs. (7), (9); Sec. 4",
             "Phi_hat_j = delta_j (Omega Theta_j(x_hat) chi1_tilde^T + Gamma) ... the initial conditions of the "
             "neural-network-based adaptive observer are set to chi1_hat(0) = 0 and chi2_hat(0) = 0",
             "(7) is the adaptation law of the weight estimate Phi_hat of V_o (9); Gamma only realises it without "
             "the unmeasured chi2_tilde. Sec. 4 starts the observer from zero and gives no prior weights: the "
             "weights start at zero, Gamma(0) = -Omega(0) Theta(x_hat(0)) chi1_tilde(0)."),
     Reading("gamma0", {"scheme_params.nn_init": "gamma0"}, "eq. (7)",
             "Phi_hat_j = delta_j (Omega Theta_j(x_hat) chi1_tilde^T + Gamma)",
             "Gamma is the integrated state, and an unstated initial state reads as zero; then Phi_hat(0) = delta "
             "Omega(0) Theta chi1_tilde(0), and with chi1_hat(0) = 0, beta(0) = [45, 5, 5] m the networks start "
             "far from zero.")),
    default="phi0",
    decided_by="the text: (7) adapts Phi_hat, the estimate in V_o; Gamma is a device to avoid chi2_tilde, and the "
               "zero start of Sec. 4 reads as zero initial weights. The runs agree: only the first inputs differ"))

register_hole(Hole(
    "uuv", "varpi", "Is the coupling term varpi = W^T Y1 of (36) in the observer (6)?",
    (Reading("on", {"scheme_params.coupling": True}, "eqs. (6), (36)",
             "varpi is an auxiliary term to be determined in the controller design procedure ... By designing "
             "varpi = W^T Y1, we have (36)",
             "As printed: (6) contains varpi and (36) defines it; the proof's (37) needs it to cancel the "
             "observer-controller cross terms."),
     Reading("off", {"scheme_params.coupling": False}, "eqs. (6), (8)",
             "the term varpi in (6) is designed to deal with the coupling term (Remark 1)",
             "Not a reading of the text but the run that isolates varpi: it biases the velocity estimate by about "
             "varpi Omega^2 L1 / (1 + lambda Omega^2 L1) (quasi-static (8)).")),
    default="on",
    decided_by="the text prints varpi in (6) and defines it in (36); 'off' isolates its effect"))


def _compare(metrics: dict, scn) -> tuple[dict, dict]:
    """(ours, paper): Table 2 position MSEs (proposed, or [23] for the full-state scheme), Table 3 transformed
    velocity-estimate MSEs (observer scheme), events per channel in % of ticks; plus context figures of ours
    without a paper value (first and steady-state inputs, N and N m)."""
    ex = metrics.get("extra") or {}
    sf = scn.scheme == "state-feedback-ppc-etc"
    ours, paper = {}, {}
    t2 = scn.paper["table2_ref23" if sf else "table2_proposed"]
    pos = ex.get("position_mse_ss") or {}
    for i, ax in enumerate(AXES):
        ours[f"Table 2 gamma_{i + 1}"], paper[f"Table 2 gamma_{i + 1}"] = pos.get(ax), t2[ax]
    if not sf:
        est = ex.get("velocity_estimate_mse_ss_transformed") or {}
        for k, v in scn.paper["table3"].items():
            ours[f"Table 3 {k}"], paper[f"Table 3 {k}"] = est.get(k), v
    ratio = (metrics.get("events") or {}).get("ratio") or {}
    for ch in INPUTS:
        ours[f"events {ch} %"] = 100.0 * ratio[ch] if ch in ratio else None
        if not sf:
            paper[f"events {ch} %"] = 100.0 * scn.paper["events"]["ratio"]
    for ch in INPUTS:
        ours[f"first {ch}"] = (ex.get("first_input") or {}).get(ch)
        ours[f"steady rms {ch}"] = (ex.get("input_rms_ss") or {}).get(ch)
    ours["NN output t=0"] = ex.get("max_abs_nn_output_t0")
    return ours, paper


SETUP_NAMES = tuple(_SETUPS)
_SF = "full-state comparison (stands for [23])"
_FORMER = "norm=frobenius, varpi=off, nn_init=gamma0 (the former -tuned variants)"
_STEP10 = "plant step 10 ms (not converged)"
_ROWS = (tuple(ReproRow(s) for s in SETUP_NAMES)
         + tuple(ReproRow(s, {"norm": "frobenius"}) for s in SETUP_NAMES)
         + tuple(ReproRow(s, {"varpi": "off"}) for s in SETUP_NAMES)
         + tuple(ReproRow(s, {"norm": "frobenius", "varpi": "off", "nn_init": "gamma0"}, label=_FORMER)
                 for s in SETUP_NAMES)
         + (ReproRow("uuv-s1", {"nn_init": "gamma0"}),)          # acts on the first inputs only: one setup shows it
         + tuple(ReproRow(s, scheme="state-feedback-ppc-etc", label=_SF) for s in SETUP_NAMES)
         + (ReproRow("uuv-s1", overrides=("plant_params.timestep=0.01",), label=_STEP10),))


def _rows_of(rows: list[dict], label: str) -> list[dict]:
    return [r for r in rows if r["reading"] == label]


def _span(values) -> str:
    v = [x for x in values if isinstance(x, (int, float))]
    return f"{min(v):.3g} to {max(v):.3g}" if v else "n/a"


def _outcome(r: dict) -> str:
    if r["status"] == "ok":
        return "ok"
    return (r["reason"] or r["status"]).replace("diverged at t=", "diverges at ")


def _outcomes(rows: list[dict]) -> str:
    return "; ".join(f"{r['setup']}/{r['plant']} {_outcome(r)}" for r in rows)


def _t2_ratios(rows):
    return [r["ratio"].get(f"Table 2 gamma_{i}") for r in rows if r["status"] == "ok" for i in (1, 2, 3)]


def _finding_default(rows):
    d = _rows_of(rows, "default")
    ev = ", ".join(f"{r['setup']}/{r['plant']} {r['metrics'].get('events X %', float('nan')):.1f} %" for r in d)
    t3 = [r["ratio"].get(f"Table 3 chi2_{j}") for r in d if r["status"] == "ok" for j in range(1, 7)]
    return (f"Default readings (spectral norm, Phi_hat(0) = 0, varpi on), the paper's every printed setting: "
            f"{_outcomes(d)}. Events (one law for X, M, N): {ev} (paper 21.3 / 24.4 / 21.5 %). Position MSE "
            f"{_span(_t2_ratios(d))} x Table 2; transformed velocity-estimate MSE {_span(t3)} x Table 3. The plant "
            f"is not the paper's (a REMUS 100), so the tables are not expected to match.")


def _finding_norm(rows):
    f, d = _rows_of(rows, "norm=frobenius"), _rows_of(rows, "default")
    return (f"The norm decides the verdict: with the Frobenius norm (||R||^2 = 6 at level attitude, Omega -> 0.031 "
            f"instead of 0.051): {_outcomes(f)}; with the spectral norm: {_outcomes(d)}.")


def _mse_factors(rows, base_label, label):
    """ours(label) / ours(base_label) of every Table 2 MSE where both rows completed (same setup and plant)."""
    out = []
    for a in _rows_of(rows, base_label):
        for b in _rows_of(rows, label):
            if (a["setup"], a["plant"]) == (b["setup"], b["plant"]) and a["status"] == b["status"] == "ok":
                out += [b["metrics"][k] / a["metrics"][k] for k in a["metrics"]
                        if k.startswith("Table 2") and a["metrics"][k] and b["metrics"].get(k) is not None]
    return out


def _finding_varpi(rows):
    off, former = _rows_of(rows, "varpi=off"), _rows_of(rows, _FORMER)
    f = _mse_factors(rows, "default", "varpi=off")
    return (f"Under the spectral norm, leaving varpi out multiplies the position MSE by {_span(f)} "
            f"({_outcomes(off)}). The former tuned variants (Frobenius, varpi off, Gamma(0) = 0): {_outcomes(former)}, "
            f"position MSE {_span(_t2_ratios(former))} x Table 2, against "
            f"{_span(_t2_ratios(_rows_of(rows, 'default')))} x under the default readings: varpi off only compensated the Frobenius reading; the variants are "
            f"retired (--set scheme_params.coupling=false runs them).")


def _finding_nn_init(rows):
    g = _rows_of(rows, "nn_init=gamma0")
    d = [r for r in _rows_of(rows, "default") if r["setup"] in {x["setup"] for x in g}]
    return (f"Gamma(0) = 0 starts the networks at Phi_hat(0) = delta Omega Theta chi1_tilde(0): NN output at t = 0 "
            f"{_span(r['metrics'].get('NN output t=0') for r in g)} and a first surge input of "
            f"{_span(r['metrics'].get('first X') for r in g)} N, against "
            f"{_span(r['metrics'].get('first X') for r in d)} N from Phi_hat(0) = 0 (the initial observer error chi1_tilde(0) = beta(0), not the initial velocity, "
            f"makes the large first input). Tracking is unchanged: position MSE x "
            f"{_span(_mse_factors(rows, 'default', 'nn_init=gamma0'))} of Phi_hat(0) = 0's.")


def _finding_step(rows):
    s10 = _rows_of(rows, _STEP10)
    d = [r for r in _rows_of(rows, "default") if r["setup"] == "uuv-s1"]
    f = _mse_factors(rows, "default", _STEP10)
    return (f"Plant step: replaying uuv-s1's first 3 s of closed-loop inputs (rates to ~12 rad/s), the former 10 ms "
            f"MuJoCo step lands 0.86 m from the twin at 0.2 ms, the default {SCENARIO_PLANT.timestep * 1e3:g} ms "
            f"step 4.7 cm (second order; the twin's RK4 2 mm and 0.02 mm). The closed loop absorbs most of it: at "
            f"10 ms uuv-s1 gives {_outcomes(s10)}, events {_span(r['metrics'].get('events X %') for r in s10)} % "
            f"against {_span(r['metrics'].get('events X %') for r in d)} %, position MSE x {_span(f)} of the "
            f"default step's.")


def _table3_bound(name: str, norm: str, level: bool = False) -> float:
    """Lower bound on the steady surge-estimate MSE (transformed, Table 3 units) that Table 2 implies with varpi on.

    Quasi-static (8) with (6)'s first line: chi2_tilde_1 ~ (f_1 - varpi_1) Omega^2 L1 / (1 + lambda Omega^2 L1),
    lambda = L2 + ||R||^2/4, Omega -> L3/lambda. varpi_1 = (K_Omega^T Y1)_1 = (Q11 Y1_1 + Q21 Y1_2 + Q31 Y1_3)/Omega
    with Q = R1^T H R1, H_i = 2 rho_i/(rho_i^2 - gamma_i^2) >= 2/rho_inf (Q21 = Q31 = 0 for equal rho_inf) and
    Y1_1 = (R1^T Lambda)_1 - mu1, |Lambda| ~ 2 |gamma|/rho_inf: RMS(Y1_1) >= |mu1| - 2 RMS||gamma|| / rho_inf by
    Table 2. Unless the unknown dynamics f cancel varpi, RMS(chi2_tilde_1) >= that bound; lambda at the reference's
    steepest flight-path angle (the smallest bound), or at level attitude."""
    scn = _scenario(name)
    g, t2 = scn.scheme_params, scn.paper["table2_proposed"]
    rho_inf = max(g.rho_inf)
    y1 = abs(g.mu1) - 2.0 * math.sqrt(sum(t2.values())) / rho_inf
    ref = reference_function(scn.setup)
    gam = max(math.atan2(abs(r[5]), math.hypot(r[3], r[4]))
              for r in (ref(t).copy() for t in np.arange(10.0, 60.0, 0.1)))
    from mjtestbed.observers.uuv_nn_observer import rotation_norm2
    lam = g.L2 + 0.25 * rotation_norm2(0.0 if level else gam, norm == "spectral")
    om = g.L3 / lam
    gain = om**2 * g.L1 / (1.0 + lam * om**2 * g.L1)
    return ((2.0 / rho_inf) * max(y1, 0.0) / om * gain) ** 2


def _finding_tables(rows):
    s1 = _PAPER["uuv-s1"]["table3"]["chi2_1"]
    ours = [r["metrics"].get("Table 3 chi2_1") for r in _rows_of(rows, "default") if r["setup"] == "uuv-s1"]
    return (f"Tables 2 and 3 are mutually inconsistent: with varpi and L1 = 35, uuv-s1's Table 2 position errors imply "
            f"a steady surge-estimate MSE of at least {_table3_bound('uuv-s1', 'frobenius'):.2g} (Frobenius norm; "
            f"{_table3_bound('uuv-s1', 'frobenius', True):.2g} at level attitude) or "
            f"{_table3_bound('uuv-s1', 'spectral'):.2g} (spectral; {_table3_bound('uuv-s1', 'spectral', True):.2g}), "
            f"and Table 3 prints {s1:.3g}: the mu_1 = -0.1 "
            f"offset keeps Y1_1 near 0.1 whenever the position errors are as small as Table 2 says, and varpi = "
            f"W^T Y1 then pushes the surge estimate off (unless the unknown dynamics cancel it). Measured here "
            f"(default readings, uuv-s1): {_span(ours)}.")


def _speed_range(name: str) -> tuple[float, float]:
    ref = reference_function(_SETUPS[name])
    v = [float(np.linalg.norm(ref(t)[3:6])) for t in np.arange(0.0, 60.0, 0.01)]
    return min(v), max(v)


# REMUS 100 actuation (Prestero 2001 via the project's parameter sheet): propeller thrust at 1500 rpm, and the largest
# fin moment |M_uu_ds| u^2 delta_max at that speed (M_uu_ds = -6.15 kg/rad, fin limit 13.6 deg, u = 1.54 m/s)
REMUS_THRUST = 3.86                                          # N
REMUS_FIN_MOMENT = 6.15 * 1.54**2 * math.radians(13.6)     # N m (~3.5)


def _finding_remus(rows):
    speeds = ", ".join(f"{a:.1f}-{b:.1f} m/s ({n})" for n, (a, b) in ((n, _speed_range(n)) for n in SETUP_NAMES))
    ok = [r for r in _rows_of(rows, "default") if r["status"] == "ok"]
    x = [r["metrics"].get("steady rms X") for r in ok]
    mn = [r["metrics"].get(k) for r in ok for k in ("steady rms M", "steady rms N")]
    return (f"The paper's setups are infeasible for a REMUS 100 (the plant here, since the paper's vehicle [30] is "
            f"not identified and no plant parameter is printed): the references ask {speeds} and dives at 3 m/s to "
            f"180 m (uuv-s1, uuv-s2), against REMUS's 1.54 m/s at 1500 rpm and ~2.5 m/s at full rpm; the initial "
            f"rates are 4-5 rad/s. Even after t = 10 s the paper's scheme (default readings) asks an RMS surge force "
            f"of {_span(x)} N "
            f"({_span(v / REMUS_THRUST for v in x if v)} x the {REMUS_THRUST} N propeller thrust) and RMS moments "
            f"of {_span(mn)} N m ({_span(v / REMUS_FIN_MOMENT for v in mn if v)} x the ~{REMUS_FIN_MOMENT:.1f} N m "
            f"the fins give at 1.54 m/s).")


_FINDINGS = (
    Finding(_finding_default, (0, 1, 2)),
    Finding(_finding_norm, (0, 1, 2, 3, 4, 5)),
    Finding(_finding_varpi, (0, 1, 2, 6, 7, 8, 9, 10, 11)),
    Finding(_finding_nn_init, (0, 12)),
    Finding(_finding_step, (0, 16)),
    Finding(_finding_tables, (0,)),
    Finding(_finding_remus, (0, 1, 2, 13, 14, 15)),
    Finding("The paper's vehicle is not identified: its parameters are 'adopted from [30]' (Sec. 4) and none is "
            "printed, so no run here can be the paper's plant; Table 2/3 ratios measure the scheme on a REMUS 100.",
            ()),
)

_UNITS = {**{f"Table 2 gamma_{i + 1}": "m^2" for i in range(3)},          # position MSEs
          **{f"Table 3 chi2_{i + 1}": ("(m/s)^2", "(rad/s)^2")[i // 3] for i in range(6)},   # of Omega nu
          **{f"{q} {ch}": u for q in ("first", "steady rms") for ch, u in zip(INPUTS, ("N", "N m", "N m"))}}
register_reproduction(Reproduction(paper="uuv", citation=CITATION, rows=_ROWS, compare=_compare, findings=_FINDINGS,
                                   units=_UNITS))

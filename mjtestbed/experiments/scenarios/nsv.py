"""NSV scenarios `nsv-nominal`, `nsv-perturbed` (+ tuned variants): attitude tracking at Mach 15 / 110 kft.

The NSV paper has no simulation section (reference/nsv_parameters.md §9), so the scenarios are built from the
code-level scenarios of reference §7 and labelled as such; every number cites its source or says "assumed".
Reference layout (9,): filtered commands [alpha_c, beta_c, mu_c] (rad), their derivatives (rad/s), raw commands (rad).
Commands are piecewise linear (knots in deg) passed through a first-order filter of time constant tau (ZYK: ~0.4 s),
evaluated in closed form so that reference(t) is a pure function of time. Also the vehicle's record, the readings
(holes) and the reproduction plan.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

import numpy as np

from mjtestbed.controllers.nsv_kernels import scheme_step
from mjtestbed.controllers.nsv_tsm import SCHEMES, NSVGains, NSVTerminalSliding
from mjtestbed.errors import ConfigError, check_finite, check_positive
from mjtestbed.experiments import lean
from mjtestbed.experiments.scenarios import nsv_kernels as K
from mjtestbed.experiments.readings import (Finding, Hole, Reading, Reproduction, ReproRow, register_hole,
                                            register_reproduction)
from mjtestbed.experiments.scenario import Scenario, rng, world_draws
from mjtestbed.experiments.sensors import Channel, GYRO, SensorSet, gyro, measured_by, register_sensor_set
from mjtestbed.experiments.requirements import Requirement, within_limits
from mjtestbed.experiments.standard import StandardSignal
from mjtestbed.experiments.vehicle import (Actuated, Analysis, Assumed, Bound, Case, Channels, Claim, EnvSpec,
                                           Interface, TellingAxis, Vehicle, VehicleFigure, register_scenario,
                                           register_vehicle)
from mjtestbed.experiments.view import RunInfo, Sample, VehicleView
from mjtestbed.models.actuators import ActuatorParams
from mjtestbed.models.base import substeps
from mjtestbed.models import nsv_kernels
from mjtestbed.models.nsv import (DEG, DISTURBANCE_NAMES, DISTURBANCE_UNITS, INPUT_NAMES, STATE_NAMES, STATE_UNITS,
                                  NSVModel, NSVParams, NSVPlant, attitude_quat)
from mjtestbed.models.turbulence import GustParams, WindParams, realise
from mjtestbed.observers.fuzzy_ado import lemma1_time

REFERENCE_NAMES = ("alpha_c", "beta_c", "mu_c", "alpha_c_dot", "beta_c_dot", "mu_c_dot", "alpha_cmd", "beta_cmd",
                   "mu_cmd")
REFERENCE_UNITS = ("rad",) * 3 + ("rad/s",) * 3 + ("rad",) * 3
ANGLES = ("alpha", "beta", "mu")
RATES = ("p", "q", "r")
AXES = ("l", "m", "n")
_F3 = tuple[float, float, float]
_TF = tuple[float, ...]


@dataclass(frozen=True)
class NSVSetup:
    """Commands, initial state, disturbance moments and the metric neighbourhoods."""

    # alpha command knots: hold ~trim (2.59 deg for the default vehicle), ramp at ZYK's 2 deg/s up 1 deg, hold,
    # ramp down 1.5 deg, hold (ZYK LoadCommand.m shape; amplitudes assumed to stay inside the elevons' trim range)
    alpha_t: _TF = (0.0, 2.0, 2.5, 12.0, 12.75)
    alpha_deg: _TF = (2.6, 2.6, 3.6, 3.6, 2.1)
    beta_t: _TF = (0.0,)
    beta_deg: _TF = (0.0,)                       # beta_c = 0 (ZYK, CPP, coordinated flight)
    # bank manoeuvre: ramp at ZYK's 2 deg/s to 10 deg, hold, back to 0 (ZYK ramps mu to -14 deg, then +6 deg)
    mu_t: _TF = (0.0, 15.0, 20.0, 24.0, 29.0)
    mu_deg: _TF = (0.0, 0.0, 10.0, 10.0, 0.0)
    filter_tau: float = 0.4                      # s, first-order command filter (ZYK)
    # initial attitude (deg): alpha0 = 2 (ZYK, CPP), beta0 = 1 (CPP), mu0 = 2 (CPP); rates 0 (ZYK, CPP)
    initial_angles_deg: _F3 = (2.0, 1.0, 2.0)
    initial_rates: _F3 = (0.0, 0.0, 0.0)
    # external disturbance moments d(t) = amp sin(freq t + k pi/3) + bias H(t - bias_time), k = 0, 1, 2 (N m).
    # Form after ZYK's sin(t + k pi/3); amplitudes assumed (no NSV paper numbers exist, reference §9): ~10 % of
    # each axis' moment authority at the trim point.
    disturbance_amplitude: _F3 = (2e5, 3e5, 2e5)
    disturbance_frequency: float = 1.0           # rad/s (ZYK)
    disturbance_bias: _F3 = (1e5, 3e5, 2e5)
    disturbance_bias_time: float = 5.0           # s
    # metric neighbourhoods for "sliding variable reached" (assumed): |Pi_i| <= pi_tol, |S_i| <= s_tol
    pi_tol: float = 1e-3                         # rad
    s_tol: float = 1e-2                          # rad/s
    noise_std: _F3 | None = None                 # (angle rad, rate rad/s, unused) sensor noise; None: noise-free
    # wind in body axes [u, v, w] (m/s, z down); off by default (the paper has none). Dryden at the flight
    # altitude (high-altitude forms), convected at the flight speed.
    wind: WindParams = WindParams()

    def __post_init__(self):
        for ch in ANGLES:
            t, v = getattr(self, f"{ch}_t"), getattr(self, f"{ch}_deg")
            check_finite("setup", **{f"{ch}_t": t, f"{ch}_deg": v})
            if len(t) != len(v) or len(t) < 1:
                raise ConfigError(f"setup.{ch}_t/{ch}_deg: need equally many knots (>= 1), got {len(t)}, {len(v)}")
            if any(b <= a for a, b in zip(t, t[1:])) or t[0] < 0:
                raise ConfigError(f"setup.{ch}_t: knot times must be >= 0 and strictly increasing, got {t}")
        if not all(-1.0 <= a <= 12.0 for a in self.alpha_deg):
            raise ConfigError(f"setup.alpha_deg: commands must stay in the fits' range -1..12 deg, got "
                              f"{self.alpha_deg}")
        check_positive("setup", filter_tau=self.filter_tau, pi_tol=self.pi_tol, s_tol=self.s_tol,
                       disturbance_frequency=self.disturbance_frequency)
        check_finite("setup", initial_angles_deg=self.initial_angles_deg, initial_rates=self.initial_rates,
                     disturbance_amplitude=self.disturbance_amplitude, disturbance_bias=self.disturbance_bias,
                     disturbance_bias_time=self.disturbance_bias_time)
        if not -1.0 <= self.initial_angles_deg[0] <= 12.0:
            raise ConfigError(f"setup.initial_angles_deg: alpha0 must lie in -1..12 deg, got "
                              f"{self.initial_angles_deg[0]}")
        if self.noise_std is not None and min(self.noise_std) < 0:
            raise ConfigError(f"setup.noise_std: must be non-negative, got {self.noise_std}")


class FilteredCommand:
    """Piecewise-linear command (knots t_k, values v_k, held outside) through 1/(tau s + 1), in closed form.

    With r(t) = v_0 + sum_k s_k (t - t_k)_+ (s_k: slope changes), the filter started at rest on v_0 gives
    y = v_0 + sum_k s_k (t' - tau (1 - e^(-t'/tau))), y_dot = sum_k s_k (1 - e^(-t'/tau)), t' = (t - t_k)_+.
    """

    def __init__(self, times, values, tau: float):
        t = np.asarray(times, dtype=float)
        v = np.asarray(values, dtype=float)
        slopes = np.diff(v) / np.diff(t) if len(t) > 1 else np.zeros(0)
        seg = np.concatenate([[0.0], slopes, [0.0]])
        self.t_k = t
        self.ds = np.diff(seg)                 # slope change at each knot
        self.v0 = float(v[0])
        self.tau = tau
        self.times, self.values = t, v

    def raw(self, t: float) -> float:
        return float(np.interp(t, self.times, self.values))

    def __call__(self, t: float) -> tuple[float, float]:
        y, yd, _ = K.filtered(float(t), self.v0, self.t_k, self.ds, float(self.tau))
        return y, yd


def _reference_params(setup: NSVSetup):
    """(v0 (3,), knots (3, K), slope changes (3, K) padded with 0, tau (float)) for nsv_kernels.reference."""
    cmds = [FilteredCommand(getattr(setup, f"{c}_t"), np.asarray(getattr(setup, f"{c}_deg")) * DEG,
                            setup.filter_tau) for c in ANGLES]
    width = max(len(c.t_k) for c in cmds)
    tk, ds = np.full((3, width), np.inf), np.zeros((3, width))
    for i, c in enumerate(cmds):
        tk[i, :len(c.t_k)], ds[i, :len(c.ds)] = c.t_k, c.ds
    return np.array([c.v0 for c in cmds]), tk, ds, float(setup.filter_tau)


def _disturbance_params(setup: NSVSetup):
    """(amp (3,), bias (3,), freq, bias_time) for nsv_kernels.disturbance."""
    return (np.asarray(setup.disturbance_amplitude, dtype=float), np.asarray(setup.disturbance_bias, dtype=float),
            float(setup.disturbance_frequency), float(setup.disturbance_bias_time))


def _reference(setup: NSVSetup):
    """reference(t) -> (9,): filtered commands, their derivatives and the raw commands (closed form,
    nsv_kernels.reference); returns an internal buffer."""
    par = _reference_params(setup)
    out = np.zeros(9)

    def reference(t: float) -> np.ndarray:
        K.reference(float(t), *par, out)
        return out

    return reference


def _disturbance(setup: NSVSetup):
    par = _disturbance_params(setup)
    buf = np.zeros(3)

    def disturbance(t: float) -> np.ndarray:
        K.disturbance(float(t), *par, buf)
        return buf

    return disturbance


# --- analysis ---------------------------------------------------------------------------------------------------
def true_lumped(ts: dict, scn: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Ground truth of the lumped disturbances the two observers estimate, per tick (n, 3) each:
    slow: Omega_dot_true - f_s,nom - g_s omega, fast: omega_dot_true - f_f,nom - I_nom^-1 M_applied, with the true
    derivative from the plant's model (true parameters) at the recorded state, input and disturbance, and the
    nominal terms from the nominal model at the applied input."""
    true_m = NSVModel(scn.plant_params)
    nom = NSVModel(scn.nominal)
    x, u, d, t = ts["x"], ts["u"], ts["d"], ts["t"]
    n = len(t)
    slow, fast = np.zeros((n, 3)), np.zeros((n, 3))
    fs, ff, tmp, known = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
    zero = np.zeros(3)
    m_app = ts["sig/M_applied"]
    for k in range(n):
        xd = true_m.derivative(t[k], x[k], u[k], d[k])
        fm = nom.forces_moments(x[k], u[k])
        nom.f_slow(x[k], fm[1], fm[2], fs)
        nsv_kernels.kinematics(x[k], 0.0, 0.0, 0.0, known)
        slow[k] = xd[:3] - fs - known
        m0 = nom.forces_moments(x[k], zero)[3:6]
        nom.f_fast_inertial(x[k, 3:], ff)
        ff += nom.moment_accel(m0, tmp)
        fast[k] = xd[3:] - ff - nom.moment_accel(m_app[k], tmp)
    return slow, fast


def _reach_time(t: np.ndarray, v: np.ndarray, tol: float) -> float | None:
    """First time |v| <= tol (None if never)."""
    idx = np.flatnonzero(np.abs(v) <= tol)
    return float(t[idx[0]]) if idx.size else None


# The standard signal: what a scheme estimates of the disturbance moments the plant is driven by, in their layout and
# units; the paper's schemes give I_nom d_hat_f (the fast ADO's estimate in moment form, NP (14)).
SIGNALS = (StandardSignal(
    "d_hat", tuple(f"d/{n}" for n in DISTURBANCE_NAMES), DISTURBANCE_UNITS,
    "the plant's disturbance layout (d_l, d_m, d_n): external moments about the c.g. in body axes",
    "the disturbance moment per body axis"),)


def _analysis(scn: Scenario) -> Analysis:
    setup: NSVSetup = scn.setup
    gains: NSVGains = scn.scheme_params
    cache: dict = {}

    def lumped(ts):
        key = id(ts["x"])
        if cache.get("key") != key:
            cache["key"], cache["val"] = key, true_lumped(ts, scn)
        return cache["val"]

    def tracking(ts):
        x, r = ts["x"], ts["r"]
        return {ch: (x[:, i], r[:, i]) for i, ch in enumerate(ANGLES)}

    def estimation(ts):
        slow, fast = lumped(ts)
        out = {f"Delta_s_{ch}": (ts["sig/d_hat_s"][:, i], slow[:, i]) for i, ch in enumerate(ANGLES)}
        out.update({f"Delta_f_{ch}": (ts["sig/d_hat_f"][:, i], fast[:, i]) for i, ch in enumerate(RATES)})
        # Moment form: I_nom d_f (N m) against the external disturbance moment alone (equal to the lumped term only
        # for the nominal plant and up to the allocation's linearisation).
        out.update({f"moment_{ax}": (ts["sig/d_hat"][:, i], ts["d"][:, i]) for i, ax in enumerate(AXES)})
        return out

    def events(ts):
        return {}

    def extra(ts, scn_):
        t = ts["t"]
        pi, s_f = ts["sig/Pi"], ts["sig/S"]
        u, sat = ts["u"], ts["sig/saturated"]
        dt = scn_.dt
        t_r = [lemma1_time(abs(float(pi[0, i])), gains.zeta1, gains.zeta2, gains.tau1, gains.delta1)
               for i in range(3)]
        t_r_fast = [lemma1_time(abs(float(s_f[0, i])), gains.j1, gains.j2, gains.tau1, gains.delta1)
                    for i in range(3)]
        slow, fast = lumped(ts)
        after = t >= scn_.transient
        est_rmse = {}
        for i, ch in enumerate(RATES):
            e = ts["sig/d_hat_f"][after, i] - fast[after, i]
            est_rmse[f"Delta_f_{ch}"] = float(np.sqrt(np.mean(e**2))) if e.size else None
        for i, ch in enumerate(ANGLES):
            e = ts["sig/d_hat_s"][after, i] - slow[after, i]
            est_rmse[f"Delta_s_{ch}"] = float(np.sqrt(np.mean(e**2))) if e.size else None
        err = ts["x"][:, :3] - ts["r"][:, :3]
        return {
            "sliding": {
                "Pi0": pi[0].tolist(), "t_r_bound_slow_s": t_r,
                "t_reach_slow_s": [_reach_time(t, pi[:, i], setup.pi_tol) for i in range(3)],
                "max_abs_Pi_after_transient": np.max(np.abs(pi[after]), axis=0).tolist() if after.any() else None,
                "S0": s_f[0].tolist(), "t_r_bound_fast_s": t_r_fast,
                "t_reach_fast_s": [_reach_time(t, s_f[:, i], setup.s_tol) for i in range(3)],
                "max_abs_S_after_transient": np.max(np.abs(s_f[after]), axis=0).tolist() if after.any() else None,
                "pi_tol_rad": setup.pi_tol, "s_tol_rad_s": setup.s_tol,
            },
            "tracking_deg": {
                "rmse_after_transient": (np.sqrt(np.mean(err[after] ** 2, axis=0)) / DEG).tolist()
                if after.any() else None,
                "max_abs_after_transient": (np.max(np.abs(err[after]), axis=0) / DEG).tolist()
                if after.any() else None,
            },
            "estimation_rmse_after_transient": est_rmse,
            "surfaces": {
                "names": ["delta_a", "delta_e", "delta_r"],
                "rms_deg": (np.sqrt(np.mean(u**2, axis=0)) / DEG).tolist(),
                "max_abs_deg": (np.max(np.abs(u), axis=0) / DEG).tolist(),
                "mean_abs_rate_deg_s": (np.mean(np.abs(np.diff(u, axis=0)), axis=0) / dt / DEG).tolist()
                if len(u) > 1 else None,
                "time_in_saturation_s": (np.sum(sat, axis=0) * dt).tolist(),
                "fraction_in_saturation": np.mean(sat, axis=0).tolist(),
            },
            "fit_alpha_clamped": bool(np.any(ts["x"][:, 0] < -1.0 * DEG) or np.any(ts["x"][:, 0] > 12.0 * DEG)),
        }

    # commands and responses, errors, estimates against true disturbances, surfaces, sliding variables; each drawn
    # on its own (render.painters draws them side by side)
    plots = (VehicleFigure("nsv_attitude.png", _fig_attitude, 3, {}),
             VehicleFigure("nsv_errors.png", _fig_errors, 2, {}),
             VehicleFigure("nsv_estimates.png", lambda ts, scn_, plt: _fig_estimates(ts, scn_, plt, lumped(ts)), 6,
                           dict(top=0.85, wspace=1.1)),
             VehicleFigure("nsv_surfaces.png", _fig_surfaces, 1, dict(top=0.4)),
             VehicleFigure("nsv_sliding.png", _fig_sliding, 2, {}))

    units = {**{f"Delta_s_{ch}": "rad/s" for ch in ANGLES}, **{f"Delta_f_{ch}": "rad/s^2" for ch in RATES},
             **{f"moment_{ax}": "N m" for ax in AXES}}
    return Analysis(tracking, estimation, events, extra=extra, plots=plots, units=units)


def _tag(scn: Scenario) -> str:
    return scn.label


def _fig_attitude(ts: dict, scn: Scenario, plt):
    """Raw and filtered attitude commands and the responses."""
    t, x, r, tag = ts["t"], ts["x"], ts["r"], _tag(scn)
    fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for i, ch in enumerate(ANGLES):
        axs[i].plot(t, r[:, 6 + i] / DEG, "k:", lw=1, label="raw command")
        axs[i].plot(t, r[:, i] / DEG, "k--", lw=1, label="filtered command")
        axs[i].plot(t, x[:, i] / DEG, "C0", lw=1.2, label="response")
        axs[i].set_ylabel(f"{ch} [deg]")
    axs[0].legend(fontsize=8)
    fig.suptitle(f"commands and responses: {tag}")
    axs[-1].set_xlabel("t [s]")
    return fig


def _fig_errors(ts: dict, scn: Scenario, plt):
    """Attitude and rate tracking errors."""
    t, x, r, tag = ts["t"], ts["x"], ts["r"], _tag(scn)
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i, ch in enumerate(ANGLES):
        axs[0].plot(t, (x[:, i] - r[:, i]) / DEG, label=ch)
    axs[0].set_ylabel("attitude error [deg]")
    axs[0].legend(fontsize=8)
    wd = ts["sig/omega_d"]
    for i, ch in enumerate(RATES):
        axs[1].plot(t, (x[:, 3 + i] - wd[:, i]) / DEG, label=ch)
    axs[1].set_ylabel("rate error [deg/s]")
    axs[1].legend(fontsize=8)
    fig.suptitle(f"tracking errors: {tag}")
    axs[-1].set_xlabel("t [s]")
    return fig


def _fig_estimates(ts: dict, scn: Scenario, plt, lumped):
    """The slow- and fast-loop disturbance estimates against the true lumped terms (lumped: (slow, fast) (n, 3))."""
    t, tag = ts["t"], _tag(scn)
    slow, fast = lumped
    fig, axs = plt.subplots(3, 2, figsize=(8, 7), sharex=True)
    for i in range(3):
        axs[i, 0].plot(t, slow[:, i], "k", lw=1, label="true")
        axs[i, 0].plot(t, ts["sig/d_hat_s"][:, i], "C1--", lw=1, label="estimate")
        axs[i, 0].set_ylabel(f"Delta_s {ANGLES[i]} [rad/s]")
        axs[i, 1].plot(t, fast[:, i], "k", lw=1, label="true lumped")
        axs[i, 1].plot(t, ts["sig/d_hat_f"][:, i], "C1--", lw=1, label="estimate")
        axs[i, 1].plot(t, ts["d"][:, i] * (1.0 / NSVModel(scn.nominal).inertia[i, i]), "C2:", lw=1,
                       label="external only (d/I)")
        axs[i, 1].set_ylabel(f"Delta_f {RATES[i]} [rad/s^2]")
    axs[0, 0].legend(fontsize=8)
    axs[0, 1].legend(fontsize=8)
    axs[0, 0].set_title("slow-loop disturbance")
    axs[0, 1].set_title("fast-loop disturbance")
    for ax in axs[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"estimates against truth: {tag}", fontsize=10)
    return fig


def _fig_surfaces(ts: dict, scn: Scenario, plt):
    """Control-surface deflections and their limits."""
    t, u, tag = ts["t"], ts["u"], _tag(scn)
    fig, ax = plt.subplots(figsize=(8, 4))
    for i, n in enumerate(("delta_a (right elevon)", "delta_e (left elevon)", "delta_r (rudder)")):
        ax.plot(t, u[:, i] / DEG, label=n)
    lim = scn.scheme_params.delta_limit_deg
    ax.axhline(lim, color="k", lw=0.6, ls=":")
    ax.axhline(-lim, color="k", lw=0.6, ls=":")
    ax.set_ylabel("deflection [deg]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    ax.set_title(f"control surfaces: {tag}")
    return fig


def _fig_sliding(ts: dict, scn: Scenario, plt):
    """The sliding variables |Pi| and |S| against their tolerances."""
    t, tag = ts["t"], _tag(scn)
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i in range(3):
        axs[0].semilogy(t, np.abs(ts["sig/Pi"][:, i]) + 1e-12, label=f"|Pi_{ANGLES[i]}|")
        axs[1].semilogy(t, np.abs(ts["sig/S"][:, i]) + 1e-12, label=f"|S_{RATES[i]}|")
    axs[0].axhline(scn.setup.pi_tol, color="k", ls=":", lw=0.8)
    axs[1].axhline(scn.setup.s_tol, color="k", ls=":", lw=0.8)
    axs[0].legend(fontsize=8)
    axs[1].legend(fontsize=8)
    axs[0].set_ylabel("|Pi| [rad]")
    axs[1].set_ylabel("|S| [rad/s]")
    fig.suptitle(f"sliding variables: {tag}")
    axs[-1].set_xlabel("t [s]")
    return fig


# --- vehicle binding --------------------------------------------------------------------------------------------
class CompiledLoop(lean.CompiledLoop):
    """The runner's lean path for a scheme and plant with the NSV kernels (the kernel interface,
    experiments/lean.py): ticks run inside nsv_kernels.run_ticks (reference, scheme, disturbance, recording, guard,
    RK4, sensor per tick), on the objects' own buffers (their kernel_args)."""


    def __init__(self, scn: Scenario, case: Case, rec, y0: np.ndarray, noise: np.ndarray | None):
        setup, plant = scn.setup, case.plant
        self.y = np.array(y0, dtype=float)
        prog, pt = np.zeros(2, dtype=np.int64), np.array([plant.t])
        std = np.zeros(6) if case.noise_std is None else np.asarray(case.noise_std, dtype=float)
        args = (scn.dt, substeps(scn.dt, plant.params.timestep), plant.params.delta_limit_deg * DEG + 1e-12,
                np.asarray(plant.spec.envelope, dtype=float), std,
                np.zeros((0, 6)) if noise is None else noise, self.y, _reference_params(setup),
                _disturbance_params(setup), plant.kernel_args, lean.wind_or_none(plant.kernel_args[7]), pt,
                case.scheme.kernel_args,
                (rec.t, rec.x, rec.y, rec.u, rec.r, rec.d, rec.pose, rec.flat, rec.sig["saturated"]), prog)
        super().__init__(K.run_ticks, args, plant, prog, pt)

    @classmethod
    def offer(cls, scn: Scenario, case: Case, rec, y0, noise):
        """A compiled loop when the scheme and plant offer the kernel interface of the NSV scheme tick and RK4
        (lean.has_kernel; else None: the Python path)."""
        ok = (lean.has_kernel(case.scheme, scheme_step) and lean.has_kernel(case.plant, nsv_kernels.rk4_tick)
              and rec.flat is not None and rec.sig.keys() == case.scheme.signals().keys())
        return cls(scn, case, rec, y0, noise) if ok else None


def build(scn: Scenario) -> Case:
    setup: NSVSetup = scn.setup
    plant = NSVPlant(scn.plant_params)
    scheme = NSVTerminalSliding(scn.scheme_params, scn.dt, scn.nominal,
                                compensate=(scn.scheme == "fuzzy-ado-tsm"))
    x0 = np.concatenate([np.asarray(setup.initial_angles_deg) * DEG, setup.initial_rates])
    noise = None
    if setup.noise_std is not None and any(setup.noise_std[:2]):
        noise = np.array([setup.noise_std[0]] * 3 + [setup.noise_std[1]] * 3)
    return Case(plant, scheme, x0, _reference(setup), REFERENCE_NAMES, _disturbance(setup), DISTURBANCE_NAMES,
                noise, _analysis(scn), compiled=CompiledLoop.offer, reference_units=REFERENCE_UNITS,
                disturbance_units=DISTURBANCE_UNITS, world=_wind(scn, plant))


def _wind(scn: Scenario, plant: NSVPlant) -> dict:
    """Set the plant's body-axis wind when setup.wind is on: Dryden at plant_params.altitude (or
    setup.wind.height), convected at plant_params.velocity; the case's world signal 'wind' (m/s)."""
    w, p = scn.setup.wind, scn.plant_params
    if not w.on:
        return {}
    series, ticks = realise(w, scn.n_ticks, substeps(scn.dt, p.timestep), p.timestep, p.velocity,
                            p.altitude if w.height is None else w.height, rng(scn.seed, "wind"))
    plant.set_wind(series)
    return {"wind": (ticks, "m/s")}


# ------------------------------------------------------------------------------------------------ the record

def _input_limits(scn: Scenario) -> list[tuple[float, float]]:
    """Every surface within +/-delta_limit_deg (the plant's saturation)."""
    d = math.radians(scn.plant_params.delta_limit_deg)
    return [(-d, d)] * 3


def _view_command(s: Sample, info: RunInfo):
    """Commanded attitude (alpha_c, beta_c, mu_c) as a second ghost at the true position."""
    i = info.index("r", "alpha_c")
    if i is None:
        return None
    a, b, m = (float(v) for v in s.r[i:i + 3])
    q = attitude_quat(a, b, m, float(info.param("plant_params.gamma", 0.0)), float(info.param("plant_params.chi", 0.0)))
    return np.concatenate([s.pose[:3], q])


def _view_deflect(s: Sample, info: RunInfo):
    lim = math.radians(float(info.param("plant_params.delta_limit_deg", 20.0)))
    out = []
    for name in ("delta_a", "delta_e", "delta_r"):        # joints: elevon_right, elevon_left, rudder
        i = info.index("u", name)
        out.append(0.0 if i is None else min(max(float(s.u[i]), -lim), lim))
    return tuple(out)


def _view_caption(s: Sample, info: RunInfo, ref) -> str:
    parts = []
    for ang in ANGLES:
        i, j = info.index("r", f"{ang}_c"), info.index("x", ang)
        if i is not None and j is not None:
            parts.append(f"e_{ang} = {math.degrees(s.x[j] - s.r[i]):+6.2f} deg")
    return "  ".join(parts)


_VARIATIONS = (
    "plant_params.inertia_scale=same:uniform(0.7,1.3)",   # one factor: independent ones break I_xx + I_yy >= I_zz
    "plant_params.aero_scale=uniform(0.7,1.3)",
    "setup.disturbance_amplitude=scale(0.5,1.5)",
    "setup.initial_angles_deg=shift(-1,1)",
)

def _requirements(scn: Scenario) -> tuple[Requirement, ...]:
    """Theorems 2 and 4 (finite-time convergence of the sliding variables), then the practical requirements
    (Vehicle.requirements)."""
    from mjtestbed.experiments.limits import input_limits
    from mjtestbed.models.nsv import INPUT_NAMES

    s, T = scn.setup, scn.transient
    reached = " and ".join(f"|sig/Pi[{i}]| <= {s.pi_tol!r}" for i in range(3))
    fast = " and ".join(f"|sig/S[{i}]| <= {s.s_tol!r}" for i in range(3))
    peak = max(abs(v) for ch in ANGLES for v in getattr(s, f"{ch}_deg"))
    tol = 0.05 * peak * DEG
    err = " and ".join(f"|x/{a} - r/{a}_c| <= {tol!r}" for a in ANGLES)
    return (
        Requirement("theorem2_slow_surfaces_converge", f"always[{T!r},inf] ({reached})", "rad",
                    "Theorem 2 with the integral terminal sliding surface (28) and Lemma 1: the slow-loop sliding "
                    f"variables Pi reach zero in finite time; read as |Pi_i| <= setup.pi_tol = {s.pi_tol:g} rad "
                    f"(assumed neighbourhood) from the transient (scenario.transient = {T:g} s) on"),
        Requirement("theorem4_fast_surfaces_converge", f"always[{T!r},inf] ({fast})", "rad/s",
                    "Theorem 4 (the fast loop's surface S of (45), proof as Theorem 2): S reaches zero in finite "
                    f"time; read as |S_i| <= setup.s_tol = {s.s_tol:g} rad/s (assumed neighbourhood) from the "
                    f"transient (scenario.transient = {T:g} s) on"),
        Requirement("attitude_after_transient", f"always[{T!r},inf] ({err})", "rad",
                    f"assumed: alpha, beta, mu within 5 % of the largest commanded angle ({peak:g} deg, setup), "
                    f"{0.05 * peak:g} deg, after the transient (scenario.transient = {T:g} s)"),
    ) + within_limits(INPUT_NAMES, ("rad",) * 3, input_limits(scn),
                      "the plant's deflection saturation (plant_params.delta_limit_deg), or the scenario's "
                      "actuators")

# The space Theorems 2 and 4 assume: a bounded compound disturbance (17)-(19), Hypothesis 1, on a vehicle whose
# aerodynamics change severely; sized as the scenario's own (the paper prints no simulation): the ZYK disturbance
# moments (setup.disturbance_amplitude) and +/-30 % on mass and inertia (the perturbed scenarios').
CLAIM = Claim("nsv-perturbed-tuned", "theorem2_slow_surfaces_converge", (
    Assumed("plant_params.mass_scale", 0.7, 1.3, "Abstract, (17): severely changed parameters; +/-30 % assumed"),
    Assumed("plant_params.inertia_scale", 0.7, 1.3, "(17): Delta f_s, uncertain part; +/-30 % assumed"),
    Assumed("setup.disturbance_amplitude[0]", 0.0, 2e5, "Hypothesis 1, (18)-(19): bounded disturbance; ZYK: 2e5 N m"),
    Assumed("setup.disturbance_amplitude[1]", 0.0, 3e5, "Hypothesis 1, (18)-(19): bounded disturbance; ZYK: 3e5 N m"),
), source="Theorem 2: the slow-loop sliding variables reach zero in finite time")

_FRAME = ("attitude angles alpha (angle of attack), beta (sideslip), mu (bank about the velocity vector) in rad; "
          "body rates p, q, r in rad/s")
INTERFACE = Interface(
    states=Channels(STATE_NAMES, STATE_UNITS, _FRAME),
    outputs=Channels(STATE_NAMES, STATE_UNITS, _FRAME, "the full state, measured"),
    inputs=Channels(INPUT_NAMES, ("rad",) * 3, "right elevon, left elevon (trailing edge up positive), rudder "
                    "(trailing edge left positive), each within +/-delta_limit_deg"),
    references=Channels(REFERENCE_NAMES, REFERENCE_UNITS, "filtered attitude commands, their rates and the raw "
                        "commands"),
    disturbances=Channels(DISTURBANCE_NAMES, DISTURBANCE_UNITS, "external moments about the c.g., body axes"))

def _draws(scn: Scenario) -> tuple[str, ...]:
    """What a run draws from its seed: the angle and rate sensor noise (build) and the world's draws
    (scenario.world_draws), where there are any."""
    noise = scn.setup.noise_std
    return (("sensor noise",) if noise is not None and any(noise[:2]) else ()) + world_draws(scn)


VEHICLE = register_vehicle(Vehicle(
    name="nsv",
    build=build,
    scheme=NSVTerminalSliding,
    view=VehicleView(
        asset=("mjtestbed.render", "assets/nsv_puppet.xml"), arena="sky", camera="nsv/chase", scale=1.0,
        recentre=True, length=61.0, floor_z=-1500.0, deck_cell=800.0, extent=500.0,
        fixed_camera=((600.0, -1500.0, -100.0), (600.0, 0.0, 0.0)),
        command=_view_command, surfaces=("elevon_right", "elevon_left", "rudder"), deflect=_view_deflect,
        caption=_view_caption),
    papers=("nsv",),
    abbreviations={
        "ZYK": "the winged-cone HFV MATLAB simulation platform of Zhang Yaokun (HUST master's thesis)",
        "PYw": "a public Python 6-DOF 'Winged_cone' model (source repository not identified)",
        "WS": "Wang and Stengel (J. Guid. Control Dyn., 2000) longitudinal winged-cone model",
        "AER": "the Aerodrome winged-cone simulator (longitudinal)",
        "CPP": "a public C++ re-entry attitude sliding-mode project (source repository not identified)",
        "K05": "Keshmiri, Colgren, Mirmirani, Development of an Aerodynamic Database for a Generic Hypersonic Air "
               "Vehicle, AIAA 2005-6257",
        "TM-102610": "Shaughnessy et al., Hypersonic Vehicle Simulation Model: Winged-Cone Configuration, NASA "
                     "TM-102610, 1990",
        "US76": "U.S. Standard Atmosphere, 1976",
        "ADO": "adaptive disturbance observer", "TSM": "terminal sliding mode"},
    input_limits=_input_limits,
    bound=Bound("tracking.rmse_after_transient", (), 0.0175, "rad",
                "attitude RMSE after the transient within 1 deg on every angle (assumed)"),
    telling_axis=TellingAxis("nsv-perturbed-tuned", "plant_params.mass_scale=0.7:1.3:5",
                             "vehicle mass as a multiple of the controller's nominal mass (model error)"),
    # +/-30 % on inertia and aerodynamic coefficients (the plant's own scale factors: the controller keeps its
    # nominal model), disturbance moments, initial attitude offsets.
    variations={"nsv-nominal": _VARIATIONS, "nsv-perturbed": _VARIATIONS},
    # +/-20 deg (nsv_parameters.md §6: the fits' range), 200 deg/s (CPP d_delta_limit), first-order lag 0.018 s
    # (the dominant pole of ZYK's servo 1/(3e-5 s^2 + 0.02 s + 1), at 54.5 rad/s).
    actuators=Actuated("nsv-actuated", "nsv-perturbed-tuned", ActuatorParams(
        coordinates="direct", lower=(-20 * DEG,) * 3, upper=(20 * DEG,) * 3, rate=(200 * DEG,) * 3,
        time_constant=(0.018,) * 3,
        source="nsv_parameters.md §6: +/-20 deg, 200 deg/s (CPP), lag 0.018 s (ZYK servo's dominant pole)")),
    env=EnvSpec("mjtestbed/NSV-v0", "nsv-nominal", ((0, 0, math.radians(1.0)), (1, 1, math.radians(1.0)),
                                                    (2, 2, math.radians(1.0))), None,
                "alpha, beta, mu against alpha_c, beta_c, mu_c, scaled by 1 deg"),
    nominal=NSVParams,              # the schemes' model: the unperturbed vehicle at its flight condition
    interface=INTERFACE,
    requirements=_requirements,
    signals=SIGNALS,
    claim=CLAIM,
    draws=_draws,
    baseline="tsm",
))

_SOURCE = ("Built from reference/nsv_parameters.md (the NSV paper has no simulation section): vehicle TM-102610 gross "
           "set, K05 hypersonic fits, Mach 15 / 110 kft (WS/AER/PYw), US76; command shapes, filter tau = 0.4 s, "
           "ramp rate 2 deg/s and disturbance form sin(t + k pi/3) from ZYK; initial attitude from CPP/ZYK; "
           "dt = 0.01 s (PYw); amplitudes and gains assumed (docs/assumptions/nsv.md)")


@register_scenario("nsv-nominal")
def nsv_nominal() -> Scenario:
    return Scenario(
        name="nsv-nominal", vehicle="nsv",
        description="Alpha step-ramps and a 10 deg bank at Mach 15 / 110 kft, nominal plant, external disturbance "
                    "moments; fuzzy ADO + terminal sliding mode",
        source=_SOURCE, plants=("analytic",), schemes=SCHEMES, plant="analytic", scheme="fuzzy-ado-tsm",
        duration=30.0, dt=0.01, transient=5.0, seed=0,
        plant_params=NSVParams(), scheme_params=NSVGains(), setup=NSVSetup(), nominal=NSVParams(),
        paper={"note": "the paper reports no numerical results"},
    )


# Sensor set "fads-imu" (100 Hz control loop). Assumed figures: angle of attack and sideslip from a flush air-data
# system at 50 Hz, 0.1 deg noise, 20 ms lag, 0.01 deg resolution; bank angle from the inertial attitude at 100 Hz, 1 mrad
# noise, its error walking with the gyro's angle random walk; body rates from the gyro (sensors.GYRO) at 100 Hz.
_FADS = dict(rate=50.0, density=math.radians(0.1) / math.sqrt(50.0), delay=0.02, quantum=math.radians(0.01),
             source="assumed: a flush air-data system")
register_sensor_set("nsv", SensorSet(
    "fads-imu", "flush air data (alpha, beta), inertial bank angle, gyro rates",
    {"alpha": Channel(**_FADS), "beta": Channel(**_FADS),
     "mu": Channel(rate=100.0, density=1e-3 / 10.0, walk=GYRO.density,
                   source="assumed: inertial attitude; walk: the ADIS16448 gyro's angle random walk (RotorS)"),
     **{a: gyro(100.0, sg) for a, sg in (("p", 1.0), ("q", -1.0), ("r", 1.0))}}))


@register_scenario("nsv-nominal-sensors")
def nsv_nominal_sensors() -> Scenario:
    base = nsv_nominal()
    return measured_by(base, "nsv-nominal-sensors", "fads-imu", "flush air data and an IMU",
                       "assumed, gyro from the RotorS ADIS16448 model")


@register_scenario("nsv-gusts")
def nsv_gusts() -> Scenario:
    """nsv-nominal in turbulence and a gust (mjtestbed's, not the paper's): MIL-F-8785C high-altitude Dryden at
    the probability of exceedance 1e-6 (sigma = 7.2 ft/s, its 80 000 ft value, held above) on all three axes and a
    40 m/s 1 - cos gust, lateral and upward, over 2 s at 8 s (beta and alpha change by about 0.5 deg)."""
    base = nsv_nominal()
    wind = WindParams(exceedance=1e-6, gust=GustParams(amplitude=(0.0, 40.0, -40.0), start=8.0, length=2.0,
                                                       shape="bump"))
    return replace(base, name="nsv-gusts",
                   description=base.description + "; in high-altitude Dryden turbulence and a 40 m/s gust at 8 s",
                   source=base.source + "; wind assumed by mjtestbed (MIL-F-8785C)",
                   setup=replace(base.setup, wind=wind))


# Perturbed corner (ZYK pull-bias H_L = 0.3 on m, J, C_L, C_D, C_Y, C_l, C_m, C_n; density left nominal, assumed)
# plus ZYK's time-varying multiplicative disturbance 0.2 sin(t + k pi/3) on the six coefficients.
PERTURBED = dict(inertia_scale=(1.3, 1.3, 1.3), mass_scale=1.3, aero_scale=(0.7, 1.3, 1.3, 0.7, 1.3, 0.7),
                 aero_sin_amplitude=0.2)


@register_scenario("nsv-perturbed")
def nsv_perturbed() -> Scenario:
    base = nsv_nominal()
    return replace(
        base, name="nsv-perturbed",
        description="As nsv-nominal with +/-30 % perturbation of mass, inertia and the six aerodynamic coefficients "
                    "and a 20 % time-varying coefficient disturbance (ZYK)",
        plant_params=replace(base.plant_params, **PERTURBED),
    )


@register_scenario("nsv-perturbed-tuned")
def nsv_perturbed_tuned() -> Scenario:
    """Tuned variant (mjtestbed's, not the paper's): as nsv-perturbed with conditional integration (both surface
    integrals frozen while any surface saturates; reading anti_windup=on). With the paper's laws as written the
    integral surfaces (28) and its fast-loop twin wind up while the rudder saturates (beta0 = 1 deg needs ~22 deg of
    it at t = 0) and the run diverges (both schemes). The variant survives on a knife edge: with 1 % smaller
    disturbance moments tsm diverges (docs/assumptions/nsv.md, findings)."""
    base = nsv_perturbed()
    return replace(
        base, name="nsv-perturbed-tuned",
        description=base.description + "; tuned: anti-windup (conditional integration) of the surface integrals",
        source=base.source + "; tuned by mjtestbed: scheme_params.anti_windup = true",
        scheme_params=replace(base.scheme_params, anti_windup=True),
    )


def rudder_to_hold_deg(params: NSVParams, beta0_deg: float, t: float = 0.0) -> float:
    """Rudder deflection (deg) that cancels the yaw moment of a sideslip beta0 at the nominal trim (alpha*, both
    elevons at delta*), zero rates, time t (the coefficient factor 1 + A sin(t + k pi/3) of a perturbed plant):
    a one-axis estimate -N(delta_r = 0) / (dN/d delta_r), the rudder's fits being linear in delta_r near 0."""
    alpha, dtrim = NSVModel(params.nominal()).trim()
    m = NSVModel(params)
    x = np.array([alpha, beta0_deg * DEG, 0.0, 0.0, 0.0, 0.0])
    n0 = float(m.forces_moments(x, np.array([dtrim, dtrim, 0.0]), t)[5])
    n1 = float(m.forces_moments(x, np.array([dtrim, dtrim, 1e-4]), t)[5])
    return -n0 / (n1 - n0) * 1e-4 / DEG


# --- readings and the reproduction plan ---------------------------------------------------------------------------
_FAST_LAW = 'u = g^-1(omega)[-f(omega) - theta^T xi - theta_theta - theta_eps + omega_d_dot - b1 omega_e] (45)'
register_hole(Hole(
    paper="nsv", name="eq45",
    question="Fast-loop control law (45): exactly as printed, or completed as the fast-loop twin of (35)?",
    readings=(
        Reading("completed", {"scheme_params.fast_law": "completed", "scheme_params.fast_integral": True},
                "eq. (45) and its where-clause; eqs. (28), (35)",
                '"b1, b2, j1, j2 > 0 are the designed const. The proving process is similar to Theorem 2."',
                "The where-clause names b2, j1, j2 and delta1 > tau1, which the printed line never uses, and the "
                "proof follows Theorem 2, whose law (35) acts on the integral terminal surface (28): the printed line "
                "is truncated. Completed as (35)'s fast twin, S = omega_e + int(b1 omega_e + b2 sig(omega_e)^e): "
                "(45) gains -b2 sig(omega_e)^e - j1 S - j2 sig(S)^(tau1/delta1), and j1 S brings integral action "
                "-j1 int(b1 omega_e + b2 sig(omega_e)^e)."),
        Reading("printed", {"scheme_params.fast_law": "printed"}, "eq. (45)", _FAST_LAW,
                "The law exactly as printed, no term added: a proportional rate loop (-b1 omega_e) with the "
                "observer's compensation; no sliding surface in the fast loop."),
    ),
    default="completed",
    decided_by="text: b2, j1, j2, delta1 > tau1 and 'similar to Theorem 2' are meaningful only in a completed law, "
               "and the paper names terminal sliding mode as the main law acting on both loops. The paper's claim "
               "(the observers improve tracking) does not separate the readings: with the printed law it holds on "
               "the nominal plant and on the unsaturated perturbed plant but fails on the anti-windup variant "
               "(fuzzy-ado-tsm diverges, tsm survives); with the completed law it fails on the nominal plant (no "
               "gain) and holds on the perturbed plant.",
))
register_hole(Hole(
    paper="nsv", name="exponent",
    question="Exponent on omega_e in the completed fast law: q1/p1 (as in (28)) or tau/delta?",
    readings=(
        Reading("q1/p1", {"scheme_params.fast_exponent": "q1/p1"}, "eq. (28)",
                '"Pi = Omega_e + int_0^t (c1 Omega_e + c2 Omega_e^(q1/p1)) dtau = 0"',
                "The completion copies (28)/(35), where the tracking error's own power is q1/p1."),
        Reading("tau/delta", {"scheme_params.fast_exponent": "tau/delta"}, "eq. (45), where-clause",
                '"where delta > tau > 0, delta1 > tau1 > 0 and it is positive odd"',
                "The where-clause of (45) names tau/delta and tau1/delta1, not q1/p1, so the fast surface may use "
                "tau/delta on omega_e."),
    ),
    default="q1/p1",
    decided_by="equally supported (the where-clause's delta > tau is needed anyway by (42)-(43), which (45) "
               "subtracts); every verdict is the same under both readings (measured), so the twin of (28) is kept.",
))
register_hole(Hole(
    paper="nsv", name="anti_windup",
    question="Do the surface integrals of (28) and of the fast surface keep integrating while a control surface "
             "saturates?",
    readings=(
        Reading("off", {"scheme_params.anti_windup": False}, "eqs. (28), (35), (45)",
                '"Pi = Omega_e + int_0^t (c1 Omega_e + c2 Omega_e^(q1/p1)) dtau"',
                "The paper integrates unconditionally; its model has no actuator limit."),
        Reading("on", {"scheme_params.anti_windup": True, "scheme_params.anti_windup_loops": "both"},
                "(none: the paper has no saturation)", '"M_C(t) present control moment" (no limit stated)',
                "Conditional integration, both loops' integrals frozen while any surface is at the +/-20 deg stop "
                "of the reference data: an mjtestbed extension for the limit the paper leaves out."),
    ),
    default="off",
    decided_by="text: the paper's surfaces integrate unconditionally and it never mentions saturation.",
))

_ANGLE_DEG = ("alpha", "beta", "mu")


def _compare(metrics: dict, scn: Scenario) -> tuple[dict, dict]:
    """Ours: tracking RMSE after the transient (deg) and the rudder's use; the paper prints no figures (its claims
    are in words and are checked by the findings' comparisons between rows)."""
    rmse = (metrics.get("tracking") or {}).get("rmse_after_transient") or {}
    surf = (metrics.get("extra") or {}).get("surfaces") or {}
    ours = {f"RMSE {ch} (deg)": (rmse[ch] / DEG if rmse.get(ch) is not None else None) for ch in _ANGLE_DEG}
    if surf:
        ours["max |rudder| (deg)"] = surf["max_abs_deg"][2]
        ours["rudder saturated (s)"] = surf["time_in_saturation_s"][2]
    return ours, {}


def _row_rmse(row: dict) -> list | None:
    """Tracking RMSE (deg, alpha/beta/mu) of a finished row, from compare's keys or the metrics' tracking."""
    m = row.get("metrics") or {}
    if "RMSE alpha (deg)" in m:
        vals = [m.get(f"RMSE {ch} (deg)") for ch in _ANGLE_DEG]
    else:
        rm = (m.get("tracking") or {}).get("rmse_after_transient") or {}
        vals = [rm[ch] / DEG if rm.get(ch) is not None else None for ch in _ANGLE_DEG]
    return None if row.get("status") != "ok" or any(v is None for v in vals) else vals


def _outcome(row: dict) -> str:
    """'ok' or 'diverged at T s'."""
    if row.get("status") == "ok":
        return "ok"
    hit = re.search(r"t=([0-9.]+)", row.get("reason") or "")
    return f"diverged at {float(hit.group(1)):.2f} s" if hit else "diverged"


def _ratio(rows: list, i: int, j: int) -> str:
    """RMSE of row j over row i (tsm / fuzzy-ado-tsm when i, j are such a pair) per angle, as 'a / b / c x'."""
    a, b = _row_rmse(rows[i]), _row_rmse(rows[j])
    if a is None or b is None:
        return f"n/a ({_outcome(rows[i])}, {_outcome(rows[j])})"
    return " / ".join(f"{y / x:.2g}" if x > 0 else "inf" for x, y in zip(a, b)) + "x"


def _rmse_text(row: dict) -> str:
    v = _row_rmse(row)
    return _outcome(row) if v is None else "RMSE " + " / ".join(f"{x:.2g}" for x in v) + " deg"


def _plan_rows() -> tuple[list[ReproRow], dict[str, tuple[int, ...]]]:
    """The rows (each setup for fuzzy-ado-tsm, then tsm) and {key: row indices} for the findings."""
    rows: list[ReproRow] = []
    idx: dict[str, tuple[int, ...]] = {}

    def pair(key, setup, readings=None, overrides=(), label=None, schemes=SCHEMES):
        start = len(rows)
        for s in schemes:
            rows.append(ReproRow(setup, dict(readings or {}), overrides=tuple(overrides), scheme=s, label=label))
        idx[key] = tuple(range(start, len(rows)))

    tuned = {"anti_windup": "on"}
    pair("nominal", "nsv-nominal")
    pair("nominal-printed", "nsv-nominal", {"eq45": "printed"})
    pair("nominal-tau", "nsv-nominal", {"exponent": "tau/delta"})
    pair("nominal-no-int", "nsv-nominal", overrides=["scheme_params.fast_integral=false"],
         label="completed (45) without the fast integral")
    pair("perturbed", "nsv-perturbed")
    pair("perturbed-printed", "nsv-perturbed", {"eq45": "printed"})
    pair("tuned", "nsv-perturbed-tuned", tuned)
    pair("tuned-printed", "nsv-perturbed-tuned", {**tuned, "eq45": "printed"})
    pair("tuned-tau", "nsv-perturbed-tuned", {**tuned, "exponent": "tau/delta"})
    for loop in ("slow", "fast"):
        pair(f"tuned-printed-comp-{loop}", "nsv-perturbed-tuned", {**tuned, "eq45": "printed"},
             [f"scheme_params.compensation={loop}"], f"anti_windup=on, eq45=printed, only the {loop} estimate fed back",
             schemes=("fuzzy-ado-tsm",))
    for b0 in (0.25, 0.5):
        pair(f"beta0-{b0}", "nsv-perturbed", overrides=[f"setup.initial_angles_deg=2,{b0},2"],
             label=f"beta0 = {b0} deg")
    for loop in ("slow", "fast"):
        pair(f"freeze-{loop}", "nsv-perturbed", tuned, [f"scheme_params.anti_windup_loops={loop}"],
             f"anti-windup on the {loop} loop's integral only")
    dist = NSVSetup()
    pair("tuned-0.99", "nsv-perturbed-tuned", tuned,
         [f"setup.disturbance_amplitude={','.join(str(0.99 * a) for a in dist.disturbance_amplitude)}",
          f"setup.disturbance_bias={','.join(str(0.99 * b) for b in dist.disturbance_bias)}"],
         "anti_windup=on, disturbance moments x 0.99")
    pair("no-offset-printed", "nsv-perturbed", {"eq45": "printed"}, ["setup.initial_angles_deg=2,0,0"],
         "eq45=printed, beta0 = mu0 = 0")
    pair("no-offset", "nsv-perturbed", overrides=["setup.initial_angles_deg=2,0,0"], label="beta0 = mu0 = 0")
    return rows, idx


def _findings(idx: dict[str, tuple[int, ...]]) -> tuple[Finding, ...]:
    def r(key):            # tsm / fuzzy-ado-tsm RMSE ratios of a pair
        return lambda rows: _ratio(rows, *idx[key])

    def out(key, k=0):
        return lambda rows: _outcome(rows[idx[key][k]])

    def claim(text, **parts):
        return lambda rows: text.format(**{k: f(rows) for k, f in parts.items()})

    per = replace(NSVParams(), **PERTURBED)

    def rudder(params):        # evaluated when the report is written, not on import (it trims the model)
        return lambda rows: f"{abs(rudder_to_hold_deg(params, 1.0)):.1f}"
    f = Finding
    return (
        f(claim("(45) as printed (a proportional rate loop): the observers cut the nominal plant's tracking RMSE "
                "(tsm / fuzzy-ado-tsm, alpha / beta / mu) {p}; with the completed law {c}: the observers add "
                "nothing. The completion adds -b2 sig(omega_e)^(q1/p1) - j1 S - j2 sig(S)^(tau1/delta1); with S "
                "stripped of its integral the observers' gain returns ({n}), so the integral action "
                "-j1 int(b1 omega_e + b2 sig(omega_e)^(q1/p1)) is what makes them redundant on the nominal plant.",
                p=r("nominal-printed"), c=r("nominal"), n=r("nominal-no-int")),
          idx["nominal-printed"] + idx["nominal"] + idx["nominal-no-int"]),
        f(claim("Anti-windup variant with (45) as printed: fuzzy-ado-tsm {f}, tsm {t}. Cause: the fast observer's "
                "compensation; fed back alone it {fast}, while the slow estimate alone {slow}.",
                f=out("tuned-printed"), t=lambda rows: _rmse_text(rows[idx["tuned-printed"][1]]),
                fast=out("tuned-printed-comp-fast"),
                slow=lambda rows: _rmse_text(rows[idx["tuned-printed-comp-slow"][0]])),
          idx["tuned-printed"] + idx["tuned-printed-comp-slow"] + idx["tuned-printed-comp-fast"]),
        f(claim("Perturbed plant with beta0 = 1 deg and no anti-windup: completed law fuzzy-ado-tsm {cf}, tsm {ct}; "
                "printed law {pf}, {pt}. The rudder must cancel the sideslip's yaw moment: {r0} deg "
                "on the nominal plant, {r1} deg of its 20 deg with the constant +/-30 % factors of the "
                "perturbed plant and {r2} deg at t = 0 with its time-varying factor (C_n x 0.7 weakens "
                "the rudder's yaw moment, and the c.g. transfer of its side force, C_Y x 1.3, opposes it). "
                "With anti-windup (completed law) both survive and the observers cut the RMSE {tr}.",
                cf=out("perturbed"), ct=out("perturbed", 1), pf=out("perturbed-printed"),
                pt=out("perturbed-printed", 1), tr=r("tuned"), r0=rudder(NSVParams()),
                r1=rudder(replace(per, aero_sin_amplitude=0.0)), r2=rudder(per)),
          idx["perturbed"] + idx["perturbed-printed"] + idx["tuned"]),
        f(claim("The sideslip offset decides it: without anti-windup beta0 = 0.25 deg survives (fuzzy-ado-tsm {a}, "
                "tsm {b}) and beta0 = 0.5 deg diverges (fuzzy-ado-tsm {c}, tsm {d}).",
                a=out("beta0-0.25"), b=out("beta0-0.25", 1), c=out("beta0-0.5"), d=out("beta0-0.5", 1)),
          idx["beta0-0.25"] + idx["beta0-0.5"]),
        f(claim("Freezing only one loop's integral rescues nothing: slow loop only: fuzzy-ado-tsm {a}, tsm {b}; "
                "fast loop only: {c}, {d}.", a=out("freeze-slow"), b=out("freeze-slow", 1),
                c=out("freeze-fast"), d=out("freeze-fast", 1)),
          idx["freeze-slow"] + idx["freeze-fast"]),
        f(claim("nsv-perturbed-tuned survives on a knife edge: with the disturbance moments 1 % smaller "
                "fuzzy-ado-tsm {a} and tsm {b} (with the printed amplitudes both ok). The yaw disturbance of the "
                "first seconds happens to relieve the saturated rudder.",
                a=out("tuned-0.99"), b=out("tuned-0.99", 1)),
          idx["tuned-0.99"] + idx["tuned"]),
        f(claim("On the perturbed plant started without sideslip or bank offset (no surface saturates) the "
                "observers cut the RMSE {p} with (45) as printed and {c} with the completed law: under the printed "
                "law they help wherever the surfaces stay off their stops.",
                p=r("no-offset-printed"), c=r("no-offset")),
          idx["no-offset-printed"] + idx["no-offset"]),
        f(claim("tau/delta instead of q1/p1 on omega_e changes no verdict: nominal {n} (q1/p1: {nq}), "
                "nsv-perturbed-tuned {t} (q1/p1: {tq}).", n=r("nominal-tau"), nq=r("nominal"),
                t=r("tuned-tau"), tq=r("tuned")),
          idx["nominal-tau"] + idx["nominal"] + idx["tuned-tau"] + idx["tuned"]),
    )


_ROWS, _IDX = _plan_rows()
register_reproduction(Reproduction(
    paper="nsv",
    citation='"Research of NSV based on observer" (a fast adaptive disturbance observer with terminal sliding-mode '
             'attitude control for a near-space vehicle); authors, journal, year and DOI are not given in the '
             'available text, which cites work up to 2012',
    rows=tuple(_ROWS), compare=_compare, findings=_findings(_IDX),
))

"""FAHV scenarios (TP Sec. 6): `fahv-nominal` (Case I), `fahv-uncertain` and `fahv-noisy` (Case II), each with the
paper's scheme `it2-observer-cfb` or this project's baseline `luenberger-cfb`; the vehicle's record, the paper's
readings (holes) and its reproduction plan.

Units: ft, s, slug, lbf, rad (the FAHV model's); reference r = [V_d ft/s, V_d' ft/s^2, h_d ft, h_d' ft/s,
h_d'' ft/s^2]: 500 ft/s and 1000 ft steps at t = 0 through critically damped second-order filters (TP Sec. 6 gives no
filter constants: assumed omega_V = omega_h = 0.1 rad/s).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.controllers.fahv_cfb import HDOT_SOURCES, FahvCfbGains, FahvCfbScheme
from mjtestbed.controllers.fahv_kernels import scheme_step
from mjtestbed.errors import ConfigError, check_finite
from mjtestbed.experiments import lean
from mjtestbed.experiments.readings import (
    Finding,
    Hole,
    Reading,
    Reproduction,
    ReproRow,
    as_overrides,
    register_hole,
    register_reproduction,
)
from mjtestbed.experiments.scenario import Scenario, apply_overrides, rng, world_draws
from mjtestbed.experiments.sensors import Channel, SensorSet, gyro, measured_by, register_sensor_set
from mjtestbed.experiments.standard import StandardSignal
from mjtestbed.experiments.requirements import Requirement, within_limits
from mjtestbed.experiments.scenarios import fahv_kernels as K
from mjtestbed.experiments.vehicle import (Actuated, Analysis, Assumed, Bound, Case, Channels, Claim, EnvSpec,
                                           Interface, TellingAxis, Vehicle, VehicleFigure, register_scenario,
                                           register_vehicle)
from mjtestbed.experiments.view import RunInfo, Sample, VehicleView
from mjtestbed.models import fahv_kernels
from mjtestbed.models.actuators import ActuatorParams
from mjtestbed.models.fahv import (HDOT_NAME, HDOT_UNIT, INPUT_NAMES, INPUT_UNITS, OUTPUT_NAMES, OUTPUT_UNITS,
                                   POSE_SCALE, STATE_NAMES, STATE_UNITS, FahvPlant, calibrate_modal_loads, table1_state,
                                   trim)
from mjtestbed.models.fahv_params import TABLE1_RIGID, FahvParams, canard_gain, n_aero_entries, perturbed
from mjtestbed.models.rotations import euler_to_quat
from mjtestbed.models.turbulence import FT, GustParams, WindParams, realise

REFERENCE_NAMES = ("V_d", "V_d_dot", "h_d", "h_d_dot", "h_d_ddot")
REFERENCE_UNITS = ("ft/s", "ft/s^2", "ft", "ft/s", "ft/s^2")      # the sources' ft units
SCHEMES = ("it2-observer-cfb", "luenberger-cfb")
_ESTIMATOR = {"it2-observer-cfb": "it2", "luenberger-cfb": "nominal"}


@dataclass(frozen=True)
class FahvSetup:
    """Reference, initial state, uncertainty and noise (TP Sec. 6)."""

    V_step: float = 500.0            # ft/s, TP Sec. 6
    h_step: float = 1000.0           # ft, TP Sec. 6
    omega_V: float = 0.1             # rad/s, reference filter (critically damped), assumed
    omega_h: float = 0.1             # rad/s, assumed
    start: str = "table1"            # "table1": TP Table 1 state; "trim": the model's trim at Table 1's V, h
    uncertainty: float = 0.0         # Delta_i ~ U[-u, u] on every aerodynamic coefficient (TP Sec. 6.2: 0.3)
    noise_variance: tuple[float, float, float] = (0.0, 0.0, 0.0)   # on [V ft^2/s^2, h ft^2, q rad^2/s^2]
    # hdot of the observer (27)-(28) (TP is silent): "difference": differenced measured h (scheme's HdotFilter);
    # "sensor": its own sensor, reading V sin(gamma) plus Gaussian noise of hdot_noise_variance ft^2/s^2
    # (None: the V channel's variance, noise_variance[0]; assumed: a velocity-grade navigation output)
    hdot_source: str = "difference"
    hdot_noise_variance: float | None = None     # ft^2/s^2
    # wind in body axes [u, v, w] (m/s, z down; v has no effect on the longitudinal model); off by default (TP has
    # none). Dryden at the start altitude (high-altitude forms above 2000 ft), convected at the start airspeed.
    wind: WindParams = WindParams()

    def __post_init__(self):
        check_finite("setup", V_step=self.V_step, h_step=self.h_step, omega_V=self.omega_V, omega_h=self.omega_h,
                     uncertainty=self.uncertainty, noise_variance=self.noise_variance)
        if not (self.omega_V > 0 and self.omega_h > 0):
            raise ConfigError(f"setup.omega_V/omega_h: must be positive rad/s, got {self.omega_V}, {self.omega_h}")
        if self.start not in ("table1", "trim"):
            raise ConfigError(f"setup.start: {self.start!r}; allowed: table1, trim")
        if not 0.0 <= self.uncertainty < 1.0:
            raise ConfigError(f"setup.uncertainty: must lie in [0, 1), got {self.uncertainty}")
        if any(v < 0 for v in self.noise_variance):
            raise ConfigError(f"setup.noise_variance: must be non-negative, got {self.noise_variance}")
        if self.hdot_source not in HDOT_SOURCES:
            raise ConfigError(f"setup.hdot_source: {self.hdot_source!r}; allowed: {', '.join(HDOT_SOURCES)}")
        if self.hdot_noise_variance is not None:
            check_finite("setup", hdot_noise_variance=self.hdot_noise_variance)
            if self.hdot_noise_variance < 0:
                raise ConfigError(f"setup.hdot_noise_variance: must be non-negative, got {self.hdot_noise_variance}")

    def noise_std(self) -> np.ndarray | None:
        """Standard deviations of the output noise, (3,) [V, h, q] or (4,) with hdot; None when all are zero."""
        var = list(self.noise_variance)
        if self.hdot_source == "sensor":
            var.append(self.noise_variance[0] if self.hdot_noise_variance is None else self.hdot_noise_variance)
        var = np.asarray(var, dtype=float)
        return np.sqrt(var) if np.any(var > 0) else None


def filtered_step(amplitude: float, omega: float, t: float) -> tuple[float, float, float]:
    """Critically damped 2nd-order filter response to a step at t = 0: (y, y', y'') (fahv_kernels.filtered_step)."""
    return K.filtered_step(float(amplitude), float(omega), float(t))


def _reference_params(setup: FahvSetup, V0: float, h0: float) -> np.ndarray:
    """[V0, h0, V_step, omega_V, h_step, omega_h] for fahv_kernels.reference."""
    return np.array([V0, h0, setup.V_step, setup.omega_V, setup.h_step, setup.omega_h], dtype=float)


def _reference(setup: FahvSetup, V0: float, h0: float):
    """reference(t) -> (5,) [V_d, V_d', h_d, h_d', h_d''] (closed form, fahv_kernels.reference); returns an
    internal buffer."""
    par = _reference_params(setup, V0, h0)
    out = np.zeros(5)

    def reference(t: float) -> np.ndarray:
        K.reference(float(t), par, out)
        return out

    reference.params = par          # the lean loop evaluates the same closed form
    return reference


def uncertainty_deltas(scn: Scenario) -> np.ndarray:
    """Delta_i for every aerodynamic coefficient entry (AERO_FIELDS order), from the scenario seed."""
    u = scn.setup.uncertainty
    if u == 0.0:
        return np.zeros(n_aero_entries())
    return rng(scn.seed, "fahv-uncertainty").uniform(-u, u, n_aero_entries())


def _limits(p: FahvParams):
    return np.array([p.phi_limits[0], -p.de_limit]), np.array([p.phi_limits[1], p.de_limit])


def _after(ts, scn):
    return ts["t"] >= scn.transient


def _extra(ts: dict, scn: Scenario) -> dict:
    """Input ranges, time at the actuator limits, flexible-state amplitudes, errors after the transient, the hdot
    error of the observer's input (std over the run, ft/s) and the nominal plant's trim at Table 1's V, h."""
    if len(ts.get("t", ())) == 0:
        return {}
    p = scn.plant_params
    lo, hi = _limits(p)
    u, x, t = ts["u"], ts["x"], ts["t"]
    dt = scn.dt
    tol = 1e-9
    names = ("phi", "delta_e")
    out = {"units": {"V": "ft/s", "h": "ft", "angles": "rad", "time": "s"}}
    out["input_range"] = {n: [float(u[:, i].min()), float(u[:, i].max())] for i, n in enumerate(names)}
    out["time_at_limit_s"] = {n: float(dt * np.sum((u[:, i] <= lo[i] + tol) | (u[:, i] >= hi[i] - tol)))
                              for i, n in enumerate(names)}
    out["fraction_at_limit"] = {n: out["time_at_limit_s"][n] / max(t[-1] + dt, dt) for n in names}
    eta = x[:, 5::2]
    out["eta_amplitude"] = {f"eta{i + 1}": float(np.max(eta[:, i]) - np.min(eta[:, i])) / 2 for i in range(3)}
    out["eta_range"] = {f"eta{i + 1}": [float(eta[:, i].min()), float(eta[:, i].max())] for i in range(3)}
    m = _after(ts, scn)
    if np.any(m):
        eV = x[m, 0] - ts["r"][m, 0]
        eh = x[m, 1] - ts["r"][m, 2]
        eg = ts["sig/x_hat"][m, 0] - x[m, 2]
        ea = ts["sig/x_hat"][m, 1] - x[m, 3]
        out["after_transient"] = {
            "V_rmse": float(np.sqrt(np.mean(eV**2))), "V_max_abs_error": float(np.max(np.abs(eV))),
            "h_rmse": float(np.sqrt(np.mean(eh**2))), "h_max_abs_error": float(np.max(np.abs(eh))),
            "gamma_obs_rmse": float(np.sqrt(np.mean(eg**2))), "gamma_obs_max": float(np.max(np.abs(eg))),
            "alpha_obs_rmse": float(np.sqrt(np.mean(ea**2))), "alpha_obs_max": float(np.max(np.abs(ea))),
        }
    hdot_err = ts["sig/hdot_hat"][:, 0] - x[:, 0] * np.sin(x[:, 2])
    out["hdot_error_std"] = float(np.std(hdot_err[1:])) if len(t) > 2 else None
    tr = trim(TABLE1_RIGID[0], TABLE1_RIGID[1], p)
    out["trim"] = {"alpha": tr.alpha, "phi": tr.phi, "delta_e": tr.delta_e}
    final = x[-1]
    out["final"] = {"V": float(final[0]), "h": float(final[1]), "alpha": float(final[3])}
    if scn.setup.uncertainty > 0:
        d = uncertainty_deltas(scn)
        out["uncertainty_deltas"] = [float(v) for v in d]
    return out


def _fig_tracking(ts: dict, scn: Scenario, plt):
    """Velocity and altitude against their commands, and the tracking errors (cf. TP Figs. 2, 6, 8)."""
    t, x, r = ts["t"], ts["x"], ts["r"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    ax[0, 0].plot(t, x[:, 0], label="V")
    ax[0, 0].plot(t, r[:, 0], "--", label="V_d")
    ax[0, 0].set_ylabel("V [ft/s]")
    ax[0, 0].legend()
    ax[1, 0].plot(t, x[:, 0] - r[:, 0])
    ax[1, 0].set_ylabel("V - V_d [ft/s]")
    ax[0, 1].plot(t, x[:, 1], label="h")
    ax[0, 1].plot(t, r[:, 2], "--", label="h_d")
    ax[0, 1].set_ylabel("h [ft]")
    ax[0, 1].legend()
    ax[1, 1].plot(t, x[:, 1] - r[:, 2])
    ax[1, 1].set_ylabel("h - h_d [ft]")
    for a in ax[1]:
        a.set_xlabel("t [s]")
    fig.suptitle(f"{scn.label}: tracking (cf. TP Fig. 2/6/8)")
    return fig


def _fig_states(ts: dict, scn: Scenario, plt):
    """Flight-path angle, attack angle and pitch rate against their virtual commands, the flexible modes, and the
    commanded and applied inputs (cf. TP Fig. 3)."""
    t, x, u = ts["t"], ts["x"], ts["u"]
    fig, ax = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    virt = ts["sig/virtual"]
    for a, (i, lab), j in zip((ax[0, 0], ax[1, 0], ax[0, 1]),
                              ((2, "gamma [rad]"), (3, "alpha [rad]"), (4, "q [rad/s]")), range(3)):
        a.plot(t, x[:, i], label=lab.split()[0])
        a.plot(t, virt[:, j], "--", label=("gamma_d", "alpha_d", "q_d")[j])
        a.set_ylabel(lab)
        a.legend()
    ucmd = ts["sig/u_cmd"]
    ax[2, 0].plot(t, ucmd[:, 1], ":", label="delta_e command")
    ax[2, 0].plot(t, u[:, 1], label="delta_e applied")
    ax[2, 0].set_ylim(-1.5 * scn.plant_params.de_limit, 1.5 * scn.plant_params.de_limit)
    ax[2, 0].set_ylabel("delta_e [rad]")
    ax[2, 0].legend()
    for j in range(3):
        ax[1, 1].plot(t, x[:, 5 + 2 * j], label=f"eta{j + 1}")
    ax[1, 1].legend()
    ax[1, 1].set_ylabel("eta [-]")
    ax[2, 1].plot(t, ucmd[:, 0], ":", label="phi command")
    ax[2, 1].plot(t, u[:, 0], label="phi applied")
    ax[2, 1].set_ylim(0.0, 1.5 * scn.plant_params.phi_limits[1])
    ax[2, 1].legend()
    ax[2, 1].set_ylabel("phi [-]")
    ax[2, 0].set_xlabel("t [s]")
    ax[2, 1].set_xlabel("t [s]")
    fig.suptitle(f"{scn.label}: other states and inputs (cf. TP Fig. 3)")
    return fig


def _fig_errors_adaptive(ts: dict, scn: Scenario, plt):
    """Backstepping errors and the norms of the adaptive parameters (cf. TP Fig. 4)."""
    t = ts["t"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    e = ts["sig/errors"]
    for a, (i, lab) in zip(ax.flat[:3], ((2, "e_gamma [rad]"), (3, "e_alpha [rad]"), (4, "e_q [rad/s]"))):
        a.plot(t, e[:, i])
        a.set_ylabel(lab)
    th = ts["sig/theta_norm"]
    for j, lab in enumerate(("V", "gamma", "alpha", "q")):
        ax[1, 1].plot(t, th[:, j], label=f"||theta_{lab}||")
    ax[1, 1].legend()
    ax[1, 1].set_ylabel("||theta|| [-]")
    for a in ax[1]:
        a.set_xlabel("t [s]")
    fig.suptitle(f"{scn.label}: backstepping errors and adaptive parameters (cf. TP Fig. 4)")
    return fig


def _fig_observer(ts: dict, scn: Scenario, plt):
    """The reduced-order observer's estimates of gamma and alpha and their errors (cf. TP Figs. 5, 7)."""
    t, x = ts["t"], ts["x"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    xh = ts["sig/x_hat"]
    for j, (i, lab) in enumerate(((2, "gamma"), (3, "alpha"))):
        ax[0, j].plot(t, x[:, i], label=lab)
        ax[0, j].plot(t, xh[:, j], "--", label=f"{lab}_hat")
        ax[0, j].legend()
        ax[0, j].set_ylabel(f"{lab} [rad]")
        ax[1, j].plot(t, x[:, i] - xh[:, j])
        ax[1, j].set_ylabel(f"{lab} - {lab}_hat [rad]")
        ax[1, j].set_xlabel("t [s]")
    fig.suptitle(f"{scn.label}: observer (cf. TP Fig. 5/7)")
    return fig


# Figures like TP Figs. 2-8, each drawn on its own (render.painters draws them side by side)
FIGURES = (VehicleFigure("fahv_tracking.png", _fig_tracking, 4, {}),
           VehicleFigure("fahv_states.png", _fig_states, 6, {}),
           VehicleFigure("fahv_errors_adaptive.png", _fig_errors_adaptive, 4, {}),
           VehicleFigure("fahv_observer.png", _fig_observer, 4, dict(hspace=0.6)))


# The standard signal: what a scheme estimates of the unmeasured flight-path angle and angle of attack (TP's schemes:
# the reduced-order observer (27)-(28)). The plant takes no disturbance, so none is scored.
SIGNALS = (StandardSignal("x_hat", ("x/gamma", "x/alpha"), ("rad", "rad"),
                          "[gamma, alpha]: flight-path angle and angle of attack, the plant's states 3 and 4",
                          "the unmeasured rigid-body states"),)


def _analysis() -> Analysis:
    def tracking(ts):
        x, r = ts["x"], ts["r"]
        return {"V": (x[:, 0], r[:, 0]), "h": (x[:, 1], r[:, 2])}

    def estimation(ts):
        x, xh = ts["x"], ts["sig/x_hat"]
        return {"gamma": (xh[:, 0], x[:, 2]), "alpha": (xh[:, 1], x[:, 3])}

    def events(ts):
        return {}     # TP's scheme is time-triggered: no events

    return Analysis(tracking, estimation, events, extra=_extra, plots=FIGURES)


class CompiledLoop(lean.CompiledLoop):
    """The runner's lean path for a scheme and plant with the FAHV kernels (the kernel interface,
    experiments/lean.py): ticks run inside fahv_kernels.run_ticks (reference, scheme, recording, guard, RK4,
    sensor per tick), on the objects' own buffers (their kernel_args)."""


    def __init__(self, scn: Scenario, case: Case, rec, y0: np.ndarray, noise: np.ndarray | None):
        plant = case.plant
        self.y = np.array(y0, dtype=float)
        prog, pt = np.zeros(2, dtype=np.int64), np.array([plant.t])
        ny = plant.spec.ny
        std = np.zeros(ny) if case.noise_std is None else np.asarray(case.noise_std, dtype=float)
        args = (scn.dt, plant.substeps(scn.dt), np.asarray(plant.spec.envelope, dtype=float), std,
                np.zeros((0, ny)) if noise is None else noise, self.y, case.reference.params, plant.kernel_args,
                lean.wind_or_none(plant.kernel_args[4]), pt,
                case.scheme.kernel_args, (rec.t, rec.x, rec.y, rec.u, rec.r, rec.pose, rec.flat), prog)
        super().__init__(K.run_ticks, args, plant, prog, pt)

    @classmethod
    def offer(cls, scn: Scenario, case: Case, rec, y0, noise):
        """A compiled loop when the scheme and plant offer the kernel interface of the FAHV scheme tick and RK4
        (lean.has_kernel) and the case has its own reference (else None: the Python path)."""
        ok = (lean.has_kernel(case.scheme, scheme_step) and lean.has_kernel(case.plant, fahv_kernels.rk4_tick)
              and case.disturbance is None
              and getattr(case.reference, "params", None) is not None and rec.flat is not None
              and rec.sig.keys() == case.scheme.signals().keys())
        return cls(scn, case, rec, y0, noise) if ok else None


def build(scn: Scenario) -> Case:
    """The plant: plant_params (perturbed by setup.uncertainty); the scheme's model: the scenario's nominal."""
    setup: FahvSetup = scn.setup
    nominal: FahvParams = scn.nominal
    truth: FahvParams = scn.plant_params
    plant_params = truth if setup.uncertainty == 0.0 else perturbed(truth, uncertainty_deltas(scn))
    plant = FahvPlant(plant_params, measure_hdot=setup.hdot_source == "sensor")
    if setup.start == "table1":
        x0 = table1_state()
    else:
        x0 = trim(TABLE1_RIGID[0], TABLE1_RIGID[1], plant_params).x
    gains = scn.scheme_params
    if gains.alpha_hat0 is None:             # the observer starts at the start state's alpha
        gains = dataclasses.replace(gains, alpha_hat0=float(x0[3]))
    scheme = FahvCfbScheme(gains, scn.dt, estimator=_ESTIMATOR[scn.scheme], model_params=nominal,
                           rng=rng(scn.seed, "fahv-theta0"), hdot_source=setup.hdot_source)
    return Case(plant, scheme, x0, _reference(setup, float(x0[0]), float(x0[1])), REFERENCE_NAMES, None, (),
                setup.noise_std(), _analysis(), compiled=CompiledLoop.offer, reference_units=REFERENCE_UNITS,
                world=_wind(scn, plant, x0))


def _wind(scn: Scenario, plant: FahvPlant, x0: np.ndarray) -> dict:
    """Set the plant's body-axis wind (ft/s) when setup.wind is on: Dryden at the start altitude (or
    setup.wind.height), convected at the start airspeed; the case's world signal 'wind' (ft/s)."""
    w = scn.setup.wind
    if not w.on:
        return {}
    h = plant.params.timestep
    series, ticks = realise(w, scn.n_ticks, plant.substeps(scn.dt), h, float(x0[0]) * FT,
                            float(x0[1]) * FT if w.height is None else w.height, rng(scn.seed, "wind"))
    plant.set_wind(series / FT)
    return {"wind": (ticks / FT, "ft/s")}


# --- the record ---

def _input_limits(scn: Scenario) -> list[tuple[float, float]]:
    """The plant's own saturation: fuel ratio in phi_limits, elevator within +/-de_limit."""
    lo, hi = _limits(scn.plant_params)
    return list(zip(lo.tolist(), hi.tolist()))


def _view_reference(s: Sample, info: RunInfo):
    """The altitude command h_d above the vehicle (pose units: 1000 ft, models.fahv.POSE_SCALE)."""
    i = info.index("r", "h_d")
    if i is None:
        return None
    h0 = float(info.param("plant_params.h0", 85000.0))
    return np.array([s.pose[0], 0.0, (float(s.r[i]) - h0) * POSE_SCALE])


def _view_estimate(s: Sample, info: RunInfo):
    """The reduced-order observer estimates gamma and alpha (sig x_hat); pitch theta_hat = gamma_hat + alpha_hat at
    the measured position (h is measured), as in FahvPlant.pose()."""
    xh = s.sig.get("x_hat")
    if xh is None or np.shape(xh)[0] < 2:
        return None
    return np.concatenate([s.pose[:3], euler_to_quat(0.0, -(float(xh[0]) + float(xh[1])), 0.0)])


def _view_deflect(s: Sample, info: RunInfo):
    """Elevators at delta_e (within +/-de_limit), canards at k_ec delta_e (level without the canard's data)."""
    i = info.index("u", "delta_e")
    de = 0.0 if i is None else float(s.u[i])
    lim = info.param("plant_params.de_limit")
    if lim is not None:
        de = min(max(de, -float(lim)), float(lim))
    cl_de, cl_dc, k_ec = (info.param(f"plant_params.{k}") for k in ("CL_de", "CL_dc", "k_ec"))
    if k_ec is not None or (cl_de is not None and cl_dc):
        k_ec = canard_gain(cl_de, cl_dc, k_ec)
    dc = float(k_ec or 0.0) * de
    return (de, de, dc, dc)


def _view_caption(s: Sample, info: RunInfo, ref) -> str:
    """Tracking errors (pitch and the flexible modes are in the instrument strip, _view_strip)."""
    iv, ih = info.index("r", "V_d"), info.index("r", "h_d")
    jv, jh = info.index("x", "V"), info.index("x", "h")
    if None in (iv, ih, jv, jh):
        return ""
    return f"V - V_d = {s.x[jv] - s.r[iv]:+8.2f} ft/s   h - h_d = {s.x[jh] - s.r[ih]:+8.2f} ft"


def _view_strip(s: Sample, info: RunInfo) -> dict[str, float]:
    """Pitch theta = gamma + alpha and the flexible modes eta_1..eta_3 (the puppet is rigid, and pitch changes by
    fractions of a degree): what the side camera cannot show by itself."""
    out = {}
    jg, ja = info.index("x", "gamma"), info.index("x", "alpha")
    if None not in (jg, ja):
        out["pitch [deg]"] = math.degrees(float(s.x[jg] + s.x[ja]))
    for i in (1, 2, 3):
        j = info.index("x", f"eta{i}")
        if j is not None:
            out[f"eta{i} [-]"] = float(s.x[j])
    return out


_DEG = math.pi / 180.0

def _requirements(scn: Scenario) -> tuple[Requirement, ...]:
    """Theorem 1's claims (bounded tracking and observer errors), then the practical requirements
    (Vehicle.requirements). Units: ft, ft/s, rad (the FAHV model's)."""
    from mjtestbed.experiments.limits import input_limits
    from mjtestbed.models.fahv import INPUT_NAMES, INPUT_UNITS

    s, T = scn.setup, scn.transient
    obs = 1.0 * math.pi / 180.0
    return (
        Requirement("theorem1_bounded_velocity_error", f"always |x/V - r/V_d| <= {abs(s.V_step)!r}", "ft/s",
                    "Theorem 1: the tracking errors are bounded (no bound printed). Assumed: the velocity error "
                    f"never exceeds the commanded step itself (setup.V_step = {s.V_step:g} ft/s, TP Sec. 6)"),
        Requirement("theorem1_bounded_altitude_error", f"always |x/h - r/h_d| <= {abs(s.h_step)!r}", "ft",
                    "Theorem 1: the tracking errors are bounded (no bound printed). Assumed: the altitude error "
                    f"never exceeds the commanded step itself (setup.h_step = {s.h_step:g} ft, TP Sec. 6)"),
        Requirement("theorem1_observer_errors", f"always[{T!r},inf] (|sig/x_hat[0] - x/gamma| <= {obs!r} and "
                                                f"|sig/x_hat[1] - x/alpha| <= {obs!r})", "rad",
                    "Theorem 1 with the observers (27)-(28): the observer errors gamma~, alpha~ converge to a small "
                    "neighbourhood of zero (no size printed). Assumed: 1 deg after the transient "
                    f"(scenario.transient = {T:g} s), a fraction of the few degrees of AOA the manoeuvre uses"),
        Requirement("velocity_after_transient", f"always[{T!r},inf] |x/V - r/V_d| <= {0.01 * abs(s.V_step)!r}",
                    "ft/s", "assumed: velocity error within 1 % of the commanded step (setup.V_step, TP Sec. 6) "
                            f"after the transient (scenario.transient = {T:g} s)"),
        Requirement("altitude_after_transient", f"always[{T!r},inf] |x/h - r/h_d| <= {0.01 * abs(s.h_step)!r}",
                    "ft", "assumed: altitude error within 1 % of the commanded step (setup.h_step, TP Sec. 6) "
                          f"after the transient (scenario.transient = {T:g} s)"),
    ) + within_limits(INPUT_NAMES, INPUT_UNITS, input_limits(scn),
                      "the plant's saturation: fuel ratio within plant_params.phi_limits, elevator within "
                      "+/-plant_params.de_limit (or the scenario's actuators)")

# The space of TP Sec. 6.2's claims: every aerodynamic coefficient perturbed by up to +/-30 % and the measurement
# noise variances on [V, h, q] up to [25, 100, 1e-4].
CLAIM = Claim("fahv-nominal", "theorem1_observer_errors", (
    Assumed("setup.uncertainty", 0.0, 0.3, "Sec. 6.2: coefficients perturbed by up to 30 % (Theorem 1: any bounded "
                                           "uncertainty the IT2 approximator of Assumption 4 covers)"),
    Assumed("setup.noise_variance[0]", 0.0, 25.0, "Sec. 6.2: noise variance of V, 25 ft^2/s^2"),
    Assumed("setup.noise_variance[1]", 0.0, 100.0, "Sec. 6.2: noise variance of h, 100 ft^2"),
    Assumed("setup.noise_variance[2]", 0.0, 1e-4, "Sec. 6.2: noise variance of q, 1e-4 rad^2/s^2"),
), source="Theorem 1 with the observers (27)-(28): bounded tracking and observer errors")

_FRAME = ("longitudinal, the sources' units: speed V (ft/s), altitude h (ft), flight-path angle gamma, angle of "
          "attack alpha (rad), pitch rate q (rad/s), modal coordinates eta_i (-) and their rates (1/s)")
INTERFACE = Interface(
    states=Channels(STATE_NAMES, STATE_UNITS, _FRAME),
    outputs=Channels(OUTPUT_NAMES + (HDOT_NAME,), OUTPUT_UNITS + (HDOT_UNIT,), _FRAME + "; hdot = V sin(gamma) (ft/s)",
                     "four values with an altitude-rate sensor (setup.hdot_source = sensor, the default); the first "
                     "three with hdot_source = difference"),
    inputs=Channels(INPUT_NAMES, INPUT_UNITS, "fuel equivalence ratio phi (-), elevator delta_e (rad); the canard "
                    "is ganged, delta_c = k_ec delta_e (TP Sec. 3)"),
    references=Channels(REFERENCE_NAMES, REFERENCE_UNITS, "filtered steps of speed and altitude and their "
                        "derivatives (ft, s)"))

def _draws(scn: Scenario) -> tuple[str, ...]:
    """What a run draws from its seed (build): the output noise, the coefficient perturbation Delta (TP Sec. 6.2)
    and the IT2 scheme's initial fuzzy weights theta(0) ~ U[-r, r] (TP Sec. 6.1), where there are any."""
    setup = scn.setup
    it2 = _ESTIMATOR.get(scn.scheme) == "it2" and scn.scheme_params.theta_init_range > 0
    return tuple(name for name, drawn in (("sensor noise", setup.noise_std() is not None),
                                          ("aerodynamic coefficient perturbation", setup.uncertainty > 0),
                                          ("initial fuzzy weights", it2)) if drawn) + world_draws(scn)

VEHICLE = register_vehicle(Vehicle(
    name="fahv",
    build=build,
    scheme=FahvCfbScheme,
    view=VehicleView(
        asset=("mjtestbed.render", "assets/fahv_puppet.xml"), arena="sky", camera="fahv/chase", scale=304.8,
        recentre=True, length=30.5, floor_z=-900.0, deck_cell=400.0, extent=400.0,
        fixed_camera=((400.0, -800.0, -60.0), (400.0, 0.0, 0.0)),
        reference=_view_reference, estimate=_view_estimate,
        surfaces=("elevator_left", "elevator_right", "canard_left", "canard_right"), deflect=_view_deflect,
        caption=_view_caption, strip=_view_strip),
    papers=("fahv",),
    abbreviations={
        "TP": "the FAHV target paper (observer-based robust adaptive interval type-2 fuzzy tracking control of "
              "flexible air-breathing hypersonic vehicles)",
        "RS": "reference sheet: the vehicle's parameter sheet in docs/reference/ (fahv_parameters.md), its "
              "sections cited as §N",
        "CFM": "control-oriented (curve-fit) model",
        "CFB": "command-filtered backstepping", "IT2": "interval type-2 (fuzzy)"},
    input_limits=_input_limits,
    bound=Bound("tracking.rmse_after_transient", ("h",), 10.0, "ft",
                "altitude RMSE after the transient within 10 ft (assumed: 1 % of the 1000 ft step command)"),
    telling_axis=TellingAxis("fahv-noisy", "setup.hdot_noise_variance=0:100:5",
                             "noise variance of the hdot sensor (ft^2/s^2) on top of Case II's V, h, q noise"),
    # fahv-uncertain/-noisy draw their +/-30 % coefficient perturbation Delta from the scenario seed (TP Sec. 6.2):
    # a new seed per sample is the paper's Monte Carlo, nothing else needs to vary.
    variations={"fahv-uncertain": (), "fahv-noisy": (), "fahv-nominal": ("setup.uncertainty=uniform(0,0.3)",)},
    # The plant already limits the fuel ratio to [0.05, 1.2] and the elevator to +/-20 deg; add rate limits and
    # lags. Assumed (no actuator data in the sources): elevator 1 rad/s and 0.05 s, fuel ratio 1 /s and 0.1 s.
    actuators=Actuated("fahv-actuated", "fahv-nominal", ActuatorParams(
        coordinates="direct", lower=(0.05, -20 * _DEG), upper=(1.2, 20 * _DEG), rate=(1.0, 1.0),
        time_constant=(0.1, 0.05),
        source="assumed: elevator rate 1 rad/s, lag 0.05 s; fuel-ratio rate 1 /s, lag 0.1 s; limits as the plant's")),
    env=EnvSpec("mjtestbed/FAHV-v0", "fahv-nominal", ((0, 0, 100.0), (1, 2, 100.0)), None,
                "V and h against V_d and h_d, scaled by 100 ft/s and 100 ft"),
    nominal=FahvParams,             # the schemes' control-oriented model (TP Sec. 3) and trim: the FAHV data
    interface=INTERFACE,
    requirements=_requirements,
    signals=SIGNALS,
    claim=CLAIM,
    draws=_draws,
    baseline="luenberger-cfb",
))


# --- plant mass and inertia: the FAHV's are not public (RS §3, §10); each option is a reading (below) ---
MASS_RIGID_CFM = dict(mass=300.0, Iyy=5.0e5)     # slug/ft, slug ft^2/ft: RS §3 (S1/S3 mass; S2 inertia)
MASS_LEAD = dict(mass=147.9, Iyy=86723.0)        # slug/ft, slug ft^2/ft: RS §10 "unverified leads"


# calibrate_modal_loads' n_i for the default FahvParams with these masses (slug/ft), as recalibrate computes them
# (a test checks they agree bit for bit): the scenarios are then built without a trim, so without compiling a kernel
CALIBRATED_MODAL_LOADS = {147.9: (0.05915539820242223, -0.06305445929025834, -0.08860546913084004)}


def recalibrate(p: FahvParams) -> FahvParams:
    """p with its modal loads recalibrated (calibrate_modal_loads, two fixed-point passes) so the trim at Table 1's
    V, h again has eta = Table 1."""
    for _ in range(2):
        p = dataclasses.replace(p, modal_load_per_CL=tuple(float(v) for v in calibrate_modal_loads(p)))
    return p


def mass_params(mass: float, Iyy: float, base: FahvParams = FahvParams()) -> FahvParams:
    """base with mass (slug/ft) and Iyy (slug ft^2/ft), the modal loads recalibrated (recalibrate; Iyy does not move
    the trim), taken from CALIBRATED_MODAL_LOADS for the default base."""
    p = dataclasses.replace(base, mass=float(mass), Iyy=float(Iyy))
    if p.mass == base.mass:
        return p
    if p.mass in CALIBRATED_MODAL_LOADS and base == FahvParams():
        return dataclasses.replace(p, modal_load_per_CL=CALIBRATED_MODAL_LOADS[p.mass])
    return recalibrate(p)


def vehicle_data(**values) -> dict:
    """{path: value} setting the vehicle's data in both the plant (plant_params) and the schemes' nominal model:
    what the FAHV is, as opposed to a model error."""
    return {f"{group}.{k}": v for group in ("plant_params", "nominal") for k, v in values.items()}


def _mass_options(mass: float, Iyy: float):
    """The options of a mass reading, computed on first use (the modal loads' calibration trims the plant)."""
    def make() -> dict:
        p = mass_params(mass, Iyy)
        return vehicle_data(mass=p.mass, Iyy=p.Iyy, modal_load_per_CL=list(p.modal_load_per_CL))

    return make


PAPER = "fahv"
CITATION = ("Observer-based robust adaptive type-2 fuzzy tracking control scheme for the longitudinal dynamics of "
            "flexible air-breathing hypersonic vehicles (interval type-2 fuzzy approximator, reduced-order adaptive "
            "state observer, command-filtered backstepping), IET Control Theory & Applications (title as its "
            "abstract describes it; authors, year, volume and DOI are not in the text available to this project). "
            "Its model: Fiorentini, Serrani, Bolender and Doman, J. Guidance, "
            "Control, and Dynamics 32(2), 2009; rigid coefficients: Parker, Serrani, Yurkovich, Bolender and "
            "Doman, J. Guidance, Control, and Dynamics 30(3), 2007")

MASS_HOLE = register_hole(Hole(
    paper=PAPER, name="mass_inertia",
    question="vehicle mass and pitch inertia (TP prints neither; its model is Fiorentini et al.'s FAHV, ref. [6])",
    readings=(
        Reading("m147.9-i86723", _mass_options(**MASS_LEAD), "Sec. 2, Table 1",
                "the longitudinal model of flexible AHVs (FAHVs) [6]; Table 1: alpha 0.021 rad, eta 0.594, "
                "-0.0976, -0.0335, eta' 0",
                "m = 147.9 slug/ft, Iyy = 86 723 slug ft^2/ft: the values named for the FAHV of [6] (RS §10, not "
                "confirmed from that paper). Table 1 lists static modal deflections with zero rates, i.e. a trim; "
                "with this mass the plant trims at alpha 0.031 rad (0.060 with m = 300), nearer TP's 0.021"),
        Reading("m300-i5e5", _mass_options(**MASS_RIGID_CFM), "Sec. 2",
                "the FAHV models (1)-(6) are used in the simulations",
                "m = 300 slug/ft (S1, S3) and Iyy = 5e5 slug ft^2/ft (S2): the only values with a public source, "
                "from transcriptions of Parker et al.'s rigid curve-fit model, not of the flexible vehicle of [6]"),
        Reading("m300-i86723", _mass_options(300.0, 86723.0), "Sec. 3, g_gamma and g_q",
                "g_gamma = qbar S/(m V) C_L^alpha, g_q = qbar cbar S/Iyy (C_M^de + k_ec C_M^dc)",
                "isolates pitch authority: g_gamma (m) as for m = 300, g_q and the pitch dynamics (Iyy) as for "
                "the FAHV lead; not a data set of any source"),
    ),
    default="m147.9-i86723",
    decided_by="text: TP's vehicle is the FAHV of [6] and its Table 1 trim is nearer this mass's trim (alpha "
               "0.031 against 0.060 rad); the m = 300 / Iyy = 5e5 data are the rigid model's. Both sets are "
               "unsourced for the FAHV, and under this one the paper's claims (printed gains track from Table 1) "
               "hold"))

HDOT_HOLE = register_hole(Hole(
    paper=PAPER, name="hdot_source",
    question="where the hdot of the observer (27)-(28) comes from (TP is silent; it matters only with noise)",
    readings=(
        Reading("sensor", {"setup.hdot_source": "sensor", "setup.hdot_noise_variance": None},
                "eqs. (27)-(28), Sec. 6.2",
                "gamma_hat' = ... + l_o_gamma (hdot/V - gamma_hat); the measurement signals are subjected to "
                "Gaussian white noises",
                "(27)-(28) use hdot as a measured signal and name no differentiator; read as an altitude-rate sensor "
                "with the V channel's noise (Case II: variance 25 ft^2/s^2; assumed: a velocity-grade navigation "
                "output). Differencing h with TP's variance 100 ft^2 gives hdot/V noise far larger than gamma"),
        Reading("sensor-exact", {"setup.hdot_source": "sensor", "setup.hdot_noise_variance": 0.0},
                "Sec. 6.2", "the variance of noises in measurement channel [V, h, q]T are set as [25, 100, 1e-4]",
                "an altitude-rate sensor without noise: TP's noise list has no hdot channel"),
        Reading("difference", {"setup.hdot_source": "difference"}, "Sec. 5",
                "only the output states, namely V, h, q, are available for control design",
                "hdot from the measured h alone: backward difference at the 100 Hz control rate through a "
                "50 rad/s, zeta 0.7 low-pass (HdotFilter); raw difference noise sqrt(2) sigma_h / dt"),
    ),
    default="sensor",
    decided_by="claims: 'only V, h, q are available' supports differencing, (27)-(28) using hdot as a signal supports "
               "a sensor; equally supported, so the one under which Case II's noisy tracking holds. Its noise "
               "level (the V channel's) is an assumption"))

IC_HOLE = register_hole(Hole(
    paper=PAPER, name="initial_condition",
    question="the initial flight state, alpha_hat(0) and the initial fuzzy weights theta_k(0)",
    readings=(
        Reading("table1", {"setup.start": "table1", "scheme_params.theta_init_relative": False}, "Table 1, Sec. 6.1",
                "Table 1 Initial conditions (alpha 0.021 rad); the initial value of consequent IT2-FSs theta_k "
                "are randomly chosen between -1 and 1",
                "as printed: Table 1's state (alpha_hat(0) = its alpha), theta_k(0) ~ U[-1, 1]"),
        Reading("trim", {"setup.start": "trim", "scheme_params.theta_init_relative": False}, "Table 1",
                "Table 1: eta = (0.594, -0.0976, -0.0335), eta' = 0",
                "Table 1 lists static modal deflections, i.e. a trimmed flight: start at this plant's trim at "
                "Table 1's V, h (alpha_hat(0) = trim alpha); theta_k(0) as printed"),
        Reading("trim-prior", {"setup.start": "trim", "scheme_params.theta_init_relative": True}, "Sec. 6.1",
                "select theta'_k as the desired centroid of the corresponding consequent fuzzy sets",
                "start at trim and theta_k(0) = theta'_k + U[-1, 1]: the fuzzy systems start at the nominal model "
                "(this project's tuned variants)"),
    ),
    default="table1",
    decided_by="text: Table 1 and Sec. 6.1 print the start and theta_k(0); under the default mass the paper's "
               "gains fly from it"))


def _defaults() -> dict:
    """{set-path: value} of the default reading of every FAHV hole."""
    out: dict = {}
    for hole in (MASS_HOLE, HDOT_HOLE, IC_HOLE):
        out.update(hole.reading(hole.default).options)
    return out


_SOURCE = ("TP Sec. 6 / Table 1 / Sec. 6.1 gains; plant: RS rigid CFM + assumed flexible/canard data "
           "(docs/assumptions/fahv.md); readings in force in config.json; duration 100 s, dt 10 ms, transient 10 s "
           "assumed")


def _base(name: str, description: str, setup: FahvSetup) -> Scenario:
    scn = Scenario(
        name=name, vehicle="fahv", description=description, source=_SOURCE,
        plants=("analytic",), schemes=SCHEMES, plant="analytic", scheme="it2-observer-cfb",
        duration=100.0, dt=0.01, transient=10.0, seed=0,
        plant_params=FahvParams(), scheme_params=FahvCfbGains(), setup=setup, nominal=FahvParams(),
        paper={"trim_alpha_rad": TABLE1_RIGID[3], "observer_gain_L": [7.9233, 7.1647],
               "V_step_ft_s": 500.0, "h_step_ft": 1000.0},
    )
    return apply_overrides(scn, as_overrides(_defaults()))


@register_scenario("fahv-nominal")
def fahv_nominal() -> Scenario:
    return _base("fahv-nominal", "TP Case I: 500 ft/s and 1000 ft filtered steps from Table 1, nominal FAHV",
                 FahvSetup())


@register_scenario("fahv-uncertain")
def fahv_uncertain() -> Scenario:
    return _base("fahv-uncertain", "TP Case II: every aerodynamic coefficient scaled by (1 + Delta), "
                 "Delta ~ U[-0.3, 0.3] from the seed", FahvSetup(uncertainty=0.3))


@register_scenario("fahv-noisy")
def fahv_noisy() -> Scenario:
    return _base("fahv-noisy", "TP Case II: uncertain plus Gaussian noise, variances [25, 100, 1e-4] on [V, h, q]",
                 FahvSetup(uncertainty=0.3, noise_variance=(25.0, 100.0, 1e-4)))


# --- tuned variants (this project's, not the paper's): the rigid-CFM mass data with a gain and start that fly ---
TUNED_READINGS = {"mass_inertia": "m300-i5e5", "initial_condition": "trim-prior"}


def tuned_options() -> dict:
    """{set-path: value} of the tuned variants: their readings' options and k_gamma = 1."""
    return {**MASS_HOLE.reading("m300-i5e5").options, **IC_HOLE.reading("trim-prior").options,
            "scheme_params.k_gamma": 1.0}


def _tuned(base: Scenario) -> Scenario:
    scn = apply_overrides(base, as_overrides(tuned_options()))
    return dataclasses.replace(
        scn, name=base.name + "-tuned",
        description=base.description + " [tuned by mjtestbed for the rigid-CFM mass data m = 300 slug/ft, "
                    "Iyy = 5e5 slug ft^2/ft: k_gamma = 1 (TP: 4), start at the model's trim, theta(0) = theta' + "
                    "U[-1, 1]]",
        source=base.source + "; tuned variant (not TP's gains or mass data)")


@register_scenario("fahv-nominal-tuned")
def fahv_nominal_tuned() -> Scenario:
    return _tuned(fahv_nominal())


@register_scenario("fahv-uncertain-tuned")
def fahv_uncertain_tuned() -> Scenario:
    return _tuned(fahv_uncertain())


@register_scenario("fahv-noisy-tuned")
def fahv_noisy_tuned() -> Scenario:
    return _tuned(fahv_noisy())


# Sensor set "air-data-imu" (100 Hz control loop; the model's units: ft, ft/s). Assumed figures: air data at 50 Hz
# with 20 ms of pneumatic and processing lag, airspeed noise 1 ft/s at 0.1 ft/s resolution, altitude noise 10 ft (the
# standard deviation of TP's Case II variance, 100 ft^2) at 1 ft resolution, altitude rate 1 ft/s; pitch rate from the
# gyro (sensors.GYRO) at the control rate.
_AIR = dict(rate=50.0, delay=0.02, source="assumed: a flush air-data system")
register_sensor_set("fahv", SensorSet(
    "air-data-imu", "air data (airspeed, altitude, altitude rate) and the IMU's pitch rate",
    {"V": Channel(density=1.0 / math.sqrt(50.0), quantum=0.1, **_AIR),
     "h": Channel(density=10.0 / math.sqrt(50.0), quantum=1.0, **_AIR),
     "q": gyro(100.0),
     "hdot": Channel(density=1.0 / math.sqrt(50.0), quantum=0.1, **_AIR)}))


@register_scenario("fahv-nominal-tuned-sensors")
def fahv_nominal_tuned_sensors() -> Scenario:
    base = fahv_nominal_tuned()
    return measured_by(base, "fahv-nominal-tuned-sensors", "air-data-imu", "air data and an IMU",
                       "assumed, gyro from the RotorS ADIS16448 model")



@register_scenario("fahv-gusts")
def fahv_gusts() -> Scenario:
    """fahv-nominal-tuned in turbulence and a vertical gust (this project's, not TP's): MIL-F-8785C high-altitude
    Dryden at the severe probability of exceedance 1e-5 (sigma = 5.1 ft/s, its 80 000 ft value) and a 15 m/s
    1 - cos updraft over 2 s at 20 s (alpha + 0.38 deg at its peak)."""
    base = fahv_nominal_tuned()
    wind = WindParams(exceedance=1e-5, gust=GustParams(amplitude=(0.0, 0.0, -15.0), start=20.0, length=2.0,
                                                       shape="bump"))
    return dataclasses.replace(
        base, name="fahv-gusts", description=base.description + "; in severe high-altitude Dryden turbulence "
        "and a 15 m/s vertical 1 - cos gust at 20 s", source=base.source + "; wind assumed by mjtestbed "
        "(MIL-F-8785C)", setup=dataclasses.replace(base.setup, wind=wind))


# --- reproduction plan: TP's Cases under each reading, and the runs that isolate the causes (findings) ---
_IT2, _LU = SCHEMES
_ROWS: list[ReproRow] = []
_AT: dict[str, int] = {}


def _row(key: str, setup: str, scheme: str, readings: dict | None = None, overrides: tuple = (),
         duration: float | None = None, label: str | None = None) -> None:
    _AT[key] = len(_ROWS)
    _ROWS.append(ReproRow(setup, dict(readings or {}), ("analytic",), tuple(overrides), duration, scheme, label))


_CASES = ("fahv-nominal", "fahv-uncertain", "fahv-noisy")
for _sch in SCHEMES:
    for _c in _CASES:                                    # TP's Cases under the default readings
        _row(f"{_c}/{_sch}", _c, _sch)
    for _m in ("m300-i5e5", "m300-i86723"):              # the other mass/inertia data (from Table 1)
        for _c in _CASES:
            _row(f"{_c}/{_m}/{_sch}", _c, _sch, {"mass_inertia": _m})
    for _c in ("fahv-nominal", "fahv-uncertain"):       # start from trim under the default mass
        _row(f"{_c}/trim/{_sch}", _c, _sch, {"initial_condition": "trim"})
    for _h in ("difference", "sensor-exact"):
        _row(f"fahv-noisy/{_h}/{_sch}", "fahv-noisy", _sch, {"hdot_source": _h})
    # pitch authority, not k_gamma: printed gains from trim, one mass/inertia number changed at a time (20 s),
    # under both noise-free hdot sources (the differencing filter's lag moves some verdicts)
    for _h, _hr in (("", {}), ("/difference", {"hdot_source": "difference"})):
        _row(f"iso/m300-i5e5/trim{_h}/{_sch}", "fahv-nominal", _sch,
             {"mass_inertia": "m300-i5e5", "initial_condition": "trim", **_hr}, duration=20.0)
        _row(f"iso/m300-i86723/trim{_h}/{_sch}", "fahv-nominal", _sch,
             {"mass_inertia": "m300-i86723", "initial_condition": "trim", **_hr}, duration=20.0)
        _row(f"iso/m147.9-i5e5/trim{_h}/{_sch}", "fahv-nominal", _sch, {"initial_condition": "trim", **_hr},
             as_overrides(vehicle_data(Iyy=500000.0)), 20.0,
             ", ".join(["initial_condition=trim"] + [f"hdot_source={v}" for v in _hr.values()])
             + ", m 147.9 with Iyy 5e5 (isolating)")
        _row(f"iso/m300-i86723/table1{_h}/{_sch}", "fahv-nominal", _sch, {"mass_inertia": "m300-i86723", **_hr},
             duration=20.0)
    # altitude noise with hdot from a noise-free sensor on the tuned (m = 300) variant
    for _sig2 in (1.0, 10.0, 100.0):
        _row(f"iso/tuned/exact/h{_sig2:g}/{_sch}", "fahv-noisy-tuned", _sch,
             {**TUNED_READINGS, "hdot_source": "sensor-exact"}, (f"setup.noise_variance=[25.0, {_sig2}, 0.0001]",),
             100.0)
    _row(f"iso/tuned/difference/h0.01/{_sch}", "fahv-noisy-tuned", _sch,
         {**TUNED_READINGS, "hdot_source": "difference"}, ("setup.noise_variance=[25.0, 0.01, 0.0001]",), 20.0)
    for _c in _CASES:                                    # the tuned variants (their own readings named)
        _row(f"{_c}-tuned/{_sch}", _c + "-tuned", _sch, TUNED_READINGS)
for _h, _hr in (("", {}), ("/difference", {"hdot_source": "difference"})):
    _row(f"iso/m300-i5e5/trim-prior{_h}/{_IT2}", "fahv-nominal", _IT2,
         {"mass_inertia": "m300-i5e5", "initial_condition": "trim-prior", **_hr}, duration=20.0)
# the trim gap: canard data varied on the m = 300 plant (the trim is what counts: 0.5 s runs)
for _name, _ov in (("CL_dc=0.2", dict(CL_dc=0.2)), ("CL_dc=3.0", dict(CL_dc=3.0)), ("CM_dc=0.5", dict(CM_dc=0.5)),
                   ("CM_dc=2.5", dict(CM_dc=2.5)), ("CD_dc2=0", dict(CD_dc2=0.0)), ("k_ec=0", dict(k_ec=0.0))):
    _row(f"trim/m300/{_name}", "fahv-nominal", _LU, {"mass_inertia": "m300-i5e5"}, as_overrides(vehicle_data(**_ov)),
         0.5)
_row("trim/m147.9/k_ec=0", "fahv-nominal", _LU, {}, as_overrides(vehicle_data(k_ec=0.0)), 0.5)


def compare(metrics: dict, scenario: Scenario) -> tuple[dict, dict]:
    """(ours, paper) from a run's metrics.json. TP prints the trim alpha at Table 1's V, h (Table 1: 0.021 rad) and
    the 500 ft/s and 1000 ft steps (Sec. 6); the steps reached are compared for completed 100 s runs only. ours also
    carries what the findings quote (TP prints no figure for them): errors after the transient (completed runs),
    the observer's hdot error and the time at the actuator limits."""
    tr = trim(TABLE1_RIGID[0], TABLE1_RIGID[1], scenario.plant_params)
    extra = metrics.get("extra", {})
    ok = metrics.get("status") == "ok"
    ours = {"trim alpha (rad)": tr.alpha}
    paper = {"trim alpha (rad)": TABLE1_RIGID[3]}
    final = extra.get("final")
    if ok and final and scenario.duration >= 100.0:
        ours["V step reached (ft/s)"] = final["V"] - TABLE1_RIGID[0]
        ours["h step reached (ft)"] = final["h"] - TABLE1_RIGID[1]
        paper["V step reached (ft/s)"] = scenario.setup.V_step
        paper["h step reached (ft)"] = scenario.setup.h_step
    after = extra.get("after_transient") if ok else None
    for key, name in (("V_rmse", "V RMSE (ft/s)"), ("h_rmse", "h RMSE (ft)"),
                      ("alpha_obs_rmse", "alpha obs RMSE (rad)")):
        ours[name] = after.get(key) if after else None
    ours["hdot error std (ft/s)"] = extra.get("hdot_error_std")
    limit = extra.get("time_at_limit_s", {})
    ours["phi at limit (s)"], ours["delta_e at limit (s)"] = limit.get("phi"), limit.get("delta_e")
    return ours, paper


def _m(row: dict, key: str, spec: str = ".3g") -> str:
    """A figure of a finished row (its metrics carry compare's ours), formatted; 'n/a' where missing."""
    v = (row.get("metrics") or {}).get(key)
    return "n/a" if not isinstance(v, (int, float)) or isinstance(v, bool) else format(v, spec)


def _outcome(row: dict) -> str:
    """'ok' or 'departs at T s' of a finished row."""
    if row.get("status") == "ok":
        return "ok"
    reason = str(row.get("reason", ""))
    if "t=" in reason:
        return "departs at " + reason.split("t=", 1)[1].split(" s", 1)[0].rstrip("0").rstrip(".") + " s"
    return str(row.get("status", "?"))


def _rmse(row: dict, key: str) -> str:
    return _m(row, {"V_rmse": "V RMSE (ft/s)", "h_rmse": "h RMSE (ft)"}[key])


def _trim(row: dict) -> str:
    return _m(row, "trim alpha (rad)", ".4f")


def _both(rows: list[dict], key: str) -> str:
    return f"{_outcome(rows[_AT[key + '/' + _IT2]])} (IT2) / {_outcome(rows[_AT[key + '/' + _LU]])} (baseline)"


def _pair(key: str) -> tuple[int, int]:
    return _AT[f"{key}/{_IT2}"], _AT[f"{key}/{_LU}"]


def _f_defaults(rows):
    parts = []
    for c in _CASES:
        a, b = rows[_AT[f"{c}/{_IT2}"]], rows[_AT[f"{c}/{_LU}"]]
        parts.append(f"{c}: {_outcome(a)}/{_outcome(b)}, V RMSE {_rmse(a, 'V_rmse')}/{_rmse(b, 'V_rmse')} ft/s, "
                     f"h RMSE {_rmse(a, 'h_rmse')}/{_rmse(b, 'h_rmse')} ft")
    return ("TP's Cases with its printed gains under the default readings (m 147.9 / Iyy 86 723, hdot from a sensor "
            "with the V channel's noise, Table 1 start), IT2/baseline, errors after the 10 s transient: "
            + "; ".join(parts) + ". TP prints no tracking figures, only plots.")


def _f_pitch(rows):
    def runs(key):
        return (f"{_both(rows, key)} with the hdot sensor, {_both(rows, key + '/difference')} with differenced h")

    return ("The departure with the printed gains is a pitch-authority effect, not k_gamma (printed gains, from trim, "
            f"20 s): m 300 / Iyy 5e5 {runs('iso/m300-i5e5/trim')}; Iyy 86 723 alone (m 300, so g_gamma unchanged) "
            f"{runs('iso/m300-i86723/trim')}; m 147.9 alone (Iyy 5e5) {runs('iso/m147.9-i5e5/trim')}.")


def _f_start(rows):
    return ("From Table 1's state the start offset is a second cause: with m 300 / Iyy 86 723, which flies from trim, "
            f"the nominal Case from Table 1 {_both(rows, 'iso/m300-i86723/table1')} with the hdot sensor and "
            f"{_both(rows, 'iso/m300-i86723/table1/difference')} with differenced h (trim alpha "
            f"{_trim(rows[_AT['iso/m300-i86723/table1/' + _IT2]])} rad against Table 1's 0.021).")


def _f_theta0(rows):
    def t(key):
        return _outcome(rows[_AT[key + "/" + _IT2]])

    return ("From trim on the m 300 / Iyy 5e5 plant the IT2 departure time depends on theta_k(0) and on the hdot "
            f"source: with differenced h it {t('iso/m300-i5e5/trim-prior/difference')} with theta(0) = theta' + "
            f"U[-1, 1] and {t('iso/m300-i5e5/trim/difference')} with TP's theta(0) ~ U[-1, 1]; with the hdot "
            f"sensor {t('iso/m300-i5e5/trim-prior')} and {t('iso/m300-i5e5/trim')}.")


def _f_noise(rows):
    def hstd(key):
        return _m(rows[_AT[key]], "hdot error std (ft/s)")

    def with_v(key):
        a, b = rows[_AT[f"{key}/{_IT2}"]], rows[_AT[f"{key}/{_LU}"]]
        return f"{_both(rows, key)} (V RMSE {_rmse(a, 'V_rmse')}/{_rmse(b, 'V_rmse')} ft/s)"

    return ("'The noisy case fails even at sigma_h = 0.1 ft' comes from differencing the noisy altitude: at 100 Hz "
            "the raw difference has sqrt(2) sigma_h / dt = 1414 ft/s of noise at sigma_h = 10 ft "
            f"({hstd('fahv-noisy/difference/' + _IT2)} ft/s after the 50 rad/s low-pass). Default mass, Case II noise: "
            f"hdot differenced {_both(rows, 'fahv-noisy/difference')}; hdot from its own sensor (sigma 5 ft/s) "
            f"{with_v('fahv-noisy')}; noise-free hdot sensor {with_v('fahv-noisy/sensor-exact')}. Tuned m 300 "
            f"variant, noise-free hdot sensor: sigma_h = 1 ft {with_v('iso/tuned/exact/h1')}, sigma_h = 3.16 ft "
            f"{with_v('iso/tuned/exact/h10')}, sigma_h = 10 ft {_both(rows, 'iso/tuned/exact/h100')}; hdot "
            f"differenced at sigma_h = 0.1 ft (hdot error {hstd('iso/tuned/difference/h0.01/' + _IT2)} ft/s) "
            f"{_both(rows, 'iso/tuned/difference/h0.01')}; sigma 5 ft/s hdot sensor at TP's noise "
            f"{_both(rows, 'fahv-noisy-tuned')}. (42) passes hdot noise to alpha_d0 with gain l_gamma / (g_gamma V): "
            "g_gamma is 0.070 1/s with m = 300, 0.142 1/s with m = 147.9.")


def _f_trim(rows):
    m300 = [rows[_AT[k]] for k in _AT if k.startswith("trim/m300/") and k != "trim/m300/k_ec=0"]
    vals = [(r.get("metrics") or {}).get("trim alpha (rad)") for r in m300]
    vals = [v for v in vals if isinstance(v, float)]
    span = f"{min(vals):.5f}-{max(vals):.5f}" if vals else "n/a"
    return ("The trim gap (alpha 0.0603 against TP's 0.021 rad) comes from TP's ganging rule k_ec = -C_L^de / C_L^dc, "
            "which cancels the control lift for any canard lift slope, together with m = 300: with the canard data "
            f"varied (C_L^dc 0.2-3.0, C_M^dc 0.5-2.5, C_D^dc2 0) the m 300 trim alpha stays in {span} rad; without "
            f"the canard (k_ec = 0) it is {_trim(rows[_AT['trim/m300/k_ec=0']])} rad (m 300) and "
            f"{_trim(rows[_AT['trim/m147.9/k_ec=0']])} rad (m 147.9); with the ganged canard and m 147.9, "
            f"{_trim(rows[_AT['fahv-nominal/' + _LU]])} rad.")


register_reproduction(Reproduction(
    paper=PAPER, citation=CITATION, rows=tuple(_ROWS), compare=compare,
    findings=(
        Finding(_f_defaults, tuple(i for c in _CASES for i in _pair(c))),
        Finding(_f_pitch, tuple(i for k in ("m300-i5e5", "m300-i86723", "m147.9-i5e5") for h in ("", "/difference")
                                for i in _pair(f"iso/{k}/trim{h}"))),
        Finding(_f_start, tuple(i for h in ("", "/difference") for k in ("table1", "trim")
                                for i in _pair(f"iso/m300-i86723/{k}{h}"))),
        Finding(_f_theta0, tuple(_AT[f"iso/m300-i5e5/{k}{h}/{_IT2}"] for k in ("trim-prior", "trim")
                                 for h in ("", "/difference"))),
        Finding(_f_noise, _pair("fahv-noisy/difference") + _pair("fahv-noisy") + _pair("fahv-noisy/sensor-exact")
                + _pair("iso/tuned/exact/h1") + _pair("iso/tuned/exact/h10") + _pair("iso/tuned/exact/h100")
                + _pair("iso/tuned/difference/h0.01") + _pair("fahv-noisy-tuned")),
        Finding(_f_trim, tuple(i for k, i in _AT.items() if k.startswith("trim/")) + (_AT["fahv-nominal/" + _LU],)),
    ),
))

__all__ = ["FahvSetup", "filtered_step", "uncertainty_deltas", "mass_params", "SCHEMES", "REFERENCE_NAMES"]

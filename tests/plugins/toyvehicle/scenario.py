"""Vehicle `toycart`: its record (view, limits, bound, telling axis, variations, actuators, environment, paper) and
its one scenario `cart-step`, in which the cart follows a step plus a sine with PD or P control, on MuJoCo or on the
analytic twin; its reproduction plan (one row, no paper figure to hold it to)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

import mjtestbed
from mjtestbed import ConfigError
from mjtestbed.experiments.readings import ReproRow, Reproduction, register_reproduction
from mjtestbed.experiments.scenario import Scenario
from mjtestbed.experiments.vehicle import Actuated, Analysis, Bound, Case, EnvSpec, TellingAxis, Vehicle
from mjtestbed.experiments.view import VehicleView, position_error_caption
from mjtestbed.models.actuators import ActuatorParams

from toyvehicle.plant import DISTURBANCE_NAMES, DISTURBANCE_UNITS, CartAnalytic, CartMujoco, CartParams
from toyvehicle.scheme import PD, PDGains

VEHICLE = "toycart"
REFERENCE_NAMES, REFERENCE_UNITS = ("x_d", "v_d"), ("m", "m/s")
PLANTS = {"mujoco": CartMujoco, "analytic": CartAnalytic}


@dataclass(frozen=True)
class CartSetup:
    """r(t) = step (t >= step_time) + amplitude sin(omega t) in m; a constant disturbance force (N) from t = 0;
    initial position (m) and velocity (m/s); position noise std (m)."""

    step: float = 0.3
    step_time: float = 0.2
    amplitude: float = 0.2
    omega: float = math.pi
    disturbance: float = 0.0
    initial_position: float = 0.0
    initial_velocity: float = 0.0
    noise_std: float = 0.0

    def __post_init__(self):
        for name, v in vars(self).items():
            if not math.isfinite(v):
                raise ConfigError(f"setup.{name}: must be finite, got {v!r}")
        if self.noise_std < 0:
            raise ConfigError(f"setup.noise_std: must be non-negative, got {self.noise_std!r}")


def reference(setup: CartSetup):
    """r(t) -> (x_d, v_d) (2,)."""

    def r(t: float) -> np.ndarray:
        s = setup
        return np.array([s.step * (t >= s.step_time) + s.amplitude * math.sin(s.omega * t),
                         s.amplitude * s.omega * math.cos(s.omega * t)])

    return r


def _analysis() -> Analysis:
    """Tracking x against x_d, the velocity estimate against v; no events."""
    return Analysis(tracking=lambda ts: {"x": (ts["x"][:, 0], ts["r"][:, 0])},
                    estimation=lambda ts: {"v": (ts["sig/v_hat"][:, 0], ts["x"][:, 1])},
                    events=lambda ts: {})


def build(scn: Scenario) -> Case:
    """The plant the scenario names, PD (or P: kd = 0), r(t), the constant disturbance force, the position noise."""
    s: CartSetup = scn.setup
    gains = scn.scheme_params if scn.scheme == "pd" else replace(scn.scheme_params, kd=0.0)
    force = np.array([s.disturbance])
    return Case(PLANTS[scn.plant](scn.plant_params), PD(gains, scn.dt), np.array([s.initial_position,
                s.initial_velocity]), reference(s), REFERENCE_NAMES, lambda t: force, DISTURBANCE_NAMES,
                np.array([s.noise_std]) if s.noise_std > 0 else None, _analysis(),
                reference_position=lambda r: np.array([r[0], 0.0, 0.0]), reference_units=REFERENCE_UNITS,
                disturbance_units=DISTURBANCE_UNITS)


def cart_step() -> Scenario:
    return Scenario(
        name="cart-step", vehicle=VEHICLE,
        description="A cart on a spring and damper (1 kg, 4 N/m, 0.4 N s/m) follows a 0.3 m step plus a 0.2 m sine "
                    "under PD or P control",
        source="toyvehicle test plug-in: mass, stiffness and damping of cart.xml; gains by pole placement",
        plants=tuple(PLANTS), schemes=("pd", "p"), plant="mujoco", scheme="pd",
        duration=4.0, dt=0.01, transient=1.5, seed=0,
        plant_params=CartParams(), nominal=CartParams(), scheme_params=PDGains(), setup=CartSetup())


def _compare(metrics: dict, scenario) -> tuple[dict, dict]:
    """Ours: the position RMSE after the transient (m); the plan holds no paper figure."""
    return {"x RMSE (m)": metrics["tracking"]["rmse_after_transient"].get("x")}, {}


def _view_reference(s, info):
    """The reference position x_d on the slide (the world x axis)."""
    i = info.index("r", "x_d")
    return None if i is None else np.array([float(s.r[i]), 0.0, 0.0])


RECORD = Vehicle(
    name=VEHICLE, build=build,
    view=VehicleView(asset=("toyvehicle", "cart.xml"), root_joint="slide", arena="ground", camera=f"{VEHICLE}/side",
                     length=0.4, floor_z=-0.11, deck_cell=0.25, extent=3.0,
                     fixed_camera=((0.2, -2.6, 0.7), (0.2, 0.0, 0.0)),
                     cameras=(("side", (0.3, -1.6, 0.45), (0.0, 0.0, 0.0)),),
                     reference=_view_reference, caption=position_error_caption),
    papers=(VEHICLE,),
    nominal=CartParams,
    abbreviations={"PD": "proportional-derivative (control)"},
    input_limits=lambda scn: [(-scn.plant_params.force_limit, scn.plant_params.force_limit)],
    bound=Bound("tracking.rmse_after_transient", ("x",), 0.1, "m",
                "position RMSE after the transient within 10 cm (PD meets it on cart-step)"),
    telling_axis=TellingAxis("cart-step", "setup.disturbance=0:4:3", "a constant force on the cart (N)"),
    variations={"cart-step": ("plant_params.mass=pct(20)", "plant_params.stiffness=pct(20)",
                              "plant_params.damping=pct(50)")},
    actuators=Actuated("cart-step-actuated", "cart-step", ActuatorParams(
        coordinates="direct", lower=(-8.0,), upper=(8.0,), rate=(200.0,), time_constant=(0.02,),
        source="assumed: a motor of +/-8 N, 200 N/s, 20 ms lag")),
    env=EnvSpec("mjtestbed/ToyCart-v0", "cart-step", ((0, 0, 0.1),), note="x against x_d, scaled by 0.1 m"),
)


def register() -> None:
    mjtestbed.register_vehicle(RECORD)
    mjtestbed.register_scenario("cart-step")(cart_step)
    register_reproduction(Reproduction(paper=VEHICLE, citation="none: a test vehicle", rows=(ReproRow("cart-step"),),
                                       compare=_compare))

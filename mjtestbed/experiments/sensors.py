"""Sensor models between a plant's outputs and its scheme: per measured channel a sample rate with the last sample
held, a constant bias and a bias random walk, white noise of a given density, quantisation, a transport delay and
dropouts with the last value held. Off by default: the papers' white noise (Case.noise_std) is what a run measures
unless the scenario names one of its vehicle's sensor sets (`sensors.set`).

Discrete forms (the standard continuous IMU noise model sampled at the sensor's period T_s = P dt, as in
J. Rehder et al., "Extending kalibr: Calibrating the extrinsics of multiple IMUs and of individual axes", ICRA 2016,
and its 'IMU Noise Model'): white noise of density N (unit/sqrt(Hz)) has per-sample standard deviation N/sqrt(T_s);
a bias random walk of density B (unit/sqrt(s)) steps by B sqrt(T_s) N(0, 1) per sample, so Var b(t) = B^2 t.

The sensor samples at ticks k = 0 (mod P), P = round(1 / (rate dt)) >= 1 control ticks, from the true output of
tick k - D, D = round(delay / dt) (the first output before that); it holds its last value between samples and when
a sample is lost (probability `dropout` per sample; the first sample is never lost). A channel the set does not
model keeps the paper's noise; a modelled channel gets only its sensor's. All draws are made when the run starts
(one generator, the scenario's 'sensors' stream): no per-tick allocation, the same numbers on every path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from mjtestbed.errors import ConfigError, check_finite
from mjtestbed.experiments.sensors_kernels import sensor_tick


@dataclass(frozen=True)
class Channel:
    """One measured channel's sensor, in the channel's own unit (u).

    rate: Hz (0: every control tick). bias: u. walk: bias random-walk density, u/sqrt(s). density: white-noise
    density, u/sqrt(Hz). quantum: resolution, u (0: none). delay: transport delay, s. dropout: probability that a
    sample is lost, [0, 1). source: where the numbers come from, or the assumption.
    """

    rate: float = 0.0                      # Hz
    bias: float = 0.0
    walk: float = 0.0
    density: float = 0.0
    quantum: float = 0.0
    delay: float = 0.0                     # s
    dropout: float = 0.0                   # 1
    source: str = "assumed"

    def __post_init__(self):
        nums = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "source"}
        check_finite("sensors.channels", **nums)
        for name, v in nums.items():
            if name != "bias" and v < 0:
                raise ConfigError(f"sensors.channels: {name} must be >= 0, got {v}")
        if self.dropout >= 1.0:
            raise ConfigError(f"sensors.channels: dropout must be below 1, got {self.dropout}")


@dataclass(frozen=True)
class SensorSet:
    """A vehicle's named sensor set: {plant output name: Channel}, with a line on what it is."""

    name: str
    description: str
    channels: dict


@dataclass(frozen=True)
class SensorSettings:
    """Scenario field `sensors`. set: the name of one of the vehicle's sensor sets ('': none, the paper's white
    noise). noise_scale, walk_scale, bias_scale: factors on every channel's white-noise density, bias walk and
    constant bias (envelope axes). dropout, delay: when not None, every channel's dropout probability and delay (s).
    channels: {output name: {Channel field: value}} per-channel overrides, e.g. {"phi": {"walk": 0.001}}."""

    set: str = ""
    noise_scale: float = 1.0               # -
    walk_scale: float = 1.0                # -
    bias_scale: float = 1.0                # -
    dropout: float | None = None           # 1
    delay: float | None = None             # s
    channels: dict = field(default_factory=dict)

    def __post_init__(self):
        check_finite("sensors", noise_scale=self.noise_scale, walk_scale=self.walk_scale,
                     bias_scale=self.bias_scale)
        if min(self.noise_scale, self.walk_scale) < 0:
            raise ConfigError(f"sensors: noise_scale and walk_scale must be >= 0, got {self.noise_scale}, "
                              f"{self.walk_scale}")
        if self.dropout is not None and not 0.0 <= self.dropout < 1.0:
            raise ConfigError(f"sensors.dropout: must lie in [0, 1), got {self.dropout}")
        if self.delay is not None and not (math.isfinite(self.delay) and self.delay >= 0):
            raise ConfigError(f"sensors.delay: must be a non-negative number of seconds, got {self.delay}")
        names = {f.name for f in fields(Channel)} - {"source"}
        for ch, over in self.channels.items():
            bad = set(over) - names if isinstance(over, dict) else {"(not an object)"}
            if bad:
                raise ConfigError(f"sensors.channels.{ch}: unknown field(s) {', '.join(sorted(bad))}; allowed: "
                                  f"{', '.join(sorted(names))}")

    @property
    def on(self) -> bool:
        return bool(self.set)


SETS: dict[tuple[str, str], SensorSet] = {}


def register_sensor_set(vehicle: str, sset: SensorSet) -> SensorSet:
    """Register a vehicle's sensor set under its name (scenario field sensors.set)."""
    SETS[(vehicle, sset.name)] = sset
    return sset


def sensor_sets(vehicle: str) -> dict[str, SensorSet]:
    """The vehicle's sensor sets by name."""
    return {name: s for (v, name), s in SETS.items() if v == vehicle}


def resolve(settings: SensorSettings, vehicle: str, output_names) -> dict[str, Channel]:
    """{output name: Channel} of the settings' set with its scales and overrides applied, for the channels the plant
    outputs (a set's sensor of an unmeasured state, e.g. a DVL, is left out); ConfigError for an unknown set or an
    override of a channel the plant does not output."""
    sset = SETS.get((vehicle, settings.set))
    if sset is None:
        raise ConfigError(f"sensors.set: {settings.set!r} is not a sensor set of {vehicle}; known: "
                          f"{', '.join(sorted(sensor_sets(vehicle))) or 'none'}")
    bad = [k for k in settings.channels if k not in output_names]
    if bad:
        raise ConfigError(f"sensors.channels: {', '.join(bad)} not an output of the plant; outputs: "
                          f"{', '.join(output_names)}")
    out = {}
    for name in output_names:
        if name not in sset.channels and name not in settings.channels:
            continue
        ch = sset.channels.get(name, Channel())
        ch = replace(ch, density=ch.density * settings.noise_scale, walk=ch.walk * settings.walk_scale,
                     bias=ch.bias * settings.bias_scale)
        if settings.dropout is not None:
            ch = replace(ch, dropout=settings.dropout)
        if settings.delay is not None:
            ch = replace(ch, delay=settings.delay)
        out[name] = replace(ch, **settings.channels.get(name, {}))
    return out


class SensorModel:
    """The sensors of one run: measure(y) per tick (the k-th call is tick k) -> the measurement (one buffer).

    channels: {output name: Channel}; output_names: the plant's; dt: control period (s); n_ticks: the run's
    ticks (draws for n_ticks + 1 measurements); rng: a numpy Generator."""

    def __init__(self, channels: dict, output_names, dt: float, n_ticks: int, rng: np.random.Generator):
        names = list(output_names)
        chs = list(channels.values())
        self.names = tuple(channels)
        self.idx = np.array([names.index(n) for n in channels], dtype=np.int64)
        self.period = np.array([max(1, round(1.0 / (c.rate * dt))) if c.rate > 0 else 1 for c in chs],
                               dtype=np.int64)
        self.delay = np.array([round(c.delay / dt) for c in chs], dtype=np.int64)
        ts = self.period * dt
        self.sw = np.array([c.density for c in chs]) / np.sqrt(ts)
        self.sb = np.array([c.walk for c in chs]) * np.sqrt(ts)
        self.b0 = np.array([c.bias for c in chs], dtype=float)
        self.quantum = np.array([c.quantum for c in chs], dtype=float)
        self.p_drop = np.array([c.dropout for c in chs], dtype=float)
        nc = len(chs)
        self.normals = rng.standard_normal((n_ticks + 1, nc, 2))
        self.uniforms = rng.random((n_ticks + 1, nc))
        self.ring = np.zeros((int(self.delay.max(initial=0)) + 1, nc))
        self.walk = np.zeros(nc)
        self.held = np.zeros(nc)
        self.out = np.zeros(len(names))
        self.k = 0
        self.modelled = np.zeros(len(names), dtype=bool)
        self.modelled[self.idx] = True

    def measure(self, y) -> np.ndarray:
        """The measurement of the next tick from the true output y (ny,) (a new array, as plant.output() gives)."""
        sensor_tick(self.k, np.asarray(y, dtype=float), self.idx, self.period, self.delay, self.sw, self.sb,
                    self.b0, self.quantum, self.p_drop, self.ring, self.walk, self.held, self.normals,
                    self.uniforms, self.out)
        self.k += 1
        return self.out.copy()


def sensor_model(settings: SensorSettings, vehicle: str, output_names, dt: float, n_ticks: int,
                 rng: np.random.Generator) -> SensorModel | None:
    """The run's SensorModel, or None when the settings name no set (the paper's white noise alone)."""
    if not settings.on:
        return None
    return SensorModel(resolve(settings, vehicle, tuple(output_names)), output_names, dt, n_ticks, rng)


# The rate gyro every vehicle's set uses: the ADIS16448 figures of the RotorS IMU model (F. Furrer et al., "RotorS --
# A Modular Gazebo MAV Simulator Framework", Robot Operating System (ROS), Springer 2016; its gazebo_imu_plugin takes
# twice the Analog Devices ADIS16448 datasheet values): noise density 2 x 0.0097 deg/s/sqrt(Hz) = 3.39e-4
# rad/s/sqrt(Hz), bias random walk 2 x 4 deg/h/sqrt(h) = 3.88e-5 rad/s/sqrt(s), turn-on bias sigma 0.5 deg/s (here
# a constant bias of that size); resolution 0.04 deg/s = 6.98e-4 rad/s (ADIS16448 datasheet, 25 LSB per deg/s).
# Sampled at 500 Hz (assumed; the part outputs up to 819.2 samples/s), no delay or dropouts (assumed).
GYRO = Channel(rate=500.0, bias=8.73e-3, walk=3.88e-5, density=3.39e-4, quantum=6.98e-4,
               source="RotorS ADIS16448 IMU model (Furrer et al. 2016); ADIS16448 datasheet resolution")


def gyro(rate: float = GYRO.rate, sign: float = 1.0) -> Channel:
    """GYRO at another sample rate (Hz) and with its constant bias of the given sign."""
    return replace(GYRO, rate=rate, bias=sign * GYRO.bias)


def measured_by(base, name: str, sensor_set: str, what: str, source: str):
    """The scenario `base` renamed `name` and measured through the vehicle's sensor set `sensor_set` (what: the
    sensors in words; source: where their figures come from), its description and source saying so."""
    return replace(base, name=name, sensors=SensorSettings(set=sensor_set),
                   description=f"{base.description}; measured by {what} (sensor set {sensor_set})",
                   source=f"{base.source}; sensors: {source}")

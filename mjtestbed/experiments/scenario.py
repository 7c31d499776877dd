"""The Scenario data model: frozen dataclasses, validated on construction, overridable with `path=value`.

A Scenario is plain data. Vehicle-specific parts (plant parameters, scheme gains, setup: reference, disturbance,
initial state, noise) are frozen dataclasses of their own that validate themselves in ``__post_init__``.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import types
import typing
from dataclasses import dataclass, field
from typing import Any

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.sensors import SensorSettings
from mjtestbed.models.actuators import ActuatorParams


# Other names accepted for a plant kind: `analytic` is every vehicle's analytic twin, which the UUV scenarios call
# `fossen` (Fossen's marine-craft equations); either name selects it, the scenario's own name is recorded.
PLANT_ALIASES = {"analytic": "fossen"}


@dataclass(frozen=True)
class Scenario:
    """One closed-loop experiment.

    name: registry name. vehicle: which plant family builds it. plants/schemes: the allowed choices.
    duration, dt, transient: seconds (run length, control period, start of the "after transient" window).
    seed: one integer from which every random stream derives. paper: the paper's reported figures (for display).
    actuators: the actuator model between scheme and plant (models/actuators.py; none by default, as in the papers).
    sensors: the sensor models between plant and scheme (experiments/sensors.py; none by default: the papers' noise).
    plant_params: the true plant's parameters, the plant's alone. nominal: the nominal model, the model knowledge
    every scheme is given instead (an instance of the vehicle's Vehicle.nominal class, its fields and units
    documented there; None for a vehicle that declares none). A mismatch between the two is model error, studied
    either way: `--set plant_params.mass=2.4` changes the truth, `--set nominal.mass=2.4` the schemes' belief.
    """

    name: str
    vehicle: str
    description: str
    source: str
    plants: tuple[str, ...]
    schemes: tuple[str, ...]
    plant: str
    scheme: str
    duration: float
    dt: float
    transient: float
    seed: int
    plant_params: Any
    scheme_params: Any
    setup: Any
    paper: dict = field(default_factory=dict)
    actuators: ActuatorParams = ActuatorParams()
    sensors: SensorSettings = SensorSettings()
    nominal: Any = None

    def __post_init__(self):
        alias = PLANT_ALIASES.get(self.plant)
        if self.plant not in self.plants and alias in self.plants:
            object.__setattr__(self, "plant", alias)        # one canonical name is recorded (config.json)
        # 'package.module:Factory' names a plug-in, checked when the case is built (experiments.plugins)
        if self.plant not in self.plants and ":" not in self.plant:
            raise ConfigError(f"plant: {self.plant!r} is not available for {self.name}; allowed: {', '.join(self.plants)}, "
                             "or package.module:Factory")
        if self.scheme not in self.schemes and ":" not in self.scheme:
            raise ConfigError(
                f"scheme: {self.scheme!r} is not available for {self.name}; allowed: {', '.join(self.schemes)}, "
                "or package.module:Factory")
        for name in ("duration", "dt"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}: must be a positive finite number of seconds, got {v!r}")
        if self.dt > self.duration:
            raise ConfigError(f"dt: {self.dt} s is longer than the duration {self.duration} s")
        if not (isinstance(self.transient, (int, float)) and math.isfinite(self.transient) and self.transient >= 0):
            raise ConfigError(f"transient: must be a non-negative number of seconds, got {self.transient!r}")
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ConfigError(f"seed: must be a non-negative integer, got {self.seed!r}")

    @property
    def n_ticks(self) -> int:
        """Number of control ticks: round(duration / dt)."""
        return int(round(self.duration / self.dt))

    @property
    def label(self) -> str:
        """What every figure's title names: 'scenario / scheme on plant'."""
        return f"{self.name} / {self.scheme} on {self.plant}"

    def to_dict(self) -> dict:
        """JSON-ready fully resolved scenario (tuples become lists)."""
        return dataclasses.asdict(self)


def _parse_value(text: str) -> Any:
    """JSON if it parses ('2', '[1, 2]', 'null', 'true'), a comma list of numbers, else the raw string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        pass
    if "," in text:
        try:
            return [_number(p) for p in text.split(",")]
        except ValueError:
            pass
    try:
        return _number(text)
    except ValueError:
        return text


def _number(text: str) -> int | float:
    """'3' -> 3, '0.5' -> 0.5, 'nan'/'inf' -> float (so validation can name them), else ValueError."""
    text = text.strip()
    try:
        return int(text)
    except ValueError:
        return float(text)


def _coerce(value: Any, hint: Any, path: str) -> Any:
    """Convert a parsed value to the annotated field type, or raise ConfigError naming path."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return _coerce(value, a, path)
            except ConfigError as e:
                errors.append(str(e))
        raise ConfigError(errors[0] if errors else f"{path}: cannot take {value!r}")
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{path}: expected a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{path}: expected an integer, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{path}: expected true or false, got {value!r}")
        return value
    if hint is str:
        return str(value)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            value = [value]
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{path}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{path}: expected {len(args)} values, got {len(value)}: {value!r}")
        return tuple(_coerce(v, a, f"{path}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if hint is dict or origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{path}: expected a JSON object, got {value!r}")
        return value
    return value


def _broadcast(value: Any, current: Any) -> Any:
    """A single number given to a field that holds a vector of numbers becomes that many copies (so
    `scheme_params.sigma=0.05` sets every channel); anything else is returned unchanged."""
    if (isinstance(value, (int, float)) and not isinstance(value, bool) and isinstance(current, tuple)
            and len(current) > 1 and all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in current)):
        return [value] * len(current)
    return value


@functools.lru_cache(maxsize=None)
def _hints(cls: type) -> dict:
    """typing.get_type_hints of a settings class, once per class (the --set of every sample reads them)."""
    return typing.get_type_hints(cls)


def _replace(obj: Any, keys: list[str], value: Any, path: str) -> Any:
    if not dataclasses.is_dataclass(obj):
        raise ConfigError(f"{path}: {'.'.join(keys)} does not lead into a group of settings")
    names = [f.name for f in dataclasses.fields(obj)]
    key = keys[0]
    if key not in names:
        raise ConfigError(f"{path}: unknown field {key!r}; allowed: {', '.join(names)}")
    if len(keys) > 1:
        new = _replace(getattr(obj, key), keys[1:], value, path)
    else:
        hint = _hints(type(obj))[key]
        current = getattr(obj, key)
        if dataclasses.is_dataclass(current):
            raise ConfigError(f"{path}: {key} is a group; set one of its fields: "
                              f"{', '.join(f.name for f in dataclasses.fields(current))}")
        new = _coerce(_broadcast(value, current), hint, path)
    try:
        return dataclasses.replace(obj, **{key: new})
    except ConfigError:
        raise
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{path}: {e}") from None


def set_field(scenario: Scenario, path: str, value: Any) -> Scenario:
    """The scenario with the field at dotted `path` set to `value` (converted to the field's type, a single number
    broadcast to a vector field) and re-validated; ConfigError names the path."""
    return _replace(scenario, path.split("."), value, path)


def apply_overrides(scenario: Scenario, overrides: list[str]) -> Scenario:
    """Apply `path=value` overrides (e.g. 'scheme_params.rho=0.02', 'setup.initial_position=1,2,0.5'); a single
    number given to a vector field is broadcast to every element.

    Every resulting dataclass re-validates; errors name the path and what is allowed.
    """
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected path=value")
        path, text = item.split("=", 1)
        path = path.strip()
        if not path:
            raise ConfigError(f"--set {item!r}: empty path")
        scenario = set_field(scenario, path, _parse_value(text.strip()))
    return scenario


def rng(seed: int, purpose: str):
    """An independent numpy Generator for one purpose ('sensor', 'scheme-init', ...), derived from the seed."""
    import zlib

    import numpy as np

    return np.random.default_rng([seed, zlib.crc32(purpose.encode())])


def world_draws(scenario: Scenario) -> tuple[str, ...]:
    """What the world models draw from the seed, for a vehicle's `draws` (experiments.vehicle.Vehicle): Dryden
    turbulence (setup.wind, models.turbulence), a Gauss-Markov current (setup.current, models.current) and a
    sensor set (sensors: noise, bias walk, dropout; experiments.sensors), where the scenario has them on."""
    wind = getattr(scenario.setup, "wind", None)
    current = getattr(scenario.setup, "current", None)
    sensors = getattr(scenario, "sensors", None)
    drawn = (("Dryden turbulence", wind is not None and wind.turbulent),
             ("current", current is not None and (current.speed_std > 0 or current.direction_std > 0)),
             ("sensor models", sensors is not None and bool(sensors.set)))
    return tuple(name for name, on in drawn if on)

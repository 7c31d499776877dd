"""Scenario files: a registered scenario, its `--set` overrides and extra requirements in one TOML file.

    base = "quadrotor-tuned"        # required: a registered scenario (mjtestbed list)
    plant = "analytic"              # optional, as --plant, --scheme, --duration (s), --seed
    scheme = "paper"
    duration = 20.0
    seed = 3

    [set]                           # any --set PATH = VALUE; nested tables join into the path
    "scheme_params.rho" = 0.02
    setup.initial_position = [1.0, 2.0, 0.0]

    [actuators]                     # shortcuts: actuators.*, setup.wind.*, setup.current.*, sensors.*
    [wind]
    [current]
    [sensors]

    [require]                       # as --require NAME[UNIT]=FORMULA
    x_err = { unit = "m", formula = "always[10,40] |x/x - r/r_x| <= 0.05" }
    settled = "eventually[0,5] |x/x - r/r_x| <= 0.1"

Numbers, booleans and arrays are taken as they are; a string is read as `--set` text is (so "null" is null,
"1,2,0" a vector and '{"phi": {"walk": 0.001}}' the JSON object a field such as sensors.channels holds). The file becomes --set text (`overrides`), so every sweep, envelope, compare or falsify sample
rebuilds from it; a --set on the command line applies after the file's. Errors (ConfigError) name the file, the
line and the field. Nothing in the file is evaluated.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import scenario_from_options
from mjtestbed.experiments.requirements import parse_require
from mjtestbed.experiments.scenario import Scenario, apply_overrides

TOP = ("base", "plant", "scheme", "duration", "seed")
TABLES = {"set": "", "actuators": "actuators.", "wind": "setup.wind.", "current": "setup.current.",
          "sensors": "sensors.", "require": None}
_OPTIONS = TOP[1:]
_FIXED = ("name", "vehicle", "description", "source", "plants", "schemes", "paper", "readings")


@dataclass(frozen=True)
class ScenarioFile:
    """A read scenario file. base: the registered scenario's name; plant, scheme, duration (s), seed: None where
    the file does not set them; overrides: 'PATH=VALUE' text in the file's order; requirements: 'NAME[UNIT]=FORMULA'
    text."""

    path: Path
    base: str
    plant: str | None
    scheme: str | None
    duration: float | None
    seed: int | None
    overrides: tuple[str, ...]
    requirements: tuple[str, ...]


def is_scenario_file(name: str) -> bool:
    """Whether a SCENARIO argument names a scenario file (it ends in .toml)."""
    return str(name).lower().endswith(".toml")


def _key_lines(text: str) -> dict[tuple[str, ...], int]:
    """{key path: 1-based line} of every table header and `key = value` line (for error messages)."""
    lines: dict[tuple[str, ...], int] = {}
    table: tuple[str, ...] = ()
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        header = re.match(r"^\[\[?([^\]]+)\]\]?", line)
        if header:
            table = _split_key(header[1])
            lines.setdefault(table, n)
            continue
        key, eq, _ = _partition(line)
        if eq:
            lines.setdefault(table + _split_key(key), n)
    return lines


def _partition(line: str) -> tuple[str, str, str]:
    """line split at its first '=' outside quotes."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            quote = None if c == quote else quote
        elif c in "\"'":
            quote = c
        elif c == "=":
            return line[:i], "=", line[i + 1:]
    return line, "", ""


def _split_key(key: str) -> tuple[str, ...]:
    """A TOML key ('a.b', '"a.b".c') as its parts."""
    parts, buf, quote = [], "", None
    for c in key.strip():
        if quote:
            if c == quote:
                quote = None
            else:
                buf += c
        elif c in "\"'":
            quote = c
        elif c == ".":
            parts.append(buf.strip())
            buf = ""
        else:
            buf += c
    return tuple(parts + [buf.strip()])


def _text(value) -> str:
    """A TOML value as --set text: strings as they are, the rest as JSON (exact for floats)."""
    if isinstance(value, str):
        return value
    try:
        return json.dumps(value)
    except TypeError:
        raise ConfigError(f"expected a number, boolean, string or array, got {value!r}") from None


def _flatten(table: dict, prefix: tuple[str, ...]):
    """(key path, value) of every value in nested tables."""
    for k, v in table.items():
        if isinstance(v, dict):
            yield from _flatten(v, prefix + (k,))
        else:
            yield prefix + (k,), v


def _requirement(name: str, value) -> str:
    if isinstance(value, str):
        return f"{name}={value}"
    if isinstance(value, dict) and set(value) <= {"unit", "formula"} and isinstance(value.get("formula"), str):
        unit = value.get("unit")
        return f"{name}[{unit}]={value['formula']}" if unit else f"{name}={value['formula']}"
    raise ConfigError("expected a formula string or { unit = \"UNIT\", formula = \"FORMULA\" }")


def read(path) -> ScenarioFile:
    """Read and check a scenario file (the module docstring gives its schema): its base scenario is built with the
    file's settings one by one, so a bad field or value is reported at its line. ConfigError: 'FILE:LINE: FIELD:
    what is wrong'."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ConfigError(f"{path}: cannot read the scenario file ({e.strerror})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: {e}") from None
    lines = _key_lines(text)

    def fail(key: tuple[str, ...], message: str):
        line = lines.get(key) or lines.get(key[:1])
        raise ConfigError(f"{path}:{line or '?'}: {'.'.join(key)}: {message}")

    for k, v in doc.items():
        if k not in TOP and k not in TABLES:
            fail((k,), f"unknown field; allowed: {', '.join(TOP)} and the tables {', '.join(TABLES)}")
        if k in TABLES and not isinstance(v, dict):
            fail((k,), "expected a table ([" + k + "])")
    if not isinstance(doc.get("base"), str):
        raise ConfigError(f"{path}:{lines.get(('base',), 1)}: base: required, the name of a registered scenario "
                          "(mjtestbed list)")
    options = {k: doc.get(k) for k in _OPTIONS}
    for k in ("base",) + _OPTIONS:            # one at a time, so that an error names its line
        try:
            scenario_from_options(doc["base"], **({} if k == "base" else {k: options[k]}))
        except ConfigError as e:
            fail((k,), str(e))
    scn = scenario_from_options(doc["base"], **options)
    overrides, seen = [], {}
    for table, prefix in TABLES.items():
        if prefix is None:
            continue
        for key, value in _flatten(doc.get(table, {}), (table,)):
            field_path = prefix + ".".join(key[1:])
            if field_path in seen:
                fail(key, f"{field_path} is also set by {'.'.join(seen[field_path])}")
            seen[field_path] = key
            try:
                item = f"{field_path}={_text(value)}"
                scn = apply_overrides(scn, [item])
            except ConfigError as e:
                fail(key, str(e))
            overrides.append(item)
    requirements = []
    for name, value in doc.get("require", {}).items():
        try:
            item = _requirement(name, value)
            parse_require(item)
        except ConfigError as e:
            fail(("require", name), str(e))
        requirements.append(item)
    return ScenarioFile(path, doc["base"], options["plant"], options["scheme"],
                        None if options["duration"] is None else float(options["duration"]), options["seed"],
                        tuple(overrides), tuple(requirements))


# ---------------------------------------------------------------------------------------------------------- writing

def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def _toml_value(v) -> str:
    """A JSON value as TOML (null as the --set text "null", an object as its JSON text; floats exact; non-finite
    as nan/inf)."""
    if v is None:
        return '"null"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):                 # a field that holds a JSON object (sensors.channels): its --set text
        return json.dumps(json.dumps(v))
    raise ConfigError(f"cannot write {v!r} to a scenario file")


def _differences(obj, base: dict, conf: dict, prefix: str):
    """('PATH', value) of every setting in conf (a config.json part) that differs from the scenario obj (base: its
    to_dict()), walking obj's groups of settings."""
    for f in dataclasses.fields(obj):
        if prefix == "" and f.name in _FIXED + TOP[1:]:
            continue
        if f.name not in conf:
            raise ConfigError(f"config: {prefix}{f.name} missing (written by another version of mjtestbed?)")
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value) and isinstance(conf[f.name], dict):
            yield from _differences(value, base[f.name], conf[f.name], f"{prefix}{f.name}.")
        elif json.dumps(base[f.name]) != json.dumps(conf[f.name]):
            yield f"{prefix}{f.name}", conf[f.name]


def dumps(config: dict, requirements=()) -> str:
    """A run's config.json (scenario.to_dict(), as `mjtestbed run` writes it) as scenario-file text: its base, plant,
    scheme, duration and seed, and under [set] every field that differs from the registered scenario's; plus
    `requirements` ('NAME[UNIT]=FORMULA' text) under [require]. Read back, it builds the same scenario (checked
    here: ConfigError naming the fields that would differ)."""
    options = {k: config[k] for k in ("plant", "scheme", "duration", "seed")}
    base_scn = scenario_from_options(config["name"], **options)
    sets = list(_differences(base_scn, base_scn.to_dict(), config, ""))
    out = [f"base = {_toml_value(config['name'])}"] + [f"{k} = {_toml_value(v)}" for k, v in options.items()]
    if sets:
        out += ["", "[set]"] + [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in sets]
    if requirements:
        out += ["", "[require]"]
        for text in requirements:
            r = parse_require(text)
            out.append(f"{_toml_key(r.name)} = {{ unit = {json.dumps(r.unit)}, formula = {json.dumps(r.formula)} }}")
    text = "\n".join(out) + "\n"
    rebuilt = scenario_from_options(config["name"], **options,
                                    overrides=[f"{k}={_text(v)}" for k, v in tomllib.loads(text).get("set", {}).items()])
    _check_same(rebuilt, config)
    return text


def _check_same(scn: Scenario, config: dict) -> None:
    got = scn.to_dict()
    wrong = [k for k in got if k not in _FIXED and json.dumps(got[k]) != json.dumps(config.get(k))]
    if wrong:
        raise ConfigError(f"config: {', '.join(wrong)} cannot be written as --set values")

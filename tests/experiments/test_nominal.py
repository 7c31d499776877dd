"""One nominal model per scheme: plant_params is the truth, the scenario's nominal the only model a scheme sees;
describe; a user scheme's declared parameters; one reset per run."""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import mjtestbed
from mjtestbed import api
from mjtestbed.cli import main
from mjtestbed.errors import ConfigError
from mjtestbed.experiments import plugins, registry
from tests import toyplugin
from tests.experiments.user_scheme import Hover, HoverGains

USER = "tests.experiments.user_scheme:Hover"


def _scaled(params):
    """params with every float field (and tuple of floats) scaled by 1.1, one at a time where the result is valid:
    a plant that differs from the nominal model in every parameter it can."""
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        if isinstance(v, float):
            new = v * 1.1 if v else 0.1
        elif isinstance(v, tuple) and v and all(isinstance(x, float) for x in v):
            new = tuple(x * 1.1 if x else 0.1 for x in v)
        else:
            continue
        try:
            params = dataclasses.replace(params, **{f.name: new})
        except (ConfigError, ValueError):
            pass
    return params


def _outputs(scn, scheme_name, y0=None, ticks=4):
    """The first inputs of the scheme built for scn, on one fixed output and the reference: (u per tick, y0)."""
    case = registry.build_case(dataclasses.replace(scn, scheme=scheme_name))
    case.plant.reset(case.x0)
    y = case.plant.output() if y0 is None else y0
    scheme = case.scheme
    scheme.reset(0.0, y)
    us = [np.array(scheme.step(k * scn.dt, y, case.reference(k * scn.dt)), dtype=float) for k in range(ticks)]
    return np.array(us), y


def _schemes():
    """(vehicle, scenario, scheme) for every registered scheme of every vehicle (the toy plug-in's included)."""
    with toyplugin.installed():
        out = []
        for v in registry.vehicles():
            scn = registry.get_scenario(registry.first_scenario(v.name))
            out += [(v.name, scn.name, s) for s in scn.schemes]
        return out


SCHEMES = _schemes()


@pytest.fixture(scope="module", autouse=True)
def toy():
    with toyplugin.installed():
        yield


def test_every_vehicle_and_scheme_is_covered():
    names = {(v, s) for v, _, s in SCHEMES}
    for expected in (("quadrotor", "cascaded-pid"), ("quadrotor", "se3-geometric"), ("uuv", "los-pid"),
                     ("uuv", "nn-observer-ppc-etc"), ("fahv", "luenberger-cfb"), ("nsv", "tsm"), ("toycart", "pd")):
        assert expected in names
    assert {v for v, _, _ in SCHEMES} >= {"quadrotor", "uuv", "fahv", "nsv", "toycart"}


@pytest.mark.parametrize("vehicle, scenario, scheme", SCHEMES, ids=[f"{v}-{s}" for v, _, s in SCHEMES])
def test_plant_params_never_reach_a_scheme(vehicle, scenario, scheme):
    """Building a scheme with every plant parameter changed leaves its model unchanged: the same first inputs,
    bit for bit, on the same output; changing the nominal model changes them (the test can fail)."""
    scn = registry.get_scenario(scenario)
    base, y0 = _outputs(scn, scheme)
    truth = dataclasses.replace(scn, plant_params=_scaled(scn.plant_params))
    assert truth.plant_params != scn.plant_params
    np.testing.assert_array_equal(_outputs(truth, scheme, y0)[0], base)
    if registry.vehicle(vehicle).nominal is not None and vehicle != "toycart":     # the toy's PD uses no model
        belief = dataclasses.replace(scn, nominal=_scaled(scn.nominal))
        assert not np.array_equal(_outputs(belief, scheme, y0)[0], base)


def test_the_default_nominal_is_the_default_plant():
    """Every vehicle's scenarios start without model error (the replay fixtures hold under it)."""
    for v in registry.vehicles():
        scn = registry.get_scenario(registry.first_scenario(v.name))
        assert (scn.nominal is None) == (v.nominal is None)
        if v.nominal is not None:
            assert isinstance(scn.nominal, v.nominal) and scn.nominal == scn.plant_params


def test_a_user_factory_is_handed_the_nominal_model_not_the_truth():
    Hover.seen.clear()
    scn = api.scenario("quadrotor", scheme=USER, duration=0.01, overrides=["plant_params.mass=2.4"])
    registry.build_case(scn)
    seen = Hover.seen[-1]
    assert seen.plant_params is seen.nominal and seen.nominal.mass == 2.0 and scn.plant_params.mass == 2.4
    Hover.seen.clear()
    scn = api.scenario("quadrotor", duration=0.01, overrides=["nominal.mass=2.4"])
    registry.prepare(scn, scheme=Hover)
    assert Hover.seen[-1].plant_params.mass == 2.4 and Hover.seen[-1].nominal.mass == 2.4


def test_nominal_is_set_and_validated_like_any_field(tmp_path):
    scn = api.scenario("uuv-s1", overrides=["nominal.weight=330.0"])
    assert scn.nominal.weight == 330.0 and scn.plant_params.weight == 299.0
    assert json.loads(json.dumps(scn.to_dict()))["nominal"]["weight"] == 330.0     # config.json records it
    with pytest.raises(ConfigError, match="nominal.weigth: unknown field 'weigth'"):
        api.scenario("uuv-s1", overrides=["nominal.weigth=330.0"])


def test_reset_is_called_once_per_run(tmp_path):
    """A scheme object handed to the API (and below, a `module:Factory` on the command line) is reset once."""
    from mjtestbed.experiments.runner import simulate

    for plant in ("mujoco", "analytic"):       # the vehicle offers a compiled loop on both
        Hover.resets = 0
        scn, case = api.prepare(api.scenario("quadrotor", plant=plant, duration=0.02), scheme=Hover)
        assert simulate(scn, case=case).status == "ok"
        assert Hover.resets == 1


# --------------------------------------------------------------------------------------------- user parameters

def test_declared_parameters_are_the_scenarios_and_set_like_a_paper_schemes():
    scn = api.scenario("quadrotor", scheme=USER, scheme_params__kp=6.0, overrides=["scheme_params.tilt=0.1,0.2"])
    assert scn.scheme_params == HoverGains(kp=6.0, tilt=(0.1, 0.2))
    scn = api.scenario("quadrotor", scheme=USER, overrides=["scheme_params.kd=1"])
    assert scn.scheme_params.kd == 1.0 and isinstance(scn.scheme_params.kd, float)
    # the vehicle's own code still reads its own scheme_params (requirements, analysis)
    assert registry.vehicle_view(scn).scheme_params == registry.get_scenario("quadrotor").scheme_params
    assert registry.requirements(scn)


@pytest.mark.parametrize("override, message", [
    ("scheme_params.kq=1", "scheme_params.kq: unknown field 'kq'; allowed: kp, kd, steps, tilt, name"),
    ("scheme_params.kp=fast", "scheme_params.kp: expected a number, got 'fast'"),
    ("scheme_params.steps=1.5", "scheme_params.steps: expected an integer"),
    ("scheme_params.kp=nan", r"scheme_params.kp: must be a finite number, got nan"),
    ("scheme_params.tilt=0,inf", r"scheme_params.tilt\[1\]: must be a finite number, got inf"),
    ("scheme_params.tilt=1,2,3", "scheme_params.tilt: expected 2 values"),
])
def test_bad_user_parameters_are_named(override, message):
    with pytest.raises(ConfigError, match=message):
        api.scenario("quadrotor", scheme=USER, overrides=[override])


def test_user_parameters_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "run"
    Hover.resets = 0
    main(["run", "quadrotor", "--scheme", USER, "--set", "scheme_params.kp=9", "--duration", "0.02",
          "--out", str(out), "--quiet"])
    assert json.loads((out / "config.json").read_text())["scheme_params"]["kp"] == 9.0
    assert Hover.resets == 1
    assert main(["run", "quadrotor", "--scheme", USER, "--set", "scheme_params.kq=9", "--duration", "0.05",
                 "--out", str(tmp_path / "bad"), "--quiet"]) == 2
    assert "unknown field 'kq'" in capsys.readouterr().err


def test_a_sweep_varies_a_user_parameter():
    """Planned as `mjtestbed sweep` plans it; each sample rebuilt and run in this process as a worker runs it."""
    from mjtestbed.studies.sweep import plan_sweep

    scn = api.scenario("quadrotor", scheme=USER, duration=0.02)
    sweep = plan_sweep(scn, samples=2, vary=["scheme_params.kp=uniform(1,3)"], base_overrides=[], sweep_seed=0,
                       use_defaults=False)
    samples = [task.build_scenario() for task in sweep.tasks]
    kps = [s.scheme_params.kp for s in samples]
    assert kps[0] != kps[1] and all(1 <= k <= 3 for k in kps) and all(isinstance(s.scheme_params, HoverGains)
                                                                       for s in samples)
    done = sweep.tasks[0].execute()
    assert done["status"] == "ok" and done["config"]["scheme_params"]["kp"] == kps[0]
    with pytest.raises(ConfigError, match="unknown field 'kq'"):
        plan_sweep(scn, samples=2, vary=["scheme_params.kq=uniform(1,3)"], base_overrides=[], sweep_seed=0,
                   use_defaults=False)


def test_a_params_attribute_that_is_no_dataclass_is_refused():
    class Bad:
        params = dict

    with pytest.raises(ConfigError, match="params must be a dataclass class"):
        plugins.declared_params(Bad)


# --------------------------------------------------------------------------------------------- describe

def test_describe_shows_the_interface_signals_and_nominal_model():
    for v in registry.vehicles():
        info = api.describe(v.name)
        assert info["signals"] == [s.to_dict() for s in v.signals]
        fields = {f["name"]: f for f in info["nominal"]["fields"]}
        assert fields and all(set(f) == {"name", "type", "default", "note"} for f in fields.values())
        if v.name == "toycart":                       # a plug-in that declares no interface
            assert all(g is None for g in info["interface"].values()) and "stiffness" in fields
            continue
        for group in ("states", "outputs", "inputs", "references"):
            chans = info["interface"][group]["channels"]
            assert chans and all(c["unit"] for c in chans) and info["interface"][group]["frame"]
    quad = api.describe("quadrotor")
    assert quad["nominal"]["class"] == "mjtestbed.models.quadrotor.QuadrotorParams"
    mass = next(f for f in quad["nominal"]["fields"] if f["name"] == "mass")
    assert mass["default"] == 2.0 and "kg" in mass["note"]
    assert [c["name"] for c in api.describe("fahv")["interface"]["outputs"]["channels"]] == ["V", "h", "q", "hdot"]
    with pytest.raises(ConfigError, match="unknown vehicle"):
        api.describe("submarine")


def test_describe_command(capsys):
    assert main(["describe", "uuv"]) == 0
    out = capsys.readouterr().out
    assert "NED" in out and "nominal model: mjtestbed.models.uuv_params.UUVParams" in out and "X_uu" in out
    assert main(["describe", "submarine"]) == 2


# the kernels a probe's process holds compiled (compiled there or read from the cache)
_COMPILED = """
from numba.core.dispatcher import Dispatcher
compiled = sorted(f"{m.__name__}.{k}" for m in list(sys.modules.values())
                  if getattr(m, "__name__", "").startswith("mjtestbed")
                  for k, v in vars(m).items()
                  if isinstance(v, Dispatcher) and (v.signatures or getattr(getattr(v, "py", None), "signatures", 0)))
"""

_PROBE = """
import sys, time
t = time.perf_counter()
from mjtestbed import api
from mjtestbed.experiments import registry
names = [v.name for v in registry.vehicles()]
for n in names:
    api.describe(n)
elapsed = time.perf_counter() - t
""" + _COMPILED + """
print(len(names), round(elapsed, 2), compiled)
"""


def test_describe_builds_and_compiles_nothing():
    """In a fresh process: describing every vehicle loads no compiled kernel (none compiled, none read from the
    cache) and takes seconds, not a run's compile time."""
    res = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120,
                         env=toyplugin.environ())
    assert res.returncode == 0, res.stderr
    n, elapsed, compiled = res.stdout.strip().split(" ", 2)
    assert int(n) >= 4 and compiled == "[]" and float(elapsed) < 10.0


_COMMANDS_PROBE = """
import contextlib, io, sys
from mjtestbed.cli import main
for argv in (["list"], ["--help"], ["readings"], ["requirements"]):
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as e:
            code = e.code
    assert code == 0, (argv, code)
""" + _COMPILED + """
print(compiled)
"""


def test_list_help_readings_and_requirements_compile_nothing():
    """In a fresh process: building every scenario (list), the help and the readings and requirements listings load
    no compiled kernel (the FAHV's calibrated modal loads are tabulated, not trimmed)."""
    res = subprocess.run([sys.executable, "-c", _COMMANDS_PROBE], capture_output=True, text=True, timeout=120,
                         env=toyplugin.environ())
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"

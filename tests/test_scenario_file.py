"""Scenario files (FILE.toml): errors at their line, --set after the file, requirements, exact save and rerun."""

import json

import numpy as np
import pytest

import mjtestbed
from mjtestbed.cli import main
from mjtestbed.experiments.scenario_file import read

FILE = """# a short noisy quadrotor run
base = "quadrotor-tuned"
plant = "analytic"
duration = 0.5
seed = 3

[set]
"setup.noise_std" = 0.01
scheme_params.rho = 0.02

[wind]
w20 = 3.0

[require]
x_tight = { unit = "m", formula = "always[0.1,0.5] |x/x - r/r_x| <= 1e-9" }
"""


@pytest.mark.parametrize("edit, line, needle", [
    (("[wind]\nw20 = 3.0", "[wind]\nw20 = 3.0\nbogus = 1"), 13, "wind.bogus: setup.wind.bogus: unknown field 'bogus'"),
    (("seed = 3", "seed = 3\ncolour = \"red\""), 6, "colour: unknown field; allowed: base"),
    (("duration = 0.5", "duration = -1"), 4, "duration: duration: must be a positive finite number"),
    (("scheme_params.rho = 0.02", "scheme_params.rho = \"__import__('os')\""), 9,
     "set.scheme_params.rho: scheme_params.rho: expected a number"),
    (("[require]", "[require]\nbad = \"always |x/x| <=\""), 15, "require.bad: requirement bad"),
    (("[wind]", "[wind"), 11, "at line 11"),
])
def test_a_bad_scenario_file_exits_2_naming_the_file_line_and_field(edit, line, needle, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(FILE.replace(*edit))
    assert main(["run", str(path), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and str(path) in err and (f"{path}:{line}:" in err or f"line {line}" in err), err
    assert not (tmp_path / "r").exists()


def test_the_file_reads_as_set_text_in_order_with_its_requirements(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(FILE)
    f = read(path)
    assert (f.base, f.plant, f.scheme, f.duration, f.seed) == ("quadrotor-tuned", "analytic", None, 0.5, 3)
    assert f.overrides == ("setup.noise_std=0.01", "scheme_params.rho=0.02", "setup.wind.w20=3.0")
    assert f.requirements == ("x_tight[m]=always[0.1,0.5] |x/x - r/r_x| <= 1e-9",)
    scn = mjtestbed.scenario_from_file(path, overrides=["scheme_params.rho=0.03"])
    assert scn.scheme_params.rho == 0.03 and scn.setup.wind.w20 == 3.0 and scn.seed == 3


def test_set_after_the_file_wins_its_requirements_judge_the_run_and_a_saved_file_reruns_bit_identically(
        tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(FILE)
    saved = tmp_path / "saved.toml"
    rc = main(["run", str(path), "--set", "setup.noise_std=0.02", "--out", str(tmp_path / "r1"), "--quiet",
               "--save-scenario", str(saved)])
    assert rc == 1 and "failed: x_tight: margin -" in capsys.readouterr().out
    config = json.loads((tmp_path / "r1" / "config.json").read_text())
    assert config["setup"]["noise_std"] == [0.02] * 6 and config["seed"] == 3
    assert config["setup"]["wind"]["w20"] == 3.0 and config["scheme_params"]["rho"] == 0.02
    m1 = json.loads((tmp_path / "r1" / "metrics.json").read_text())
    assert m1["requirements"]["x_tight"]["pass"] is False and m1["requirements"]["x_tight"]["unit"] == "m"
    assert main(["run", str(saved), "--out", str(tmp_path / "r2"), "--quiet"]) == 1
    assert json.loads((tmp_path / "r2" / "config.json").read_text()) == config
    a, b = (np.load(tmp_path / r / "timeseries.npz") for r in ("r1", "r2"))
    assert sorted(a.files) == sorted(b.files)
    for k in a.files:
        assert a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes(), k
    m2 = json.loads((tmp_path / "r2" / "metrics.json").read_text())
    assert m2["requirements"] == m1["requirements"]
    assert main(["run", str(saved), "--out", str(tmp_path / "r3"), "--quiet", "--save-scenario", str(saved)]) == 2
    assert "exists" in capsys.readouterr().err and not (tmp_path / "r3").exists()


def test_compare_takes_the_file_its_command_line_set_wins_and_its_requirements_are_left_to_run(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(FILE)
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--duration", "0.3", "--set", "setup.wind.w20=4.0", "--scheme",
                 "actor-critic-nndo-etc", "--scheme", "cascaded-pid", "--seeds", "1", "--workers", "1", "--quiet",
                 "--out", str(out)]) == 0
    assert "[require] is judged by run and falsify only" in capsys.readouterr().err
    for scheme in ("actor-critic-nndo-etc", "cascaded-pid"):
        config = json.loads((out / "runs" / scheme / "seed-3" / "config.json").read_text())
        assert (config["plant"], config["scheme"], config["duration"]) == ("analytic", scheme, 0.3)
        assert config["setup"]["noise_std"] == [0.01] * 6 and config["setup"]["wind"]["w20"] == 4.0
        assert config["scheme_params"]["rho"] == 0.02

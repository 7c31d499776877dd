"""The command line: listing, a run directory with every file, exit code 2 with clear messages on bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from mjtestbed.cli import main
from mjtestbed.experiments.results import load_timeseries
from tests import figures, tables


def test_list_groups_scenarios_by_vehicle_one_line_each_and_long_adds_sources(capsys):
    from mjtestbed import api

    assert main(["list"]) == 0
    out = capsys.readouterr().out.partition("\nabbreviations:\n")[0]
    groups = dict(g.split(":\n", 1) for g in out.strip().split("\n\n"))
    for name in api.scenario_names():
        s = api.scenario(name)
        lines = [ln for ln in groups[s.vehicle].splitlines() if ln.split()[0] == name]
        assert len(lines) == 1 and "|".join(s.schemes) in lines[0] and "|".join(s.plants) in lines[0], name
    assert "source:" not in out
    assert main(["list", "--long"]) == 0
    assert capsys.readouterr().out.count("source:") == len(api.scenario_names())


def test_list_reads_abbreviations_in_scheme_names_in_any_case_and_in_prose_as_written():
    from mjtestbed.cli.listing import abbreviations_in

    table = {"ETC": "event-triggered control", "TSM": "terminal sliding mode", "ADO": "adaptive disturbance observer"}
    assert abbreviations_in("gains, limits, etc. of the ADO", table) == {"ADO": table["ADO"]}
    assert abbreviations_in("gains, limits, etc.", table, ["fuzzy-ado-tsm", "nn-observer-ppc-etc"]) == table
    assert abbreviations_in("", table, ["fuzzy-adorn", "tsmc"]) == {}      # whole parts only


@pytest.mark.parametrize("argv,needle", [
    (["run", "nope"], "unknown scenario 'nope'"),
    (["run", "quadrotor", "--plant", "gazebo"], "plant: 'gazebo' is not available"),
    (["run", "quadrotor", "--set", "scheme_params.bogus=1"], "unknown field 'bogus'"),
    (["run", "quadrotor", "--set", "scheme_params.rho=1.5"], "rho: must lie in (0, 1)"),
    (["run", "quadrotor", "--set", "setup.initial_position=nan,1,1"], "must be finite"),
    (["run", "quadrotor", "--duration", "-3"], "duration: must be a positive"),
    (["run", "quadrotor", "--set", "dt"], "expected path=value"),
])
def test_bad_input_exits_2_with_a_clear_message(argv, needle, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "r"), "--quiet"]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_run_writes_a_complete_run_directory(tmp_path, capsys):
    out = tmp_path / "run"
    with figures.capture() as figs:
        rc = main(["run", "quadrotor-tuned", "--plant", "analytic", "--duration", "0.5", "--out", str(out),
                   "--quiet"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "run directory" in printed and "D_theta" in printed and "0.0143" in printed
    assert "\ntracking " in printed and "(rad/s^2)^2" in printed and tables.printed_cells_without_unit(printed) == []
    names = {p.name for p in out.iterdir()}
    assert {"config.json", "metrics.json", "timeseries.npz", "manifest.json", "tracking.png", "errors.png",
            "estimation.png", "inputs.png", "path3d.png"} <= names
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]      # no partial leftovers
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("scenario", "plant", "scheme", "status", "duration_s", "dt_s", "wall_time_s", "real_time_factor",
                "tracking", "estimation", "events", "paper"):
        assert key in metrics
    assert set(metrics["tracking"]) == {"transient_s", "rmse", "rmse_after_transient", "max_abs_after_transient"}
    config = json.loads((out / "config.json").read_text())
    assert config["plant"] == "analytic" and config["duration"] == 0.5
    arrays, meta = load_timeseries(out / "timeseries.npz")
    assert arrays["x"].shape == (500, 12) and meta["x"]["names"][3] == "phi"
    assert np.all(np.isfinite(arrays["sig/d_hat"]))
    # the figures draw the run: position and reference, their difference, the estimate and the disturbance, inputs
    t, x, r, u = arrays["t"], arrays["x"], arrays["r"], arrays["u"]
    for png in ("tracking.png", "errors.png", "estimation.png", "inputs.png", "path3d.png"):
        figures.check_png(out / png, figs[png])
    for i in range(3):
        assert figures.axes_drawing(figs["tracking.png"], x[:, i], r[:, i], x=t) is not None, i
        assert figures.axes_drawing(figs["errors.png"], x[:, i] - r[:, i], x=t) is not None, i
    for i in range(4):
        assert figures.axes_drawing(figs["inputs.png"], u[:, i], x=t) is not None, i
    assert figures.axes_drawing(figs["estimation.png"], arrays["sig/D_hat"][:, 0], arrays["d"][:, 3], x=t)
    # the standard signal in the disturbance layout: d_hat[0] against d_x
    assert figures.axes_drawing(figs["standard_estimation.png"], arrays["sig/d_hat"][:, 0], arrays["d"][:, 0], x=t)
    assert figures.axes_drawing(figs["path3d.png"], x[:, 1], x=x[:, 0], z=x[:, 2]) is not None


def test_failure_leaves_nothing_half_written(tmp_path, monkeypatch):
    import mjtestbed.render.plots as plots

    def boom(*a, **k):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr(plots, "save_figure", boom)      # drawn here or in a painter process, the run fails
    with pytest.raises(RuntimeError):
        main(["run", "quadrotor-tuned", "--plant", "analytic", "--duration", "0.2", "--out", str(tmp_path / "r"),
              "--quiet"])
    assert list(tmp_path.iterdir()) == []


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "mjtestbed.cli", "list"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "quadrotor-tuned" in out.stdout


def test_a_run_imports_its_own_vehicle_only_and_unknown_names_still_list_every_scenario():
    code = ("import sys\n"
            "from mjtestbed.experiments.registry import build_case, get_scenario\n"
            "from mjtestbed.experiments.registry import scenario_dict\n"
            "s = get_scenario('quadrotor-tuned'); build_case(s); scenario_dict(s)\n"
            "print(sorted(m.rsplit('.', 1)[1] for m in sys.modules if m.startswith('mjtestbed.experiments.scenarios.')))\n"
            "try:\n"
            "    get_scenario('nope')\n"
            "except Exception as e:\n"
            "    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    assert "fahv" not in out[0] and "nsv" not in out[0] and "uuv" not in out[0] and "'quadrotor'" in out[0]
    assert "known:" in out[1] and all(v in out[1] for v in ("fahv-nominal", "nsv-nominal", "uuv-s1", "quadrotor"))


def test_crosscheck_offers_the_vehicles_with_twins_and_building_the_parser_imports_no_vehicle(capsys):
    code = ("import sys\n"
            "from mjtestbed.cli import build_parser\n"
            "build_parser()\n"
            "print(sorted(m for m in sys.modules if m.startswith('mjtestbed.experiments.scenarios.')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    with pytest.raises(SystemExit) as e:
        main(["crosscheck", "--help"])
    assert e.value.code == 0 and "{quadrotor,uuv}" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["crosscheck", "fahv"])
    assert e.value.code == 2 and "invalid choice: 'fahv' (choose from 'quadrotor', 'uuv')" in capsys.readouterr().err


def test_every_command_builds_its_scenario_as_run_the_api_and_a_sweep_sample_do():
    import dataclasses

    import mjtestbed
    from mjtestbed.cli import build_parser
    from mjtestbed.cli.options import resolve_scenario
    from mjtestbed.studies.sweep import plan_sweep

    options = ["--plant", "analytic", "--duration", "2", "--seed", "3", "--set", "scheme_params.sigma=0.2"]
    parser = build_parser()
    built = [resolve_scenario(parser.parse_args(argv + options)) for argv in (
        ["run", "quadrotor-tuned"], ["sweep", "quadrotor-tuned", "--samples", "1", "--out", "x"],
        ["envelope", "quadrotor-tuned", "--out", "x"], ["compare", "quadrotor-tuned", "--scheme", "tsm", "--out", "x"])]
    scn = mjtestbed.scenario("quadrotor-tuned", plant="analytic", duration=2.0, seed=3,
                             overrides=["scheme_params.sigma=0.2"])
    assert (scn.plant, scn.duration, scn.seed, scn.scheme_params.sigma) == ("analytic", 2.0, 3, (0.2,) * 6)
    assert all(b == scn for b in built)
    assert mjtestbed.scenario("quadrotor-tuned", plant="analytic", duration=2, seed=3, scheme_params__sigma=0.2) == scn
    task = plan_sweep(scn, samples=1, vary=[], base_overrides=["scheme_params.sigma=0.2"], sweep_seed=3,
                      use_defaults=False).tasks[0]
    assert task.build_scenario() == dataclasses.replace(scn, seed=task.seed) and task.seed != 3


def test_no_module_below_the_command_line_parses_arguments_or_imports_it():
    import ast
    from pathlib import Path

    import mjtestbed

    root = Path(mjtestbed.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        if path.relative_to(root).parts[0] == "cli":
            continue
        for node in ast.walk(ast.parse(path.read_text())):          # function-local imports too
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            found += [f"{path.relative_to(root)}: {n}" for n in names
                      if n == "argparse" or n == "mjtestbed.cli" or n.startswith("mjtestbed.cli.")]
    assert found == []
    assert sum(1 for p in (root / "cli").glob("*.py") if "def register(subparsers)" in p.read_text()) == 13


def test_a_loaded_run_reads_its_arrays_on_first_use(tmp_path, capsys):
    import zipfile

    import mjtestbed
    from mjtestbed.errors import ConfigError

    out = tmp_path / "run"
    assert main(["run", "quadrotor-tuned", "--plant", "analytic", "--duration", "0.05", "--out", str(out),
                 "--quiet"]) == 0
    assert f"run directory: {out}" in capsys.readouterr().out
    run = mjtestbed.load(out)
    assert run.status == "ok" and run.timeseries["x/z"].shape == (50,) and run.timeseries.units["x/z"] == "m"
    with zipfile.ZipFile(out / "timeseries.npz", "w") as z:          # an archive without the arrays
        z.writestr("other.txt", "x")
    later = mjtestbed.load(out)                                      # metrics, config, manifest only
    assert later.metrics == run.metrics
    with pytest.raises(ConfigError, match="timeseries.npz: no 1-D time array"):
        later.timeseries


# ---------------------------------------------------------------- verdicts and requirements

def _verdict_run(tmp_path, capsys, *argv):
    out = tmp_path / "run"
    rc = main(["run", *argv, "--out", str(out), "--quiet"])
    return rc, capsys.readouterr(), json.loads((out / "metrics.json").read_text())


def test_the_actuated_quadrotor_with_noise_and_model_error_is_judged_failed_with_margins(tmp_path, capsys):
    rc, cap, m = _verdict_run(tmp_path, capsys, "quadrotor-actuated", "--set", "setup.noise_std=0.01",
                              "--set", "plant_params.mass=2.4")
    assert rc == 1
    assert m["verdict"] == ("diverged" if m["status"] == "diverged" else "fail")
    assert f"verdict: {m['verdict']}" in cap.out
    assert "failed: position_after_transient: margin -" in cap.out and " m, first violated at t=" in cap.out
    assert "failed: input_u_l_within_limits: margin -" in cap.out and " N, " in cap.out
    for name, e in m["requirements"].items():
        assert {"margin", "unit", "first_violation_s", "pass", "formula", "source"} <= set(e), name
        assert e["pass"] is not None, name
        assert (e["first_violation_s"] is None) == e["pass"], name
    assert m["requirements"]["position_after_transient"]["first_violation_s"] >= 10.0


def test_a_run_that_finishes_off_its_track_fails_and_exits_1(tmp_path, capsys):
    rc, cap, m = _verdict_run(tmp_path, capsys, "quadrotor-actuated", "--plant", "mujoco", "--duration", "15",
                              "--set", "setup.noise_std=0.01", "--set", "plant_params.mass=2.4")
    assert m["status"] == "ok" and m["verdict"] == "fail" and rc == 1
    assert "verdict: fail (tightest margin: " in cap.out
    failed = [n for n, e in m["requirements"].items() if e["pass"] is False]
    assert failed and all(f"failed: {n}: margin" in cap.out for n in failed)


def test_a_diverged_run_is_judged_diverged_whatever_its_margins(tmp_path, capsys):
    rc, cap, m = _verdict_run(tmp_path, capsys, "quadrotor", "--plant", "analytic", "--duration", "5")
    assert m["status"] == "diverged" and m["verdict"] == "diverged" and rc == 1
    assert "verdict: diverged" in cap.out


def test_the_tuned_quadrotor_passes_every_requirement_and_exits_0(tmp_path, capsys):
    rc, cap, m = _verdict_run(tmp_path, capsys, "quadrotor-tuned", "--require",
                              "x_err[m]=always[10,40] |x/x - r/r_x| <= 0.5")
    assert rc == 0 and m["verdict"] == "pass", cap.out
    assert all(e["pass"] for e in m["requirements"].values())
    assert m["requirements"]["x_err"]["unit"] == "m" and m["requirements"]["x_err"]["source"] == "user"
    assert "verdict: pass (tightest margin: " in cap.out


def test_a_bad_require_formula_exits_2_naming_the_column(tmp_path, capsys):
    rc = main(["run", "quadrotor-tuned", "--duration", "0.1", "--out", str(tmp_path / "r"), "--quiet",
               "--require", "bad=always |x/x - | <= 1"])
    err = capsys.readouterr().err
    assert rc == 2 and "requirement bad" in err and "column 17" in err
    assert not (tmp_path / "r").exists()


def test_requirements_lists_each_papers_claims_and_practical_bounds_without_building_a_case(capsys, monkeypatch):
    from mjtestbed.experiments import registry

    def refuse(*a, **k):
        raise AssertionError("listing requirements built a case")

    monkeypatch.setattr(registry, "build_case", refuse)
    assert main(["requirements"]) == 0
    out = capsys.readouterr().out
    blocks = {b.split(" ", 1)[0]: b for b in out.strip().split("\n\n")}
    for vehicle in ("quadrotor", "uuv", "fahv", "nsv"):
        text = blocks[vehicle]
        assert "formula: " in text and "source: Theorem" in text, vehicle
        assert "source: assumed:" in text, vehicle
        assert "main claim (falsify): theorem" in text and "within the space its proof assumes" in text, vehicle
    assert "setup.initial_position[0] in [5, 55]" in blocks["uuv"]
    assert "theorem1_funnel_x" in blocks["uuv"] and "exp(-0.35 * t)" in blocks["uuv"]
    assert main(["requirements", "quadrotor-actuated"]) == 0
    out = capsys.readouterr().out
    assert "input_u_l_within_limits" in out and "u/u_l <= 49.0" in out
    assert main(["requirements", "nope"]) == 2

"""A complete vehicle from outside the package (tests/plugins/toyvehicle: a cart on a spring and damper in MJCF, its
analytic twin, a PD scheme, scenario `cart-step`), registered through its distribution's entry point only: every
command works on it without a line of mjtestbed naming it. Runs are a few simulated seconds on a 10 ms tick."""

import csv
import json
import math
import subprocess
import sys

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest

from mjtestbed.cli import main
from mjtestbed.experiments.results import load_timeseries
from tests import toyplugin
from tests.toyplugin import SCENARIO, VEHICLE


@pytest.fixture(scope="module", autouse=True)
def toy():
    with toyplugin.installed():
        yield


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """cart-step with PD on both plants: {plant: run directory}."""
    root = tmp_path_factory.mktemp("toy")
    for plant in ("mujoco", "analytic"):
        assert main(["run", SCENARIO, "--plant", plant, "--out", str(root / plant), "--quiet"]) == 0
    return {p: root / p for p in ("mujoco", "analytic")}


def _frames(path):
    reader = imageio.get_reader(str(path))
    try:
        return [f for f in reader]      # (list(reader) asks its length: inf for a stream)
    finally:
        reader.close()


# ------------------------------------------------------------------------------------------------ the plant

def test_the_mjcf_states_the_mass_stiffness_damping_and_force_limit_of_the_plant_parameters():
    from importlib import resources

    from toyvehicle.plant import CartParams

    model = mujoco.MjModel.from_xml_string(resources.files("toyvehicle").joinpath("cart.xml").read_text())
    p = CartParams()
    assert model.body("cart").mass[0] == p.mass == 1.0
    assert model.jnt_stiffness[0] == p.stiffness == 4.0 and model.dof_damping[0] == p.damping == 0.4
    assert tuple(model.actuator_ctrlrange[0]) == (-p.force_limit, p.force_limit)
    assert model.opt.timestep == p.timestep and model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


@pytest.mark.parametrize("plant", ["mujoco", "analytic"])
def test_both_plants_follow_the_closed_form_response_of_m_x_c_v_k_x_equals_force(plant):
    """m x'' + c x' + k x = F + d with F + d constant: x = x_s + e^(-s t) (a cos(w t) + b sin(w t)), x_s = (F + d)/k,
    s = c / 2m, w = sqrt(k/m - s^2); from x0 = 0.1 m, v0 = -0.2 m/s under F = 1 N, d = 0.5 N, for 3 s."""
    from toyvehicle.scenario import PLANTS
    from toyvehicle.plant import CartParams

    params = CartParams(mass=1.3, stiffness=4.0, damping=0.4)
    cart = PLANTS[plant](params)
    x0, v0, f, d = 0.1, -0.2, 1.0, 0.5
    cart.reset(np.array([x0, v0]))
    xs = (f + d) / params.stiffness
    s = params.damping / (2 * params.mass)
    w = math.sqrt(params.stiffness / params.mass - s * s)
    a, b = x0 - xs, (v0 + s * (x0 - xs)) / w
    for k in range(1, 301):
        cart.step(np.array([f]), 0.01, np.array([d]))
        t = 0.01 * k
        x = xs + math.exp(-s * t) * (a * math.cos(w * t) + b * math.sin(w * t))
        assert cart.state()[0] == pytest.approx(x, abs=1e-9)
    assert cart.t == pytest.approx(3.0)
    twin = PLANTS[plant](params)                       # the motor saturates at +/-10 N on both plants
    twin.reset(cart.state())
    cart.step(np.array([50.0]), 0.01)
    twin.step(np.array([10.0]), 0.01)
    assert np.array_equal(cart.state(), twin.state())


def test_the_mujoco_plant_and_its_analytic_twin_agree_in_closed_loop(runs):
    a, _ = load_timeseries(runs["mujoco"] / "timeseries.npz")
    b, _ = load_timeseries(runs["analytic"] / "timeseries.npz")
    assert a["x"].shape == b["x"].shape == (400, 2)
    np.testing.assert_allclose(a["x"], b["x"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a["u"], b["u"], rtol=0, atol=1e-8)
    assert np.ptp(a["x"][:, 0]) > 0.4                  # the step and the sine move it


# ------------------------------------------------------------------------------------------------ the commands

def test_list_shows_the_scenario_and_explains_its_abbreviation(capsys):
    assert main(["list", "--long"]) == 0
    out = capsys.readouterr().out
    assert f"{SCENARIO:<18} [{VEHICLE}; plants: mujoco|analytic; schemes: pd|p]" in out
    assert main(["list"]) == 0
    short = capsys.readouterr().out
    assert f"\n{VEHICLE}:\n" in "\n" + short and any(ln.split()[:3] == [SCENARIO, "mujoco|analytic", "pd|p"]
                                                for ln in short.splitlines() if ln.strip())
    assert "cart-step-actuated" in out and "PD         proportional-derivative (control)" in out


def test_run_writes_a_complete_run_directory_that_names_the_plugin(runs):
    out = runs["mujoco"]
    assert {"config.json", "metrics.json", "timeseries.npz", "manifest.json", "tracking.png", "errors.png",
            "estimation.png", "inputs.png"} <= {p.name for p in out.iterdir()}
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "ok" and m["scenario"] == SCENARIO
    assert 0 < m["tracking"]["rmse_after_transient"]["x"] < 0.1
    assert m["estimation"]["mse_after_transient"]["v"] < 0.01     # the dirty derivative follows the velocity
    plugins = json.loads((out / "manifest.json").read_text())["plugins"]
    assert plugins["scenario"] == {"name": SCENARIO, "distribution": "toyvehicle", "version": "0.1.0"}
    assert json.loads((out / "config.json").read_text())["vehicle"] == VEHICLE


def test_run_with_video_writes_frames_that_show_the_cart_moving(tmp_path):
    out = tmp_path / "run"
    assert main(["run", SCENARIO, "--duration", "1.5", "--video", "--fps", "8", "--size", "160x128", "--out",
                 str(out), "--quiet"]) == 0
    mp4 = out / "video.mp4"
    assert mp4.stat().st_size > 0
    frames = _frames(mp4)
    assert len(frames) == 12 and frames[0].shape == (128, 160, 3)
    assert all(f.std() > 10 for f in frames)                       # not one colour
    assert min(np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(frames[:-1], frames[1:])) > 0.1


def test_render_of_the_run_directory(runs, tmp_path):
    mp4 = tmp_path / "again.mp4"
    assert main(["render", str(runs["analytic"]), "--fps", "4", "--size", "160x128", "--out", str(mp4),
                 "--quiet"]) == 0
    frames = _frames(mp4)
    assert len(frames) == 16 and all(f.std() > 10 for f in frames)


def test_export_writes_every_recorded_signal(runs, capsys):
    assert main(["export", str(runs["mujoco"])]) == 0
    with open(runs["mujoco"] / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array(rows[1:], dtype=float)
    arrays, _ = load_timeseries(runs["mujoco"] / "timeseries.npz")
    assert head[:5] == ["t [s]", "x/x [m]", "x/v [m/s]", "y/x [m]", "u/F [N]"]
    assert "sig/v_hat[0] [m/s]" in head and body.shape == (400, len(head))
    np.testing.assert_array_equal(body[:, 1:3], arrays["x"])


def test_export_gives_every_column_a_unit(runs):
    assert main(["export", str(runs["analytic"]), "--out", str(runs["analytic"] / "t.csv")]) == 0
    head = (runs["analytic"] / "t.csv").read_text().splitlines()[0].split(",")
    assert not [h for h in head if h.endswith("[?]")]
    assert {"r/x_d [m]", "r/v_d [m/s]", "d/F_d [N]"} <= set(head)          # the units the toy's case declares


def test_compare_puts_pd_ahead_of_p(tmp_path):
    out = tmp_path / "cmp"
    assert main(["compare", SCENARIO, "--scheme", "pd", "--scheme", "p", "--duration", "2", "--out", str(out),
                 "--quiet"]) == 0
    rep = json.loads((out / "compare.json").read_text())
    rmse = {s: v["metrics"]["tracking.rmse_after_transient.x"]["median"] for s, v in rep["schemes"].items()}
    assert set(rmse) == {"pd", "p"} and rmse["pd"] < 0.5 * rmse["p"]
    assert (out / "compare.md").is_file() and (out / "compare_tracking.png").is_file()


@pytest.fixture
def gym():
    """gymnasium with the toy's environment registered (mjtestbed.envs registers those of the vehicles known when
    it is imported), and without it afterwards."""
    gym = pytest.importorskip("gymnasium")
    from mjtestbed.envs import register_envs

    register_envs()
    yield gym
    gym.registry.pop("mjtestbed/ToyCart-v0", None)


def test_its_gymnasium_environment_passes_the_checker_and_rewards_tracking(gym):
    from gymnasium.utils.env_checker import check_env

    env = gym.make("mjtestbed/ToyCart-v0", duration=0.5)
    check_env(env.unwrapped, skip_render_check=True)
    assert (env.action_space.low[0], env.action_space.high[0]) == (-10.0, 10.0)     # the record's input limits
    assert env.unwrapped.observation_names == ("y/x", "r/x_d", "r/v_d")
    obs, _ = env.reset(seed=0)
    _, reward, terminated, truncated, _ = env.step(np.array([3.0]))
    x, r = env.unwrapped.plant.state(), env.unwrapped.case.reference(0.01)
    assert reward == pytest.approx(-((x[0] - r[0]) / 0.1) ** 2) and x[0] > 0
    assert not terminated and not truncated


# ------------------------------------------------------------------------- sweep, envelope and reproduce

# Their workers fork from a server started with PYTHONPATH, not with this process's sys.path: the commands run in a
# subprocess that sees the plug-in as an installed distribution would be seen.
_POOLED = {
    "sweep": ["sweep", SCENARIO, "--samples", "3", "--duration", "1", "--workers", "1", "--quiet"],
    "envelope": ["envelope", SCENARIO, "--axis", "setup.disturbance=0,4", "--seeds", "1", "--duration", "2",
                 "--workers", "1", "--quiet"],
    "reproduce": ["reproduce", VEHICLE, "--envelope", "--duration", "2", "--workers", "1", "--quiet"],
}


@pytest.fixture(scope="module")
def pooled(tmp_path_factory):
    """{command: (exit code, its directory, the log)} of _POOLED, run one after the other in one subprocess."""
    root = tmp_path_factory.mktemp("pooled")
    argvs = {k: v + ["--out", str(root / k)] for k, v in _POOLED.items()}
    code = ("import json, sys\nfrom mjtestbed.cli import main\n"
            f"rc = {{k: main(v) for k, v in {argvs!r}.items()}}\nprint('RC=' + json.dumps(rc))\n")
    proc = subprocess.run([sys.executable, "-c", code], env=toyplugin.environ(), capture_output=True, text=True,
                          timeout=300)
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("RC=")]
    assert line, proc.stdout[-2000:] + proc.stderr[-4000:]
    return {k: (rc, root / k, proc.stdout + proc.stderr) for k, rc in json.loads(line[0][3:]).items()}


def test_sweep_draws_the_variations_of_the_record(pooled):
    rc, out, log = pooled["sweep"]
    assert rc == 0, log
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["ok"] * 3
    configs = [json.loads((out / "samples" / f"sample-{i:05d}" / "config.json").read_text())["plant_params"]
               for i in range(3)]
    masses = {c["mass"] for c in configs}
    assert len(masses) == 3 and all(0.8 <= m <= 1.2 for m in masses)          # plant_params.mass=pct(20)
    assert len({c["damping"] for c in configs}) == 3 and {c["force_limit"] for c in configs} == {10.0}


def test_envelope_maps_the_disturbance_against_the_record_bound(pooled):
    rc, out, log = pooled["envelope"]
    assert rc == 0, log
    doc = json.loads((out / "envelope.json").read_text())
    assert doc["definition"]["bound"]["limit"] == 0.1 and doc["definition"]["bound"]["channels"] == ["x"]
    cells = doc["schemes"]["pd"]
    assert [c["values"]["setup.disturbance"] for c in cells] == [0, 4]
    assert [c["survival"] for c in cells] == [1.0, 1.0]
    assert [c["meets_bound"] for c in cells] == [True, False]     # 4 N hold the cart about 4/(k + kp) = 0.17 m off
    assert {"survival-pd.png", "metric-pd.png"} <= {p.name for p in out.glob("*.png")}


def test_reproduce_runs_the_plan_with_no_paper_figure_and_maps_the_telling_axis(pooled):
    rc, out, log = pooled["reproduce"]
    assert rc == 0, log
    entry = json.loads((out / "reproduce.json").read_text())["papers"][VEHICLE]
    rows = entry["rows"]
    assert [(r["plant"], r["status"], r["class"]) for r in rows] == [("mujoco", "ok", "no paper figure"),
                                                                      ("analytic", "ok", "no paper figure")]
    assert {r["verdict"] for r in rows} == {"no paper figure; requirements pass (1 run)"}    # it declares none
    assert rows[0]["metrics"]["x RMSE (m)"] == pytest.approx(rows[1]["metrics"]["x RMSE (m)"], abs=1e-9)
    env = entry["envelope"]
    assert env["axis"] == "setup.disturbance=0:4:3" and [c["value"] for c in env["schemes"]["pd"]] == [0, 2, 4]
    assert "cart-step" in (out / "report.md").read_text()

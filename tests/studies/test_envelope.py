"""`mjtestbed envelope`: grids, survival and bounds per cell, resume, identical results on a local pool and on a real
Dask cluster, heat maps (line plots for one axis), and clear errors on bad axes."""

import csv
import dataclasses
import json

import pytest
from distributed import LocalCluster

from mjtestbed.cli import main
from mjtestbed.errors import ConfigError
from mjtestbed.experiments.vehicle import Bound
from mjtestbed.studies.envelope import parse_axis, parse_bound
from tests import figures
from tests import tables

NSV = ["nsv-perturbed-tuned", "--duration", "2", "--set", "transient=1.0"]
TWO_AXES = ["--axis", "plant_params.mass_scale=0.8:1.2:2", "--axis", "actuators.delay_ticks=0:40:2"]


def _envelope(path):
    return json.loads((path / "envelope.json").read_text())


def test_axes_parse_to_evenly_spaced_values_and_integers_stay_integers():
    assert parse_axis("setup.noise_std=0:0.02:3") == ("setup.noise_std", [0.0, 0.01, 0.02])
    assert parse_axis("actuators.delay_ticks=0:4:3") == ("actuators.delay_ticks", [0, 2, 4])
    assert parse_axis("dt=0.01,0.02") == ("dt", [0.01, 0.02])
    for bad in ("noise", "x=0:1", "x=0:1:0", "x=a,b", "x=0:nan:2", "k=0:1:5"):
        with pytest.raises(ConfigError, match="--axis"):
            parse_axis(bad)


def test_bounds_read_the_worst_channel_and_default_per_vehicle():
    b = parse_bound("tracking.rmse_after_transient.x<=0.05", "quadrotor")
    assert b == Bound("tracking.rmse_after_transient", ("x",), 0.05, "", "--bound")
    m = {"tracking": {"rmse_after_transient": {"x": 0.04, "y": 0.07}}}
    assert b.value(m) == 0.04
    assert parse_bound("", "quadrotor").value(m | {"tracking": {"rmse_after_transient": {"x": 0.04, "y": 0.07,
                                                                                         "z": 0.01}}}) == 0.07
    assert parse_bound("", "quadrotor").value(m) is None          # a missing channel is not a pass
    with pytest.raises(ConfigError, match="--bound"):
        parse_bound("rmse < 3", "nsv")


def test_two_axis_two_scheme_envelope_is_the_same_on_two_workers_and_on_dask_and_resumes(tmp_path, capsys):
    local, dask = tmp_path / "local", tmp_path / "dask"
    argv = ["envelope", *NSV, "--scheme", "fuzzy-ado-tsm", "--scheme", "tsm", *TWO_AXES, "--seeds", "2", "--quiet"]
    assert main(argv + ["--workers", "2", "--out", str(local)]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        assert main(argv + ["--scheduler", cluster.scheduler_address, "--out", str(dask)]) == 0
    assert _envelope(local) == _envelope(dask)
    env = _envelope(local)
    for scheme in ("fuzzy-ado-tsm", "tsm"):
        cells = env["schemes"][scheme]
        assert len(cells) == 4 and all(c["runs"] == 2 for c in cells)
        assert all(0.0 <= c["survival"] <= 1.0 for c in cells)
        # a 0.4 s input delay on the 2 s run breaks the attitude loop; no delay keeps it inside the bound
        by = {(c["values"]["plant_params.mass_scale"], c["values"]["actuators.delay_ticks"]): c for c in cells}
        assert by[(0.8, 0)]["survival"] == 1.0
        worst = [c["bound_metric_worst"] for c in cells]
        assert all(w is None or w >= 0 for w in worst)
    assert env["schemes"]["tsm"] != env["schemes"]["fuzzy-ado-tsm"]
    for png in ("survival-tsm.png", "metric-tsm.png", "survival-fuzzy-ado-tsm.png", "difference.png"):
        assert (local / png).stat().st_size > 5000
    rows = list(csv.DictReader(open(local / "envelope.csv")))
    assert len(rows) == 8 and "survival [-]" in rows[0]
    capsys.readouterr()
    assert main(argv + ["--workers", "2", "--out", str(local)]) == 0      # resume: nothing left to run
    assert "16 already recorded (skipped), 0 to run" in capsys.readouterr().out
    assert _envelope(local) == env


def test_a_different_grid_in_the_same_directory_is_refused(tmp_path, capsys):
    out = tmp_path / "e"
    argv = ["envelope", *NSV, "--seeds", "1", "--quiet", "--out", str(out)]
    assert main(argv + ["--axis", "plant_params.mass_scale=1:1:1"]) == 0
    assert main(argv + ["--axis", "plant_params.mass_scale=0.9:0.9:1"]) == 2
    assert "holds a different envelope" in capsys.readouterr().err


def test_bad_paths_and_values_fail_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "e"
    assert main(["envelope", *NSV, "--axis", "plant_params.nope=0:1:2", "--out", str(out)]) == 2
    assert "unknown field 'nope'" in capsys.readouterr().err
    assert main(["envelope", *NSV, "--axis", "plant_params.mass_scale=-1:1:2", "--out", str(out)]) == 2
    assert not out.exists()
    short = ["nsv-perturbed-tuned", "--duration", "2"]                   # ends before the 5 s transient
    assert main(["envelope", *short, "--axis", "plant_params.mass_scale=0.9:1.1:2", "--out", str(out)]) == 2
    assert "ends before the transient (5 s)" in capsys.readouterr().err and not out.exists()


def test_compare_and_reproduce_attach_an_envelope(tmp_path, monkeypatch, capsys):
    out = tmp_path / "cmp"
    with figures.capture() as saved:
        assert main(["compare", *NSV, "--scheme", "fuzzy-ado-tsm", "--scheme", "tsm", "--quiet", "--out", str(out),
                     "--envelope", "plant_params.mass_scale=0.9:1.1:2"]) == 0
    metric = saved["metric-tsm.png"].axes[0]                 # one axis: a line plot, the bound a line
    assert metric.xlabel == "plant_params.mass_scale [-]" and metric.n_collections == 0
    assert list(metric.line("tsm").x) == [0.9, 1.1]
    limit = json.loads((out / "envelope" / "envelope.json").read_text())["definition"]["bound"]["limit"]
    assert [ln for ln in metric.lines if ln.label.startswith("bound") and set(ln.y) == {limit}]
    survival, bound_metric = saved["difference.png"].axes
    assert {ln.label for ln in survival.lines} == {"fuzzy-ado-tsm", "tsm"} and survival.ylabel.startswith("survival")
    assert "tsm" in {ln.label for ln in bound_metric.lines}
    report = json.loads((out / "compare.json").read_text())
    att = report["envelope"]
    assert set(att["schemes"]) == {"fuzzy-ado-tsm", "tsm"} and [c["value"] for c in att["schemes"]["tsm"]] == [0.9, 1.1]
    assert "difference.png" in att["figures"] and (out / "envelope" / "difference.png").is_file()
    md = (out / "compare.md").read_text()
    assert "## Envelope" in md
    for head, rows in tables.markdown_tables(md):          # the axis value is as the --set path takes it
        assert tables.unitless_cells(head, rows, exempt=("value",)) == [], head
    head = next(csv.reader(open(out / "envelope" / "envelope.csv")))
    assert [h for h in head if h.startswith(("tracking.", "inputs.", "events.")) and not h.endswith("]")] == []
    assert "inputs.rms.delta_a [rad]" in head and "tracking.rmse_after_transient.alpha [rad]" in head

    from mjtestbed.experiments import registry, vehicle
    from mjtestbed.studies import reproduce

    nsv = registry.vehicle("nsv")
    monkeypatch.setitem(vehicle.VEHICLES, "nsv", dataclasses.replace(nsv, telling_axis=vehicle.TellingAxis(
        "nsv-perturbed-tuned", "plant_params.mass_scale=1:1:1", "mass")))
    doc = {"papers": {"nsv": {"citation": "a paper", "rows": [], "findings": []}}}
    rep = tmp_path / "rep"
    rep.mkdir()
    reproduce._attach_envelopes(doc, rep, workers=1, duration=2.0, progress=False)
    entry = json.loads((rep / "reproduce.json").read_text())["papers"]["nsv"]["envelope"]
    assert entry["schemes"]["fuzzy-ado-tsm"][0]["survival"] == 1.0
    assert "### Envelope" in (rep / "report.md").read_text()
    assert "data:image/png;base64" in (rep / "report.html").read_text()


def test_axis_units_come_from_the_fields_declared_units():
    """The unit beside a field in its class (the house's 'UNIT, source' comment) labels an envelope axis; a field
    that declares none falls back on its name's rule, then on 'as set'."""
    from mjtestbed.experiments.registry import get_scenario
    from mjtestbed.experiments.vehicle import note_unit
    from mjtestbed.studies.envelope import axis_unit

    cases = {("quadrotor-wind", "setup.wind.w20"): "m/s", ("quadrotor-wind", "setup.wind.gust.start"): "s",
             ("uuv-s1-current", "setup.current.direction"): "rad", ("quadrotor-tuned", "plant_params.mass"): "kg",
             ("fahv-noisy", "setup.hdot_noise_variance"): "ft^2/s^2", ("fahv-noisy", "nominal.Iyy"): "slug ft^2/ft",
             ("quadrotor-tuned", "duration"): "s", ("quadrotor-tuned", "scheme_params.sigma"): "as set"}
    assert {k: axis_unit(k[1], get_scenario(k[0])) for k in cases} == cases
    assert [note_unit(n) for n in ("m, NED", "rad (-5 .. 10 deg)", "TP Sec. 6.1", "A_i, m", "(25)", "-")] == \
        ["m", "rad", None, None, None, "-"]

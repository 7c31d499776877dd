"""compare (schemes side by side over seeds), export (one wide table with units), Run and load."""

import csv
import json
import re

import numpy as np
import pytest

import mjtestbed
from mjtestbed.cli import main
from mjtestbed.errors import ConfigError
from tests import tables


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "cmp"
    rc = main(["compare", "quadrotor-tuned", "--scheme", "actor-critic-nndo-etc", "--scheme", "cascaded-pid",
               "--seeds", "2", "--duration", "0.3", "--set", "setup.noise_std=0.01,0.01,0.01,0,0,0",
               "--workers", "2", "--out", str(out), "--quiet"])
    assert rc == 0
    return out


def test_compare_on_two_workers_gives_what_one_process_gives(comparison, tmp_path):
    scn = mjtestbed.scenario("quadrotor-tuned", duration=0.3, overrides=["setup.noise_std=0.01,0.01,0.01,0,0,0"])
    here = mjtestbed.compare(scn, ["actor-critic-nndo-etc", "cascaded-pid"], seeds=2, out=tmp_path / "here")
    pool = json.loads((comparison / "compare.json").read_text())
    for name, s in here["schemes"].items():
        assert s["metrics"] == pool["schemes"][name]["metrics"] and s["effort"] == pool["schemes"][name]["effort"]


def test_compare_writes_both_schemes_over_the_seeds(comparison):
    report = json.loads((comparison / "compare.json").read_text())
    assert list(report["schemes"]) == ["actor-critic-nndo-etc", "cascaded-pid"] and report["seeds"] == [0, 1]
    for s in report["schemes"].values():
        assert s["ok"] == 2
        rmse = s["metrics"]["tracking.rmse.x"]
        assert rmse["n"] == 2 and rmse["q3"] > rmse["q1"]          # the seeds' sensor noise differs
        assert rmse["median"] == pytest.approx((rmse["q1"] + rmse["q3"]) / 2)      # two values: the mid-point
        assert s["effort"]["u_l"]["peak"]["median"] >= s["effort"]["u_l"]["rms"]["median"] > 0
    assert report["schemes"]["actor-critic-nndo-etc"]["metrics"]["events.ratio.x"]["median"] > 0
    assert "events.ratio.x" not in report["schemes"]["cascaded-pid"]["metrics"]
    md = (comparison / "compare.md").read_text()
    assert "| x |" in md and "±" not in md and re.search(r"\| [0-9.e-]+ \[[0-9.e-]+, [0-9.e-]+\] \|", md)
    assert "compare_tracking.png" in md and report["warnings"] == []
    found = tables.markdown_tables(md)
    assert len(found) >= 4 and all(tables.unitless_cells(h, rows) == [] for h, rows in found), found
    assert "| x | m |" in md and "| u_l rms | N |" in md
    assert "<table>" in (comparison / "compare.html").read_text()
    assert (comparison / "compare_errors.png").stat().st_size > 1000


def test_compare_refuses_a_non_empty_out_without_force(comparison, capsys):
    assert main(["compare", "quadrotor-tuned", "--scheme", "cascaded-pid", "--out", str(comparison)]) == 2
    assert "already exists" in capsys.readouterr().err


def test_effort_is_measured_against_actuator_limits(tmp_path):
    scn = mjtestbed.scenario("quadrotor-tuned", duration=0.2, **{"plant_params.rotor_thrust_limits": (0.0, 6.0)})
    report = mjtestbed.compare(scn, ["cascaded-pid"], out=tmp_path / "c")
    e = report["schemes"]["cascaded-pid"]["effort"]["u_l"]
    # u is the scheme's command: the climb asks for more lift than 4 x 6 N, which the plant saturates
    assert e["limit"] == [0.0, 24.0] and e["peak_fraction"]["median"] > 1.0
    assert 0 < e["at_limit_fraction"]["median"] < 1


def test_export_csv_has_a_unit_in_every_column(comparison):
    run_dir = comparison / "runs" / "cascaded-pid" / "seed-0"
    assert main(["export", str(run_dir), "--format", "csv"]) == 0
    with open(run_dir / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert all(re.fullmatch(r".+ \[[^\]]+\]", c) for c in header), header
    assert header[0] == "t [s]" and "x/z [m]" in header and "u/u_l [N]" in header and "r/r_psi [rad]" in header
    assert "d/d_theta [rad/s^2]" in header and "sig/r_att[2] [rad]" in header   # units the PID declares
    run = mjtestbed.load(run_dir)
    assert len(body) == len(run.timeseries.t)
    z = np.array([float(r[header.index("x/z [m]")]) for r in body])
    assert np.array_equal(z, run.timeseries["x/z"])
    df = run.to_pandas()
    assert list(df.columns) == header
    before = (run_dir / "timeseries.csv").read_bytes()
    assert main(["export", str(run_dir), "--format", "csv"]) == 2          # kept without --force
    assert (run_dir / "timeseries.csv").read_bytes() == before
    assert main(["export", str(run_dir), "--format", "csv", "--force"]) == 0


def test_export_parquet_and_bad_input(comparison, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    run_dir = comparison / "runs" / "actor-critic-nndo-etc" / "seed-1"
    out = tmp_path / "t.parquet"
    assert main(["export", str(run_dir), "--format", "parquet", "--out", str(out)]) == 0
    table = pq.read_table(out)
    assert table.column_names[0] == "t [s]" and table.num_rows == 300
    assert main(["export", str(run_dir), "--format", "xlsx"]) == 2
    assert main(["export", str(run_dir), "--format", "npz"]) == 0          # plain arrays for np.load
    run = mjtestbed.load(run_dir)
    with np.load(run_dir / "timeseries-table.npz") as z:
        assert z.files[0] == "t [s]" and np.array_equal(z["x/z [m]"], run.timeseries["x/z"])
    assert main(["export", str(run_dir), "--format", "npz", "--out", str(run_dir / "timeseries.npz"),
                 "--force"]) == 2                                           # never over the run's own record
    with pytest.raises(ConfigError, match="timeseries.npz: no such file"):
        mjtestbed.load(tmp_path)


def test_scenario_overrides_use_the_set_paths():
    scn = mjtestbed.scenario("quadrotor", duration=2.0, scheme_params__rho=0.02, **{"setup.radius": 1})
    assert (scn.duration, scn.scheme_params.rho, scn.setup.radius) == (2.0, 0.02, 1.0)
    with pytest.raises(ConfigError, match="unknown field 'bogus'"):
        mjtestbed.scenario("quadrotor", setup__bogus=1)
    with pytest.raises(ConfigError, match="rho: must lie in"):
        mjtestbed.scenario("quadrotor", scheme_params__rho=1.5)


@pytest.mark.slow
def test_compare_the_paper_scheme_with_the_pid_baseline_for_10_s(tmp_path):
    out = tmp_path / "cmp"
    assert main(["compare", "quadrotor-tuned", "--scheme", "actor-critic-nndo-etc", "--scheme", "cascaded-pid",
                 "--duration", "10", "--out", str(out), "--quiet"]) == 0
    report = json.loads((out / "compare.json").read_text())
    for s in report["schemes"].values():
        assert s["ok"] == 1 and s["metrics"]["tracking.rmse.z"]["median"] < 0.2

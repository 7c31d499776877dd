"""A run whose scheme raises ends with status "error" (never "diverged"): exit code 3, one line naming the exception
and where it was raised, the traceback and a complete run directory; compare, envelope and sweep count it apart.
And the runner's own guard: a non-finite state stops every vehicle's compiled loop as diverged."""

import numpy as np
import pytest

import mjtestbed
from mjtestbed.cli import main
from mjtestbed.experiments import runner
from mjtestbed.experiments.registry import build_case
from tests import faulty, toyplugin

CART = [toyplugin.SCENARIO, "--plant", "analytic", "--duration", "6"]      # the toy cart: dt = 10 ms, few figures
TICKS = faulty.TICK                 # ticks recorded before the exception, at t = 5 s


@pytest.fixture
def cart():
    with toyplugin.installed():
        yield mjtestbed.scenario(toyplugin.SCENARIO, plant="analytic", duration=6.0)


def _complete(run_dir, kind: str) -> dict:
    """The run directory of a run that raised `kind` at tick TICKS: every file, the data up to the exception."""
    for name in ("config.json", "metrics.json", "timeseries.npz", "manifest.json", "traceback.txt"):
        assert (run_dir / name).is_file(), name
    run = mjtestbed.load(run_dir)
    m = run.metrics
    assert run.status == m["status"] == "error" and m["verdict"] == "error"
    where = f"{faulty.__file__}:{faulty.raising_line(kind)}"
    assert m["reason"].startswith(f"error at t=5.0000 s: {kind}: ") and m["reason"].endswith(f"({where})")
    assert "\n" not in m["reason"]
    trace = (run_dir / "traceback.txt").read_text()
    assert trace.startswith("Traceback") and f"line {faulty.raising_line(kind)}, in fail" in trace
    assert len(run.timeseries.t) == TICKS and np.isfinite(run.timeseries["x/x"]).all()
    assert m["duration_s"] == pytest.approx(TICKS * 0.01)
    plots = run.manifest["plots"]
    assert "tracking.png" in plots and all((run_dir / p).is_file() for p in plots)
    return m


@pytest.mark.parametrize("kind", ["ValueError", "IndexError"])
def test_run_exits_3_with_one_line_and_a_complete_run_directory(kind, cart, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", *CART, "--scheme", f"tests.faulty:{kind.replace('Error', '')}At500", "--out", str(out),
                 "--quiet"]) == 3
    printed = capsys.readouterr()
    lines = [ln for ln in (printed.out + printed.err).splitlines() if kind in ln]
    m = _complete(out, kind)
    assert lines == [f"status: error ({m['reason']})"]
    assert "Traceback" not in printed.out + printed.err
    assert f"verdict: error (the traceback: {out / 'traceback.txt'})" in printed.out


def test_a_factory_that_raises_exits_3_with_one_line(cart, tmp_path, capsys):
    assert main(["run", *CART, "--scheme", "tests.faulty:factory_raises", "--out", str(tmp_path / "f")]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: --scheme tests.faulty:factory_raises: the factory raised KeyError: 'gain schedule' "
                   f"({faulty.__file__}:{faulty.raising_line('KeyError')})"]
    with pytest.raises(mjtestbed.UserCodeError, match="KeyError"):
        mjtestbed.run(cart, scheme=faulty.factory_raises, out=tmp_path / "g")


def test_compare_counts_the_error_apart_from_divergence(cart, tmp_path):
    report = mjtestbed.compare(cart, ["tests.faulty:IndexAt500"], seeds=1, out=tmp_path / "cmp")
    (row,) = report["schemes"].values()
    assert [r["status"] for r in row["runs"]] == [r["verdict"] for r in row["runs"]] == ["error"]
    assert row["counts"] == {"pass": 0, "fail": 0, "diverged": 0, "error": 1} and row["ok"] == 0
    assert all(v["n"] == 0 for v in row["metrics"].values())         # an errored run enters no metric
    _complete(tmp_path / "cmp" / row["runs"][0]["dir"], "IndexError")
    assert row["verdict"] == "error"
    runs_table = (tmp_path / "cmp" / "compare.md").read_text().split("## Runs")[1].split("## ")[0]
    assert "| error | error (1 run) |" in runs_table and "diverged" not in runs_table


def test_sweep_and_envelope_count_errors_apart(monkeypatch, tmp_path):
    from mjtestbed.studies import envelope
    from mjtestbed.studies.sweep import statistics

    rows = [{"status": s, "tracking.rmse.z": v} for s, v in (("ok", 1.0), ("diverged", 9.0), ("error", 5.0),
                                                              ("ok", 3.0))]
    stats = statistics(["tracking.rmse.z"], rows, 4)
    assert stats["counts"] == {"ok": 2, "diverged": 1, "error": 1} and stats["success_rate"] == pytest.approx(2 / 3)
    assert stats["metrics"]["tracking.rmse.z"]["n"] == 2

    base = mjtestbed.scenario("quadrotor-tuned", plant="analytic", duration=0.6)
    env = envelope.plan_envelope(base, schemes=[], axes=["setup.noise_std=0,0.001"], seeds=3, base_overrides=[],
                                 bound=envelope.parse_bound("tracking.rmse.z<=2", "quadrotor"))
    statuses = ["ok", "error", "diverged", "ok", "error", "ok"]          # cell 0, then cell 1, three seeds each
    fake = [({"status": s}, {"tracking": {"rmse": {"z": 1.0}}}) for s in statuses]
    monkeypatch.setattr(envelope, "recorded", lambda store, tasks: fake)
    c0, c1 = envelope.cell_results(env, tmp_path)[base.scheme]
    assert (c0["errors"], c0["survival"], c1["errors"], c1["survival"]) == (1, 0.5, 1, 1.0)
    assert not c1["meets_bound"]                      # an errored seed: the cell is not known to meet its bound


# ------------------------------------------------------------------------------------- the runner's own guard

SCENARIOS = ["quadrotor-tuned", "uuv-s1", "fahv-nominal", "nsv-nominal"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_a_non_finite_state_stops_the_compiled_loop_as_diverged(name, monkeypatch):
    """After the first chunk of 100 ticks the analytic plant's state gets an infinite entry: the next step's state
    is not finite, and the compiled loop stops there, diverged, keeping the 101 ticks recorded."""
    monkeypatch.setattr(runner, "CHUNK", 100)
    scn = mjtestbed.scenario(name, plant="analytic")
    scn = mjtestbed.scenario(name, plant="analytic", duration=300 * scn.dt)
    case = build_case(scn)
    offer, plant, loops = case.compiled, case.plant, []

    def poisoned(*args):
        loop = offer(*args)
        run = loop.run

        def run_then_poison(k0, k1):
            out = run(k0, k1)
            if k1 == 100:
                plant._x[2] = np.inf
            return out

        loop.run = run_then_poison
        loops.append(loop)
        return loop

    case.compiled = poisoned
    res = runner.simulate(scn, case=case)
    assert loops and loops[0] is not None                         # the compiled loop ran it
    assert res.status == "diverged" and res.traceback == ""
    assert res.reason.startswith(f"diverged at t={101 * scn.dt:.4f} s: state ")
    signal = res.reason.split(": state ")[1].split("=")
    assert signal[0] in plant.spec.state_names and signal[1].split()[0] in ("inf", "-inf", "nan")
    ts = res.timeseries
    assert len(ts["t"]) == 101 and np.isfinite(ts["x"][:100]).all() and np.isfinite(ts["u"]).all()

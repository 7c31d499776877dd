"""Verdicts over random draws: the Wilson interval and the median/IQR against closed forms, the declared draws
against what two seeds do, and compare, envelope and reproduce judging a setup only by every draw."""

import dataclasses
import json
import math

import numpy as np
import pytest

import mjtestbed
from mjtestbed.errors import ConfigError
from mjtestbed import api
from mjtestbed.experiments import registry
from mjtestbed.experiments import vehicle as records
from mjtestbed.experiments.requirements import Requirement
from mjtestbed.experiments.runner import simulate
from mjtestbed.studies import draws as D
from mjtestbed.studies import reproduce as rp

Z2 = D.Z95 ** 2
NOISY = "setup.noise_std=0.02,0.02,0.02,0,0,0"


@pytest.mark.parametrize("k, n, lo, hi", [
    (81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0, 0.1611), (1, 29, 0.0061, 0.1718)])
def test_wilson_matches_newcombes_table(k, n, lo, hi):
    """Newcombe (Stat. Med. 17, 1998), Table I, method 3 (score interval without continuity correction)."""
    a, b = D.wilson(k, n)
    assert (round(a, 4), round(b, 4)) == (lo, hi)


@pytest.mark.parametrize("n", [1, 3, 20, 1000])
def test_wilson_closed_forms(n):
    assert D.wilson(0, n) == (0.0, pytest.approx(Z2 / (n + Z2), rel=1e-12))          # no success
    assert D.wilson(n, n) == (pytest.approx(n / (n + Z2), rel=1e-12), 1.0)            # every one
    if n % 2 == 0:                                                                    # symmetric about 1/2
        lo, hi = D.wilson(n // 2, n)
        half = D.Z95 * math.sqrt(0.25 / n + Z2 / (4 * n * n)) / (1 + Z2 / n)
        assert (lo, hi) == (pytest.approx(0.5 - half, rel=1e-12), pytest.approx(0.5 + half, rel=1e-12))
    with pytest.raises(ConfigError, match="0 <= k <= n"):
        D.wilson(n + 1, n)


def test_spread_counts_and_pass_rate():
    assert D.spread([4.0, 1.0, None, 3.0, float("nan"), 2.0]) == {"median": 2.5, "q1": 1.75, "q3": 3.25, "n": 4}
    assert D.spread([None]) == {"median": None, "q1": None, "q3": None, "n": 0}
    r = D.pass_rate(["pass", "fail", "pass", "diverged", "error"])
    assert r["counts"] == {"pass": 2, "fail": 1, "diverged": 1, "error": 1} and r["n"] == 5
    assert r["pass_rate"] == 0.4 and r["ci95"] == list(D.wilson(2, 5)) and r["verdict"] == "fail"
    assert D.pass_rate(["diverged"] * 2)["verdict"] == "diverged"                    # the runs' common verdict
    assert D.pass_rate(["pass", "error"])["verdict"] == "fail"
    assert D.pass_rate(["pass"] * 3)["verdict"] == "pass" and D.rate_text(D.pass_rate(["diverged"])) == \
        "diverged (1 run)"
    assert D.rate_text(r) == "pass 2/5 (40 %, 95 % CI 12-77 %), 1 failed, 1 diverged, 1 error"
    with pytest.raises(ConfigError, match="'ok' is not one of"):
        D.counts(["ok"])
    assert (D.seed_count(("sensor noise",), None), D.seed_count((), None), D.seed_count((), 5)) == (20, 1, 5)
    with pytest.raises(ConfigError, match="--seeds: must be a positive integer"):
        D.seed_count((), 0)


def _short(name, *overrides, seed=0):
    scn = registry.scenario_from_options(name, seed=seed, overrides=list(overrides))
    return dataclasses.replace(scn, duration=5 * scn.dt)


@pytest.mark.parametrize("name, overrides", [(n, ()) for n in registry.scenario_names()] + [
    ("quadrotor-tuned", (NOISY,)), ("uuv-s1", ("setup.noise_std=0.01,0,0,0,0,0",)),
    ("nsv-nominal", ("setup.noise_std=0.001,0.001,0",)), ("fahv-nominal", ("scheme=luenberger-cfb",)),
    ("fahv-nominal", ("scheme_params.theta_init_range=0",)),
    ("fahv-nominal", ("scheme=luenberger-cfb", "setup.wind.sigma=1")), ("quadrotor-tuned", ("setup.wind.w20=4",)),
    ("nsv-nominal", ("setup.wind.gust.amplitude=0,10,0", "setup.wind.gust.start=0"))])    # a gust draws nothing
def test_declared_draws_are_what_two_seeds_do(name, overrides):
    """A scenario declares random draws (registry.draws) exactly when two seeds give different runs."""
    a, b = (simulate(_short(name, *overrides, seed=s)) for s in (0, 1))
    differ = not D.identical([a.timeseries, b.timeseries])
    assert bool(registry.draws(a.scenario)) == differ, (registry.draws(a.scenario), differ)


@pytest.fixture(autouse=True)
def no_figures(monkeypatch):
    """Figures are not the point here: a run directory's and compare's are left out (a tenth of the time)."""
    from mjtestbed.render import painters
    from mjtestbed.studies import compare, envelope

    monkeypatch.setattr(painters, "PROCESSES", 1)                   # no painters forked
    monkeypatch.setattr(painters.Painters, "draw", lambda self, result, out: [])
    monkeypatch.setattr(compare, "_plots", lambda first, scn, out: [])
    monkeypatch.setattr(envelope, "write_maps", lambda env, out_dir, results: [])


@pytest.fixture
def borderline(monkeypatch):
    """The quadrotor judged by one requirement, |x - r_x| <= c from 0.1 s on, with c set by the test."""
    rec = registry.vehicle("quadrotor")
    bound = {"c": 1.0}

    def reqs(scn):
        return (Requirement("x_err", f"always[0.1,1] |x/x - r/r_x| <= {bound['c']!r}", "m", "test"),)

    monkeypatch.setitem(records.VEHICLES, "quadrotor", dataclasses.replace(rec, requirements=reqs))
    return bound


def _margins(report):
    return [json.loads((report["out"] / r["dir"] / "metrics.json").read_text())["requirements"]["x_err"]["margin"]
            for r in report["runs"]]


def test_compare_passes_a_scheme_only_if_every_draw_does(borderline, tmp_path, capsys):
    scn = mjtestbed.scenario("quadrotor-tuned", duration=0.3, plant="analytic", overrides=[NOISY])
    first = mjtestbed.compare(scn, ["cascaded-pid"], seeds=4, out=tmp_path / "a")["schemes"]["cascaded-pid"]
    errors = [1.0 - m for m in _margins({**first, "out": tmp_path / "a"})]     # max |x - r_x| of each seed
    assert len(set(errors)) == 4 and first["verdict"] == "pass"                 # the seeds' noise differs
    borderline["c"] = float(np.median(errors))                                  # two seeds within, two beyond
    report = mjtestbed.compare(scn, ["cascaded-pid"], seeds=4, out=tmp_path / "b")
    s = report["schemes"]["cascaded-pid"]
    assert s["counts"] == {"pass": 2, "fail": 2, "diverged": 0, "error": 0} and s["ok"] == 4
    assert s["verdict"] == "fail" and s["pass_rate"] == 0.5 and s["ci95"] == list(D.wilson(2, 4))
    assert s["metrics"]["tracking.rmse.x"]["n"] == 4                            # figures over all finished runs
    assert "cascaded-pid: fail (pass 2/4 (50 %" in report["verdict"] and report["warnings"] == []
    md = (tmp_path / "b" / "compare.md").read_text()
    assert "| cascaded-pid | fail | pass 2/4 (50 %, 95 % CI 15-85 %), 2 failed |" in md


def test_compare_warns_when_seeds_give_identical_runs_and_judges_against_the_baseline(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(D, "DRAW_SEEDS", 3)                          # the default for a setup with draws, cheaper
    scn = mjtestbed.scenario("quadrotor-tuned", duration=0.05, plant="analytic")
    report = mjtestbed.compare(scn, ["actor-critic-nndo-etc", "se3-geometric"], seeds=2, out=tmp_path / "c")
    assert report["drawn"] == [] and len(report["warnings"]) == 2
    assert report["warnings"][0] == ("actor-critic-nndo-etc: the 2 seeds gave identical runs (the setup draws "
                                     "nothing from its seed): one run judges it")
    assert "warning: actor-critic-nndo-etc: the 2 seeds gave identical runs" in capsys.readouterr().err
    assert "the paper's actor-critic-nndo-etc passes in" in report["verdict"]
    assert "the strongest baseline se3-geometric (" in report["verdict"]
    one = mjtestbed.compare(scn, ["actor-critic-nndo-etc"], out=tmp_path / "d")      # nothing drawn: one seed
    assert one["seeds"] == [0] and "add --scheme se3-geometric" in one["verdict"]
    noisy = dataclasses.replace(scn, duration=0.01, setup=dataclasses.replace(scn.setup, noise_std=(0.01,) * 6))
    many = mjtestbed.compare(noisy, ["cascaded-pid"], out=tmp_path / "e")             # sensor noise: DRAW_SEEDS
    assert many["drawn"] == ["sensor noise"] and len(many["seeds"]) == D.DRAW_SEEDS and many["warnings"] == []


def test_envelope_cell_meets_its_bound_only_if_every_draw_does(tmp_path, monkeypatch):
    monkeypatch.setattr(D, "DRAW_SEEDS", 3)
    base = mjtestbed.scenario("quadrotor-tuned", duration=0.2, plant="analytic", scheme="cascaded-pid")
    kw = dict(axes=["setup.noise_std=0.02"], seeds=4, workers=1)
    loose = api.envelope(base, bound="tracking.rmse.x<=1", out=tmp_path / "loose", **kw)
    cell = loose["schemes"]["cascaded-pid"][0]
    values = [json.loads((tmp_path / "loose" / "samples" / s / "metrics.json").read_text())["tracking"]["rmse"]["x"]
              for s in cell["samples"]]
    assert cell["meets_bound"] and cell["pass_rate"] == 1.0 and len(set(values)) == 4
    assert cell["verdicts"]["pass"] + cell["verdicts"]["fail"] == 4
    limit = float(np.median(values))                                  # two seeds within it, two beyond
    tight = api.envelope(base, bound=f"tracking.rmse.x<={limit!r}", out=tmp_path / "tight", **kw)
    cell = tight["schemes"]["cascaded-pid"][0]
    assert not cell["meets_bound"] and cell["pass_rate"] == 0.5 and cell["ci95"] == list(D.wilson(2, 4))
    assert cell["bound_metric_worst"] == max(values) and cell["runs"] == 4 and cell["survival"] == 1.0
    quiet = api.envelope(dataclasses.replace(base, duration=0.02), axes=["setup.noise_std=0,0.01"], workers=1,
                               bound="tracking.rmse.x<=1", out=tmp_path / "default")
    assert [c["runs"] for c in quiet["schemes"]["cascaded-pid"]] == [1, D.DRAW_SEEDS]   # nothing drawn, then noise


def _draw(cls, verdict, value=1.0, seed=0):
    status = "diverged" if verdict == "diverged" else "ok"
    return {"seed": seed, "status": status, "reason": "" if status == "ok" else "diverged at t=1.5 s",
            "simulated_s": 2.0 if status == "ok" else 1.5, "wall_time_s": 0.1, "ours": {"rmse": value},
            "paper": {"rmse": 1.0}, "ratio": {"rmse": value}, "class": cls, "verdict": verdict}


def test_a_reproduction_row_meets_a_class_only_if_every_draw_does():
    plan = registry.reproduction("fahv")
    task = rp.row_task("fahv", 0, "fahv-nominal", "analytic", {"scheme": "it2-observer-cfb", "duration": 1.0})
    assert registry.draws(task.build_scenario()) == ("initial fuzzy weights",)
    draws = [_draw("within 2x", "pass", 1.2, 0), _draw("within 2x", "pass", 1.4, 1),
             _draw("within 10x", "fail", 3.0, 2), _draw("diverges (t=1.5 s)", "diverged", 9.0, 3)]
    row = rp.row_result(plan, task, draws, "runs/x", [_draw("within 2x", "pass")] * 4, "luenberger-cfb")
    assert row["class"] == "diverges (t=1.5 s)" and row["status"] == "diverged" and row["seeds"] == [0, 1, 2, 3]
    assert row["metrics"]["rmse"] == 1.4                                        # over the finished draws only
    assert row["metrics_iqr"]["rmse"] == pytest.approx([1.3, 2.2])
    assert row["metrics"]["simulated_s"] == 1.5 and row["n"] == 4 and row["pass_rate"] == 0.5
    assert row["ci95"] == list(D.wilson(2, 4))
    assert row["verdict"] == ("diverges (t=1.5 s); over 4 draws: within 2x 2, within 10x 1, diverges 1; "
                              "requirements pass 2/4 (50 %, 95 % CI 15-85 %), 1 failed, 1 diverged")
    assert row["baseline"]["pass_rate"] == 1.0 and row["baseline"]["text"] == (
        "strongest baseline luenberger-cfb: requirements pass 4/4 (100 %, 95 % CI 51-100 %)")
    finished = rp.row_result(plan, task, draws[:3], "runs/x")
    assert finished["class"] == "within 10x" and finished["status"] == "ok" and "baseline" not in finished
    assert rp.row_result(plan, task, draws[:2], "runs/x")["class"] == "within 2x"
    assert rp.row_result(plan, task, draws[:1], "runs/x")["verdict"] == ("within 2x; over 1 draw: within 2x 1; "
                                                                         "requirements pass (1 run)")


def test_reproduce_judges_rows_with_draws_over_the_seeds_and_beside_the_baseline():
    runs = rp.plan_runs("quadrotor", seeds=3)
    assert all(len(d) == 1 for d in runs.draws)                      # the quadrotor's rows draw nothing
    assert all(b is not None and b[0].scheme == "se3-geometric" for b in runs.baselines)
    assert len({b[0].path for b in runs.baselines}) < len(runs.baselines)      # shared by the rows of a setup
    it2 = rp.row_task("fahv", 0, "fahv-nominal", "analytic", {"scheme": "it2-observer-cfb", "duration": 1.0})
    d = rp.draw_tasks(it2, 3)                                        # random initial fuzzy weights: 3 draws
    assert [t.seed for t in d] == [0, 1, 2] and len({t.path for t in d}) == 3 and [t.figure for t in d] == [False] * 3
    assert d[2].name == "000-fahv-nominal-analytic-seed2" and "--seed 2" in d[2].command
    base = rp.baseline_task(it2, 0)
    assert base.scheme == "luenberger-cfb" and base.name == "baseline-000-fahv-nominal-analytic"
    assert rp.draw_tasks(base, 3) == [base]                          # the baseline on it draws nothing

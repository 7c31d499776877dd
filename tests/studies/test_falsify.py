"""`mjtestbed falsify`: a planted failure that CMA-ES finds and random search mostly misses, resumption without
redoing simulations, the counterexample's rerun reproducing its margin, the same falsify.json on local workers and on
a real Dask cluster, the papers' assumed spaces, and clear errors on bad input."""

import json
import math
import shlex
from dataclasses import dataclass

import numpy as np
import pytest
from distributed import LocalCluster

from mjtestbed import api
from mjtestbed.cli import main
from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import get_scenario, vehicles
from mjtestbed.studies import falsify as fz
from mjtestbed.studies.batch import execute_tasks

# a 4-D box with a requirement that fails only in a ball of radius 0.08 around CENTRE (2e-4 of the box's volume)
CENTRE = np.array([0.7, 0.2, 0.8, 0.35])
RADIUS = 0.08

# the NSV over 3 s, judged by its angle-of-attack error: an initial alpha far from the command breaks it
NSV = ["nsv-perturbed-tuned", "--duration", "3", "--require", "alpha_err[rad]=always |x/alpha - r/alpha_c| <= 0.03",
       "--space", "setup.initial_angles_deg[0]=0:6", "--space", "plant_params.mass_scale=0.8:1.2", "--quiet"]


@dataclass(frozen=True)
class PlantedTask(fz.SearchTask):
    """A sample of the planted problem: its margin is the distance to the ball's surface, in radii."""

    def execute(self) -> dict:
        x = np.array(list(self.values.values()))
        margin = float(np.linalg.norm(x - CENTRE) / RADIUS - 1.0)
        return {"index": self.index, "status": "ok", "reason": "", "error": "", "margin": margin,
                "first_violation_s": None if margin >= 0 else 0.0, "passed": margin >= 0, "simulated_s": 0.0}


class Planted:
    """The planted problem, as falsify.search takes one."""

    axes = [fz.Axis(f"p{i}", 0.0, 1.0) for i in range(4)]

    def task(self, index, point):
        values = {a.path: a.value(u) for a, u in zip(self.axes, point)}
        return PlantedTask(index, 0, "", "", "", 0.0, (), values, "planted")


def _run(tasks, store):
    return execute_tasks(tasks, store, in_process=True, progress=False)


def test_cma_finds_a_narrow_planted_failure_that_random_search_mostly_misses(tmp_path):
    found = {}
    for method in ("cma", "random"):
        runs = [fz.search(Planted(), method, seed, 200, tmp_path / f"{method}-{seed}", _run) for seed in range(5)]
        found[method] = [r["simulations_to_falsify"] for r in runs]
        for r in runs:
            if r["falsified"]:
                assert r["best"]["margin"] < 0 and r["best"]["index"] + 1 == r["simulations_to_falsify"]
                assert 0 <= r["simulations"] - r["simulations_to_falsify"] < fz.batch_size(4)   # its batch ran
                assert np.linalg.norm(np.array(list(r["best"]["values"].values())) - CENTRE) < RADIUS
            else:
                assert r["simulations"] == 200 and r["best"]["margin"] >= 0
    assert all(n is not None for n in found["cma"]), found
    assert sum(n is not None for n in found["random"]) <= 1, found
    tpe = fz.search(Planted(), "tpe", 0, 24, tmp_path / "tpe", _run)       # TPE runs on the same protocol
    assert tpe["simulations"] == 24 and tpe["best"]["margin"] < 5


def test_a_search_resumes_from_its_journal_without_redoing_samples(tmp_path):
    store = tmp_path / "cma"
    first = fz.search(Planted(), "cma", 1, 64, store, _run)
    lines = (store / fz.JOURNAL).read_text().splitlines()
    assert len(lines) == first["simulations"]
    ran = []
    again = fz.search(Planted(), "cma", 1, 64, store, lambda t, s: ran.append(len(t)) or _run(t, s))
    assert ran == [] and again == first                          # nothing simulated, the same search replayed
    (store / fz.JOURNAL).write_text("\n".join(lines[:-5]) + "\n" + lines[-5][:20])   # lose 5, tear one
    resumed = fz.search(Planted(), "cma", 1, 64, store, lambda t, s: ran.append(len(t)) or _run(t, s))
    assert sum(ran) == 5 and resumed == first
    with pytest.raises(ConfigError, match="other samples"):
        fz.search(Planted(), "cma", 2, 64, store, _run)         # another search seed asks other points


def test_counterexample_reruns_to_its_margin_and_dask_gives_the_same_falsify_json(tmp_path, capsys):
    local, dask = tmp_path / "local", tmp_path / "dask"
    argv = ["falsify", *NSV, "--budget", "16"]
    assert main(argv + ["--workers", "2", "--out", str(local)]) == 0
    doc = json.loads((local / "falsify.json").read_text())
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        on_dask = api.falsify(api.scenario(NSV[0], duration=3.0), out=dask, require=NSV[4], space=NSV[6:9:2],
                              budget=16, scheduler=cluster.scheduler_address, reports=False, log=lambda *a: None)
    assert on_dask == json.loads((dask / "falsify.json").read_text())
    assert on_dask == {k: v for k, v in doc.items() if k not in ("run_dir", "figures")}    # the reports aside
    assert doc["falsified"] and doc["counterexample"] == "counterexample" and doc["method"] == "cma"
    assert doc["best_margin"]["value"] < 0 and doc["best_margin"]["unit"] == "rad"
    assert doc["parameters"]["setup.initial_angles_deg[0]"] > 4.0            # |alpha(0) - 2.6 deg| > 0.03 rad
    assert doc["simulations"] <= 16 and doc["budget"] == 16
    for f in ("falsify.md", "falsify.html", "convergence.png", "requirement.png", "counterexample/timeseries.npz"):
        assert (local / f).is_file(), f
    assert "data:image/png;base64," in (local / "falsify.html").read_text()
    ran = api.load(local / "counterexample")
    assert ran.metrics["requirements"]["alpha_err"]["margin"] == pytest.approx(doc["best_margin"]["value"], abs=1e-9)
    # the printed command reruns it to the same margin
    argv = shlex.split(doc["rerun"])[1:]
    argv[argv.index("--out") + 1] = str(tmp_path / "rerun")
    assert main(argv + ["--quiet"]) == 1                                    # a failed requirement: exit 1
    rerun = json.loads((tmp_path / "rerun" / "metrics.json").read_text())
    assert abs(rerun["requirements"]["alpha_err"]["margin"] - doc["best_margin"]["value"]) <= 1e-9
    # resuming the finished study simulates nothing
    capsys.readouterr()
    journal = (local / "searches" / "cma-s0" / fz.JOURNAL).read_text()
    assert main(["falsify", *NSV, "--budget", "16", "--workers", "2", "--out", str(local)]) == 0
    assert (local / "searches" / "cma-s0" / fz.JOURNAL).read_text() == journal
    assert json.loads((local / "falsify.json").read_text()) == doc
    # another budget is other work
    assert main(["falsify", *NSV, "--budget", "8", "--workers", "1", "--out", str(local)]) == 2
    assert "different falsify-definition" in capsys.readouterr().err


def test_each_vehicle_declares_its_claim_and_a_short_search_of_it_writes_falsify_json(tmp_path):
    for v in vehicles():
        if v.name == "toycart" or v.claim is None:
            continue
        c = v.claim
        scn = get_scenario(c.scenario)
        assert c.requirement in {r.name for r in api.requirements(c.scenario)[v.name]["requirements"]}
        assert all(a.equation for a in c.assumptions)
        doc = api.falsify(scn, out=tmp_path / v.name, budget=2, workers=1, within_assumptions=True,
                          overrides=["duration=2.0"] if v.name != "nsv" else [], reports=False, log=lambda *a: None)
        for key in ("method", "budget", "simulations", "best_margin", "parameters", "counterexample"):
            assert key in doc, (v.name, key)
        assert doc["simulations"] <= 2 and doc["best_margin"]["unit"] == \
            next(r.unit for r in api.requirements(c.scenario)[v.name]["requirements"] if r.name == c.requirement)
        assert all(a["inside"] for a in doc["assumption_ratios"])         # the search stayed inside


def test_within_assumptions_cuts_the_space_and_a_sample_outside_reports_its_ratio():
    claim = next(v.claim for v in vehicles() if v.name == "fahv")
    base = get_scenario(claim.scenario)
    p = fz.plan(base, require=None, space=["setup.uncertainty=0:0.9"], overrides=[], within_assumptions=True)
    assert p.axes == [fz.Axis("setup.uncertainty", 0.0, 0.3)]
    wide = fz.plan(base, require=None, space=["setup.uncertainty=0:0.9"], overrides=[])
    ratios = fz.assumption_ratios(wide.scenario({"setup.uncertainty": 0.45}), wide.assumptions)
    u = next(a for a in ratios if a["path"] == "setup.uncertainty")
    assert not u["inside"] and u["ratio"] == pytest.approx(1.5) and "30 %" in u["equation"]
    with pytest.raises(ConfigError, match="assumes no bound on setup.omega_h"):
        fz.plan(base, require=None, space=["setup.omega_h=0:1"], overrides=[], within_assumptions=True)


@pytest.mark.parametrize("extra, message", [
    (["--space", "setup.nope=0:1"], "nope"),
    (["--space", "setup.filter_tau=1:1"], "LO < HI"),
    (["--space", "setup.filter_tau=2:1"], "LO < HI"),
    (["--space", "setup.filter_tau=0:x"], "numbers"),
    (["--space", "setup.filter_tau[0]=0:1"], "not a vector"),
    (["--require", "no_such_requirement"], "no such requirement"),
    (["--budget", "0"], "--budget"),
])
def test_bad_input_is_refused_with_a_clear_error(tmp_path, capsys, extra, message):
    argv = ["falsify", "nsv-perturbed-tuned", "--duration", "1", "--quiet", "--out", str(tmp_path / "out")]
    if "--require" not in extra:
        argv += ["--require", "theorem2_slow_surfaces_converge"]
    assert main(argv + extra) == 2
    assert message in capsys.readouterr().err


def test_an_unknown_method_is_refused():
    with pytest.raises(SystemExit) as e:
        main(["falsify", "nsv-nominal", "--method", "anneal", "--out", "x"])
    assert e.value.code == 2
    with pytest.raises(ConfigError, match="--method 'anneal'"):
        fz.optimiser("anneal", 2, 0, 4)
    assert math.isclose(fz.batch_size(4), 8)


def test_reproduce_falsify_adds_a_finding_that_cites_the_counterexample(tmp_path):
    from mjtestbed.studies.reproduce import _attach_falsifications

    doc = {"papers": {"nsv": {"citation": "NSV paper", "rows": [], "findings": []}}}
    _attach_falsifications(doc, tmp_path, workers=1, duration=None, progress=False, log=lambda *a: None)
    (finding,) = doc["papers"]["nsv"]["findings"]
    assert finding["falsify"] == "falsify/nsv" and "theorem2_slow_surfaces_converge" in finding["claim"]
    assert "within the paper's assumptions" in finding["claim"]
    res = json.loads((tmp_path / "falsify" / "nsv" / "falsify.json").read_text())
    assert res["within_assumptions"] and res["budget"] == next(v.claim for v in vehicles() if v.name == "nsv").budget
    if res["falsified"]:
        assert finding["counterexample"] == "falsify/nsv/counterexample" and "Rerun: mjtestbed run" in finding["claim"]
    assert "falsify/nsv" in (tmp_path / "report.md").read_text()

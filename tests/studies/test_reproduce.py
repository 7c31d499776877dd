"""`mjtestbed reproduce` and `mjtestbed readings` on small test-local plans (registered by monkeypatching the
registries of mjtestbed.experiments.readings): row expansion and the plant rule, verdict arithmetic, the command end
to end with a diverging row, resuming, the readings recorded in config.json, and the committed verdicts re-checked."""

import dataclasses
import json
import math
from pathlib import Path

import pytest

from mjtestbed.cli import main
from mjtestbed.errors import ConfigError
from mjtestbed.experiments import readings, registry
from mjtestbed.experiments.scenarios.fahv import MASS_LEAD, MASS_RIGID_CFM, _mass_options
from mjtestbed.studies import reproduce as rp
from mjtestbed.studies import batch
from mjtestbed.experiments.registry import get_scenario, scenario_names

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "docs" / "reproduction" / "reproduce.json"
PAPER_RMSE_H = 4.0        # a made-up "paper figure" (ft) for the test plan; its verdict follows from the run


def _hole(paper, name, default, **readings_):
    return readings.Hole(paper, name, f"which {name}?", tuple(
        readings.Reading(n, o, "eq. (1)", f"quote {n}", f"argument {n}") for n, o in readings_.items()),
        default, f"{default} is the printed one")


def _compare(metrics, scn):
    return {"rmse h": metrics["tracking"]["rmse"]["h"]}, {"rmse h": PAPER_RMSE_H}


@pytest.fixture
def plans(monkeypatch):
    """FAHV on the rigid-model mass data: the printed setup (diverges at ~1.1 s) and the -tuned setup under the
    non-default readings (flies);
    quadrotor (expansion only): a reading that selects a plant."""
    scenario_names()
    holes = {"fahv": {"kgamma": _hole("fahv", "kgamma", "printed", printed={"scheme_params.k_gamma": 4.0},
                                      relaxed={"scheme_params.k_gamma": 1.0}),
                      "start": _hole("fahv", "start", "table1", table1={"setup.start": "table1"},
                                     trim={"setup.start": "trim"}),
                      "mass": _hole("fahv", "mass", "rigid", rigid=_mass_options(**MASS_RIGID_CFM),
                                    lead=_mass_options(**MASS_LEAD))},
             "quadrotor": {"plant": _hole("quadrotor", "plant", "both", both={}, analytic={"plant": "analytic"})}}
    fahv = readings.Reproduction(
        "fahv", "A. Author, B. Author, A paper, Journal 1 (2000) 1-10.",
        (readings.ReproRow("fahv-nominal", duration=1.5),
         readings.ReproRow("fahv-nominal-tuned", {"kgamma": "relaxed", "start": "trim"}, duration=1.5)),
        _compare,
        (readings.Finding("the printed gains depart", (0,)),
         readings.Finding(lambda rows: f"the relaxed gain flies: rmse h {rows[1]['metrics']['rmse h']:.3g} ft",
                          (1,))), units={"rmse h": "ft"})
    quad = readings.Reproduction(
        "quadrotor", "C. Author, Another paper, 2001.",
        (readings.ReproRow("quadrotor"),
         readings.ReproRow("quadrotor", {"plant": "analytic"}, overrides=("scheme_params.rho=0.05",),
                           scheme="actor-critic-nndo-etc")),
        _compare)
    monkeypatch.setattr(readings, "HOLES", holes)
    monkeypatch.setattr(readings, "PLANS", {"fahv": fahv, "quadrotor": quad})
    return {"fahv": fahv, "quadrotor": quad}


def test_expansion_and_the_plant_rule(plans, monkeypatch):
    t = rp.expand("quadrotor", duration=None)
    base = get_scenario("quadrotor")
    # row 0 on every plant of its setup; row 1 on the plant its reading names, which is not passed via --set
    assert [(x.row, x.plant) for x in t] == [(0, p) for p in base.plants] + [(1, "analytic")]
    assert all(not o.startswith("plant=") for x in t for o in x.overrides)
    assert t[-1].overrides[-1] == "scheme_params.rho=0.05" and t[-1].values["plant"] == "analytic"
    assert t[-1].duration == base.duration and t[-1].scheme == "actor-critic-nndo-etc"
    assert sum(x.figure for x in t) == 1 and t[0].figure           # the default row of the setup, first plant
    f = rp.expand("fahv", duration=0.7)
    assert [x.duration for x in f] == [0.7, 0.7]                    # --duration replaces the rows' durations
    assert "scheme_params.k_gamma=1.0" in f[1].overrides and 'setup.start="trim"' in f[1].overrides
    assert "scheme_params.k_gamma=4.0" in f[0].overrides            # holes not named take their default
    scn = f[1].build_scenario()
    assert scn.scheme_params.k_gamma == 1.0 and scn.setup.start == "trim"
    assert registry.readings_in_force(scn) == {"kgamma": "relaxed", "start": "trim", "mass": "rigid"}
    notes = []        # a setup left at the default readings is reset to them: said, not silent
    rp.expand("fahv", log=notes.append)
    prefix = "note: reproduce fahv row 0 (fahv-nominal, default): mass=rigid sets "   # the plant and the nominal
    assert len(notes) == 6 and sorted(n[len(prefix):].split(".")[0] for n in notes) == ["nominal"] * 3 + \
        ["plant_params"] * 3 and all(n.startswith(prefix) for n in notes)
    notes.clear()
    monkeypatch.setitem(readings.PLANS, "fahv", dataclasses.replace(plans["fahv"], rows=(
        readings.ReproRow("fahv-nominal-tuned", {"start": "trim"}),)))
    rp.expand("fahv", log=notes.append)
    assert notes == ["note: reproduce fahv row 0 (fahv-nominal-tuned, start=trim): kgamma=printed sets "
                     "scheme_params.k_gamma to 4.0 (the setup has 1.0)"]


def test_a_papers_readings_apply_to_the_rows_whose_scheme_implements_it(plans, monkeypatch):
    """A row on a baseline scheme (it implements no paper) runs without the paper's readings; naming one of them
    there is a ConfigError."""
    monkeypatch.setitem(readings.HOLES, "quadrotor", {"rho": _hole(
        "quadrotor", "rho", "printed", printed={"scheme_params.rho": 0.05}, other={"scheme_params.rho": 0.1})})
    rows = (readings.ReproRow("quadrotor", plants=("mujoco",)),
            readings.ReproRow("quadrotor", plants=("mujoco",), scheme="cascaded-pid"))
    monkeypatch.setitem(readings.PLANS, "quadrotor", readings.Reproduction("quadrotor", "c", rows, _compare))
    paper, baseline = rp.expand("quadrotor")
    assert paper.scheme == "actor-critic-nndo-etc" and paper.overrides == ("scheme_params.rho=0.05",)
    assert baseline.scheme == "cascaded-pid" and baseline.overrides == ()
    monkeypatch.setitem(readings.PLANS, "quadrotor", readings.Reproduction("quadrotor", "c", (
        readings.ReproRow("quadrotor", {"rho": "other"}, scheme="cascaded-pid"),), _compare))
    with pytest.raises(ConfigError, match="row 0 .*its scheme 'cascaded-pid' does not implement quadrotor"):
        rp.expand("quadrotor")


def test_bad_rows_are_config_errors(plans, monkeypatch):
    bad = readings.Reproduction("fahv", "c", (readings.ReproRow("fahv-nominal", overrides=("scheme_params.nope=1",)),),
                                _compare)
    monkeypatch.setitem(readings.PLANS, "fahv", bad)
    with pytest.raises(ConfigError, match=r"reproduce fahv row 0 .*unknown field 'nope'"):
        rp.expand("fahv")
    monkeypatch.setitem(readings.PLANS, "fahv", readings.Reproduction(
        "fahv", "c", (readings.ReproRow("fahv-nominal", {"kgamma": "loose"}),), _compare))
    with pytest.raises(ConfigError, match="no reading 'loose'; allowed: printed, relaxed"):
        rp.expand("fahv")
    monkeypatch.setitem(readings.PLANS, "quadrotor", readings.Reproduction(
        "quadrotor", "c", (readings.ReproRow("quadrotor", {"plant": "analytic"}, plants=("mujoco",)),), _compare))
    with pytest.raises(ConfigError, match="row 0 .*plant='analytic', not among the row's plants mujoco"):
        rp.expand("quadrotor")


@pytest.mark.parametrize("status, ours, paper, verdict", [
    ("ok", {"a": 1.9, "b": 0.6}, {"a": 1.0, "b": 1.0}, "within 2x"),
    ("ok", {"a": 1.0, "b": 0.11}, {"a": 1.0, "b": 1.0}, "within 10x"),
    ("ok", {"a": 1.0, "b": 10.5}, {"a": 1.0, "b": 1.0}, "not reproduced"),
    ("ok", {"a": 1.0, "b": -1.0}, {"a": 1.0, "b": 1.0}, "not reproduced"),       # wrong sign
    ("ok", {"a": 1.0}, {"a": 1.0, "b": 2.0}, "not reproduced"),                 # a printed figure we lack
    ("ok", {"a": 0.0}, {"a": 0.0}, "within 2x"),
    ("ok", {"a": 3.0}, {}, "no paper figure"),
    ("ok", {"a": 3.0}, {"a": None, "note": "text"}, "no paper figure"),
    ("diverged", {"a": 1.0}, {"a": 1.0}, "diverges (t=3.8 s)"),
    ("error", {}, {"a": 1.0}, "error"),
])
def test_verdicts(status, ours, paper, verdict):
    ratio, v = rp.judge(status, 3.8, ours, paper)
    assert v == verdict
    for k in ratio:
        a, b = ours.get(k), paper.get(k)
        if isinstance(a, float) and isinstance(b, float) and a and b:
            assert math.isclose(ratio[k], a / b)
        else:
            assert ratio[k] is None


def test_ratio_is_none_where_missing_or_zero():
    ratio, v = rp.judge("ok", 1.0, {"a": 4.0, "b": 0.0, "c": 2.0}, {"a": 2.0, "b": 1.0, "d": 5.0})
    assert ratio == {"a": 2.0, "b": None, "c": None, "d": None} and v == "not reproduced"


def _reproduce(out, *extra):
    """The test plan's rows (their IT2 scheme draws its initial fuzzy weights) on two seeds each."""
    return main(["reproduce", "fahv", "--out", str(out), "--quiet", "--seeds", "2", *extra])


@pytest.mark.slow
def test_reproduce_end_to_end_and_resume(plans, tmp_path, monkeypatch, capsys):
    out = tmp_path / "rep"
    assert _reproduce(out, "--workers", "1", "--report-dir", str(tmp_path / "docs")) == 0
    assert {"reproduce.json", "report.md", "report.html", "plan.json", "runs"} <= {p.name for p in out.iterdir()}
    assert {p.name for p in (tmp_path / "docs").iterdir()} == {"reproduce.json", "report.md", "report.html",
                                                                 "ratios-fahv.png"}
    doc = json.loads((out / "reproduce.json").read_text())
    assert list(doc) == ["papers"] and list(doc["papers"]) == ["fahv"]
    entry = doc["papers"]["fahv"]
    assert set(entry) == {"citation", "rows", "findings"}
    rows = entry["rows"]
    keys = {"setup", "reading", "options", "plant", "status", "reason", "metrics", "paper_values", "ratio", "class",
            "verdict", "run_dir", "drawn", "seeds", "n", "counts", "pass_rate", "ci95", "baseline"}
    assert [set(r) - {"metrics_iqr"} for r in rows] == [keys] * 2
    printed, relaxed = rows
    assert printed["status"] == "diverged" and printed["verdict"].startswith("diverges (t=1.")
    assert printed["drawn"] == ["initial fuzzy weights"] and printed["seeds"] == [0, 1] and printed["n"] == 2
    assert printed["counts"]["diverged"] == 2 and printed["pass_rate"] == 0.0 and "metrics_iqr" not in printed
    assert printed["verdict"].endswith("; over 2 draws: diverges 2; requirements pass 0/2 (0 %, 95 % CI 0-66 %), "
                                       "2 diverged")
    assert printed["baseline"]["scheme"] == "luenberger-cfb" and printed["baseline"]["n"] == 1
    assert "alpha" in printed["reason"] and printed["metrics"]["simulated_s"] < 1.5
    assert relaxed["status"] == "ok" and relaxed["reading"] == "kgamma=relaxed, start=trim"
    assert relaxed["options"]["scheme_params.k_gamma"] == 1.0 and relaxed["options"]["duration"] == 1.5
    ours = relaxed["metrics"]["rmse h"]
    assert math.isclose(relaxed["ratio"]["rmse h"], ours / PAPER_RMSE_H)
    each = [json.loads((out / relaxed["run_dir"] / ".." / name / "metrics.json").read_text())["tracking"]["rmse"]["h"]
            for name in (Path(relaxed["run_dir"]).name, Path(relaxed["run_dir"]).name + "-seed1")]
    assert math.isclose(ours, sum(each) / 2)                            # the median of the two draws
    classes = [rp.judge("ok", 1.5, {"rmse h": v}, {"rmse h": PAPER_RMSE_H})[1] for v in each]
    assert relaxed["class"] == min(classes, key=rp._CLASSES.index)      # the worst of them
    assert relaxed["verdict"].startswith(relaxed["class"] + "; over 2 draws: ") and relaxed["n"] == 2
    assert entry["findings"][1] == {"claim": f"the relaxed gain flies: rmse h {ours:.3g} ft", "evidence": [1]}
    assert (out / printed["run_dir"] / "tracking.png").is_file()        # the figure of setup fahv-nominal
    config = json.loads((out / relaxed["run_dir"] / "config.json").read_text())
    assert config["scheme_params"]["k_gamma"] == 1.0 and "readings" in config
    md = (out / "report.md").read_text()
    assert "A. Author" in md and "| 0 | fahv-nominal | it2-observer-cfb | default | analytic | diverged at t=1." in md
    assert "`printed` (default)" in md and "`--set scheme_params.k_gamma=1.0`" in md and "(row 1)" in md
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 3 and len(html) < 3e6    # one per setup, and the ratios
    assert "### Summary" in md and "| fahv-nominal | analytic | diverges" in md
    assert "| fahv-nominal-tuned | analytic | " in md and "| rmse h | ft |" in md     # the deciding figure

    # resume: the same command runs nothing and leaves the run directories as they were
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("runs/fahv/*/sample.json")}      # 2 rows x 2 draws, 2 baselines
    firsts = sorted(p for p in stamps if "seed" not in p.parent.name and not p.parent.name.startswith("baseline-"))
    assert len(stamps) == 6 and [r["run_dir"] for r in rows] == [f"runs/fahv/{p.parent.name}" for p in firsts]
    ran = []
    real = batch.SampleTask.execute
    monkeypatch.setattr(batch.SampleTask, "execute", lambda task: ran.append(task.name) or real(task))
    capsys.readouterr()
    assert _reproduce(out, "--workers", "1") == 0
    assert ran == [] and "6 already recorded" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in out.glob("runs/fahv/*/sample.json")} == stamps
    # a changed duration changes the rows' commands: they are run again; --force reruns everything
    assert _reproduce(out, "--workers", "1", "--duration", "0.1") == 0 and len(ran) == 6
    assert _reproduce(out, "--workers", "1", "--duration", "0.1", "--force") == 0 and len(ran) == 12
    assert not [p for p in out.rglob(".*") if p.name != ".sweep.lock"]      # nothing half-written


def test_pool_tasks_pickle(plans):
    """What the process pool ships to a worker: the task, whose extra_files keeps the figure."""
    import pickle

    task = rp.expand("fahv", duration=0.05)[0]
    back = pickle.loads(pickle.dumps(task))
    assert back == task and back.figure
    outcome = back.execute()
    assert outcome["status"] == "ok" and outcome["files"]["tracking.png"][:8] == b"\x89PNG\r\n\x1a\n"


def test_output_dir_safety_and_bad_input(plans, tmp_path, capsys):
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("x")
    assert _reproduce(other) == 2 and "already exists and is not empty" in capsys.readouterr().err
    assert main(["reproduce", "nsv", "--out", str(tmp_path / "x")]) == 2
    assert "no reproduction plan for 'nsv'; known: fahv, quadrotor, all" in capsys.readouterr().err
    assert _reproduce(tmp_path / "y", "--workers", "0") == 2
    assert not (tmp_path / "y").exists()
    (other / "keep.txt").unlink()          # a DIR of another reproduce command is not resumed either
    (other / "plan.json").write_text(json.dumps({"reproduce": "fahv", "papers": ["fahv"]}))
    assert main(["reproduce", "quadrotor", "--out", str(other)]) == 2
    assert "already exists and is not empty; choose another path or pass --force" in capsys.readouterr().err


def test_readings_in_force_recorded_in_config(plans, tmp_path, monkeypatch):
    from mjtestbed.studies.execute import run_to_directory
    from mjtestbed.render.painters import Painters
    from mjtestbed.experiments.scenario import apply_overrides

    monkeypatch.setattr(Painters, "draw", lambda self, result, out: [])     # figures are not the point here
    scn = apply_overrides(get_scenario("fahv-nominal"), ["duration=0.05", "scheme_params.k_gamma=1.0"])
    run_to_directory(scn, tmp_path / "run")
    assert json.loads((tmp_path / "run" / "config.json").read_text())["readings"] == \
        {"kgamma": "relaxed", "start": "table1", "mass": "lead"}
    scn = apply_overrides(scn, ["scheme_params.k_gamma=2.0"])
    outcome = batch.SampleTask(0, "s", 1, "fahv-nominal", "analytic", "it2-observer-cfb", 0.05,
                               ("scheme_params.k_gamma=2.0",), {}, False, "").execute()
    assert outcome["config"]["readings"] == {"kgamma": "custom", "start": "table1", "mass": "lead"}


def test_readings_command(plans, capsys):
    assert main(["readings", "fahv"]) == 0
    text = capsys.readouterr().out
    assert "## fahv" in text and "A. Author" in text and "**kgamma**: which kgamma?" in text
    assert "`printed` (default): `--set scheme_params.k_gamma=4.0`" in text and "decided by: printed is" in text
    assert "`trim`: `--set setup.start=\"trim\"`. eq. (1): \"quote trim\" argument trim" in text
    assert main(["readings"]) == 0 and "## quadrotor" in capsys.readouterr().out
    assert main(["readings", "submarine"]) == 2
    assert "no readings for 'submarine'; known: fahv, quadrotor" in capsys.readouterr().err


@pytest.mark.slow
def test_the_committed_report_opens_with_a_summary_per_setup_and_every_number_has_a_unit(tmp_path):
    """docs/reproduction/report.md: per paper a summary row per setup (the deciding figure of a judged row is the
    one with the worst ours/paper factor) and the ratio figure; every table cell with a number has a unit; the
    report rewritten from reproduce.json alone is the committed one."""
    import shutil

    from mjtestbed.studies import reproduce_report
    from tests import tables

    docs = COMMITTED.parent
    md = (docs / "report.md").read_text()
    doc = json.loads(COMMITTED.read_text())
    found = tables.markdown_tables(md)
    exempt = ("#", "value")             # a row's index; an envelope value as its --set path takes it
    assert found and all(tables.unitless_cells(h, rows, exempt) == [] for h, rows in found)
    for paper, entry in doc["papers"].items():
        assert (docs / f"ratios-{paper}.png").is_file() == any(q for r in entry["rows"] for q in r["ratio"].values())
        summary = reproduce_report.summary(entry, paper)
        assert [r[0] for r in summary] == list(dict.fromkeys(r["setup"] for r in entry["rows"]))
        for line in summary:
            assert "| " + " | ".join(c.replace("|", "\\|") for c in line) + " |" in md, line
    for head, rows in found:
        if "figures: ours, paper [unit], ours/paper" in head:
            cells = [c for r in rows for c in r[head.index("figures: ours, paper [unit], ours/paper")].split("<br>")]
            values = {c: c.split(": ", 1)[1].split(" (x")[0].split() for c in cells if c != "-"}
            assert values and all(not tables.NUMBER.match(v[-1]) for v in values.values() if tables.NUMBER.match(v[0]))
            assert all(c.startswith("NN output t=0") for c, v in values.items() if v[-1] == "?")   # not declared
    nested = [(h, rows) for h, rows in tables.html_tables((docs / "report.html").read_text())
              if h == ["figure", "unit", "ours", "paper", "ours/paper [1]"]]     # a row's figures, one table per row
    assert len(nested) == sum(len(e["rows"]) for e in doc["papers"].values())
    assert all(tables.unitless_cells(h, rows) == [] for h, rows in nested)
    assert all(r[0].startswith("NN output t=0") for _, rows in nested for r in rows if r[1] == "?")  # undeclared
    row = {"class": "within 10x", "metrics": {"a": 3.0, "b": 1.0}, "paper_values": {"a": 1.0, "b": 0.2}}
    assert reproduce_report.deciding_figure(row) == "b"                  # factor 5 beats factor 3
    out = tmp_path / "rewritten"
    out.mkdir()
    shutil.copy(COMMITTED, out)
    reproduce_report.rewrite_reports(out)
    assert (out / "report.md").read_text() == md


def test_committed_verdicts_still_hold():
    """Re-runs a cheap subset of docs/reproduction/reproduce.json at the recorded options and duration: per paper
    (FAHV, NSV) up to three rows among those that simulated at most 40 s, the shortest of each verdict first; their
    status and verdict must come out as committed."""
    assert COMMITTED.is_file(), (f"{COMMITTED.relative_to(ROOT)} is missing: regenerate it with `mjtestbed reproduce "
                                 "all --out runs/reproduce --report-dir docs/reproduction` and commit the three files")
    doc = json.loads(COMMITTED.read_text())
    picked = []
    for paper in ("fahv", "nsv"):
        rows = sorted((r for r in doc["papers"].get(paper, {}).get("rows", [])
                       if r["status"] != "error" and (r["metrics"].get("simulated_s") or math.inf) <= 40),
                      key=lambda r: r["metrics"]["simulated_s"])
        first: dict = {}
        for r in rows:
            first.setdefault(r["verdict"].split(" (")[0], r)          # the shortest row of each verdict
        first = list(first.values())
        picked += [(paper, r) for r in (first + [r for r in rows if r not in first])[:3]]
    assert picked, f"{COMMITTED.relative_to(ROOT)} has no FAHV or NSV row that simulates at most 40 s"
    for paper, row in picked:
        fresh = rp.recheck_row(paper, row)
        where = f"{paper} {row['setup']} ({row['reading']}) on {row['plant']}"
        assert (fresh["status"], fresh["verdict"]) == (row["status"], row["verdict"]), \
            f"{where}: committed {row['status']}/{row['verdict']}, now {fresh['status']}/{fresh['verdict']}; " \
            "if the change is intended, regenerate docs/reproduction"

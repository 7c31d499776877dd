"""Every figure that compare, envelope (one and two axes), reproduce and falsify write, drawn and read back: no two
text boxes overlap, no legend covers a plotted point, no text reaches past the edge, and the title names the scheme(s)
shown. The run figures in their run directories are those `run` writes, checked per vehicle in
tests/test_conformance.py: here they are left out (no_run_figures) to keep the tests fast. The figures are written in
the format --figure-format asks for, those drawn in worker processes included."""

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from mjtestbed import api
from mjtestbed.cli import main
from mjtestbed.render import plots
from mjtestbed.studies import batch
from mjtestbed.studies import reproduce as rp
from mjtestbed.studies import reproduce_report
from mjtestbed.studies.compare import SchemeRun, _shown
from tests import figures

ROOT = Path(__file__).resolve().parents[2]
SCHEMES = ("fuzzy-ado-tsm", "tsm")
NSV = ["nsv-perturbed-tuned", "--duration", "0.4", "--set", "transient=0.2", "--quiet"]


@pytest.fixture
def no_run_figures(monkeypatch):
    """Runs write no figures of their own (render.plots.plot_jobs lists none)."""
    monkeypatch.setattr(plots, "plot_jobs", lambda result, out: [])


def _defects(found: list, names: dict) -> list[str]:
    """The problems of the figures found, each figure whose titles lack one of names {file name: [names]}, and
    each figure drawn that names does not list or listed that was not drawn."""
    out = [f"{k}: {p}" for k, problems, _ in found for p in problems]
    out += [f"{k}: {n!r} not in the title {t!r}" for k, _, t in found for n in names.get(k, ()) if n not in t]
    drawn = [k for k, _, _ in found]
    return out + [f"{k}: not expected" for k in drawn if k not in names] + \
        [f"{k}: not drawn" for k in names if k not in drawn]


def test_compare_and_its_one_axis_envelope(tmp_path, no_run_figures):
    out = tmp_path / "cmp"
    with figures.canvas() as found:
        assert main(["compare", *NSV, "--scheme", SCHEMES[0], "--scheme", SCHEMES[1], "--seeds", "1",
                     "--workers", "1", "--out", str(out), "--envelope", "plant_params.mass_scale=0.9:1.1:2"]) == 0
    names = {"compare_tracking.png": SCHEMES, "compare_errors.png": SCHEMES, "difference.png": SCHEMES,
             **{f"{kind}-{s}.png": [s] for kind in ("survival", "metric") for s in SCHEMES}}
    names = {k: [*v, "nsv-perturbed-tuned", "analytic"] for k, v in names.items()}
    defects = _defects(found, names)
    assert not defects, "\n".join(defects)


def test_a_two_axis_envelope(tmp_path):
    out = tmp_path / "env"
    with figures.canvas() as found:
        assert main(["envelope", *NSV, "--scheme", SCHEMES[0], "--scheme", SCHEMES[1], "--seeds", "1",
                     "--workers", "1", "--axis", "plant_params.mass_scale=0.8:1.2:2",
                     "--axis", "actuators.delay_ticks=0:4:2", "--out", str(out)]) == 0
    names = {"difference.png": SCHEMES, **{f"{kind}-{s}.png": [s] for kind in ("survival", "metric") for s in SCHEMES}}
    names = {k: [*v, "nsv-perturbed-tuned", "analytic"] for k, v in names.items()}
    defects = _defects(found, names)
    assert not defects, "\n".join(defects)


def test_reproduce_figures(tmp_path):
    """The ratio figure of each paper of the committed report (rewritten from its reproduce.json) and a row's
    tracking figure (drawn by its task, as a worker draws it)."""
    out = tmp_path / "rep"
    out.mkdir()
    shutil.copy(ROOT / "docs" / "reproduction" / "reproduce.json", out)
    doc = json.loads((out / "reproduce.json").read_text())
    task = rp.row_task("nsv", 0, "nsv-nominal", "analytic", {"scheme": "fuzzy-ado-tsm", "duration": 0.2},
                       figure=True)
    with figures.canvas() as found:
        reproduce_report.rewrite_reports(out)
        assert "tracking.png" in task.execute()["files"]
    names = {"tracking.png": ["fuzzy-ado-tsm", "nsv-nominal", "analytic"]}
    for paper, entry in doc["papers"].items():
        schemes = {r["options"]["scheme"] for r in entry["rows"]}
        if (out / reproduce_report.RATIOS.format(paper=paper)).is_file():
            names[reproduce_report.RATIOS.format(paper=paper)] = sorted(schemes)
    assert len(names) > 2
    defects = _defects(found, names)
    assert not defects, "\n".join(defects)


def test_falsify_figures(tmp_path, no_run_figures):
    scn = api.scenario("nsv-perturbed-tuned", duration=0.6)
    with figures.canvas() as found:
        doc = api.falsify(scn, out=tmp_path / "fz", budget=2, workers=1, within_assumptions=True, log=lambda *a: None)
    assert doc["run_dir"]                   # the counterexample's (or best sample's) run directory
    names = {"convergence.png": ["nsv-perturbed-tuned", "fuzzy-ado-tsm", "analytic"],
             "requirement.png": ["nsv-perturbed-tuned", "fuzzy-ado-tsm", "analytic"]}
    defects = _defects(found, names)
    assert not defects, "\n".join(defects)


@dataclass(frozen=True)
class OutputProbe:
    """A batch task that reports the figure output in force where it runs (a worker process)."""

    path: str

    def execute(self) -> dict:
        from mjtestbed.render.plots import current_output

        return {"output": list(current_output()), "pid": os.getpid(), "status": "ok", "simulated_s": 0.0}

    def failed(self, exc):
        raise exc

    def write(self, store: Path, outcome: dict) -> None:
        (Path(store) / f"{self.path}.json").write_text(json.dumps(outcome))


def test_figures_drawn_in_workers_take_the_format(tmp_path):
    """run (its painter processes) writes only SVG figures; a batch worker process writes in the format and dpi
    of the process that submitted the task, and a comparison's run so drawn writes PDF figures in its run
    directory; a sweep's figures take --figure-format and --dpi, and pass the canvas checks."""
    run = tmp_path / "run"
    assert main(["run", "nsv-nominal", "--duration", "0.2", "--figure-format", "svg", "--out", str(run)]) == 0
    drawn = [p.suffix for p in run.iterdir() if p.suffix in (".png", ".pdf", ".svg")]
    assert len(drawn) > 5 and set(drawn) == {".svg"}

    store = tmp_path / "probes"
    store.mkdir()
    with plots.figure_output("pdf", 50):
        batch.execute_tasks([OutputProbe("a"), OutputProbe("b")], store, workers=2, progress=False)
    seen = [json.loads(p.read_text()) for p in sorted(store.iterdir())]
    assert [s["output"] for s in seen] == [["pdf", 50]] * 2 and os.getpid() not in {s["pid"] for s in seen}

    scn, _ = api.prepare(api.scenario("nsv-nominal", duration=0.2))
    files = batch._execute(SchemeRun("fuzzy-ado-tsm/seed-0", scn), ("pdf", None))["files"]     # as a worker does
    drawn = [Path(f).suffix for f in files if Path(f).suffix in (".png", ".pdf", ".svg")]
    assert len(drawn) > 5 and set(drawn) == {".pdf"} and plots.current_output() == ("png", None)
    assert "<embed src='x.pdf'" in _shown("x.pdf") and "<img src='x.svg'" in _shown("x.svg")     # compare.html

    sweep = tmp_path / "sweep"
    with figures.canvas() as found:
        assert main(["sweep", "nsv-nominal", "--duration", "0.1", "--samples", "1", "--workers", "1", "--quiet",
                     "--figure-format", "svg", "--dpi", "50", "--out", str(sweep)]) == 0
    assert {p.name for p in sweep.iterdir() if p.suffix in (".png", ".pdf", ".svg")} == {"histograms.svg",
                                                                                          "boxplots.svg"}
    assert main(["sweep", "nsv-nominal", "--samples", "1", "--figure-format", "gif",
                 "--out", str(tmp_path / "no")]) == 2
    assert not (tmp_path / "no").exists()                    # refused before anything runs
    named = ["nsv-nominal", "fuzzy-ado-tsm", "analytic"]
    defects = _defects(found, {"histograms.svg": named, "boxplots.svg": named})
    assert not defects, "\n".join(defects)

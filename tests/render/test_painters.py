"""Figures drawn by painter processes forked before the simulation: the same files as drawn in one process, a
painter's error raised in the run with its message and nothing left on disk, no painter outliving its run."""

import os

import pytest

from mjtestbed.studies.execute import run_to_directory
from mjtestbed.experiments.registry import build_case, get_scenario
from mjtestbed.experiments.results import read_json
from mjtestbed.experiments.scenario import apply_overrides
from mjtestbed.render import painters, plots


@pytest.fixture
def forking(monkeypatch):
    """Painters fork here even inside a test worker that runs threads of its own (pytest-xdist)."""
    monkeypatch.setattr(painters.threading, "active_count", lambda: 1)
    monkeypatch.setattr(painters.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(painters, "PROCESSES", 2)


def _short(name="quadrotor-tuned", **over):
    return apply_overrides(get_scenario(name), ["duration=0.6", *[f"{k}={v}" for k, v in over.items()]])


def test_two_painters_share_the_figures_and_draw_each_once(tmp_path, forking, monkeypatch):
    original, log = plots.save_figure, tmp_path / "drawn.txt"

    def logged(fig, path, **kw):
        with open(log, "a") as f:                       # one short append per figure: whole lines
            f.write(f"{os.getpid()} {path.name}\n")
        return original(fig, path, **kw)

    monkeypatch.setattr(plots, "save_figure", logged)
    _, _, run = run_to_directory(_short("uuv-s1"), tmp_path / "run")
    drawn = [line.split() for line in log.read_text().splitlines()]
    names = sorted(name for _, name in drawn)
    assert names == sorted(read_json(run / "manifest.json")["plots"]) and len(names) == 12
    assert len({pid for pid, _ in drawn}) == 2 and str(os.getpid()) not in {pid for pid, _ in drawn}


def test_painters_write_the_same_figures_as_one_process(tmp_path, forking, monkeypatch):
    scn = _short()
    _, _, forked = run_to_directory(scn, tmp_path / "forked")
    monkeypatch.setattr(painters, "PROCESSES", 1)
    _, _, alone = run_to_directory(scn, tmp_path / "alone")
    names = read_json(forked / "manifest.json")["plots"]
    assert names == read_json(alone / "manifest.json")["plots"]
    assert names == ["tracking.png", "errors.png", "estimation.png", "standard_estimation.png", "inputs.png",
                     "path3d.png", "adaptive.png"]
    for name in names:
        assert (forked / name).read_bytes() == (alone / name).read_bytes(), name


def test_a_painters_figure_error_stops_the_run_and_leaves_nothing(tmp_path, forking, monkeypatch):
    original = plots.save_figure

    def strict(fig, path, **kw):
        if path.name == "inputs.png":
            fig.axes[0].set_ylabel("no unit")
        return original(fig, path, **kw)

    monkeypatch.setattr(plots, "save_figure", strict)      # inherited by the painters forked after this
    with pytest.raises(plots.FigureError, match="inputs.png: .*no unit"):
        run_to_directory(_short(), tmp_path / "run")
    assert list(tmp_path.iterdir()) == []


def test_no_painter_outlives_a_run_that_fails_before_drawing(tmp_path, forking):
    scn = _short()
    with pytest.raises(RuntimeError, match="stop"):
        with painters.Painters(scn, build_case(scn)) as p:
            pids = [pid for pid, _, _ in p.children]
            assert len(pids) == 2
            raise RuntimeError("stop")
    for pid in pids:
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)              # reaped: no longer a child of this process


def test_one_process_when_forking_is_off(tmp_path, monkeypatch):
    monkeypatch.setattr(painters.threading, "active_count", lambda: 3)   # other threads run: no fork
    scn = _short()
    with painters.Painters(scn, build_case(scn)) as p:
        assert p.children == []

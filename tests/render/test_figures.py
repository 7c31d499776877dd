"""Every figure the tool writes goes through render.plots.save_figure, which checks titles, axis labels with units,
legends and text size before saving and marks the PNG it wrote (every vehicle's run figures: tests/test_conformance.py).
"""

import json

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from mjtestbed.errors import ConfigError
from mjtestbed.render.plots import CHECK_KEY, FigureError, check_figure, figure_output, save_figure


def test_the_check_names_what_is_missing(tmp_path):
    fig, (a, b) = plt.subplots(2, 1)
    a.plot([0, 1], [0, 1], label="one")
    a.plot([0, 1], [1, 0], label="two")
    a.set_title("panel a")
    a.set_xlabel("t [s]")
    a.set_ylabel("x")                        # no unit
    b.plot([0, 1], [0, 1])                   # no title, no labels (x not shared)
    problems = " | ".join(check_figure(fig))
    assert "x label 'x' has no unit" not in problems and "y label 'x' has no unit" in problems
    assert "no legend" in problems and "axis 1: no title" in problems and "axis 1: no x label" in problems
    with pytest.raises(FigureError):
        save_figure(fig, tmp_path / "bad.png")
    assert not list(tmp_path.iterdir())


def test_a_labelled_figure_passes_and_is_marked(tmp_path):
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(np.arange(3), np.arange(3), label="a")
    ax.plot(np.arange(3), -np.arange(3), label="b")
    ax.legend()
    ax.set(title="ok", xlabel="t [s]", ylabel="ratio [-]")
    p = save_figure(fig, tmp_path / "ok.png")
    with Image.open(p) as im:
        assert im.info[CHECK_KEY] == "passed" and im.size[0] == 640


def test_the_figure_format_and_dpi_are_how_figures_are_written(tmp_path):
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot([0, 1], [0, 1])
    ax.set(title="ok", xlabel="t [s]", ylabel="x [m]")
    with figure_output("png", 150):
        p = save_figure(fig, tmp_path / "ok.png")
    with Image.open(p) as im:
        assert im.size == (1200, 450)
    for bad, option in ((("jpg", None), "--figure-format"), (("png", 5), "--dpi")):
        with pytest.raises(ConfigError, match=option):
            with figure_output(*bad):
                pass


@pytest.mark.parametrize("fmt,magic", [("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_a_run_writes_its_figures_in_the_format_asked_and_lists_them(fmt, magic, tmp_path, capsys):
    from mjtestbed.cli import main

    out = tmp_path / "run"
    assert main(["run", "quadrotor", "--duration", "0.2", "--quiet", "--out", str(out), "--figure-format", fmt,
                 "--dpi", "150"]) == 0
    listed = json.loads((out / "manifest.json").read_text())["plots"]
    assert len(listed) >= 4 and sorted(listed) == sorted(p.name for p in out.iterdir() if p.suffix == f".{fmt}")
    assert not list(out.glob("*.png"))
    assert all((out / name).read_bytes().startswith(magic) for name in listed)

"""Test helper: what a figure holds when it is saved, and whether the PNG written is a real picture.

`capture()` wraps matplotlib's Figure.savefig for the duration of a with-block and records, per saved file (keyed by
the file's name without a leading '.' and a '.tmp-PID' part), every visible axes: title, axis labels, and the (x, y)
data and label of each line, the heights of its bars. `check_png(path, fig)` reads the image back: its pixel size must be the figure's size
at the dpi used, and it must not be blank (ink on a good part of it, several colours). `texts_outside_canvas(fig)`
lists the texts of a drawn figure that reach past its edges, `overlapping_texts(fig)` the pairs of texts that overlap
and `legends_over_points(fig)` the legends that cover a plotted point.
"""

from __future__ import annotations

import contextlib
import re
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.figure
import matplotlib.image
import matplotlib.patches
import numpy as np

from mjtestbed.render import painters
from mjtestbed.render.plots import decimate_indices


@dataclass
class Line:
    label: str
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray | None = None       # 3-D lines: their data coordinates (x, y, z)


@dataclass
class Axes:
    title: str
    xlabel: str
    ylabel: str
    lines: list[Line]
    n_patches: int
    n_collections: int
    bar_heights: list[float] = field(default_factory=list)     # heights of the rectangles (histogram bars)

    def line(self, label: str) -> Line:
        found = [ln for ln in self.lines if ln.label == label]
        assert len(found) == 1, f"no single line labelled {label!r} in {[ln.label for ln in self.lines]}"
        return found[0]


@dataclass
class Figure:
    axes: list[Axes]
    size_px: tuple[int, int]          # (height, width) at the dpi it was saved with
    texts: list[str] = field(default_factory=list)
    tight: bool = False               # saved with bbox_inches="tight": the pixel size is not the figure's

    def with_ylabel(self, pattern: str) -> list[Axes]:
        return [a for a in self.axes if re.search(pattern, a.ylabel)]


def _summary(fig, dpi, tight: bool) -> Figure:
    axes = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        lines = [Line(ln.get_label(), *(np.asarray(v, dtype=float) for v in ln.get_data_3d()))
                 if hasattr(ln, "get_data_3d") else
                 Line(ln.get_label(), np.asarray(ln.get_xdata(), dtype=float), np.asarray(ln.get_ydata(), dtype=float))
                 for ln in ax.get_lines()]
        bars = [float(p.get_height()) for p in ax.patches if isinstance(p, matplotlib.patches.Rectangle)]
        axes.append(Axes(ax.get_title(), ax.get_xlabel(), ax.get_ylabel(), lines, len(ax.patches),
                         len(ax.collections), bars))
    w, h = fig.get_size_inches() * (dpi or fig.dpi)
    texts = [t.get_text() for t in fig.texts] + ([fig._suptitle.get_text()] if fig._suptitle else [])
    return Figure(axes, (int(round(h)), int(round(w))), texts, tight)


def file_key(fname) -> str:
    name = Path(str(fname)).name
    return re.sub(r"\.tmp-\d+(\.\w+)$", r"\1", name.lstrip("."))


@contextlib.contextmanager
def capture():
    """Yield a dict {file name: Figure} filled as figures are saved."""
    saved: dict[str, Figure] = {}
    original = matplotlib.figure.Figure.savefig

    def savefig(self, fname, *args, **kwargs):
        saved[file_key(fname)] = _summary(self, kwargs.get("dpi"), kwargs.get("bbox_inches") == "tight")
        return original(self, fname, *args, **kwargs)

    matplotlib.figure.Figure.savefig = savefig
    processes, painters.PROCESSES = painters.PROCESSES, 1     # figures drawn in a painter process would not be seen
    try:
        yield saved
    finally:
        painters.PROCESSES = processes
        matplotlib.figure.Figure.savefig = original


def check_png(path, fig: Figure, *, min_ink: float = 0.01) -> None:
    """The PNG at path has the figure's pixel size (within tight-layout rounding) and is not blank."""
    img = matplotlib.image.imread(str(path))
    assert img.ndim == 3 and img.shape[2] in (3, 4), img.shape
    h, w = fig.size_px
    if fig.tight:
        assert img.shape[0] >= 0.3 * h and img.shape[1] >= 0.3 * w, (img.shape, fig.size_px)
    else:
        assert abs(img.shape[0] - h) <= 2 and abs(img.shape[1] - w) <= 2, (img.shape, fig.size_px)
    rgb = img[::2, ::2, :3]
    ink = np.mean(np.any(rgb < 0.9, axis=-1))
    assert ink > min_ink, f"{path}: only {ink:.2%} of the pixels are not white"
    q = np.rint(rgb * 15).astype(np.int64)
    colours = np.count_nonzero(np.bincount((q[..., 0] * 256 + q[..., 1] * 16 + q[..., 2]).ravel(), minlength=4096))
    assert colours >= 3, f"{path}: {colours} colours"


def check_axes_have_data(fig: Figure) -> None:
    """Every line of every visible axes has finite data, each axes that draws lines has one of at least two points,
    and some line of the figure is not constant."""
    drawn = [ax for ax in fig.axes if ax.lines]
    assert drawn, "no axes draws a line"
    for ax in drawn:
        for ln in ax.lines:
            assert np.all(np.isfinite(ln.y)) and (ln.z is None or np.all(np.isfinite(ln.z))), (ax.ylabel, ln.label)
        assert any(ln.y.size > 1 for ln in ax.lines), (ax.ylabel, ax.title)
    assert any(np.ptp(ln.y) > 0 for ax in drawn for ln in ax.lines if ln.y.size > 1)


def axes_drawing(fig: Figure, *ys, x=None, z=None, rtol: float = 1e-9) -> Axes | None:
    """The first axes that draws a line for each of the full-length arrays ys (against x, and z for a 3-D line, when
    given), or None. A line is drawn from the samples render.plots.decimate_indices keeps of (x, y, z), which are
    what it is compared with (all of them for a short line)."""
    def close(a, b):
        return a.shape == b.shape and np.allclose(a, b, rtol=rtol, atol=1e-12 * (np.max(np.abs(b), initial=0) + 1e-300))

    def match(ln, y):
        coords = [np.asarray(c, dtype=float) for c in (x, y, z) if c is not None]
        keep = decimate_indices(*coords)
        if not close(ln.y, np.asarray(y, dtype=float)[keep]):
            return False
        if x is not None and not close(ln.x, np.asarray(x, dtype=float)[keep]):
            return False
        return z is None or (ln.z is not None and close(ln.z, np.asarray(z, dtype=float)[keep]))

    return next((ax for ax in fig.axes if all(any(match(ln, y) for ln in ax.lines) for y in ys)), None)


def _drawn_texts(fig) -> list:
    """The visible, non-empty texts of a drawn figure: titles, axis and tick labels, offsets, legend entries."""
    texts = [*fig.texts, *(t for t in (fig._suptitle,) if t is not None)]
    for leg in fig.legends:
        texts += leg.get_texts()
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        texts += [ax.title, ax._left_title, ax._right_title, *ax.texts]
        for axis in ax._axis_map.values():
            if not axis.get_visible():                  # e.g. the x axis of a twin
                continue
            # the ticks inside the view, those the draw drew (a 3-D axis places its tick labels only while drawing)
            drawn = [] if hasattr(ax, "get_zlim") else axis._update_ticks()
            texts += [axis.label, axis.get_offset_text(), *(t.label1 for t in drawn), *(t.label2 for t in drawn)]
        if ax.get_legend() is not None:
            texts += ax.get_legend().get_texts()
    return list({id(t): t for t in texts if t.get_visible() and t.get_text().strip()}.values())


def texts_outside_canvas(fig) -> list[str]:
    """The visible texts of a drawn figure (titles, axis and tick labels, offsets, legends) that reach past its
    edges by more than a pixel."""
    renderer = fig.canvas.get_renderer()
    w, h = fig.canvas.get_width_height()
    out = []
    for t in _drawn_texts(fig):
        b = t.get_window_extent(renderer)
        if b.x0 < -1 or b.y0 < -1 or b.x1 > w + 1 or b.y1 > h + 1:
            out.append(f"{t.get_text()!r} at ({b.x0:.0f}..{b.x1:.0f}, {b.y0:.0f}..{b.y1:.0f}) of {w} x {h} px")
    return out


def overlapping_texts(fig, *, tol_px: float = 1.0) -> list[str]:
    """The pairs of visible texts of a drawn figure whose boxes overlap by more than tol_px each way."""
    renderer = fig.canvas.get_renderer()
    texts = _drawn_texts(fig)
    boxes = np.array([t.get_window_extent(renderer).extents for t in texts]).reshape(-1, 4)   # x0 y0 x1 y1
    out = []
    for i in range(len(texts)):
        ox = np.minimum(boxes[i, 2], boxes[i + 1:, 2]) - np.maximum(boxes[i, 0], boxes[i + 1:, 0])
        oy = np.minimum(boxes[i, 3], boxes[i + 1:, 3]) - np.maximum(boxes[i, 1], boxes[i + 1:, 1])
        for j in np.flatnonzero((ox > tol_px) & (oy > tol_px)):
            out.append(f"{texts[i].get_text()!r} overlaps {texts[i + 1 + j].get_text()!r}")
    return out


def _segments(xy: np.ndarray) -> np.ndarray:
    """A line's vertices, and 20 points along each segment of a line of up to 10 vertices (a bound or a level)."""
    if not 2 <= len(xy) <= 10:
        return xy
    return np.concatenate([np.linspace(a, b, 20) for a, b in zip(xy[:-1], xy[1:])])


def legends_over_points(fig) -> list[str]:
    """The legends of a drawn figure whose box covers a plotted point (a vertex of a line, a point along a line of
    few vertices, or a marker) of their axes (a figure legend: of any axes); 3-D axes are left out (their points are
    projected while drawing)."""
    renderer = fig.canvas.get_renderer()
    out = []
    legends = [(ax.get_legend(), [ax]) for ax in fig.axes if ax.get_visible() and ax.get_legend() is not None]
    legends += [(leg, list(fig.axes)) for leg in fig.legends]
    for leg, axes in legends:
        box = leg.get_window_extent(renderer)
        for ax in axes:
            if hasattr(ax, "get_zlim") or not ax.get_visible():
                continue
            pts = [_segments(ln.get_transform().transform(ln.get_xydata())) for ln in ax.get_lines()
                   if ln.get_visible()]
            pts += [c.get_offset_transform().transform(c.get_offsets()) for c in ax.collections
                    if c.get_visible() and len(c.get_offsets())]
            if not pts:
                continue
            xy = np.concatenate([p.reshape(-1, 2) for p in pts])
            inside = np.count_nonzero((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0)
                                      & (xy[:, 1] < box.y1))
            if inside:
                out.append(f"legend of {ax.get_title() or ax.get_ylabel()!r} covers {inside} plotted points")
    return out


def titles(fig) -> str:
    """The figure's title and its visible axes' titles, one per line."""
    parts = [fig._suptitle.get_text()] if fig._suptitle is not None else []
    for ax in fig.axes:
        if ax.get_visible():
            parts += [ax.get_title(loc) for loc in ("left", "center", "right")]
    return "\n".join(p for p in parts if p)


@contextlib.contextmanager
def canvas():
    """Yield a list of (file name, problems, titles) filled as figures are saved (in this process: painters off):
    each figure drawn first, its problems the overlapping texts (overlapping_texts), the legends over plotted
    points (legends_over_points) and the texts past its edges (texts_outside_canvas); titles as titles() gives."""
    found: list[tuple[str, list[str], str]] = []
    original = matplotlib.figure.Figure.savefig

    def savefig(self, fname, *args, **kwargs):
        self.canvas.draw()
        found.append((file_key(fname), overlapping_texts(self) + legends_over_points(self)
                      + texts_outside_canvas(self), titles(self)))
        return original(self, fname, *args, **kwargs)

    matplotlib.figure.Figure.savefig = savefig
    processes, painters.PROCESSES = painters.PROCESSES, 1
    try:
        yield found
    finally:
        painters.PROCESSES = processes
        matplotlib.figure.Figure.savefig = original

"""Plots written with every run, from the timeseries and the scenario's Analysis (the papers' figure types), and the
one function every figure of the tool is saved through (save_figure), which checks it first. This module is the one
place that selects matplotlib's Agg backend and imports pyplot: figure code takes `plt` from here.

The check (check_figure): every visible axis has a title (its own or the figure's), x and y (and z) labels that carry
a unit in brackets ("t [s]", "phi [rad]", "[-]" for dimensionless quantities; a label shared from an axis it shares
with counts), a legend where it has more than one labelled line, and text large enough to read when the PNG is shown
640 px wide. A saved PNG records that it passed (text key CHECK_KEY), so a test can read it back from any run.

Before it is drawn, every line longer than MAX_POINTS is decimated (decimate_indices): a 40 s run at 1 kHz draws as
fast as a short one and looks the same, since each bucket keeps its extreme samples.
"""

from __future__ import annotations

import contextlib
import math
import re
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["axes.formatter.limits"] = (-3, 5)   # scientific tick labels outside 1e-3..1e5: short labels
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mjtestbed.errors import ConfigError  # noqa: E402
from mjtestbed.experiments import registry, standard  # noqa: E402
from mjtestbed.experiments.results import signal_meta  # noqa: E402
from mjtestbed.experiments.vehicle import VehicleFigure  # noqa: E402

WIDTH_IN = 8.0              # figure width, inches: 640 px at DPI
DPI = 80
MIN_FONT_PX_AT_640 = 8.0    # smallest text height (px) when the PNG is scaled to 640 px wide
FIGURE_COST = 2             # a figure's drawing time besides its panels (title, layout, PNG), in panels
MAX_POINTS = 2000           # most points drawn per line: 1000 min/max buckets, more than the pixel columns of a panel
CHECK_KEY = "mjtestbed-figure-check"
PNG_COMPRESSION = 1         # zlib level of the PNGs: 1.6x faster to encode than the default 6, files no larger
FORMATS = ("png", "pdf", "svg")   # what --figure-format allows
_OUTPUT = {"format": "png", "dpi": None}   # set by figure_output: how save_figure writes (None dpi: 640 px wide)
_UNIT = re.compile(r"\[[^\]?]+\]")


class FigureError(ValueError):
    """A figure lacks a title, a labelled axis with units, a legend, or readable text (a bug in the plot code)."""


def _shared_label(ax, axis: str, fig) -> str:
    own = getattr(ax, f"get_{axis}label")()
    if own:
        return own
    if axis in ("x", "y"):
        group = getattr(ax, f"get_shared_{axis}_axes")()
        for other in group.get_siblings(ax):
            if other in fig.axes and getattr(other, f"get_{axis}label")():
                return getattr(other, f"get_{axis}label")()
        sup = getattr(fig, f"_sup{axis}label", None)
        if sup is not None and sup.get_text():
            return sup.get_text()
    return ""


def _labelled_artists(ax) -> list:
    return [a for a in (*ax.get_lines(), *ax.collections, *ax.patches)
            if a.get_label() and not a.get_label().startswith("_")]


def _texts(fig) -> list:
    """The figure's text artists: its own, and per axis the titles, labels, texts, legend entries and one tick
    label of each axis (tick labels share their axis' size; walking every tick artist costs more than drawing)."""
    out = list(fig.texts) + [t for t in (fig._suptitle, getattr(fig, "_supxlabel", None),
                                         getattr(fig, "_supylabel", None)) if t is not None]
    for leg in fig.legends:
        out.extend(leg.get_texts())
    for ax in fig.axes:
        out.extend([ax.title, ax._left_title, ax._right_title, *ax.texts])
        if ax.get_legend() is not None:
            out.extend(ax.get_legend().get_texts())
        for axis in ax._axis_map.values():
            out.append(axis.label)
            if axis.get_major_locator().__class__.__name__ != "NullLocator":
                out.append(_Sized(axis.majorTicks[0].label1.get_fontsize()))
    return out


class _Sized:
    """Stands for the tick labels of an axis in the font-size check (their text exists only once drawn)."""

    def __init__(self, size: float):
        self.size = size

    def get_fontsize(self) -> float:
        return self.size

    def get_visible(self) -> bool:
        return True

    def get_text(self) -> str:
        return "0"


def check_figure(fig) -> list[str]:
    """The problems that make a figure fail the rules above (an empty list when it passes)."""
    problems = []
    legend_labels = {t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()}
    shared_title = fig._suptitle is not None and fig._suptitle.get_text()
    width_in = fig.get_size_inches()[0]
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible() or not ax.axison:
            continue
        name = ax.get_title() or f"axis {i}"
        if ax.get_label() == "<colorbar>":                # a colour bar: its one label, with units
            label = ax.get_ylabel() or ax.get_xlabel()
            if not _UNIT.search(label or ""):
                problems.append(f"colour bar label {label!r} has no unit in brackets")
            continue
        if not (ax.get_title() or ax.get_title("left") or shared_title):
            problems.append(f"{name}: no title")
        for axis in ("x", "y", "z") if hasattr(ax, "get_zlabel") else ("x", "y"):
            label = _shared_label(ax, axis, fig)
            if not label:
                problems.append(f"{name}: no {axis} label")
            elif not _UNIT.search(label):
                problems.append(f"{name}: {axis} label {label!r} has no unit in brackets")
        labels = {a.get_label() for a in _labelled_artists(ax)}
        if len(labels) > 1 and ax.get_legend() is None and not fig.legends and not labels <= legend_labels:
            problems.append(f"{name}: {len(labels)} labelled lines but no legend")
    sizes = [t.get_fontsize() for t in _texts(fig) if t.get_visible() and t.get_text()]
    if sizes:
        px = min(sizes) / 72.0 * 640.0 / width_in
        if px < MIN_FONT_PX_AT_640:
            problems.append(f"text of {min(sizes):g} pt on a {width_in:g} in wide figure is {px:.1f} px at 640 px "
                            f"wide (at least {MIN_FONT_PX_AT_640:g})")
    return problems


def _is_monotone(c: np.ndarray) -> bool:
    d = np.diff(c)
    return bool(np.all(d >= 0) or np.all(d <= 0))


def decimate_indices(*coords, cap: int = MAX_POINTS) -> np.ndarray:
    """Indices (increasing, at most cap) of the samples a line through coords (arrays of one length n) keeps: all of
    them when n <= cap; else the first and the last, and in each of equal buckets of samples the ones where each
    non-monotone coordinate is lowest and highest (a monotone one, such as time, has its extremes at the ends). NaNs
    are skipped in the search for the extremes."""
    n = len(coords[0])
    if n <= cap:
        return np.arange(n)
    free = [c for c in (np.asarray(c, dtype=float) for c in coords) if not _is_monotone(c)]
    if not free:
        return np.unique(np.linspace(0, n - 1, cap).round().astype(np.int64))
    buckets = max(1, (cap - 2) // (2 * len(free)))
    size = -(-n // buckets)
    keep = [np.array([0, n - 1])]
    start = np.arange(buckets) * size
    for c in free:
        for fill, pick in ((np.inf, np.argmin), (-np.inf, np.argmax)):
            padded = np.full(buckets * size, fill)
            padded[:n] = np.where(np.isnan(c), fill, c)
            keep.append(start + pick(padded.reshape(buckets, size), axis=1))
    return np.unique(np.minimum(np.concatenate(keep), n - 1))


def _decimate_lines(fig) -> None:
    """Every line of the figure with more than MAX_POINTS points redrawn through decimate_indices (2-D and 3-D)."""
    for ax in fig.axes:
        for ln in ax.get_lines():
            if hasattr(ln, "get_data_3d"):
                data = [np.asarray(v) for v in ln.get_data_3d()]
            else:
                data = [np.asarray(v) for v in ln.get_data(orig=True)]
            if data[0].ndim != 1 or data[0].size <= MAX_POINTS:
                continue
            keep = decimate_indices(*data)
            if hasattr(ln, "set_data_3d"):
                ln.set_data_3d(*(v[keep] for v in data))
            else:
                ln.set_data(*(v[keep] for v in data))


_CORNERS = (1, 2, 3, 4)     # legend codes: upper right, upper left, lower left, lower right
_HEADROOM = 0.03            # gap (axes fraction) kept between the data and a legend given room above them


def _along(xy: np.ndarray, n: int = 50) -> np.ndarray:
    """The vertices of a line of few vertices (a bound, a reference level: up to 10) with n points along each of
    its segments, so that a legend over the middle of a long segment counts as over the line."""
    if len(xy) < 2 or len(xy) > 10:
        return xy
    s = np.linspace(0.0, 1.0, n)[:, None]
    return np.concatenate([a + s * (b - a) for a, b in zip(xy[:-1], xy[1:])])


def _axes_points(ax) -> np.ndarray:
    """(n, 2) axes-fraction coordinates of the drawn points of a 2-D axes: line vertices (along the segments of a
    line of few vertices: _along) and markers (finite)."""
    to_axes = ax.transAxes.inverted()
    pts = [_along(ln.get_transform().transform(np.asarray(ln.get_xydata(), dtype=float))) for ln in ax.get_lines()
           if ln.get_visible() and np.size(ln.get_xdata()) > 0]
    pts += [c.get_offset_transform().transform(np.asarray(c.get_offsets(), dtype=float)) for c in ax.collections
            if c.get_visible() and len(c.get_offsets())]
    if not pts:
        return np.empty((0, 2))
    xy = to_axes.transform(np.concatenate([p.reshape(-1, 2) for p in pts]))
    return xy[np.all(np.isfinite(xy), axis=1)]


def _covered(leg, ax, renderer, xy: np.ndarray) -> tuple[int, float, float]:
    """(points of xy inside the legend's box, minus their least distance to it, the box's bottom), in axes
    fraction: the smaller the better a place it is."""
    box = leg.get_window_extent(renderer).transformed(ax.transAxes.inverted())
    dx = np.maximum(np.maximum(box.x0 - xy[:, 0], xy[:, 0] - box.x1), 0.0)
    dy = np.maximum(np.maximum(box.y0 - xy[:, 1], xy[:, 1] - box.y1), 0.0)
    inside = (dx == 0) & (dy == 0)
    gap = float(np.hypot(dx, dy).min()) if xy.size else 1.0
    return int(np.count_nonzero(inside)), -gap, box.y0


def _raise_top(ax, scale: float) -> None:
    """Extend the y range upwards: what was at axes fraction f is at f * scale after (scale < 1)."""
    lo, hi = ax.get_ylim()
    if ax.get_yscale() == "log":
        lo, hi = np.log10(lo), np.log10(hi)
        ax.set_ylim(10 ** lo, 10 ** (lo + (hi - lo) / scale))
    else:
        ax.set_ylim(lo, lo + (hi - lo) / scale)


def _place_best_legends(fig) -> None:
    """Each legend of a 2-D axes placed 'best' (matplotlib's default) moves to the corner of its axes whose box
    covers none of the drawn points, the farthest from them of those; where every corner covers some, the y range
    grows upwards until the upper corner with fewer points covers none. The same intent as matplotlib's search, at
    a fraction of its cost (it tests every vertex against every candidate box while drawing), and it never leaves
    data under a legend."""
    renderer = None
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is None or leg._loc not in (0, None) or hasattr(ax, "get_zlim") or leg._bbox_to_anchor is not None:
            continue
        ax.viewLim                                    # applies pending autoscaling (a figure not drawn yet)
        xy = _axes_points(ax)
        renderer = renderer or fig.canvas.get_renderer()
        counts = {}
        for code in _CORNERS:
            leg.set_loc(code)
            counts[code] = _covered(leg, ax, renderer, xy)
        best = min(_CORNERS, key=lambda c: counts[c][:2])
        if counts[best][0]:
            best = min((1, 2), key=lambda c: counts[c][:2])
            top = min(xy[:, 1].max(), 1.0)            # the highest point in view, axes fraction
            if top > 0:
                _raise_top(ax, max(counts[best][2] - _HEADROOM, 0.2) / top)
        leg.set_loc(best)


def fixed_layout(fig, *, left=0.95, right=0.2, bottom=0.6, top=None, wspace=0.95, hspace=0.35) -> None:
    """Lay a figure of one subplot grid out with margins and gaps in inches (top: from the suptitle's lines),
    instead of save_figure's tight layout, which measures every tick label by drawing the figure once more. For
    the figures every run writes; the gaps suit y labels with units and shared x axes (inner tick labels hidden)."""
    w, h = fig.get_size_inches()
    if top is None:
        sup = fig._suptitle.get_text() if fig._suptitle is not None else ""
        top = 0.3 + 0.27 * (sup.count("\n") + 1 if sup else 0)
    gs = fig.axes[0].get_subplotspec().get_gridspec()
    rows, cols = gs.get_geometry()
    ax_w = max((w - left - right - (cols - 1) * wspace) / cols, 0.1)
    ax_h = max((h - top - bottom - (rows - 1) * hspace) / rows, 0.1)
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        wspace=wspace / ax_w, hspace=hspace / ax_h)
    fig._mjtestbed_laid_out = True


def check_output(figure_format: str = "png", dpi: float | None = None) -> tuple[str, float | None]:
    """(figure_format, dpi) checked: a format of FORMATS and None or a dpi in 20..1200 dots per inch (ConfigError
    naming the option otherwise)."""
    if figure_format not in FORMATS:
        raise ConfigError(f"--figure-format: {figure_format!r} is not allowed; allowed: {', '.join(FORMATS)}")
    if dpi is not None and not (isinstance(dpi, (int, float)) and math.isfinite(dpi) and 20 <= dpi <= 1200):
        raise ConfigError(f"--dpi: {dpi!r} is not allowed; allowed: a number of dots per inch in 20..1200")
    return figure_format, dpi


def current_output() -> tuple[str, float | None]:
    """(figure_format, dpi) that save_figure writes with now (figure_output's, else ("png", None))."""
    return _OUTPUT["format"], _OUTPUT["dpi"]


@contextlib.contextmanager
def figure_output(figure_format: str = "png", dpi: float | None = None):
    """Within the block, every figure saved in this process and in processes forked from it (render.painters) is
    written as figure_format (FORMATS; its suffix replaces the path's) at dpi (None: 640 px wide or more)."""
    previous = dict(_OUTPUT)
    _OUTPUT["format"], _OUTPUT["dpi"] = check_output(figure_format, dpi)
    try:
        yield
    finally:
        _OUTPUT.update(previous)


def save_figure(fig, path: Path, *, rect=(0.0, 0.0, 1.0, 1.0)) -> Path:
    """Decimate its long lines (_decimate_lines), lay the figure out (tight, within rect, unless fixed_layout did),
    place 'best' legends (_place_best_legends), check it (FigureError listing every problem), write it atomically
    in figure_output's format (PNG by default, 640 px wide or more) and close it. Returns the path written (its
    suffix the format's)."""
    path = Path(path).with_suffix("." + _OUTPUT["format"])
    _decimate_lines(fig)
    if not getattr(fig, "_mjtestbed_laid_out", False):
        fig.tight_layout(rect=rect)
    _place_best_legends(fig)
    problems = check_figure(fig)
    if problems:
        plt.close(fig)
        raise FigureError(f"{path.name}: " + "; ".join(problems))
    dpi = _OUTPUT["dpi"] or max(DPI, 640.0 / fig.get_size_inches()[0])
    png = {"metadata": {CHECK_KEY: "passed"}, "pil_kwargs": {"compress_level": PNG_COMPRESSION}}
    from mjtestbed.experiments.results import atomic_path

    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format=_OUTPUT["format"], **(png if _OUTPUT["format"] == "png" else {}))
    finally:
        plt.close(fig)
    return path


def wrapped(title: str, width: int = 80) -> str:
    """title with each of its lines wrapped at width characters (a 9 pt title on a 6.4 in wide figure holds about
    90)."""
    return "\n".join(textwrap.fill(line, width) for line in title.split("\n"))


def labelled(name: str, unit: str | None) -> str:
    """'phi [rad]'; '[-]' stands for a dimensionless quantity, '[?]' for a unit nobody declared."""
    return f"{name} [{unit or '-'}]" if unit is not None else f"{name} [?]"


def _grid(n: int, row_height: float = 1.7, cols: int | None = None, sharex: bool = True):
    cols = cols or (1 if n <= 3 else 2)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH_IN, row_height * rows + 0.8), sharex=sharex, squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat)


def _xlabels(axes, n: int) -> None:
    """'t [s]' under the bottom panel of each column of a _grid of n panels."""
    cols = axes[0].get_subplotspec().get_gridspec().ncols
    for i, ax in enumerate(axes[:n]):
        if i + cols >= n:
            ax.set_xlabel("t [s]")


def plot_pairs(t, pairs: dict, units: dict, path: Path, title: str, labels=("actual", "reference"),
               error: bool = False):
    """One subplot per signal: the pair (or its difference when error=True). units: signal -> unit."""
    fig, axes = _grid(len(pairs))
    for ax, (name, (a, b)) in zip(axes, pairs.items()):
        if error:
            ax.plot(t, np.asarray(a) - np.asarray(b), lw=0.8, color="tab:red")
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set_ylabel(labelled(f"e_{name}", units.get(name)))
        else:
            ax.plot(t, b, lw=1.2, color="k", ls="--", label=labels[1])
            ax.plot(t, a, lw=0.8, color="tab:blue", label=labels[0])
            ax.set_ylabel(labelled(name, units.get(name)))
            ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    _xlabels(axes, len(pairs))
    fixed_layout(fig)
    return save_figure(fig, path)


def _padded(lo: float, hi: float) -> tuple[float, float]:
    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1e-9) * 0.1 + 1e-9
    return lo - pad, hi + pad


def _stacked(label: str, width: int = 14) -> str:
    """A y label longer than width characters with its unit on a second line (a panel 1.6 in high holds about
    14 characters of 10 pt text; longer ones run into the next panel's label)."""
    return label.replace(" [", "\n[", 1) if len(label) > width else label


def plot_estimation(t, pairs: dict, units: dict, transient: float, path: Path, title: str):
    """Estimate against truth per signal. When the run outlasts the transient, a narrow left panel shows the
    start-up transient at its own scale and the right panel the rest, scaled to the after-transient values."""
    after = t >= transient
    split = transient > t[0] and after.sum() > 1 and (~after).sum() > 1
    n = len(pairs)
    cols = 2 if split else 1
    fig, axes = plt.subplots(n, cols, figsize=(WIDTH_IN, 1.6 * n + 0.9), squeeze=False, sharex="col",
                             gridspec_kw={"width_ratios": [1, 3]} if split else None)
    for row, (name, (est, truth)) in enumerate(pairs.items()):
        est, truth = np.asarray(est), np.asarray(truth)
        ylabel = _stacked(labelled(name, units.get(name)))
        panels = [(axes[row, 0], ~after | (t == t[after][0]), "transient"), (axes[row, 1], after, "after")] \
            if split else [(axes[row, 0], np.ones(t.size, bool), "all")]
        for ax, mask, kind in panels:
            ax.plot(t[mask], truth[mask], lw=1.2, color="k", ls="--", label="truth")
            ax.plot(t[mask], est[mask], lw=0.8, color="tab:blue", label="estimate")
            vals = np.concatenate([est[mask], truth[mask]])
            vals = vals[np.isfinite(vals)]
            if kind == "after" and vals.size:
                ax.set_ylim(*_padded(vals.min(), vals.max()))
            ax.set_ylabel(ylabel if kind != "after" else "")
            ax.grid(alpha=0.3)
        if row == 0:
            panels[-1][0].legend(loc="best", fontsize=8, ncol=2)
        if split:
            axes[row, 1].set_ylabel(f"[{units.get(name) or '-'}]" if name in units else "[?]")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    if split:
        title += f"\nleft: start-up transient t < {transient:g} s; right: t >= {transient:g} s at its own scale"
    fig.suptitle(title, fontsize=10)
    fixed_layout(fig, left=1.1, wspace=0.8)
    return save_figure(fig, path)


def plot_events(t, u, input_names, input_units, events: dict, path: Path, title: str = "Inputs and event instants"):
    """Plant inputs, and per event channel the event instants and the inter-event times."""
    n_in = u.shape[1] if u.ndim == 2 else 0
    chans = [ch for ch in events if np.count_nonzero(events[ch]) > 1]
    fig, axes = plt.subplots(n_in + (1 if chans else 0), 1, figsize=(WIDTH_IN, 1.5 * (n_in + 1) + 0.6), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    for i in range(n_in):
        axes[i].step(t, u[:, i], where="post", lw=0.7)
        axes[i].set_ylabel(labelled(input_names[i], input_units[i] if input_units else None))
        axes[i].grid(alpha=0.3)
    if chans:
        ax = axes[-1]
        for ch in chans:
            te = t[np.asarray(events[ch], dtype=bool)]
            ax.semilogy(te[1:], np.diff(te), ".", ms=2, label=f"{ch} ({te.size} events)")
        ax.set_ylabel("inter-event time [s]")
        ax.legend(loc="best", fontsize=8, ncol=3, markerscale=4)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    axes[-1].set_xlabel("t [s]")
    fixed_layout(fig)
    return save_figure(fig, path)


def plot_path3d(actual, reference, path: Path, title: str = "3-D path"):
    fig = plt.figure(figsize=(WIDTH_IN, 6.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*reference.T, "k--", lw=1.2, label="reference")
    ax.plot(*actual.T, lw=1.0, color="tab:blue", label="actual")
    ax.scatter(*actual[0], color="tab:green", s=20, label="start")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=9)
    ax.set_title(title)
    fixed_layout(fig, left=0.3, right=0.3, bottom=0.3, top=0.4)
    return save_figure(fig, path)


def _norm_signals(ts: dict) -> list[str]:
    """Recorded adaptive-parameter norms: signals named norm_* or *_norm (e.g. norm_w, theta_norm)."""
    return [k for k in ts if k.startswith("sig/norm_") or (k.startswith("sig/") and k.endswith("_norm"))]


def plot_norms(t, ts: dict, channels: list[str], path: Path, title: str):
    """Adaptive-parameter norms: every recorded signal named norm_* or *_norm, one line per channel (named after
    the tracked signals when there are as many)."""
    names = _norm_signals(ts)
    fig, axes = _grid(len(names))
    for ax, k in zip(axes, names):
        v = np.asarray(ts[k]).reshape(len(t), -1)
        labels = channels if len(channels) == v.shape[1] else [f"channel {j + 1}" for j in range(v.shape[1])]
        for j in range(v.shape[1]):
            ax.plot(t, v[:, j], lw=0.8, label=labels[j])
        ax.set_ylabel(f"{k[4:]} [-]")
        if v.shape[1] > 1:
            ax.legend(fontsize=8, ncol=min(3, v.shape[1]), loc="best")
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    _xlabels(axes, len(names))
    fixed_layout(fig)
    return save_figure(fig, path)


def signal_units(case) -> dict[str, str]:
    """Unit of every signal name a run's figures use (case: experiments.vehicle.Case): the plant's states, outputs
    and inputs, then the vehicle's own declarations (Analysis.units) for derived signals such as disturbance
    estimates."""
    spec = case.plant.spec
    units = {}
    for names, us in ((spec.input_names, spec.input_units), (spec.output_names, spec.output_units),
                      (spec.state_names, spec.state_units)):
        units.update(zip(names, us))
    units.update(case.analysis.units)
    return units


def draw_vehicle_figure(fig: VehicleFigure, ts: dict, scenario, out_dir) -> list[Path]:
    """One VehicleFigure of a run, saved as out_dir/fig.name: [its path], or [] when there is nothing to draw (fewer
    than two samples, or its draw gave None)."""
    if len(ts.get("t", ())) < 2:
        return []
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figure = fig.draw(ts, _vehicle_view(scenario), plt)
    if figure is None:
        return []
    if fig.layout is not None:
        fixed_layout(figure, **fig.layout)
    return [save_figure(figure, out / fig.name)]


def _vehicle_figures(fn, ts, scn, out_dir: Path) -> list[Path]:
    """The paths one Analysis.plots entry writes: a VehicleFigure record or a function (ts, scenario, out_dir)."""
    if isinstance(fn, VehicleFigure):
        return draw_vehicle_figure(fn, ts, scn, out_dir)
    return [Path(p) for p in fn(ts, _vehicle_view(scn), out_dir)]


def _vehicle_view(scn):
    """The scenario as the vehicle's own figures read it (registry.vehicle_view: its own scheme_params where a
    plug-in scheme's declared parameters stand)."""
    from mjtestbed.experiments.registry import vehicle_view
    from mjtestbed.experiments.scenario import Scenario

    return vehicle_view(scn) if isinstance(scn, Scenario) else scn


def vehicle_figures(analysis, ts: dict, scenario, out_dir) -> list[Path]:
    """Every vehicle figure of a run (Analysis.plots), drawn here in order: the paths written."""
    return [p for fn in analysis.figures() for p in _vehicle_figures(fn, ts, scenario, Path(out_dir))]


def plot_jobs(result, out: Path) -> list[tuple]:
    """The run's figures as (cost, function, args), to be written into the folder out (draw_job draws one): the
    generic ones in the order they are listed, then the vehicle's own (Analysis.figures()). cost: drawing time in
    panels (a panel ~0.06 s here), a figure's own part included (FIGURE_COST); render.painters hands the jobs out
    largest first."""
    ts, analysis, scn = result.timeseries, result.case.analysis, result.scenario
    t = ts["t"]
    spec = result.case.plant.spec
    units = signal_units(result.case)
    jobs = []
    tracking = analysis.tracking(ts)
    if tracking:
        jobs.append((len(tracking), plot_pairs, (t, tracking, units, out / "tracking.png",
                                                 f"{scn.label}: tracking")))
        jobs.append((len(tracking), plot_pairs, (t, tracking, units, out / "errors.png",
                                                 f"{scn.label}: tracking errors", ("actual", "reference"), True)))
    estimation = analysis.estimation(ts)
    if estimation:
        jobs.append((2 * len(estimation), plot_estimation, (t, estimation, units, scn.transient,
                                                            out / "estimation.png",
                                                            f"{scn.label}: estimates vs truth")))
    signals = registry.standard_signals(scn.vehicle)
    scored, scored_units, _ = standard.pairs(ts, signal_meta(result), signals)
    if scored:
        jobs.append((2 * len(scored), plot_estimation, (
            t, scored, scored_units, scn.transient, out / "standard_estimation.png",
            f"{scn.label}: {', '.join(f'sig/{s.name}' for s in signals if f'sig/{s.name}' in ts)} against the truth")))
    jobs.append((len(spec.input_names) + 1, plot_events, (t, ts["u"], spec.input_names, spec.input_units,
                                                          analysis.events(ts), out / "inputs.png",
                                                          f"{scn.label}: inputs and event instants")))
    p3 = analysis.path3d(ts)
    if p3 is not None:
        jobs.append((2, plot_path3d, (p3[0], p3[1], out / "path3d.png", f"{scn.label}: 3-D path")))
    if _norm_signals(ts):
        jobs.append((len(_norm_signals(ts)), plot_norms, (t, ts, list(analysis.events(ts)) or list(tracking),
                                                          out / "adaptive.png",
                                                          f"{scn.label}: adaptive parameter norms")))
    jobs = [(FIGURE_COST + panels, fn, args) for panels, fn, args in jobs]
    for fn in analysis.figures():       # a tight layout draws a figure twice; unknown figures: a guess
        panels = getattr(fn, "panels", None)
        draws = 1 if getattr(fn, "layout", None) is not None else 2
        jobs.append((draws * (FIGURE_COST + panels) if panels else 16, _vehicle_figures, (fn, ts, scn, out)))
    return jobs


def draw_job(job: tuple) -> list[Path]:
    """Draw one (cost, function, args) entry of plot_jobs: the paths it wrote."""
    _, fn, args = job
    r = fn(*args)
    return r if isinstance(r, list) else [r]


def write_plots(result, out_dir: Path) -> list[Path]:
    """The generic figures and the vehicle's own (Analysis.plots), drawn in this process (render.painters draws them
    in processes forked before a run). Returns the paths written, generic ones first."""
    ts = result.timeseries
    if not ts or ts["t"].size < 2:
        return []
    return [p for job in plot_jobs(result, Path(out_dir)) for p in draw_job(job)]

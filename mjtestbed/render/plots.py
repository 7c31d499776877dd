"""Plots written with every run, from the timeseries and the scenario's Analysis (the papers' figure types)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _grid(n: int, width: float = 11.0, row_height: float = 1.9):
    cols = 1 if n <= 3 else 2
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(width, row_height * rows + 0.8), sharex=True, squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes.flat


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    tmp.replace(path)
    return path


def plot_pairs(t, pairs: dict, path: Path, title: str, labels=("actual", "reference"), error: bool = False):
    """One subplot per signal: the pair (or its difference when error=True)."""
    fig, axes = _grid(len(pairs))
    for ax, (name, (a, b)) in zip(axes, pairs.items()):
        if error:
            ax.plot(t, np.asarray(a) - np.asarray(b), lw=0.8, color="tab:red")
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set_ylabel(f"e_{name}")
        else:
            ax.plot(t, b, lw=1.2, color="k", ls="--", label=labels[1])
            ax.plot(t, a, lw=0.8, color="tab:blue", label=labels[0])
            ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    if not error:
        axes[0].legend(loc="best", fontsize=8)
    for ax in list(axes)[-2:]:
        ax.set_xlabel("t [s]")
    return _save(fig, path)


def plot_events(t, u, input_names, events: dict, path: Path, title: str = "Inputs and event instants"):
    """Plant inputs, and per event channel the event instants and the inter-event times."""
    n_in = u.shape[1] if u.ndim == 2 else 0
    chans = list(events)
    fig, axes = plt.subplots(n_in + (1 if chans else 0), 1, figsize=(11, 1.8 * (n_in + 1) + 0.6), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    for i in range(n_in):
        axes[i].step(t, u[:, i], where="post", lw=0.7)
        axes[i].set_ylabel(input_names[i])
        axes[i].grid(alpha=0.3)
    if chans:
        ax = axes[-1]
        for j, ch in enumerate(chans):
            te = t[np.asarray(events[ch], dtype=bool)]
            if te.size > 1:
                ax.semilogy(te[1:], np.diff(te), ".", ms=1.5, label=f"{ch} ({te.size} events)")
        ax.set_ylabel("inter-event time [s]")
        ax.legend(loc="upper right", fontsize=7, ncol=3, markerscale=5)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    return _save(fig, path)


def plot_path3d(actual, reference, path: Path, title: str = "3-D path"):
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*reference.T, "k--", lw=1.2, label="reference")
    ax.plot(*actual.T, lw=1.0, color="tab:blue", label="actual")
    ax.scatter(*actual[0], color="tab:green", s=20, label="start")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=8)
    ax.set_title(title)
    return _save(fig, path)


def _norm_signals(ts: dict) -> list[str]:
    """Recorded adaptive-parameter norms: signals named norm_* or *_norm (e.g. norm_w, theta_norm)."""
    return [k for k in ts if k.startswith("sig/norm_") or (k.startswith("sig/") and k.endswith("_norm"))]


def plot_norms(t, ts: dict, path: Path):
    """Adaptive-parameter norms: every recorded signal named norm_* or *_norm."""
    names = _norm_signals(ts)
    fig, axes = _grid(len(names))
    for ax, k in zip(axes, names):
        ax.plot(t, ts[k], lw=0.8)
        ax.set_ylabel(k[4:])
        ax.grid(alpha=0.3)
    axes[0].set_title("Adaptive parameter norms (one line per channel)")
    for ax in list(axes)[max(0, len(names) - 2):len(names)]:
        ax.set_xlabel("t [s]")
    return _save(fig, path)


def write_plots(result, out_dir: Path) -> list[Path]:
    """The generic figures plus the vehicle's own (Analysis.plots). Returns the paths written."""
    ts, analysis, scn = result.timeseries, result.case.analysis, result.scenario
    if not ts or ts["t"].size < 2:
        return []
    t = ts["t"]
    out_dir = Path(out_dir)
    written = []
    tracking = analysis.tracking(ts)
    if tracking:
        written.append(plot_pairs(t, tracking, out_dir / "tracking.png", f"{scn.name}: tracking ({scn.plant})"))
        written.append(plot_pairs(t, tracking, out_dir / "errors.png", f"{scn.name}: tracking errors", error=True))
    estimation = analysis.estimation(ts)
    if estimation:
        written.append(plot_pairs(t, estimation, out_dir / "estimation.png", f"{scn.name}: estimates vs truth",
                                  labels=("estimate", "truth")))
    written.append(plot_events(t, ts["u"], result.case.plant.spec.input_names, analysis.events(ts),
                               out_dir / "inputs.png"))
    p3 = analysis.path3d(ts)
    if p3 is not None:
        written.append(plot_path3d(p3[0], p3[1], out_dir / "path3d.png", f"{scn.name}: 3-D path ({scn.plant})"))
    if _norm_signals(ts):
        written.append(plot_norms(t, ts, out_dir / "adaptive.png"))
    written.extend(Path(p) for p in analysis.plots(ts, scn, out_dir))
    return written

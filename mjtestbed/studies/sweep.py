"""Monte Carlo sweeps: a scenario run many times under declared uncertainty (plan_sweep), on a local process pool or
a Dask cluster, through the batch engine (studies.batch: each sample computed as plain data and written by this
process alone, so a cluster needs no shared file system and a restart skips the recorded samples); then
summary.csv, the statistics and the plots are rebuilt from samples/. The directory's layout and the seeding are described in `mjtestbed sweep --help` (mjtestbed/cli/sweep.py)."""

from __future__ import annotations

import csv
import io
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.scenario import Scenario
from mjtestbed.studies.batch import SampleTask, finished_samples, run_command, run_tasks, sample_name
from mjtestbed.studies.sweep_spec import (
    declared_variations,
    resolve_variations,
    sample_overrides,
    sample_seed,
)

FORMAT_VERSION = 1
# sweep.json fields that must match on restart (everything but the number of samples and how it is executed).
_IDENTITY = ("scenario", "plant", "scheme", "duration", "overrides", "sweep_seed", "variations", "timeseries")


# --------------------------------------------------------------------------------------------------------- planning

@dataclass
class Sweep:
    """A planned sweep: its definition (sweep.json) and its samples."""

    definition: dict
    tasks: list[SampleTask]


def plan_sweep(base: Scenario, *, samples: int, vary: list[str], base_overrides: list[str], sweep_seed: int,
               use_defaults: bool = True, timeseries: bool = False, plots: bool = False,
               out_dir: Path | None = None) -> Sweep:
    """Resolve the variations against the base scenario and derive every sample's seed, values and command."""
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 1:
        raise ConfigError(f"--samples: must be a positive integer, got {samples!r}")
    if not isinstance(sweep_seed, int) or sweep_seed < 0:
        raise ConfigError(f"--seed: must be a non-negative integer, got {sweep_seed!r}")
    variations = resolve_variations(base, vary, use_defaults=use_defaults)
    declared, source = declared_variations(base)
    definition = {
        "format": FORMAT_VERSION,
        "scenario": base.name,
        "plant": base.plant,
        "scheme": base.scheme,
        "duration": base.duration,
        "overrides": list(base_overrides),
        "sweep_seed": sweep_seed,
        "variations": [v.text for v in variations],
        "declared_variations": {"specs": list(declared) if use_defaults else [], "source": source},
        "timeseries": timeseries,
        "plots": plots,
        "samples": samples,
    }
    out_dir = Path(out_dir) if out_dir is not None else Path("DIR")
    tasks = []
    for i in range(samples):
        seed = sample_seed(sweep_seed, i)
        sampled, values = sample_overrides(base, variations, seed, i)
        overrides = tuple(base_overrides) + tuple(sampled)
        name = sample_name(i)
        cmd = run_command(base.name, base.plant, base.scheme, base.duration, seed, overrides,
                          str(out_dir / "rerun" / name))
        tasks.append(SampleTask(i, name, seed, base.name, base.plant, base.scheme, base.duration, overrides, values,
                                timeseries, cmd, plots))
    return Sweep(definition, tasks)


# ------------------------------------------------------------------------------------------------------ summary

_FIXED = ("index", "sample", "seed", "status", "reason", "error")
_SKIP_METRICS = {"scenario", "plant", "scheme", "status", "reason", "wall_time_s", "real_time_factor", "paper",
                 "dt_s", "units"}


def _flatten(prefix: str, obj: Any, out: dict) -> None:
    if isinstance(obj, dict):
        for k, v in obj.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(obj, (list, tuple)):
        if all(isinstance(v, (int, float)) or v is None for v in obj) and len(obj) <= 12:
            for i, v in enumerate(obj):
                out[f"{prefix}[{i}]"] = v
    elif obj is None or isinstance(obj, (bool, int, float, str)):
        out[prefix] = obj


def metric_columns(metrics: dict) -> dict:
    """Flat {column: value} of a metrics.json (tracking.rmse.x, estimation.mse_after_transient.D_x, ...)."""
    out: dict = {}
    for k, v in metrics.items():
        if k in _SKIP_METRICS:
            continue
        if k == "tracking":
            v = {kk: vv for kk, vv in v.items() if kk != "transient_s"}
        _flatten(k, v, out)
    return out


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def summary_rows(out_dir: Path, n_samples: int) -> tuple[list[str], list[dict]]:
    """(columns, rows) rebuilt from the sample directories (indices < n_samples), ordered by index."""
    samples_dir = out_dir / "samples"
    done = finished_samples(samples_dir)
    rows, value_cols, metric_cols = [], [], []
    for i in sorted(k for k in done if k < n_samples):
        rec = done[i]
        row = {"index": i, "sample": rec["name"], "seed": rec["seed"], "status": rec["status"],
               "reason": rec.get("reason", ""), "error": rec.get("error", "")}
        for k, v in rec.get("values", {}).items():
            flat: dict = {}
            _flatten(f"vary:{k}", v, flat)
            for c, x in flat.items():
                row[c] = x
                if c not in value_cols:
                    value_cols.append(c)
        mpath = samples_dir / rec["name"] / "metrics.json"
        if mpath.is_file():
            for c, x in metric_columns(json.loads(mpath.read_text())).items():
                row[c] = x
                if c not in metric_cols:
                    metric_cols.append(c)
        row["command"] = rec.get("command", "")
        rows.append(row)
    return list(_FIXED) + value_cols + metric_cols + ["command"], rows


def _headers_with_units(out_dir: Path, columns: list[str]) -> list[str]:
    """Metric columns as 'tracking.rmse.x [m]' where the samples' metrics.json state the unit; others unchanged."""
    from mjtestbed.experiments.table import column_unit

    units: dict = {}
    for mpath in sorted((out_dir / "samples").glob("*/metrics.json")):
        units = json.loads(mpath.read_text()).get("units") or {}
        if units:
            break
    return [f"{c} [{u}]" if (u := column_unit(c, units)) else c for c in columns]


def write_summary(out_dir: Path, n_samples: int) -> tuple[list[str], list[dict]]:
    """summary.csv (and summary.parquet with pyarrow) and timing.csv, rebuilt from samples/."""
    from mjtestbed.experiments.results import atomic_path, write_text

    columns, rows = summary_rows(out_dir, n_samples)
    headers = _headers_with_units(out_dir, columns)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(headers)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    write_text(out_dir / "summary.csv", buf.getvalue())
    done = finished_samples(out_dir / "samples")
    tbuf = io.StringIO()
    tw = csv.writer(tbuf, lineterminator="\n")
    tw.writerow(["index", "status", "wall_time_s", "cpu_time_s", "simulated_s", "real_time_factor", "worker",
                 "finished_at"])
    for i in sorted(k for k in done if k < n_samples):
        rec = done[i]
        wall, sim = rec.get("wall_time_s") or 0.0, rec.get("simulated_s") or 0.0
        tw.writerow([i, rec["status"], _cell(wall), _cell(rec.get("cpu_time_s")), _cell(sim),
                     _cell(sim / wall if wall > 0 else None),
                     rec.get("worker", ""), rec.get("finished_at", "")])
    write_text(out_dir / "timing.csv", tbuf.getvalue())
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        pq = None
    if pq is not None:
        data = {}
        for c, head in zip(columns, headers):
            c, vals = head, [r.get(c) for r in rows]
            if all(v is None or (isinstance(v, int) and not isinstance(v, bool)) for v in vals):
                data[c] = pa.array(vals, type=pa.int64())
            elif all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in vals):
                data[c] = pa.array([None if v is None else float(v) for v in vals], type=pa.float64())
            else:
                data[c] = pa.array([None if v is None else str(v) for v in vals], type=pa.string())
        with atomic_path(out_dir / "summary.parquet") as tmp:
            pq.write_table(pa.table(data), tmp)
    return columns, rows


# --------------------------------------------------------------------------------------------------- statistics

def _numeric(rows: list[dict], col: str) -> np.ndarray:
    vals = [r.get(col) for r in rows]
    return np.array([float(v) for v in vals if isinstance(v, (int, float)) and not isinstance(v, bool)
                     and np.isfinite(v)])


def headline_columns(columns: list[str], rows: list[dict]) -> dict[str, list[str]]:
    """Metric groups for the statistics table and plots: tracking RMSE after the transient (RMSE over the whole run
    where no sample reached the transient), estimation MSE, event ratio."""
    ok = [r for r in rows if r["status"] == "ok"]
    after = [c for c in columns if c.startswith("tracking.rmse_after_transient.")]
    if not any(_numeric(ok, c).size for c in after):
        after = [c for c in columns if c.startswith("tracking.rmse.")]
    est = [c for c in columns if c.startswith("estimation.mse_after_transient.") and _numeric(ok, c).size]
    ev = [c for c in columns if c.startswith("events.ratio.")]
    return {"tracking RMSE": after, "estimation MSE": est, "event ratio": ev}


def statistics(columns: list[str], rows: list[dict], n_samples: int) -> dict:
    """Success rate (ok over the samples that ran their course or diverged: a sample whose scheme or plant raised,
    status "error", is counted apart, never as a failure of the loop) and per-metric median, 5th and 95th
    percentiles over the successful samples."""
    counts = {s: sum(r["status"] == s for r in rows) for s in ("ok", "diverged", "error")}
    ok = [r for r in rows if r["status"] == "ok"]
    metrics = {}
    for c in columns:
        if c in _FIXED or c == "command":
            continue
        x = _numeric(ok, c)
        if x.size:
            metrics[c] = {"n": int(x.size), "median": float(np.median(x)), "p5": float(np.percentile(x, 5)),
                          "p95": float(np.percentile(x, 95)), "mean": float(np.mean(x)), "min": float(x.min()),
                          "max": float(x.max())}
    return {"samples": n_samples, "recorded": len(rows), "counts": counts,
            "success_rate": counts["ok"] / (counts["ok"] + counts["diverged"]) if counts["ok"] + counts["diverged"]
            else None, "metrics": metrics,
            "headline": headline_columns(columns, rows)}


def write_statistics(out_dir: Path, stats: dict) -> list[Path]:
    from mjtestbed.experiments.results import write_json, write_text

    write_json(out_dir / "stats.json", stats)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["metric", "n", "median", "p5", "p95", "mean", "min", "max"])
    for k, m in stats["metrics"].items():
        w.writerow([k] + [_cell(m[f]) for f in ("n", "median", "p5", "p95", "mean", "min", "max")])
    write_text(out_dir / "stats.csv", buf.getvalue())
    return [out_dir / "stats.json", out_dir / "stats.csv"]


def sweep_units(sweep: Sweep) -> dict[str, str]:
    """Signal units of the swept scenario (its first sample's case; {} when there is no sample)."""
    from mjtestbed.experiments.registry import build_case
    from mjtestbed.render.plots import signal_units

    return signal_units(build_case(sweep.tasks[0].build_scenario())) if sweep.tasks else {}


def metric_unit(column: str, units: dict[str, str]) -> str | None:
    """Unit of a summary column: a tracking RMSE has its signal's unit, an estimation MSE its square, an event
    ratio none ('-'); None when the signal's unit is not known."""
    group, _, signal = column.rpartition(".")
    if group.startswith("events."):
        return "-"
    u = units.get(signal)
    if u is None or not group.startswith("estimation."):
        return u
    return "-" if u in ("", "-") else (f"{u}^2" if " " not in u and "/" not in u else f"({u})^2")


def write_plots(out_dir: Path, columns: list[str], rows: list[dict], stats: dict,
                units: dict[str, str] | None = None, subject: str = "") -> list[Path]:
    """histograms.png (one panel per headline metric) and boxplots.png (one panel per metric group and unit).
    units: signal -> unit (render.plots.signal_units of the swept scenario); subject: what the titles name first
    ('SCENARIO / SCHEME on PLANT')."""
    from mjtestbed.render.plots import WIDTH_IN, labelled, plt, save_figure, wrapped

    units = units or {}
    ok = [r for r in rows if r["status"] == "ok"]
    groups = {g: [c for c in cols if _numeric(ok, c).size] for g, cols in stats["headline"].items()}
    groups = {g: cols for g, cols in groups.items() if cols}
    paths = []
    cols = [c for cs in groups.values() for c in cs][:24]
    title = (f"{subject}\n" if subject else "") + (f"{len(ok)} successful of {stats['recorded']} samples "
             f"(diverged {stats['counts']['diverged']}, error {stats['counts']['error']})")
    if cols:
        n = len(cols)
        ncol = min(3, n)
        nrow = -(-n // ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(WIDTH_IN, 2.1 * nrow + 0.9), squeeze=False)
        for ax, c in zip(axes.flat, cols):
            x = _numeric(ok, c)
            ax.hist(x, bins=max(5, min(30, int(np.sqrt(x.size)) + 1)), color="C0", alpha=0.8)
            m = stats["metrics"][c]
            for q, ls in (("median", "-"), ("p5", ":"), ("p95", ":")):
                ax.axvline(m[q], color="k", ls=ls, lw=1)
            ax.set_title(c.split(".", 1)[-1].replace("_after_transient", ""), fontsize=8)
            ax.set_xlabel(labelled(c.rsplit(".", 1)[-1], metric_unit(c, units)), fontsize=8)
            ax.set_ylabel("samples [-]", fontsize=8)
            ax.tick_params(labelsize=8)
            ax.locator_params(axis="x", nbins=4)
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        fig.suptitle(wrapped(title + "\nlines: median, 5th/95th percentiles", 100), fontsize=9)
        paths.append(save_figure(fig, out_dir / "histograms.png"))
    panels = []                                    # (group, unit, columns): one axis per unit
    for g, cs in groups.items():
        by_unit: dict = {}
        for c in cs:
            by_unit.setdefault(metric_unit(c, units), []).append(c)
        panels += [(g, u, ucs) for u, ucs in by_unit.items()]
    if panels:
        ncol = min(3, len(panels))
        nrow = -(-len(panels) // ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(WIDTH_IN, 2.8 * nrow + 0.8), squeeze=False)
        for ax, (g, u, cs) in zip(axes.flat, panels):
            ax.boxplot([_numeric(ok, c) for c in cs], whis=(5, 95), showfliers=True)
            ax.set_xticks(range(1, len(cs) + 1), [c.rsplit(".", 1)[-1] for c in cs], rotation=60, fontsize=8)
            ax.set_title(g, fontsize=9)
            ax.set_xlabel("signal [-]", fontsize=8)
            ax.set_ylabel(labelled(g, u), fontsize=8)
            ax.tick_params(labelsize=8)
            if g != "event ratio" and all(_numeric(ok, c).min() > 0 for c in cs):
                ax.set_yscale("log")
        for ax in list(axes.flat)[len(panels):]:
            ax.axis("off")
        fig.suptitle(wrapped(title + "; whiskers: 5th/95th percentiles", 100), fontsize=9)
        paths.append(save_figure(fig, out_dir / "boxplots.png"))
    return paths


@dataclass
class SweepReport:
    out_dir: Path
    ran: int
    skipped: int
    stats: dict
    wall_time_s: float
    simulated_s: float


def run_sweep(sweep: Sweep, out_dir: Path, *, workers: int | None = None, scheduler: str | None = None,
              retry_failed: bool = False, progress: bool = True, log=print,
              connect_timeout_s: float = 5.0) -> SweepReport:
    """Run the samples not yet recorded in out_dir (run_tasks), then rebuild summary, statistics and plots."""
    out_dir = Path(out_dir)
    n = sweep.definition["samples"]
    d = sweep.definition
    log("varied: " + ("; ".join(d["variations"]) if d["variations"] else "the seed only"))
    rep = run_tasks(sweep.tasks, out_dir, d, definition_file="sweep.json", identity=_IDENTITY, workers=workers,
                    scheduler=scheduler, connect_timeout_s=connect_timeout_s, retry_failed=retry_failed,
                    progress=progress, desc=f"sweep {d['scenario']} on {d['plant']}", what="sweep", log=log,
                    refresh=lambda: write_summary(out_dir, n))
    columns, rows = write_summary(out_dir, n)
    stats = statistics(columns, rows, n)
    stats["run"] = {"ran": rep.ran, "skipped": rep.skipped, "wall_time_s": rep.wall_time_s,
                    "simulated_s": rep.simulated_s,
                    "throughput_sim_s_per_wall_s": (rep.simulated_s / rep.wall_time_s
                                                    if rep.wall_time_s > 0 and rep.ran else None)}
    write_statistics(out_dir, stats)
    write_plots(out_dir, columns, rows, stats, sweep_units(sweep), f"{d['scenario']} / {d['scheme']} on {d['plant']}")
    return SweepReport(out_dir, rep.ran, rep.skipped, stats, rep.wall_time_s, rep.simulated_s)

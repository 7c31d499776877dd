"""Comparisons: several schemes on the same plant, references, disturbances and seeds (compare): per scheme the
verdict over the seeds (the counts of pass, fail, diverged and error, the pass rate with its 95 % Wilson interval;
the scheme meets the requirements only if every seed does), its metrics as median and interquartile range over the
finished runs (studies.draws), input effort (RMS and peak |u| per input, and against the actuator limits of
experiments.limits where the plant has them), and compare.json, compare.md and compare.html with the overlaid
figures. A comparison directory's files are listed in `mjtestbed compare --help` (mjtestbed/cli/compare.py)."""

from __future__ import annotations

import dataclasses
import html
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.metrics import input_stats
from mjtestbed.experiments.results import check_output_dir, run_directory, write_json, write_text
from mjtestbed.experiments.scenario import Scenario
from mjtestbed.experiments.table import column_unit
from mjtestbed.studies.draws import identical, pass_rate, rate_text, seed_count, spread, spread_text

_METRIC_PARTS = (("tracking", "rmse"), ("tracking", "rmse_after_transient"), ("tracking", "max_abs_after_transient"),
                 ("estimation", "mse_after_transient"), ("estimation", "standard.rmse_after_transient"),
                 ("events", "ratio"), ("events", "count"))


def _slug(label: str) -> str:
    return re.sub(r"[^\w.-]+", "_", label).strip("_") or "scheme"


def _effort(u: np.ndarray, names, limits) -> dict:
    """Per input: rms, peak |u|, and with limits peak_fraction (peak / max(|lo|, |hi|)) and at_limit_fraction."""
    out = {}
    stats = input_stats(u, names)
    for i, name in enumerate(names):
        col = u[:, i] if u.size else np.zeros(0)
        e = {"rms": stats["rms"][name], "peak": stats["peak"][name]}
        if limits is not None and col.size:
            lo, hi = limits[i]
            span = max(abs(lo), abs(hi))
            tol = 1e-9 * max(span, 1.0)
            e.update(limit=[lo, hi], peak_fraction=e["peak"] / span if span > 0 else None,
                     at_limit_fraction=float(np.mean((col <= lo + tol) | (col >= hi - tol))))
        out[name] = e
    return out


def _leaves(metrics: dict) -> dict[str, float | None]:
    """{'tracking.rmse.x': value, ...} for the compared parts of one metrics.json."""
    out = {}
    for part, key in _METRIC_PARTS:
        node = metrics.get(part, {})
        for step in key.split("."):          # standard.rmse_after_transient: the standard signals' scores
            node = (node or {}).get(step)
        for name, v in (node or {}).items():
            out[f"{part}.{key}.{name}"] = v
    return out


@dataclass(frozen=True)
class SchemeRun:
    """One scheme and seed of a comparison, as a batch task (studies.batch): run into its run directory as `mjtestbed
    run` writes one (config.json, metrics.json, timeseries.npz, manifest.json, figures). case: a prepared case with
    a scheme or plant handed over as an object (the run then stays in this process); None to build it from the
    scenario, as a worker process does."""

    path: str                  # runs/PATH: SCHEME/seed-K
    scenario: Scenario
    case: Any = None

    def build_scenario(self) -> Scenario:
        return self.scenario

    def execute(self) -> dict:
        """{status, simulated_s, files {relative path: bytes}}: the run directory, written here in a temporary
        folder."""
        import tempfile

        from mjtestbed.studies.execute import run_to_directory

        with tempfile.TemporaryDirectory() as tmp:
            run = Path(tmp) / "run"
            result, _, _ = run_to_directory(self.scenario, run, case=self.case)
            files = {p.relative_to(run).as_posix(): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}
        return {"status": result.status, "simulated_s": result.simulated_s, "files": files}

    def failed(self, exc: BaseException) -> dict:
        raise exc                      # a run that raises stops the comparison, as a single run does

    def write(self, store: Path, outcome: dict) -> None:
        with run_directory(Path(store) / self.path) as tmp:
            for name, data in outcome["files"].items():
                (tmp / name).parent.mkdir(parents=True, exist_ok=True)
                (tmp / name).write_bytes(data)


def _here_only(vehicle: str, schemes: list, plant) -> bool:
    """Whether the runs must stay in this process: a scheme or plant handed over as an object, or a name registered
    in this process outside an entry point (a worker process would not know either)."""
    from mjtestbed.experiments import plugins

    for kind, x in [("scheme", s) for s in schemes] + [("plant", plant)]:
        if x is None or plugins.is_reference(x):
            continue
        if not isinstance(x, str):
            return True
        e = plugins.entry(kind, vehicle, x)
        if e is not None and e.distribution is None and not e.module.startswith("mjtestbed."):
            return True
    return False


def compare(scenario, schemes: list, *, plant=None, seeds: int | None = None, out, force: bool = False,
            progress: bool = False, workers: int | None = 1, warn=None) -> dict:
    """Run every scheme on `scenario` (name or Scenario) for seeds seed, seed+1, ..., and write the reports.

    schemes: registered names, 'module:Factory' strings, factories or instances (as mjtestbed.run takes). seeds:
    how many (None: studies.draws.DRAW_SEEDS when a compared scheme's setup has random draws, registry.draws,
    else 1). The runs go through the batch engine: on `workers` local worker processes (None: one per core), or
    all in this process with workers=1 or a scheme or plant that a worker process would not know (an object; a
    name registered in this process outside an entry point). warn(text) receives each warning (default: stderr),
    e.g. seeds that gave identical runs. Returns the compare.json content.
    """
    from mjtestbed.experiments.limits import input_limits
    from mjtestbed.experiments.registry import draws, get_scenario, prepare
    from mjtestbed.experiments.results import load_timeseries, read_json
    from mjtestbed.studies.batch import default_workers, execute_tasks

    if not schemes:
        raise ConfigError("--scheme: give at least one scheme to compare")
    seed_count((), seeds)
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        raise ConfigError(f"--workers: must be a positive integer, got {workers!r}")
    base = get_scenario(scenario) if isinstance(scenario, str) else scenario
    out = check_output_dir(Path(out), force)
    firsts = [prepare(base, scheme=s, plant=plant) for s in schemes]     # every plug-in checked before the first run
    drawn = list(dict.fromkeys(d for scn, _ in firsts for d in draws(scn)))
    seeds = seed_count(drawn, seeds)
    prepared = [p for s, first in zip(schemes, firsts)
                for p in [first] + [prepare(dataclasses.replace(base, seed=base.seed + k), scheme=s, plant=plant)
                                    for k in range(1, seeds)]]
    labels = []
    for s_scn, _ in prepared[::seeds]:
        label = s_scn.scheme
        labels.append(label if label not in labels else f"{label}#{len(labels)}")
    here = workers == 1 or _here_only(base.vehicle, schemes, plant)
    tasks = [SchemeRun(f"{_slug(labels[i // seeds])}/seed-{scn.seed}", scn, case if here else None)
             for i, (scn, case) in enumerate(prepared)]
    if out.exists():
        import shutil

        shutil.rmtree(out)
    out.mkdir(parents=True)
    execute_tasks(tasks, out / "runs", workers=workers or default_workers(), in_process=True if here else None,
                  progress=progress, desc=f"compare {base.name}")
    report = {"scenario": base.name, "vehicle": base.vehicle, "plant": prepared[0][0].plant,
              "duration_s": base.duration, "seeds": [base.seed + k for k in range(seeds)], "drawn": drawn,
              "schemes": {}, "warnings": []}
    first = {}
    for i, label in enumerate(labels):
        runs, leaves, efforts, series = [], [], [], []
        for k in range(seeds):
            scn, case = prepared[i * seeds + k]
            run_dir = out / "runs" / tasks[i * seeds + k].path
            metrics = read_json(run_dir / "metrics.json")
            ts = load_timeseries(run_dir / "timeseries.npz")[0]
            series.append(ts)
            runs.append({"dir": str(run_dir.relative_to(out)), "seed": scn.seed, "status": metrics["status"],
                         "verdict": metrics.get("verdict", metrics["status"]), "reason": metrics["reason"],
                         "skipped": metrics["skipped"]})
            if metrics["status"] == "ok":                # figures over the finished runs only
                report.setdefault("units", {**metrics.get("units", {}), "inputs": dict(
                    zip(case.plant.spec.input_names, case.plant.spec.input_units))})
                limits = input_limits(scn, case.plant)
                efforts.append(_effort(ts.get("u", np.zeros((0, 0))), case.plant.spec.input_names, limits))
                leaves.append(_leaves(metrics))
            if k == 0:
                first[label] = (case, ts)
        if identical(series):
            report["warnings"].append(
                f"{label}: the {seeds} seeds gave identical runs"
                + (f" although the setup declares random draws ({', '.join(drawn)})" if drawn else
                   " (the setup draws nothing from its seed): one run judges it"))
        keys = list(dict.fromkeys(c for lv in leaves for c in lv))
        effort = {}
        for name in case.plant.spec.input_names:
            qs = [q for q in ("rms", "peak", "peak_fraction", "at_limit_fraction") if efforts and q in efforts[0][name]]
            effort[name] = {q: spread(e[name].get(q) for e in efforts) for q in qs}
            if efforts and "limit" in efforts[0][name]:
                effort[name]["limit"] = efforts[0][name]["limit"]
        report["schemes"][label] = {
            "scheme": label, "provenance": case.plugins.get("scheme"),
            "paper": registry_paper(base.vehicle, prepared[i * seeds][0].scheme),
            "runs": runs, "ok": sum(r["status"] == "ok" for r in runs),
            **pass_rate([r["verdict"] for r in runs]),
            "metrics": {c: spread(lv.get(c) for lv in leaves) for c in keys},
            "effort": effort,
        }
    report["verdict"] = verdict_text(report)
    for w in report["warnings"]:
        (warn or (lambda text: print(f"warning: {text}", file=sys.stderr)))(w)
    report["plots"] = _plots(first, base, out)
    write_json(out / "compare.json", report)
    write_text(out / "compare.md", to_markdown(report))
    write_text(out / "compare.html", to_html(report))
    return report


def registry_paper(vehicle: str, scheme) -> str | None:
    """The paper the compared scheme implements (registry.scheme_paper), None for a baseline or plug-in."""
    from mjtestbed.experiments.registry import scheme_paper

    return scheme_paper(vehicle, scheme)


def verdict_text(report: dict) -> str:
    """Each scheme's verdict over the seeds and pass rate, and how the paper's scheme fares against the vehicle's
    strongest baseline (Vehicle.baseline) under the same requirements: both pass rates, or which scheme to add."""
    from mjtestbed.experiments.registry import vehicle

    sch = report["schemes"]
    lines = [f"{lab}: {rate_text(s)}" if s["n"] == 1 else f"{lab}: {s['verdict']} ({rate_text(s)})"
             for lab, s in sch.items()]
    baseline = vehicle(report["vehicle"]).baseline
    for lab, s in sch.items():
        if not s.get("paper") or baseline is None:
            continue
        if baseline in sch:
            b = sch[baseline]
            better = ("above" if s["pass_rate"] > b["pass_rate"] else "below" if s["pass_rate"] < b["pass_rate"]
                      else "level with")
            lines.append(f"the paper's {lab} passes in {100 * s['pass_rate']:.0f} % of the seeds, {better} the "
                         f"strongest baseline {baseline} ({100 * b['pass_rate']:.0f} %), under the same "
                         "requirements")
        else:
            lines.append(f"the strongest baseline {baseline} is not compared: add --scheme {baseline} to judge "
                         f"{lab} against it")
    return "\n".join(lines)


def _plots(first: dict, scn, out: Path) -> list[str]:
    """Overlaid tracking and tracking errors of seed 0 of every scheme (signals any scheme's analysis provides).
    first: {label: (case, timeseries arrays)}."""
    from mjtestbed.render import plots as P

    pairs = {label: case.analysis.tracking(ts) if ts else {} for label, (case, ts) in first.items()}
    names = list(dict.fromkeys(n for p in pairs.values() for n in p))
    if not names:
        return []
    units = {}
    for case, _ in first.values():
        units.update(P.signal_units(case))
    written = []
    for error, fname in ((False, "compare_tracking.png"), (True, "compare_errors.png")):
        fig, axes = P._grid(len(names))
        for ax, name in zip(axes, names):
            ref_drawn = False
            for label, p in pairs.items():
                if name not in p:
                    continue
                t = first[label][1]["t"]
                a, b = np.asarray(p[name][0]), np.asarray(p[name][1])
                if error:
                    ax.plot(t, a - b, lw=0.8, label=label)
                else:
                    if not ref_drawn:
                        ax.plot(t, b, "k--", lw=1.0, label="reference")
                        ref_drawn = True
                    ax.plot(t, a, lw=0.8, label=label)
            ax.set_ylabel(P.labelled(f"e_{name}" if error else name, units.get(name)))
            ax.grid(alpha=0.3)
            ax.legend(loc="best", fontsize=8)
        title = f"{scn.name} / {', '.join(pairs)} on {scn.plant}: {'tracking errors' if error else 'tracking'}"
        fig.suptitle(textwrap.fill(f"{title} (seed {scn.seed})", 90), fontsize=10)
        P._xlabels(axes, len(names))
        written.append(P.save_figure(fig, out / fname).name)
    return written


def _tables(report: dict) -> list[tuple[str, list[str], list[list[str]]]]:
    """(title, header, rows) of the report's tables."""
    labels = list(report["schemes"])
    sch = report["schemes"]
    units = report.get("units", {})
    tables = [("Runs", ["scheme", "verdict", "pass rate (95 % Wilson interval)", "finished ok [n]",
                        "skipped (signals the scheme does not provide)"],
               [[lab, sch[lab]["verdict"], rate_text(sch[lab]), f"{sch[lab]['ok']}/{len(sch[lab]['runs'])}",
                 "; ".join(f"{k}: {', '.join(v)}" for k, v in sch[lab]["runs"][0]["skipped"].items()) or "-"]
                for lab in labels])]
    keys = list(dict.fromkeys(c for lab in labels for c in sch[lab]["metrics"]))
    for part, key in _METRIC_PARTS:
        prefix = f"{part}.{key}."
        rows = [[c[len(prefix):], column_unit(c, units) or "?"] + [spread_text(sch[lab]["metrics"].get(c))
                                                                   for lab in labels]
                for c in keys if c.startswith(prefix)]
        rows = [r for r in rows if any(x != "-" for x in r[2:])]   # e.g. no "after transient" in a short run
        if rows:
            tables.append((f"{part}: {key.replace('_', ' ')}", ["signal", "unit"] + labels, rows))
    inputs = list(dict.fromkeys(n for lab in labels for n in sch[lab]["effort"]))
    rows = []
    for n in inputs:
        for q in ("rms", "peak", "peak_fraction", "at_limit_fraction"):
            if any(q in sch[lab]["effort"].get(n, {}) for lab in labels):
                unit = units.get("inputs", {}).get(n, "?") if q in ("rms", "peak") else "1"
                rows.append([f"{n} {q.replace('_', ' ')}", unit]
                            + [spread_text(sch[lab]["effort"].get(n, {}).get(q)) for lab in labels])
    lim = next((sch[lab]["effort"][n].get("limit") for lab in labels for n in sch[lab]["effort"]
                if "limit" in sch[lab]["effort"][n]), None)
    tables.append(("input effort" + ("" if lim is not None else " (the plant has no actuator limits)"),
                   ["input", "unit"] + labels, rows))
    return tables


def _title(report: dict) -> str:
    seeds = report["seeds"]
    return (f"{report['scenario']} on {report['plant']}: {len(report['schemes'])} schemes, "
            f"{report['duration_s']:g} s, seeds {seeds[0]}..{seeds[-1]} (median [IQR] over the finished runs)")


def to_markdown(report: dict) -> str:
    lines = [f"# {_title(report)}", "", "## Verdict", ""] + [f"- {v}" for v in report["verdict"].split("\n")]
    lines += [""] + [f"> warning: {w}" for w in report["warnings"]] + [""] * bool(report["warnings"])
    for title, head, rows in _tables(report):
        lines += [f"## {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(r) + " |" for r in rows] + [""]
    lines += [f"![{p}]({p})" for p in report["plots"]]
    if report.get("envelope"):
        from mjtestbed.studies.envelope import attachment_markdown

        lines += ["", "## Envelope", ""] + attachment_markdown(report["envelope"], report["envelope"]["dir"])
    return "\n".join(lines) + "\n"


def to_html(report: dict) -> str:
    e = html.escape
    parts = ["<!doctype html><meta charset='utf-8'>", f"<title>{e(_title(report))}</title>",
             "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}</style>",
             f"<h1>{e(_title(report))}</h1>", "<h2>Verdict</h2><ul>"]
    parts += [f"<li>{e(v)}</li>" for v in report["verdict"].split("\n")] + ["</ul>"]
    parts += [f"<p><b>warning:</b> {e(w)}</p>" for w in report["warnings"]]
    for title, head, rows in _tables(report):
        parts.append(f"<h2>{e(title)}</h2><table><tr>" + "".join(f"<th>{e(h)}</th>" for h in head) + "</tr>")
        parts += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in rows]
        parts.append("</table>")
    parts += [_shown(p) for p in report["plots"]]
    if report.get("envelope"):
        from mjtestbed.studies.envelope import attachment_markdown

        att = report["envelope"]
        parts += ["<h2>Envelope</h2>", f"<pre>{e(chr(10).join(attachment_markdown(att)))}</pre>"]
        parts += [_shown(f"{att['dir']}/{f}") for f in att["figures"]]
    return "\n".join(parts) + "\n"


def _shown(src: str) -> str:
    """A figure file of the report, shown: an image (PNG, SVG) or an embedded PDF."""
    src = html.escape(src, quote=True)
    if src.endswith(".pdf"):
        return f"<p><embed src='{src}' type='application/pdf' width='100%' height='600'></p>"
    return f"<p><img src='{src}' style='max-width:100%'></p>"


def attach_envelope(report: dict, base, axis: str, out: Path, *, schemes: list, seeds: int,
                    base_overrides=(), progress: bool = False) -> dict:
    """Map every scheme of a written comparison along `axis` ('PATH=LO:HI:N') into out/envelope and rewrite
    compare.json/.md/.html with the maps; returns the report. base: the compared Scenario, made from its registered
    one with base_overrides ('PATH=VALUE'), from which the envelope's samples are rebuilt."""
    from mjtestbed.studies.envelope import attach

    if not all(isinstance(s, str) for s in schemes):
        raise ConfigError("--envelope: the schemes must be given by name or as package.module:Factory")
    report["envelope"] = attach(base, axis, out / "envelope", schemes=list(schemes), seeds=seeds,
                                base_overrides=list(base_overrides), progress=progress)
    report["envelope"]["dir"] = "envelope"
    write_json(out / "compare.json", report)
    write_text(out / "compare.md", to_markdown(report))
    write_text(out / "compare.html", to_html(report))
    return report

"""Envelopes: how far a scheme keeps working as the plant gets real. A grid over `--set` paths (plan_envelope), each
cell run with several seeds (the same for every scheme) and one or more schemes through the batch engine
(studies.batch); per cell the survival over seeds, the key metrics and whether the bound is met
(experiments.vehicle.Bound; by default the vehicle record's bound); envelope.json, envelope.csv and heat maps (write_outputs), and the one-axis summary
reports attach (attach).
The directory's files are listed in `mjtestbed envelope --help` (mjtestbed/cli/envelope.py)."""

from __future__ import annotations

import itertools
import json
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import registry
from mjtestbed.experiments.scenario import Scenario, apply_overrides, set_field
from mjtestbed.experiments.vehicle import Bound
from mjtestbed.studies.batch import SampleTask, recorded, run_command, run_tasks, sample_name
from mjtestbed.studies.draws import counts as verdict_counts
from mjtestbed.studies.draws import pass_rate, seed_count, spread
from mjtestbed.studies.sweep_spec import sample_seed

FORMAT_VERSION = 1
_IDENTITY = ("format", "scenario", "plant", "schemes", "duration", "overrides", "axes", "seeds", "seed", "bound")
_AXIS = re.compile(r"^\s*([A-Za-z_][\w.\[\]]*)\s*=\s*(.+)$")
_BOUND = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*<=\s*([-+0-9.eE]+)\s*$")


def parse_axis(text: str) -> tuple[str, list]:
    """'PATH=LO:HI:N' (N evenly spaced values, integers when LO and HI are) or 'PATH=a,b,c' -> (path, values)."""
    m = _AXIS.match(text)
    if not m:
        raise ConfigError(f"--axis {text!r}: expected PATH=LO:HI:N or PATH=v1,v2,...")
    path, spec = m.group(1), m.group(2).strip()
    try:
        if ":" in spec:
            lo_s, hi_s, n_s = spec.split(":")
            n = int(n_s)
            if n < 1:
                raise ValueError
            integral = all(re.fullmatch(r"[-+]?\d+", v.strip()) for v in (lo_s, hi_s))
            vals = np.linspace(float(lo_s), float(hi_s), n)
            values = [int(round(v)) for v in vals] if integral else [float(v) for v in vals]
            if integral and len(set(values)) != n:
                raise ConfigError(f"--axis {text!r}: {n} integer values do not fit between {lo_s} and {hi_s}")
        else:
            values = [json.loads(v) for v in spec.split(",")]
    except (ValueError, json.JSONDecodeError):
        raise ConfigError(f"--axis {text!r}: expected PATH=LO:HI:N (N a positive integer) or PATH=v1,v2,... "
                          "with numbers") from None
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        raise ConfigError(f"--axis {text!r}: values must be finite numbers")
    return path, values


def parse_bound(text: str, vehicle: str) -> Bound:
    """'METRIC<=LIMIT' or 'METRIC.CHANNEL<=LIMIT' (dotted metrics.json path); None/'' -> the vehicle's default (its
    record's bound)."""
    if not text:
        bound = registry.vehicle(vehicle).bound
        if bound is None:
            raise ConfigError(f"--bound: no default bound for vehicle {vehicle!r}; give one as METRIC<=LIMIT")
        return bound
    m = _BOUND.match(text)
    if not m:
        raise ConfigError(f"--bound {text!r}: expected METRIC<=LIMIT, e.g. tracking.rmse_after_transient.x<=0.05")
    path, limit = m.group(1), float(m.group(2))
    groups = ("tracking.rmse_after_transient", "tracking.max_abs_after_transient", "tracking.rmse",
              "estimation.mse_after_transient", "estimation.standard.rmse_after_transient",
              "estimation.standard.max_abs_after_transient", "inputs.rms", "inputs.peak",
              "extra.samples_outside_bounds")
    for g in groups:
        if path.startswith(g + "."):
            return Bound(g, (path[len(g) + 1:],), limit, "", "--bound")
    return Bound(path, (), limit, "", "--bound")


@dataclass
class Envelope:
    definition: dict
    cells: list[dict]              # {"index", "values": {path: value}}
    tasks: list[SampleTask]
    layout: dict                   # task index -> (scheme, cell index, seed index)


def plan_envelope(base: Scenario, *, schemes: list[str], axes: list[str], seeds: int | None,
                  base_overrides: list[str], bound: Bound) -> Envelope:
    """Every (scheme, cell, seed) as a sample task, with the overrides checked on the base scenario up front.
    seeds: per cell; None: studies.draws.DRAW_SEEDS for a cell whose scenario has random draws (registry.draws,
    with that scheme), 1 for one without."""
    if not axes:
        raise ConfigError("--axis: at least one axis is needed, e.g. --axis setup.noise_std=0:0.02:3")
    seed_count((), seeds)
    schemes = schemes or [base.scheme]
    for s in schemes:
        if s not in base.schemes and ":" not in s:
            raise ConfigError(f"--scheme: {s!r} is not available for {base.name}; allowed: {', '.join(base.schemes)}")
    parsed = [parse_axis(a) for a in axes]
    paths = [p for p, _ in parsed]
    if len(set(paths)) != len(paths):
        raise ConfigError(f"--axis: each path once, got {paths}")
    grid = list(itertools.product(*(v for _, v in parsed)))
    cells = [{"index": i, "values": dict(zip(paths, combo))} for i, combo in enumerate(grid)]
    # every cell must be a valid scenario: fail before running
    scenarios = [apply_overrides(base, list(base_overrides) + _cell_overrides(cell)) for cell in cells]
    counts = {(scheme, cell["index"]): seed_count(registry.draws(set_field(scn, "scheme", scheme)), seeds)
              for scheme in schemes for cell, scn in zip(cells, scenarios)}
    seed_list = [sample_seed(base.seed, k) for k in range(max(counts.values()))]
    tasks, layout = [], {}
    for si, scheme in enumerate(schemes):
        for cell in cells:
            for k, seed in enumerate(seed_list[:counts[scheme, cell["index"]]]):
                index = len(tasks)
                overrides = tuple(base_overrides) + tuple(_cell_overrides(cell))
                name = sample_name(index)
                cmd = run_command(base.name, base.plant, scheme, base.duration, seed, overrides, f"rerun/{name}")
                tasks.append(SampleTask(index, name, seed, base.name, base.plant, scheme, base.duration, overrides,
                                        dict(cell["values"]), False, cmd))
                layout[index] = (scheme, cell["index"], k)
    definition = {"format": FORMAT_VERSION, "scenario": base.name, "plant": base.plant, "schemes": schemes,
                  "duration": base.duration, "overrides": list(base_overrides),
                  "axes": [{"path": p, "values": v} for p, v in parsed],
                  "axis_units": {p: axis_unit(p, base) for p, _ in parsed}, "seeds": seeds, "seed": base.seed,
                  "seed_list": seed_list, "bound": bound.to_dict()}
    return Envelope(definition, cells, tasks, layout)


def _cell_overrides(cell: dict) -> list[str]:
    return [f"{p}={json.dumps(v)}" for p, v in cell["values"].items()]


def _median(vals) -> float | None:
    return spread(vals)["median"]


def _meets(bound: Bound, rec: dict, metrics: dict | None) -> bool:
    """Whether one draw meets the bound: it finished, and its bound metric is there and within the limit."""
    value = bound.value(metrics) if rec["status"] == "ok" and metrics is not None else None
    return value is not None and value <= bound.limit


def cell_results(env: Envelope, out_dir: Path) -> dict:
    """{scheme: [cell dict]} from the finished sample directories: survival over the seeds that finished or diverged,
    errors (seeds whose scheme or plant raised: counted apart, in no survival or metric; a cell with one does not
    meet its bound), the median over survivors of each key metric, the worst seed's bound metric, meets_bound (only
    if every seed meets it), the share of seeds that meet it (pass_rate, ci95: its 95 % Wilson interval) and the
    counts of the runs' verdicts."""
    bound = Bound(**{**env.definition["bound"], "channels": tuple(env.definition["bound"]["channels"])})
    runs: dict = {}
    for t, (rec, metrics) in zip(env.tasks, recorded(out_dir / "samples", env.tasks)):
        scheme, ci, _ = env.layout[t.index]
        runs.setdefault(scheme, {}).setdefault(ci, []).append((rec, metrics))
    out = {}
    for scheme in env.definition["schemes"]:
        rows = []
        for cell in env.cells:
            entries = runs.get(scheme, {}).get(cell["index"], [])
            finished = [(r, m) for r, m in entries if r is not None]
            ok = [m for r, m in finished if r["status"] == "ok" and m is not None]
            errors = sum(r["status"] == "error" for r, _ in finished)
            bound_vals = [bound.value(m) for m in ok]
            met = ["pass" if _meets(bound, r, m) else "fail" for r, m in finished]
            rate = pass_rate(met)
            rows.append({
                "index": cell["index"], "values": cell["values"], "runs": len(finished),
                # over the runs that ended in the loop (ok or diverged): an error is the code's, not instability
                "survival": len(ok) / (len(finished) - errors) if len(finished) > errors else None,
                "errors": errors,
                "pass_rate": rate["pass_rate"], "ci95": rate["ci95"],
                "verdicts": verdict_counts([_verdict(r, m) for r, m in finished]),
                "bound_metric_worst": max(bound_vals) if bound_vals and None not in bound_vals else None,
                "meets_bound": bool(finished and len(ok) == len(finished) and bound_vals
                                    and None not in bound_vals and max(bound_vals) <= bound.limit),
                "metrics": _cell_metrics(ok),
                "samples": [t.name for t in env.tasks if env.layout[t.index][:2] == (scheme, cell["index"])],
            })
        out[scheme] = rows
    return out


def _verdict(rec: dict, metrics: dict | None) -> str:
    """A sample's verdict: its metrics.json's, 'error' for one that raised."""
    if rec["status"] == "error" or metrics is None:
        return "error"
    return "diverged" if rec["status"] == "diverged" else metrics.get("verdict", "pass")


def _cell_metrics(ok: list[dict]) -> dict:
    """Medians over the surviving seeds: tracking RMSE after the transient, event ratio, input RMS and peak."""
    if not ok:
        return {}
    out: dict = {}
    for group, key in (("tracking", "rmse_after_transient"), ("events", "ratio"), ("inputs", "rms"),
                       ("inputs", "peak")):
        names = ok[0].get(group, {}).get(key, {}) or {}
        out[f"{group}.{key}"] = {n: _median(m.get(group, {}).get(key, {}).get(n) for m in ok) for n in names}
    return out


def write_outputs(env: Envelope, out_dir: Path, results: dict) -> list[Path]:
    """envelope.json, envelope.csv and the heat maps."""
    from mjtestbed.experiments.results import write_json

    write_json(out_dir / "envelope.json", {"definition": env.definition, "schemes": results})
    paths = [out_dir / "envelope.json", _write_csv(env, out_dir, results)]
    paths += write_maps(env, out_dir, results)
    return paths


def _write_csv(env: Envelope, out_dir: Path, results: dict) -> Path:
    import csv
    import io

    from mjtestbed.experiments.results import write_text

    axes = [a["path"] for a in env.definition["axes"]]
    units = env.definition["bound"]["units"]
    cols = ["scheme", "cell"] + [axis_label(a, env.definition) for a in axes] + [
        "runs", "errors", "survival [-]", f"bound_metric_worst [{units or '-'}]", "meets_bound"]
    metric_cols: list[str] = []
    for rows in results.values():
        for row in rows:
            for g, vals in row["metrics"].items():
                for n in vals:
                    c = f"{g}.{n}"
                    if c not in metric_cols:
                        metric_cols.append(c)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    unit = _metric_unit(env, out_dir)
    w.writerow(cols + [f"{c} [{unit(c)}]" for c in metric_cols])
    for scheme, rows in results.items():
        for row in rows:
            flat = {f"{g}.{n}": v for g, vals in row["metrics"].items() for n, v in vals.items()}
            w.writerow([scheme, row["index"]] + [row["values"][a] for a in axes]
                       + [row["runs"], row["errors"], row["survival"], row["bound_metric_worst"], row["meets_bound"]]
                       + [flat.get(c) for c in metric_cols])
    path = out_dir / "envelope.csv"
    write_text(path, buf.getvalue())
    return path


def _metric_unit(env: Envelope, out_dir: Path):
    """column -> unit of the cell metric columns ('tracking.rmse_after_transient.x' -> 'm', 'events.ratio.x' -> '1',
    'inputs.rms.u_l' -> 'N'; '?' when unknown): the signals' from a recorded sample's metrics.json, the inputs' from
    the plant of the first task's case."""
    import json

    from mjtestbed.experiments.registry import build_case
    from mjtestbed.experiments.table import column_unit

    units = next((u for m in sorted((out_dir / "samples").glob("*/metrics.json"))
                  if (u := json.loads(m.read_text()).get("units"))), {})
    inputs: dict[str, str] = {}
    if env.tasks:
        spec = build_case(env.tasks[0].build_scenario()).plant.spec
        inputs = {f"inputs.{q}.{n}": u for q in ("rms", "peak") for n, u in zip(spec.input_names, spec.input_units)}
    return lambda column: inputs.get(column) or column_unit(column, units) or "?"


def _grid(env: Envelope, rows: list[dict], key) -> np.ndarray:
    """(n_axis1, n_axis0) array of key(row) for a 1- or 2-axis envelope (NaN where missing)."""
    shape = [len(a["values"]) for a in env.definition["axes"]]
    if len(shape) == 1:
        shape = [shape[0], 1]
    vals = np.array([np.nan if key(r) is None else float(key(r)) for r in rows]).reshape(shape)
    return vals.T


def write_maps(env: Envelope, out_dir: Path, results: dict) -> list[Path]:
    """Per scheme survival and the bound metric: for one axis line plots against the axis value (the bound a dashed
    line, cells out of bound crossed), for two heat maps (boundary of meets_bound as a contour); for two schemes
    difference.png (one axis: both schemes on each plot; two: difference maps). Grids of more than two axes are
    listed in envelope.csv only."""
    from mjtestbed.render.plots import plt, save_figure, wrapped

    axes = env.definition["axes"]
    if len(axes) > 2:
        return []
    bound = env.definition["bound"]
    label = f"worst-seed {bound['metric']}" + (f" ({', '.join(bound['channels'])})" if bound["channels"] else "")
    unit = bound["units"] or "-"
    paths = []

    def draw(ax, grid, meets, title, cbar_label, cmap, vmin=None, vmax=None):
        """Cells on an index grid (any spacing of the values), labelled with the values."""
        x = axes[0]["values"]
        y = axes[1]["values"] if len(axes) == 2 else [0]
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax,
                       extent=(-0.5, len(x) - 0.5, -0.5, len(y) - 0.5))
        plt.colorbar(im, ax=ax, label=cbar_label)
        if meets is not None and len(axes) == 2 and len(x) > 1 and len(y) > 1 and 0 < np.nansum(meets) < meets.size:
            ax.contour(range(len(x)), range(len(y)), meets, levels=[0.5], colors="k", linewidths=1.5)
        for j in range(len(y)):                          # each cell: its value, and whether it meets the bound
            for i in range(len(x)):
                text = "-" if np.isnan(grid[j, i]) else f"{grid[j, i]:.3g}"
                if meets is not None:
                    text += "\nin" if meets[j, i] else "\nout"
                ax.text(i, j, text, ha="center", va="center", fontsize=7,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "alpha": 0.6, "lw": 0})
        ax.set_xticks(range(len(x)), [f"{v:g}" for v in x])
        ax.set_xlabel(axis_label(axes[0]["path"], env.definition))
        ax.set_yticks(range(len(y)), [f"{v:g}" for v in y])
        ax.set_ylabel(axis_label(axes[1]["path"], env.definition))
        ax.set_title(wrapped(title), fontsize=9)

    def line(ax, values, title, ylabel, limit=None, meets=None):
        """A 1-D envelope: values (per scheme label) against the axis, the bound as a line, out-of-bound cells
        marked."""
        x = np.asarray(axes[0]["values"], dtype=float)
        for name, v in values.items():
            drawn = ax.plot(x, np.ravel(v), "o-", lw=1.2, ms=4, label=name)
            if meets is not None and (out := np.ravel(meets) < 0.5).any():
                ax.plot(x[out], np.ravel(v)[out], "x", ms=8, color=drawn[0].get_color(),
                        label=f"{name}: misses its bound (a draw over it or diverged)")
        if limit is not None:
            ax.axhline(limit, color="k", ls="--", lw=1.0, label=f"bound {limit:g} {unit}")
        ax.set_xlabel(axis_label(axes[0]["path"], env.definition))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.set_title(wrapped(title), fontsize=9)
        if len(ax.get_lines()) > 1:
            ax.legend(fontsize=8)

    maps = {}
    for scheme, rows in results.items():
        surv = _grid(env, rows, lambda r: r["survival"])
        metric = _grid(env, rows, lambda r: r["bound_metric_worst"])
        meets = _grid(env, rows, lambda r: 1.0 if r["meets_bound"] else 0.0)
        maps[scheme] = (surv, metric)
        for name, grid, cb, cmap, lim in (("survival", surv, "survival over seeds [-]", "RdYlGn", (0, 1)),
                                          ("metric", metric, f"{label} [{unit}]", "viridis", (None, None))):
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            title = (f"{env.definition['scenario']} / {scheme} on {env.definition['plant']}: {name}\n"
                     f"in/out: bound {label} <= {bound['limit']:g} {unit}")
            if len(axes) == 1:
                line(ax, {scheme: grid}, title, cb, bound["limit"] if name == "metric" else None, meets)
                if name == "survival":
                    ax.set_ylim(-0.05, 1.05)
            else:
                draw(ax, grid, meets, title, cb, cmap, *lim)
            paths.append(save_figure(fig, out_dir / f"{name}-{_safe(scheme)}.png"))
    if len(maps) == 2:
        (a, (sa, ma)), (b, (sb, mb)) = maps.items()
        fig, axs = plt.subplots(2, 1, figsize=(6.4, 8.0))
        where = f"{env.definition['scenario']} on {env.definition['plant']}"
        if len(axes) == 1:
            where = f"{env.definition['scenario']} / {a} and {b} on {env.definition['plant']}"
            line(axs[0], {a: sa, b: sb}, f"{where}: survival", "survival over seeds [-]")
            axs[0].set_ylim(-0.05, 1.05)
            line(axs[1], {a: ma, b: mb}, f"{where}: {label}", f"{label} [{unit}]", bound["limit"])
        else:
            draw(axs[0], sa - sb, None, f"{where}: survival, {a} minus {b}", "difference [-]", "coolwarm", -1, 1)
            lim = np.nanmax(np.abs(ma - mb)) if np.isfinite(ma - mb).any() else 1.0
            draw(axs[1], ma - mb, None, f"{label}: {a} minus {b}", f"difference [{unit}]", "coolwarm", -lim, lim)
        paths.append(save_figure(fig, out_dir / "difference.png"))
    return paths


_PATH_UNITS = (("_scale", "-"), ("_ratio", "-"), ("_ticks", "ticks"), ("_std", "as set"), ("_s", "s"))
_FIELD_UNITS = {"duration": "s", "dt": "s", "transient": "s", "seed": "-"}


def axis_unit(path: str, scenario=None) -> str:
    """The unit of a --set path: the one its field declares (vehicle.path_unit of scenario), else by its name
    (scenario timing fields in s, *_scale and *_ratio dimensionless, *_ticks in control ticks, *_s in s); 'as set'
    (the field's own unit, undeclared) otherwise."""
    from mjtestbed.experiments.vehicle import path_unit

    declared = path_unit(scenario, path) if scenario is not None else None
    if declared:
        return declared
    field = path.rpartition(".")[2]
    if field in _FIELD_UNITS:
        return _FIELD_UNITS[field]
    return next((u for end, u in _PATH_UNITS if field.endswith(end)), "as set")


def axis_label(path: str, definition: dict) -> str:
    """'plant_params.mass_scale [-]': an envelope axis with its unit (the definition's axis_units, as
    plan_envelope found them)."""
    return f"{path} [{definition.get('axis_units', {}).get(path) or axis_unit(path)}]"


def _safe(name: str) -> str:
    return re.sub(r"[^\w.-]+", "_", name)


def run_envelope(env: Envelope, out_dir: Path, *, workers: int | None = None, scheduler: str | None = None,
                 connect_timeout_s: float = 5.0, progress: bool = True, log=print) -> dict:
    """Run what is not yet recorded, then write envelope.json/csv, maps and timing.json; returns the results."""
    from mjtestbed.experiments.results import write_json

    d = env.definition
    rep = run_tasks(env.tasks, out_dir, d, definition_file="envelope-definition.json", identity=_IDENTITY,
                    workers=workers, scheduler=scheduler, connect_timeout_s=connect_timeout_s, progress=progress,
                    what="envelope", log=log,
                    desc=f"envelope {d['scenario']} on {d['plant']} ({', '.join(d['schemes'])})")
    results = cell_results(env, out_dir)
    write_outputs(env, out_dir, results)
    write_json(out_dir / "timing.json", {"ran": rep.ran, "skipped": rep.skipped, "wall_time_s": rep.wall_time_s,
                                         "simulated_s": rep.simulated_s,
                                         "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
    return results


def run_study(base: Scenario, *, axes: list[str], out_dir: Path, schemes: list[str] | None = None,
              seeds: int | None = None,
              bound: str = "", base_overrides: list[str] | None = None, workers: int | None = None,
              scheduler: str | None = None, connect_timeout_s: float = 5.0, progress: bool = True,
              log=print) -> dict:
    """Plan the envelope of `base` (its bound parsed from 'METRIC<=LIMIT', '' for the vehicle's) and run it into
    out_dir; returns envelope.json's content {"definition", "schemes"}. ConfigError before any run when the bound
    is taken after a transient that the runs end before (no cell could meet it)."""
    parsed = parse_bound(bound, base.vehicle)
    if "after_transient" in parsed.metric and base.duration <= base.transient:
        raise ConfigError(f"--duration {base.duration:g} s ends before the transient ({base.transient:g} s), after "
                          f"which the bound metric {parsed.metric} is taken: no cell could meet the bound; lengthen "
                          f"the run or --set transient=...")
    env = plan_envelope(base, schemes=list(schemes or []), axes=axes, seeds=seeds,
                        base_overrides=list(base_overrides or []), bound=parsed)
    results = run_envelope(env, out_dir, workers=workers, scheduler=scheduler, connect_timeout_s=connect_timeout_s,
                           progress=progress, log=log)
    return {"definition": env.definition, "schemes": results}


# ------------------------------------------------------------------------------------------------ in the reports

def attach(scenario: Scenario, axis: str, out_dir: Path, *, schemes: list[str] | None = None,
           seeds: int | None = None,
           base_overrides: list[str] | None = None, workers: int | None = None, progress: bool = False,
           what: str = "", log=print) -> dict:
    """Run a one-axis envelope into out_dir (resumable) and return its summary for a report: per scheme and
    value the survival, the errors, the worst seed's bound metric and whether the bound is met, and the maps' file
    names."""
    env = plan_envelope(scenario, schemes=list(schemes or []), axes=[axis], seeds=seeds,
                        base_overrides=list(base_overrides or []), bound=parse_bound("", scenario.vehicle))
    from mjtestbed.render.plots import FORMATS

    results = run_envelope(env, out_dir, workers=workers, progress=progress, log=log)
    path = env.definition["axes"][0]["path"]
    return {"scenario": scenario.name, "axis": axis, "what": what, "bound": env.definition["bound"],
            "dir": str(out_dir), "seeds": seeds,
            "schemes": {s: [{"value": c["values"][path], "survival": c["survival"], "errors": c["errors"],
                             "runs": c["runs"], "pass_rate": c["pass_rate"], "ci95": c["ci95"],
                             "bound_metric_worst": c["bound_metric_worst"], "meets_bound": c["meets_bound"]}
                            for c in rows] for s, rows in results.items()},
            "figures": sorted(p.name for p in Path(out_dir).iterdir() if p.suffix[1:] in FORMATS)}


def _seeds_text(seeds: int | None) -> str:
    return (f"{seeds} seed(s) per value" if seeds is not None else
            "20 seeds for a value with random draws, 1 for one without")


def attachment_markdown(att: dict, link_dir: str | None = None) -> list[str]:
    """A report section: one line per value and scheme, then the maps (linked under link_dir when given)."""
    b = att["bound"]
    bound = f"{b['metric']}{' (' + ', '.join(b['channels']) + ')' if b['channels'] else ''} <= {b['limit']:g} {b['units']}"
    lines = [f"Envelope of `{att['scenario']}` along `{att['axis']}`" + (f": {att['what']}" if att["what"] else "")
             + f"; {_seeds_text(att['seeds'])}; bound {bound} ({b['source']}): met only if every seed meets it.",
             "", "| scheme | value | runs [n] | survival [%] | seeds meeting the bound (95 % CI) | worst bound metric "
             f"[{b['units'] or '1'}] | bound |", "|---|---|---|---|---|---|---|"]
    for s, cells in att["schemes"].items():
        for c in cells:
            worst = "-" if c["bound_metric_worst"] is None else f"{c['bound_metric_worst']:.4g}"
            rate = "-" if c.get("pass_rate") is None else (f"{100 * c['pass_rate']:.0f} % ({100 * c['ci95'][0]:.0f}"
                                                             f"-{100 * c['ci95'][1]:.0f} %)")
            surv = "-" if c["survival"] is None else f"{100 * c['survival']:.0f}"
            surv += f" ({c['errors']} errors)" if c.get("errors") else ""
            lines.append(f"| {s} | {c['value']:g} | {c.get('runs', '-')} | {surv} | {rate} | {worst} | "
                         f"{'met' if c['meets_bound'] else 'missed'} |")
    if link_dir:
        lines += [""] + [f"![{f}]({link_dir}/{f})" for f in att["figures"]]
    return lines + [""]

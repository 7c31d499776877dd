"""`mjtestbed run`: one scenario into a run directory, and its summary."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from mjtestbed import api
from mjtestbed.errors import ConfigError
from mjtestbed.cli.options import (SCENARIO_HELP, add_command, add_figure_options, add_force, add_run_options,
                                   figure_options, parse_size, resolve_scenario)
from mjtestbed.experiments.table import column_unit

EPILOG = """examples:
  mjtestbed run uuv-s1 --plant mujoco --video --camera chase --out runs/uuv
  mjtestbed run quadrotor-tuned --plant analytic --require 'x_err[m]=always[10,40] |x/x - r/r_x| <= 0.05'
  mjtestbed run my-scenario.toml --set seed=4 --save-scenario runs/seed4.toml"""

DESCRIPTION = """run a scenario and write a run directory

The run is judged by its vehicle's requirements (`mjtestbed requirements SCENARIO`) and those given with --require:
it prints `verdict: pass|fail|diverged` with the tightest margin, and every failed requirement. A run whose scheme
or plant raises an exception ends with `status: error` (one line: the exception, its message and the file:line
that raised it), verdict error, and its run directory written, with the traceback in traceback.txt.
exit codes: 0 every requirement passes, 1 the run diverged or a requirement failed, 2 bad input, 3 an exception in
a scheme or plant, 130 interrupted."""


def register(subparsers) -> None:
    r = add_command(subparsers, "run", help="run a scenario and write a run directory", epilog=EPILOG,
                    description=DESCRIPTION)
    r.add_argument("scenario", metavar="SCENARIO", help=SCENARIO_HELP)
    r.add_argument("--out", type=Path, help="run directory (default runs/SCENARIO-PLANT-TIMESTAMP); must be missing or "
                                            "empty unless --force")
    add_force(r)
    add_figure_options(r)
    r.add_argument("--video", action="store_true", help="render video.mp4 offscreen (MUJOCO_GL=egl)")
    r.add_argument("--fps", type=float, default=30.0,
                   help="video frames per second of simulated time (default 30)")
    r.add_argument("--size", type=parse_size, default=(640, 480),
                   help="video WIDTHxHEIGHT, multiples of 16 (default 640x480)")
    r.add_argument("--camera", help="camera name for the video (e.g. fixed, track, chase, side; default: the "
                                    "vehicle's)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--timeseries", default="compact", metavar="compact|exact",
                   help="how timeseries.npz keeps the float64 recording: compact (default; float32 where no value "
                        "moves by more than 1e-6 of its column's range over the run) or exact (every bit, about "
                        "twice the size)"),
    r.add_argument("--require", action="append", default=[], metavar="NAME[UNIT]=FORMULA",
                   help="judge the run also by this requirement (repeatable), e.g. "
                        "x_err[m]='always[10,40] |x/x - r/r_x| <= 0.05'; the grammar is in docs/api.md")
    r.add_argument("--save-scenario", type=Path, metavar="FILE.toml",
                   help="write the run's scenario and requirements as a scenario file that reruns it exactly "
                        "(refused if it exists, unless --force)")
    add_run_options(r)
    r.set_defaults(func=cmd_run)


def cmd_run(args) -> int:
    scn = resolve_scenario(args, scheme=args.scheme)
    if args.save_scenario is not None and args.save_scenario.exists() and not args.force:
        raise ConfigError(f"--save-scenario {args.save_scenario}: exists; pass --force to replace it")
    run = api.run(scn, out=args.out, force=args.force, video=args.video, fps=args.fps, size=args.size,
                  camera=args.camera, progress=not args.quiet, timeseries=args.timeseries, requirements=args.require,
                  **figure_options(args))
    print(f"{scn.name} on {scn.plant} with {scn.scheme}")
    for w in run.metrics["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    video = run.manifest.get("video") or {}
    print(summary(run.metrics, video.get("wall_time_s", 0.0)))
    print(f"\nrun directory: {run.dir}")
    if args.save_scenario is not None:
        print(f"scenario file: {api.save_scenario(run, args.save_scenario, requirements=args.require, force=True)}")
    if run.metrics["verdict"] == "error":
        print(f"verdict: error (the traceback: {run.dir / 'traceback.txt'})")
        return 3
    for line in verdict_lines(run.metrics):
        print(line)
    for name, entry in run.metrics["requirements"].items():
        if entry.get("skipped"):
            print(f"warning: requirement {name} not judged: {entry['skipped']}", file=sys.stderr)
    return 0 if run.metrics["verdict"] == "pass" else 1


def _value(entry: dict) -> float:
    """A judged requirement's margin (metrics.json writes +-inf as null: +inf when it passed, -inf when not)."""
    m = entry["margin"]
    return (math.inf if entry["pass"] else -math.inf) if m is None else float(m)


def _margin(entry: dict) -> str:
    return f"{_fmt(_value(entry))} {entry['unit']}"


def verdict_lines(metrics: dict) -> list[str]:
    """'verdict: V (tightest margin NAME M UNIT)' and, on fail, one line per failed requirement."""
    judged = metrics["requirements"]
    rows = [(n, e) for n, e in judged.items() if e["pass"] is not None]
    tight = min(rows, key=lambda r: _value(r[1])) if rows else None
    head = f"verdict: {metrics['verdict']}"
    head += f" (tightest margin: {tight[0]} {_margin(tight[1])})" if tight else " (no requirement judged)"
    lines = [head]
    for name, e in rows:
        if e["pass"] is False:
            first = e["first_violation_s"]
            lines.append(f"  failed: {name}: margin {_margin(e)}"
                         + (f", first violated at t={first:.4g} s" if first is not None else "")
                         + f"  [{e['formula']}]")
    return lines


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def summary(metrics: dict, render_s: float = 0.0) -> str:
    """A run's metrics.json as the lines `run` prints: status, timing, tracking, estimation (the vehicle's analysis,
    then the standard signals against the truth), events, extras."""
    lines = [f"status: {metrics['status']}" + (f" ({metrics['reason']})" if metrics["reason"] else ""),
             f"simulated {metrics['duration_s']:.2f} s in {metrics['wall_time_s']:.2f} s of simulation loop "
             f"(real-time factor {_fmt(metrics['real_time_factor'])})"
             + (f"; video rendering {render_s:.2f} s" if render_s else ""), ""]
    units = metrics.get("units", {})

    def unit(column: str) -> str:
        return column_unit(column, units) or "?"

    tr = metrics["tracking"]
    lines.append(f"{'tracking':<14}{'unit':<10}{'RMSE':>10}{'RMSE t>=' + _fmt(tr['transient_s']) + ' s':>16}"
                 f"{'max|e|':>10}")
    for k, v in tr["rmse"].items():
        lines.append(f"{k:<14}{unit('tracking.rmse.' + k):<10}{_fmt(v):>10}{_fmt(tr['rmse_after_transient'][k]):>16}"
                     f"{_fmt(tr['max_abs_after_transient'][k]):>10}")
    paper_mse = {}
    for v in metrics["paper"].values():
        if isinstance(v, dict):
            paper_mse.update({k: x for k, x in v.items() if not isinstance(x, dict)})
    est = metrics["estimation"]["mse_after_transient"]
    if est:
        lines += ["", f"{'estimation':<16}{'unit':<14}{'MSE t>=transient':>18}{'paper':>10}"]
        for k, v in est.items():
            lines.append(f"{k:<16}{unit('estimation.mse_after_transient.' + k):<14}{_fmt(v):>18}"
                         f"{_fmt(paper_mse.get(k)):>10}")
    std = metrics["estimation"].get("standard") or {}
    if std.get("rmse_after_transient"):
        lines += ["", f"{'standard':<16}{'unit':<14}{'RMSE t>=transient':>18}{'max|e|':>10}  (against the truth)"]
        for k, v in std["rmse_after_transient"].items():
            lines.append(f"{k:<16}{unit('estimation.standard.rmse_after_transient.' + k):<14}{_fmt(v):>18}"
                         f"{_fmt(std['max_abs_after_transient'][k]):>10}")
    ev = metrics["events"]
    if ev["count"]:
        lines += ["", f"{'events':<10}{'count [1]':>10}{'ratio [1]':>10}{'min interval [s]':>18}"]
        for k in ev["count"]:
            lines.append(f"{k:<10}{ev['count'][k]:>10}{_fmt(ev['ratio'][k]):>10}{_fmt(ev['min_interval_s'][k]):>18}")
    extra = metrics.get("extra") or {}
    if extra:
        lines += ["", "vehicle-specific (metrics.json: extra)"]
        for k, v in extra.items():
            if isinstance(v, dict):
                flat = ", ".join(f"{kk}={_fmt(vv)}" for kk, vv in v.items() if not isinstance(vv, (dict, list)))
                lines.append(f"  {k}: {flat}" if flat else f"  {k}: (see metrics.json)")
            elif not isinstance(v, list):
                lines.append(f"  {k}: {_fmt(v)}")
    return "\n".join(lines)

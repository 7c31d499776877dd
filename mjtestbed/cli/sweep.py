"""`mjtestbed sweep`: a scenario run many times under declared uncertainty (Monte Carlo), on a local process pool or
on an existing Dask distributed cluster; resumable, and losing nothing.

Layout of the output directory DIR:

    sweep.json              the sweep's definition (scenario, run options, variations, seeds); a restart must match it
    samples/sample-00000/   one run directory per finished sample, written atomically (results.run_directory):
                            sample.json (index, seed, status, error, the sampled values, the exact `mjtestbed run`
                            command that reproduces it), config.json, metrics.json, manifest.json, and
                            timeseries.npz with --timeseries, the run's figures with --plots
    summary.csv             one row per finished sample, rebuilt from samples/ (summary.parquet too with pyarrow)
    timing.csv              wall time and worker of each sample (kept out of summary.csv, which is deterministic)
    stats.json, stats.csv   success rate (ok / (ok + diverged); errors counted apart) and per-metric median / 5th /
                            95th percentiles of the successful samples
    histograms.png, boxplots.png   (.pdf or .svg with --figure-format; the samples' figures with --plots too)

Samples run through the batch engine (mjtestbed.studies.batch), in a pool worker or on a Dask worker, and come back as
plain data; only this process writes files, so a cluster needs no shared file system, a killed sweep leaves at worst a hidden partial
directory (removed on restart), and a sample is done exactly when its directory exists. A sample that diverges is an
ordinary result (status "diverged"); one whose scheme or plant raises is recorded with status "error", its one-line
reason and its traceback (sample.json, traceback.txt), never as a divergence; neither stops the sweep. Restarting the same command skips every recorded sample (`--retry-failed` redoes the "error" ones).

Seeds: sample i runs with seed sweep_spec.sample_seed(sweep_seed, i), sweep_seed being --seed (default: the
scenario's seed); its varied values are drawn from that seed, so the sweep is reproducible and any sample reruns
alone with the command written in its sample.json (and in summary.csv).
"""

from __future__ import annotations

import sys
from pathlib import Path

from mjtestbed import api
from mjtestbed.cli.options import (SCENARIO_HELP, add_batch_options, add_command, add_figure_options,
                                   add_run_options, figure_options, resolve_scenario)
from mjtestbed.errors import ConfigError


def register(subparsers) -> None:
    p = add_command(subparsers, "sweep", description=__doc__,
                    help="Monte Carlo sweep of a scenario (local process pool or a Dask cluster); resumable",
                    epilog="examples:\n"
                           "  mjtestbed sweep quadrotor-tuned --plant analytic --samples 50 --duration 10 --out sweeps/q\n"
                           "  mjtestbed sweep uuv-s1 --samples 20 --vary 'plant_params.weight=pct(5)' --out sweeps/uuv\n"
                           "  mjtestbed sweep nsv-nominal --samples 100 --scheduler tcp://host:8786 --out sweeps/nsv")
    p.add_argument("scenario", metavar="SCENARIO", help=SCENARIO_HELP)
    p.add_argument("--samples", type=int, required=True, help="number of samples (>= 1)")
    p.add_argument("--vary", action="append", default=[], metavar="PATH=DIST",
                   help="what varies, e.g. plant_params.mass=pct(10), setup.initial_position[0]=shift(-1,1), "
                        "plant_params.drag=uniform(0.4,0.8), ...=none; replaces the scenario's declared variation of "
                        "the same PATH (repeatable; see mjtestbed.studies.sweep_spec)")
    p.add_argument("--no-default-vary", action="store_true", help="ignore the scenario's declared variations")
    add_batch_options(p)
    p.add_argument("--out", type=Path, required=True, help="sweep directory (the same DIR resumes the sweep)")
    p.add_argument("--timeseries", action="store_true", help="keep each sample's timeseries.npz (large)")
    p.add_argument("--plots", action="store_true",
                   help="draw each sample's run figures into its directory (slow: by default samples draw none)")
    p.add_argument("--retry-failed", action="store_true", help="rerun samples recorded with status 'error'")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_run_options(p)
    add_figure_options(p)
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    if args.samples is None or args.samples < 1:
        raise ConfigError(f"--samples: must be a positive integer, got {args.samples}")
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: must be a positive integer, got {args.workers}")
    if args.seed is not None and args.seed < 0:
        raise ConfigError(f"--seed: must be a non-negative integer, got {args.seed}")
    base = resolve_scenario(args, scheme=args.scheme)
    if args.scheduler and args.workers:
        print("note: --workers is ignored with --scheduler (the cluster's workers run the samples)", file=sys.stderr)
    report = api.sweep(base, samples=args.samples, out=args.out, vary=args.vary, overrides=args.overrides,
                       default_vary=not args.no_default_vary, timeseries=args.timeseries, plots=args.plots,
                       workers=args.workers, scheduler=args.scheduler, connect_timeout_s=args.connect_timeout,
                       retry_failed=args.retry_failed, progress=not args.quiet, **figure_options(args))
    print()
    print(format_statistics(report.stats))
    run = report.stats["run"]
    if run["throughput_sim_s_per_wall_s"]:
        print(f"\nran {report.ran} samples in {report.wall_time_s:.1f} s: {run['simulated_s']:.1f} simulated s, "
              f"{run['throughput_sim_s_per_wall_s']:.2f} simulated s per wall s")
    print(f"\nsummary: {args.out / 'summary.csv'}   statistics: {args.out / 'stats.csv'}   "
          f"plots: {args.out / f'histograms.{args.figure_format}'}, {args.out / f'boxplots.{args.figure_format}'}")
    print("rerun one sample alone: see the 'command' column of summary.csv (or samples/*/sample.json)")
    return 1 if report.stats["counts"]["error"] else 0


def format_statistics(stats: dict) -> str:
    """The success rate and the headline metrics' median, 5th and 95th percentiles as a table."""
    c = stats["counts"]
    rate = stats["success_rate"]
    lines = [f"samples recorded {stats['recorded']} of {stats['samples']}: ok {c['ok']}, diverged {c['diverged']}, "
             f"error {c['error']}; success rate {'-' if rate is None else f'{100 * rate:.1f} %'}", ""]
    lines.append(f"{'metric (successful samples)':<44}{'median':>11}{'p5':>11}{'p95':>11}")
    for group, cols in stats["headline"].items():
        for col in cols:
            m = stats["metrics"].get(col)
            if m:
                lines.append(f"{col:<44}{m['median']:>11.4g}{m['p5']:>11.4g}{m['p95']:>11.4g}")
    return "\n".join(lines)

"""`mjtestbed envelope`: how far a scheme keeps working as the plant gets real.

A grid over any ``--set`` paths (sensor noise, plant-parameter scale as model error, actuator limit scale, control
period, input delay, disturbance amplitude), each cell run with several seeds and one or more schemes through the
sweep machinery (resumable, local pool or Dask). Each cell gets its survival fraction over seeds (no divergence) and
the key metrics of its runs (medians over the seeds that survived); a cell *meets the bound* when every seed
survived and the worst seed's key metric is within the scenario's bound (``--bound``; by default its vehicle
record's `bound`); its pass rate is the share of seeds within the bound, with its 95 % Wilson interval, and its
verdicts the counts of the runs' requirement verdicts (pass, fail, diverged, error). A cell whose setup has random
draws (sensor noise, random initial weights, a drawn model perturbation) runs on 20 seeds unless --seeds says
otherwise, one without any on one seed. A seed whose scheme or plant raised an exception is counted as an error
(`errors`; verdict error), apart: in no survival fraction and no metric, and its cell does not meet the bound; the
command then exits 1.

Output directory DIR:

    envelope.json     the definition and, per scheme, every cell: values, runs, survival, errors, pass_rate, ci95,
                      verdicts, metrics, meets_bound
    envelope.csv      one row per (scheme, cell)
    survival-SCHEME.png, metric-SCHEME.png   heat maps (the bound's boundary drawn as a contour on 2-D grids)
    difference.png    with two schemes: first minus second (survival and key metric)
    samples/          one run directory per (scheme, cell, seed), as in `mjtestbed sweep`
    timing.json       wall and simulated time (kept out of envelope.json, which is deterministic)

Every scheme runs every cell with the same seeds (common random numbers), so a difference map compares schemes on
the same noise and initial draws. Rerunning the same command skips the finished runs.
"""

from __future__ import annotations

from pathlib import Path

from mjtestbed import api
from mjtestbed.cli.options import (SCENARIO_HELP, add_batch_options, add_command, add_figure_options,
                                   add_run_options, figure_options, resolve_scenario)

EPILOG = """examples:
  mjtestbed envelope quadrotor-tuned --axis setup.noise_std=0:0.02:3 --seeds 2 --duration 15 --out runs/env-noise
  mjtestbed envelope nsv-perturbed-tuned --scheme fuzzy-ado-tsm --scheme tsm --axis plant_params.mass_scale=0.7:1.3:3 --axis actuators.delay_ticks=0:4:3 --out runs/env-nsv
  mjtestbed envelope uuv-s1-actuated --axis actuators.limit_scale=1,10,100,1000 --seeds 1 --out runs/env-uuv
"""


def register(subparsers) -> None:
    p = add_command(subparsers, "envelope", help="map survival and tracking over a grid of --set paths (noise, model "
                                                 "error, actuators, delay) for one or more schemes; resumable",
                    description=__doc__, epilog=EPILOG)
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--axis", action="append", default=[], metavar="PATH=LO:HI:N",
                   help="a grid axis over a --set path: N values from LO to HI (integers when LO and HI are), or "
                        "PATH=v1,v2,...; one or two axes draw heat maps (repeatable)")
    p.add_argument("--seeds", type=int, help="seeds per cell (default 20 for a cell whose setup has random draws, "
                                             "1 for one without); every scheme and cell gets the same seeds")
    p.add_argument("--bound", default="", metavar="METRIC<=LIMIT",
                   help="what a cell must meet, e.g. tracking.rmse_after_transient.x<=0.05 (default: the "
                        "bound of the scenario's vehicle)")
    add_batch_options(p)
    p.add_argument("--out", type=Path, required=True, help="envelope directory (the same DIR resumes it)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_run_options(p, scheme="many")
    add_figure_options(p)
    p.set_defaults(func=cmd_envelope)


def cmd_envelope(args) -> int:
    base = resolve_scenario(args)
    doc = api.envelope(base, axes=args.axis, out=args.out, schemes=args.scheme or [], seeds=args.seeds,
                       bound=args.bound, overrides=args.overrides, workers=args.workers, scheduler=args.scheduler,
                       connect_timeout_s=args.connect_timeout, progress=not args.quiet,
                       **figure_options(args))
    print(format_results(doc))
    print(f"\nenvelope: {args.out / 'envelope.json'}   table: {args.out / 'envelope.csv'}   maps: {args.out}/*.png")
    errors = sum(r["errors"] for rows in doc["schemes"].values() for r in rows)
    return 1 if errors else 0


def format_results(doc: dict) -> str:
    """envelope.json's content as the lines `envelope` prints: the bound, then per scheme one line per cell."""
    b = doc["definition"]["bound"]
    lines = [f"bound: {b['metric']}{' (' + ', '.join(b['channels']) + ')' if b['channels'] else ''} <= "
             f"{b['limit']:g} {b['units']}: {b['source']}"]
    for scheme, rows in doc["schemes"].items():
        lines.append(f"\n{scheme}")
        for r in rows:
            vals = ", ".join(f"{k}={v:g}" for k, v in r["values"].items())
            surv = "-" if r["survival"] is None else f"{100 * r['survival']:.0f} %"
            worst = "-" if r["bound_metric_worst"] is None else f"{r['bound_metric_worst']:.4g} {b['units'] or '1'}"
            rate = ("-" if r.get("pass_rate") is None else
                    f"{100 * r['pass_rate']:.0f} % [{100 * r['ci95'][0]:.0f}, {100 * r['ci95'][1]:.0f}]")
            lines.append(f"  {vals:<48} runs {r['runs']:>3}  survival {surv:>5}  within bound {rate:>15}  "
                         f"worst {worst:>14}  {'meets bound' if r['meets_bound'] else 'misses bound'}"
                         + (f"  errors {r['errors']}" if r["errors"] else ""))
    return "\n".join(lines)

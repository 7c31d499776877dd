"""`mjtestbed compare`: several schemes on the same plant, references, disturbances and seeds, side by side.

Writes into DIR: runs/<scheme>/seed-<k>/ (one run directory each), compare.json (per scheme its verdict over the
seeds: pass only if every seed passes its requirements, the counts of pass, fail, diverged and error, the pass rate
with its 95 % Wilson interval; every metric and the input effort as median, quartiles and n over the seeds that
finished: a diverged or errored run is counted, never averaged in; event rates, run statuses), compare.md and
compare.html (the same tables, and the verdict: each scheme's pass rate, and the paper's scheme against the
vehicle's strongest baseline when both are compared), compare_tracking.png and compare_errors.png (the first seed
of every scheme overlaid). A run whose scheme or plant raised an exception (status and verdict "error", its
traceback in its run directory) is counted as an error, never as a divergence, and enters no metric.

Seeds: a setup with random draws (sensor noise, random initial weights, a drawn model perturbation) runs on 20
seeds unless --seeds says otherwise, one without any on one seed; a warning says when the seeds of a scheme gave
identical runs.

Input effort per input: RMS and peak |u| over the run, and, where the plant has actuator limits
(experiments.limits), the peak as a fraction of the limit and the fraction of ticks at or beyond the limit.
u is the scheme's command as recorded; a peak fraction above 1 means the plant saturated it.
"""

from __future__ import annotations

from pathlib import Path

from mjtestbed import api
from mjtestbed.errors import ConfigError
from mjtestbed.cli.options import (SCENARIO_HELP, add_command, add_figure_options, add_force, add_run_options,
                                   figure_options, resolve_scenario)

EPILOG = """examples:
  mjtestbed compare quadrotor-tuned --scheme actor-critic-nndo-etc --scheme se3-geometric --duration 10 --out runs/cmp
  mjtestbed compare nsv-perturbed-tuned --scheme fuzzy-ado-tsm --scheme tsm --seeds 3 --out runs/cmp-nsv
  mjtestbed compare uuv-s1-actuated --scheme nn-observer-ppc-etc --scheme los-pid --envelope actuators.limit_scale=1,100,1000 --out runs/cmp-uuv
"""


def register(subparsers) -> None:
    p = add_command(subparsers, "compare", help="run several schemes on the same scenario and seeds; write "
                                                "compare.md, compare.html, compare.json", description=__doc__,
                    epilog=EPILOG)
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--scheme", dest="schemes", action="append", required=True, metavar="SCHEME",
                   help="a scheme name (see `mjtestbed list`) or package.module:Factory (repeat for each scheme)")
    p.add_argument("--seeds", type=int, help="seeds per scheme: seed, seed+1, ... (default 20 when the setup has "
                                             "random draws, else 1)")
    p.add_argument("--out", type=Path, required=True, help="comparison directory")
    add_force(p)
    add_figure_options(p)
    p.add_argument("--envelope", metavar="PATH=LO:HI:N",
                   help="also map every scheme along this axis (mjtestbed envelope) into DIR/envelope and add the "
                        "maps to the report, e.g. setup.noise_std=0:0.02:5")
    p.add_argument("--workers", type=int, default=1,
                   help="local worker processes for the runs (default 1: one after the other in this process, "
                        "which is quicker for short runs; 0: one per core)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_run_options(p, scheme="own")
    p.set_defaults(func=cmd_compare)


def cmd_compare(args) -> int:
    if args.workers < 0:
        raise ConfigError(f"--workers: must be 0 (one per core) or a positive integer, got {args.workers}")
    base = resolve_scenario(args)
    report = api.compare(base, args.schemes, seeds=args.seeds, out=args.out, force=args.force,
                         progress=not args.quiet, envelope=args.envelope, overrides=args.overrides,
                         workers=args.workers or None, **figure_options(args))
    print((args.out / "compare.md").read_text().split("\n![")[0])      # the report without its figures
    print(f"report: {args.out / 'compare.md'}, {args.out / 'compare.html'}, {args.out / 'compare.json'}")
    return 0 if all(s["ok"] == len(s["runs"]) for s in report["schemes"].values()) else 1

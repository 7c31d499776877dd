"""`mjtestbed reproduce PAPER|all`: each paper's setups under each reading on every plant that serves it, run in
parallel through the sweep machinery, side by side with the paper's printed figures; and `mjtestbed readings [PAPER]`,
which lists the holes and readings.

A paper's plan (readings.Reproduction) lists rows; each row runs on each of its plants (row.plants, or every plant of
its setup; a reading that sets ``plant`` runs the row on that plant only) with ``--set`` overrides = the options of
its readings (holes not named take their default) + the row's own overrides. Layout of the output directory DIR:

    reproduce.json       {"papers": {PAPER: {"citation", "rows": [...], "findings": [...]}}} (see `paper_entry`)
    report.md            per paper: holes and readings, one table row per (setup, reading, plant), findings
    report.html          the same, self-contained, with each setup's tracking figure (default reading) inline
    plan.json            the command's PAPER|all, its papers and every row's `mjtestbed run` command
    runs/PAPER/NNN-SETUP-PLANT/   one run directory per row (sample.json, config.json, metrics.json, manifest.json);
                         NNN-SETUP-PLANT-seedS/ its further draws, baseline-NNN-SETUP-PLANT[-seedS]/ the baseline's
    falsify/PAPER/       with --falsify: the search for a counterexample to the paper's main claim (`mjtestbed
                         falsify --within-assumptions` on its vehicle record's claim), cited in the findings

Resuming: rerunning the command on the same DIR skips every row already recorded with the same command (plant,
scheme, duration, seed, overrides); a row whose command changed (a new plan, another --duration) is run again, and
rows that raised an error are retried. A DIR that is neither empty nor a previous output of the same command is
refused unless --force is given. --force reruns every row (do so after changing code: a row's command does
not see the code it ran). A plan's compare and findings are re-evaluated from the recorded metrics on every run.

Verdicts per row: ``diverges (t=...)`` when the run did not finish, else by the worst factor max(r, 1/r) of
ours/paper over the paper's figures: ``within 2x``, ``within 10x``, ``not reproduced``; ``no paper figure`` when the
paper prints none for the row; ``error`` when the run raised. A row with random draws (registry.draws: sensor
noise, random initial weights, a drawn model perturbation) runs on --seeds seeds (default 20), each its own
directory (NNN-SETUP-PLANT-seedS); its verdict is the worst draw's, then the count of each verdict and the pass
rate of the vehicle's requirements with its 95 % Wilson interval (reproduce.json: n, counts, pass_rate, ci95);
its figures are medians over the finished draws (metrics_iqr: quartiles). A row of the paper's scheme also runs
the vehicle's strongest baseline (Vehicle.baseline) on the same setup, plant and seeds (runs/PAPER/baseline-*):
the row's `baseline` gives its pass rate under the same requirements. Exit status 0 when the report is written (diverging
rows are results), 1 when a row raised an error, 2 on bad input.

The committed report (docs/reproduction: reproduce.json, report.md, report.html; the run directories are not
committed) is regenerated from scratch with

    rm -rf runs/reproduce
    mjtestbed reproduce all --out runs/reproduce --report-dir docs/reproduction

and the same command, repeated, resumes an interrupted run (--report-dir receives copies of the three files).
tests/studies/test_reproduce.py::test_committed_verdicts_still_hold re-runs a cheap subset of the committed rows.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mjtestbed import api
from mjtestbed.cli.options import add_figure_options, figure_options


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "reproduce", help="each paper's setups under each reading on every plant, beside the paper's figures",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  mjtestbed reproduce nsv --out runs/reproduce-nsv
  mjtestbed reproduce all --out runs/reproduce --report-dir docs/reproduction --envelope
  mjtestbed reproduce fahv --out runs/reproduce-fahv --falsify
""")
    p.add_argument("paper", help="vehicle name, or 'all'")
    p.add_argument("--out", type=Path, help="output directory (default runs/reproduce-PAPER; the same DIR resumes)")
    p.add_argument("--report-dir", type=Path, help="also copy reproduce.json, report.md, report.html here "
                                                   "(e.g. docs/reproduction)")
    p.add_argument("--workers", type=int, help="local worker processes (default: the number of cores)")
    p.add_argument("--duration", type=float, help="seconds, for every row (default: each row's or setup's)")
    p.add_argument("--seeds", type=int, help="seeds per row with random draws: the setup's seed and the next ones "
                                             "(default 20; a row without random draws runs once)")
    p.add_argument("--force", action="store_true", help="write into a non-empty DIR; rerun every row")
    p.add_argument("--envelope", action="store_true",
                   help="also map each paper's scheme along its most telling axis (its vehicle record's "
                        "telling_axis) into DIR/envelopes/PAPER and add it to the reports")
    p.add_argument("--falsify", action="store_true",
                   help="also search for a counterexample to each paper's main claim within its assumptions (its "
                        "vehicle record's claim, CMA-ES on the claim's budget) into DIR/falsify/PAPER and add the "
                        "outcome to the findings")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: rewrite report.md, report.html and the ratio figures of DIR from its "
                        "reproduce.json (and copy them to --report-dir)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_figure_options(p)
    p.set_defaults(func=cmd_reproduce)


def cmd_reproduce(args) -> int:
    out = args.out or Path("runs") / f"reproduce-{args.paper}"
    doc = api.reproduce(args.paper, out, workers=args.workers, duration=args.duration, force=args.force,
                        envelope=args.envelope, falsify=args.falsify, report_dir=args.report_dir,
                        progress=not args.quiet, seeds=args.seeds, report_only=args.report_only,
                        **figure_options(args))
    for p, entry in doc["papers"].items():
        verdicts = [r["class"].split(" (")[0] for r in entry["rows"]]
        print(f"{p}: {len(verdicts)} rows: " + ", ".join(f"{v} {verdicts.count(v)}" for v in dict.fromkeys(verdicts)))
    print(f"report: {out / 'report.md'}, {out / 'report.html'}, {out / 'reproduce.json'}"
          + (f" (copied to {args.report_dir})" if args.report_dir else ""))
    errors = sum(r["status"] == "error" for e in doc["papers"].values() for r in e["rows"])
    if errors:
        print(f"{errors} row(s) raised an error (see their sample.json)", file=sys.stderr)
    return 1 if errors else 0

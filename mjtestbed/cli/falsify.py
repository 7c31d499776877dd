"""`mjtestbed falsify`: search for the disturbance, start, parameter error or sensor fault that breaks a requirement.

The search minimises the requirement's signed margin (its robustness: negative when violated) over a box of
``--set`` paths (``--space PATH=LO:HI``, repeatable; none: the space the vehicle's paper assumes). Methods: CMA-ES,
TPE and uniform random search on the same budget, in ask/tell batches; each search stops at its first
counterexample (a failed requirement or a diverged run) or at the end of its budget. ``--seeds K`` repeats each
method with K search seeds and reports the median number of simulations to the first falsification.
``--within-assumptions`` cuts the space to the bounds the paper's proof assumes (the vehicle record's claim, each
bound cited to its equation); a counterexample there contradicts the claim on this plant, and one found outside is
reported with its ratio to each bound. Rerunning the same command resumes: recorded samples are not simulated again.

Output directory DIR:

    falsify.json          method, budget, simulations used, best margin with unit, the parameters found, the
                          counterexample's directory, the command that reruns it, every search and the summary
    falsify.md, falsify.html   the same as a report (the html self-contained, figures inline)
    convergence.png       best margin against simulations, one line per method and search seed
    requirement.png       the counterexample's signals against the requirement's bound
    counterexample/       the counterexample as an ordinary run directory (render and --video work on it), with
                          command.txt; best/ instead when nothing was falsified
    searches/METHOD-sK/journal.jsonl   every evaluated sample of a search (what resuming replays)
    timing.json           wall time, the loops' own time and the simulations (kept out of falsify.json)

exit codes: 0 the search ran (falsified or not), 1 a sample raised an error, 2 bad input, 130 interrupted.
"""

from __future__ import annotations

import sys
from pathlib import Path

from mjtestbed import api
from mjtestbed.cli.options import (SCENARIO_HELP, add_batch_options, add_command, add_figure_options,
                                   add_run_options, figure_options, resolve_scenario)

EPILOG = """examples:
  mjtestbed falsify nsv-perturbed-tuned --require theorem2_slow_surfaces_converge --budget 200 --workers 2 --out runs/fals-nsv
  mjtestbed falsify fahv-nominal --within-assumptions --method cma --method random --seeds 5 --budget 100 --out runs/fals-fahv
  mjtestbed falsify quadrotor-tuned --require theorem1_bounded_tracking --space setup.disturbance_amplitude[0]=0:1 --space setup.disturbance_frequency[0]=0:60 --out runs/fals-quad
"""


def register(subparsers) -> None:
    p = add_command(subparsers, "falsify", help="search the --set paths for a counterexample to a requirement "
                                                "(CMA-ES, TPE, random); resumable", description=__doc__,
                    epilog=EPILOG)
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--require", metavar="NAME", help="the requirement to break: a name of the run's requirements "
                                                     "(mjtestbed requirements SCENARIO) or NAME[UNIT]=FORMULA; "
                                                     "default: the vehicle's main claim")
    p.add_argument("--space", action="append", default=[], metavar="PATH=LO:HI",
                   help="a searched --set path and its range (repeatable); default: the paper's assumed space")
    p.add_argument("--budget", type=int, default=200, help="simulations per search (default 200)")
    p.add_argument("--method", action="append", choices=("cma", "tpe", "random"),
                   help="search method (repeatable; default cma)")
    p.add_argument("--seeds", type=int, default=1, help="search seeds per method (default 1)")
    p.add_argument("--search-seed", type=int, default=0, help="the first search seed (default 0)")
    p.add_argument("--within-assumptions", action="store_true",
                   help="search only the space the paper's proof assumes")
    add_batch_options(p)
    p.add_argument("--out", type=Path, required=True, help="falsification directory (the same DIR resumes it)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    add_run_options(p)
    add_figure_options(p)
    p.set_defaults(func=cmd_falsify)


def cmd_falsify(args) -> int:
    base = resolve_scenario(args, scheme=args.scheme)
    doc = api.falsify(base, out=args.out, require=args.require, space=args.space, budget=args.budget,
                      methods=args.method or ["cma"], seeds=args.seeds, seed=args.search_seed,
                      overrides=args.overrides, within_assumptions=args.within_assumptions, workers=args.workers,
                      scheduler=args.scheduler, connect_timeout_s=args.connect_timeout, progress=not args.quiet,
                      log=lambda text: print(text, file=sys.stderr), **figure_options(args))
    print(format_results(doc))
    print(f"\nreport: {args.out / 'falsify.md'}, {args.out / 'falsify.html'}, {args.out / 'falsify.json'}")
    return 1 if any(s["errors"] for s in doc["searches"]) else 0


def format_results(doc: dict) -> str:
    """What `falsify` prints: the outcome, the summary per method and the rerun command."""
    from mjtestbed.studies.falsify import outcome_lines

    lines = [line.replace("**", "").replace("`", "") for line in outcome_lines(doc)]
    for m, v in doc["summary"].items():
        med = v["median_simulations_to_falsify"]
        lines.append(f"  {m:<7} falsified {v['falsified']}/{v['searches']} search(es)"
                     + (f", median {med:g} simulations to falsify" if med is not None else ""))
    if doc["rerun"]:
        lines.append(f"rerun: {doc['rerun']}")
    return "\n".join(lines)

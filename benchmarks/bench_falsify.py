"""Falsification benchmark: for each vehicle's main claim (its record's Claim) searched within the paper's
assumptions, and each method, the falsification rate and the median number of simulations to the first
falsification over K search seeds (ARCH-COMP's measure); then, per vehicle, the per-simulation overhead of the
search against the closed loop's own time, all from one run.

    PYTHONPATH=. python benchmarks/bench_falsify.py [--budget 48] [--seeds 3] [--workers 2] [--overhead-sims 32]

Overhead is measured on a random search of --overhead-sims simulations in this process (no worker processes, so
that wall time is the loops' and the search's alone): per simulation, the loop (RunResult.wall_time_s), the run's
own set-up (scenario, requirements and case, and simulate's work outside the loop: what any `mjtestbed run` of the
sample pays), and what falsify adds: judging the one requirement, and the search itself (asking, telling,
dispatching, the journal). The last two, as a fraction of the loop, are the overhead the design bounds (10 %).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from mjtestbed import api
from mjtestbed.experiments.registry import get_scenario, vehicles
from mjtestbed.studies.falsify import METHODS, get_field


def _quiet(*_):
    pass


def medians(claim, budget: int, seeds: int, workers: int, tmp: Path) -> dict:
    """{method: summary} of every method with `seeds` search seeds on the claim's assumed space."""
    doc = api.falsify(get_scenario(claim.scenario), out=tmp / f"{claim.scenario}-search", require=claim.requirement,
                      budget=budget, methods=list(METHODS), seeds=seeds, within_assumptions=True, workers=workers,
                      reports=False, log=_quiet)
    return doc["summary"]


def overhead(claim, sims: int, tmp: Path) -> dict:
    """Per-simulation times (s) and fractions of the loop of a random search in this process."""
    out = tmp / f"{claim.scenario}-overhead"
    scn = get_scenario(claim.scenario)
    api.falsify(scn, out=out / "warm", require=claim.requirement, budget=1, methods=["random"], workers=1,
                within_assumptions=True, reports=False, log=_quiet)           # imports and kernels loaded once
    # samples that do not fail, so that the search runs its whole budget: the scenario's own value of the first
    # assumed path, in a box a millionth of the assumed range wide (a box of zero width is refused)
    a = claim.assumptions[0]
    v = get_field(scn, a.path)
    space = [f"{a.path}={v!r}:{v + 1e-6 * (a.hi - a.lo)!r}"]
    doc = api.falsify(scn, out=out / "run", require=claim.requirement, budget=sims, methods=["random"], workers=1,
                      space=space, reports=False, log=_quiet)
    t = json.loads((out / "run" / "timing.json").read_text())
    n, loop = t["simulations"], t["loop_s"]
    run_own = t["execute_s"] - t["judge_s"] - t["loop_s"]                  # set-up and simulate's own prologue
    search = t["wall_time_s"] - t["execute_s"]
    return {"n": n, "falsified_early": doc["falsified"], "loop_s": loop / n, "setup_s": run_own / n,
            "judge_s": t["judge_s"] / n, "search_s": search / n,
            "overhead": (t["judge_s"] + search) / loop, "setup_ratio": run_own / loop}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget", type=int, default=48)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--overhead-sims", type=int, default=32)
    args = p.parse_args()
    claims = [(v.name, v.claim) for v in vehicles() if v.claim is not None]
    t0 = time.perf_counter()
    print(f"falsify benchmark: each vehicle's main claim within its paper's assumptions; budget {args.budget} per "
          f"search, {args.seeds} search seed(s) per method, {args.workers} local worker(s)\n")
    print(f"{'vehicle':<10} {'requirement':<34} {'method':<7} {'falsified':>9} {'median sims to falsify':>23}")
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, claim in claims:
            summ = medians(claim, args.budget, args.seeds, args.workers, Path(tmp))
            for m, s in summ.items():
                med = "-" if s["median_simulations_to_falsify"] is None else f"{s['median_simulations_to_falsify']:g}"
                print(f"{name:<10} {claim.requirement:<34} {m:<7} {s['falsified']:>4}/{s['searches']:<4} {med:>23}")
            sys.stdout.flush()
            rows[name] = overhead(claim, args.overhead_sims, Path(tmp))
    print(f"\nper-simulation overhead ({args.overhead_sims} simulations of a random search in this process; ms per "
          "simulation; fractions of the loop's own time)")
    print(f"{'vehicle':<10} {'loop':>8} {'run set-up':>11} {'judge':>8} {'search':>8} {'falsify overhead':>17} "
          f"{'set-up/loop':>12}")
    for name, r in rows.items():
        print(f"{name:<10} {1e3 * r['loop_s']:>8.2f} {1e3 * r['setup_s']:>11.2f} {1e3 * r['judge_s']:>8.2f} "
              f"{1e3 * r['search_s']:>8.2f} {100 * r['overhead']:>16.1f}% {100 * r['setup_ratio']:>11.1f}%"
              + ("  (falsified early: fewer simulations)" if r["falsified_early"] else ""))
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

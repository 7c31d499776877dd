"""Cold kernel compilation per vehicle: one `mjtestbed run SCENARIO --quiet` process with a fresh, empty kernel
cache against the same process with the cache filled, for a baseline commit and for this tree in the same run.

    .venv/bin/python benchmarks/bench_compile.py [--baseline 59341a5] [--rounds 3] [--scenarios a,b] [--duration 0.2]

The baseline is exported with `git archive` (bench_world.export). Each round runs, per scenario, the baseline's
processes then this tree's: cold (NUMBA_CACHE_DIR a new empty directory), then warm (the same directory again). The
compile share of a process is cold - warm, in CPU seconds of the process (less sensitive than wall time to other
work on a shared machine; wall beside it); the run is --duration simulated seconds, so simulation is negligible.
Each child also counts, through numba's "numba:compile" events, the seconds spent compiling, the kernels of the
package it compiled and their signatures (the sum of len(dispatcher.signatures)), and the kernels numba compiled
for itself (its own overloads, e.g. error messages). Medians over the rounds; ratios are this / baseline.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_world import ROOT, export

DEFAULTS = ("quadrotor-tuned", "uuv-s1", "fahv-nominal", "nsv-nominal")

CHILD = r"""
import atexit, json, sys, time
from numba.core import event
seen, depth, spent, stats = {}, [0], [0.0], sys.argv[1]
class Counter(event.Listener):
    def on_start(self, ev):
        if depth[0] == 0:
            self.t0 = time.perf_counter()
        depth[0] += 1
    def on_end(self, ev):
        depth[0] -= 1
        if depth[0] == 0:
            spent[0] += time.perf_counter() - self.t0
        disp = ev.data["dispatcher"]
        seen[id(disp)] = disp
event.register("numba:compile", Counter())
@atexit.register
def _report():
    ours = [d for d in seen.values() if getattr(d.py_func, "__module__", "").startswith("mjtestbed.")]
    with open(stats, "w") as f:
        json.dump({"compile_s": spent[0], "kernels": len(ours), "signatures": sum(len(d.signatures) for d in ours),
                   "numba_own": len(seen) - len(ours)}, f)
sys.argv = ["mjtestbed"] + sys.argv[2:]
from mjtestbed.cli import console
console()
"""


def child(tree: Path, scenario: str, duration: float, cache: str, tmp: str) -> dict:
    """One `run` process of tree: {wall, cpu, compile_s, kernels, signatures, numba_own}."""
    stats = os.path.join(tmp, "child.json")
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=cache, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    argv = [sys.executable, "-c", CHILD, stats, "run", scenario, "--quiet", "--force", "--duration", str(duration),
            "--out", os.path.join(tmp, "run")]
    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    res = subprocess.run(argv, env=env, cwd=str(tree), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall, r1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode not in (0, 1):                   # 1: a requirement failed on the short run, not an error here
        sys.exit(f"{tree}: run {scenario} exited {res.returncode}:\n{res.stderr[-3000:]}")
    out = json.loads(Path(stats).read_text())
    out.update(wall=wall, cpu=(r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", default="59341a5", help="git ref of the baseline (default: 59341a5)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--scenarios", default=",".join(DEFAULTS))
    ap.add_argument("--duration", type=float, default=0.2, help="simulated seconds per run")
    args = ap.parse_args()
    names = args.scenarios.split(",")
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": export(args.baseline, Path(tmp)), "this": ROOT}
        runs = {(t, s): [] for t in trees for s in names}
        for rnd in range(args.rounds):
            for s in names:
                for t, tree in trees.items():
                    with tempfile.TemporaryDirectory(dir=tmp) as work:
                        cache = os.path.join(work, "cache")
                        cold = child(tree, s, args.duration, cache, work)
                        warm = child(tree, s, args.duration, cache, work)
                    runs[t, s].append((cold, warm))
                    print(f"round {rnd + 1} {s:16s} {t:8s} cold {cold['cpu']:6.2f} s CPU ({cold['wall']:6.2f} wall), "
                          f"warm {warm['cpu']:5.2f} s CPU", file=sys.stderr, flush=True)

    def med(t, s, f):
        return statistics.median(f(c, w) for c, w in runs[t, s])

    print(f"cold compile per `run` process (cold - warm, CPU s; median of {args.rounds} rounds; baseline "
          f"{args.baseline}); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'scenario':16s} {'baseline s':>10s} {'now s':>7s} {'ratio':>6s}  {'wall: base':>10s} {'now':>6s} "
          f"{'ratio':>6s}  {'in numba:compile: base':>22s} {'now':>6s}  {'kernels/signatures: base':>24s} {'now':>8s}  rounds")
    for s in names:
        cb, cn = (med(t, s, lambda c, w: c["cpu"] - w["cpu"]) for t in trees)
        wb, wn = (med(t, s, lambda c, w: c["wall"] - w["wall"]) for t in trees)
        eb, en = (med(t, s, lambda c, w: c["compile_s"]) for t in trees)
        ks = {t: "{kernels}/{signatures} (+{numba_own})".format(**runs[t, s][-1][0]) for t in trees}
        per_round = [(cn_[0]["cpu"] - cn_[1]["cpu"]) / (cb_[0]["cpu"] - cb_[1]["cpu"])
                     for cb_, cn_ in zip(runs["baseline", s], runs["this", s])]
        print(f"{s:16s} {cb:10.2f} {cn:7.2f} {cn / cb:6.2f}  {wb:10.2f} {wn:6.2f} {wn / wb:6.2f}  {eb:22.2f} {en:6.2f}  "
              f"{ks['baseline']:>24s} {ks['this']:>8s}  {min(per_round):.2f}-{max(per_round):.2f}")
    print("kernels/signatures: the package's kernels compiled by the cold process and their signatures "
          "(+ numba's own overloads); last column: the CPU ratio's range over the rounds (each round's pair of "
          "processes ran back to back)")


if __name__ == "__main__":
    main()

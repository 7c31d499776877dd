"""Cost of the world and sensor models when they are off: each scenario's compiled closed loop in this tree against
the same loop in a baseline commit without the new code path (default `main`), measured in the same run.

    .venv/bin/python benchmarks/bench_world.py [--baseline main] [--rounds 5] [--duration 20] [--scenarios a,b]

The baseline is exported with `git archive` into a temporary directory. Each round runs one child process per tree
(baseline first, then this one, alternating), each timing runner.simulate of every scenario after an untimed
warm-up run (compiled kernels loaded); the fastest round's per-tick wall and CPU times (the child's process time,
less sensitive to a loaded machine) and their ratios (this / baseline) are printed with whether the two trees give
bit-identical trajectories. On a shared machine compare the ratios, not the absolutes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULTS = ("quadrotor-tuned", "uuv-s1", "uuv-s1:fossen", "fahv-nominal-tuned", "nsv-nominal")

CHILD = r"""
import hashlib, json, sys, time
from dataclasses import replace
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
out = {}
for item in sys.argv[2].split(","):
    name, _, plant = item.partition(":")
    scn = get_scenario(name)
    scn = replace(scn, plant=plant or scn.plant)
    simulate(replace(scn, duration=min(scn.duration, 50 * scn.dt)))           # loads the compiled kernels
    scn = replace(scn, duration=float(sys.argv[1]))
    t0, c0 = time.perf_counter(), time.process_time()
    r = simulate(scn)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    x = r.timeseries["x"]
    out[item] = (1e6 * wall / x.shape[0], 1e6 * cpu / x.shape[0], r.status, hashlib.sha256(x.tobytes()).hexdigest())
print(json.dumps(out))
"""


def export(ref: str, into: Path) -> Path:
    """The tree of git ref `ref` of this repository, extracted under into; its root."""
    archive = into / "tree.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(archive), ref], check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(into / "tree", filter="data")
    return into / "tree"


def child(tree: Path, duration: float, items: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    res = subprocess.run([sys.executable, "-c", CHILD, str(duration), items], env=env, cwd=str(tree), check=True,
                         capture_output=True, text=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", default="main", help="git ref without the new code path (default: main)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    ap.add_argument("--scenarios", default=",".join(DEFAULTS), help="NAME or NAME:PLANT, comma separated")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": export(args.baseline, Path(tmp)), "this": ROOT}
        for name, tree in trees.items():                  # first runs compile and cache each tree's kernels
            child(tree, 0.1, args.scenarios)
        times = {k: {s: [] for s in args.scenarios.split(",")} for k in trees}
        digest = {}
        for _ in range(args.rounds):
            for name, tree in trees.items():
                for s, (wall, cpu, status, sha) in child(tree, args.duration, args.scenarios).items():
                    times[name][s].append((wall, cpu))
                    digest[name, s] = (status, sha)
    print(f"{'scenario':<22} {'us/tick wall: baseline':>23} {'this':>8} {'ratio':>6}   {'CPU: baseline':>14} "
          f"{'this':>8} {'ratio':>6}  bit-identical")
    for s in args.scenarios.split(","):
        (bw, bc), (tw, tc) = (tuple(min(v[i] for v in times[k][s]) for i in (0, 1)) for k in ("baseline", "this"))
        same = "yes" if digest["baseline", s] == digest["this", s] else "NO"
        print(f"{s:<22} {bw:>23.2f} {tw:>8.2f} {tw / bw:>6.3f}   {bc:>14.2f} {tc:>8.2f} {tc / bc:>6.3f}  {same} "
              f"({digest['this', s][0]})")
    print(f"(fastest of {args.rounds} rounds, {args.duration} s each; load average {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()

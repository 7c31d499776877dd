"""Whole-process cost of `mjtestbed run SCENARIO --quiet` (simulation, metrics, files and plots), cold and warm.

    .venv/bin/python benchmarks/bench_process.py [--scenarios quadrotor-tuned,uuv-s1] [--rounds 3]

Cold: a fresh, empty kernel cache (NUMBA_CACHE_DIR in a temporary directory), so the process compiles every kernel
it uses. Warm: the same cache again, now filled. Beside them, in the same rounds, the floor of any such process:
Python importing the command line (`import mjtestbed.cli`). Each row gives the median wall time of --rounds warm
processes and the loop's own time and plot time as the run reports them (metrics.json, manifest.json).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _process(argv: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="quadrotor-tuned")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    exe = [sys.executable, "-m", "mjtestbed.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(tmp, "cache"), MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
        print(f"whole process, median of {args.rounds} warm rounds; load average {os.getloadavg()[0]:.1f} on "
              f"{os.cpu_count()} cores")
        print(f"{'process':34s} {'cold s':>8s} {'warm s':>8s} {'loop s':>8s} {'RTF':>7s}")
        imports = [_process([sys.executable, "-c", "import mjtestbed.cli"], env) for _ in range(args.rounds)]
        print(f"{'import mjtestbed.cli (floor)':34s} {'':8s} {statistics.median(imports):8.2f}")
        for name in args.scenarios.split(","):
            out = Path(tmp) / name
            argv = exe + ["run", name, "--quiet", "--force", "--out", str(out)]
            cold = _process(argv, env)
            warm = [_process(argv, env) for _ in range(args.rounds)]
            metrics = json.loads((out / "metrics.json").read_text())
            print(f"{'run ' + name:34s} {cold:8.2f} {statistics.median(warm):8.2f} {metrics['wall_time_s']:8.2f} "
                  f"{metrics['real_time_factor']:7.1f}")


if __name__ == "__main__":
    main()

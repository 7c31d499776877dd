"""timeseries.npz size, write and read time, and the largest change of any value, for results.write_timeseries
with storage "compact" and "exact" against np.savez of the recorded arrays as they are, on one run in the same
process; then the size of the whole run directory that `mjtestbed run` writes for it (figures included).

    python benchmarks/bench_timeseries.py [--scenario quadrotor-tuned] [--duration S (default: the scenario's)]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.results import load_timeseries, write_timeseries
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides
from mjtestbed.studies.execute import run_to_directory


def _worst_share(recorded: dict, back: dict) -> float:
    """The largest |stored - recorded| over every finite value, as a share of its column's range (0 for exact)."""
    worst = 0.0
    for k, v in recorded.items():
        a = np.asarray(v, dtype=float).reshape(len(v), -1)
        b = np.asarray(back[k], dtype=float).reshape(a.shape)
        fin = np.isfinite(a)
        for j in range(a.shape[1]):
            col = a[fin[:, j], j]
            if col.size and col.max() > col.min():
                worst = max(worst, np.max(np.abs(b[fin[:, j], j] - col)) / (col.max() - col.min()))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="quadrotor-tuned")
    ap.add_argument("--duration", type=float)
    args = ap.parse_args()
    scn = get_scenario(args.scenario)
    if args.duration is not None:
        scn = apply_overrides(scn, [f"duration={args.duration}"])
    result = simulate(scn)
    ts = result.timeseries
    writers = {
        "np.savez (baseline)": lambda p: np.savez(p, **ts),
        "write_timeseries exact": lambda p: write_timeseries(p, result, storage="exact"),
        "write_timeseries compact": lambda p: write_timeseries(p, result),
    }
    print(f"{scn.name}, {scn.duration:g} s, {len(ts['t'])} ticks, {len(ts)} arrays")
    with tempfile.TemporaryDirectory() as d:
        base = None
        for name, write in writers.items():
            path = Path(d) / "timeseries.npz"
            t0 = time.perf_counter()
            write(path)
            wall = time.perf_counter() - t0
            size = os.path.getsize(path)
            base = base or size
            t0 = time.perf_counter()
            back = load_timeseries(path)[0] if name.startswith("write") else dict(np.load(path))
            read = time.perf_counter() - t0
            print(f"{name:26s} {size / 1e6:7.2f} MB  x{size / base:.2f}  write {wall:.2f} s  read {read:.2f} s  "
                  f"largest change {_worst_share(ts, back):.1e} of its column's range")
        run_to_directory(scn, Path(d) / "run")
        files = sorted((Path(d) / "run").iterdir(), key=lambda p: -p.stat().st_size)
        total = sum(p.stat().st_size for p in files)
        print(f"run directory: {total / 1e6:.2f} MB in {len(files)} files; largest: "
              + ", ".join(f"{p.name} {p.stat().st_size / 1e6:.2f} MB" for p in files[:4]))


if __name__ == "__main__":
    main()

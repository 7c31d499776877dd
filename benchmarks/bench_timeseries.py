"""timeseries.npz size and write time: results.write_timeseries, stored and deflated, against np.savez and
np.savez_compressed of the recorded arrays as they are, on one run measured in the same process; per tick and
projected to 40 000 ticks (a 40 s quadrotor run).

    python benchmarks/bench_timeseries.py [--scenario quadrotor-tuned] [--duration 10]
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="quadrotor-tuned")
    ap.add_argument("--duration", type=float, default=10.0)
    args = ap.parse_args()
    result = simulate(apply_overrides(get_scenario(args.scenario), [f"duration={args.duration}"]))
    ts = result.timeseries
    n = len(ts["t"])
    writers = {
        "np.savez (baseline)": lambda p: np.savez(p, **ts),
        "np.savez_compressed": lambda p: np.savez_compressed(p, **ts),
        "write_timeseries": lambda p: write_timeseries(p, result),
        "write_timeseries compress": lambda p: write_timeseries(p, result, compress=True),
    }
    with tempfile.TemporaryDirectory() as d:
        base = None
        for name, write in writers.items():
            path = Path(d) / "timeseries.npz"
            t0 = time.perf_counter()
            write(path)
            wall = time.perf_counter() - t0
            size = os.path.getsize(path)
            base = base or size
            if name.startswith("write_timeseries"):
                back, _ = load_timeseries(path)
                assert all(back[k].tobytes() == np.asarray(v).tobytes() for k, v in ts.items()), name
            print(f"{name:28s} {size / 1e6:7.2f} MB  x{size / base:.2f}  {size / n:7.1f} B/tick "
                  f"(40 000 ticks: {size / n * 40_000 / 1e6:6.2f} MB)  write {wall:.2f} s")


if __name__ == "__main__":
    main()

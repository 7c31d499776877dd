"""NSV benchmark: real-time factors of the closed loop against the bare plant integration, measured in one run.

    .venv/bin/python benchmarks/bench_nsv.py [--repeat 3] [--duration 30]

Baseline: NSVPlant.step at the trim input, dt = 0.01 s (one RK4 step of the K05 aerodynamics per tick), no scheme.
Closed loop: mjtestbed.experiments.runner.simulate on nsv-nominal (and nsv-perturbed-tuned) for both schemes.
Real-time factor = simulated seconds / wall seconds (best of --repeat); single process, single thread.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from mjtestbed.experiments.registry import get_scenario  # noqa: E402
from mjtestbed.experiments.runner import simulate  # noqa: E402
from mjtestbed.models.nsv import NSVModel, NSVParams, NSVPlant  # noqa: E402


def bare_plant(duration: float, dt: float) -> float:
    par = NSVParams()
    alpha, delta = NSVModel(par).trim()
    plant = NSVPlant(par)
    plant.reset(np.array([alpha, 0, 0, 0, 0, 0]))
    u = np.array([delta, delta, 0.0])
    n = int(round(duration / dt))
    t0 = time.perf_counter()
    for _ in range(n):
        plant.step(u, dt)
    return duration / (time.perf_counter() - t0)


def closed_loop(name: str, scheme: str, duration: float) -> tuple[float, str]:
    scn = replace(get_scenario(name), scheme=scheme, duration=duration)
    res = simulate(scn)
    return res.simulated_s / res.wall_time_s, res.status


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    dt = get_scenario("nsv-nominal").dt
    base = max(bare_plant(args.duration, dt) for _ in range(args.repeat))
    print(f"NSV benchmark ({args.duration:g} s simulated, dt = {dt} s, best of {args.repeat})")
    print(f"{'case':42s} {'RTF':>9s} {'vs bare plant':>14s}")
    print(f"{'bare plant integration (baseline)':42s} {base:9.1f} {1.0:14.2f}")
    for name in ("nsv-nominal", "nsv-perturbed-tuned"):
        for scheme in ("fuzzy-ado-tsm", "tsm"):
            runs = [closed_loop(name, scheme, args.duration) for _ in range(args.repeat)]
            rtf = max(r for r, _ in runs)
            status = runs[0][1]
            print(f"{name + ' / ' + scheme:42s} {rtf:9.1f} {rtf / base:14.2f}   ({status})")
    print("aim: closed-loop RTF >= 100")


if __name__ == "__main__":
    main()

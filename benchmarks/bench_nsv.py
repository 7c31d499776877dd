"""NSV benchmark: real-time factors of the closed loop against the bare plant integration, measured in one run.

    .venv/bin/python benchmarks/bench_nsv.py [--repeat 3] [--duration 30]

Baseline: NSVPlant.step at the trim input, dt = 0.01 s (one RK4 step of the K05 aerodynamics per tick), no scheme.
Closed loop: mjtestbed.experiments.runner.simulate on nsv-nominal (and nsv-perturbed-tuned) for both schemes.
Real-time factor = simulated seconds / seconds used, best of --repeat, single process, single thread. Two clocks:
CPU time of this process (time.process_time: robust when other jobs share the cores) and wall time
(time.perf_counter). The load average is printed: on a shared machine the wall figures are lower bounds.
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


def bare_plant(duration: float, dt: float) -> tuple[float, float]:
    """(CPU RTF, wall RTF) of the plant alone at the trim input."""
    par = NSVParams()
    alpha, delta = NSVModel(par).trim()
    plant = NSVPlant(par)
    plant.reset(np.array([alpha, 0, 0, 0, 0, 0]))
    u = np.array([delta, delta, 0.0])
    n = int(round(duration / dt))
    c0, t0 = time.process_time(), time.perf_counter()
    for _ in range(n):
        plant.step(u, dt)
    return duration / (time.process_time() - c0), duration / (time.perf_counter() - t0)


def closed_loop(name: str, scheme: str, duration: float) -> tuple[float, float, str]:
    """(CPU RTF, wall RTF, status) of the runner's closed loop (scenario built outside the timing)."""
    from mjtestbed.experiments.registry import build_case

    scn = replace(get_scenario(name), scheme=scheme, duration=duration)
    case = build_case(scn)
    c0 = time.process_time()
    res = simulate(scn, case=case)
    cpu = time.process_time() - c0
    return res.simulated_s / cpu, res.simulated_s / res.wall_time_s, res.status


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    dt = get_scenario("nsv-nominal").dt
    runs = [bare_plant(args.duration, dt) for _ in range(args.repeat)]
    base_cpu, base_wall = max(r[0] for r in runs), max(r[1] for r in runs)
    print(f"NSV benchmark ({args.duration:g} s simulated, dt = {dt} s, best of {args.repeat}; "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores)")
    print(f"{'case':42s} {'RTF cpu':>9s} {'RTF wall':>9s} {'cpu ratio to bare plant':>24s}")
    print(f"{'bare plant integration (baseline)':42s} {base_cpu:9.1f} {base_wall:9.1f} {1.0:24.2f}")
    for name in ("nsv-nominal", "nsv-perturbed-tuned"):
        for scheme in ("fuzzy-ado-tsm", "tsm"):
            res = [closed_loop(name, scheme, args.duration) for _ in range(args.repeat)]
            cpu, wall = max(r[0] for r in res), max(r[1] for r in res)
            print(f"{name + ' / ' + scheme:42s} {cpu:9.1f} {wall:9.1f} {cpu / base_cpu:24.2f}   ({res[0][2]})")
    print("aim: closed-loop RTF >= 100 (one core)")


if __name__ == "__main__":
    main()

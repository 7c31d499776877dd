"""Quadrotor speed: real-time factor of the `quadrotor-tuned` scenario on each plant, and the closed loop's wall time
against a bare mj_step loop over the same physics steps, measured in the same run.

    python benchmarks/bench_quadrotor.py [--duration 40]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import mujoco

from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.models.quadrotor import QuadrotorParams, load_quadrotor_model


def bare_mj_step(n_steps: int) -> float:
    """Wall time of n_steps single mj_step calls with constant hover thrust (the physics alone)."""
    model = load_quadrotor_model(QuadrotorParams())
    data = mujoco.MjData(model)
    data.qpos[2] = 1.0
    data.ctrl[:] = 2.0 * 9.8 / 4
    t0 = time.perf_counter()
    for _ in range(n_steps):
        mujoco.mj_step(model, data)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=40.0)
    args = ap.parse_args()
    base = dataclasses.replace(get_scenario("quadrotor-tuned"), duration=args.duration)
    n_steps = int(round(args.duration / base.plant_params.timestep))
    bare = bare_mj_step(n_steps)
    print(f"bare mj_step x {n_steps}: {bare:.3f} s ({args.duration / bare:.0f}x real time)")
    print(f"{'plant':<10}{'wall s':>9}{'real-time factor':>18}{'loop / bare mj_step':>22}")
    for plant in ("mujoco", "analytic"):
        res = simulate(dataclasses.replace(base, plant=plant))
        assert res.status == "ok", res.reason
        print(f"{plant:<10}{res.wall_time_s:>9.3f}{args.duration / res.wall_time_s:>18.1f}"
              f"{res.wall_time_s / bare:>22.1f}")


if __name__ == "__main__":
    main()

"""Cost of the wind: each plant's compiled tick with the wind on against the same tick with it off (its wind input
with 0 rows), measured in the same run. One core, no GPU. (The loops with the wind and the other world models off
against the code before them: benchmarks/bench_world.py, which runs a baseline commit beside this tree.)

    python benchmarks/bench_wind.py [--ticks 20000] [--repeat 5]

Each timing is the best of --repeat rounds (variants interleaved) of --ticks ticks inside one compiled driver (so no
Python call overhead enters), every tick from the same state (the analytic plants' trim or hover; the MuJoCo
plant flies on from hover).
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from mjtestbed.models import fahv_kernels as fk
from mjtestbed.models import nsv_kernels as nk
from mjtestbed.models import quadrotor_kernels as qk
from mjtestbed.models.fahv import FahvPlant, trim
from mjtestbed.models.nsv import NSVPlant
from mjtestbed.models.quadrotor import QuadrotorAnalytic, QuadrotorMujoco

# --- drivers: n ticks of each variant ---


@numba.njit
def drive_quad(n, kind, P, lim, M, Minv, x, u, d, dt, nsub, work, wind, wk, A):
    x0 = x.copy()
    for _ in range(n):
        x[:] = x0
        wk[0] = 0
        qk.rk4_plant_step(kind, P, lim, M, Minv, x, u, d, dt, nsub, work, wind, wk, A)


@numba.njit
def drive_mujoco(n, mptr, dptr, nsub, qpos, qvel, ctrl, qfrc, d, m_i, wind, wk, A, work):
    for _ in range(n):
        qk.mujoco_steps(mptr, dptr, nsub, qpos, qvel, ctrl, qfrc, d, m_i, wind, wk, A, work)


@numba.njit
def drive_fahv(n, P, x, u, dt, nsub, work, wind, wk):
    x0 = x.copy()
    for _ in range(n):
        x[:] = x0
        wk[0] = 0
        if wind.shape[0]:
            fk.rk4_tick_wind(P, x, u, dt, nsub, work, wind, wk)
        else:
            fk.rk4_tick(P, x, u, dt, nsub, work)


@numba.njit
def drive_nsv(n, x, u, dist, dt, nsub, P, BIG, cnt, pre, work, wind, wk):
    x0 = x.copy()
    for _ in range(n):
        x[:] = x0
        wk[0] = 0
        if wind.shape[0]:
            nk.rk4_tick_wind(x, u, dist, 0.0, dt, nsub, P, BIG, cnt, pre, work, wind, wk)
        else:
            nk.rk4_tick(x, u, dist, 0.0, dt, nsub, P, BIG, cnt, pre, work)


def interleaved(run, repeat: int) -> dict[str, float]:
    """{variant: best wall time (s)} over repeat rounds of off and on in turn, and 'on/off': the median over rounds
    of each round's ratio (the machine is shared: interleaving puts a slow spell into both sides of a round's
    ratio, the median drops the disturbed rounds)."""
    times = {v: [] for v in ("off", "on")}
    for v in times:
        run(v)                              # compile
    for _ in range(repeat):
        for v in times:
            t0 = time.perf_counter()
            run(v)
            times[v].append(time.perf_counter() - t0)
    out = {v: min(t) for v, t in times.items()}
    out["on/off"] = float(np.median(np.array(times["on"]) / np.array(times["off"])))
    return out


def cases(ticks: int):
    """{name: run(variant)}: ticks of one plant's tick, variant 'off' or 'on'."""
    out = {}
    hover = np.array([19.6, 0.0, 0.0, 0.0])
    d6 = np.zeros(6)
    for name, cls in (("quadrotor analytic", QuadrotorAnalytic), ("quadrotor mujoco", QuadrotorMujoco)):
        plant = cls()
        on = np.tile([3.0, 1.0, 0.0], (ticks * 10 + 1, 1))      # enough rows for the MuJoCo plant's ticks

        def run(variant, plant=plant, on=on):
            plant.set_wind(on if variant == "on" else None)
            plant.reset()
            if isinstance(plant, QuadrotorMujoco):
                d = plant.data
                d.ctrl[:] = hover / 4
                a = plant.kernel_args
                drive_mujoco(ticks, a[7], a[8], 10, d.qpos, d.qvel, d.ctrl, d.qfrc_applied, d6, plant._m_i,
                             a[13], a[14], a[15], plant._work)
            else:
                kind, P, lim, M, Minv, x, work, wind, wk, A = plant.kernel_args
                drive_quad(ticks, kind, P, lim, M, Minv, x, hover, d6, 0.01, 10, work, wind, wk, A)
        out[name] = run
    fahv = FahvPlant()
    tr = trim(7846.4, 85000.0, fahv.params)
    n_f = fahv.substeps(0.01)
    on_f = np.tile([5.0, 0.0, -5.0], (n_f + 1, 1))

    def run_fahv(variant):
        fahv.set_wind(on_f if variant == "on" else None)
        fahv.reset(tr.x)
        x, P, work, _, wind, wk = fahv.kernel_args
        drive_fahv(ticks, P, x, np.asarray(tr.u, dtype=float), 0.01, n_f, work, wind, wk)
    out["fahv"] = run_fahv
    nsv = NSVPlant()
    on_n = np.tile([0.0, 5.0, -5.0], (2, 1))

    def run_nsv(variant):
        nsv.set_wind(on_n if variant == "on" else None)
        nsv.reset()
        x, P, BIG, cnt, pre, work, _, wind, wk = nsv.kernel_args
        drive_nsv(ticks, x, np.zeros(3), np.zeros(3), 0.01, 1, P, BIG, cnt, pre, work, wind, wk)
    out["nsv"] = run_nsv
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ticks", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    print(f"{'plant tick':<20} {'off ms':>10} {'on ms':>10} {'on/off':>7} {'median':>7}")
    for name, run in cases(a.ticks).items():
        t = interleaved(run, a.repeat)
        print(f"{name:<20} {t['off'] * 1e3:10.2f} {t['on'] * 1e3:10.2f} {t['on'] / t['off']:7.2f} {t['on/off']:7.2f}")


if __name__ == "__main__":
    main()

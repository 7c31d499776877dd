"""Cost of the wind models: each plant's compiled tick with the wind off (its wind input with 0 rows) against the
tick as it was before the wind input existed (copied here as the baseline), measured in the same run, and the
tick with wind on. One core, no GPU.

    python benchmarks/bench_wind.py [--ticks 20000] [--repeat 5]

Each timing is the best of --repeat rounds (variants interleaved) of --ticks ticks inside one compiled driver (so no
Python call overhead enters), every tick from the same state (the analytic plants' trim or hover; the MuJoCo
plant flies on from hover); a ratio off/before within 1.05 keeps the compiled loops within 5 % of their speed.
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np

from mjtestbed.models import fahv_kernels as fk
from mjtestbed.models import nsv_kernels as nk
from mjtestbed.models import quadrotor_kernels as qk
from mjtestbed.models.fahv import FahvPlant, trim
from mjtestbed.models.mujoco_kernels import mj_step
from mjtestbed.models.nsv import NSVPlant
from mjtestbed.models.quadrotor import QuadrotorAnalytic, QuadrotorMujoco

# --- the ticks before the wind input (baselines) ---


@numba.njit
def quad_rk4_before(kind, P, lim, M, Minv, x, u, d, dt, n, work):
    if kind == qk.COUPLED and lim[0] != 0.0:
        lu = work[64:68]
        qk.limited(u, M, Minv, lim, work[60:64], lu)
        qk.rk4_tick(kind, P, x, lu, d, dt, n, work)
    else:
        qk.rk4_tick(kind, P, x, u, d, dt, n, work)


@numba.njit
def fahv_rhs_before(P, x, phi, de, f, out):
    V, h, gam, alpha, q = x[0], x[1], x[2], x[3], x[4]
    fk.forces(P, V, h, alpha, phi, de, x[5], x[7], x[9], f)
    L, D, T, M = f[1], f[2], f[3], f[4]
    m, g = P[fk.MASS], P[fk.G]
    sg, cg = math.sin(gam), math.cos(gam)
    sa, ca = math.sin(alpha), math.cos(alpha)
    gdot = (L + T * sa) / (m * V) - g * cg / V
    out[0] = (T * ca - D) / m - g * sg
    out[1] = V * sg
    out[2] = gdot
    out[3] = q - gdot
    out[4] = M / P[fk.IYY]
    flex = P[fk.FLEX] != 0.0
    for i in range(3):
        e, ed = x[5 + 2 * i], x[6 + 2 * i]
        out[5 + 2 * i] = ed if flex else 0.0
        out[6 + 2 * i] = -P[fk.C2ZW + i] * ed - P[fk.W2 + i] * e + f[5 + i] if flex else 0.0
    out[11] = V * cg


@numba.njit
def fahv_before(P, x, u, dt, n_sub, work):
    phi, de = fk.saturate(P, u[0], u[1])
    k1, k2, k3, k4, xs, f = (work[0:12], work[12:24], work[24:36], work[36:48], work[48:60], work[60:68])
    h = dt / n_sub
    for _ in range(n_sub):
        if not (P[fk.HMIN] <= x[1] <= P[fk.HMAX]) or x[0] <= 0.0:
            break
        fahv_rhs_before(P, x, phi, de, f, k1)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k1[i]
        fahv_rhs_before(P, xs, phi, de, f, k2)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k2[i]
        fahv_rhs_before(P, xs, phi, de, f, k3)
        for i in range(12):
            xs[i] = x[i] + h * k3[i]
        fahv_rhs_before(P, xs, phi, de, f, k4)
        for i in range(12):
            x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    if not (P[fk.HMIN] <= x[1] <= P[fk.HMAX]):
        x[1] = math.nan


@numba.njit
def nsv_before(x, u, dist, t0, dt, n_sub, P, BIG, cnt, pre, work):
    d_deg = work[0:3]
    for i in range(3):
        d_deg[i] = u[i] / nk.DEG
    nk.prepare(BIG, d_deg, pre)
    k1, k2, k3, k4, xs, w = work[4:10], work[10:16], work[16:22], work[22:28], work[28:34], work[34:80]
    h = dt / n_sub
    for s in range(n_sub):
        t = t0 + s * h
        nk.derivative(t, x, pre, dist, P, cnt, w, k1)
        for i in range(6):
            xs[i] = x[i] + 0.5 * h * k1[i]
        nk.derivative(t + 0.5 * h, xs, pre, dist, P, cnt, w, k2)
        for i in range(6):
            xs[i] = x[i] + 0.5 * h * k2[i]
        nk.derivative(t + 0.5 * h, xs, pre, dist, P, cnt, w, k3)
        for i in range(6):
            xs[i] = x[i] + h * k3[i]
        nk.derivative(t + h, xs, pre, dist, P, cnt, w, k4)
        for i in range(6):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


# --- drivers: n ticks of each variant ---


@numba.njit
def drive_quad(n, new, kind, P, lim, M, Minv, x, u, d, dt, nsub, work, wind, wk, A):
    x0 = x.copy()
    for _ in range(n):
        x[:] = x0
        wk[0] = 0
        if new:
            qk.rk4_plant_step(kind, P, lim, M, Minv, x, u, d, dt, nsub, work, wind, wk, A)
        else:
            quad_rk4_before(kind, P, lim, M, Minv, x, u, d, dt, nsub, work)


@numba.njit
def drive_mujoco(n, new, mptr, dptr, nsub, qpos, qvel, ctrl, qfrc, d, m_i, wind, wk, A, work):
    for _ in range(n):
        if new:
            qk.mujoco_steps(mptr, dptr, nsub, qpos, qvel, ctrl, qfrc, d, m_i, wind, wk, A, work)
        else:
            for _ in range(nsub):
                mj_step(mptr, dptr)


@numba.njit
def drive_fahv(n, new, P, x, u, dt, nsub, work, wind, wk):
    x0 = x.copy()
    for _ in range(n):
        x[:] = x0
        wk[0] = 0
        if new and wind.shape[0]:
            fk.rk4_tick_wind(P, x, u, dt, nsub, work, wind, wk)
        elif new:
            fk.rk4_tick(P, x, u, dt, nsub, work)
        else:
            fahv_before(P, x, u, dt, nsub, work)


@numba.njit
def drive_nsv(n, new, x, u, dist, dt, nsub, P, BIG, cnt, pre, work, wind, wk):
    x0 = x.copy()
    for _ in range(n):
        x[:] = x0
        wk[0] = 0
        if new and wind.shape[0]:
            nk.rk4_tick_wind(x, u, dist, 0.0, dt, nsub, P, BIG, cnt, pre, work, wind, wk)
        elif new:
            nk.rk4_tick(x, u, dist, 0.0, dt, nsub, P, BIG, cnt, pre, work)
        else:
            nsv_before(x, u, dist, 0.0, dt, nsub, P, BIG, cnt, pre, work)


def interleaved(run, repeat: int) -> dict[str, float]:
    """{variant: best wall time (s)} over repeat rounds of before, off, on in turn, and 'off/before': the median
    over rounds of each round's ratio (the machine is shared: interleaving puts a slow spell into both sides of a
    round's ratio, the median drops the disturbed rounds)."""
    times = {v: [] for v in ("before", "off", "on")}
    for v in times:
        run(v)                              # compile
    for _ in range(repeat):
        for v in times:
            t0 = time.perf_counter()
            run(v)
            times[v].append(time.perf_counter() - t0)
    out = {v: min(t) for v, t in times.items()}
    out["off/before"] = float(np.median(np.array(times["off"]) / np.array(times["before"])))
    return out


def cases(ticks: int):
    """{name: run(variant)}: ticks of one plant's tick, variant 'before', 'off' or 'on'."""
    out = {}
    hover = np.array([19.6, 0.0, 0.0, 0.0])
    d6 = np.zeros(6)
    for name, cls in (("quadrotor analytic", QuadrotorAnalytic), ("quadrotor mujoco", QuadrotorMujoco)):
        plant = cls()
        on = np.tile([3.0, 1.0, 0.0], (ticks * 10 + 1, 1))      # enough rows for the MuJoCo plant's ticks

        def run(variant, plant=plant, on=on):
            plant.set_wind(on if variant == "on" else None)
            plant.reset()
            new = variant != "before"
            if isinstance(plant, QuadrotorMujoco):
                d = plant.data
                d.ctrl[:] = hover / 4
                a = plant.kernel_args
                drive_mujoco(ticks, new, a[7], a[8], 10, d.qpos, d.qvel, d.ctrl, d.qfrc_applied, d6, plant._m_i,
                             a[13], a[14], a[15], plant._work)
            else:
                kind, P, lim, M, Minv, x, work, wind, wk, A = plant.kernel_args
                drive_quad(ticks, new, kind, P, lim, M, Minv, x, hover, d6, 0.01, 10, work, wind, wk, A)
        out[name] = run
    fahv = FahvPlant()
    tr = trim(7846.4, 85000.0, fahv.params)
    n_f = fahv.substeps(0.01)
    on_f = np.tile([5.0, 0.0, -5.0], (n_f + 1, 1))

    def run_fahv(variant):
        fahv.set_wind(on_f if variant == "on" else None)
        fahv.reset(tr.x)
        x, P, work, _, wind, wk = fahv.kernel_args
        drive_fahv(ticks, variant != "before", P, x, np.asarray(tr.u, dtype=float), 0.01, n_f, work, wind, wk)
    out["fahv"] = run_fahv
    nsv = NSVPlant()
    on_n = np.tile([0.0, 5.0, -5.0], (2, 1))

    def run_nsv(variant):
        nsv.set_wind(on_n if variant == "on" else None)
        nsv.reset()
        x, P, BIG, cnt, pre, work, _, wind, wk = nsv.kernel_args
        drive_nsv(ticks, variant != "before", x, np.zeros(3), np.zeros(3), 0.01, 1, P, BIG, cnt, pre, work, wind, wk)
    out["nsv"] = run_nsv
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ticks", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    print(f"{'plant tick':<20} {'before ms':>10} {'off ms':>10} {'on ms':>10} {'off/before':>11} {'median':>7} "
          f"{'on/off':>7}")
    for name, run in cases(a.ticks).items():
        t = interleaved(run, a.repeat)
        before, off, on = t["before"], t["off"], t["on"]
        print(f"{name:<20} {before * 1e3:10.2f} {off * 1e3:10.2f} {on * 1e3:10.2f} {off / before:11.3f} "
              f"{t['off/before']:7.3f} {on / off:7.2f}")


if __name__ == "__main__":
    main()

"""Compiled FAHV closed loop (numba): the scenario's reference in closed form and the lean run loop.

The only implementation of the filtered steps of the reference (experiments/scenarios/fahv.py). `run_ticks` is the
runner's lean path for a scheme and plant with the FAHV kernels: per tick the reference sample, the scheme
(controllers/fahv_kernels.py), the recording, the divergence guard, the plant's RK4 (models/fahv_kernels.py) and
the sensor, in the order of the runner's Python loop (experiments/runner.py), so both paths give the same numbers.
"""

from __future__ import annotations

import math

from mjtestbed.controllers.fahv_kernels import scheme_step
from mjtestbed.experiments import lean_kernels as lk
from mjtestbed.experiments.lean_kernels import OK
from mjtestbed.kernels import njit
from mjtestbed.models import fahv_kernels as mk

# reference parameters refp: [V0 ft/s, h0 ft, V_step ft/s, omega_V rad/s, h_step ft, omega_h rad/s]
NREF = 6


@njit(cache=True)
def filtered_step(amplitude, omega, t):
    """Critically damped second-order filter's response to a step at t = 0: (y, y', y'')."""
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    e = math.exp(-omega * t)
    wt = omega * t
    return (amplitude * (1.0 - (1.0 + wt) * e), amplitude * omega * omega * t * e,
            amplitude * omega * omega * (1.0 - wt) * e)


@njit(cache=True)
def reference(t, refp, out):
    """out (5,) = [V_d, V_d', h_d, h_d', h_d''] at t: the steps from (V0, h0) through their filters."""
    v, vd, _ = filtered_step(refp[2], refp[3], t)
    hh, hd, hdd = filtered_step(refp[4], refp[5], t)
    out[0], out[1], out[2], out[3], out[4] = refp[0] + v, vd, refp[1] + hh, hd, hdd


@njit(cache=True)
def run_ticks(k0, k1, dt, n_sub, env, std, noise, y, refp, plant, wind, pt, scheme, rec, prog):
    """Ticks k0..k1-1 of the closed loop; returns OK or a divergence code (prog = [tick, ticks recorded]).

    y (ny,): the measurement of the tick (in/out; ny = 4 with the hdot sensor); std (ny,) and noise (n + 1, ny):
    sensor noise (noise has 0 rows when noise-free); refp (NREF,); plant = FahvPlant.kernel_args = (x (12,), P,
    work, [h0, scale], wind, wk); wind: its wind (rk4_tick_wind) or None in still air (rk4_tick; a still-air run
    compiles no wind code); pt (1,): the plant time; scheme = FahvCfbScheme.kernel_args; rec = (t, x, y, u, r, pose,
    signals): the recorder's arrays (runner.Recorder)."""
    x, P, work, pp, _, wk = plant
    u, sig = scheme[4], scheme[3]
    rr, rpose, rsig = rec[4], rec[5], rec[6]
    ny = y.shape[0]
    hdot = ny == 4
    r = rr[0].copy()
    for k in range(k0, k1):
        prog[0] = k
        t = k * dt
        reference(t, refp, r)
        scheme_step(y, r, *scheme)
        lk.record(k, t, x[:11], y, u, r, rec)
        mk.pose(x, pp[0], pp[1], rpose[k])
        lk.row(rsig, k, sig)
        code = lk.recorded(k, u, x, env, prog)
        if code != OK:
            return code
        if wind is not None:
            mk.rk4_tick_wind(P, x, u, dt, n_sub, work, wind, wk)
        else:
            mk.rk4_tick(P, x, u, dt, n_sub, work)
        pt[0] += dt
        code = lk.inside(x, env)
        if code != OK:
            return code
        mk.output(x, hdot, y)
        if noise.shape[0]:
            for i in range(ny):
                y[i] = y[i] + std[i] * noise[k + 1, i]
    return OK

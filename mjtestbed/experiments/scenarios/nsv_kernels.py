"""Compiled NSV closed loop (numba): the scenario's reference and disturbance in closed form and the lean run loop.

The only implementation of the filtered command (FilteredCommand's closed form) and of the disturbance moments
d(t) = amp sin(freq t + k pi/3) + bias H(t - bias_time) (experiments/scenarios/nsv.py). `run_ticks` is the runner's
lean path for a scheme and plant with the NSV kernels: per tick the reference and disturbance samples, the scheme
(controllers/nsv_kernels.py), the recording, the divergence guard, the plant's RK4 (models/nsv_kernels.py) and the
sensor, in the order of the runner's Python loop (experiments/runner.py), so both paths give the same numbers.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.experiments import lean_kernels as lk
from mjtestbed.experiments.lean_kernels import INPUT_OVER_LIMIT, OK
from mjtestbed.kernels import njit

from mjtestbed.controllers.nsv_kernels import scheme_step
from mjtestbed.models import nsv_kernels as mk


@njit(cache=True)
def filtered(t, v0, tk, ds, tau):
    """Piecewise-linear command v0 + sum_k ds_k (t - t_k)_+ through 1/(tau s + 1) started at rest on v0:
    (y, y_dot, raw) with y = v0 + sum_k ds_k (t' - tau (1 - e^(-t'/tau))), y_dot = sum_k ds_k (1 - e^(-t'/tau)),
    t' = t - t_k for t > t_k (knots with ds_k = 0 are skipped)."""
    y, yd, raw = v0, 0.0, v0
    for j in range(tk.shape[0]):
        if t > tk[j] and ds[j] != 0.0:
            tp = t - tk[j]
            ome = 1.0 - math.exp(-tp / tau)
            y += ds[j] * (tp - tau * ome)
            yd += ds[j] * ome
            raw += ds[j] * tp
    return y, yd, raw


@njit(cache=True)
def reference(t, v0, tk, ds, tau, out):
    """out (9,) = filtered commands (3), their derivatives (3), raw commands (3); channel i has knots tk[i] and
    slope changes ds[i] (padded with ds = 0)."""
    for i in range(3):
        out[i], out[3 + i], out[6 + i] = filtered(t, v0[i], tk[i], ds[i], tau)


@njit(cache=True)
def disturbance(t, amp, bias, freq, bias_time, out):
    """out (3,) N m: amp_k sin(freq t + k pi/3) + bias_k for t >= bias_time, k = 0, 1, 2."""
    ph = math.pi / 3.0
    for k in range(3):
        out[k] = amp[k] * math.sin(freq * t + k * ph) + (bias[k] if t >= bias_time else 0.0)


@njit(cache=True)
def run_ticks(k0, k1, dt, n_sub, lim, env, std, noise, y, refp, distp, plant, wind, pt, scheme, rec, prog):
    """Ticks k0..k1-1 of the closed loop; returns OK or a divergence code (prog = [tick, ticks recorded]).

    y (6,): the measurement of the tick (in/out); std (6,) and noise (n + 1, 6): sensor noise (noise has 0 rows
    when noise-free); refp = (v0, tk, ds, tau), distp = (amp, bias, freq, bias_time); plant = NSVPlant.kernel_args
    = (x, P, BIG, cnt, pre, work, Q, wind, wk); wind: its wind (rk4_tick_wind) or None in still air (rk4_tick; a
    still-air run compiles no wind code); pt (1,): the plant time; scheme = NSVTerminalSliding.kernel_args; rec = (t,
    x, y, u, r, d, pose, signals, saturated) recorder arrays (runner.Recorder)."""
    v0, tk, ds, tau = refp
    amp, bias, freq, bias_time = distp
    x, P, BIG, cnt, pre, work, Q, _, wk = plant
    u, sig, sat = scheme[4], scheme[2], scheme[3]
    rd, rpose, rsig, rsat = rec[5], rec[6], rec[7], rec[8]
    r, d = np.empty(9), np.empty(3)
    for k in range(k0, k1):
        prog[0] = k
        t = k * dt
        reference(t, v0, tk, ds, tau, r)
        scheme_step(y, r, *scheme)
        disturbance(t, amp, bias, freq, bias_time, d)
        lk.record(k, t, x, y, u, r, rec)
        lk.row(rd, k, d)
        mk.pose(x, pt[0], Q, rpose[k])
        lk.row(rsig, k, sig)
        lk.row(rsat, k, sat)
        code = lk.recorded(k, u, x, env, prog)
        if code != OK:
            return code
        for i in range(3):
            if not -lim <= u[i] <= lim:
                return INPUT_OVER_LIMIT
        if wind is not None:
            mk.rk4_tick_wind(x, u, d, pt[0], dt, n_sub, P, BIG, cnt, pre, work, wind, wk)
        else:
            mk.rk4_tick(x, u, d, pt[0], dt, n_sub, P, BIG, cnt, pre, work)
        pt[0] += dt
        code = lk.sensed(k, x, y, env, std, noise)
        if code != OK:
            return code
    return OK

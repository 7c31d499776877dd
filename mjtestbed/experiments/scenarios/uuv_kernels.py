"""Compiled parts of the UUV scenarios (Mathematics 2021, 9, 1144, Sec. 4, Table 1): the desired trajectory and the
lean loop `run_ticks` on the MuJoCo torpedo or the Fossen twin."""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.controllers.uuv_ppc_kernels import scheme_step
from mjtestbed.experiments import lean_kernels as lk
from mjtestbed.experiments.lean_kernels import OK
from mjtestbed.kernels import copy, njit
from mjtestbed.models import uuv_kernels as mk


@njit(cache=True)
def reference(t, refp, out):
    """r(t) = [beta_d, beta_d', beta_d''] (9,) of beta_d,i(t) = A_i trig_i(w_i t) + c_i t + o_i, trig = (cos, sin,
    sin) for (x, y, z) (Table 1); refp (4, 3) = [A, w, c, o]."""
    A, w, c, o = refp[0], refp[1], refp[2], refp[3]
    cx, sx = math.cos(w[0] * t), math.sin(w[0] * t)
    sy, cy = math.sin(w[1] * t), math.cos(w[1] * t)
    sz, cz = math.sin(w[2] * t), math.cos(w[2] * t)
    out[0], out[1], out[2] = A[0] * cx + c[0] * t + o[0], A[1] * sy + c[1] * t + o[1], A[2] * sz + c[2] * t + o[2]
    out[3], out[4], out[5] = -A[0] * w[0] * sx + c[0], A[1] * w[1] * cy + c[1], A[2] * w[2] * cz + c[2]
    out[6], out[7], out[8] = -A[0] * w[0] ** 2 * cx, -A[1] * w[1] ** 2 * sy, -A[2] * w[2] ** 2 * sz


@njit(cache=True)
def run_ticks(k0, k1, dt, n_sub, env, std, noise, y, refp, x, pt, mj, twin, scheme, rec, prog, current):
    """Ticks k0..k1-1 of the closed loop; returns OK or a divergence code (prog = [tick, ticks recorded]).

    y: the measurement of the tick (in/out, (6,) or (12,)); x (12,): the plant state (in/out); pt (1,): plant
    time; std (ny,) and noise (n + 1, ny): sensor noise (0 rows when noise-free); the MuJoCo plant steps when twin
    is None (a run on it compiles no twin steps), else the twin: mj = (h, TorpedoMujoco.kernel_args = (md, dd, hp,
    heun, clock, work, psi, rbuf, ctrl)) with h its MuJoCo timestep (placeholders of those types on the twin);
    twin = (h, TorpedoFossen.kernel_args[1:] = (c, M_A, M_RB, M^-1, (W, B, z_g), current, scratch), tau) with h
    the RK4 substep and tau (6,) scratch; scheme = UUVPPCETC.kernel_args; rec = (t, x, y, u, r, pose, signals,
    events, outside) recorder arrays (runner.Recorder); current = (series (n, 3) or (0, 3): the NED current per tick,
    the plant's current buffer (3,)): tick k holds row min(k, n - 1)."""
    series, held = current
    u, sig, events, outside = scheme[10], scheme[7], scheme[8], scheme[9]
    rpose, rsig, rev, rout = rec[5], rec[6], rec[7], rec[8]
    r = np.empty(9)
    for k in range(k0, k1):
        prog[0] = k
        t = k * dt
        reference(t, refp, r)
        scheme_step(t, y, r, scheme)
        lk.record(k, t, x, y, u, r, rec)
        if twin is None:
            lk.row(rpose, k, mj[1][1][0][0:7])                 # qpos
        else:
            mk.twin_pose(x, rpose[k])
        lk.row(rsig, k, sig)
        lk.row(rev, k, events)
        lk.row(rout, k, outside)
        code = lk.recorded(k, u, x, env, prog)
        if code != OK:
            return code
        if series.shape[0]:
            copy(held, series[min(k, series.shape[0] - 1)])
        if twin is None:
            h_mj, (md, dd, hp, heun, clock, work, psi, rbuf, ctrl) = mj
            copy(ctrl, u)
            mk.physics_steps(md, dd, hp, n_sub, h_mj, heun, clock, work)
            mk.mujoco_state(dd[0], dd[1], psi, rbuf, x)
        else:
            h_tw, (c, ma, mrb, minv, wbz, vc, work), tau = twin
            tau[0], tau[4], tau[5] = u[0], u[1], u[2]
            mk.rk4(x, tau, h_tw, n_sub, c, ma, mrb, minv, wbz, vc, work)
        pt[0] += dt
        code = lk.sensed(k, x, y, env, std, noise)
        if code != OK:
            return code
    return OK

"""Compiled quadrotor closed loop (numba): the scenario's reference and disturbance in closed form and the lean run
loops.

The only implementation of the Sec. 4 helix r_x = A sin(w t), r_y = A cos(w t), r_z = climb t, r_psi and of the
disturbances d_i = amp_i trig(freq_i t) (cos for x, z, theta; sin for y, phi, psi) (experiments/scenarios/
quadrotor.py). `run_mujoco` and `run_rk4` are the runner's lean path for a scheme and plant with the quadrotor kernels
on the MuJoCo rigid body (mj_step itself, called through its C entry point on the plant's own model and data) and on
the analytic plants: per tick the reference and disturbance samples, the scheme (controllers/quadrotor_kernels.py),
the recording, the divergence guard, the plant step (models/quadrotor_kernels.py) and the sensor, in the order of
the runner's Python loop (experiments/runner.py), so both paths give the same numbers.
"""

from __future__ import annotations

import math

from mjtestbed.controllers.quadrotor_kernels import scheme_step
from mjtestbed.experiments import lean_kernels as lk
from mjtestbed.experiments.lean_kernels import OK
from mjtestbed.kernels import copy, njit
from mjtestbed.models import quadrotor_kernels as mk
from mjtestbed.models import rotations_kernels as rk


@njit(cache=True)
def reference(t, refp, out):
    """out (8,) = [r_x, r_y, r_z, r_psi, rdot_x, rdot_y, rdot_z, rdot_psi] for refp = [A, w, climb, yaw]."""
    a, w, c, yaw = refp[0], refp[1], refp[2], refp[3]
    s, co = math.sin(w * t), math.cos(w * t)
    out[0], out[1], out[2], out[3] = a * s, a * co, c * t, yaw
    out[4], out[5], out[6], out[7] = a * w * co, -a * w * s, c, 0.0


@njit(cache=True)
def disturbance(t, amp, freq, out):
    """out (6,) = [d_x, d_y, d_z, d_phi, d_theta, d_psi]: amp_i cos(freq_i t) for x, z, theta, amp_i sin(freq_i t)
    for y, phi, psi (Sec. 4)."""
    for i in range(6):
        wt = freq[i] * t
        out[i] = amp[i] * (math.cos(wt) if i % 2 == 0 else math.sin(wt))


@njit(cache=True, inline="always")
def _control(k, dt, x, y, pose, env, refp, distp, scheme, rec, r, d, prog):
    """The tick's reference, scheme, disturbance and recording; OK or the input / initial-state divergence code."""
    t = k * dt
    prog[0] = k
    reference(t, refp, r)
    scheme_step(y, r, *scheme)
    u = scheme[-1]
    disturbance(t, distp[0], distp[1], d)
    lk.record(k, t, x, y, u, r, rec)
    lk.row(rec[5], k, d)
    lk.row(rec[6], k, pose)
    lk.row(rec[7], k, scheme[2])
    return lk.recorded(k, u, x, env, prog)


@njit(cache=True)
def run_mujoco(k0, k1, dt, n_sub, env, std, noise, y, scratch, refp, distp, plant, wind, pt, scheme, rec, prog):
    """Ticks k0..k1-1 on the MuJoCo plant; returns OK or a divergence code (prog = [tick, ticks recorded]).

    y (12,): the measurement of the tick (in/out); std (12,) and noise (n + 1, 12): sensor noise (noise has 0 rows
    when noise-free); scratch (24,); refp (4,), distp = (amp, freq); plant = QuadrotorMujoco.kernel_args = (x,
    psi (1,), M, Minv, lim, m_i, work, model address, data address, qpos, qvel, ctrl, qfrc_applied, wind, wk, A);
    wind: its wind, None in still air (a still-air run compiles no wind code); pt (1,): the plant time;
    scheme = ActorCriticNNDOETC.kernel_args; rec = (t, x, y, u, r, d, pose, signals) recorder arrays
    (runner.Recorder)."""
    x, psi, M, Minv, lim, m_i, work, mptr, dptr, qpos, qvel, ctrl, qfrc, _, wk, A = plant
    r, d, pose = scratch[0:8], scratch[8:14], scratch[16:23]
    for k in range(k0, k1):
        copy(pose, qpos)
        code = _control(k, dt, x, y, pose, env, refp, distp, scheme, rec, r, d, prog)
        if code != OK:
            return code
        mk.mujoco_input(scheme[-1], d, M, Minv, lim, m_i, work, ctrl, qfrc)
        mk.mujoco_steps(mptr, dptr, n_sub, qpos, qvel, ctrl, qfrc, d, m_i, wind, wk, A, work)
        mk.mujoco_state(qpos, qvel, psi, x)
        pt[0] += dt
        code = lk.sensed(k, x, y, env, std, noise)
        if code != OK:
            return code
    return OK


@njit(cache=True)
def run_rk4(k0, k1, dt, n_sub, env, std, noise, y, scratch, refp, distp, plant, wind, pt, scheme, rec, prog):
    """Ticks k0..k1-1 on an analytic plant (eq. (1) or (3)); arguments as run_mujoco's but plant = the analytic
    plants' kernel_args = (kind, P, lim, M, Minv, x, work, wind, wk, A)."""
    kind, P, lim, M, Minv, x, work, _, wk, A = plant
    r, d, pose = scratch[0:8], scratch[8:14], scratch[16:23]
    for k in range(k0, k1):
        pose[0], pose[1], pose[2] = x[0], x[1], x[2]
        rk.euler_to_quat(x[3], x[4], x[5], pose[3:7])
        code = _control(k, dt, x, y, pose, env, refp, distp, scheme, rec, r, d, prog)
        if code != OK:
            return code
        mk.rk4_plant_step(kind, P, lim, M, Minv, x, scheme[-1], d, dt, n_sub, work, wind, wk, A)
        pt[0] += dt
        code = lk.sensed(k, x, y, env, std, noise)
        if code != OK:
            return code
    return OK

"""Compiled quadrotor plants (numba): the only implementation of eq. (1) and eq. (3) of Wang et al. (RIMNI 2026),
their RK4 tick, the rotor mixer and thrust limits, and the MuJoCo plant's input and state conversions
(equations and frames in models/quadrotor.py).

Parameters P (NP,): [mass, gravity, L, Ix, Iy, Iz, a_x, a_y, a_z, a_phi, a_theta, a_psi] (Table 1 units).
State x (12,): [x, y, z, phi, theta, psi, xdot, ydot, zdot, phidot, thetadot, psidot]; disturbance d (6,):
[d_x, d_y, d_z, d_phi, d_theta, d_psi] (accelerations). Plant kinds: COUPLED (eq. (1), input [u_l, u_phi, u_theta,
u_psi]) and DECOUPLED (eq. (3), input U_1..U_6 in the channel order phi, theta, psi, z, x, y).
Wind (models/turbulence.py): wind (N, 3) world-frame air velocity (m/s) per physics step (0 rows: no wind, the
paper's plants unchanged), wk (int64 (1,)) the physics steps taken since reset (the row in use), A (NA,) the
airframe's aerodynamic coefficients [k_d, k_z, k_eta, c_Dx, c_Dy, c_Dz] (models/quadrotor.py: aero_force).
"""

from __future__ import annotations

import math

from mjtestbed.kernels import matvec, njit
from mjtestbed.models import rotations_kernels as rk
from mjtestbed.models.mujoco_kernels import mj_step

MASS, GRAV, ARM, IX, IY, IZ, DRAG = 0, 1, 2, 3, 4, 5, 6
NP = 12
COUPLED, DECOUPLED = 0, 1
KD, KZ, KETA, CDX = 0, 1, 2, 3          # A layout: rotor drag k_d, k_z; thrust coefficient k_eta; body drag c_D (3)
NA = 6
NWORK = 80


@njit(cache=True)
def attitude_acceleration(P, x, m_phi, m_theta, m_psi, d, out):
    """Last three rows of eq. (1), identical in (3), into out[9:12]: (L/I) u + gyroscopic product - a L rate / I + d
    (rad/s^2)."""
    L, ix, iy, iz = P[ARM], P[IX], P[IY], P[IZ]
    dphi, dth, dpsi = x[9], x[10], x[11]
    out[9] = L / ix * m_phi + dth * dpsi * (iy - iz) / ix - P[DRAG + 3] * L / ix * dphi + d[3]
    out[10] = L / iy * m_theta + dphi * dpsi * (iz - ix) / iy - P[DRAG + 4] * L / iy * dth + d[4]
    out[11] = L / iz * m_psi + dphi * dth * (ix - iy) / iz - P[DRAG + 5] * L / iz * dpsi + d[5]


@njit(cache=True)
def derivative_eq1(P, x, u, d, out):
    """Right-hand side of eq. (1): (12,) state, (4,) input, (6,) disturbance -> out (12,)."""
    m, g = P[MASS], P[GRAV]
    phi, th, psi = x[3], x[4], x[5]
    vx, vy, vz = x[6], x[7], x[8]
    ul = u[0]
    cf, sf, ct, st, cs, ss = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th), math.cos(psi), math.sin(psi)
    for i in range(6):
        out[i] = x[6 + i]
    out[6] = ul / m * (cf * st * cs + sf * ss) - P[DRAG] / m * vx + d[0]
    out[7] = ul / m * (cf * st * ss - sf * cs) - P[DRAG + 1] / m * vy + d[1]
    out[8] = ul / m * cf * ct - g - P[DRAG + 2] / m * vz + d[2]
    attitude_acceleration(P, x, u[1], u[2], u[3], d, out)


@njit(cache=True)
def derivative_eq3(P, x, u, d, out):
    """Right-hand side of eq. (3): (12,) state, (6,) channel inputs, (6,) disturbance -> out (12,)."""
    m = P[MASS]
    for i in range(6):
        out[i] = x[6 + i]
    out[6] = u[4] / m - P[DRAG] / m * x[6] + d[0]
    out[7] = u[5] / m - P[DRAG + 1] / m * x[7] + d[1]
    out[8] = u[3] / m - P[DRAG + 2] / m * x[8] + d[2]
    attitude_acceleration(P, x, u[0], u[1], u[2], d, out)


@njit(cache=True)
def derivative(kind, P, x, u, d, out):
    if kind == COUPLED:
        derivative_eq1(P, x, u, d, out)
    else:
        derivative_eq3(P, x, u, d, out)


@njit(cache=True)
def rk4_tick(kind, P, x, u, d, dt, n, work):
    """x (12,) advanced in place by n classical RK4 substeps of dt / n with u and d held; work (60,) scratch."""
    h = dt / n
    k1, k2, k3, k4, xs = work[0:12], work[12:24], work[24:36], work[36:48], work[48:60]
    for _ in range(n):
        derivative(kind, P, x, u, d, k1)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k1[i]
        derivative(kind, P, xs, u, d, k2)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k2[i]
        derivative(kind, P, xs, u, d, k3)
        for i in range(12):
            xs[i] = x[i] + h * k3[i]
        derivative(kind, P, xs, u, d, k4)
        for i in range(12):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def rk4_plant_step(kind, P, lim, M, Minv, x, u, d, dt, n, work, wind, wk, A):
    """The analytic plants' tick: u after the rotor-thrust limits (coupled plant), then rk4_tick, or rk4_tick_wind
    when wind has rows (None: none; the rotor thrusts of the coupled plant, the hover thrust m g / 4 per rotor for the
    decoupled one); work (NWORK,)."""
    if wind is None or wind.shape[0] == 0:
        if kind == COUPLED and lim[0] != 0.0:
            lu = work[64:68]
            limited(u, M, Minv, lim, work[60:64], lu)
            rk4_tick(kind, P, x, lu, d, dt, n, work)
        else:
            rk4_tick(kind, P, x, u, d, dt, n, work)
        return
    f = work[60:64]
    if kind == COUPLED:
        lu = work[64:68]
        limited(u, M, Minv, lim, f, lu)
        rk4_tick_wind(kind, P, x, lu, d, dt, n, work, wind, wk, A)
    else:
        for i in range(4):
            f[i] = 0.25 * P[MASS] * P[GRAV]
        rk4_tick_wind(kind, P, x, u, d, dt, n, work, wind, wk, A)


@njit(cache=True)
def aero_force(R, vx, vy, vz, w, f, A, out):
    """World-frame aerodynamic force (N) on the airframe into out (3,): with the body-frame air-relative velocity
    v_b = R^T (v - w) (R body-to-world (9,), v the world velocity, w the wind row (3,), m/s), rotor drag
    -(sum_i Omega_i) diag(k_d, k_d, k_z) v_b with Omega_i = sqrt(f_i / k_eta) the rotor speeds of the rotor thrusts
    f (4,) N, and body (parasitic) drag -|v_b| diag(c_Dx, c_Dy, c_Dz) v_b (Folk et al. 2023, RotorPy, its
    multirotor model); out = R F_b, acting at the centre of mass."""
    rx, ry, rz = vx - w[0], vy - w[1], vz - w[2]
    bx = R[0] * rx + R[3] * ry + R[6] * rz
    by = R[1] * rx + R[4] * ry + R[7] * rz
    bz = R[2] * rx + R[5] * ry + R[8] * rz
    om = 0.0
    for i in range(4):
        om += math.sqrt(max(f[i], 0.0) / A[KETA])
    sp = math.sqrt(bx * bx + by * by + bz * bz)
    fx = -(om * A[KD] + sp * A[CDX]) * bx
    fy = -(om * A[KD] + sp * A[CDX + 1]) * by
    fz = -(om * A[KZ] + sp * A[CDX + 2]) * bz
    out[0] = R[0] * fx + R[1] * fy + R[2] * fz
    out[1] = R[3] * fx + R[4] * fy + R[5] * fz
    out[2] = R[6] * fx + R[7] * fy + R[8] * fz


@njit(cache=True)
def derivative_wind(kind, P, x, u, d, w, f, A, work, out):
    """derivative plus the aerodynamic acceleration aero_force / m in the wind row w (3,); work (12,) scratch."""
    derivative(kind, P, x, u, d, out)
    R, fa = work[0:9], work[9:12]
    rk.euler_to_matrix(x[3], x[4], x[5], R)
    aero_force(R, x[6], x[7], x[8], w, f, A, fa)
    m = P[MASS]
    out[6] += fa[0] / m
    out[7] += fa[1] / m
    out[8] += fa[2] / m


@njit(cache=True)
def rk4_tick_wind(kind, P, x, u, d, dt, n, work, wind, wk, A):
    """rk4_tick with the wind: each RK4 substep holds its physics step's wind row wind[wk[0]] (the last row beyond
    the end), the rotor thrusts in work[60:64]; wk[0] advances per substep."""
    h = dt / n
    k1, k2, k3, k4, xs = work[0:12], work[12:24], work[24:36], work[36:48], work[48:60]
    f, sc = work[60:64], work[68:80]
    last = wind.shape[0] - 1
    for _ in range(n):
        w = wind[min(wk[0], last)]
        derivative_wind(kind, P, x, u, d, w, f, A, sc, k1)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k1[i]
        derivative_wind(kind, P, xs, u, d, w, f, A, sc, k2)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k2[i]
        derivative_wind(kind, P, xs, u, d, w, f, A, sc, k3)
        for i in range(12):
            xs[i] = x[i] + h * k3[i]
        derivative_wind(kind, P, xs, u, d, w, f, A, sc, k4)
        for i in range(12):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        wk[0] += 1


@njit(cache=True)
def limited(u, M, Minv, lim, f, out):
    """Paper inputs u (4,) after the rotor-thrust limits lim = [has limits (0/1), min, max] (N) into out (4,), the
    rotor thrusts into f (4,) (f = M^-1 u unclipped when unlimited)."""
    matvec(Minv, u, f)
    if lim[0] != 0.0:
        for i in range(4):
            f[i] = min(max(f[i], lim[1]), lim[2])
        matvec(M, f, out)
    else:
        for i in range(4):
            out[i] = u[i]


@njit(cache=True)
def mujoco_input(u, d, M, Minv, lim, m_i, work, ctrl, qfrc):
    """MuJoCo plant input: rotor thrusts ctrl (4,) from the paper inputs u (4,) after the limits; the disturbance
    d (6,) as the world force m d_xyz and body torque I d_angles into qfrc (6,); work (8,) scratch."""
    lu = work[4:8]
    limited(u, M, Minv, lim, work[0:4], lu)
    if lim[0] != 0.0:
        matvec(Minv, lu, ctrl)
    else:
        for i in range(4):
            ctrl[i] = work[i]
    for i in range(6):
        qfrc[i] = m_i[i] * d[i]


@njit(cache=True)
def mujoco_state(qpos, qvel, psi_prev, x):
    """MuJoCo's free-joint qpos (7,), qvel (6,) -> the paper's state x (12,): ZYX angles with psi unwrapped next to
    psi_prev[0] (updated), Euler rates from the body rates."""
    phi, theta, psi = rk.quat_to_euler(qpos[3], qpos[4], qpos[5], qpos[6])
    psi += 2.0 * math.pi * round((psi_prev[0] - psi) / (2.0 * math.pi))
    psi_prev[0] = psi
    for i in range(3):
        x[i] = qpos[i]
        x[6 + i] = qvel[i]
    x[3], x[4], x[5] = phi, theta, psi
    x[9], x[10], x[11] = rk.body_rates_to_euler_rates(phi, theta, qvel[3], qvel[4], qvel[5])


@njit(cache=True)
def mujoco_steps(mptr, dptr, n, qpos, qvel, ctrl, qfrc, d, m_i, wind, wk, A, work):
    """n mj_step calls on the MuJoCo plant; with wind rows, before each step the aerodynamic force (aero_force at
    the step's state, the rotor thrusts ctrl, the step's wind row) is added to the disturbance's world force
    m_i d in qfrc[0:3] (held over the step; wind None: none); work (>= 20,) scratch."""
    if wind is None or wind.shape[0] == 0:
        for _ in range(n):
            mj_step(mptr, dptr)
        return
    R, fa = work[8:17], work[17:20]
    last = wind.shape[0] - 1
    for _ in range(n):
        rk.quat_to_matrix(qpos[3], qpos[4], qpos[5], qpos[6], R)
        aero_force(R, qvel[0], qvel[1], qvel[2], wind[min(wk[0], last)], ctrl, A, fa)
        for i in range(3):
            qfrc[i] = m_i[i] * d[i] + fa[i]
        mj_step(mptr, dptr)
        wk[0] += 1

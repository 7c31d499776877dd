"""Compiled per-step arithmetic of the torpedo plants (Fossen 2011, eq. (7.190)), FRD body frame at CB.

Coefficient vector c (HYDRO_FIELDS order, Prestero's signs; all zero when hydrodynamic forces are off):
    X = X_uu u|u|
    Y = Y_vv v|v| + Y_rr r|r| + Y_uv u v + Y_ur u r
    Z = Z_ww w|w| + Z_qq q|q| + Z_uw u w + Z_uq u q
    K = K_pp p|p|
    M = M_ww w|w| + M_qq q|q| + M_uw u w + M_uq u q
    N = N_vv v|v| + N_rr r|r| + N_uv u v + N_ur u r
-C(nu) nu for a symmetric inertia matrix (Fossen eq. (6.43)): with a = mat nu, [a1 x omega ; a1 x v + a2 x omega].
Restoring -g(eta) (Fossen eq. (4.6)) for W at r_g = (0, 0, z_g), B at CB.

Ocean current (Fossen 2021, Sec. 8.3, relative-velocity equations of motion for an irrotational current):
    M_RB nudot + C_RB(nu) nu + M_A nudot_r + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau,
nu_r = nu - nu_c, nu_c = [R(Theta)^T V_c, 0] with V_c (3,) the NED current held over a physics step, so that
nudot_c = [-omega x v_c, 0] and (M_RB + M_A) nudot = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta)
+ M_A[:, 0:3] (v_c x omega). vc (3,): V_c in NED (m/s); all zero: no current, and the arithmetic is the
current-free one.
"""

from __future__ import annotations

import math

from mjtestbed.kernels import copy, matvec, njit
from mjtestbed.models import rotations_kernels as rk
from mjtestbed.models.mujoco_kernels import (mj_factorM, mj_fwdAcceleration, mj_fwdActuation, mj_fwdConstraint,
                                             mj_fwdPosition, mj_fwdVelocity, mj_integratePos, mj_step1, mj_step2,
                                             mju_quat2Mat)

HYDRO_FIELDS = ("X_uu", "Y_vv", "Y_rr", "Y_uv", "Y_ur", "Z_ww", "Z_qq", "Z_uw", "Z_uq", "K_pp",
                "M_ww", "M_qq", "M_uw", "M_uq", "N_vv", "N_rr", "N_uv", "N_ur")


@njit(cache=True)
def add_coriolis(mat, nu, out):
    """out += -C(nu) nu for the symmetric (6, 6) mat (a = mat nu held in scalars: no allocation per call)."""
    a0 = a1 = a2 = a3 = a4 = a5 = 0.0
    for j in range(6):
        a0 += mat[0, j] * nu[j]
        a1 += mat[1, j] * nu[j]
        a2 += mat[2, j] * nu[j]
        a3 += mat[3, j] * nu[j]
        a4 += mat[4, j] * nu[j]
        a5 += mat[5, j] * nu[j]
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    out[0] += a1 * r - a2 * q
    out[1] += a2 * p - a0 * r
    out[2] += a0 * q - a1 * p
    out[3] += a1 * w - a2 * v + a4 * r - a5 * q
    out[4] += a2 * u - a0 * w + a5 * p - a3 * r
    out[5] += a0 * v - a1 * u + a3 * q - a4 * p


@njit(cache=True)
def hydro_force(c, ma, nu, out):
    """out = drag + lift - C_A(nu) nu, (6,) N and N m."""
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    out[0] = c[0] * u * abs(u)
    out[1] = c[1] * v * abs(v) + c[2] * r * abs(r) + c[3] * u * v + c[4] * u * r
    out[2] = c[5] * w * abs(w) + c[6] * q * abs(q) + c[7] * u * w + c[8] * u * q
    out[3] = c[9] * p * abs(p)
    out[4] = c[10] * w * abs(w) + c[11] * q * abs(q) + c[12] * u * w + c[13] * u * q
    out[5] = c[14] * v * abs(v) + c[15] * r * abs(r) + c[16] * u * v + c[17] * u * r
    add_coriolis(ma, nu, out)


@njit(cache=True)
def has_current(vc):
    """True when the NED current vc (3,) is not zero."""
    return vc[0] != 0.0 or vc[1] != 0.0 or vc[2] != 0.0


@njit(cache=True)
def add_current_inertia(ma, vcb, nu, out):
    """out += M_A[:, 0:3] (v_c x omega) = M_A nudot_c (module docstring), vcb (3,) the body (FRD) current."""
    p, q, r = nu[3], nu[4], nu[5]
    cx, cy, cz = vcb[1] * r - vcb[2] * q, vcb[2] * p - vcb[0] * r, vcb[0] * q - vcb[1] * p
    for i in range(6):
        out[i] += ma[i, 0] * cx + ma[i, 1] * cy + ma[i, 2] * cz


@njit(cache=True)
def derivative(x, tau, c, ma, mrb, minv, wbz, vc, work, out):
    """(12,) state [x, y, z, phi, theta, psi, u, v, w, p, q, r], (6,) tau -> out (12,):
    [R1(Theta) v, R2(Theta) omega, M^-1 (tau + hydro(nu_r) - C_RB(nu) nu - g(eta) + M_A nudot_c)].
    wbz = (W, B, z_g); vc (3,): the NED current (module docstring); work (7, 12): rk4's scratch, of which this
    uses rows 5 and 6 (the forces, nu_r and the body current)."""
    phi, th, psi = x[3], x[4], x[5]
    nu = x[6:12]
    f = work[5, 0:6]
    sf, cf, st, ct, ss, cs = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th), math.sin(psi), math.cos(psi)
    if has_current(vc):
        a, b = st * cs, st * ss
        vcb = work[6, 0:3]                                                  # R(Theta)^T V_c
        vcb[0] = ct * cs * vc[0] + ct * ss * vc[1] - st * vc[2]
        vcb[1] = (a * sf - ss * cf) * vc[0] + (b * sf + cs * cf) * vc[1] + ct * sf * vc[2]
        vcb[2] = (a * cf + ss * sf) * vc[0] + (b * cf - cs * sf) * vc[1] + ct * cf * vc[2]
        nur = work[5, 6:12]
        for i in range(6):
            nur[i] = nu[i] - vcb[i] if i < 3 else nu[i]
        hydro_force(c, ma, nur, f)
        add_current_inertia(ma, vcb, nu, f)
    else:
        hydro_force(c, ma, nu, f)
    add_coriolis(mrb, nu, f)
    wb, zw = wbz[0] - wbz[1], wbz[2] * wbz[0]
    f[0] += tau[0] - wb * st
    f[1] += tau[1] + wb * ct * sf
    f[2] += tau[2] + wb * ct * cf
    f[3] += tau[3] - zw * ct * sf
    f[4] += tau[4] - zw * st
    f[5] += tau[5]
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    a, b = st * cs, st * ss
    out[0] = ct * cs * u + (a * sf - ss * cf) * v + (a * cf + ss * sf) * w
    out[1] = ct * ss * u + (b * sf + cs * cf) * v + (b * cf - cs * sf) * w
    out[2] = -st * u + ct * sf * v + ct * cf * w
    qs = q * sf + r * cf
    out[3] = p + qs * st / ct
    out[4] = q * cf - r * sf
    out[5] = qs / ct
    matvec(minv, f, out[6:12])


@njit(cache=True)
def rk4(x, tau, h, n, c, ma, mrb, minv, wbz, vc, work):
    """n classical RK4 steps of h on the state x (12,), in place, with tau and the NED current vc (3,) held;
    work (7, 12): scratch (rows 0-3 the stages, row 4 the stage argument, rows 5-6 derivative's)."""
    k1, k2, k3, k4, xs = work[0], work[1], work[2], work[3], work[4]
    for _ in range(n):
        derivative(x, tau, c, ma, mrb, minv, wbz, vc, work, k1)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k1[i]
        derivative(xs, tau, c, ma, mrb, minv, wbz, vc, work, k2)
        for i in range(12):
            xs[i] = x[i] + 0.5 * h * k2[i]
        derivative(xs, tau, c, ma, mrb, minv, wbz, vc, work, k3)
        for i in range(12):
            xs[i] = x[i] + h * k3[i]
        derivative(xs, tau, c, ma, mrb, minv, wbz, vc, work, k4)
        for i in range(12):
            x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def mujoco_hydro(xmat, qvel, c, ma, corr, ma_flu, madr, rows, cols, dist, M, qfrc, work, vc):
    """The MuJoCo plant's force stage (after the position and velocity stages), in place on MjData arrays:
    M[madr] += (J^T M_A J)[rows, cols] with J = diag(R^T, I) (exact added mass; skipped when M_A = 0), and
    qfrc = J^T (drag + lift - C_A(nu_r) nu_r + corr (omega x v_r) + dist) in MuJoCo's z-up/FLU coordinates.

    xmat (9,): body (FLU) -> world rotation; qvel (6,): [world linear velocity, body angular velocity];
    corr (6, 3): M_A[:, 0:3], the frame correction of the world-frame translation (mujoco_notes.md §3.2, all six
    rows), which with a current also carries M_A nudot_c = corr (v_c x omega) (module docstring); ma_flu: M_A in
    FLU; dist (6,): body wrench, FRD; work (3, 6, 6): scratch; vc (3,): the NED current (nu_r = nu without one)."""
    R = xmat.reshape(3, 3)
    nu, f, J, aj = work[0, 0], work[0, 1], work[1], work[2]
    for i in range(3):
        vb = R[0, i] * qvel[0] + R[1, i] * qvel[1] + R[2, i] * qvel[2]       # R^T v
        nu[i] = vb if i == 0 else -vb
    nu[3], nu[4], nu[5] = qvel[3], -qvel[4], -qvel[5]
    if has_current(vc):
        for i in range(3):                                                  # nu_r = nu - T R^T T V_c
            vb = R[0, i] * vc[0] - R[1, i] * vc[1] - R[2, i] * vc[2]
            nu[i] -= vb if i == 0 else -vb
    hydro_force(c, ma, nu, f)
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    cx, cy, cz = q * w - r * v, r * u - p * w, p * v - q * u
    for i in range(6):
        f[i] += corr[i, 0] * cx + corr[i, 1] * cy + corr[i, 2] * cz + dist[i]
    if madr.size:
        for i in range(6):
            for j in range(6):
                J[i, j] = R[j, i] if i < 3 and j < 3 else (1.0 if i == j else 0.0)
                aj[i, j] = 0.0
        for i in range(6):                                                  # M_A J
            for j in range(6):
                for k in range(6):
                    aj[i, j] += ma_flu[i, k] * J[k, j]
        for m in range(madr.size):                                          # (J^T M_A J)[rows, cols]
            i, j = rows[m], cols[m]
            acc = 0.0
            for k in range(6):
                acc += J[k, i] * aj[k, j]
            M[madr[m]] += acc
    for i in range(3):
        qfrc[i] = R[i, 0] * f[0] - R[i, 1] * f[1] - R[i, 2] * f[2]
    qfrc[3], qfrc[4], qfrc[5] = f[3], -f[4], -f[5]


# ---------------------------------------------------------------------------------------------- the MuJoCo plant
# MuJoCo's C API: models/mujoco_kernels.py


@njit(cache=True)
def apply_forces(md, dd, hp):
    """After the position and velocity stages: edit d.M (+ mj_factorM when M_A != 0) and write qfrc_applied
    (mujoco_hydro). md = (mjModel*, mjData*) as integers; dd = (qpos, qvel, qacc, xmat, M, qfrc_applied) of the
    MjData; hp = (body, c, M_A, corr, M_A in FLU, madr, rows, cols, dist, scratch (3, 6, 6), NED current (3,))."""
    body, c, ma, corr, ma_flu, madr, rows, cols, dist, work, vc = hp
    mujoco_hydro(dd[3][body], dd[1], c, ma, corr, ma_flu, madr, rows, cols, dist, dd[4], dd[5], work, vc)
    if madr.size:
        mj_factorM(md[0], md[1])


@njit(cache=True)
def acceleration(md, dd, hp, out):
    """qacc at the current qpos, qvel with every force and the exact added mass (no integration) into out (6,)."""
    mj_fwdPosition(md[0], md[1])
    mj_fwdVelocity(md[0], md[1])
    apply_forces(md, dd, hp)
    mj_fwdActuation(md[0], md[1])
    mj_fwdAcceleration(md[0], md[1])
    mj_fwdConstraint(md[0], md[1])
    copy(out, dd[2])


@njit(cache=True)
def physics_steps(md, dd, hp, n, h, heun, clock, work):
    """n physics steps of h with MjData.ctrl and the disturbance held. heun: the plant's second-order step from
    two dynamics evaluations, v1 = v0 + h/2 (a(q0, v0) + a(q*, v*)), q1 = q0 (+) h (v0 + h a0 / 2), with
    q* = q0 (+) h v0, v* = v0 + h a0 ((+): mj_integratePos), clock[0] += h per step; else mj_step1, the force
    stage, mj_step2 (MuJoCo's integrator, MuJoCo's clock). work (5, 7): scratch."""
    qpos, qvel = dd[0], dd[1]
    q0, v0, a0, a1, vm = work[0], work[1, 0:6], work[2, 0:6], work[3, 0:6], work[4, 0:6]
    for _ in range(n):
        if not heun:
            mj_step1(md[0], md[1])
            apply_forces(md, dd, hp)
            mj_step2(md[0], md[1])
            continue
        copy(q0, qpos)
        copy(v0, qvel)
        acceleration(md, dd, hp, a0)
        for i in range(6):
            qvel[i] = v0[i] + h * a0[i]
        mj_integratePos(md[0], qpos.ctypes.data, v0.ctypes.data, h)
        acceleration(md, dd, hp, a1)
        copy(qpos, q0)
        for i in range(6):
            vm[i] = v0[i] + 0.5 * h * a0[i]
        mj_integratePos(md[0], qpos.ctypes.data, vm.ctypes.data, h)
        for i in range(6):
            qvel[i] = v0[i] + 0.5 * h * (a0[i] + a1[i])
        clock[0] += h


@njit(cache=True)
def mujoco_state(qpos, qvel, psi, rbuf, out):
    """The plant state (12,) NED/FRD from MuJoCo's z-up/FLU qpos, qvel into out: ZYX angles of the NED
    quaternion [w, x, -y, -z] (rotations_kernels.quat_to_euler), psi unwrapped to the branch of the previous
    psi[0] (updated), body velocities R^T v with R from qpos (mju_quat2Mat into rbuf (9,))."""
    phi, theta, ps = rk.quat_to_euler(qpos[3], qpos[4], -qpos[5], -qpos[6])
    ps += 2.0 * math.pi * round((psi[0] - ps) / (2.0 * math.pi))
    psi[0] = ps
    mju_quat2Mat(rbuf.ctypes.data, qpos[3:7].ctypes.data)
    out[0], out[1], out[2], out[3], out[4], out[5] = qpos[0], -qpos[1], -qpos[2], phi, theta, ps
    for i in range(3):
        vb = rbuf[i] * qvel[0] + rbuf[3 + i] * qvel[1] + rbuf[6 + i] * qvel[2]
        out[6 + i] = vb if i == 0 else -vb
    out[9], out[10], out[11] = qvel[3], -qvel[4], -qvel[5]


@njit(cache=True)
def twin_pose(x, out):
    """Pose (7,) of the FLU body in MuJoCo's z-up world from the NED/FRD state x: [T p, q_w, q_x, -q_y, -q_z] with
    q the quaternion of the ZYX angles (rotations_kernels.euler_to_quat) and T = diag(1, -1, -1)."""
    out[0], out[1], out[2] = x[0], -x[1], -x[2]
    rk.euler_to_quat(x[3], x[4], x[5], out[3:7])
    out[5], out[6] = -out[5], -out[6]

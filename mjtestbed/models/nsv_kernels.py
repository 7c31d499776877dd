"""Compiled per-call arithmetic of the NSV plant and its aerodynamics (numba, `@njit(cache=True)`).

The only implementation of the winged-cone fit evaluation, the coefficient build-up (reference §4.1), the c.g.
moment transfer, the attitude kinematics g_s omega of NP (13) and its inverse, the NP (7)-(12) right-hand side, the classical RK4 tick, the moment Jacobian (reference §5.2) and the
pose: `NSVModel`, `NSVPlant` and `FixedMachAero` (models/nsv.py, models/nsv_aero.py) own the buffers and call these.

Model parameter vector P (float64, `NSVModel.kp`), indices below; fit tensor BIG (28, 8, 8): fit k =
sum_{a, b} BIG[k, a, b] A^a d^b with A = alpha in deg and d the deflection (deg) of the row's surface SURFACE[k]
(rows: 11 alpha fits (no deflection, b = 0 only), 6 elevon fits at the right elevon, the same 6 at the left
elevon, 5 rudder fits; nsv_aero.FixedMachAero).
cnt (int64, (1,)): fit evaluations with alpha clamped into the fits' range.
"""

from __future__ import annotations

import math

import numpy as np
from mjtestbed.kernels import njit

DEG = math.pi / 180.0
NPOW = 8
NFIT = 28
# P layout
QS, QSB, QSC, XCG, B2V, C2V, MV, MGC, GCV, TG, ALO, AHI, SIN_AMP = range(13)
SCALE = 13              # 6 factors on C_L, C_D, C_Y, C_l, C_m, C_n
IC = 19                 # 10 inertia-combination coefficients (nsv.inertia_coefficients)
NP_ = 29
SURFACE = np.array([-1] * 11 + [0] * 6 + [1] * 6 + [2] * 5)     # surface of each fit row (-1: none)


@njit(cache=True)
def alpha_deg(alpha, P, cnt):
    """alpha (rad) in deg, clamped into the fits' range [P[ALO], P[AHI]] (clamps counted in cnt[0])."""
    a = alpha / DEG
    if a < P[ALO]:
        cnt[0] += 1
        return P[ALO]
    if a > P[AHI]:
        cnt[0] += 1
        return P[AHI]
    return a


@njit(cache=True, python=True)
def prepare(BIG, delta_deg, pre):
    """Contract BIG with held deflections (deg, (3,)): pre (28, 8) with fit k = sum_a pre[k, a] A^a."""
    surface = SURFACE
    for k in range(BIG.shape[0]):
        s = surface[k]
        for a in range(NPOW):
            if s < 0:
                pre[k, a] = BIG[k, a, 0]
                continue
            acc, v = 0.0, 1.0                      # v = delta^b
            for b in range(NPOW):
                acc += BIG[k, a, b] * v
                v *= delta_deg[s]
            pre[k, a] = acc


@njit(cache=True)
def fits(pre, a_deg, out):
    """out[k] = sum_a pre[k, a] A^a (all fits at one alpha, deg)."""
    for k in range(pre.shape[0]):
        acc = 0.0
        v = 1.0
        for a in range(NPOW):
            acc += pre[k, a] * v
            v *= a_deg
        out[k] = acc


@njit(cache=True)
def totals(v, beta, p, q, r, t, P, out):
    """Total coefficients out = (C_D, C_L, C_Y, C_l, C_m, C_n) (moments about the mrc) from the 28 fit values v,
    reference §4.1: the left elevon enters C_Y, C_l, C_n with a minus sign; rates non-dimensional p b/2V, q c/2V,
    r b/2V. Perturbation: factor P[SCALE + k] and 1 + A sin(t + k pi/3) (A = P[SIN_AMP]), k = 0..5 for C_L, C_D,
    C_Y, C_l, C_m, C_n."""
    ph, qh, rh = p * P[B2V], q * P[C2V], r * P[B2V]
    cl = v[0] + v[11] + v[17]
    cd = v[1] + v[12] + v[18] + v[23]
    cy = v[2] * beta + v[13] - v[19] + v[24]
    croll = v[3] * beta + v[14] - v[20] + v[25] + v[4] * ph + v[5] * rh
    cm = v[6] + v[15] + v[21] + v[26] + v[7] * qh
    cn = v[8] * beta + v[16] - v[22] + v[27] + v[9] * ph + v[10] * rh
    out[0], out[1], out[2] = cd * P[SCALE + 1], cl * P[SCALE], cy * P[SCALE + 2]
    out[3], out[4], out[5] = croll * P[SCALE + 3], cm * P[SCALE + 4], cn * P[SCALE + 5]
    a = P[SIN_AMP]
    if a != 0.0:
        ph3 = math.pi / 3.0
        out[0] *= 1 + a * math.sin(t + ph3)
        out[1] *= 1 + a * math.sin(t)
        out[2] *= 1 + a * math.sin(t + 2 * ph3)
        out[3] *= 1 + a * math.sin(t + 3 * ph3)
        out[4] *= 1 + a * math.sin(t + 4 * ph3)
        out[5] *= 1 + a * math.sin(t + 5 * ph3)


@njit(cache=True)
def forces_moments(alpha, c, P, out):
    """(D, L, Y, l, m, n) about the c.g. from total coefficients c (6,), reference §4.1, §8 item 4:
    m = m_mrc - x_cg Z with Z = -D sin(alpha) - L cos(alpha); n = n_mrc + x_cg Y."""
    qs = P[QS]
    d, lift, y = qs * c[0], qs * c[1], qs * c[2]
    z = -d * math.sin(alpha) - lift * math.cos(alpha)
    out[0], out[1], out[2] = d, lift, y
    out[3] = P[QSB] * c[3]
    out[4] = P[QSC] * c[4] - P[XCG] * z
    out[5] = P[QSB] * c[5] + P[XCG] * y


@njit(cache=True, python=True)
def fm_at(x, pre, t, P, cnt, v, c, out):
    """Forces and moments (6,) at state x (6,) with the deflections contracted in pre; v (28,), c (6,) scratch."""
    fits(pre, alpha_deg(x[0], P, cnt), v)
    totals(v, x[1], x[3], x[4], x[5], t, P, c)
    forces_moments(x[0], c, P, out)


@njit(cache=True, python=True)
def f_slow(x, lift, side, P, out):
    """f_s of NP (13): the force and gravity terms of NP (7)-(9) with T = 0, (3,) rad/s."""
    beta, mu = x[1], x[2]
    cb, tb = math.cos(beta), math.tan(beta)
    cmu, smu = math.cos(mu), math.sin(mu)
    mv, mgc, tg = P[MV], P[MGC], P[TG]
    out[0] = (-lift + mgc * cmu) / (mv * cb)                                                   # (7)
    out[1] = side * cb / mv + P[GCV] * smu                                                     # (8)
    out[2] = (lift * tg * smu + lift * tb + side * tg * cmu * cb - mgc * cmu * tb) / mv        # (9)


@njit(cache=True, python=True)
def f_fast_inertial(w, P, out):
    """Inertial coupling (omega x I omega) terms of NP (10)-(12) by reference §5: (3,) rad/s^2."""
    p, q, r = w[0], w[1], w[2]
    out[0] = P[IC] * q * r + P[IC + 1] * p * q                                                 # (10)
    out[1] = P[IC + 4] * p * r + P[IC + 5] * (r * r - p * p)                                   # (11)
    out[2] = P[IC + 7] * p * q + P[IC + 8] * q * r                                             # (12)


@njit(cache=True, python=True)
def moment_accel(m0, m1, m2, P, out):
    """I^-1 M via the g coefficients of reference §5 (the moment terms of NP (10)-(12)): (3,) rad/s^2."""
    out[0] = P[IC + 2] * m0 + P[IC + 3] * m2
    out[1] = P[IC + 6] * m1
    out[2] = P[IC + 3] * m0 + P[IC + 9] * m2


@njit(cache=True, python=True)
def kinematics(x, f0, f1, f2, out):
    """f + g_s omega of NP (13), the body-rate terms of NP (7)-(9) added to f = (f0, f1, f2) (f = 0: g_s omega
    alone), at x = [alpha, beta, mu, p, q, r] (6,): out (3,) rad/s."""
    alpha, beta, p, q, r = x[0], x[1], x[3], x[4], x[5]
    ca, sa, tb, cb = math.cos(alpha), math.sin(alpha), math.tan(beta), math.cos(beta)
    pr = p * ca + r * sa
    out[0] = f0 + q - tb * pr                                                                  # (7)
    out[1] = f1 + p * sa - r * ca                                                              # (8)
    out[2] = f2 + pr / cb                                                                      # (9)


@njit(cache=True)
def kinematics_inverse(alpha, beta, r0, r1, r2, out):
    """omega = g_s^-1 (r0, r1, r2) of NP (13) (analytic inverse, det g_s = -1/cos(beta)): out (3,) = [p, q, r]
    with g_s [p, q, r] = the rates (rad/s)."""
    ca, sa, sb, cb = math.cos(alpha), math.sin(alpha), math.sin(beta), math.cos(beta)
    out[0] = sa * r1 + ca * cb * r2
    out[1] = r0 + sb * r2
    out[2] = -ca * r1 + sa * cb * r2


@njit(cache=True, python=True)
def derivative(t, x, pre, dist, P, cnt, work, out):
    """Right-hand side of NP (7)-(12) (T = 0, constant inertia): state x (6,), deflections in pre, disturbance
    moments dist (3,) N m -> out (6,). work: scratch (>= 46,)."""
    v, c, f, g = work[0:28], work[28:34], work[34:40], work[40:46]
    fm_at(x, pre, t, P, cnt, v, c, f)
    kinematics(x, 0.0, 0.0, 0.0, out)
    f_slow(x, f[1], f[2], P, g)
    out[0], out[1], out[2] = out[0] + g[0], out[1] + g[1], out[2] + g[2]                        # (7)-(9)
    f_fast_inertial(x[3:6], P, g)
    g0, g1, g2 = g[0], g[1], g[2]
    moment_accel(f[3] + dist[0], f[4] + dist[1], f[5] + dist[2], P, g)
    out[3], out[4], out[5] = g0 + g[0], g1 + g[1], g2 + g[2]                                    # (10)-(12)


@njit(cache=True)
def air_data(alpha, beta, wn):
    """(V_a / V, alpha_a, beta_a) of the air-relative velocity: the body-axis velocity V (cos a cos b, sin b,
    sin a cos b) less the wind, wn (3,) its body components [u, v, w] over V (z down): alpha_a = atan2(w_r, u_r),
    beta_a = asin(v_r / |v_r|)."""
    cb = math.cos(beta)
    ur, vr, wr = math.cos(alpha) * cb - wn[0], math.sin(beta) - wn[1], math.sin(alpha) * cb - wn[2]
    va = math.sqrt(ur * ur + vr * vr + wr * wr)
    return va, math.atan2(wr, ur), math.asin(vr / va)


@njit(cache=True)
def wind_axes_turn(aa, ba, a, b, X, Y, Z):
    """A force given in the wind axes of (aa, ba) (X forward, Y right, Z down) in the wind axes of (a, b):
    R_wb(a, b) R_wb(aa, ba)^T [X, Y, Z] with R_wb the body-to-wind rotation (Stevens and Lewis)."""
    ca, sa, cb, sb = math.cos(aa), math.sin(aa), math.cos(ba), math.sin(ba)
    f0 = ca * cb * X - ca * sb * Y - sa * Z
    f1 = sb * X + cb * Y
    f2 = sa * cb * X - sa * sb * Y + ca * Z
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    return (ca * cb * f0 + sb * f1 + sa * cb * f2, -ca * sb * f0 + cb * f1 - sa * sb * f2, -sa * f0 + ca * f2)


@njit(cache=True)
def derivative_wind(t, x, pre, dist, P, cnt, work, wn, out):
    """derivative in the wind wn (3,) (body axes, over V; air_data): coefficients at the air-relative alpha_a,
    beta_a, dynamic pressure scaled by (V_a / V)^2 (the rate-damping terms keep V), lift and side force turned
    from the air-relative wind axes onto the inertial ones for NP (7)-(9); work (>= 52,) scratch."""
    v, c, f, g, xa = work[0:28], work[28:34], work[34:40], work[40:46], work[46:52]
    va, aa, ba = air_data(x[0], x[1], wn)
    for i in range(6):
        xa[i] = x[i]
    xa[0], xa[1] = aa, ba
    fm_at(xa, pre, t, P, cnt, v, c, f)
    q2 = va * va
    for i in range(6):
        f[i] *= q2
    _, side, z = wind_axes_turn(aa, ba, x[0], x[1], -f[0], f[2], -f[1])
    kinematics(x, 0.0, 0.0, 0.0, out)
    f_slow(x, -z, side, P, g)
    out[0], out[1], out[2] = out[0] + g[0], out[1] + g[1], out[2] + g[2]                        # (7)-(9)
    f_fast_inertial(x[3:6], P, g)
    g0, g1, g2 = g[0], g[1], g[2]
    moment_accel(f[3] + dist[0], f[4] + dist[1], f[5] + dist[2], P, g)
    out[3], out[4], out[5] = g0 + g[0], g1 + g[1], g2 + g[2]                                    # (10)-(12)


@njit(cache=True)
def rk4_tick(x, u, dist, t0, dt, n_sub, P, BIG, cnt, pre, work):
    """Advance x (6,) in place by dt s in n_sub classical RK4 steps, deflections u (3,) rad and disturbance moments
    dist (3,) N m held (zero-order hold). pre (28, 8), work (>= 80,) scratch."""
    d_deg = work[0:3]
    for i in range(3):
        d_deg[i] = u[i] / DEG
    prepare(BIG, d_deg, pre)
    k1, k2, k3, k4, xs, w = work[4:10], work[10:16], work[16:22], work[22:28], work[28:34], work[34:80]
    h = dt / n_sub
    for s in range(n_sub):
        t = t0 + s * h
        derivative(t, x, pre, dist, P, cnt, w, k1)
        for i in range(6):
            xs[i] = x[i] + 0.5 * h * k1[i]
        derivative(t + 0.5 * h, xs, pre, dist, P, cnt, w, k2)
        for i in range(6):
            xs[i] = x[i] + 0.5 * h * k2[i]
        derivative(t + 0.5 * h, xs, pre, dist, P, cnt, w, k3)
        for i in range(6):
            xs[i] = x[i] + h * k3[i]
        derivative(t + h, xs, pre, dist, P, cnt, w, k4)
        for i in range(6):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def rk4_tick_wind(x, u, dist, t0, dt, n_sub, P, BIG, cnt, pre, work, wind, wk):
    """Advance x (6,) in place by dt s in n_sub classical RK4 steps, deflections u (3,) rad and disturbance moments
    dist (3,) N m held (zero-order hold), in the wind: each step in its row wind[wk[0]] (body-axis wind over V;
    derivative_wind; the last row beyond the end, wk[0] advances per step). pre (28, 8), work (>= 86,) scratch.
    The still-air tick stays rk4_tick, so the plant without wind runs the code it always ran."""
    d_deg = work[0:3]
    for i in range(3):
        d_deg[i] = u[i] / DEG
    prepare(BIG, d_deg, pre)
    k1, k2, k3, k4, xs, w = work[4:10], work[10:16], work[16:22], work[22:28], work[28:34], work[34:86]
    h = dt / n_sub
    last = wind.shape[0] - 1
    for s in range(n_sub):
        t = t0 + s * h
        wn = wind[min(wk[0], last)]
        wk[0] += 1
        derivative_wind(t, x, pre, dist, P, cnt, w, wn, k1)
        for i in range(6):
            xs[i] = x[i] + 0.5 * h * k1[i]
        derivative_wind(t + 0.5 * h, xs, pre, dist, P, cnt, w, wn, k2)
        for i in range(6):
            xs[i] = x[i] + 0.5 * h * k2[i]
        derivative_wind(t + 0.5 * h, xs, pre, dist, P, cnt, w, wn, k3)
        for i in range(6):
            xs[i] = x[i] + h * k3[i]
        derivative_wind(t + h, xs, pre, dist, P, cnt, w, wn, k4)
        for i in range(6):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def jacobian(alpha, sl, P, out):
    """d(l, m, n)/d(delta_a, delta_e, delta_r) (N m/rad) at delta = 0 from the fits' deflection slopes sl (28,) per
    deg at alpha (reference §5.2 with the c.g. transfer; the left elevon's C_Y, C_l, C_n slopes enter negated).
    Perturbation factors applied, out (3, 3)."""
    qsb, qsc, xq = P[QSB] / DEG, P[QSC] / DEG, P[XCG] * P[QS] / DEG
    k0, k1, k2, k3, k4, k5 = P[SCALE], P[SCALE + 1], P[SCALE + 2], P[SCALE + 3], P[SCALE + 4], P[SCALE + 5]
    ca, sa = math.cos(alpha), math.sin(alpha)
    for j in range(2):                     # right, left elevon
        sgn, off = (1.0, 11) if j == 0 else (-1.0, 17)
        cl, cd, cy, croll, cm, cn = sl[off], sl[off + 1], sl[off + 2], sl[off + 3], sl[off + 4], sl[off + 5]
        out[0, j] = qsb * sgn * croll * k3
        out[1, j] = qsc * cm * k4 + xq * (cd * k1 * sa + cl * k0 * ca)
        out[2, j] = qsb * sgn * cn * k5 + xq * sgn * cy * k2
    cd, cy, croll, cm, cn = sl[23], sl[24], sl[25], sl[26], sl[27]
    out[0, 2] = qsb * croll * k3
    out[1, 2] = qsc * cm * k4 + xq * cd * k1 * sa
    out[2, 2] = qsb * cn * k5 + xq * cy * k2


@njit(cache=True)
def controller_terms(x, delta_prev, P, BIG, PZS, cnt, pre, work, fm_prev, m0, B):
    """What a model-based controller needs at state x (6,) with the last deflections delta_prev (3,) rad, at t = 0:
    fm_prev (6,) = (D, L, Y, l, m, n) at delta_prev, m0 (3,) = (l, m, n) at delta = 0, B (3, 3) = jacobian at
    delta = 0. PZS (56, 8): BIG contracted with zero deflections (rows 0..27) and with the unit slope (28..55)."""
    a = alpha_deg(x[0], P, cnt)
    d_deg, v, c, f, zs = work[0:3], work[3:31], work[31:37], work[37:43], work[43:99]
    for i in range(3):
        d_deg[i] = delta_prev[i] / DEG
    prepare(BIG, d_deg, pre)
    fits(pre, a, v)
    totals(v, x[1], x[3], x[4], x[5], 0.0, P, c)
    forces_moments(x[0], c, P, fm_prev)
    fits(PZS, a, zs)
    totals(zs[0:28], x[1], x[3], x[4], x[5], 0.0, P, c)
    forces_moments(x[0], c, P, f)
    m0[0], m0[1], m0[2] = f[3], f[4], f[5]
    jacobian(x[0], zs[28:56], P, B)


@njit(cache=True)
def qmul(pw, px, py, pz, qw, qx, qy, qz):
    """Hamilton product of quaternions (w, x, y, z) given by their components, as a 4-tuple."""
    return (pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw)


@njit(cache=True)
def pose(x, t, Q, out):
    """z-up render pose out (7,) = position (3,), quaternion w-first (4,) (NSVPlant.pose). Q (9,): q_z(chi) q_y(gamma)
    (4), V, h, cos(gamma) cos(chi), cos(gamma) sin(chi), sin(gamma)."""
    a, b, mu = x[0], x[1], x[2]
    q = qmul(Q[0], Q[1], Q[2], Q[3], math.cos(mu / 2), math.sin(mu / 2), 0.0, 0.0)
    q = qmul(q[0], q[1], q[2], q[3], math.cos(b / 2), 0.0, 0.0, -math.sin(b / 2))
    q = qmul(q[0], q[1], q[2], q[3], math.cos(a / 2), 0.0, math.sin(a / 2), 0.0)
    sgn = 1.0 if q[0] >= 0 else -1.0          # conjugation by T = diag(1, -1, -1): (w, x, y, z) -> (w, x, -y, -z)
    out[3], out[4], out[5], out[6] = sgn * q[0], sgn * q[1], -sgn * q[2], -sgn * q[3]
    vt = Q[4] * t
    out[0], out[1], out[2] = vt * Q[6], -vt * Q[7], Q[5] + vt * Q[8]

"""Compiled arithmetic of the FAHV plant (numba, `@njit(cache=True)`): the curve-fit forces TP (7)-(11), the
right-hand side TP (1)-(6), the actuator saturation, the RK4 tick, the output and the pose.

The only implementation of these equations: `FahvPlant`, `trim` and `calibrate_modal_loads` (models/fahv.py) and the
scheme's control-oriented model (controllers/fahv_kernels.py) call them. Parameters come packed in one float64
vector P (`models.fahv.params_vector`), indices below; units ft, s, slug, lbf, rad, per unit span.
State x (12,): the 11 states of models/fahv.py plus the down-range distance x_r (ft, rendering only).
Wind (models/turbulence.py): wind (N, 3) the air mass's velocity in body axes [u, v, w] (ft/s; x forward, z down)
per physics step (0 rows: none, the plant as written), wk (int64 (1,)) the physics steps taken since reset; only
u and w enter the longitudinal model.
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit

# P layout
(MASS, IYY, S, CBAR, ZT, G, RHO0, H0, HS, HMIN, HMAX, KEC, FLEX,
 CL_A, CL_DE, CL_DC, CL_0,
 CD_A2, CD_A, CD_DE2, CD_DE, CD_DC2, CD_DC, CD_0,
 CM_A2, CM_A, CM_0, CM_DE, CM_DC,
 CT_PA3, CT_PA2, CT_PA, CT_P, CT_3, CT_2, CT_1, CT_0, PHI_LO, PHI_HI, DE_LIM) = range(40)
CL_ETA, CD_ETA, CM_ETA, CT_ETA = 40, 43, 46, 49      # 3 each, zero for the rigid plant
W2, C2ZW, NMOD = 52, 55, 58                          # omega_i^2, 2 zeta_i omega_i, n_i (3 each)
NP_ = 61
NX = 12
NWORK = 5 * NX


@njit(cache=True, python=True)
def forces(P, V, h, alpha, phi, de, e1, e2, e3, out):
    """out (8,) = [qbar psf, L, D, T lbf/ft, M lbf ft/ft, N1, N2, N3 1/s^2] of TP (7)-(11); canard delta_c = k_ec
    delta_e; the modal loads in the assumed form N_i = qbar S n_i C_L,rigid (models/fahv_params.py)."""
    qbar = 0.5 * P[RHO0] * math.exp(-(h - P[H0]) / P[HS]) * V * V
    qS = qbar * P[S]
    dc = P[KEC] * de
    a2 = alpha * alpha
    a3 = a2 * alpha
    cle, cde, cme, cte = CL_ETA, CD_ETA, CM_ETA, CT_ETA
    CLr = P[CL_A] * alpha + P[CL_DE] * de + P[CL_DC] * dc + P[CL_0]
    CL = CLr + P[cle] * e1 + P[cle + 1] * e2 + P[cle + 2] * e3                                         # (7)
    CD = (P[CD_A2] * a2 + P[CD_A] * alpha + P[CD_DE2] * de * de + P[CD_DE] * de + P[CD_DC2] * dc * dc
          + P[CD_DC] * dc + P[CD_0] + P[cde] * e1 + P[cde + 1] * e2 + P[cde + 2] * e3)                  # (8)
    CM = (P[CM_A2] * a2 + P[CM_A] * alpha + P[CM_DE] * de + P[CM_DC] * dc + P[CM_0]
          + P[cme] * e1 + P[cme + 1] * e2 + P[cme + 2] * e3)                                             # (10)
    CT = ((P[CT_PA3] * a3 + P[CT_PA2] * a2 + P[CT_PA] * alpha + P[CT_P]) * phi
          + P[CT_3] * a3 + P[CT_2] * a2 + P[CT_1] * alpha + P[CT_0] + P[cte] * e1 + P[cte + 1] * e2
          + P[cte + 2] * e3)                                                                             # (9)
    T = qS * CT
    out[0] = qbar
    out[1] = qS * CL
    out[2] = qS * CD
    out[3] = T
    out[4] = P[ZT] * T + qS * P[CBAR] * CM
    flex = P[FLEX] != 0.0
    for i in range(3):                                                                                   # (11)
        out[5 + i] = qS * P[NMOD + i] * CLr if flex else 0.0


@njit(cache=True, python=True)
def rhs(P, x, phi, de, f, out):
    """out (12,) = x' of TP (1)-(6) plus x_r' = V cos(gamma), inputs held (not saturated); f (8,) scratch."""
    forces(P, x[0], x[1], x[3], phi, de, x[5], x[7], x[9], f)
    motion(P, x, f[1], f[2], f[3], f[4], f, out)


@njit(cache=True)
def motion(P, x, L, D, T, M, f, out):
    """out (12,) = x' of TP (1)-(6) plus x_r' = V cos(gamma) for lift L, drag D (along and across the flight
    path), thrust T and moment M; the modal forces in f[5:8]."""
    V, gam, alpha, q = x[0], x[2], x[3], x[4]
    m, g = P[MASS], P[G]
    sg, cg = math.sin(gam), math.cos(gam)
    sa, ca = math.sin(alpha), math.cos(alpha)
    gdot = (L + T * sa) / (m * V) - g * cg / V                   # (3)
    out[0] = (T * ca - D) / m - g * sg                           # (1)
    out[1] = V * sg                                              # (2)
    out[2] = gdot
    out[3] = q - gdot                                            # (4)
    out[4] = M / P[IYY]                                          # (5)
    flex = P[FLEX] != 0.0
    for i in range(3):                                           # (6), with omega_i^2 (docs/assumptions/fahv.md)
        e, ed = x[5 + 2 * i], x[6 + 2 * i]
        out[5 + 2 * i] = ed if flex else 0.0
        out[6 + 2 * i] = -P[C2ZW + i] * ed - P[W2 + i] * e + f[5 + i] if flex else 0.0
    out[11] = V * cg


@njit(cache=True)
def air_data(V, alpha, wu, ww):
    """(V_a ft/s, alpha_a rad) of the air-relative velocity: the body-axis velocity (V cos alpha, V sin alpha)
    less the wind's body components (wu, ww) ft/s (z down): alpha_a = atan2(V sin alpha - ww, V cos alpha - wu),
    so an upward gust -ww raises alpha by -ww/V to first order."""
    ur, wr = V * math.cos(alpha) - wu, V * math.sin(alpha) - ww
    return math.sqrt(ur * ur + wr * wr), math.atan2(wr, ur)


@njit(cache=True)
def rhs_wind(P, x, phi, de, wu, ww, f, out):
    """rhs in the wind (wu, ww) ft/s: the forces (7)-(11) at the air-relative airspeed and angle of attack
    (air_data), lift and drag (normal and opposite to the air-relative velocity) turned by dalpha = alpha_a -
    alpha onto the inertial flight path: L' = L cos dalpha + D sin dalpha, D' = D cos dalpha - L sin dalpha; the
    thrust stays body-fixed."""
    Va, aa = air_data(x[0], x[3], wu, ww)
    forces(P, Va, x[1], aa, phi, de, x[5], x[7], x[9], f)
    da = aa - x[3]
    c, s = math.cos(da), math.sin(da)
    motion(P, x, f[1] * c + f[2] * s, f[2] * c - f[1] * s, f[3], f[4], f, out)


@njit(cache=True)
def saturate(P, phi, de):
    """(phi, delta_e) clipped to the actuator limits."""
    lo, hi, dl = P[PHI_LO], P[PHI_HI], P[DE_LIM]
    return min(max(phi, lo), hi), min(max(de, -dl), dl)


@njit(cache=True)
def rk4_tick(P, x, u, dt, n_sub, work):
    """Advance x (12,) in place by dt s in n_sub classical RK4 steps with u = [phi, delta_e] saturated and held.
    A substep is skipped (and the rest) once h leaves [h_min, h_max] or V <= 0; h is then set to NaN (the
    atmosphere model is not extrapolated: the caller's envelope check stops the run). work (NWORK + 8,) scratch."""
    phi, de = saturate(P, u[0], u[1])
    k1, k2, k3, k4, xs, f = (work[0:NX], work[NX:2 * NX], work[2 * NX:3 * NX], work[3 * NX:4 * NX],
                             work[4 * NX:5 * NX], work[5 * NX:5 * NX + 8])
    h = dt / n_sub
    hmin, hmax = P[HMIN], P[HMAX]
    for _ in range(n_sub):
        if not (hmin <= x[1] <= hmax) or x[0] <= 0.0:
            break
        rhs(P, x, phi, de, f, k1)
        for i in range(NX):
            xs[i] = x[i] + 0.5 * h * k1[i]
        rhs(P, xs, phi, de, f, k2)
        for i in range(NX):
            xs[i] = x[i] + 0.5 * h * k2[i]
        rhs(P, xs, phi, de, f, k3)
        for i in range(NX):
            xs[i] = x[i] + h * k3[i]
        rhs(P, xs, phi, de, f, k4)
        h6 = h / 6.0
        for i in range(NX):
            x[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    if not (hmin <= x[1] <= hmax):
        x[1] = math.nan


@njit(cache=True)
def rk4_tick_wind(P, x, u, dt, n_sub, work, wind, wk):
    """rk4_tick in the wind: each step in its wind row wind[wk[0]] (rhs_wind; the last row beyond the end, wk[0]
    advances per step). The still-air tick stays rk4_tick, so the plant without wind runs the code it always ran.
    A substep is skipped (and the rest) once h leaves [h_min, h_max] or V <= 0; h is then set to NaN (the
    atmosphere model is not extrapolated: the caller's envelope check stops the run). work (NWORK + 8,) scratch."""
    phi, de = saturate(P, u[0], u[1])
    k1, k2, k3, k4, xs, f = (work[0:NX], work[NX:2 * NX], work[2 * NX:3 * NX], work[3 * NX:4 * NX],
                             work[4 * NX:5 * NX], work[5 * NX:5 * NX + 8])
    h = dt / n_sub
    hmin, hmax = P[HMIN], P[HMAX]
    last = wind.shape[0] - 1
    for _ in range(n_sub):
        if not (hmin <= x[1] <= hmax) or x[0] <= 0.0:
            break
        row = min(wk[0], last)
        wu, ww = wind[row, 0], wind[row, 2]
        wk[0] += 1
        rhs_wind(P, x, phi, de, wu, ww, f, k1)
        for i in range(NX):
            xs[i] = x[i] + 0.5 * h * k1[i]
        rhs_wind(P, xs, phi, de, wu, ww, f, k2)
        for i in range(NX):
            xs[i] = x[i] + 0.5 * h * k2[i]
        rhs_wind(P, xs, phi, de, wu, ww, f, k3)
        for i in range(NX):
            xs[i] = x[i] + h * k3[i]
        rhs_wind(P, xs, phi, de, wu, ww, f, k4)
        h6 = h / 6.0
        for i in range(NX):
            x[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    if not (hmin <= x[1] <= hmax):
        x[1] = math.nan


@njit(cache=True)
def output(x, measure_hdot, out):
    """out = [V, h, q] (3,), or [V, h, q, hdot = V sin(gamma)] (4,) with measure_hdot."""
    out[0], out[1], out[2] = x[0], x[1], x[4]
    if measure_hdot:
        out[3] = x[0] * math.sin(x[2])


@njit(cache=True)
def pose(x, h0, scale, out):
    """out (7,) = position [x_r, 0, h - h0] * scale, quaternion (w-first) of the pitch gamma + alpha nose-up about
    the z-up, y-left frame's -y axis (rotations.euler_to_quat(0, -theta, 0))."""
    out[0], out[1], out[2] = x[11] * scale, 0.0 * scale, (x[1] - h0) * scale
    half = -(x[2] + x[3]) / 2
    out[3], out[4], out[5], out[6] = math.cos(half), 0.0, math.sin(half), 0.0

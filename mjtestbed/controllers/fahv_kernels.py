"""Compiled control tick of the FAHV schemes `it2-observer-cfb` / `luenberger-cfb` (numba; equations in
controllers/fahv_cfb.py): the control-oriented model of TP Sec. 3, laws (41), (42), (46), (50), (55), the
compensating signals (44), (48), (52), the command filters and the measurement low-pass. The only implementation;
`NominalModel` and `FahvCfbScheme` own the buffers and call these.

Scheme state X (NX,), gains G (NG,): indices below (flags as 0.0 / 1.0). Model parameters P: models/fahv_kernels.py.
Signal buffer sig (NSIG,): the layout of FahvCfbScheme, written once per tick before the internal states advance.
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit
from mjtestbed.models import fahv_kernels as mk
from mjtestbed.observers import fahv_observer_kernels as ok
from mjtestbed.observers import it2_fuzzy_kernels as fk

# state: observer [gamma_hat, alpha_hat], command filters alpha_d, q_d [x1, x2], hdot differentiator
# [x1, x2, h_prev], xi [gamma, alpha, q], int e_h, last applied u [phi, delta_e], first-tick flag, filtered y
X_OBS, X_FA, X_FQ, X_HD, X_XI, X_INT, X_U, X_FIRST, X_YF = 0, 2, 4, 6, 9, 12, 13, 15, 16
NX = 19
# gains
(K_H, K_V, K_I, K_ALPHA, K_GAMMA, K_Q, KAPPA, ETA_V, ETA_G, ETA_A, ETA_Q, A_LO, A_HI, QD_MAX, GD_MAX, DT, IT2,
 HDOT_SENSOR, LOWPASS, BETA, SIGMA, LSCALE) = range(22)
LP = 22                 # 3 low-pass factors exp(-w dt) of [V, h, q]
L_OBS = 25              # [l_gamma, l_alpha]
C_FA, C_FQ, C_HD = 27, 33, 39     # filter coefficients (observers/fahv_observer_kernels.py), 6 each
NG = 45
NSIG = 30
SIG_THETA = 26          # theta_norm (4) at the end of the signal buffer


@njit(cache=True)
def nominal_qS(P, V, h):
    """qbar S (lbf/ft) with h clamped into the atmosphere model's range."""
    h = min(max(h, P[mk.HMIN]), P[mk.HMAX])
    return 0.5 * P[mk.RHO0] * math.exp(-(h - P[mk.H0]) / P[mk.HS]) * V * V * P[mk.S]


@njit(cache=True)
def nominal_gains(P, V, h):
    """(g_V, g_gamma, g_q) of TP Sec. 3 (ft/s^2 per unit phi, 1/s, rad/s^2 per rad)."""
    qS = nominal_qS(P, V, h)
    return (qS * P[mk.CT_P] / P[mk.MASS], qS * P[mk.CL_A] / (P[mk.MASS] * V),
            qS * P[mk.CBAR] * (P[mk.CM_DE] + P[mk.KEC] * P[mk.CM_DC]) / P[mk.IYY])


@njit(cache=True)
def nominal_f(P, V, h, gamma, alpha, phi, de):
    """(f_V, f_gamma, f_alpha, f_q) of TP Sec. 3, (12)-(16), eta terms dropped; f_V's phi part with the sign that
    makes (12) equal (1) (docs/assumptions/fahv.md)."""
    qS = nominal_qS(P, V, h)
    m = P[mk.MASS]
    dc = P[mk.KEC] * de
    a2 = alpha * alpha
    a3 = a2 * alpha
    CTphi_a = P[mk.CT_PA3] * a3 + P[mk.CT_PA2] * a2 + P[mk.CT_PA] * alpha + P[mk.CT_P]
    CT_a = P[mk.CT_3] * a3 + P[mk.CT_2] * a2 + P[mk.CT_1] * alpha + P[mk.CT_0]
    CD = (P[mk.CD_A2] * a2 + P[mk.CD_A] * alpha + P[mk.CD_DE2] * de * de + P[mk.CD_DE] * de
          + P[mk.CD_DC2] * dc * dc + P[mk.CD_DC] * dc + P[mk.CD_0])
    fV = qS / m * (CT_a + (CTphi_a - P[mk.CT_P]) * phi - CD) - P[mk.G] * gamma
    fg = qS / (m * V) * (P[mk.CL_DE] * de + P[mk.CL_DC] * dc + P[mk.CL_0]) - P[mk.G] / V
    fq = qS / P[mk.IYY] * (P[mk.ZT] * (CTphi_a * phi + CT_a)
                           + P[mk.CBAR] * (P[mk.CM_A2] * a2 + P[mk.CM_A] * alpha + P[mk.CM_0]))
    return fV, fg, -fg, fq


@njit(cache=True)
def _clip(v, lo, hi):
    return min(max(v, lo), hi)


@njit(cache=True)
def scheme_step(y, ref, X, G, P, sig, u,
                box2, c2, ni2, e2, xl2, xr2, phi2, thB, thpB, scB,
                box3, c3, ni3, e3, xl3, xr3, phi3, thV, thpV, scV, work):
    """One control tick: y = [V, h, q] or [V, h, q, hdot] (ft/s, ft, rad/s), ref (5,) -> u = [phi, delta_e]
    saturated. IT2 systems (observers/it2_fuzzy_kernels.py): x_k = [V, alpha_hat] (box2 ... phi2, the bank thB
    (3, M2) of F_gamma, F_alpha, F_q) and x_V = [x_k, gamma_hat] (box3 ... phi3, thV (1, M3) of F_V); unused (any
    shapes) with the nominal estimator. work (>= 8,) scratch."""
    V, h, q = y[0], y[1], y[2]
    h_raw = h
    if G[LOWPASS] != 0.0:                                   # first-order low-pass of the measurements
        for i in range(3):
            a = G[LP + i]
            X[X_YF + i] = a * X[X_YF + i] + (1.0 - a) * y[i]
        V, h, q = X[X_YF], X[X_YF + 1], X[X_YF + 2]
    Vd, Vd_dot, hd, hd_dot, hd_ddot = ref[0], ref[1], ref[2], ref[3], ref[4]
    gV, gg, gq = nominal_gains(P, V, h)
    ga = 1.0
    gh, ah = X[X_OBS], X[X_OBS + 1]
    if G[HDOT_SENSOR] != 0.0:
        hdot = y[3]
    else:
        ok.hdot_update(G[C_HD:C_HD + 6], X[X_HD:X_HD + 3], G[DT], h_raw)
        hdot = X[X_HD]
    nu = hdot / V - gh                                      # innovation of (27)-(28)
    it2 = G[IT2] != 0.0
    if it2:                                                 # IT2 fuzzy estimates (18)
        work[0], work[1] = V, ah
        fk.basis(work[0:2], box2, c2, ni2, G[LSCALE], e2, xl2, xr2, phi2)
        fk.evaluate(thB, scB, phi2, work[2:5])
        Fg, Fa, Fq = work[2], work[3], work[4]
        fk.basis_extend(e2, gh, box3, c3, ni3, G[LSCALE], e3, xl3, xr3, phi3)
        fk.evaluate(thV, scV, phi3, work[5:6])
        FV = work[5]
    else:                                                   # nominal model (baseline)
        FV, Fg, Fa, Fq = nominal_f(P, V, h, gh, ah, X[X_U], X[X_U + 1])
    # (41) altitude -> gamma_d and its derivative (analytic, with hdot ~ V sin(gamma_hat), Vdot ~ V_d')
    int_eh = X[X_INT]
    e_h = h - hd
    gd_max = G[GD_MAX]
    s = (-G[K_H] * e_h - G[K_I] * int_eh + hd_dot) / V
    if abs(s) < math.sin(gd_max):
        gam_d = math.asin(s)
        s_dot = (-G[K_H] * (V * math.sin(gh) - hd_dot) - G[K_I] * e_h + hd_ddot) / V - s * Vd_dot / V
        gam_d_dot = s_dot / math.cos(gam_d)
    else:
        gam_d = math.copysign(gd_max, s)
        gam_d_dot = 0.0
    kap = G[KAPPA]
    ebV, ebg, eba, ebq = G[ETA_V], G[ETA_G], G[ETA_A], G[ETA_Q]
    xg, xa, xq = X[X_XI], X[X_XI + 1], X[X_XI + 2]
    l_g, l_a = G[L_OBS], G[L_OBS + 1]
    # Step 1 (42)
    e_g = gh - gam_d
    eb_g = e_g - xg
    a_d0 = (-G[K_GAMMA] * e_g - Fg - l_g * nu + gam_d_dot - ebg * math.tanh(ebg * eb_g / kap)) / gg
    a_in = _clip(a_d0, G[A_LO], G[A_HI])
    first = X[X_FIRST] != 0.0
    if first:                                               # command filters start at their first input
        X[X_FA], X[X_FA + 1] = a_in, 0.0
    a_d, a_d_dot = X[X_FA], X[X_FA + 1]
    # Step 2 (46)
    e_a = ah - a_d
    eb_a = e_a - xa
    q_d0 = (-G[K_ALPHA] * e_a - Fa + gg * ah - l_a * nu + a_d_dot - eba * math.tanh(eba * eb_a / kap)
            - gg * e_g) / ga
    q_in = _clip(q_d0, -G[QD_MAX], G[QD_MAX])
    if first:
        X[X_FQ], X[X_FQ + 1] = q_in, 0.0
        X[X_FIRST] = 0.0
    q_d, q_d_dot = X[X_FQ], X[X_FQ + 1]
    # Step 3 (50)
    e_q = q - q_d
    eb_q = e_q - xq
    de_cmd = (-G[K_Q] * e_q - Fq + q_d_dot - ebq * math.tanh(ebq * eb_q / kap) - ga * e_a) / gq
    # velocity (55)
    e_V = V - Vd
    phi_cmd = (-G[K_V] * e_V - FV + Vd_dot - ebV * math.tanh(ebV * e_V / kap)) / gV
    phi, de = mk.saturate(P, phi_cmd, de_cmd)
    u[0], u[1] = phi, de
    X[X_U], X[X_U + 1] = phi, de
    vals = (gh, ah, e_V, e_h, e_g, e_a, e_q, eb_g, eb_a, eb_q, xg, xa, xq, gam_d, a_d, q_d, FV, Fg, Fa, Fq,
            phi_cmd, de_cmd, hdot, gV, gg, gq)
    for i in range(SIG_THETA):
        sig[i] = vals[i]
    dt = G[DT]
    if it2:
        fk.norms(thV, sig[SIG_THETA:SIG_THETA + 1])
        fk.norms(thB, sig[SIG_THETA + 1:SIG_THETA + 4])
        # adaptive laws (56) and (43), (47), (51)
        work[6] = e_V
        fk.adapt(thV, thpV, G[BETA], G[SIGMA], work[6:7], phi3, dt)
        work[2], work[3], work[4] = eb_g, eb_a, eb_q
        fk.adapt(thB, thpB, G[BETA], G[SIGMA], work[2:5], phi2, dt)
    # advance the internal states over the tick (forward Euler; the command filters exactly)
    ok.observer_step(G[L_OBS:L_OBS + 2], X[X_OBS:X_OBS + 2], dt, Fg, Fa, gg, ga, q, nu)      # (27)-(28)
    X[X_XI] = xg + dt * (-G[K_GAMMA] * xg + gg * xa + gg * (a_d - a_d0))                   # (44)
    X[X_XI + 1] = xa + dt * (-G[K_ALPHA] * xa - gg * xg + ga * xq + ga * (q_d - q_d0))     # (48)
    X[X_XI + 2] = xq + dt * (-G[K_Q] * xq - ga * xa)                                       # (52)
    X[X_INT] = int_eh + dt * e_h
    ok.filter_update(G[C_FA:C_FA + 6], X[X_FA:X_FA + 2], a_in)
    ok.filter_update(G[C_FQ:C_FQ + 6], X[X_FQ:X_FQ + 2], q_in)

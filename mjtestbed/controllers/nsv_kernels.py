"""Compiled control tick of the NSV schemes `fuzzy-ado-tsm` / `tsm` (numba; equations in controllers/nsv_tsm.py).

The only implementation of the slow law (28), (35), the command filter, the fast law (45) (as printed or completed),
the allocation and the anti-windup; `NSVTerminalSliding` owns the buffers and calls `scheme_step`.

Scheme state X (float64, (NX,)), gains G (NG,): indices below. Signals buffer sig (NSIG,): the 3-vectors of
SIGNAL_VECTORS then the scalars of SIGNAL_SCALARS, written once per tick before the integrators advance; sat (3,)
bool: which allocation outputs saturated.
"""

from __future__ import annotations

from mjtestbed.kernels import njit

from mjtestbed.models import nsv_kernels as mk
from mjtestbed.observers import fuzzy_ado_kernels as ok
from mjtestbed.observers.fuzzy_ado_kernels import pw

SIGNAL_VECTORS = ("Omega_c", "Omega_e", "Pi", "omega_c", "omega_d", "omega_d_dot", "omega_e", "S", "d_hat_s",
                  "d_hat_f", "d_hat", "M_c", "M_applied", "delta_cmd", "f_s", "f_f", "known_s", "known_f")
SIGNAL_SCALARS = ("pi_hat", "ups_hat", "lambda_hat", "rho_hat")
NSIG = 3 * len(SIGNAL_VECTORS) + len(SIGNAL_SCALARS)
# state
X_INT_S, X_INT_F, X_OMD, X_DELTA, X_FIRST = 0, 3, 6, 9, 12
NX = 13
# gains (flags as 0.0 / 1.0)
(C1, C2, Z1, Z2, B1, B2, J1, J2, E1, E2, EF, K_CF, LIM, DT, COMPLETED, FAST_INT, COMP_SLOW, COMP_FAST, AW_SLOW,
 AW_FAST) = range(20)
INERTIA = 20            # 9 values, row-major nominal inertia (N m per rad/s^2)
NG = 29


@njit(cache=True)
def solve3(a, b0, b1, b2, out):
    """Solve the 3x3 system a x = b by Cramer's rule into out (3,); ZeroDivisionError when a is singular."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = (a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2], a[2, 0],
                                                   a[2, 1], a[2, 2])
    c00, c01, c02 = a11 * a22 - a12 * a21, a12 * a20 - a10 * a22, a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    if det == 0.0:
        raise ZeroDivisionError("allocation: singular control Jacobian")
    out[0] = (b0 * c00 + b1 * (a02 * a21 - a01 * a22) + b2 * (a01 * a12 - a02 * a11)) / det
    out[1] = (b0 * c01 + b1 * (a00 * a22 - a02 * a20) + b2 * (a02 * a10 - a00 * a12)) / det
    out[2] = (b0 * c02 + b1 * (a01 * a20 - a00 * a21) + b2 * (a00 * a11 - a01 * a10)) / det


@njit(cache=True)
def scheme_step(y, ref, X, G, sig, sat, u,
                S, SP, s_theta, s_xi, s_c, s_k, s_mu,
                F, FP, f_theta, f_xi, f_c, f_k, f_mu,
                P, BIG, PZS, cnt, pre, work, B):
    """One control tick: measured y = [alpha, beta, mu, p, q, r] (6,), reference (9,) -> deflections u (3,) rad.
    Observers: slow (S, SP, weights, basis centres s_c, inverse widths s_k, membership scratch), fast likewise;
    nominal model (P, BIG, PZS, cnt, pre, work (>= 160,)) as in models/nsv_kernels.py; B (3, 3) scratch for the
    moment Jacobian."""
    al, be, mu, p, q, r = y[0], y[1], y[2], y[3], y[4], y[5]
    ac, bc, mc, acd, bcd, mcd = ref[0], ref[1], ref[2], ref[3], ref[4], ref[5]
    fm_prev, m0, fs, tmp, sol = work[100:106], work[106:109], work[109:112], work[112:115], work[115:118]
    # nominal model terms: f_s, g_s of NP (13); f_f = inertial coupling + I^-1 M_aero(delta = 0), g_f = I^-1 (14)
    mk.controller_terms(y, X[X_DELTA:X_DELTA + 3], P, BIG, PZS, cnt, pre, work, fm_prev, m0, B)
    mk.f_slow(y, fm_prev[1], fm_prev[2], P, fs)
    fs0, fs1, fs2 = fs[0], fs[1], fs[2]
    mk.kinematics(y, fs0, fs1, fs2, tmp)
    ks0, ks1, ks2 = tmp[0], tmp[1], tmp[2]                                              # known_s = f_s + g_s omega
    mk.f_fast_inertial(y[3:6], P, tmp)
    ff0, ff1, ff2 = tmp[0], tmp[1], tmp[2]
    mk.moment_accel(m0[0], m0[1], m0[2], P, tmp)
    ff0, ff1, ff2 = ff0 + tmp[0], ff1 + tmp[1], ff2 + tmp[2]
    # slow loop: observer (23)-(25), surface (28), law (35)
    xn_s = ok.basis_terms(y[0:3], s_c, s_k, s_mu, s_theta, s_xi, SP[ok.S_RATE], tmp)
    ok.slow_update(S, SP, al, be, mu, xn_s, tmp)
    ds0, ds1, ds2 = S[ok.S_D], S[ok.S_D + 1], S[ok.S_D + 2]
    e1, e2 = G[E1], G[E2]
    oe0, oe1, oe2 = al - ac, be - bc, mu - mc
    pe0, pe1, pe2 = pw(oe0, e1), pw(oe1, e1), pw(oe2, e1)
    is0, is1, is2 = X[X_INT_S], X[X_INT_S + 1], X[X_INT_S + 2]
    pi0, pi1, pi2 = oe0 + is0, oe1 + is1, oe2 + is2                                     # (28)
    c1, c2, z1, z2 = G[C1], G[C2], G[Z1], G[Z2]
    v0 = -fs0 - c1 * oe0 - c2 * pe0 + acd - z1 * pi0 - z2 * pw(pi0, e2)                  # (35)
    v1 = -fs1 - c1 * oe1 - c2 * pe1 + bcd - z1 * pi1 - z2 * pw(pi1, e2)
    v2 = -fs2 - c1 * oe2 - c2 * pe2 + mcd - z1 * pi2 - z2 * pw(pi2, e2)
    if G[COMP_SLOW] != 0.0:
        v0, v1, v2 = v0 - ds0, v1 - ds1, v2 - ds2
    mk.kinematics_inverse(al, be, v0, v1, v2, tmp)
    oc0, oc1, oc2 = tmp[0], tmp[1], tmp[2]                                              # g_s^-1 v
    if X[X_FIRST] != 0.0:
        X[X_OMD], X[X_OMD + 1], X[X_OMD + 2] = oc0, oc1, oc2
        X[X_FIRST] = 0.0
    od0, od1, od2 = X[X_OMD], X[X_OMD + 1], X[X_OMD + 2]
    k_cf = G[K_CF]
    wd0, wd1, wd2 = (oc0 - od0) * k_cf, (oc1 - od1) * k_cf, (oc2 - od2) * k_cf        # command filter (assumed)
    # fast loop: observer (38)-(43), surface and law (45)
    xn_f = ok.basis_terms(y[3:6], f_c, f_k, f_mu, f_theta, f_xi, FP[ok.F_RATE], tmp)
    ok.fast_update(F, FP, p, q, r, xn_f, tmp)
    df0, df1, df2 = F[ok.F_D], F[ok.F_D + 1], F[ok.F_D + 2]
    we0, we1, we2 = p - od0, q - od1, r - od2
    ef = G[EF]
    pw0, pw1, pw2 = pw(we0, ef), pw(we1, ef), pw(we2, ef)
    if0, if1, if2 = X[X_INT_F], X[X_INT_F + 1], X[X_INT_F + 2]
    sf0, sf1, sf2 = we0 + if0, we1 + if1, we2 + if2
    b1, b2, j1, j2 = G[B1], G[B2], G[J1], G[J2]
    a0, a1, a2 = -ff0 + wd0 - b1 * we0, -ff1 + wd1 - b1 * we1, -ff2 + wd2 - b1 * we2     # (45) as printed
    if G[COMPLETED] != 0.0:                                                              # (45) completed
        a0 -= b2 * pw0 + j1 * sf0 + j2 * pw(sf0, e2)
        a1 -= b2 * pw1 + j1 * sf1 + j2 * pw(sf1, e2)
        a2 -= b2 * pw2 + j1 * sf2 + j2 * pw(sf2, e2)
    if G[COMP_FAST] != 0.0:
        a0, a1, a2 = a0 - df0, a1 - df1, a2 - df2
    I = G[INERTIA:INERTIA + 9]
    mc0 = I[0] * a0 + I[1] * a1 + I[2] * a2                                              # M_c = g_f^-1 (...)
    mc1 = I[3] * a0 + I[4] * a1 + I[5] * a2
    mc2 = I[6] * a0 + I[7] * a1 + I[8] * a2
    # allocation: one correction step about the last deflections, then saturation
    d0, d1, d2 = X[X_DELTA], X[X_DELTA + 1], X[X_DELTA + 2]
    dp0, dp1, dp2 = fm_prev[3] - m0[0], fm_prev[4] - m0[1], fm_prev[5] - m0[2]
    solve3(B, mc0 - dp0, mc1 - dp1, mc2 - dp2, sol)
    dc0, dc1, dc2 = d0 + sol[0], d1 + sol[1], d2 + sol[2]
    lim = G[LIM]
    u0 = lim if dc0 > lim else (-lim if dc0 < -lim else dc0)
    u1 = lim if dc1 > lim else (-lim if dc1 < -lim else dc1)
    u2 = lim if dc2 > lim else (-lim if dc2 < -lim else dc2)
    sat[0], sat[1], sat[2] = abs(dc0) > lim, abs(dc1) > lim, abs(dc2) > lim
    du0, du1, du2 = u0 - d0, u1 - d1, u2 - d2
    ma0 = dp0 + B[0, 0] * du0 + B[0, 1] * du1 + B[0, 2] * du2                            # applied moment
    ma1 = dp1 + B[1, 0] * du0 + B[1, 1] * du1 + B[1, 2] * du2
    ma2 = dp2 + B[2, 0] * du0 + B[2, 1] * du1 + B[2, 2] * du2
    mk.moment_accel(ma0, ma1, ma2, P, tmp)
    kf0, kf1, kf2 = ff0 + tmp[0], ff1 + tmp[1], ff2 + tmp[2]                            # known_f = f_f + g_f M
    # record (before the integrators advance)
    vals = (ac, bc, mc, oe0, oe1, oe2, pi0, pi1, pi2, oc0, oc1, oc2, od0, od1, od2, wd0, wd1, wd2,
            we0, we1, we2, sf0, sf1, sf2, ds0, ds1, ds2, df0, df1, df2,
            I[0] * df0 + I[1] * df1 + I[2] * df2, I[3] * df0 + I[4] * df1 + I[5] * df2,
            I[6] * df0 + I[7] * df1 + I[8] * df2, mc0, mc1, mc2, ma0, ma1, ma2, dc0, dc1, dc2,
            fs0, fs1, fs2, ff0, ff1, ff2, ks0, ks1, ks2, kf0, kf1, kf2,
            S[ok.S_PI], S[ok.S_UPS], F[ok.F_LAM], F[ok.F_RHO])
    for i in range(NSIG):
        sig[i] = vals[i]
    # advance the observers and the integrators (forward Euler over the tick)
    dt = G[DT]
    ok.slow_advance(S, SP, dt, ks0, ks1, ks2, s_theta, s_xi)
    ok.fast_advance(F, FP, dt, kf0, kf1, kf2, f_theta, f_xi)
    saturated = sat[0] or sat[1] or sat[2]
    if not (G[AW_SLOW] != 0.0 and saturated):
        X[X_INT_S] = is0 + dt * (c1 * oe0 + c2 * pe0)
        X[X_INT_S + 1] = is1 + dt * (c1 * oe1 + c2 * pe1)
        X[X_INT_S + 2] = is2 + dt * (c1 * oe2 + c2 * pe2)
    if G[FAST_INT] != 0.0 and not (G[AW_FAST] != 0.0 and saturated):
        X[X_INT_F] = if0 + dt * (b1 * we0 + b2 * pw0)
        X[X_INT_F + 1] = if1 + dt * (b1 * we1 + b2 * pw1)
        X[X_INT_F + 2] = if2 + dt * (b1 * we2 + b2 * pw2)
    X[X_OMD], X[X_OMD + 1], X[X_OMD + 2] = od0 + dt * wd0, od1 + dt * wd1, od2 + dt * wd2
    X[X_DELTA], X[X_DELTA + 1], X[X_DELTA + 2] = u0, u1, u2
    u[0], u[1], u[2] = u0, u1, u2

"""Compiled tick of the UUV paper's prescribed-performance event-driven tracker (Mathematics 2021, 9, 1144,
Sec. 3.2, eqs. (14)-(28), (36)); uuv_ppc.UUVPPCETC owns the buffers and documents the equations.

Scheme buffers (the tuple `sch` of scheme_step, UUVPPCETC.kernel_args):
    G (34,): gains, the G_* offsets below; M (6, 6); M1bar (3, 3) = M[1:4][:, [0, 4, 5]]; M2inv (3, 3) =
    M[1:4, 1:4]^-1; z (13 + 6 n + 3,) = [observer states, tau_1..3]; X (32,): the X_* offsets below;
    ks (5, nz): RK4 stages and the stage argument; sig: the signal buffer (SIGNALS order); events, outside (3,)
    bool; u (3,): the transmitted input; obs: the observer's buffers (uuv_nn_observer_kernels); W (N_SCRATCH, 6):
    scratch rows (the W_* offsets below), so that a tick allocates nothing.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.kernels import njit
from mjtestbed.observers import uuv_nn_observer_kernels as OK

# gains G
G_KAPPA1, G_K21, G_K22, G_PHI1, G_PHI2, G_RHO_INF, G_NEG_G, G_RHO_SPAN = 0, 3, 6, 9, 12, 15, 18, 21
G_MU1, G_ALPHA, G_A1, G_A2, G_VARTHETA, G_DT, G_SUBSTEPS, G_COUPLING, G_STATE_FEEDBACK, G_MARGIN = range(24, 34)
N_GAINS = 34
# scheme state X
X_ETA6, X_SBAR, X_SPREV, X_SBAR_DOT, X_VARPI, X_NU, X_STARTED, X_T0 = 0, 6, 9, 12, 15, 21, 27, 28
N_STATE = 29
# float signals, in the order of the signal buffer
SIGNALS = (("chi1_hat", 6), ("chi2_hat", 6), ("nu_hat", 6), ("Omega", 1), ("nn", 6), ("gamma", 3), ("rho", 3),
           ("Y1", 3), ("Y2", 6), ("s", 3), ("varsigma", 3), ("varsigma_bar", 3), ("tau_aux", 3), ("eta_check", 3),
           ("eta", 3), ("trigger_E", 1), ("trigger_threshold", 1), ("varpi", 6), ("norm_phi_hat", 1))
OFFSETS = {}
_o = 0
for _name, _size in SIGNALS:
    OFFSETS[_name] = _o
    _o += _size
N_SIGNALS = _o
S_CHI1, S_CHI2, S_NU, S_OMEGA, S_NN, S_GAMMA, S_RHO, S_Y1, S_Y2, S_S, S_VS, S_VSBAR, S_TAU, S_ETA_CHECK, S_ETA, \
    S_E, S_THR, S_VARPI, S_NORM_PHI = (OFFSETS[name] for name, _ in SIGNALS)
IDX = (0, 4, 5)         # U rows of eta_X, eta_M, eta_N (0-based)
# scratch rows of W: per-tick vectors of scheme_step, Q and K/Omega (3 rows each), and stage's own
W_GAMMA, W_RHO, W_RHO_DOT, W_E, W_LAM, W_Y1, W_H, W_B, W_Q, W_KO, W_VS, W_U, W_UDOT, W_Y2, W_S, W_EC = (
    0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 14, 15, 16, 17, 18, 19)
W_TMP, W_VARRHO, W_C2H = 20, 21, 22
N_SCRATCH = 23


@njit(cache=True)
def stage(z, out, chi1, sch):
    """d/dt of [observer states, tau] with the measurement, eta, varpi and sbar' held; returns varrho (6,), the
    input-free part of d chi2_hat / dt (state feedback: Omega' nu)."""
    G, M, M1bar, M2inv, X, obs, W = sch[0], sch[1], sch[2], sch[3], sch[5], sch[11], sch[12]
    n = z.shape[0] - 3
    if G[G_STATE_FEEDBACK] != 0.0:
        for i in range(out.shape[0]):
            out[i] = 0.0
        om = z[12]
        dom = -(obs[0][OK.LAM]) * om + obs[0][OK.L3]
        out[12] = dom
        varrho = W[W_VARRHO]
        c2h = W[W_C2H]
        for i in range(6):
            varrho[i] = dom * X[X_NU + i]
            c2h[i] = om * X[X_NU + i]
    else:
        OK.rhs(z, chi1, X[X_VARPI:X_VARPI + 6], obs, out)
        varrho = obs[9]
        c2h = z[6:12]
    tmp = W[W_TMP]
    for i in range(3):                                               # (28) before M2bar^-1
        mv = 0.0
        for k in range(6):
            mv += M[1 + i, k] * varrho[k]
        m1 = 0.0
        for k in range(3):
            m1 += M1bar[i, k] * X[X_SBAR_DOT + k]
        tmp[i] = G[G_K22 + i] * (c2h[1 + i] - z[n + i]) - m1 + mv
    for i in range(3):
        out[n + i] = M2inv[i, 0] * tmp[0] + M2inv[i, 1] * tmp[1] + M2inv[i, 2] * tmp[2]     # (28)
    return varrho


@njit(cache=True)
def integrate(chi1, fired, sch):
    """RK4 over the tick (substeps of dt / G_SUBSTEPS); k1 from the tick is reused unless the input just changed."""
    G, z, ks = sch[0], sch[4], sch[6]
    m = np.int64(G[G_SUBSTEPS])                  # not int(): it compiles numba's int overload with a C wrapper
    h = G[G_DT] / m
    k1, k2, k3, k4, zt = ks[0], ks[1], ks[2], ks[3], ks[4]
    nz = z.shape[0]
    for it in range(m):
        if it > 0 or fired:
            stage(z, k1, chi1, sch)
        for i in range(nz):
            zt[i] = z[i] + 0.5 * h * k1[i]
        stage(zt, k2, chi1, sch)
        for i in range(nz):
            zt[i] = z[i] + 0.5 * h * k2[i]
        stage(zt, k3, chi1, sch)
        for i in range(nz):
            zt[i] = z[i] + h * k3[i]
        stage(zt, k4, chi1, sch)
        for i in range(nz):
            z[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def scheme_step(t, y, ref, sch):
    """One control tick: y (6,) outputs (12,: the full state for state feedback), ref (9,) = [beta_d, beta_d',
    beta_d''] -> sch's u (the transmitted [eta_X, eta_M, eta_N]), signals, and the states advanced to t + dt."""
    G, M, z, X, ks, sig, events, outside, u, obs, W = (sch[0], sch[1], sch[4], sch[5], sch[6], sch[7], sch[8],
                                                        sch[9], sch[10], sch[11], sch[12])
    sf = G[G_STATE_FEEDBACK] != 0.0
    started = X[X_STARTED] != 0.0
    n = z.shape[0] - 3
    chi1 = y[0:6]
    if sf:
        for i in range(6):
            X[X_NU + i] = y[6 + i]
    OK.set_rotation(chi1[3:6], obs)
    R = obs[4]
    om = z[12]
    if sf:
        for i in range(6):
            z[i] = chi1[i]
            z[6 + i] = om * X[X_NU + i]
    mu1 = G[G_MU1]
    # --- prescribed performance (14)-(19) ---
    gamma, rho, rho_dot, e = W[W_GAMMA], W[W_RHO], W[W_RHO_DOT], W[W_E]
    any_out = False
    for i in range(3):
        gamma[i] = chi1[i] - ref[i]
        ex = G[G_RHO_SPAN + i] * math.exp(G[G_NEG_G + i] * (t - X[X_T0]))
        rho[i] = ex + G[G_RHO_INF + i]
        rho_dot[i] = G[G_NEG_G + i] * ex
        e[i] = gamma[i] / rho[i]
        outside[i] = e[i] <= -G[G_PHI1 + i] or e[i] >= G[G_PHI2 + i]
        any_out = any_out or outside[i]
    if any_out:                     # clipped to (1 - margin) of the bound if the funnel is ever left
        for i in range(3):
            lo, hi = -G[G_PHI1 + i] * (1.0 - G[G_MARGIN]), G[G_PHI2 + i] * (1.0 - G[G_MARGIN])
            e[i] = min(max(e[i], lo), hi)
            gamma[i] = e[i] * rho[i]
    Lam, Y1, H, b = W[W_LAM], W[W_Y1], W[W_H], W[W_B]
    for i in range(3):
        p1, p2 = G[G_PHI1 + i], G[G_PHI2 + i]
        Lam[i] = math.log((p1 * p2 + p2 * e[i]) / (p1 * p2 - p1 * e[i]))                      # (15)
        H[i] = 1.0 / (gamma[i] + p1 * rho[i]) - 1.0 / (gamma[i] - p2 * rho[i])
    Q = W[W_Q:W_Q + 3, 0:3]
    for i in range(3):
        Y1[i] = R[0, i] * Lam[0] + R[1, i] * Lam[1] + R[2, i] * Lam[2]                          # (14)
        for j in range(3):
            Q[i, j] = R[0, i] * H[0] * R[0, j] + R[1, i] * H[1] * R[1, j] + R[2, i] * H[2] * R[2, j]
    Y1[0] -= mu1
    KO = W[W_KO:W_KO + 3, 0:3]                                                                    # K / Omega (19)
    for i in range(3):
        for j in range(3):
            KO[i, j] = 0.0
    KO[0, 0], KO[1, 0], KO[2, 0] = Q[0, 0] / om, Q[1, 0] / om, Q[2, 0] / om
    KO[1, 2], KO[2, 1] = -mu1 / om, mu1 / om
    c2h = z[6:12]
    for i in range(3):
        w = 0.0
        for k in range(3):
            w += R[k, i] * H[k] * (ref[3 + k] + rho_dot[k] / rho[k] * gamma[k])
        b[i] = -G[G_KAPPA1 + i] * Y1[i] - (Q[i, 1] / om * c2h[1] + Q[i, 2] / om * c2h[2]) + w
    # (22): K_Om varsigma = b in closed form (K is lower-triangular up to the mu_1 pair)
    su = om * b[0] / Q[0, 0]
    vs = W[W_VS]
    vs[0], vs[1], vs[2] = su, (om * b[2] - Q[2, 0] * su) / mu1, (Q[1, 0] * su - om * b[1]) / mu1
    # --- first-order filter (20): exact solution for varsigma linear between ticks (first-order hold) ---
    a = G[G_ALPHA]
    h = G[G_DT]
    dec = math.exp(-h / a)
    for i in range(3):
        if not started:
            X[X_SBAR + i] = vs[i]
        else:
            slope = (vs[i] - X[X_SPREV + i]) * (a / h)
            X[X_SBAR + i] = vs[i] - slope + (X[X_SBAR + i] - X[X_SPREV + i] + slope) * dec
        X[X_SPREV + i] = vs[i]
        X[X_SBAR_DOT + i] = (vs[i] - X[X_SBAR + i]) / a
    # --- coupling term (36): varpi = W^T Y1, W = [K_Om e1, Q_Om e2, Q_Om e3, 0, K_Om e2, K_Om e3] ---
    for c in range(6):
        X[X_VARPI + c] = 0.0
    if not sf and G[G_COUPLING] != 0.0:
        for i in range(3):
            X[X_VARPI + 0] += KO[i, 0] * Y1[i]
            X[X_VARPI + 1] += Q[i, 1] / om * Y1[i]
            X[X_VARPI + 2] += Q[i, 2] / om * Y1[i]
            X[X_VARPI + 4] += KO[i, 1] * Y1[i]
            X[X_VARPI + 5] += KO[i, 2] * Y1[i]
    # --- varrho, tau', U', control (24)-(28) at t_k ---
    k1 = ks[0]
    varrho = stage(z, k1, chi1, sch)
    U, Udot, Y2, s, ec = W[W_U], W[W_UDOT], W[W_Y2], W[W_S], W[W_EC]
    U[0], U[1], U[2], U[3], U[4], U[5] = X[X_SBAR], z[n], z[n + 1], z[n + 2], X[X_SBAR + 1], X[X_SBAR + 2]
    Udot[0], Udot[1], Udot[2] = X[X_SBAR_DOT], k1[n], k1[n + 1]
    Udot[3], Udot[4], Udot[5] = k1[n + 2], X[X_SBAR_DOT + 1], X[X_SBAR_DOT + 2]
    for i in range(6):
        Y2[i] = c2h[i] - U[i]
    de2, s2 = 0.0, 0.0
    for j in range(3):
        r = IDX[j]
        s[j] = Y2[r]
        mv, mu = 0.0, 0.0
        for k in range(6):
            mv += M[r, k] * varrho[k]
            mu += M[r, k] * Udot[k]
        ky = KO[0, j] * Y1[0] + KO[1, j] * Y1[1] + KO[2, j] * Y1[2]
        ec[j] = (-G[G_K21 + j] * s[j] - mv + mu - ky - G[G_A1] * Y2[r]
                 - G[G_A2] * math.tanh(s[j] / G[G_VARTHETA])) / om                                 # (27)
        de = ec[j] - u[j]
        de2 += de * de
        s2 += s[j] * s[j]
    # --- triggering law (26), checked once per tick; the first tick transmits ---
    E = om * math.sqrt(de2)
    thr = G[G_A1] * math.sqrt(s2) + G[G_A2]
    fire = (not started) or E >= thr
    for i in range(events.shape[0]):
        events[i] = fire
    if fire:
        for j in range(3):
            u[j] = ec[j]
            X[X_ETA6 + IDX[j]] = ec[j]
        OK.set_input(X[X_ETA6:X_ETA6 + 6], obs)
    # --- signals ---
    for i in range(6):
        sig[S_CHI1 + i] = z[i]
        sig[S_CHI2 + i] = c2h[i]
        sig[S_NU + i] = c2h[i] / om
        sig[S_NN + i] = 0.0 if sf else obs[8][i]
        sig[S_Y2 + i] = Y2[i]
        sig[S_VARPI + i] = X[X_VARPI + i]
    sig[S_OMEGA] = om
    nph = 0.0
    if not sf:
        ph = obs[7]
        for j in range(6):
            for l in range(ph.shape[1]):
                nph += ph[j, l] * ph[j, l]
    sig[S_NORM_PHI] = math.sqrt(nph)
    for i in range(3):
        sig[S_GAMMA + i] = chi1[i] - ref[i]
        sig[S_RHO + i] = rho[i]
        sig[S_Y1 + i] = Y1[i]
        sig[S_S + i] = s[i]
        sig[S_VS + i] = vs[i]
        sig[S_VSBAR + i] = X[X_SBAR + i]
        sig[S_TAU + i] = z[n + i]
        sig[S_ETA_CHECK + i] = ec[i]
        sig[S_ETA + i] = u[i]
    sig[S_E] = E
    sig[S_THR] = thr
    # --- advance the scheme's states to t + dt (RK4, measurement and eta held) ---
    integrate(chi1, fire, sch)
    X[X_STARTED] = 1.0

"""Compiled control tick of the quadrotor scheme `actor-critic-nndo-etc` (numba; equations in
controllers/quadrotor.py): the only implementation of the references (4), the virtual control (25), the filter (9),
the law (35), (37), Lambda_hat (36) and the lift; `ActorCriticNNDOETC` owns the buffers and calls `scheme_step`.

Channels i = 0..5 are (phi, theta, psi, z, x, y). Scheme state X (NX,), constants P (NP,) and the signal buffer
sig (NSIG,): indices below; sig holds SIGNALS (name, width) in order, written once per tick.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.controllers import event_trigger_kernels as tk
from mjtestbed.kernels import njit
from mjtestbed.observers import actor_critic_kernels as ak
from mjtestbed.observers import nndo_kernels as nk
from mjtestbed.observers import rbf_kernels as rk

# D_hat: the NNDO's estimate per channel; d_hat: the standard signal, D_hat + actor output (the scheme's estimate of
# what its model lacks, Fa_i + D_hat_i -> d_i by (17)-(19)) in the plant's disturbance layout (d_x, ..., d_psi)
SIGNALS = (("e1", 6), ("e2", 6), ("D_hat", 6), ("actor", 6), ("u_bar", 6), ("u", 6), ("events", 6), ("r_att", 2),
           ("norm_w_a", 6), ("norm_w_c", 6), ("norm_lambda", 6), ("varsigma", 6), ("d_hat", 6))
S_E1, S_E2, S_DHAT, S_ACTOR, S_UBAR, S_U, S_EVENTS, S_RATT = 0, 6, 12, 18, 24, 30, 36, 42
S_NWA, S_NWC, S_NLAM, S_VARSIGMA, S_D_STANDARD = 44, 50, 56, 62, 68
NSIG = 74
# state: v_c, v1, Lambda_hat (6 x 2, row-major), omega (6 x 2), r, rdot, filtered r_phi, r_theta, started flag;
# then scratch: G U, v1 - rdot
X_VC, X_V1, X_LAM, X_OMEGA, X_R, X_RDOT, X_RATT_F, X_STARTED, X_GU, X_V1_RDOT = 0, 6, 12, 24, 36, 42, 48, 50, 51, 57
NX = 63
# constants: per-channel rows of 6, then scalars
(P_G, P_KAPPA1, P_KAPPA2_HALF, P_MINUS_INV_G, P_G_OVER_TAU, P_DT_OVER_SIGMA, P_DT_OVER_UPSILON,
 P_LAM_DECAY) = range(0, 48, 6)
P_MG, P_GAMMA1, P_RHO, P_REF_TAU, P_DT, P_EQ4, P_LIFT_NORM, P_CHANNEL_INPUTS = range(48, 56)
NP = 56
# Positions of the channels' X_i1 (then X_i2) in the plant state [x, y, z, phi, theta, psi, xdot, ..., psidot].
CHANNEL_STATE_INDEX = np.array([3, 4, 5, 2, 0, 1, 9, 10, 11, 8, 6, 7])


@njit(cache=True)
def attitude_references(U, psi, mg, r_att):
    """r_phi, r_theta from (4) with the inputs U4..U6 of U (6,) and the measured psi, into r_att (2,)."""
    cs, ss = math.cos(psi), math.sin(psi)
    ul = math.sqrt((U[3] + mg) ** 2 + U[4] ** 2 + U[5] ** 2)
    r_att[0] = math.asin(min(1.0, max(-1.0, (U[4] * ss - U[5] * cs) / ul)))
    r_att[1] = math.atan((U[4] * cs + U[5] * ss) / (U[3] + mg))


@njit(cache=True)
def law(y, ref, X, P, sig, z, s, rbf_c, rbf_c2, rbf_inv_b2, N, NQ, W, O, started):
    """U_bar (37) for the measured state y (12,) and the reference ref (8,) into sig[S_UBAR]; r and rdot per channel
    from ref and sig r_att (rdot_phi, rdot_theta by the dirty derivative); when not started it also initialises v_c
    (9) and the NNDO, so that calling it twice at tick 0 is the same as calling it once."""
    ratt = sig[S_RATT:S_RATT + 2]
    r, rdot = X[X_R:X_R + 6], X[X_RDOT:X_RDOT + 6]
    r[0], r[1], r[2], r[3], r[4], r[5] = ratt[0], ratt[1], ref[3], ref[2], ref[0], ref[1]
    for j in range(2):
        rdot[j] = (ratt[j] - X[X_RATT_F + j]) / P[P_REF_TAU]
    rdot[2], rdot[3], rdot[4], rdot[5] = ref[7], ref[6], ref[4], ref[5]
    e1, e2, vs = sig[S_E1:S_E1 + 6], sig[S_E2:S_E2 + 6], sig[S_VARSIGMA:S_VARSIGMA + 6]
    for i in range(6):
        e1[i] = y[CHANNEL_STATE_INDEX[i]] - r[i]
        v1 = rdot[i] - P[P_KAPPA1 + i] * e1[i]                           # (25)
        X[X_V1 + i] = v1
        if not started:
            X[X_VC + i] = v1                                              # v_c(0) = v(0), (9)
        vs[i] = X[X_VC + i] - v1
        e2[i] = y[CHANNEL_STATE_INDEX[6 + i]] - X[X_VC + i]               # (8)
        z[i, 0], z[i, 1], z[i, 2] = e1[i], e2[i], vs[i]
    if not started:
        nk.reset(N, NQ, e1, e2)
    else:
        nk.measure(N, NQ, e1, e2)                                         # (19)
    rk.evaluate(z, rbf_c, rbf_c2, rbf_inv_b2, s)
    ak.actor(W, O, s)                                                     # (16)
    g1, ub = P[P_GAMMA1], sig[S_UBAR:S_UBAR + 6]
    for i in range(6):
        wc2, wa2 = 0.0, 0.0
        for j in range(s.shape[1]):
            wc2 += W[1, i, j] * W[1, i, j]
            wa2 += W[0, i, j] * W[0, i, j]
        om0, om1 = math.sqrt(wc2), math.sqrt(wa2)
        X[X_OMEGA + 2 * i], X[X_OMEGA + 2 * i + 1] = om0, om1
        v2 = P[P_KAPPA2_HALF + i] * e2[i] + O[0, i] + N[nk.D_HAT, i] \
            + e2[i] * (X[X_LAM + 2 * i] * om0 + X[X_LAM + 2 * i + 1] * om1)   # (35): E2 Lambda_hat^T omega
        v2 *= P[P_MINUS_INV_G + i]
        e2g_tau = e2[i] * P[P_G_OVER_TAU + i]
        ub[i] = (v2 * math.tanh(e2g_tau * v2) + g1 * math.tanh(e2g_tau * g1)) * -(1 + P[P_RHO])   # (37)


@njit(cache=True)
def scheme_step(y, ref, X, P, sig, z, s, rbf_c, rbf_c2, rbf_inv_b2, N, NQ, W, O, R, t_rho, t_gamma2, held, fired,
                first, out):
    """One control tick: y (12,) measured state, ref (8,) -> the plant input into out: [u_l, u_phi, u_theta, u_psi]
    (4,) N, or with channel inputs U (6,). Buffers: RBF (z (6, 3) input, s (6, n) basis, centres' terms), NNDO
    (N, NQ), actor-critic (W, O, R), trigger (rho, gamma2, held, fired, first)."""
    ratt = sig[S_RATT:S_RATT + 2]
    started = X[X_STARTED] != 0.0
    mg = P[P_MG]
    if started:
        attitude_references(held, y[5], mg, ratt)               # (4) with the inputs held at the previous tick
    else:
        ratt[0], ratt[1] = 0.0, 0.0
        X[X_RATT_F], X[X_RATT_F + 1] = 0.0, 0.0
    # Tick 0 with "eq4": U4..U6 do not depend on r_phi, r_theta, so (4) can use the first inputs themselves: a first
    # pass of the law gives them (one call site keeps the compiled tick small).
    passes = 2 if not started and P[P_EQ4] != 0.0 else 1
    for p in range(passes):
        law(y, ref, X, P, sig, z, s, rbf_c, rbf_c2, rbf_inv_b2, N, NQ, W, O, started)
        if p + 1 < passes:
            attitude_references(sig[S_UBAR:S_UBAR + 6], y[5], mg, ratt)
            X[X_RATT_F], X[X_RATT_F + 1] = ratt[0], ratt[1]
    tk.update(sig[S_UBAR:S_UBAR + 6], t_rho, t_gamma2, held, fired, first)      # (38)-(39)
    # Advance the controller's states by dt (forward Euler).
    dt = P[P_DT]
    e2, vs = sig[S_E2:S_E2 + 6], sig[S_VARSIGMA:S_VARSIGMA + 6]
    g_u, v1_rdot = X[X_GU:X_GU + 6], X[X_V1_RDOT:X_V1_RDOT + 6]
    for i in range(6):
        g_u[i] = P[P_G + i] * held[i]
        v1_rdot[i] = X[X_V1 + i] - X[X_RDOT + i]
    nk.integrate(N, NQ, dt, e2, vs, v1_rdot, g_u, O[0])
    ak.integrate(W, O, R, s, N[nk.Z2], e2)
    for i in range(6):
        k = X_LAM + 2 * i
        w = P[P_DT_OVER_UPSILON + i] * e2[i] * e2[i]
        X[k] = X[k] * P[P_LAM_DECAY + i] + w * X[X_OMEGA + 2 * i]                               # (36)
        X[k + 1] = X[k + 1] * P[P_LAM_DECAY + i] + w * X[X_OMEGA + 2 * i + 1]
        X[X_VC + i] += P[P_DT_OVER_SIGMA + i] * (X[X_V1 + i] - X[X_VC + i])                    # (9)
        sig[S_NWA + i] = X[X_OMEGA + 2 * i + 1]
        sig[S_NWC + i] = X[X_OMEGA + 2 * i]
        sig[S_NLAM + i] = math.sqrt(X[k] * X[k] + X[k + 1] * X[k + 1])
        sig[S_DHAT + i] = N[nk.D_HAT, i]
        sig[S_ACTOR + i] = O[0, i]
        sig[S_D_STANDARD + CHANNEL_STATE_INDEX[i]] = N[nk.D_HAT, i] + O[0, i]
        sig[S_U + i] = held[i]
        sig[S_EVENTS + i] = 1.0 if fired[i] else 0.0
    for j in range(2):
        X[X_RATT_F + j] += dt * (ratt[j] - X[X_RATT_F + j]) / P[P_REF_TAU]
    X[X_STARTED] = 1.0
    if P[P_CHANNEL_INPUTS] != 0.0:
        for i in range(6):
            out[i] = held[i]
        return
    if P[P_LIFT_NORM] != 0.0:
        out[0] = math.sqrt((held[3] + mg) ** 2 + held[4] ** 2 + held[5] ** 2)
    else:
        out[0] = (held[3] + mg) / (math.cos(y[3]) * math.cos(y[4]))      # the inverse of U4's definition in (2)
    out[1], out[2], out[3] = held[0], held[1], held[2]

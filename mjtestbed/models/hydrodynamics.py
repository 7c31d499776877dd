"""Force models of the torpedo UUV: quadratic drag and lift, Coriolis/centripetal terms, restoring forces.

Every function works in Fossen's body frame (FRD, origin at CB) on nu = [u, v, w, p, q, r] (m/s, rad/s) and returns a
generalised body force [X, Y, Z, K, M, N] (N, N m) as a tuple of floats; plain-float arithmetic keeps the per-step
cost of the MuJoCo plant low (one call per physics step). The plants (mjtestbed.models.uuv) call these objects; no
MuJoCo callback is involved.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.models.uuv_params import UUVParams


def coriolis_force(mat: tuple, u, v, w, p, q, r) -> tuple:
    """-C(nu) nu for a symmetric 6x6 inertia matrix `mat` (tuple of 6 row tuples), Fossen 2011 eq. (6.43) / m2c.

    With a1 = M11 nu1 + M12 nu2 and a2 = M21 nu1 + M22 nu2:  -C(nu) nu = [a1 x omega ; a1 x v + a2 x omega].
    Used with M_A (added-mass Coriolis/Munk terms, Kirchhoff) and M_RB (rigid body; the analytic twin only).
    """
    a = [row[0] * u + row[1] * v + row[2] * w + row[3] * p + row[4] * q + row[5] * r for row in mat]
    a1x, a1y, a1z, a2x, a2y, a2z = a
    return (
        a1y * r - a1z * q,
        a1z * p - a1x * r,
        a1x * q - a1y * p,
        a1y * w - a1z * v + a2y * r - a2z * q,
        a1z * u - a1x * w + a2z * p - a2x * r,
        a1x * v - a1y * u + a2x * q - a2y * p,
    )


class TorpedoHydrodynamics:
    """Quadratic drag, lift and the added-mass Coriolis term of the REMUS 100 (uuv_parameters.md §3-§4).

    force(nu) = D-and-lift(nu) - C_A(nu) nu, FRD at CB:
        X = X_uu u|u|
        Y = Y_vv v|v| + Y_rr r|r| + Y_uv u v + Y_ur u r
        Z = Z_ww w|w| + Z_qq q|q| + Z_uw u w + Z_uq u q
        K = K_pp p|p|
        M = M_ww w|w| + M_qq q|q| + M_uw u w + M_uq u q
        N = N_vv v|v| + N_rr r|r| + N_uv u v + N_ur u r
    (lift coefficients with their Munk parts removed; the Munk moments come from -C_A(nu) nu).
    """

    def __init__(self, params: UUVParams):
        self.params = params
        self.hydro = params.hydrodynamic_forces
        self.MA = params.added_mass_matrix()
        self._ma = tuple(tuple(float(x) for x in row) for row in self.MA)
        self.has_added_mass = bool(np.any(self.MA != 0.0))

    def force(self, u, v, w, p, q, r) -> tuple:
        """Drag + lift - C_A(nu) nu, (6,) tuple in N and N m."""
        if self.has_added_mass:
            X, Y, Z, K, M, N = coriolis_force(self._ma, u, v, w, p, q, r)
        else:
            X = Y = Z = K = M = N = 0.0
        if self.hydro:
            c = self.params
            au, av, aw, ap, aq, ar = abs(u), abs(v), abs(w), abs(p), abs(q), abs(r)
            X += c.X_uu * u * au
            Y += c.Y_vv * v * av + c.Y_rr * r * ar + c.Y_uv * u * v + c.Y_ur * u * r
            Z += c.Z_ww * w * aw + c.Z_qq * q * aq + c.Z_uw * u * w + c.Z_uq * u * q
            K += c.K_pp * p * ap
            M += c.M_ww * w * aw + c.M_qq * q * aq + c.M_uw * u * w + c.M_uq * u * q
            N += c.N_vv * v * av + c.N_rr * r * ar + c.N_uv * u * v + c.N_ur * u * r
        return X, Y, Z, K, M, N

    def frame_correction(self, u, v, w, p, q, r) -> tuple:
        """M_A[:, 0:3] (omega x v): the body force that completes the mass-matrix edit (mujoco_notes.md §3.2).

        MuJoCo's free-joint translation is world-frame: M_add acts on d/dt(R v_body) = R (vdot + omega x v), so the
        edit applies M_A[:, 0:3] (vdot + omega x v); adding M_A[:, 0:3] (omega x v) restores -M_A nudot exactly.
        (The rows 3..5 matter too when M_A couples translation and rotation: Y_rdot, Z_qdot.)
        """
        cx, cy, cz = q * w - r * v, r * u - p * w, p * v - q * u
        return tuple(row[0] * cx + row[1] * cy + row[2] * cz for row in self._ma)


class Restoring:
    """g(eta) of Fossen 2011 eq. (4.6) for W at r_g = (0, 0, z_g), B at r_b = 0 (CB origin); returns -g(eta).

    -g = [-(W-B) s_theta, (W-B) c_theta s_phi, (W-B) c_theta c_phi, -z_g W c_theta s_phi, -z_g W s_theta, 0].
    """

    def __init__(self, params: UUVParams):
        self.W, self.B, self.zg = params.weight, params.buoyancy, params.z_g

    def force(self, phi: float, theta: float) -> tuple:
        wb = self.W - self.B
        sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        zw = self.zg * self.W
        return (-wb * st, wb * ct * sf, wb * ct * cf, -zw * ct * sf, -zw * st, 0.0)

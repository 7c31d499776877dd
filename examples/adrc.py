"""A user-written observer-based controller: linear active disturbance rejection control (ADRC) for the quadrotor.

Nothing here is part of mjtestbed; the class only follows the mjtestbed.Scheme contract (reset, step, signals) and
is handed to mjtestbed as `adrc:ADRC` (from this folder) or `examples.adrc:ADRC` (from the repository root), or
as the class itself through the Python API.

Per channel c in (x, y, z, phi, theta, psi) the plant is read as a double integrator qddot = b0 v + f, with f the
"total disturbance" (everything the model leaves out). A linear extended-state observer (Gao, "Scaling and
bandwidth-parameterization based controller tuning", Proc. American Control Conference 2003) estimates
[q, qdot, f] from the measured q alone (positions and angles; the rates are not used):
    e = q - z1,  z1' = z2 + 3 w_o e,  z2' = z3 + b0 v + 3 w_o^2 e,  z3' = w_o^3 e      (forward Euler, period dt)
and the control cancels the estimate: v = (kp (r - z1) + kd (rdot - z2) - z3) / b0, kp = w_c^2, kd = 2 w_c.
The position channels give a commanded acceleration (b0 = 1), inverted to thrust and roll/pitch commands as in
any cascaded quadrotor controller; the attitude channels have b0 = L / I (input u_phi... in N, moment L u).
"""

from __future__ import annotations

import math

import numpy as np


class ADRC:
    """ADRC with an extended-state observer per channel; factory(scenario) as mjtestbed calls it."""

    label = "ADRC (linear ESO per channel, user example)"
    position_bandwidth = (1.5, 6.0)      # (w_c, w_o) rad/s for x, y, z: well below the attitude loop
    attitude_bandwidth = (15.0, 75.0)    # (w_c, w_o) rad/s for phi, theta, psi
    signal_units = {"d_hat": ("m/s^2",) * 3 + ("rad/s^2",) * 3, "r_att": "rad"}   # optional: export column units

    def __init__(self, scenario):
        g = scenario.nominal                # the controller's model: the vehicle's nominal mass, arm and inertia
        self.dt, self.m, self.grav = scenario.dt, g.mass, g.gravity
        self.b0 = np.array([1.0, 1.0, 1.0] + [g.arm / i for i in g.inertia])
        wc = np.array([self.position_bandwidth[0]] * 3 + [self.attitude_bandwidth[0]] * 3)
        wo = np.array([self.position_bandwidth[1]] * 3 + [self.attitude_bandwidth[1]] * 3)
        self.kp, self.kd = wc ** 2, 2 * wc
        self.l1, self.l2, self.l3 = 3 * wo, 3 * wo ** 2, wo ** 3
        self.z = np.zeros((3, 6))           # rows: z1, z2, z3; columns: x, y, z, phi, theta, psi
        self.v = np.zeros(6)
        self._sig = {"d_hat": np.zeros(6), "r_att": np.zeros(3)}

    def reset(self, t0, y0):
        self.z[:] = 0.0
        self.z[0] = y0[:6]
        self.v[:] = 0.0

    def _observe(self, q):
        z1, z2, z3 = self.z
        e = q - z1
        e[3:] = np.arctan2(np.sin(e[3:]), np.cos(e[3:]))
        z1 += self.dt * (z2 + self.l1 * e)
        z2 += self.dt * (z3 + self.b0 * self.v + self.l2 * e)
        z3 += self.dt * (self.l3 * e)

    def step(self, t, y, ref):
        q = np.asarray(y[:6], dtype=float)
        self._observe(q)
        z1, z2, z3 = self.z
        a = self.kp[:3] * (ref[0:3] - z1[:3]) + self.kd[:3] * (ref[4:7] - z2[:3]) - z3[:3]
        phi, theta, psi = q[3:6]
        az = self.grav + a[2]
        theta_d = math.atan2(a[0] * math.cos(psi) + a[1] * math.sin(psi), az)
        s = (a[0] * math.sin(psi) - a[1] * math.cos(psi)) / math.sqrt(a[0] ** 2 + a[1] ** 2 + az ** 2)
        phi_d = math.asin(max(-1.0, min(1.0, s)))
        phi_d, theta_d = (max(-0.6, min(0.6, v)) for v in (phi_d, theta_d))
        att_ref = np.array([phi_d, theta_d, ref[3]])
        err = np.arctan2(np.sin(att_ref - z1[3:]), np.cos(att_ref - z1[3:]))
        alpha = self.kp[3:] * err - self.kd[3:] * z2[3:] - z3[3:]
        lift = self.m * az / max(math.cos(phi) * math.cos(theta), 0.2)
        self.v[:3] = a
        self.v[3:] = alpha / self.b0[3:]        # u_phi, u_theta, u_psi: the attitude ESO sees b0 * u = alpha
        u = np.array([max(lift, 0.0), *self.v[3:]])
        # the standard disturbance estimate, in the plant's disturbance layout (d_x, d_y, d_z, d_phi, d_theta, d_psi):
        # scored against the true disturbance (mjtestbed.standard_signals("quadrotor"))
        self._sig["d_hat"][:] = z3
        self._sig["r_att"][:] = att_ref
        return u

    def signals(self):
        return self._sig

"""Compiled rotations (numba): the only implementation of the conversions that models/rotations.py offers for
ZYX Euler angles [phi, theta, psi] (R = Rz(psi) Ry(theta) Rx(phi), body-to-world) and w-first quaternions."""

from __future__ import annotations

import math

from mjtestbed.kernels import njit


@njit(cache=True)
def euler_to_quat(phi, theta, psi, out):
    """ZYX Euler angles (rad) -> unit quaternion [w, x, y, z] of R = Rz Ry Rx, into out (4,)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    out[0] = cr * cp * cy + sr * sp * sy
    out[1] = sr * cp * cy - cr * sp * sy
    out[2] = cr * sp * cy + sr * cp * sy
    out[3] = cr * cp * sy - sr * sp * cy


@njit(cache=True)
def quat_to_euler(w, x, y, z):
    """Unit quaternion [w, x, y, z] -> ZYX Euler angles (phi, theta, psi) in rad; theta in [-pi/2, pi/2]."""
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    theta = math.asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


@njit(cache=True)
def body_rates_to_euler_rates(phi, theta, p, q, r):
    """Body angular velocity [p, q, r] (rad/s) -> ZYX Euler-angle rates (phidot, thetadot, psidot)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    return p + (q * sf + r * cf) * tt, q * cf - r * sf, (q * sf + r * cf) / ct


@njit(cache=True)
def euler_rates_to_body_rates(phi, theta, dphi, dtheta, dpsi, out):
    """ZYX Euler-angle rates [phidot, thetadot, psidot] -> body angular velocity [p, q, r] (rad/s), into out (3,)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    out[0] = dphi - st * dpsi
    out[1] = cf * dtheta + sf * ct * dpsi
    out[2] = -sf * dtheta + cf * ct * dpsi


@njit(cache=True)
def euler_to_matrix(phi, theta, psi, R):
    """ZYX Euler angles (rad) -> R = Rz(psi) Ry(theta) Rx(phi) (body-to-world), row-major into R (9,)."""
    cf, sf, ct, st, cs, ss = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    R[0], R[1], R[2] = ct * cs, sf * st * cs - cf * ss, cf * st * cs + sf * ss
    R[3], R[4], R[5] = ct * ss, sf * st * ss + cf * cs, cf * st * ss - sf * cs
    R[6], R[7], R[8] = -st, sf * ct, cf * ct


@njit(cache=True)
def quat_to_matrix(w, x, y, z, R):
    """Unit quaternion [w, x, y, z] -> its rotation matrix (body-to-world), row-major into R (9,)."""
    R[0], R[1], R[2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[3], R[4], R[5] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[6], R[7], R[8] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)

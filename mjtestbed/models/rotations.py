"""Rotations, in one place: quaternions (w-first, MuJoCo), ZYX Euler angles, body rates <-> Euler rates.

Euler angles [phi, theta, psi] are roll, pitch, yaw with R = Rz(psi) Ry(theta) Rx(phi) (body-to-world).
"""

from __future__ import annotations

import math

import numpy as np


def euler_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    """ZYX Euler angles (rad) -> unit quaternion [w, x, y, z] of R = Rz Ry Rx."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ])


def quat_to_euler(q: np.ndarray) -> tuple[float, float, float]:
    """Unit quaternion [w, x, y, z] -> ZYX Euler angles (phi, theta, psi) in rad; theta in [-pi/2, pi/2]."""
    w, x, y, z = float(q[0]), float(q[1]), float(q[2]), float(q[3])
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    theta = math.asin(1.0 if s > 1.0 else (-1.0 if s < -1.0 else s))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def euler_to_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Body-to-world rotation matrix R = Rz(psi) Ry(theta) Rx(phi), shape (3, 3)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cs, ss = math.cos(psi), math.sin(psi)
    return np.array([
        [cs * ct, cs * st * sf - ss * cf, cs * st * cf + ss * sf],
        [ss * ct, ss * st * sf + cs * cf, ss * st * cf - cs * sf],
        [-st, ct * sf, ct * cf],
    ])


def body_rates_to_euler_rates(phi: float, theta: float, omega: np.ndarray) -> tuple[float, float, float]:
    """Body angular velocity [p, q, r] (rad/s) -> ZYX Euler-angle rates (phidot, thetadot, psidot)."""
    p, q, r = float(omega[0]), float(omega[1]), float(omega[2])
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    return p + (q * sf + r * cf) * tt, q * cf - r * sf, (q * sf + r * cf) / ct


def euler_rates_to_body_rates(phi: float, theta: float, rates: np.ndarray) -> np.ndarray:
    """ZYX Euler-angle rates [phidot, thetadot, psidot] -> body angular velocity [p, q, r] (rad/s)."""
    dphi, dtheta, dpsi = float(rates[0]), float(rates[1]), float(rates[2])
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    return np.array([dphi - st * dpsi, cf * dtheta + sf * ct * dpsi, -sf * dtheta + cf * ct * dpsi])

"""Rotations, in one place: quaternions (w-first, MuJoCo), ZYX Euler angles, body rates <-> Euler rates.

Euler angles [phi, theta, psi] are roll, pitch, yaw with R = Rz(psi) Ry(theta) Rx(phi) (body-to-world). The
quaternion and rate conversions are compiled (models/rotations_kernels.py) so compiled loops share them.
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.models import rotations_kernels as K


def euler_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    """ZYX Euler angles (rad) -> unit quaternion [w, x, y, z] of R = Rz Ry Rx."""
    out = np.empty(4)
    K.euler_to_quat(float(phi), float(theta), float(psi), out)
    return out


def quat_to_euler(q: np.ndarray) -> tuple[float, float, float]:
    """Unit quaternion [w, x, y, z] -> ZYX Euler angles (phi, theta, psi) in rad; theta in [-pi/2, pi/2]."""
    return K.quat_to_euler(float(q[0]), float(q[1]), float(q[2]), float(q[3]))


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
    return K.body_rates_to_euler_rates(float(phi), float(theta), float(omega[0]), float(omega[1]), float(omega[2]))


def euler_rates_to_body_rates(phi: float, theta: float, rates: np.ndarray) -> np.ndarray:
    """ZYX Euler-angle rates [phidot, thetadot, psidot] -> body angular velocity [p, q, r] (rad/s)."""
    out = np.empty(3)
    K.euler_rates_to_body_rates(float(phi), float(theta), float(rates[0]), float(rates[1]), float(rates[2]), out)
    return out

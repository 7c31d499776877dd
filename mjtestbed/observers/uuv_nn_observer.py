"""NN adaptive velocity observer of the UUV paper (Mathematics 2021, 9, 1144), Sec. 3.1, eqs. (3)-(7).

Coordinates: chi_1 = [x, y, z, phi, theta, psi] (measured), chi_2 = [u, v, w, p, q, r] (not measured), and the scaled
velocity  chi2_ = Omega chi_2  (3) with the scaling signal  Omega' = -(L2 + ||R^T||^2/4) Omega + L3,  R = diag(R1, R2).
||R^T|| is the induced 2-norm (norm="spectral": 1 at level attitude) or the Frobenius norm (norm="frobenius": sqrt 6
there); the paper writes ||.||_F where it means Frobenius and a bare ||.|| here.
The observer (6):
    chi1_hat' = Omega^-1 R chi2_hat + L1 chi1_tilde
    chi2_hat' = -(L2 + ||R||^2/4) chi2_hat + R^T Phi_hat^T Theta(x_hat) + Omega^-1 R^T chi1_tilde + varpi
                + Omega M^-1 eta,                                   chi1_tilde = chi_1 - chi1_hat
with the adaptation (7), per network j = 1..6 (Theta_j: the basis of network j, n nodes; chi1_tilde_j its j-th entry):
    Phi_hat_j = delta (Omega Theta_j(x_hat) chi1_tilde_j + Gamma_j)
    Gamma_j'  = -Omega Theta_j' chi1_tilde_j - Omega' Theta_j chi1_tilde_j + Omega L1 Theta_j chi1_tilde_j
                - sigma Phi_hat_j
which realises Phi_hat_j' = delta (Theta_j (R chi2_tilde)_j - sigma Phi_hat_j) without the unmeasured chi2_tilde
(the printed (7) writes the outer product Theta_j chi1_tilde^T; docs/assumptions/uuv.md). The weights start from
Phi_hat(0) = 0 (`zero_weights`) or from Gamma(0) = 0 (Phi_hat(0) = delta Omega(0) Theta chi1_tilde(0)).
Theta_j' is the exact time derivative of the Gaussian basis along x_hat' (the observer's own right-hand side).

Shapes: the observer's states are packed in one flat vector z = [chi1_hat (6), chi2_hat (6), Omega (1), Gamma (6 n)]
so that the scheme can integrate them with RK4 together with its own states. Units: m, rad; chi2_hat in
Omega * (m/s, rad/s). The arithmetic is compiled (uuv_nn_observer_kernels).
"""

from __future__ import annotations

import math

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.observers import uuv_nn_observer_kernels as K


def rotation_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """R1(zeta) of eq. (1): body (FRD) -> NED rotation, ZYX Euler angles, (3, 3)."""
    R = np.zeros((6, 6))
    K.rotation(phi, theta, psi, R)
    return R[0:3, 0:3].copy()


def euler_rate_matrix(phi: float, theta: float) -> np.ndarray:
    """R2(zeta) of eq. (1): body rates -> ZYX Euler-angle rates, (3, 3)."""
    R = np.zeros((6, 6))
    K.rotation(phi, theta, 0.0, R)
    return R[3:6, 3:6].copy()


def rotation_norm2(theta: float, spectral: bool = True) -> float:
    """||R^T||^2 of R = diag(R1, R2) (eq. (1)); depends on theta only.

    spectral: sigma_max(R)^2 = max(1, sigma_max(R2)^2) = 1 / (1 - |sin theta|) (R1 is orthogonal; R2^T R2 has the
    eigenvalues 1 and sec^2 theta +- |tan theta| sec theta). Frobenius: ||R1||_F^2 + ||R2||_F^2 = 3 + 2 + tan^2 theta
    + sec^2 theta (6 at level attitude)."""
    return float(K.rotation_norm2(float(theta), bool(spectral)))


class NNVelocityObserver:
    """Eqs. (3)-(7). M: the controller's (6, 6) mass-matrix estimate; the basis is shared by the six networks.

    centres (n, 12) and width b act on the scaled input s = input_scale * x_hat, x_hat = [chi1_hat, chi2_hat] (12,):
    Theta_l = exp(-||s - c_l||^2 / b^2).
    """

    N_FIXED = 13     # chi1_hat, chi2_hat, Omega

    def __init__(self, *, L1: float, L2: float, L3: float, delta: float, sigma: float, M: np.ndarray,
                 centres: np.ndarray, width: float, input_scale: np.ndarray, norm: str = "spectral"):
        for name, v in (("L1", L1), ("L2", L2), ("L3", L3), ("delta", delta), ("width", width)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"scheme_params.{name}: must be positive and finite, got {v}")
        if not 0 < sigma < 2:
            raise ConfigError(f"scheme_params.sigma: must lie in (0, 2) (sigma-modification, after (7)), got {sigma}")
        if norm not in ("spectral", "frobenius"):
            raise ConfigError(f"scheme_params.norm: 'spectral' or 'frobenius', got {norm!r}")
        self.spectral = norm == "spectral"
        M = np.asarray(M, dtype=float)
        if M.shape != (6, 6) or not np.all(np.linalg.eigvalsh(0.5 * (M + M.T)) > 0):
            raise ConfigError("observer: the mass-matrix estimate must be a positive definite (6, 6) matrix")
        self.L1, self.L2, self.L3, self.delta, self.sigma = L1, L2, L3, delta, sigma
        self.M, self.Minv = M, np.linalg.inv(M)
        self.centres = np.asarray(centres, dtype=float)
        if self.centres.ndim != 2 or self.centres.shape[1] != 12:
            raise ConfigError(f"observer: RBF centres must have shape (n, 12), got {self.centres.shape}")
        self.n = self.centres.shape[0]
        self.inv_b2 = 1.0 / width**2
        self.scale = np.asarray(input_scale, dtype=float)
        if self.scale.shape != (12,):
            raise ConfigError(f"scheme_params.rbf_input_scale: 12 values needed, got {self.scale.shape}")
        self.size = self.N_FIXED + 6 * self.n
        r2 = 1.0 if self.spectral else 6.0          # ||R^T||^2 at level attitude (set_rotation updates it)
        self.P = np.array([L1, L2, L3, delta, sigma, 1.0 / width**2, float(self.spectral), r2, L2 + 0.25 * r2])
        self.R = np.eye(6)
        self.minv_eta = np.zeros(6)
        # per-evaluation outputs (refreshed by rhs)
        self.theta = np.zeros(self.n)
        self.phi_hat = np.zeros((6, self.n))
        self.nn_out = np.zeros(6)
        self.varrho = np.zeros(6)
        self.kernel_args = (self.P, self.Minv, np.ascontiguousarray(self.centres), self.scale, self.R,
                            self.minv_eta, self.theta, self.phi_hat, self.nn_out, self.varrho, np.zeros(30))

    @property
    def r2(self) -> float:
        """||R^T||^2 at the held attitude."""
        return float(self.P[K.R2])

    @property
    def lam(self) -> float:
        """lambda = L2 + ||R^T||^2 / 4 (eq. (3)) at the held attitude."""
        return float(self.P[K.LAM])

    # --- packing -------------------------------------------------------------------------------------------------
    def initial_state(self, chi1_hat0: np.ndarray, omega0: float) -> np.ndarray:
        """z(0): chi1_hat(0), chi2_hat(0) = 0, Omega(0) = omega0 > 0, Gamma(0) = 0 (so Phi_hat(0) = delta Omega Theta
        chi1_tilde(0), the value (7) gives with Gamma(0) = 0)."""
        if not (math.isfinite(omega0) and omega0 > 0):
            raise ConfigError(f"scheme_params.omega0: Omega(0) must be positive (Sec. 3.1), got {omega0}")
        z = np.zeros(self.size)
        z[0:6] = chi1_hat0
        z[12] = omega0
        return z

    def zero_weights(self, z: np.ndarray, chi1: np.ndarray) -> None:
        """Set Gamma in z so that Phi_hat = delta (Omega Theta(x_hat) chi1_tilde + Gamma) of (7) is zero (in place)."""
        K.zero_weights(z, np.asarray(chi1, dtype=float), self.kernel_args)

    def set_rotation(self, zeta: np.ndarray, R1: np.ndarray | None = None) -> float:
        """R = diag(R1, R2) at the measured angles (held until the next call); returns ||R^T||^2 (rotation_norm2).
        R1 is recomputed from zeta (the argument is accepted for compatibility)."""
        K.set_rotation(np.asarray(zeta, dtype=float), self.kernel_args)
        return self.r2

    def basis(self, xhat: np.ndarray) -> np.ndarray:
        """Theta(x_hat), (n,) (the same buffer each call)."""
        K.basis(np.asarray(xhat, dtype=float), self.kernel_args)
        return self.theta

    def set_input(self, eta6: np.ndarray) -> None:
        """Hold the input eta (6,) for the coming right-hand-side evaluations (precomputes M^-1 eta)."""
        K.set_input(np.asarray(eta6, dtype=float), self.kernel_args)

    def rhs(self, z: np.ndarray, chi1: np.ndarray, varpi: np.ndarray, out: np.ndarray) -> None:
        """Write dz/dt of (6), (7) and Omega into out[:size]; also sets self.varrho = the input-free part of
        chi2_hat' (the varrho of (24)), self.nn_out = Phi_hat^T Theta, self.phi_hat. R (set_rotation) and eta
        (set_input) are held."""
        K.rhs(z, np.asarray(chi1, dtype=float), np.asarray(varpi, dtype=float), self.kernel_args, out)


def diagonal_centres_12(n: int, span: float) -> np.ndarray:
    """n centres evenly spaced on the diagonal of [-span, span]^12 (scaled input space), shape (n, 12)."""
    return np.repeat(np.linspace(-span, span, n)[:, None], 12, axis=1)

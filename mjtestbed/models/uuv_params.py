"""REMUS 100 torpedo parameters (Prestero 2001, Appendix B) for the UUV plants, every value with its source.

All values are in Fossen's convention: body axes FRD (x forward, y starboard, z down), origin at the centre of
buoyancy CB, SI units. Sources are those of reference/uuv_parameters.md (cited as "uuv_parameters.md §n"). The UUV
paper's own plant parameters are not printed (it cites an unidentified reference [30]); this REMUS 100 set is the
project's choice (docs/assumptions/uuv.md).

Munk / added-mass bookkeeping (uuv_parameters.md §4): the plants apply the full added-mass Coriolis term C_A(nu) nu
computed from the added-mass matrix, so every added-mass part of Prestero's combined coefficients is dropped: the
cross terms X_wq ... N_pq (§3.5) entirely, and the Munk parts of Y_ur, Z_uq, M_uw, N_uv, M_uq, N_ur. What remains are
the lift parts (body + fin lift of M_uw, N_uv; fin lift of Y_ur, Z_uq, M_uq, N_ur). The fin-deflection terms
(Y_uu_dr, ...; §3.6) are dropped because the inputs are the moments M and N themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError

_THREE = tuple[float, float, float]


@dataclass(frozen=True)
class UUVParams:
    """Physical and hydrodynamic parameters of the torpedo plants, plus simulation settings.

    Hydrodynamic derivatives keep Prestero's sign convention (X_udot = -0.93 kg means +0.93 kg of added mass).
    """

    # --- rigid body and hydrostatics (uuv_parameters.md §2, §7, §8) ---
    gravity: float = 9.81              # m/s^2; Prestero's m = W/g uses g = 9.81 (uuv_parameters.md §2)
    weight: float = 299.0              # W, N (Prestero Table 2.3 / Appendix; GTRI mass 30.479 kg = W/g)
    buoyancy: float = 306.0            # B, N (Prestero Table 2.3; GTRI; recommended in §8)
    z_g: float = 0.0196                # CG below CB, m, FRD (DTA zg; GTRI c_g 0 0 0.0196)
    inertia: _THREE = (0.177, 3.45, 3.45)   # I_xx, I_yy, I_zz about the origin (CB), kg m^2 (DTA, GTRI, all ports)
    # --- added mass (uuv_parameters.md §3.1) ---
    X_udot: float = -0.93              # kg
    Y_vdot: float = -35.5              # kg
    Z_wdot: float = -35.5              # kg
    Y_rdot: float = 1.93               # kg m (= N_vdot, symmetric)
    Z_qdot: float = -1.93              # kg m (= M_wdot, symmetric)
    K_pdot: float = -0.0141            # kg m^2: the raw physical value (GTRI); Appendix B's -0.0704 is a tuning (§8)
    M_qdot: float = -4.88              # kg m^2
    N_rdot: float = -4.88              # kg m^2
    # --- quadratic drag (uuv_parameters.md §3.2, §3.3; physical/raw values recommended in §8) ---
    X_uu: float = -1.62                # kg/m (Appendix B)
    Y_vv: float = -131.0               # kg/m (raw value, GTRI; Appendix B prints x10)
    Z_ww: float = -131.0               # kg/m (raw value)
    Y_rr: float = 0.632                # kg m/rad^2
    Z_qq: float = -0.632               # kg m/rad^2
    M_ww: float = 3.18                 # kg
    N_vv: float = -3.18                # kg
    M_qq: float = -9.4                 # kg m^2/rad^2 (raw value, GTRI; Appendix B -188 is a tuning)
    N_rr: float = -9.4                 # kg m^2/rad^2 (raw value; Appendix B -94)
    K_pp: float = -0.130               # kg m^2/rad^2
    # --- lift, Munk parts removed (uuv_parameters.md §3.4, §4) ---
    Y_uv: float = -28.6                # kg/m, body lift (no added-mass part)
    Z_uw: float = -28.6                # kg/m
    M_uw: float = 24.0 - 34.57         # kg: Appendix B 24.0 minus Munk part -(Z_wdot - X_udot) = 34.57 (§4)
    N_uv: float = -24.0 + 34.57        # kg: Appendix B -24.0 minus Munk part -(X_udot - Y_vdot) = -34.57 (§4)
    Y_ur: float = 5.22 + 0.93          # kg/rad: Appendix B 5.22 minus Munk part X_udot = -0.93 (fin lift 6.15, §4)
    Z_uq: float = -5.22 - 0.93         # kg/rad: Appendix B -5.22 minus Munk part -X_udot = +0.93 (§4)
    M_uq: float = -2.00 - 1.93         # kg m/rad: Appendix B -2.00 minus Munk part -Z_qdot = +1.93 (§4)
    N_ur: float = -2.00 - 1.93         # kg m/rad: Appendix B -2.00 minus Munk part Y_rdot = +1.93 (§4)
    rho_water: float = 1030.0          # kg/m^3 (Prestero/DTA/GTRI); only used for the visual hull size
    length: float = 1.33               # m (DTA 1.3327), visual only
    diameter: float = 0.191            # m (DTA, Ariza), visual only
    # --- model switches (tests; the scenarios use the defaults) ---
    added_mass: bool = True            # False: M_A = 0 (hydrostatics checks)
    hydrodynamic_forces: bool = True   # False: no drag/lift (free-body and hydrostatic checks)
    # --- simulation ---
    timestep: float = 0.005            # s: MuJoCo physics step or RK4 substep (assumed; 1-10 ms allowed)
    integrator: str = "implicitfast"   # MuJoCo integrator (mujoco_notes.md §10: implicitfast, 1-10 ms); "heun": the
                                       # plant's own second-order step from two MuJoCo dynamics evaluations
    measure_velocities: bool = False   # output() adds the body velocities (the full-state comparison scheme only)

    def __post_init__(self):
        for name in ("gravity", "weight", "buoyancy", "z_g", "timestep", "rho_water", "length", "diameter"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"plant_params.{name}: must be positive and finite, got {v!r}")
        if not 1e-4 <= self.timestep <= 0.02:
            raise ConfigError(f"plant_params.timestep: {self.timestep} s outside the allowed 0.0001-0.02 s "
                              "(validated 0.001-0.01 s)")
        if len(self.inertia) != 3 or not all(math.isfinite(v) and v > 0 for v in self.inertia):
            raise ConfigError(f"plant_params.inertia: three positive values (I_xx, I_yy, I_zz) needed, got "
                              f"{self.inertia}")
        if self.integrator not in ("implicitfast", "implicit", "Euler", "heun"):
            raise ConfigError(f"plant_params.integrator: {self.integrator!r}; allowed: implicitfast, implicit, "
                              "Euler, heun (MuJoCo's RK4 is not available with the mass-matrix edit: mj_step2 "
                              "integrates once)")
        for name in ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot"):
            if not getattr(self, name) <= 0:
                raise ConfigError(f"plant_params.{name}: added-mass derivatives must be <= 0, got "
                                  f"{getattr(self, name)}")
        if not np.all(np.linalg.eigvalsh(self.mass_matrix()) > 0):
            raise ConfigError("plant_params: M_RB + M_A is not positive definite")

    @property
    def mass(self) -> float:
        """m = W / g (uuv_parameters.md §8: the mass must match the weight used by the restoring forces)."""
        return self.weight / self.gravity

    def rigid_body_mass_matrix(self) -> np.ndarray:
        """M_RB about CB (Fossen 2011, eq. (3.44)): [[m I, -m S(r_g)], [m S(r_g), I_o]], r_g = (0, 0, z_g). (6, 6)"""
        m, zg = self.mass, self.z_g
        M = np.zeros((6, 6))
        M[0, 0] = M[1, 1] = M[2, 2] = m
        M[3, 3], M[4, 4], M[5, 5] = self.inertia
        M[0, 4] = M[4, 0] = m * zg
        M[1, 3] = M[3, 1] = -m * zg
        return M

    def added_mass_matrix(self) -> np.ndarray:
        """M_A (Fossen): minus the acceleration derivatives, symmetric (N_vdot = Y_rdot, M_wdot = Z_qdot). (6, 6)"""
        A = np.zeros((6, 6))
        if not self.added_mass:
            return A
        A[0, 0], A[1, 1], A[2, 2] = -self.X_udot, -self.Y_vdot, -self.Z_wdot
        A[3, 3], A[4, 4], A[5, 5] = -self.K_pdot, -self.M_qdot, -self.N_rdot
        A[1, 5] = A[5, 1] = -self.Y_rdot
        A[2, 4] = A[4, 2] = -self.Z_qdot
        return A

    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A, (6, 6), FRD at CB."""
        return self.rigid_body_mass_matrix() + self.added_mass_matrix()

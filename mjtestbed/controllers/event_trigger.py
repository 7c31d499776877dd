"""Relative-threshold event trigger (Xing et al. 2017; quadrotor paper eqs. (7), (38)-(39))."""

from __future__ import annotations

import numpy as np

from mjtestbed.controllers import event_trigger_kernels as K
from mjtestbed.errors import ConfigError


class RelativeThresholdTrigger:
    """Holds the transmitted input U per channel; transmits the new value when |U_bar - U| >= rho |U| + gamma2.

    Checked once per control tick, so at most one event per channel per tick. The first check after reset always
    transmits (t_0 = 0). Arrays of shape (channels,). Compiled (controllers/event_trigger_kernels.py).
    alloc(shape) -> zeroed float array: where the float buffers live (default: their own arrays).
    """

    def __init__(self, rho: np.ndarray, gamma2: np.ndarray, alloc=np.zeros):
        rho, gamma2 = np.asarray(rho, dtype=float), np.asarray(gamma2, dtype=float)
        if np.any(rho <= 0) or np.any(rho >= 1):
            raise ConfigError(f"trigger rho: must lie in (0, 1), got {rho.tolist()}")
        if np.any(gamma2 <= 0):
            raise ConfigError(f"trigger gamma2: must be positive, got {gamma2.tolist()}")
        self.rho, self.gamma2, self.held, self.first = alloc(rho.shape), alloc(rho.shape), alloc(rho.shape), alloc(1)
        self.rho[...], self.gamma2[...], self.first[0] = rho, gamma2, 1.0     # first: 1.0 until the first check
        self.fired = np.zeros(rho.shape, dtype=bool)

    def reset(self) -> None:
        self.held[:] = 0.0
        self.fired[:] = False
        self.first[0] = 1.0

    def update(self, u_bar: np.ndarray) -> np.ndarray:
        """Apply eq. (39) to the continuous control u_bar; returns the held input (the same array each call)."""
        K.update(np.asarray(u_bar, dtype=float), self.rho, self.gamma2, self.held, self.fired, self.first)
        return self.held

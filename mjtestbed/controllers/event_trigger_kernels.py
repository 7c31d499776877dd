"""Compiled relative-threshold trigger (numba), eqs. (38)-(39) of the quadrotor paper: the only implementation of
RelativeThresholdTrigger.update (controllers/event_trigger.py)."""

from __future__ import annotations

from mjtestbed.kernels import njit


@njit(cache=True)
def update(u_bar, rho, gamma2, held, fired, first):
    """Transmit u_bar per channel where |u_bar - held| >= rho |held| + gamma2 (39), every channel at the first
    check after reset (first[0] != 0, then cleared); held (channels,) updated, fired (channels,) bool."""
    if first[0] != 0.0:
        first[0] = 0.0
        for i in range(held.shape[0]):
            fired[i] = True
    else:
        for i in range(held.shape[0]):
            fired[i] = abs(u_bar[i] - held[i]) >= rho[i] * abs(held[i]) + gamma2[i]
    for i in range(held.shape[0]):
        if fired[i]:
            held[i] = u_bar[i]

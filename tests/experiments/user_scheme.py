"""A user's quadrotor scheme for the tests (named as tests.experiments.user_scheme:Hover): altitude PD around the
nominal model's hover lift, with its parameters declared as a dataclass; it counts its resets and keeps what its
factory was handed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class HoverGains:
    """kp (1/s^2), kd (1/s): the altitude loop; tilt: the commanded roll moment (N, a test of a tuple field)."""

    kp: float = 4.0
    kd: float = 3.0
    steps: int = 1
    tilt: tuple[float, float] = (0.0, 0.0)
    name: str = "hover"


class Hover:
    """u_l = m (g + kp (r_z - z) - kd zdot), no moments; m, g from the nominal model."""

    params = HoverGains
    resets = 0
    seen: list = []

    def __init__(self, scenario):
        Hover.seen.append(scenario)
        self.g, self.m, self.grav = scenario.scheme_params, scenario.nominal.mass, scenario.nominal.gravity

    def reset(self, t0, y0):
        Hover.resets += 1

    def step(self, t, y, ref):
        lift = self.m * (self.grav + self.g.kp * (ref[2] - y[2]) - self.g.kd * y[8])
        return np.array([lift, self.g.tilt[0], self.g.tilt[1], 0.0])

"""One Gymnasium environment class for every plant: the scenario's plant, references, disturbances and noise.

Per step (one control tick of the scenario's dt, input held over the tick, as the closed-loop runner does):
    action   u: the plant input (spec.input_names, spec.input_units), clipped to the action space, which is the
             plant's actuator limits (experiments.limits) or, where the plant has none, the bounds of the vehicle
             record's environment (experiments.vehicle.EnvSpec)
    observe  [y (measured output, with the scenario's sensor noise), r (the reference at the new time)]
    reward   -sum_i ((x_i - r_i) / s_i)^2 over the environment's tracked pairs (true state x, reference r, scale s)
    terminated  the state left the plant's divergence envelope (spec.envelope), became non-finite, or the plant
             refused the step (e.g. the FAHV leaving its model's altitude range)
    truncated   the scenario's duration is reached
    info        {"t": time after the step (s)}, and when the episode ends "termination": why, e.g. "state z=-3.1
             (envelope +/-3)", "observation not finite", the plant's refusal, or "duration reached"
reset(seed=...) seeds the sensor noise (np_random); the initial state is the scenario's (options={"x0": x0}
overrides it), so a seeded reset is deterministic. Keyword arguments of gymnasium.make() are scenario overrides
(as mjtestbed.scenario takes them: duration=5, plant="analytic", setup__radius=1.0, ...).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import registry
from mjtestbed.experiments.runner import divergence
from mjtestbed.experiments.vehicle import EnvSpec


def environments() -> dict[str, EnvSpec]:
    """{env id: EnvSpec} of every registered vehicle whose record has an environment (its `env`)."""
    return {v.env.id: v.env for v in registry.vehicles() if v.env is not None}


class TrackingEnv(gym.Env):
    """A scenario's plant as a Gymnasium environment (module docstring)."""

    metadata = {"render_modes": []}

    def __init__(self, env_id: str, render_mode=None, **overrides):
        from mjtestbed.api import scenario
        from mjtestbed.experiments.limits import input_limits

        envs = environments()
        if env_id not in envs:
            raise ConfigError(f"env_id: unknown environment {env_id!r}; known: {', '.join(envs)}")
        self.env_spec = envs[env_id]
        self.scenario = scenario(self.env_spec.scenario, **overrides)
        self.case = registry.build_case(self.scenario)
        self.plant = self.case.plant
        spec = self.plant.spec
        limits = input_limits(self.scenario, self.plant)
        if limits is not None:
            lo, hi = np.array([l for l, _ in limits]), np.array([h for _, h in limits])
        elif self.env_spec.bounds is not None:
            lo, hi = self.env_spec.bounds(self.scenario)
        else:
            raise ConfigError(f"{env_id}: the plant has no actuator limits and the environment no bounds: the "
                              "action space is undefined")
        self.action_space = gym.spaces.Box(lo.astype(np.float64), hi.astype(np.float64), dtype=np.float64)
        n_obs = spec.ny + len(self.case.reference_names)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float64)
        self.observation_names = tuple(f"y/{n}" for n in spec.output_names) + tuple(
            f"r/{n}" for n in self.case.reference_names)
        self.render_mode = render_mode
        self._envelope = np.asarray(spec.envelope, dtype=float)
        self._track = np.array([(i, j) for i, j, _ in self.env_spec.tracked], dtype=int)
        self._scale = np.array([s for _, _, s in self.env_spec.tracked])
        self._noise = None if self.case.noise_std is None else np.asarray(self.case.noise_std, dtype=float)
        self._k = 0
        self._n = self.scenario.n_ticks

    def _observe(self) -> np.ndarray:
        y = np.asarray(self.plant.output(), dtype=float)
        if self._noise is not None:
            y = y + self._noise * self.np_random.standard_normal(y.shape)
        r = np.asarray(self.case.reference(self._k * self.scenario.dt), dtype=float)
        return np.concatenate([y, r])

    def _reward(self, x: np.ndarray) -> float:
        r = self.case.reference(self._k * self.scenario.dt)
        e = (x[self._track[:, 0]] - np.asarray(r)[self._track[:, 1]]) / self._scale
        return -float(e @ e)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        x0 = (options or {}).get("x0", self.case.x0)
        self.plant.reset(np.asarray(x0, dtype=float))
        self._k = 0
        return self._observe(), {"t": 0.0}

    def step(self, action):
        u = np.clip(np.asarray(action, dtype=float), self.action_space.low, self.action_space.high)
        t = self._k * self.scenario.dt
        d = self.case.disturbance(t) if self.case.disturbance is not None else None
        info = {}
        try:
            self.plant.step(u, self.scenario.dt, d)
            x = np.asarray(self.plant.state(), dtype=float)
            why = divergence(x, u, self._envelope, self.plant.spec)
        except (ArithmeticError, ValueError) as e:      # the plant refused the step: out of its model's range
            x = np.asarray(self.plant.state(), dtype=float)
            why = f"the plant refused the step: {type(e).__name__}: {e}"
        self._k += 1
        info["t"] = self._k * self.scenario.dt
        obs = self._observe()
        if not why and not np.all(np.isfinite(obs)):
            why = "observation not finite"
        obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
        truncated = self._k >= self._n
        if why or truncated:
            info["termination"] = why or "duration reached"
        reward = self._reward(x) if np.all(np.isfinite(x)) else -1e6
        return obs, reward, bool(why), truncated, info


def register_envs() -> None:
    """Register every vehicle's environment with Gymnasium (idempotent)."""
    for env_id in environments():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="mjtestbed.envs.tracking:TrackingEnv", kwargs={"env_id": env_id})

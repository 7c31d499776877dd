"""The Gymnasium environments: the checker passes, seeded resets are deterministic, the envelope terminates."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
import mjtestbed.envs  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

IDS = sorted(mjtestbed.envs.environments())


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_and_the_action_space_is_finite(env_id):
    env = gym.make(env_id, duration=0.5)
    check_env(env.unwrapped, skip_render_check=True)
    space = env.action_space
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high)) and np.all(space.low < space.high)
    assert env.observation_space.shape == (len(env.unwrapped.observation_names),)


@pytest.mark.parametrize("env_id", IDS)
def test_a_seeded_episode_is_deterministic(env_id):
    def rollout():
        env = gym.make(env_id, duration=0.5)
        obs, _ = env.reset(seed=7)
        env.action_space.seed(7)
        out = [obs]
        for _ in range(10):
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            out.append(np.append(obs, reward))
        return out

    a, b = rollout(), rollout()
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_leaving_the_envelope_terminates_and_the_duration_truncates():
    env = gym.make("mjtestbed/Quadrotor-v0", duration=0.003)
    x0 = np.zeros(12)
    x0[3] = 1.449                                    # roll just inside the 1.45 rad envelope, rolling on
    x0[9] = 5.0
    env.reset(seed=0, options={"x0": x0})
    hover = np.array([19.6, 0.0, 0.0, 0.0])
    _, reward, terminated, truncated, info = env.step(hover)
    assert terminated and reward < 0
    assert info["termination"].startswith("state phi=") and "envelope +/-1.45" in info["termination"]
    env.reset(seed=0)
    steps = [env.step(hover) for _ in range(3)]
    flags = [s[2:4] for s in steps]
    assert flags[-1] == (False, True) and not any(t for t, _ in flags)
    assert steps[-1][4]["termination"] == "duration reached"
    assert all("termination" not in s[4] for s in steps[:-1])


def test_the_reward_is_minus_the_squared_scaled_tracking_error():
    env = gym.make("mjtestbed/Torpedo-v0", duration=0.1)
    obs, _ = env.reset(seed=0)
    _, reward, *_ = env.step(np.zeros(3))
    x = env.unwrapped.plant.state()
    r = env.unwrapped.case.reference(env.unwrapped.scenario.dt)
    assert reward == pytest.approx(-np.sum((x[:3] - r[:3]) ** 2))

"""Every family: gym.make, reset, a few steps (default); many resets without initial
interpenetration, random-action episodes without failures and the checkers (slow)."""

import gymnasium as gym
import numpy as np
import pytest

import dart_drake.envs  # noqa: F401  (registers the envs)
from dart_drake.envs import DartEnv, env_id
from dart_drake.families import family_names

FAMILIES = sorted(family_names())


@pytest.mark.parametrize("family", FAMILIES)
def test_family_makes_resets_and_steps(family):
    env = gym.make(env_id(family), split="seen", instruction_set="full",
                   instances=[f"{family}/seen/000"])
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert info["instance_id"] == f"{family}/seen/000"
    assert not info["initial_robot_object_contact"]
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(np.zeros(26, np.float32))
        assert np.isfinite(reward) and "failure" not in info
    assert env.observation_space.contains(obs)
    # the camera sees the object: functional-part and object points in the cloud
    classes = set(np.unique(obs["point_cloud"][:512, 3]).tolist())
    assert {0.0, 1.0} <= classes, classes
    env.close()


@pytest.mark.slow
@pytest.mark.parametrize("family", FAMILIES)
def test_family_sweep(family):
    from gymnasium.utils.env_checker import check_env

    env = DartEnv(family=family, max_cached_diagrams=32)
    rng = np.random.default_rng(0)
    for seed in range(20):
        env.reset(seed=seed)
        assert not env.robot_object_penetration(), (family, seed, env.instance_id)
    for seed in range(3):
        env.reset(seed=100 + seed)
        for _ in range(40):
            *_, terminated, truncated, info = env.step(rng.uniform(-1, 1, 26))
            assert "failure" not in info, info.get("failure")
            if terminated or truncated:
                break
    check_env(gym.make(env_id(family), instances=[f"{family}/unseen/000"],
                       split="unseen").unwrapped)

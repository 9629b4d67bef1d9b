"""``dart_drake/Drawer-v0``: the checkers of Gymnasium and Stable-Baselines3, and the
scripted oracle pulling a drawer open through the env (success from the env's own
outputs)."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

from dart_drake.envs import DartEnv
from dart_drake.oracle import run_env_episode


@pytest.fixture(scope="module")
def env():
    e = gym.make("dart_drake/Drawer-v0", instances=["drawer/seen/001"]).unwrapped
    assert isinstance(e, DartEnv)
    yield e
    e.close()


def test_gymnasium_and_sb3_checkers(env):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(env, warn=True)
    messages = [str(w.message) for w in caught]
    assert all("point_cloud has an unconventional shape" in m for m in messages), messages


def test_reset_labels_the_drawer_and_its_propositions(env):
    obs, info = env.reset(seed=3)
    assert info["instance_id"] == "drawer/seen/001"
    assert not info["initial_robot_object_contact"]
    assert {0.0, 1.0} <= set(np.unique(obs["point_cloud"][:512, 3]).tolist())
    assert env.current.task.propositions >= {"drawer_approached", "handle_grasped",
                                             "drawer_opened"}


def test_oracle_pulls_the_drawer_open_through_the_env(env):
    result = run_env_episode(env, "drawer/seen/001", 0)
    assert result.failure is None
    assert result.success and result.extra["env_is_success"], result.to_dict()
    assert result.max_progress >= 0.8

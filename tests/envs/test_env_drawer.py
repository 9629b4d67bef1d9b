"""``dart_drake/Drawer-v0``: the checkers of Gymnasium and Stable-Baselines3, and the
scripted oracle pulling a drawer open through the env (success from the env's own
outputs)."""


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

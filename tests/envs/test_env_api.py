"""DartEnv: spaces, registration, checkers, determinism, action validation."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import dart_drake.envs as envs
from dart_drake.envs import DartEnv, env_id
from dart_drake.envs.config import EnvConfig
from dart_drake.envs.diagram import ltl_vocabulary
from dart_drake.families import family_names
from dart_drake.ltl import parse, tokens
from dart_drake.systems.observation import PROPRIOCEPTION_SIZE

ONE = ["laptop/seen/000"]


@pytest.fixture(scope="module")
def env():
    e = gym.make("dart_drake/Laptop-v0", instances=ONE).unwrapped  # keeps the spec
    assert isinstance(e, DartEnv)
    yield e
    e.close()


def _actions(n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [(0.4 * rng.uniform(-1, 1, 26)).astype(np.float32) for _ in range(n)]


def test_every_family_is_registered():
    for family in family_names():
        spec = gym.spec(env_id(family))
        assert spec.entry_point == envs.ENTRY_POINT
        assert spec.kwargs["family"] == family
    assert env_id("laptop") == "dart_drake/Laptop-v0"
    with pytest.raises(ValueError, match="family"):
        env_id("chair")


def test_spaces(env):
    assert env.action_space.shape == (26,)
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    space = env.observation_space
    assert space["point_cloud"].shape == (512 + 15 * 8, 4)
    assert space["proprioception"].shape == (PROPRIOCEPTION_SIZE,)
    assert space["ltl_tokens"].shape == (32,)
    assert np.all(space["ltl_tokens"].nvec == len(ltl_vocabulary()))
    assert space["mpo"].shape == (3,)
    obs, info = env.reset(seed=3)
    assert space.contains(obs)
    assert info["instance_id"] == ONE[0]


def test_observation_content(env):
    obs, info = env.reset(seed=5)
    cloud = obs["point_cloud"]
    assert np.all(np.isin(cloud[:512, 3], [0, 1, 2, 3]))
    assert np.all(cloud[512:, 3] == 2)  # imagined finger points are hand points
    # reset does not progress the formula: the tokens are the instruction's own prefix tokens
    words = ltl_vocabulary().decode(obs["ltl_tokens"])
    assert words == list(tokens(parse(info["instruction"])))
    # proprioception: palm centre position against the plant's kinematics
    ed = env.current
    plant, pc = ed.plant, ed.plant_context()
    from dart_drake.models.robot import PALM_CENTER_P

    p = plant.CalcPointsPositions(pc, ed.station.robot.palm_body.body_frame(),
                                  PALM_CENTER_P.reshape(3, 1), plant.world_frame()).ravel()
    np.testing.assert_allclose(obs["proprioception"][30:33], p, atol=1e-6)
    np.testing.assert_allclose(obs["proprioception"][0:6],
                               plant.GetPositions(pc, ed.station.robot.arm), atol=1e-6)
    R = ed.station.robot.palm_body.EvalPoseInWorld(pc).rotation().matrix()
    np.testing.assert_allclose(obs["proprioception"][33:39], np.r_[R[:, 0], R[:, 1]], atol=1e-6)
    hand = [j.get_angle(pc) for j in ed.station.robot.hand.joints]
    np.testing.assert_allclose(obs["proprioception"][6:30], hand, atol=1e-6)
    assert obs["proprioception"][45] == 0.0
    assert np.all(obs["mpo"] == 0)
    env.step(np.zeros(26))
    a = np.zeros(26)  # hand targets mid-range
    a[1] = 0.6  # 0.3 m/s along +y
    p0 = env.step(a)[0]["proprioception"]
    p1, *_ = env.step(a)
    assert p1["proprioception"][45] == pytest.approx(3 / 250)
    # palm velocity: close to the finite difference of the palm position over the step
    v = p1["proprioception"][39:42]
    dp = (p1["proprioception"][30:33] - p0[30:33]) / 0.04
    assert abs(v[1] - 0.3) < 0.1 and np.linalg.norm(v - dp) < 0.1, (v, dp)


@pytest.mark.parametrize("env_id, instance", [("dart_drake/Laptop-v0", ONE[0]),
                                              ("dart_drake/Drawer-v0", "drawer/seen/001")])
def test_gymnasium_and_sb3_checkers(env_id, instance):
    """Every env passes both checkers (the drawer: the one prismatic family)."""
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, instances=[instance]).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(env, warn=True)
    messages = [str(w.message) for w in caught]
    # the only remark: a (N, 4) point cloud wants a custom (PointNet) feature extractor
    assert all("point_cloud has an unconventional shape" in m for m in messages), messages
    env.close()


def _equal_obs(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in a) and a.keys() == b.keys()


def test_reset_with_a_seed_is_reproducible(env):
    o1, i1 = env.reset(seed=11)
    env.step(np.full(26, 0.3))
    o2, i2 = env.reset(seed=11)
    assert _equal_obs(o1, o2)
    assert i1["instruction"] == i2["instruction"]
    np.testing.assert_array_equal(i1["object_pose_xy_yaw"], i2["object_pose_xy_yaw"])
    o3, i3 = env.reset(seed=12)
    assert not np.array_equal(i1["object_pose_xy_yaw"], i3["object_pose_xy_yaw"])


def _rollout(e: DartEnv, seed: int, actions) -> list:
    obs, _ = e.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, info = e.step(a)
        out.append((obs, r, term, trunc, info["reward_terms"], info["stage"]))
        if term or trunc:
            break
    return out


def test_fixed_actions_give_bit_identical_trajectories_in_two_envs(env):
    actions = _actions(12, seed=1)
    other = DartEnv(family="laptop", instances=ONE)
    a, b = _rollout(env, 21, actions), _rollout(other, 21, actions)
    assert len(a) == len(b) == 13
    assert _equal_obs(a[0], b[0])
    for (oa, ra, ta, tra, ka, sa), (ob, rb, tb, trb, kb, sb) in zip(a[1:], b[1:], strict=True):
        assert _equal_obs(oa, ob)
        assert ra == rb and ta == tb and tra == trb and sa == sb and ka == kb
    # and a rerun in the same env after other episodes
    c = _rollout(env, 21, actions)
    assert all(_equal_obs(x[0], y[0]) for x, y in zip(a[1:], c[1:], strict=True))
    other.close()


def test_non_finite_and_malformed_actions_raise_before_stepping(env):
    env.reset(seed=0)
    t0 = env.current.simulator.get_context().get_time()
    for bad in (np.full(26, np.nan), np.r_[np.zeros(25), np.inf]):
        with pytest.raises(ValueError, match="non-finite"):
            env.step(bad)
    with pytest.raises(ValueError, match="26"):
        env.step(np.zeros(7))
    assert env.current.simulator.get_context().get_time() == t0
    obs, *_ = env.step(np.full(26, 5.0))  # out of range: clipped, not an error
    assert env.observation_space.contains(obs)


def test_truncation_at_the_horizon():
    e = DartEnv(family="laptop", instances=ONE, horizon=3)
    e.reset(seed=0)
    flags = [e.step(np.zeros(26))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    e.close()


def test_config_validation():
    with pytest.raises(ValueError, match="family"):
        EnvConfig(family="chair")
    with pytest.raises(ValueError, match="split"):
        EnvConfig(split="test")
    with pytest.raises(ValueError, match="instruction_set"):
        EnvConfig(instruction_set="easy")
    with pytest.raises(ValueError, match="instances"):
        EnvConfig(family="laptop", instances=["toilet/seen/000"])
    with pytest.raises(ValueError, match="horizon"):
        EnvConfig(horizon=0)
    with pytest.raises(ValueError, match="success"):
        EnvConfig(success="sometimes")
    assert EnvConfig(instruction_set="complex").success_mode == "ltl"
    assert EnvConfig(instruction_set="full").success_mode == "task"
    from dart_drake.envs.config import load_env_config

    loaded = load_env_config(data="family: toilet\nsplit: unseen\nreward: {mpr_weight: 0.5}\n")
    assert (loaded.family, loaded.split, loaded.reward.mpr_weight) == ("toilet", "unseen", 0.5)
    with pytest.raises(ValueError, match="family"):
        load_env_config(data="family: chair\n")
    with pytest.raises(ValueError, match="reset options"):
        DartEnv(family="laptop", instances=ONE).reset(options={"pose": None})

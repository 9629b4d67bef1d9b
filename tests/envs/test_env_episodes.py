"""DartEnv episodes: solver failures, LTL termination and reward, task success, the MPO
hook, per-reset sampling and the per-instance diagram cache."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from dart_drake.envs import DartEnv
from dart_drake.models.objects.poses import sample_object_pose
from dart_drake.models.objects.registry import list_instances
from dart_drake.systems.rewards import RewardConfig
from dart_drake.systems.settable_pose import object_pose

ONE = ["laptop/seen/000"]


class _FailingSimulator:
    """Forwards to a real Simulator, but AdvanceTo raises like a failed SAP solve."""

    def __init__(self, simulator) -> None:
        self._simulator = simulator

    def __getattr__(self, name):
        return getattr(self._simulator, name)

    def AdvanceTo(self, t):  # noqa: N802 (Drake's name)
        raise RuntimeError("SapSolver: the solver failed to converge (injected)")


def test_solver_failure_ends_the_episode_as_terminated_with_info():
    env = DartEnv(family="laptop", instances=ONE)
    obs0, _ = env.reset(seed=0)
    obs1, *_ = env.step(np.zeros(26))
    real = env.current.simulator
    env.current.simulator = _FailingSimulator(real)
    obs, reward, terminated, truncated, info = env.step(np.zeros(26))
    assert terminated and not truncated and reward == 0.0
    assert "injected" in info["failure"] and not info["is_success"]
    assert all(np.array_equal(obs[k], obs1[k]) for k in obs)  # the last valid observation
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(26))
    env.current.simulator = real
    obs2, _ = env.reset(seed=0)  # training goes on
    assert all(np.array_equal(obs2[k], obs0[k]) for k in obs0)
    env.step(np.zeros(26))


def test_a_real_sap_failure_is_caught():
    env = DartEnv(family="laptop", instances=ONE)
    env.reset(seed=0)
    plant, pc = env.current.plant, env.plant_context
    plant.SetVelocities(pc, np.full(plant.num_velocities(), 1e6))  # absurd: SAP diverges
    *_, terminated, truncated, info = env.step(np.zeros(26))
    # SAP either reports non-convergence or its linear solve fails to factorize.
    assert terminated and not truncated
    assert "SAP" in info["failure"] or "factorization" in info["failure"], info["failure"]
    env.reset(seed=0)
    assert not env.step(np.zeros(26))[2]


def test_ltl_violation_terminates_with_the_penalty():
    env = DartEnv(family="laptop", instances=ONE,
                  instructions=["!hand_released U screen_opened"],
                  reward=RewardConfig(ltl_reward=True, r_phi=5.0))
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(np.zeros(26))
    # the hand starts clear of the laptop: hand_released holds in s_1 and violates "!r U s"
    assert info["ltl_violated"] and terminated and not truncated and not info["is_success"]
    assert info["reward_terms"]["ltl"] == pytest.approx(-5.0)
    assert reward == pytest.approx(sum(info["reward_terms"].values()))
    assert info["formula"] == "false"


def test_ltl_satisfaction_is_success_in_ltl_mode_and_pays_the_bonus_once():
    env = DartEnv(family="laptop", instances=ONE, instructions=["F hand_released"],
                  success="ltl", reward=RewardConfig(ltl_reward=True, r_phi=5.0))
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.zeros(26))
    assert terminated and info["is_success"] and info["ltl_satisfied"]
    assert info["reward_terms"]["ltl"] == pytest.approx(5.0)
    off = DartEnv(family="laptop", instances=ONE, instructions=["F hand_released"],
                  success="ltl")  # ltl_reward off: no bonus, same termination
    off.reset(seed=0)
    _, _, terminated, _, info = off.step(np.zeros(26))
    assert terminated and info["reward_terms"]["ltl"] == 0.0


def test_task_success_terminates_in_task_mode():
    env = DartEnv(family="laptop", instances=ONE)
    env.reset(seed=0)
    task = env.current.task
    task.joint.set_angle(env.plant_context, task.q_goal)  # screen fully open
    _, _, terminated, truncated, info = env.step(np.zeros(26))
    assert info["task_success"] and info["is_success"] and terminated and not truncated
    assert info["progress"] > 0.95


def test_mpo_provider_sets_the_observation_and_the_mpr_reward():
    point = np.array([0.8, 0.05, 0.3])
    calls = []

    def provider(obs, info):
        calls.append((obs["point_cloud"].shape, info["instance_id"]))
        return point

    env = DartEnv(family="laptop", instances=ONE, reward=RewardConfig(mpr_weight=2.0))
    obs, _ = env.reset(seed=0)
    assert np.all(obs["mpo"] == 0) and env.step(np.zeros(26))[4]["reward_terms"]["mpr"] == 0
    env.set_mpo_provider(provider)
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(obs["mpo"], point, rtol=1e-6)
    obs, _, _, _, info = env.step(np.zeros(26))
    palm = obs["proprioception"][30:33].astype(float)  # robot base frame = world here
    expected = 2.0 * min(1.0 / np.linalg.norm(palm - point), 10.0)
    assert info["reward_terms"]["mpr"] == pytest.approx(expected, rel=1e-5)
    assert len(calls) == 2 and calls[0] == ((632, 4), ONE[0])


def test_reset_draws_instance_then_pose_from_the_seed():
    env = DartEnv(family="laptop", instances=list_instances("laptop", "seen")[:3])
    for seed in (0, 1, 2):
        _, info = env.reset(seed=seed)
        rng = np.random.default_rng(seed)  # gymnasium seeds np_random the same way
        iid = env._instances[int(rng.integers(3))]
        X = sample_object_pose("laptop", rng)
        assert info["instance_id"] == iid
        np.testing.assert_allclose(object_pose(env.current.station, env.plant_context)
                                   .GetAsMatrix34(), X.GetAsMatrix34(), atol=1e-12)
    X = RigidTransform(RollPitchYaw(0, 0, 0.4), [0.85, -0.05, 0.0])
    _, info = env.reset(seed=0, options={"object_pose": X, "instance_id": ONE[0]})
    np.testing.assert_allclose(info["object_pose_xy_yaw"], [0.85, -0.05, 0.4], atol=1e-12)
    for _ in range(5):
        env.step(np.zeros(26))
    np.testing.assert_allclose(object_pose(env.current.station, env.plant_context)
                               .GetAsMatrix34(), X.GetAsMatrix34(), atol=1e-12)


def test_diagram_cache_is_lru_and_rebuilt_diagrams_reproduce_episodes():
    ids = list_instances("laptop", "seen")[:2]
    env = DartEnv(family="laptop", instances=ids, max_cached_diagrams=1)
    first, _ = env.reset(seed=4, options={"instance_id": ids[0]})
    built = env.current
    env.reset(seed=4, options={"instance_id": ids[1]})
    assert env.cached_instances == [ids[1]]
    again, _ = env.reset(seed=4, options={"instance_id": ids[0]})
    assert env.current is not built  # evicted and rebuilt
    assert all(np.array_equal(first[k], again[k]) for k in first)
    env2 = DartEnv(family="laptop", instances=ids, max_cached_diagrams=4)
    for i in ids + ids:
        env2.reset(seed=0, options={"instance_id": i})
    assert env2.cached_instances == ids


def test_penetration_check_sees_a_hand_inside_a_toilet():
    from dart_drake.models.robot import ROBOT_HOME_ARM_Q

    env = DartEnv(family="toilet", instances=["toilet/seen/014"])
    X = RigidTransform(RollPitchYaw(0, 0, -0.64), [0.72, 0.13, 0.0])
    _, info = env.reset(seed=0, options={"object_pose": X})
    assert not info["initial_robot_object_contact"]  # toilets start with the palm at 0.95 m
    env.current.plant.SetPositions(env.plant_context, env.current.station.robot.arm,
                                   ROBOT_HOME_ARM_Q)  # palm at 0.6 m: fingers in the tank
    assert env.robot_object_penetration()


@pytest.mark.parametrize("family", ["toilet", "laptop", "faucet", "bucket", "trashcan", "box",
                                    "dispenser"])
def test_a_successful_oracle_episode_earns_the_near_stage_rewards(family):
    # The scripted oracle solves every family; its grasp must take the dense reward past
    # stage 1 (palm near the handle), or the contact/progress terms would be unreachable
    # for the grasps that work in this simulation (docs/tasks.md, "Stage distance").
    from dart_drake.oracle.episode import run_env_episode

    env = DartEnv(family=family, instances=[f"{family}/seen/000"])
    stages, labels, contact = set(), set(), [0.0]

    def on_step(env, oracle, info):
        stages.add(info["stage"])
        contact[0] += info["reward_terms"]["contact"]
        labels.update(env.current.task.true_propositions(env.plant_context))

    result = run_env_episode(env, f"{family}/seen/000", 0, on_step=on_step)
    task = env.current.task
    assert result.success, family
    assert 2 in stages, (family, stages)
    assert task.approached_name in labels, (family, labels)  # LTL's "approached" too
    if family in ("bucket", "trashcan"):  # firm contact (stage 3) is reached there
        assert 3 in stages and contact[0] > 0.0, (family, stages)


def test_a_violated_instruction_is_not_a_success_even_when_the_task_is_done():
    # Heterogeneous-style order: the screen must not be open before it is grasped.
    env = DartEnv(family="laptop", instances=ONE,
                  instructions=["!screen_opened U screen_grasped"])
    assert env.config.success_mode == "task"
    env.reset(seed=0)
    task = env.current.task
    task.joint.set_angle(env.plant_context, task.q_goal)  # opened, never grasped
    _, _, terminated, _, info = env.step(np.zeros(26))
    assert info["task_success"] and info["ltl_violated"] and terminated
    assert not info["is_success"]


@pytest.mark.parametrize("rate, satisfied", [(4.0, True), (-4.0, False)])
def test_progression_uses_the_label_of_the_state_after_the_action(rate, satisfied):
    # The screen starts just short of "opened" (or just past it) and swings across the
    # threshold during the first control step. prog(L(s_1), φ_0) sees the state after
    # the step; the pre-action label L(s_0) would give the opposite answer.
    env = DartEnv(family="laptop", instances=ONE, instructions=["F screen_opened"],
                  success="ltl")
    env.reset(seed=0)
    task, ctx = env.current.task, env.plant_context
    span = task.q_goal - task.q_start
    start = task.q_start + (0.90 if rate > 0 else 1.0) * span
    task.joint.set_angle(ctx, start)
    task.joint.set_angular_rate(ctx, rate)
    was_opened = "screen_opened" in task.true_propositions(ctx)
    _, _, terminated, _, info = env.step(np.zeros(26))
    now_opened = "screen_opened" in task.true_propositions(env.plant_context)
    assert was_opened != now_opened  # the label changed during the step
    assert now_opened == satisfied
    assert info["ltl_satisfied"] == satisfied and terminated == satisfied

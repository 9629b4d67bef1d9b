"""The state-feedback expert (dart_drake/oracle/feedback.py): it solves the lid families
on its own, its action depends on the state alone (a fresh expert agrees with one that
has run all episode; the phase-machine oracle does not), and it recovers from states a
disturbed driver left it in — what a DAgger expert must do."""

import numpy as np
import pytest

from dart_drake.oracle.controller import make_oracle
from dart_drake.oracle.episode import make_episode_env, run_env_episode, run_episode
from dart_drake.oracle.feedback import FeedbackOracle, make_feedback_oracle


@pytest.mark.parametrize("instance_id, seed", [
    ("box/seen/001", 3), pytest.param("toilet/seen/002", 5, marks=pytest.mark.slow),
    pytest.param("trashcan/seen/004", 7, marks=pytest.mark.slow)])
def test_feedback_expert_solves_a_lid(instance_id, seed):
    result = run_episode(instance_id, seed, oracle_factory=make_feedback_oracle)
    assert result.success, result
    assert {p for _, p in result.phases} >= {"pregrasp", "approach", "actuate"}


def _agreement(factory, instance_id: str, seed: int, steps: int) -> list[bool]:
    """Drive an episode with ``factory``'s policy; at every 10th of the first ``steps``
    steps, does a policy made afresh by ``factory`` on the same state act the same?"""
    env = make_episode_env(instance_id)
    same: list[bool] = []
    k = [0]

    def wrapped(view):
        policy = factory(view)
        act = policy.act

        def act_and_compare(ctx):
            a = act(ctx)
            k[0] += 1
            if k[0] % 10 == 5 and k[0] < steps:
                other = factory(view)
                other.reset(ctx)
                same.append(bool(np.allclose(other.act(ctx), a, atol=1e-9)))
            return a

        policy.act = act_and_compare
        return policy

    try:
        run_env_episode(env, instance_id, seed, oracle_factory=wrapped)
    finally:
        env.close()
    return same


def test_feedback_action_is_a_function_of_the_state():
    same = _agreement(make_feedback_oracle, "box/seen/001", 3, 120)
    assert len(same) >= 10 and all(same), same
    # the phase machine's action depends on its phase and timers: a fresh one (in
    # pregrasp) disagrees once the running one has moved on
    phase = _agreement(make_oracle, "box/seen/001", 3, 120)
    assert len(phase) >= 10 and not all(phase), phase


@pytest.mark.parametrize("instance_id, seed", [
    ("trashcan/seen/000", 50), pytest.param("trashcan/seen/001", 51, marks=pytest.mark.slow)])
def test_feedback_expert_recovers_from_a_disturbed_start(instance_id, seed):
    """20 steps of uniform random actions, then the expert (a fresh phase readout of
    the state it finds: nothing of the disturbance is remembered)."""
    rng = np.random.default_rng(seed)

    def disturbed(view):
        expert = make_feedback_oracle(view)
        act, k = expert.act, [0]

        def act_after_noise(ctx):
            k[0] += 1
            a = act(ctx)
            return rng.uniform(-1.0, 1.0, a.shape) if k[0] <= 20 else a

        expert.act = act_after_noise
        return expert

    result = run_episode(instance_id, seed, oracle_factory=disturbed)
    assert result.success, result


def test_feedback_expert_needs_one_stroke_without_lift():
    env = make_episode_env("bucket/seen/000")
    try:
        env.reset(seed=0, options={"instance_id": "bucket/seen/000"})
        view = env.unwrapped.privileged()
        with pytest.raises(ValueError, match="bucket has 2 stroke"):
            make_feedback_oracle(view)
        with pytest.raises(ValueError, match="engage must be > 0"):
            FeedbackOracle(view.plant, view.robot, view.obj, view.task, engage=0.0,
                           strokes=make_oracle(view).strokes[:1])
    finally:
        env.close()

"""PolicySystem: in-diagram actions equal the gym path's for the same seeds."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dart_drake.envs.diagram import ltl_vocabulary
from dart_drake.ltl import instruction_set, parse
from dart_drake.rl.config import DartConfig, EncoderConfig
from dart_drake.rl.dart import Dart
from dart_drake.rl.evaluation import action_seed
from dart_drake.systems.command import ACTION_SIZE, CONTROL_PERIOD
from dart_drake.systems.policy_system import PolicySystem


def observation(rng):
    cloud = rng.normal(scale=0.3, size=(632, 4)).astype(np.float32)
    tokens = ltl_vocabulary().encode_formula(parse(instruction_set("laptop", "full")[0]), 32)
    return {"point_cloud": cloud, "proprioception": rng.normal(size=46).astype(np.float32),
            "ltl_tokens": tokens, "mpo": np.zeros(3, np.float32)}


@pytest.fixture(scope="module")
def agent():
    enc = EncoderConfig(vocab_size=len(ltl_vocabulary()))
    return Dart(DartConfig(hidden=64, layers=2), enc, ACTION_SIZE)


def test_policy_system_matches_select_action_with_the_same_seeds(agent):
    rng = np.random.default_rng(0)
    obs = observation(rng)
    system = PolicySystem(agent)
    sim = Simulator(system)
    ctx = sim.get_mutable_context()
    system.GetInputPort("observations").FixValue(ctx, obs)
    system.set_episode_seed(ctx, 1_000_000_123)
    got0 = system.start_episode(ctx)  # step 0's action, at t = 0
    want0 = agent.select_action(obs, deterministic=True, seed=action_seed(1_000_000_123, 0))
    assert np.allclose(got0, want0, atol=1e-6)
    sim.AdvanceTo(0.5 * CONTROL_PERIOD)
    for port in ("actions", "held_action"):  # latched at t = 0 and in force over step 0
        assert np.allclose(system.GetOutputPort(port).Eval(ctx), want0, atol=1e-6)
    obs2 = observation(rng)
    system.GetInputPort("observations").FixValue(ctx, obs2)
    sim.AdvanceTo(2.5 * CONTROL_PERIOD)  # steps 1 and 2 sampled just before t_1, t_2
    want2 = agent.select_action(obs2, deterministic=True, seed=action_seed(1_000_000_123, 2))
    for port in ("actions", "held_action"):
        assert np.allclose(system.GetOutputPort(port).Eval(ctx), want2, atol=1e-6)
    assert not np.allclose(want0, want2)
    sim.AdvanceTo(3 * CONTROL_PERIOD)  # step 3 sampled, step 2 still in force
    want3 = agent.select_action(obs2, deterministic=True, seed=action_seed(1_000_000_123, 3))
    assert np.allclose(system.GetOutputPort("actions").Eval(ctx), want3, atol=1e-6)
    assert np.allclose(system.GetOutputPort("held_action").Eval(ctx), want2, atol=1e-6)
    with pytest.raises(ValueError, match="episode seed"):
        system.set_episode_seed(ctx, -1)

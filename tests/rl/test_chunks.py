"""Action chunks (``DartConfig.action_horizon`` / ``action_exec``): the demos' chunk labels
follow each episode and repeat its last action, BC on them learns the next actions (not
only the current one), an episode executes ``action_exec`` actions of each chunk before
sampling again, on the gym path, in DAgger and inside the diagram alike, temporal
ensembling executes the weighted mean of the chunks that cover a step, and the online
update refuses chunks."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from dart_drake.rl.bootstrap import bc_pretrain
from dart_drake.rl.config import DartConfig, TrainConfig
from dart_drake.rl.dart import Dart
from dart_drake.rl.demo_set import DemoSet, episode_last_rows
from dart_drake.rl.ensemble import PolicyEnsemble
from dart_drake.rl.evaluation import action_seed, seeded_actor, set_eval_exec, temporal_mean
from dart_drake.systems.command import ACTION_SIZE, CONTROL_PERIOD
from dart_drake.systems.policy_system import PolicySystem
from tests.rl.rl_helpers import LTL_LEN, filled_buffer, random_stored, tiny_agent
from tests.rl.test_policy_system import observation


def _timed_demos(agent, n=64, length=8, seed=1):
    """Episodes of ``length`` steps whose expert action is a function of the step, which
    the observation shows (proprio[0] = t / 4): the next actions are predictable."""
    rng = np.random.default_rng(seed)
    obs, nxt = random_stored(rng, n), random_stored(rng, n)
    t = np.tile(np.arange(length), n // length)
    obs["proprio"][:] = 0.0
    obs["proprio"][:, 0] = t / 4.0
    ramp = 1.8 * t / length - 0.9
    acts = np.stack([ramp, -ramp, np.full(n, 0.2)], 1).astype(np.float32)
    term = t == length - 1
    return DemoSet.from_arrays(agent.encoder.stored_specs(LTL_LEN, 0), agent.act_dim, obs,
                               nxt, acts, np.ones(n, np.float32), term,
                               np.repeat(np.arange(n // length), length), 0.5,
                               [{"instance": "x", "cloud": None, "dgt": None}] * (n // length))


def test_episode_last_rows_and_chunk_labels_stop_at_the_episode_end():
    np.testing.assert_array_equal(episode_last_rows(np.array([0, 0, 0, 1, 2, 2])),
                                  [2, 2, 2, 3, 5, 5])
    demos = _timed_demos(tiny_agent(seed=0))
    labels = demos.chunk_labels(np.array([0, 6, 7, 8]), 3).reshape(4, 3, 3)
    a = demos.buffer.policy_actions
    np.testing.assert_array_equal(labels[0], a[[0, 1, 2]])
    np.testing.assert_array_equal(labels[1], a[[6, 7, 7]])  # row 7 ends episode 0
    np.testing.assert_array_equal(labels[2], a[[7, 7, 7]])
    np.testing.assert_array_equal(labels[3], a[[8, 9, 10]])  # episode 1 starts afresh
    np.testing.assert_array_equal(demos.chunk_labels(np.array([5]), 1), a[[5]])


def test_bc_on_chunks_learns_the_next_actions():
    agent = tiny_agent(seed=0, action_horizon=3, action_exec=2, prediction="sample")
    demos = _timed_demos(agent)
    rows = np.arange(16)
    stored = demos.buffer.gather(rows)["obs"]
    want = demos.chunk_labels(rows, 3).reshape(16, 3, 3)
    assert agent.chunk_stored(stored, deterministic=True).shape == (16, 3, 3)
    before = np.abs(agent.chunk_stored(stored, deterministic=True) - want).mean(axis=(0, 2))
    bc_pretrain(agent, demos, 2000, 32, np.random.default_rng(0), log_every=100)
    after = np.abs(agent.chunk_stored(stored, deterministic=True) - want).mean(axis=(0, 2))
    # a chunk that repeats the current action would miss the later ones by this much
    copy = np.abs(want - want[:, :1]).mean(axis=(0, 2))
    assert copy[2] > 0.2 and before.min() > 0.3, (before, copy)
    assert after[0] < 0.1 and np.all(after[1:] < 0.5 * copy[1:]), (before, after, copy)
    np.testing.assert_array_equal(agent.act_seeded(stored, True, seed=3),
                                  agent.act_seeded(stored, True, seed=3, chunk=True)[:, 0])


class _CountingChunks:
    """select_chunk returns a chunk that names its seed and position; calls are logged."""

    def __init__(self, horizon: int, execute: int) -> None:
        self.config = DartConfig(action_horizon=horizon, action_exec=execute)
        self.calls: list[int] = []

    def select_chunk(self, obs, deterministic=False, seed=None):
        self.calls.append(seed)
        h = self.config.action_horizon
        return np.stack([np.full(2, seed % 1000 + j / 10) for j in range(h)])


def test_seeded_actor_executes_action_exec_actions_of_each_chunk():
    agent = _CountingChunks(horizon=4, execute=3)
    act = seeded_actor(agent, 77)
    got = [act({}, t)[0] for t in range(7)]
    seeds = [action_seed(77, t) for t in (0, 3, 6)]
    assert agent.calls == seeds  # a chunk at steps 0, 3, 6 with those steps' seeds
    want = [s % 1000 + j / 10 for s in seeds for j in range(3)][:7]
    np.testing.assert_allclose(got, want)
    # skipped steps (a DAgger round's oracle steps): a new chunk at the first step of a
    # block the actor sees, read from its start
    agent.calls.clear()
    act = seeded_actor(agent, 77)
    got = [act({}, t)[0] for t in (0, 4, 5, 6)]
    assert agent.calls == [action_seed(77, t) for t in (0, 4, 6)]
    s4 = action_seed(77, 4) % 1000
    np.testing.assert_allclose(got[1:3], [s4, s4 + 0.1])
    with pytest.raises(ValueError, match=r"action_exec must be an int in \[1, 4\].*5"):
        set_eval_exec(agent, 5)
    set_eval_exec(agent, 1)
    assert agent.config.action_exec == 1


class _SmallChunks(_CountingChunks):
    """Chunks in [-1, 1] that name their seed and position (temporal_mean clips)."""

    def select_chunk(self, obs, deterministic=False, seed=None):
        return super().select_chunk(obs, deterministic, seed) / 1000.0


def test_temporal_ensembling_means_the_chunks_that_cover_each_step():
    agent = _SmallChunks(horizon=3, execute=1)
    set_eval_exec(agent, None, 0.5)
    assert (agent.config.action_exec, agent.config.temporal_decay) == (1, 0.5)

    def entry(s, t):  # what the chunk sampled at step s holds for step t
        return (action_seed(9, s) % 1000 + (t - s) / 10) / 1000.0

    def want(t, starts):  # oldest first, weights exp(-0.5 i); an independent sum
        w = [np.exp(-0.5 * i) for i in range(len(starts))]
        return sum(wi * entry(s, t) for wi, s in zip(w, starts, strict=True)) / sum(w)

    act = seeded_actor(agent, 9)
    got = [act({}, t)[0] for t in range(5)]
    covers = [[0], [0, 1], [0, 1, 2], [1, 2, 3], [2, 3, 4]]
    np.testing.assert_allclose(got, [want(t, c) for t, c in enumerate(covers)], rtol=1e-12)
    assert agent.calls == [action_seed(9, t) for t in range(5)]  # a chunk every step
    # skipped steps (DAgger's oracle steps): only the chunks sampled in the last 3 steps
    act = seeded_actor(agent, 9)
    got = [act({}, t)[0] for t in (0, 2, 5)]
    np.testing.assert_allclose(got, [want(0, [0]), want(2, [0, 2]), want(5, [5])])
    np.testing.assert_allclose(temporal_mean([[3.0], [-0.5]], 0.0), [0.25])  # clipped to 1
    with pytest.raises(ValueError, match="action_exec must be 1, got 2"):
        set_eval_exec(agent, 2, 0.5)
    set_eval_exec(agent, 2)  # an action_exec alone turns temporal ensembling off
    assert (agent.config.action_exec, agent.config.temporal_decay) == (2, None)
    for bad in ({"temporal_decay": -0.1}, {"temporal_decay": float("inf")},
                {"temporal_decay": 0.1, "action_exec": 2},
                {"temporal_decay": 0.1, "action_horizon": 1}):
        kw = {"action_horizon": 4, "action_exec": 1} | bad
        with pytest.raises(ValueError, match="temporal_decay must be None or a finite"):
            DartConfig(**kw)


@pytest.mark.parametrize("execute, decay", [(3, None), (1, 0.3)])
def test_policy_system_executes_chunks_as_the_gym_path_does(execute, decay):
    from dart_drake.envs.diagram import ltl_vocabulary
    from dart_drake.rl.config import EncoderConfig

    enc = EncoderConfig(vocab_size=len(ltl_vocabulary()))
    agent = Dart(DartConfig(hidden=64, layers=2, action_horizon=4, action_exec=execute,
                            temporal_decay=decay), enc, ACTION_SIZE)
    rng = np.random.default_rng(0)
    observations = [observation(rng) for _ in range(3)]
    system = PolicySystem(agent)
    sim = Simulator(system)
    ctx = sim.get_mutable_context()
    port = system.GetInputPort("observations")
    port.FixValue(ctx, observations[0])
    system.set_episode_seed(ctx, 1_000_000_123)
    got = [system.start_episode(ctx)]
    # the observation changes every step; the gym path reads it at each step's start
    gym = seeded_actor(agent, 1_000_000_123)
    want = [gym(observations[0], 0)]
    for t in range(1, 7):
        obs = observations[t % 3]
        port.FixValue(ctx, obs)
        sim.AdvanceTo(t * CONTROL_PERIOD)
        got.append(system.GetOutputPort("actions").Eval(ctx).copy())
        want.append(gym(obs, t))
    np.testing.assert_allclose(np.array(got), np.array(want), atol=1e-6)
    chunk0 = agent.select_chunk(observations[0], deterministic=True,
                                seed=action_seed(1_000_000_123, 0))
    if decay is None:
        # steps 1, 2 come from step 0's chunk (sampled on observation 0), step 3 is new
        np.testing.assert_allclose(np.array(got[:3]), chunk0[:3], atol=1e-6)
        assert not np.allclose(got[3], chunk0[3])
    else:  # step 0 is its chunk's first action; step 1 means two chunks
        np.testing.assert_allclose(got[0], np.clip(chunk0[0], -1, 1), atol=1e-6)
        assert not np.allclose(got[1], chunk0[1], atol=1e-4)


def test_ensemble_of_chunked_members_averages_their_chunks():
    members = [tiny_agent(seed=s, action_horizon=2, action_exec=2) for s in (0, 1)]
    ens = PolicyEnsemble(members)
    obs = {"proprioception": np.zeros(members[0].encoder.config.proprio_dim, np.float32),
           "ltl_tokens": np.array([4, 7, 9] + [0] * (LTL_LEN - 3), np.int16),
           "mpo": np.zeros(3, np.float32)}
    chunks = [m.select_chunk(obs, True, seed=5) for m in members]
    np.testing.assert_allclose(ens.select_chunk(obs, True, seed=5), np.mean(chunks, axis=0),
                               atol=1e-6)
    set_eval_exec(ens, 1)
    assert [m.config.action_exec for m in members] == [1, 1]
    set_eval_exec(ens, None, 0.2)  # temporal ensembling reaches every member
    assert [m.config.temporal_decay for m in members] == [0.2, 0.2]


def test_chunks_are_for_behaviour_cloning_only():
    with pytest.raises(ValueError, match="action_exec \\(3\\) must be <= action_horizon"):
        DartConfig(action_horizon=2, action_exec=3)
    with pytest.raises(ValueError, match="action_horizon must be a positive int"):
        DartConfig(action_horizon=0)
    with pytest.raises(ValueError, match="action_horizon 4.*env_steps 0.*got env_steps 100"):
        TrainConfig(dart=DartConfig(action_horizon=4), env_steps=100)
    agent = tiny_agent(seed=0, action_horizon=2)
    batch = filled_buffer(agent, 64).sample(8, np.random.default_rng(0))
    with pytest.raises(ValueError, match="action_horizon 2: action chunks are for"):
        agent.update(batch)
    assert replace(agent.config, action_horizon=1).action_exec == 1

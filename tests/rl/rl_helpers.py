"""Shared builders for tests/rl (imported by the test modules)."""

from __future__ import annotations

import numpy as np

from dart_drake.rl.buffer import ReplayBuffer
from dart_drake.rl.config import DartConfig
from dart_drake.rl.dart import Dart
from dart_drake.rl.demo_set import DemoSet
from dart_drake.rl.encoder import EncoderConfig

VOCAB, LTL_LEN, PROP = 12, 6, 5


def tiny_agent(seed: int = 0, **dart_kwargs) -> Dart:
    enc = EncoderConfig(pointnet="off", vocab_size=VOCAB, proprio_dim=PROP, use_mpo=True,
                        ltl_d_model=16, ltl_nhead=2, ltl_layers=1, ltl_ff=32, ltl_out=8,
                        seed=seed)
    cfg = DartConfig(hidden=32, layers=2, seed=seed, **dart_kwargs)
    return Dart(cfg, enc, act_dim=3)


def random_stored(rng: np.random.Generator, n: int) -> dict:
    tokens = np.zeros((n, LTL_LEN), np.int16)
    tokens[:, :3] = rng.integers(2, VOCAB, (n, 3))
    tokens[: n // 2, :3] = [4, 7, 9]  # many repeats: a few distinct formulas
    return {"ltl_tokens": tokens, "proprio": rng.normal(size=(n, PROP)).astype(np.float32),
            "mpo": rng.normal(size=(n, 3)).astype(np.float32)}


def filled_buffer(agent: Dart, n: int = 256, seed: int = 0) -> ReplayBuffer:
    rng = np.random.default_rng(seed)
    buf = ReplayBuffer(1000, agent.encoder.stored_specs(LTL_LEN, 0), agent.act_dim)
    buf.add(random_stored(rng, n), rng.uniform(-1, 1, (n, agent.act_dim)),
            rng.normal(size=n), random_stored(rng, n), rng.random(n) < 0.1)
    return buf


def tiny_demos(agent: Dart, n: int = 64, seed: int = 1) -> DemoSet:
    """n demo rows in episodes of 8: one expert action, reward 1, the step index in
    proprio[0] (what the returns depend on), gamma 0.5."""
    rng = np.random.default_rng(seed)
    obs, nxt = random_stored(rng, n), random_stored(rng, n)
    acts = np.tile(np.array([[0.6, -0.4, 0.2]], np.float32), (n, 1))  # one expert action
    episode = np.repeat(np.arange(n // 8), 8)
    obs["proprio"][:, 0] = np.tile(np.arange(8), n // 8) / 4.0  # the return's argument
    term = np.zeros(n, bool)
    term[7::8] = True
    return DemoSet.from_arrays(agent.encoder.stored_specs(LTL_LEN, 0), agent.act_dim, obs,
                               nxt, acts, np.ones(n, np.float32), term, episode, 0.5,
                               [{"instance": "x", "cloud": None, "dgt": None}] * (n // 8))

"""A tiny instruction-following task for the learner's known-answer test.

Task Description: a point mass in the square [−1, 1]² moves by 0.15·a per step
(a ∈ [−1, 1]²). Two goal regions (discs of radius 0.15) at a = (−0.45, 0) and
b = (0.45, 0) make the propositions ``a`` / ``b`` true while the mass is inside. The
instruction is one of ``F a``, ``F b``, ``F (a & X F b)``, progressed with
:func:`dart_drake.ltl.progress` at every step; the observation gives the position
(``proprioception``, 2) and the tokens of the remaining formula (``ltl_tokens``).

Randomizations: the start position, uniform in [−0.05, 0.05]²; the instruction, uniform.

Reward: the TL-MDP reward, +1 when the formula progresses to True (−1 to False), plus a
potential-based shaping r_env = 0.3·(d_{t−1} − d_t), d the distance to the nearest region
whose proposition would progress the remaining formula (read off progression, so it
says nothing an LTL-blind policy could know).

Success: the formula progresses to True within the instruction's step budget,
5 steps per goal it names (5, 5, 10). Going to the wrong region first cannot be repaired
within a single-goal budget (2 steps to a region, 5 between them), so a policy that does
not read the instruction succeeds on at most about half of the single-goal episodes,
whereas ``F (a & X F b)`` needs 7 of its 10 steps.

Vectorised (numpy), with gymnasium's same-step autoreset protocol (``final_obs``,
``final_info``), so the learner's collection code runs on it unchanged.
"""

from __future__ import annotations

import numpy as np

from dart_drake.ltl import FALSE, TRUE, Vocabulary, parse, progress, propositions
from dart_drake.ltl.progression import max_token_length

INSTRUCTIONS = ("F a", "F b", "F (a & X F b)")
CENTRES = {"a": np.array([-0.45, 0.0]), "b": np.array([0.45, 0.0])}
RADIUS, SPEED, STEPS_PER_GOAL, SHAPING = 0.15, 0.15, 5, 0.3


class PointMassLtl:
    """``num_envs`` point masses; ``reset(seed)`` / ``step(actions)`` as a VectorEnv."""

    act_dim = 2
    proprio_dim = 2

    def __init__(self, num_envs: int, instructions: tuple[str, ...] = INSTRUCTIONS) -> None:
        self.num_envs = int(num_envs)
        self.formulas = [parse(t) for t in instructions]
        self.instructions = tuple(instructions)
        self.vocab = Vocabulary(CENTRES)
        self.max_len = max(max_token_length(f) for f in self.formulas)
        self._rng = np.random.default_rng(0)
        self.pos = np.zeros((self.num_envs, 2))
        self.formula = [self.formulas[0]] * self.num_envs
        self.which = np.zeros(self.num_envs, int)
        self.t = np.zeros(self.num_envs, int)
        self.budget = np.zeros(self.num_envs, int)

    def _start(self, i: int, which: int | None = None) -> None:
        self.which[i] = self._rng.integers(len(self.formulas)) if which is None else which
        f = self.formulas[self.which[i]]
        self.formula[i] = f
        self.pos[i] = self._rng.uniform(-0.05, 0.05, 2)
        self.t[i] = 0
        self.budget[i] = STEPS_PER_GOAL * len(propositions(f))

    def _obs_row(self, i: int) -> dict:
        return {"proprioception": self.pos[i].astype(np.float32),
                "ltl_tokens": self.vocab.encode_formula(self.formula[i], self.max_len)}

    def _obs(self) -> dict:
        rows = [self._obs_row(i) for i in range(self.num_envs)]
        return {k: np.stack([r[k] for r in rows]) for k in rows[0]}

    def _distance(self, i: int) -> float:
        f = self.formula[i]
        useful = [p for p in CENTRES if progress(f, frozenset({p})) != f]
        if not useful:
            return 0.0
        return min(max(np.linalg.norm(self.pos[i] - CENTRES[p]) - RADIUS, 0.0)
                   for p in useful)

    def reset(self, seed: int | None = None, instruction_index: int | None = None):
        """New episodes in every env (``instruction_index`` fixes the instruction)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self._start(i, instruction_index)
        return self._obs(), {}

    def step(self, actions: np.ndarray):
        a = np.clip(np.asarray(actions, float).reshape(self.num_envs, 2), -1.0, 1.0)
        rewards = np.zeros(self.num_envs)
        term = np.zeros(self.num_envs, bool)
        trunc = np.zeros(self.num_envs, bool)
        final_obs = np.full(self.num_envs, None, object)
        succ = np.zeros(self.num_envs, bool)
        instr = np.zeros(self.num_envs, int)
        for i in range(self.num_envs):
            d0 = self._distance(i)
            self.pos[i] = np.clip(self.pos[i] + SPEED * a[i], -1.0, 1.0)
            true = frozenset(p for p, c in CENTRES.items()
                             if np.linalg.norm(self.pos[i] - c) < RADIUS)
            f = progress(self.formula[i], true)
            self.formula[i] = f
            self.t[i] += 1
            rewards[i] = SHAPING * (d0 - self._distance(i)) + (f == TRUE) - (f == FALSE)
            term[i] = f in (TRUE, FALSE)
            trunc[i] = not term[i] and self.t[i] >= self.budget[i]
            if term[i] or trunc[i]:
                final_obs[i], succ[i], instr[i] = self._obs_row(i), f == TRUE, self.which[i]
                self._start(i)
        done = term | trunc
        infos = {}
        if done.any():
            infos = {"final_obs": final_obs, "_final_obs": done,
                     "final_info": {"is_success": succ, "_is_success": done,
                                    "instruction_index": instr,
                                    "_instruction_index": done},
                     "_final_info": done}
        return self._obs(), rewards, term, trunc, infos


def evaluate(agent, episodes: int = 50, seed: int = 10_000) -> list[float]:
    """σ = 0 success rate per instruction, ``episodes`` each, seeds ``seed + k``."""
    import torch

    rates = []
    for k in range(len(INSTRUCTIONS)):
        env = PointMassLtl(episodes)
        obs, _ = env.reset(seed=seed + k, instruction_index=k)
        done = np.zeros(episodes, bool)
        success = np.zeros(episodes, bool)
        gen = torch.Generator().manual_seed(seed + k)
        while not done.all():
            a = agent.act_stored(agent.encoder.compact(obs), deterministic=True,
                                 generator=gen)
            obs, _, term, trunc, infos = env.step(a)
            ended = (term | trunc) & ~done
            if ended.any():
                success |= ended & infos["final_info"]["is_success"]
                done |= ended
        rates.append(float(success.mean()))
    return rates


def make_agent(ltl: str = "transformer", seed: int = 0):
    """The learner of the known-answer tests (small fixed configuration)."""
    from dart_drake.rl.config import DartConfig
    from dart_drake.rl.dart import Dart
    from dart_drake.rl.encoder import EncoderConfig

    vocab = Vocabulary(CENTRES)
    enc = EncoderConfig(pointnet="off", ltl=ltl, vocab_size=len(vocab), proprio_dim=2,
                        use_mpo=False, ltl_d_model=32, ltl_nhead=2, ltl_layers=1, ltl_ff=64,
                        ltl_out=16, seed=seed)
    cfg = DartConfig(hidden=64, layers=2, gamma=0.9, tau=0.02, actor_lr=1e-3,
                     critic_lr=1e-3, encoder_lr=1e-3, action_steps=5, seed=seed)
    return Dart(cfg, enc, PointMassLtl.act_dim)


def train(ltl: str = "transformer", env_steps: int = 12_000, seed: int = 0,
          num_envs: int = 16, utd: float = 0.1, batch_size: int = 256,
          warmup: int = 2000, agent=None, demos=None, demo_share: float = 0.25,
          callback=None, learning_starts: int | None = None):
    """DART on the toy task with a small fixed configuration; returns the agent.

    ``agent``: continue this one (default :func:`make_agent`); ``demos`` (a
    ``rl.demo_set.DemoSet``): every update mixes ``demo_share`` of its batch from them
    (``rl.bootstrap.mixed_train_step``); ``callback(env_steps, agent) -> bool`` after
    every vector step, True stops the run. Updates start once the buffer holds
    ``learning_starts`` transitions (default ``warmup // 2``)."""
    from dart_drake.rl.bootstrap import mixed_train_step
    from dart_drake.rl.buffer import ReplayBuffer
    from dart_drake.rl.collect import Collector

    env = PointMassLtl(num_envs)
    agent = make_agent(ltl, seed) if agent is None else agent
    buf = ReplayBuffer(50_000, agent.encoder.stored_specs(env.max_len, 0), env.act_dim)
    collector = Collector(env, agent, buf, seed)
    rng = np.random.default_rng(seed)
    debt = 0.0
    starts = warmup // 2 if learning_starts is None else learning_starts
    while collector.env_steps < env_steps:
        collector.step(rng if collector.env_steps < warmup else None)
        debt += utd * num_envs
        while debt >= 1.0 and len(buf) >= starts:
            if demos is None:
                agent.train_step(buf, batch_size, rng)
            else:
                mixed_train_step(agent, buf, demos, batch_size, demo_share, rng)
            debt -= 1.0
        if callback is not None and callback(collector.env_steps, agent):
            break
    return agent

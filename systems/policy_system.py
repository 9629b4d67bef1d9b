"""The trained DART policy as a Drake LeafSystem: ``observations`` -> ``actions``.

The one Drake-facing module that imports torch (through the learner). It closes the loop
inside the env diagram (``dart_drake.envs.diagram.build_env_diagram(..., policy=...)``,
``DartEnv(policy_factory=...)``, ``scripts/evaluate.py --in-diagram``).

Timing, to give the gym path's actions: the gym path reads the observation after
``AdvanceTo(t_k)`` and commands its action over [t_k, t_{k+1}); the env's command system
latches its ``actions`` input in its periodic update at t_k (offset 0). Inside that
update the discrete plant has already taken its step at t_k (measured: the command sees
a plant state one plant step newer than the observation the gym path read), so the
policy cannot act in it. Instead a periodic discrete update at offset ``period − EPS``
(after the plant's last update of the step and the LTL progression at ``period − h/2``)
samples the action of the next control step k + 1 from the observation then — the plant
state, point cloud and formula the gym path reads at t_{k+1}; only the ``t/H`` entry of
the proprioception is EPS / H smaller — with the seed ``action_seed(episode_seed, k + 1)``
(``dart_drake.rl.evaluation``) and holds it in the ``next`` state, the ``actions`` output
the command latches at t_{k+1}. The action of step 0 is sampled by
:meth:`PolicySystem.start_episode` at t = 0 (after the episode's reset, seed and MPO are
set: ``DartEnv.reset`` calls it). A second update at offset 0 copies ``next`` into the
``applied`` state (the ``held_action`` output, the action in force over the step: the
reward's action input, as the gym path's reward scores the step's own action). The
episode seed is a numeric parameter of the context (:meth:`set_episode_seed`): sampling
derives from the context, nothing is kept on ``self``.

A policy with action chunks (``DartConfig.action_exec`` m > 1) samples a chunk at steps 0,
m, 2m, … into the ``chunk`` state (its first m actions) and takes each step's action from
it, as ``rl/evaluation.seeded_actor`` does on the gym path. With temporal ensembling
(``DartConfig.temporal_decay``) every step samples a chunk; the ``chunk`` state then holds
the chunks of the last H steps (row i: sampled i steps ago) and the step's action is their
``rl/evaluation.temporal_mean``.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from dart_drake.rl.evaluation import action_exec, action_seed, temporal_decay, temporal_mean
from dart_drake.systems.command import ACTION_SIZE, CONTROL_PERIOD

#: How long before the end of a control step the policy samples the next action (s).
EPS = 1e-9  # the t/H entry then mostly rounds to the same float32


class PolicySystem(LeafSystem):
    """Input ``observations`` (abstract dict of ObservationSystem); outputs ``actions``
    (the action for the current / coming control step, state ``next``) and
    ``held_action`` (the action in force over the current step, state ``applied``);
    numeric parameter ``episode_seed`` (1); with chunks (m = ``action_exec`` > 1) the
    state ``chunk`` (m · 26; with temporal ensembling the last H chunks, H · H · 26).
    ``agent``: a :class:`dart_drake.rl.dart.Dart` (or anything
    with ``select_action(obs, deterministic, seed)``; with chunks ``select_chunk``)."""

    def __init__(self, agent, deterministic: bool = True,
                 period: float = CONTROL_PERIOD) -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0, got {period!r}")
        self._agent, self._deterministic, self._period = agent, bool(deterministic), period
        self._obs_port = self.DeclareAbstractInputPort("observations",
                                                       AbstractValue.Make(dict()))
        if not 0 < EPS < 0.01 * period:
            raise ValueError(f"period {period!r} too short for EPS {EPS}")
        self._seed_index = self.DeclareNumericParameter(BasicVector([0.0]))
        self._next = self.DeclareDiscreteState(ACTION_SIZE)
        self._applied = self.DeclareDiscreteState(ACTION_SIZE)
        self._exec = action_exec(agent)
        self._decay = temporal_decay(agent)
        self._horizon = int(getattr(agent.config, "action_horizon", 1))
        size = (self._horizon ** 2 if self._decay is not None else self._exec) * ACTION_SIZE
        self._chunk = self.DeclareDiscreteState(size) \
            if self._exec > 1 or self._decay is not None else None
        self.DeclarePeriodicDiscreteUpdateEvent(period, period - EPS, self._sample_next)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._apply)
        self.DeclareStateOutputPort("actions", self._next)
        self.DeclareStateOutputPort("held_action", self._applied)

    def set_episode_seed(self, context: Context, seed: int) -> None:
        if int(seed) != seed or not 0 <= seed < 2**53:
            raise ValueError(f"episode seed must be an int in [0, 2**53), got {seed!r}")
        context.get_mutable_numeric_parameter(self._seed_index).SetAtIndex(0, float(seed))

    def episode_seed(self, context: Context) -> int:
        return int(context.get_numeric_parameter(self._seed_index).GetAtIndex(0))

    def step_index(self, context: Context) -> int:
        """The control step whose start is nearest the context time."""
        return int(round(context.get_time() / self._period))

    def _action(self, context: Context, step: int) -> tuple[np.ndarray, np.ndarray | None]:
        """The action of control step ``step``, and the new ``chunk`` state when this
        step samples one (None otherwise)."""
        m = self._exec
        if m > 1 and step % m:
            chunk = context.get_discrete_state(self._chunk).get_value()
            return chunk.reshape(m, ACTION_SIZE)[step % m].copy(), None
        obs = self._obs_port.Eval(context)
        seed = action_seed(self.episode_seed(context), step)
        if self._decay is not None:
            return self._mean_action(context, obs, seed, step)
        if m == 1:
            action = self._agent.select_action(obs, deterministic=self._deterministic,
                                               seed=seed)
            chunk = None
        else:
            chunk = np.asarray(self._agent.select_chunk(
                obs, deterministic=self._deterministic, seed=seed), float)[:m]
            action, chunk = chunk[0], np.clip(chunk, -1.0, 1.0).reshape(-1)
        # clipped to [-1, 1] as DartEnv.step clips the gym path's actions
        return np.clip(np.asarray(action, float).reshape(ACTION_SIZE), -1.0, 1.0), chunk

    def _mean_action(self, context: Context, obs: dict, seed: int,
                     step: int) -> tuple[np.ndarray, np.ndarray]:
        """Temporal ensembling: this step's chunk becomes row 0 of the ``chunk`` state; the action
        is the mean of what the rows sampled at steps ≥ 0 hold for this step."""
        h = self._horizon
        old = context.get_discrete_state(self._chunk).get_value().reshape(h, h, ACTION_SIZE)
        new = np.asarray(self._agent.select_chunk(
            obs, deterministic=self._deterministic, seed=seed), float).reshape(1, h, -1)
        recent = np.concatenate([new, old[:-1]])
        n = min(step + 1, h)
        action = temporal_mean(np.stack([recent[i, i] for i in reversed(range(n))]),
                               self._decay)
        return action, recent.reshape(-1)

    def start_episode(self, context: Context) -> np.ndarray:
        """Sample the action of the control step at the context time (t = 0 after a
        reset) into ``next``; call it once the episode's seed and MPO are set."""
        action, chunk = self._action(context, self.step_index(context))
        context.get_mutable_discrete_state(self._next).SetFromVector(action)
        if chunk is not None:
            context.get_mutable_discrete_state(self._chunk).SetFromVector(chunk)
        return action

    def _sample_next(self, context: Context, discrete_state: DiscreteValues) -> None:
        action, chunk = self._action(context, self.step_index(context))
        discrete_state.set_value(self._next, action)
        if chunk is not None:
            discrete_state.set_value(self._chunk, chunk)

    def _apply(self, context: Context, discrete_state: DiscreteValues) -> None:
        discrete_state.set_value(self._applied,
                                 context.get_discrete_state(self._next).get_value())

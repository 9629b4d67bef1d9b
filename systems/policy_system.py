"""The trained DART policy as a Drake LeafSystem: ``observations`` -> ``actions``.

The one Drake-facing module that imports torch (through the learner). A periodic
discrete update at every control period (offset 0, so at t = k·period before the plant
integrates over the period) reads the ``observations`` dict, samples the action of
control step k = round(t / period) with the seed
``action_seed(episode_seed, k)`` (``dart_drake.rl.evaluation``), and holds it in the
discrete state the ``actions`` output reads. The episode seed is a numeric parameter of
the context (:meth:`PolicySystem.set_episode_seed`): sampling is derived from the
context, nothing is kept on ``self``, and the same seeds give the gym path's actions
(``agent.select_action(obs, deterministic, seed=action_seed(s, k))``).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from dart_drake.rl.evaluation import action_seed
from dart_drake.systems.command import ACTION_SIZE, CONTROL_PERIOD


class PolicySystem(LeafSystem):
    """Input ``observations`` (abstract dict of ObservationSystem); output ``actions``
    (vector, ACTION_SIZE); numeric parameter ``episode_seed`` (1); discrete state: the
    held action. ``agent``: a :class:`dart_drake.rl.dart.Dart` (or anything with
    ``select_action(obs, deterministic, seed)``)."""

    def __init__(self, agent, deterministic: bool = True,
                 period: float = CONTROL_PERIOD) -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0, got {period!r}")
        self._agent, self._deterministic, self._period = agent, bool(deterministic), period
        self._obs_port = self.DeclareAbstractInputPort("observations",
                                                       AbstractValue.Make(dict()))
        self._seed_index = self.DeclareNumericParameter(BasicVector([0.0]))
        self._state = self.DeclareDiscreteState(ACTION_SIZE)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("actions", self._state)

    def set_episode_seed(self, context: Context, seed: int) -> None:
        if int(seed) != seed or not 0 <= seed < 2**53:
            raise ValueError(f"episode seed must be an int in [0, 2**53), got {seed!r}")
        context.get_mutable_numeric_parameter(self._seed_index).SetAtIndex(0, float(seed))

    def episode_seed(self, context: Context) -> int:
        return int(context.get_numeric_parameter(self._seed_index).GetAtIndex(0))

    def step_index(self, context: Context) -> int:
        return int(round(context.get_time() / self._period))

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        obs = self._obs_port.Eval(context)
        seed = action_seed(self.episode_seed(context), self.step_index(context))
        action = self._agent.select_action(obs, deterministic=self._deterministic, seed=seed)
        discrete_state.set_value(self._state, np.asarray(action, float).reshape(ACTION_SIZE))

"""Drake systems of the TL-MDP (paper Definition 1): labeling L(s), LTL
progression of the instruction, and the Markovian reward of Eq. 4.

Timing convention (one control step = one ``period``)
------------------------------------------------------
``LtlProgressionSystem`` progresses at ``t_k = offset + k * period`` with the
labels present at ``t_k``. Drake handles the update due at ``t_k`` at the start
of the step that leaves ``t_k``, so after ``simulator.AdvanceTo(t_{k+1})``:

* ``formula`` is φ_{k+1} = prog(L(s_k), φ_k), with s_k the state at ``t_k``;
* ``event`` says what that last update did: ``SATISFIED`` (1) if it turned a
  non-terminal φ_k into ``TRUE``, ``VIOLATED`` (2) if into ``FALSE``, and
  ``PROGRESSING`` (0) otherwise, including every update after the formula has
  become terminal and before the first update;
* ``TlMdpReward.reward`` is therefore R̃(s_k, φ_k) of Eq. 4: the transition
  reward of step k, with the ±r_φ bonus given exactly once, at the step whose
  progression yields ``TRUE``/``FALSE``. The environment ends the episode on
  ``done`` (TL-MDP terminal states: φ ∈ {True, False}).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiagramBuilder,
    LeafSystem,
    State,
    ValueProducer,
)

from dart_drake.ltl import FALSE, TRUE, Formula, Vocabulary, max_token_length, parse, progress
from dart_drake.ltl.prefix import tokens_tuple


class LtlEvent(IntEnum):
    """What the most recent progression update did."""

    PROGRESSING = 0
    SATISFIED = 1
    VIOLATED = 2


def _as_formula(formula: Formula | str) -> Formula:
    if isinstance(formula, str):
        return parse(formula)
    if not isinstance(formula, Formula):
        raise TypeError(f"formula must be a Formula or str, got {type(formula).__name__}")
    return formula


class LabelingSystem(LeafSystem):
    """σ = L(s): the set of task propositions that hold in the plant state.

    Input ports:
      - ``plant_state`` (vector, ``plant.num_multibody_states()``): [q; v].
      - ``contact_results`` (abstract ``ContactResults``).
    Output ports:
      - ``propositions`` (abstract ``frozenset[str]``), a subset of
        ``task.propositions``.

    ``task`` provides ``plant`` (the finalized MultibodyPlant),
    ``propositions`` (frozenset of names) and
    ``true_propositions(plant_context, contact_results) -> frozenset[str]``.
    The plant context handed to the task is a per-Context scratch context kept
    in a cache entry: it is allocated with the Context, refreshed from
    ``plant_state`` whenever that input changes, and has the plant's *default*
    parameters (so kinematics uses default frame offsets / masses) and no
    geometry query connection (use kinematics and ``contact_results``).
    """

    def __init__(self, task) -> None:
        super().__init__()
        for attr in ("plant", "propositions", "true_propositions"):
            if not hasattr(task, attr):
                raise TypeError(f"task must have attribute {attr!r}; got {type(task).__name__}")
        self._task = task
        self._plant = task.plant
        self._propositions = frozenset(task.propositions)
        n = self._plant.num_multibody_states()
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._scratch = self.DeclareCacheEntry(
            "scratch plant context",
            ValueProducer(allocate=self._allocate_scratch, calc=self._calc_scratch),
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())},
        )
        self._props_port = self.DeclareAbstractOutputPort(
            "propositions",
            lambda: AbstractValue.Make(frozenset()),
            self._calc_propositions,
            prerequisites_of_calc={
                self._scratch.ticket(),
                self.input_port_ticket(self._contact_port.get_index()),
            },
        )

    @property
    def task(self):
        return self._task

    def _allocate_scratch(self) -> AbstractValue:
        return AbstractValue.Make(self._plant.CreateDefaultContext())

    def _calc_scratch(self, context: Context, value: AbstractValue) -> None:
        x = self._state_port.Eval(context)
        self._plant.SetPositionsAndVelocities(value.get_mutable_value(), x)

    def _calc_propositions(self, context: Context, output: AbstractValue) -> None:
        plant_context = self._scratch.Eval(context)
        contacts = self._contact_port.Eval(context)
        sigma = frozenset(self._task.true_propositions(plant_context, contacts))
        extra = sigma - self._propositions
        if extra:
            raise ValueError(
                f"task returned propositions outside task.propositions: {sorted(extra)}")
        output.set_value(sigma)


class LtlProgressionSystem(LeafSystem):
    """Abstract state: the remaining instruction φ; periodic φ <- prog(σ, φ).

    Input ports:
      - ``propositions`` (abstract ``frozenset[str]``): σ at the update time.
    Output ports:
      - ``formula`` (abstract ``Formula``): the remaining formula.
      - ``tokens`` (vector, ``max_len``): prefix-token ids of the remaining
        formula (``vocabulary`` ids as floats, padded with ``pad_id`` = 0; words
        not in the vocabulary become ``unk_id``). ``max_len`` must hold every
        formula of the closure (``max_token_length``), checked at construction
        and in ``set_instruction``.
      - ``event`` (vector, 1): :class:`LtlEvent` of the most recent update.
      - ``done`` (vector, 1): 1.0 once the formula is ``TRUE`` or ``FALSE``.
    State: abstract state 0 = formula, abstract state 1 = last event (int).
    See the module docstring for the timing convention.
    """

    def __init__(self, formula: Formula | str, period: float, vocabulary: Vocabulary,
                 max_len: int, offset: float = 0.0) -> None:
        super().__init__()
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be a positive finite number, got {period!r}")
        if not (np.isfinite(offset) and offset >= 0):
            raise ValueError(f"offset must be a non-negative finite number, got {offset!r}")
        if not isinstance(vocabulary, Vocabulary):
            raise TypeError(f"vocabulary must be a Vocabulary, got {type(vocabulary).__name__}")
        if int(max_len) != max_len or max_len < 1:
            raise ValueError(f"max_len must be a positive integer, got {max_len!r}")
        self._instruction = _as_formula(formula)
        self._vocab = vocabulary
        self._max_len = int(max_len)
        self._check_encodable(self._instruction)
        self.period = float(period)
        self._formula_index = self.DeclareAbstractState(AbstractValue.Make(self._instruction))
        self._event_index = self.DeclareAbstractState(AbstractValue.Make(int(LtlEvent.PROGRESSING)))
        self._props_port = self.DeclareAbstractInputPort(
            "propositions", AbstractValue.Make(frozenset()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, float(offset), self._update)
        formula_ticket = {self.abstract_state_ticket(self._formula_index)}
        self._formula_port = self.DeclareAbstractOutputPort(
            "formula", lambda: AbstractValue.Make(self._instruction), self._calc_formula,
            prerequisites_of_calc=formula_ticket)
        self._tokens_port = self.DeclareVectorOutputPort(
            "tokens", self._max_len, self._calc_tokens, prerequisites_of_calc=formula_ticket)
        self._event_port = self.DeclareVectorOutputPort(
            "event", 1, self._calc_event,
            prerequisites_of_calc={self.abstract_state_ticket(self._event_index)})
        self._done_port = self.DeclareVectorOutputPort(
            "done", 1, self._calc_done, prerequisites_of_calc=formula_ticket)

    @property
    def instruction(self) -> Formula:
        """The instruction the default context starts from."""
        return self._instruction

    @property
    def vocabulary(self) -> Vocabulary:
        return self._vocab

    @property
    def max_len(self) -> int:
        return self._max_len

    def _check_encodable(self, f: Formula) -> None:
        # Every formula the episode can reach must fit the tokens output.
        n = max_token_length(f)
        if n > self._max_len:
            raise ValueError(f"max_len={self._max_len} is shorter than the longest formula "
                             f"reachable from {f} ({n} tokens)")

    def _my_context(self, context: Context) -> Context:
        try:
            self.ValidateContext(context)
            return context
        except (RuntimeError, ValueError):
            return self.GetMyMutableContextFromRoot(context)

    def set_instruction(self, context: Context, formula: Formula | str) -> None:
        """Reset ``context`` (this system's or the root diagram's) to a new instruction."""
        f = _as_formula(formula)
        self._check_encodable(f)
        ctx = self._my_context(context)
        ctx.get_mutable_abstract_state(self._formula_index).set_value(f)
        ctx.get_mutable_abstract_state(self._event_index).set_value(int(LtlEvent.PROGRESSING))

    def get_formula(self, context: Context) -> Formula:
        """Remaining formula stored in ``context`` (this system's or the root's)."""
        ctx = self._my_context(context)
        return ctx.get_abstract_state(self._formula_index).get_value()

    def _update(self, context: Context, state: State) -> None:
        old = context.get_abstract_state(self._formula_index).get_value()
        sigma = self._props_port.Eval(context)
        new = progress(old, sigma)
        event = LtlEvent.PROGRESSING
        if old != TRUE and old != FALSE:
            if new == TRUE:
                event = LtlEvent.SATISFIED
            elif new == FALSE:
                event = LtlEvent.VIOLATED
        state.get_mutable_abstract_state(self._formula_index).set_value(new)
        state.get_mutable_abstract_state(self._event_index).set_value(int(event))

    def _calc_formula(self, context: Context, output: AbstractValue) -> None:
        output.set_value(context.get_abstract_state(self._formula_index).get_value())

    def _calc_tokens(self, context: Context, output: BasicVector) -> None:
        f = context.get_abstract_state(self._formula_index).get_value()
        output.SetFromVector(self._vocab.encode(tokens_tuple(f), self._max_len))

    def _calc_event(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(context.get_abstract_state(self._event_index).get_value()))

    def _calc_done(self, context: Context, output: BasicVector) -> None:
        f = context.get_abstract_state(self._formula_index).get_value()
        output.SetAtIndex(0, 1.0 if (f == TRUE or f == FALSE) else 0.0)


class TlMdpReward(LeafSystem):
    """Eq. 4: r = r_env + r_φ on SATISFIED, r_env − r_φ on VIOLATED, else r_env.

    Input ports:
      - ``r_env`` (vector, 1): environment reward of the step.
      - ``event`` (vector, 1): :class:`LtlEvent` code from LtlProgressionSystem.
    Output ports:
      - ``reward`` (vector, 1).
    Stateless and direct-feedthrough; the once-per-episode property comes from
    the event semantics of :class:`LtlProgressionSystem`.
    """

    def __init__(self, r_phi: float) -> None:
        super().__init__()
        if not (np.isfinite(r_phi) and r_phi >= 0):
            raise ValueError(f"r_phi must be a non-negative finite number, got {r_phi!r}")
        self.r_phi = float(r_phi)
        self._r_env_port = self.DeclareVectorInputPort("r_env", 1)
        self._event_port = self.DeclareVectorInputPort("event", 1)
        self.DeclareVectorOutputPort("reward", 1, self._calc_reward)

    def _calc_reward(self, context: Context, output: BasicVector) -> None:
        r = float(self._r_env_port.Eval(context)[0])
        code = float(self._event_port.Eval(context)[0])
        if code == LtlEvent.SATISFIED:
            r += self.r_phi
        elif code == LtlEvent.VIOLATED:
            r -= self.r_phi
        elif code != LtlEvent.PROGRESSING:
            raise ValueError(f"event input must be 0, 1 or 2, got {code}")
        output.SetAtIndex(0, r)


def add_ltl_pipeline(builder: DiagramBuilder, task, instruction: Formula | str, *,
                     period: float, vocabulary: Vocabulary, max_len: int, r_phi: float,
                     prefix: str = "ltl", offset: float = 0.0
                     ) -> tuple[LabelingSystem, LtlProgressionSystem, TlMdpReward]:
    """Add labeling -> progression -> reward, connected; the caller wires
    ``labeling.plant_state``, ``labeling.contact_results`` and ``reward.r_env``.
    ``offset``: the progression's update offset within each period (the env uses
    ``period − h/2``, after the plant's last step of the period)."""
    labeling = builder.AddNamedSystem(f"{prefix}_labeling", LabelingSystem(task))
    prog = builder.AddNamedSystem(
        f"{prefix}_progression",
        LtlProgressionSystem(instruction, period, vocabulary, max_len, offset))
    reward = builder.AddNamedSystem(f"{prefix}_reward", TlMdpReward(r_phi))
    builder.Connect(labeling.GetOutputPort("propositions"), prog.GetInputPort("propositions"))
    builder.Connect(prog.GetOutputPort("event"), reward.GetInputPort("event"))
    return labeling, prog, reward

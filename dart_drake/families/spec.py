"""``FamilySpec``: everything that is specific to one object family, in one record.

A family file (``dart_drake/families/<family>.py``) builds one ``SPEC = FamilySpec(...)``
from its parts:

* ``model``: the procedural generator (``models/objects/<family>.py``'s ``FAMILY``: the
  parameters dataclass, the seen/unseen samplers over its ``SEEN``/``RANGES`` tables,
  the SDF builder, the functional joint and links, the grasp frame) and ``counts``, the
  committed (seen, unseen) split sizes;
* ``task_cls``: the task (``dart_drake/tasks/<family>.py``: goal, success predicate,
  progress measure, reward extras);
* ``propositions``: the three stage propositions, and ``instruction_sets``: the Full /
  Heterogeneous / Complex formula texts (default: the shared templates of
  ``dart_drake.ltl.tasks`` filled with the propositions);
* ``reward``: the dense reward's parameters (``systems.rewards.FamilyReward``);
* ``oracle_strokes``: the scripted oracle's strokes of an added object (and optionally
  ``oracle_factory`` for a family whose oracle is not the stroke controller);
* ``pose_noise`` and ``nominal_xyz``: the object pose randomisation at reset;
* ``view``: the family camera view and point-cloud crop box;
* ``env_name``: the Gymnasium id is ``dart_drake/<env_name>-v0``.

Nothing outside a family file branches on a family's name or task class: the
registry (``dart_drake.families``) maps names to specs and every consumer reads them.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import SHARED_PROPOSITIONS, FamilyPropositions
from dart_drake.models.objects.common import Family
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.systems.rewards import FamilyReward

_NAME_RE = re.compile(r"^[a-z]+$")
_ENV_NAME_RE = re.compile(r"^[A-Z][A-Za-z0-9]*$")


@dataclass(frozen=True)
class FamilySpec:
    """One object family (see the module docstring for the fields).

    ``oracle_strokes(obj) -> tuple[Stroke, ...]`` gives the stroke oracle's motion for an
    added object (``ObjectHandle``); ``oracle_factory(plant, robot, obj) -> policy``,
    when set, replaces the stroke oracle entirely (a policy has ``reset(plant_context)``,
    ``act(plant_context) -> (26,)``, ``phase`` and ``episode_info()``).
    """

    name: str
    model: Family
    counts: tuple[int, int]
    task_cls: type
    propositions: FamilyPropositions
    reward: FamilyReward
    oracle_strokes: Callable[[Any], tuple]
    pose_noise: PoseNoise
    view: FamilyView
    nominal_xyz: tuple[float, float, float] = (0.8, 0.0, 0.0)
    instruction_sets: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    env_name: str = ""
    oracle_factory: Callable[[Any, Any, Any], Any] | None = None
    #: the family this one transfers from in the paper's transfer table (docs only).
    transfers_from: str | None = None

    def __post_init__(self) -> None:
        from dart_drake.ltl.tasks import INSTRUCTION_SETS, check_instruction_set, fill_templates

        if not _NAME_RE.match(self.name):
            raise ValueError(f"FamilySpec.name must be lower-case letters, got {self.name!r}")
        if self.model.name != self.name:
            raise ValueError(f"FamilySpec {self.name!r}: model.name is {self.model.name!r}")
        if getattr(self.task_cls, "family", None) != self.name:
            raise ValueError(f"FamilySpec {self.name!r}: task_cls {self.task_cls!r} has family "
                             f"{getattr(self.task_cls, 'family', None)!r}")
        if (len(self.counts) != 2 or any(int(n) != n or n < 1 for n in self.counts)):
            raise ValueError(f"FamilySpec {self.name!r}: counts must be two positive integers "
                             f"(seen, unseen), got {self.counts!r}")
        names = tuple(self.propositions)
        if len(set(names)) != 3 or set(names) & set(SHARED_PROPOSITIONS):
            raise ValueError(f"FamilySpec {self.name!r}: propositions must be three distinct "
                             f"names other than {list(SHARED_PROPOSITIONS)}, got {names}")
        if not self.env_name:
            object.__setattr__(self, "env_name", self.name.capitalize())
        if not _ENV_NAME_RE.match(self.env_name):
            raise ValueError(f"FamilySpec {self.name!r}: env_name must be CamelCase, got "
                             f"{self.env_name!r}")
        if len(self.nominal_xyz) != 3:
            raise ValueError(f"FamilySpec {self.name!r}: nominal_xyz must be (x, y, z), got "
                             f"{self.nominal_xyz!r}")
        if not callable(self.oracle_strokes):
            raise ValueError(f"FamilySpec {self.name!r}: oracle_strokes must be callable")
        sets = dict(self.instruction_sets) or fill_templates(self.propositions)
        if set(sets) != set(INSTRUCTION_SETS):
            raise ValueError(f"FamilySpec {self.name!r}: instruction_sets must have the keys "
                             f"{list(INSTRUCTION_SETS)}, got {list(sets)}")
        allowed = frozenset(names) | frozenset(SHARED_PROPOSITIONS)
        for set_name, texts in sets.items():
            check_instruction_set(f"FamilySpec {self.name!r} {set_name}", texts, allowed)
        object.__setattr__(self, "instruction_sets",
                           {k: tuple(sets[k]) for k in INSTRUCTION_SETS})

    @property
    def all_propositions(self) -> frozenset[str]:
        """The stage propositions and the shared ones."""
        return frozenset(self.propositions) | frozenset(SHARED_PROPOSITIONS)

    def env_id(self) -> str:
        return f"dart_drake/{self.env_name}-v0"

"""``InstanceSource``: how ``add_object`` makes one instance's model.

Generated instances get one from their family's generator (``registry.instance_source``);
an instance from elsewhere (a URDF asset, ``registry.register_instance``) brings its own.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.tree import ModelInstanceIndex


@dataclass(frozen=True)
class InstanceSource:
    """An instance whose model comes from somewhere other than its family's generator
    (e.g. a URDF file).

    ``add_model(parser, name)`` adds the model to ``parser``'s plant as a model instance
    named ``name`` and returns it. ``joint_name``, ``functional_links``, ``base_link`` and
    ``grasp_frame`` name the functional joint, the functional links, the base link and
    the frame at the functional point in that model; ``joint_targets`` is
    ``(q_start, q_goal)``; ``params`` is whatever the family's oracle and tasks read from
    ``ObjectHandle.params`` (may be None); ``model_text(name)``, when given, returns the
    model's text (for ``instance_sdf`` / ``geometry_hash``).
    """

    add_model: Callable[[Parser, str], ModelInstanceIndex]
    joint_name: str
    functional_links: tuple[str, ...]
    joint_targets: tuple[float, float]
    base_link: str = "base"
    grasp_frame: str = "grasp_point"
    floating: bool = False
    params: Any = None
    model_text: Callable[[str], str] | None = None

    def __post_init__(self) -> None:
        if not callable(self.add_model):
            raise ValueError("InstanceSource.add_model must be callable")
        if not self.functional_links:
            raise ValueError("InstanceSource.functional_links must name at least one link")
        q0, q1 = self.joint_targets
        if not (np.isfinite(q0) and np.isfinite(q1) and q0 != q1):
            raise ValueError(f"InstanceSource.joint_targets must be two different finite "
                             f"values, got {self.joint_targets!r}")

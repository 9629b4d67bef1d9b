"""Why the scripted oracle failed: replay each failed episode with a contact probe.

Each failure of an oracle evaluation (the JSON of ``scripts/oracle.py``) is re-run on
the station backend (:func:`dart_drake.oracle.run_episode`: the same physics
and command interface, no rendering) with a :class:`ContactProbe` called on every
control step, and :func:`classify` names the cause from what the contacts show. The
causes are checked in this order; the first that holds is the cause:

* ``arm blocks the object`` — an arm link (UR10e) pushes on the object with more than
  ``arm_force`` N at some step (the opening lid runs into the upper arm);
* ``lost contact near the goal`` — the joint ends at progress ≥ ``NEAR_GOAL_PROGRESS``:
  the hand loses the part short of the success threshold and time runs out;
* ``off the part while actuating`` — the hand touched no functional link (lid,
  handle, pump head) for more than ``OFF_PART_STEPS`` consecutive control steps of the
  oracle's ``actuate`` phase: it slipped off, or holds the object's body instead;
* ``on the part, no progress`` — the joint ends below progress ``NO_PROGRESS``: the
  hand stays on the functional link but does not move it;
* ``other``.

A replay that succeeds although the record says it failed is ``replay mismatch`` (the
station and env backends should agree on physics), not given a cause.

CLI: ``scripts/oracle_failures.py``.
"""

from __future__ import annotations

import collections
from collections.abc import Callable, Iterable

import numpy as np

from dart_drake.oracle import HORIZON, run_episode

#: Final progress at or above which a failure counts as "lost contact near the goal".
NEAR_GOAL_PROGRESS = 0.85
#: Final progress below which a failure counts as "on the part, no progress".
NO_PROGRESS = 0.15
#: Consecutive actuate-phase steps without hand–part contact that mean "off the part".
OFF_PART_STEPS = 20
CAUSES = ("arm blocks the object", "lost contact near the goal",
          "off the part while actuating", "on the part, no progress", "other")
REPLAY_MISMATCH = "replay mismatch"


class ContactProbe:
    """Per-step contact summary of one episode, called as ``probe(env, oracle, info)`` after
    every control step of :func:`~dart_drake.oracle.run_episode`.

    Attributes: ``max_arm_force`` (N, the largest arm–object contact force),
    ``arm_body`` (the arm link that pushed it), ``max_actuate_no_contact`` (the longest
    run of ``actuate``-phase steps with no hand contact on a functional link).
    """

    def __init__(self) -> None:
        self.max_arm_force = 0.0
        self.arm_body = ""
        self.actuate_no_contact = 0
        self.max_actuate_no_contact = 0

    def __call__(self, env, oracle, info: dict | None = None) -> None:
        view = env.unwrapped.privileged()
        plant, ctx, robot = view.plant, view.plant_context, view.robot
        obj = view.obj.model_instance
        part = {b.index() for b in view.obj.functional_bodies}
        results = plant.get_contact_results_output_port().Eval(ctx)
        hand_touches = False
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = plant.get_body(info.bodyA_index()), plant.get_body(info.bodyB_index())
            if obj not in (a.model_instance(), b.model_instance()):
                continue
            other = b if a.model_instance() == obj else a
            force = float(np.linalg.norm(info.contact_force()))
            if other.model_instance() == robot.arm and force > self.max_arm_force:
                self.max_arm_force, self.arm_body = force, other.name()
            if other.model_instance() == robot.hand_instance and (
                    info.bodyA_index() in part or info.bodyB_index() in part):
                hand_touches = True
        if oracle.phase == "actuate" and not hand_touches:
            self.actuate_no_contact += 1
            self.max_actuate_no_contact = max(self.max_actuate_no_contact,
                                              self.actuate_no_contact)
        else:
            self.actuate_no_contact = 0


def classify(probe: ContactProbe, final_progress: float, arm_force: float) -> str:
    """The cause of a failed episode (one of :data:`CAUSES`, checked in that order)."""
    if not arm_force > 0:
        raise ValueError(f"arm_force must be > 0 N, got {arm_force}")
    if probe.max_arm_force > arm_force:
        return "arm blocks the object"
    if final_progress >= NEAR_GOAL_PROGRESS:
        return "lost contact near the goal"
    if probe.max_actuate_no_contact > OFF_PART_STEPS:
        return "off the part while actuating"
    if final_progress < NO_PROGRESS:
        return "on the part, no progress"
    return "other"


def failed_records(records: Iterable[dict], families: Iterable[str] | None = None
                   ) -> list[dict]:
    """The failed episodes of an evaluation's ``episodes`` list (optionally of some
    families only), in their recorded order."""
    keep = None if families is None else set(families)
    return [r for r in records if not r["success"] and (keep is None or r["family"] in keep)]


def replay_failure(record: dict, arm_force: float, horizon: int = HORIZON) -> dict:
    """Replay one failed episode (``instance_id``, ``seed``) and return its row: the
    cause, the final progress and the probe's numbers."""
    probe = ContactProbe()
    result = run_episode(record["instance_id"], record["seed"], horizon=horizon,
                         on_step=probe)
    cause = REPLAY_MISMATCH if result.success else classify(probe, result.final_progress,
                                                             arm_force)
    return {"family": record["family"], "instance_id": record["instance_id"],
            "seed": record["seed"], "cause": cause,
            "final_progress": round(result.final_progress, 3),
            "max_arm_object_force_n": round(probe.max_arm_force, 1),
            "arm_body": probe.arm_body,
            "max_actuate_steps_without_hand_part_contact": probe.max_actuate_no_contact}


def replay_failures(records: Iterable[dict], arm_force: float,
                    families: Iterable[str] | None = None, horizon: int = HORIZON,
                    on_row: Callable[[int, int, dict], None] | None = None) -> list[dict]:
    """Replay every failed episode of ``records``; ``on_row(n, total, row)`` is called
    after each (progress printing)."""
    failed = failed_records(records, families)
    rows = []
    for n, record in enumerate(failed):
        rows.append(replay_failure(record, arm_force, horizon))
        if on_row is not None:
            on_row(n, len(failed), rows[-1])
    return rows


def cause_table(rows: Iterable[dict]) -> str:
    """Markdown table: episodes and seeds per (family, cause)."""
    groups: dict[tuple[str, str], list[dict]] = collections.defaultdict(list)
    for row in rows:
        groups[(row["family"], row["cause"])].append(row)
    lines = ["| family | cause | episodes | seeds |", "|---|---|---|---|"]
    for (family, cause), rs in sorted(groups.items()):
        seeds = sorted({row["seed"] for row in rs})
        lines.append(f"| {family} | {cause} | {len(rs)} | {', '.join(map(str, seeds))} |")
    return "\n".join(lines)

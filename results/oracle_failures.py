#!/usr/bin/env python
"""Replay every failed episode of an oracle evaluation and say why it failed.

Each failure in ``results/oracle.json`` is re-run on the station backend
(``run_episode``: the same physics and command interface, no rendering) with a probe
on every control step, and classified by what the contacts show:

* ``arm blocks the object`` — an arm link (UR10e) pushes on the object with more than
  ``--arm-force`` N at some step (the opening lid runs into the upper arm);
* ``lost contact near the goal`` — otherwise, if the joint ends at progress ≥ 0.85:
  the hand loses the part short of the success threshold and time runs out;
* ``off the part while actuating`` — otherwise, if the hand touched no functional link
  (lid, handle, pump head) for more than 20 consecutive control steps of the
  ``actuate`` phase: it slipped off, or holds the object's body instead;
* ``on the part, no progress`` — otherwise, if the joint ends below progress 0.15:
  the hand stays on the functional link but does not move it;
* ``other``.

Writes JSON (``--out``, default ``results/oracle_failures.json``) and prints a
Markdown table per family. A replay whose success differs from the record is listed
as ``replay mismatch`` (the station and env backends should agree on physics).

    python results/oracle_failures.py [--records results/oracle.json] [--family toilet]
"""

from __future__ import annotations

import argparse
import collections
import json
from pathlib import Path

import numpy as np

from dart_drake.oracle_episode import run_episode

HERE = Path(__file__).resolve().parent


class ContactProbe:
    """Per-step contact summary of one episode (arm–object force, hand–object contact)."""

    def __init__(self) -> None:
        self.max_arm_force = 0.0
        self.arm_body = ""
        self.actuate_no_contact = 0
        self.max_actuate_no_contact = 0

    def __call__(self, loop, oracle) -> None:
        st = loop.station
        plant, ctx = st.plant, loop.plant_context
        obj = st.obj.model_instance
        part = {b.index() for b in st.obj.functional_bodies}
        results = plant.get_contact_results_output_port().Eval(ctx)
        hand_touches = False
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = plant.get_body(info.bodyA_index()), plant.get_body(info.bodyB_index())
            if obj not in (a.model_instance(), b.model_instance()):
                continue
            other = b if a.model_instance() == obj else a
            force = float(np.linalg.norm(info.contact_force()))
            if other.model_instance() == st.robot.arm and force > self.max_arm_force:
                self.max_arm_force, self.arm_body = force, other.name()
            if other.model_instance() == st.robot.hand_instance and (
                    info.bodyA_index() in part or info.bodyB_index() in part):
                hand_touches = True
        if oracle.phase == "actuate" and not hand_touches:
            self.actuate_no_contact += 1
            self.max_actuate_no_contact = max(self.max_actuate_no_contact,
                                              self.actuate_no_contact)
        else:
            self.actuate_no_contact = 0


def classify(probe: ContactProbe, final_progress: float, arm_force: float) -> str:
    if probe.max_arm_force > arm_force:
        return "arm blocks the object"
    if final_progress >= 0.85:
        return "lost contact near the goal"
    if probe.max_actuate_no_contact > 20:
        return "off the part while actuating"
    if final_progress < 0.15:
        return "on the part, no progress"
    return "other"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--records", default=str(HERE / "oracle.json"),
                   help="evaluation JSON of scripts/oracle.py (default: results/oracle.json)")
    p.add_argument("--family", nargs="+", default=None, help="only these families")
    p.add_argument("--arm-force", type=float, default=50.0,
                   help="arm–object contact force (N) that counts as the arm blocking")
    p.add_argument("--out", default=str(HERE / "oracle_failures.json"), help="output JSON")
    args = p.parse_args()
    if args.arm_force <= 0:
        p.error(f"--arm-force must be > 0, got {args.arm_force}")

    with open(args.records) as f:
        records = json.load(f)["episodes"]
    failed = [r for r in records if not r["success"]
              and (args.family is None or r["family"] in args.family)]
    rows = []
    for n, r in enumerate(failed):
        probe = ContactProbe()
        res = run_episode(r["instance_id"], r["seed"], on_step=probe)
        cause = ("replay mismatch" if res.success else
                 classify(probe, res.final_progress, args.arm_force))
        rows.append({"family": r["family"], "instance_id": r["instance_id"], "seed": r["seed"],
                     "cause": cause, "final_progress": round(res.final_progress, 3),
                     "max_arm_object_force_n": round(probe.max_arm_force, 1),
                     "arm_body": probe.arm_body,
                     "max_actuate_steps_without_hand_part_contact": probe.max_actuate_no_contact})
        print(f"[{n + 1}/{len(failed)}] {r['instance_id']} seed {r['seed']}: {cause}",
              flush=True)
    with open(args.out, "w") as f:
        json.dump({"records": args.records, "arm_force_n": args.arm_force,
                   "failures": rows}, f, indent=1)
    print("\n| family | cause | episodes | seeds |\n|---|---|---|---|")
    groups: dict[tuple[str, str], list[dict]] = collections.defaultdict(list)
    for row in rows:
        groups[(row["family"], row["cause"])].append(row)
    for (family, cause), rs in sorted(groups.items()):
        seeds = sorted({row["seed"] for row in rs})
        print(f"| {family} | {cause} | {len(rs)} | {', '.join(map(str, seeds))} |")


if __name__ == "__main__":
    main()

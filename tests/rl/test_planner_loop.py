"""PlannerTracker (rl/planner_loop.py): the contact planner's bookkeeping in the training
loop on synthetic same-step-autoreset batches (the loop itself: tests/rl/test_loop.py)."""

import numpy as np
import torch
from test_planner import plate_cloud, small_config

from dart_drake.rl.planner import ContactPlanner
from dart_drake.rl.planner_loop import PlannerTracker


def test_planner_tracker_joins_contacts_over_autoresets_and_pushes_new_weights():
    rng = np.random.default_rng(3)
    planner = ContactPlanner(small_config(steps=2))
    pushed = []
    tracker = PlannerTracker(planner, 2, 512, push=pushed.append)

    def obs_batch():
        rows = []
        for _ in range(2):
            xyz, labels = plate_cloud(np.zeros(3), rng)
            cam = np.column_stack([xyz, labels])
            rows.append(np.concatenate([cam, np.zeros((120, 4))]).astype(np.float32))
        return {"point_cloud": np.stack(rows)}

    def infos(counts, sums, ids, final=None, final_mask=(False, False)):
        out = {"functional_contact_count": np.array(counts),
               "_functional_contact_count": np.array([True, True]),
               "functional_contact_sum_B": np.array(sums, float),
               "_functional_contact_sum_B": np.array([True, True]),
               "instance_id": np.array(ids, object), "_instance_id": np.array([True, True])}
        if final is not None:
            out["final_info"], out["_final_info"] = final, np.array(final_mask)
        return out

    tracker.start(obs_batch(), infos([0, 0], np.zeros((2, 3)), ["a", "b"]))
    p = np.array([0.1, 0.05, 0.5])
    # step 1: env 0 touches twice at p; env 1 ends (its last step: one contact at 2p)
    final = infos([0, 1], [np.zeros(3), 2 * p], ["a", "b"])
    final["is_success"], final["_is_success"] = np.array([False, True]), np.array([1, 1], bool)
    n = tracker.observe(obs_batch(), infos([2, 0], [2 * p, np.zeros(3)], ["a", "c"], final,
                                           (False, True)), np.array([False, True]))
    assert n == 1 and tracker.episodes == 1 and planner.success_rate("b") == 1.0
    np.testing.assert_allclose(planner._examples["b"][0][1], 2 * p)
    # step 2: env 0 ends with one more contact at 4p: DGT = (2p + 4p) / 3 = 2p
    final = infos([1, 0], [4 * p, np.zeros(3)], ["a", "c"])
    final["is_success"], final["_is_success"] = np.array([True, False]), np.array([1, 1], bool)
    tracker.observe(obs_batch(), infos([0, 0], np.zeros((2, 3)), ["d", "c"], final,
                                       (True, False)), np.array([True, False]))
    np.testing.assert_allclose(planner._examples["a"][0][1], 2 * p)
    assert tracker.metrics()["planner/episodes"] == 2.0
    row = tracker.maybe_update()
    assert row["planner/updated"] == 1.0 and "planner/example_mpo_error" in row
    assert len(pushed) == 1
    for k, v in planner.net.state_dict().items():
        assert torch.equal(pushed[0].net_state[k], v)
    state = tracker.state_dict()
    other = PlannerTracker(ContactPlanner(small_config(steps=2)), 2, 512)
    other.load_state_dict(state)
    assert other.episodes == 2 and other.planner.num_updates == 1


def test_planner_tracker_takes_the_part_frame_sum_with_dgt_frame_part():
    rng = np.random.default_rng(4)
    planner = ContactPlanner(small_config(steps=2, dgt_frame="part"))
    tracker = PlannerTracker(planner, 1, 512)
    xyz, labels = plate_cloud(np.zeros(3), rng)
    cloud = np.concatenate([np.column_stack([xyz, labels]), np.zeros((120, 4))])
    obs = {"point_cloud": cloud[None].astype(np.float32)}
    ids = {"instance_id": np.array(["a"], object), "_instance_id": np.array([True])}
    tracker.start(obs, ids)
    world, part = np.array([0.1, 0.0, 0.5]), np.array([0.1, 0.0, 0.02])
    final = {"functional_contact_count": np.array([1]), "functional_contact_sum_B": world[None],
             "functional_contact_sum_B0": part[None], "is_success": np.array([True]),
             "_is_success": np.array([True]), **ids}
    tracker.observe(obs, {**ids, "final_info": final, "_final_info": np.array([True])},
                    np.array([True]))
    np.testing.assert_allclose(planner._examples["a"][0][1], part)

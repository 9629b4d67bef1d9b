"""Registry, parameters, splits and geometry hashes of the object families."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from dart_drake.families import family_names
from dart_drake.models.objects import poses
from dart_drake.models.objects.registry import (
    add_object,
    all_instances,
    family_model,
    geometry_hash,
    instance_params,
    instance_sdf,
    list_instances,
    parse_instance_id,
    split_counts,
)
from dart_drake.models.objects.splits import compute_splits, load_splits

DEXART_MIN = {"toilet": (17, 11), "faucet": (11, 7), "laptop": (11, 6), "bucket": (11, 8),
              "trashcan": (11, 6), "box": (11, 6), "dispenser": (11, 6), "drawer": (11, 6)}


def test_counts_and_ids():
    assert set(family_names()) == set(DEXART_MIN)
    for category, (n_seen, n_unseen) in DEXART_MIN.items():
        seen, unseen = list_instances(category, "seen"), list_instances(category, "unseen")
        assert len(seen) >= n_seen and len(unseen) >= n_unseen
        assert (len(seen), len(unseen)) == split_counts(category)
        assert seen[7] == f"{category}/seen/007"
        assert len(set(seen + unseen)) == len(seen) + len(unseen)
    assert parse_instance_id("laptop/unseen/123") == ("laptop", "unseen", 123)
    for bad in ("laptop/seen/7", "chair/seen/001", "laptop/train/001", "laptop-seen-001"):
        with pytest.raises(ValueError, match="instance_id|category"):
            parse_instance_id(bad)
    with pytest.raises(ValueError, match="split"):
        list_instances("laptop", "test")


def test_params_deterministic_in_process_and_across_processes():
    ids = ["toilet/seen/003", "bucket/unseen/005", "dispenser/seen/010"]
    assert [instance_params(i) for i in ids] == [instance_params(i) for i in ids]
    code = ("import hashlib; from dart_drake.models.objects.registry import instance_sdf; "
            f"print(' '.join(hashlib.sha256(instance_sdf(i).encode()).hexdigest() "
            f"for i in {ids!r}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=dict(os.environ, PYTHONHASHSEED="12345"))
    assert out.stdout.split() == [geometry_hash(i) for i in ids]
    # different ids give different shapes
    hashes = {geometry_hash(i) for i in list_instances("laptop", "seen")}
    assert len(hashes) == split_counts("laptop")[0]


def test_committed_hashes_match_generation():
    committed = load_splits()
    fresh = compute_splits()
    assert set(committed["instances"]) == set(all_instances())
    changed = [i for i in all_instances()
               if committed["instances"][i]["sha256"] != fresh["instances"][i]["sha256"]]
    assert not changed, (f"generation changed for {changed[:5]}...: if intended, run "
                         "python -m dart_drake.models.objects.splits --write")
    # the hash is the SHA-256 of the model text
    iid = "faucet/unseen/002"
    assert committed["instances"][iid]["sha256"] == hashlib.sha256(
        instance_sdf(iid).encode()).hexdigest()
    assert json.dumps(committed, sort_keys=True) == json.dumps(fresh, sort_keys=True)


def test_seen_inside_and_unseen_outside_the_seen_region():
    for category, family in ((c, family_model(c)) for c in family_names()):
        features = set()
        for iid in list_instances(category, "seen"):
            assert family.in_seen_region(instance_params(iid)), iid
        for k, iid in enumerate(list_instances(category, "unseen")):
            assert not family.in_seen_region(instance_params(iid)), iid
            features.add(family.unseen_features[k % len(family.unseen_features)])
        assert features == set(family.unseen_features), category
        # many fresh seen draws stay in the region (the sampler and the region agree)
        rng = np.random.default_rng(0)
        for k in range(50):
            assert family.in_seen_region(family.sample("seen", k, rng))


@pytest.mark.parametrize("category", family_names())
def test_out_of_range_params_name_the_parameter(category):
    family = family_model(category)
    params = instance_params(f"{category}/seen/000")
    ranges = __import__(family.build_model.__module__, fromlist=["RANGES"]).RANGES
    for name, (lo, hi) in ranges.items():
        for bad in (lo - 0.1 * (hi - lo) - 1e-3, hi + 0.1 * (hi - lo) + 1e-3, float("nan")):
            with pytest.raises(ValueError, match=name):
                dataclasses.replace(params, **{name: bad})
    choice = next(f.name for f in dataclasses.fields(params) if isinstance(
        getattr(params, f.name), str))
    with pytest.raises(ValueError, match=choice):
        dataclasses.replace(params, **{choice: "no_such_shape"})


def test_sdf_is_valid_xml_with_one_passive_functional_joint():
    for category in family_names():
        root = ET.fromstring(instance_sdf(f"{category}/unseen/001"))
        joints = root.findall("./model/joint")
        kind = "prismatic" if category == "drawer" else "revolute"  # the drawer slides
        assert len(joints) == 1 and joints[0].get("type") == kind
        assert root.find("./model/frame[@name='grasp_point']") is not None
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.004), builder)
    for k, category in enumerate(family_names()):
        add_object(plant, f"{category}/seen/000", RigidTransform([k * 1.0, 0, 0]))
    plant.Finalize()
    assert plant.num_actuators() == 0  # objects are passive
    # six hinges, the drawer's slide, the bucket's free body + handle
    assert plant.num_positions() == 6 + 1 + 7 + 1


def test_functional_part_has_no_gravity_torque():
    """Mass-balanced functional links: gravity exerts no torque on the joint."""
    for category in family_names():
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.004), builder)
        h = add_object(plant, f"{category}/seen/001", RigidTransform())
        plant.Finalize()
        ctx = plant.CreateDefaultContext()
        for q in np.linspace(h.q_start, h.q_goal, 5):
            h.set_joint_position(ctx, q)
            tau = plant.CalcGravityGeneralizedForces(ctx)
            assert abs(tau[h.joint.velocity_start()]) < 1e-9


def test_pose_sampler_ranges():
    rng = np.random.default_rng(1)
    for category in family_names():
        noise = poses.pose_noise(category)
        nominal = poses.nominal_pose(category).translation()
        samples = [poses.sample_object_pose(category, rng) for _ in range(400)]
        d = np.array([X.translation() - nominal for X in samples])
        yaw = np.array([np.arctan2(X.rotation().matrix()[1, 0], X.rotation().matrix()[0, 0])
                        for X in samples])
        assert np.all(d[:, :2] >= noise.xy_low - 1e-12) and np.all(d[:, :2] <= noise.xy_high)
        assert np.all(d[:, 2] == 0.0)
        assert np.all(np.abs(yaw) <= noise.yaw + 1e-12)
        span = noise.xy_high - noise.xy_low
        assert np.ptp(d[:, 0]) > 0.9 * span and np.ptp(yaw) >= 0.9 * 2 * noise.yaw
    assert poses.pose_noise("toilet").xy_high == 0.2
    assert poses.pose_noise("faucet").xy_low == 0.0
    assert poses.pose_noise("bucket").yaw == 0.0

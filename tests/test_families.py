"""The family registry and FamilySpec: validation, one spec per family, a family added at
run time gets the registry's consumers (instances, tasks, propositions, env id), and an
instance from an InstanceSource is added like a generated one."""

from __future__ import annotations

import dataclasses

import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from dart_drake.families import (
    FAMILY_MODULES,
    FamilySpec,
    all_families,
    family_names,
    get_family,
    register_family,
    unregister_family,
)
from dart_drake.ltl import instruction_set
from dart_drake.ltl.task_propositions import FamilyPropositions, all_propositions
from dart_drake.models.objects.poses import sample_object_pose
from dart_drake.models.objects.registry import (
    InstanceSource,
    add_object,
    instance_sdf,
    list_instances,
    parse_instance_id,
    register_instance,
    unregister_instance,
)
from dart_drake.tasks.laptop import LaptopTask


class NotebookTask(LaptopTask):
    family = "notebook"


def _notebook(**changes) -> FamilySpec:
    laptop = get_family("laptop")
    fields = dict(name="notebook", model=dataclasses.replace(laptop.model, name="notebook"),
                  counts=(3, 2), task_cls=NotebookTask,
                  propositions=FamilyPropositions("notebook_approached", "cover_grasped",
                                                  "cover_opened"),
                  reward=laptop.reward, oracle_strokes=laptop.oracle_strokes,
                  pose_noise=laptop.pose_noise, view=laptop.view)
    fields.update(changes)
    return FamilySpec(**fields)


def test_registry_holds_the_built_in_families_in_order():
    assert family_names()[:len(FAMILY_MODULES)] == FAMILY_MODULES
    for spec in all_families():
        assert get_family(spec.name) is spec
        assert spec.model.name == spec.name and spec.task_cls.family == spec.name
        assert spec.env_id() == f"dart_drake/{spec.name.capitalize()}-v0"
        assert set(spec.instruction_sets) == {"full", "heterogeneous", "complex"}
        # the generator's parameter ranges: the seen split inside the valid ranges
        assert spec.model.seen_ranges and spec.model.unseen_features, spec.name
        for key, (lo, hi) in spec.model.seen_ranges.items():
            full = spec.model.ranges[key]
            assert full[0] <= lo < hi <= full[1], (spec.name, key)
    with pytest.raises(ValueError, match="unknown family 'chair'"):
        get_family("chair")


@pytest.mark.parametrize("change, match", [
    (dict(name="Note_book"), "lower-case"),
    (dict(counts=(0, 2)), "counts"),
    (dict(task_cls=LaptopTask), "task_cls"),
    (dict(propositions=FamilyPropositions("a", "a", "b")), "three distinct"),
    (dict(propositions=FamilyPropositions("a", "arm_contact", "b")), "three distinct"),
    (dict(env_name="note-book"), "env_name"),
    (dict(instruction_sets={"full": ("F x",)}), "keys"),
    (dict(instruction_sets={"full": ("F lid_opened",), "heterogeneous": ("F cover_opened",),
                            "complex": ("F cover_opened",)}), "lid_opened"),
    (dict(instruction_sets={"full": ("G cover_opened",), "heterogeneous": ("F cover_opened",),
                            "complex": ("F cover_opened",)}), "co-safe"),
])
def test_spec_validation_names_the_bad_field(change, match):
    with pytest.raises(ValueError, match=match):
        _notebook(**change)


def test_a_registered_family_reaches_every_consumer():
    spec = _notebook()
    register_family(spec)
    try:
        assert "notebook" in family_names()
        assert list_instances("notebook", "unseen") == ["notebook/unseen/000",
                                                        "notebook/unseen/001"]
        assert instruction_set("notebook", "full")[0] == (
            "F (notebook_approached & F (cover_grasped & F cover_opened))")
        assert {"notebook_approached", "cover_grasped", "cover_opened"} <= all_propositions()
        X = sample_object_pose("notebook", __import__("numpy").random.default_rng(0))
        assert abs(X.translation()[0] - 0.8) <= 0.1 + 1e-12
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.005), builder)
        obj = add_object(plant, "notebook/seen/001", RigidTransform([0.8, 0, 0]))
        plant.Finalize()
        assert obj.category == "notebook" and obj.q_goal > obj.q_start
        with pytest.raises(ValueError, match="already registered"):
            register_family(spec)
    finally:
        unregister_family("notebook")
    assert "notebook" not in family_names()
    with pytest.raises(ValueError, match="built in"):
        unregister_family("laptop")


def test_instance_source_adds_an_external_model():
    text = instance_sdf("laptop/seen/003", "external")

    def add_model(parser, name):
        (instance,) = parser.AddModelsFromString(text.replace('"external"', f'"{name}"'), "sdf")
        return instance

    with pytest.raises(ValueError, match="split"):
        parse_instance_id("laptop/urdf/000")
    source = InstanceSource(add_model=add_model, joint_name="screen_joint",
                            functional_links=("screen",), joint_targets=(0.0, 1.5),
                            model_text=lambda name: text)
    with pytest.raises(ValueError, match="generator"):
        register_instance("laptop/seen/900", source)
    register_instance("laptop/urdf/000", source)
    try:
        assert parse_instance_id("laptop/urdf/000") == ("laptop", "urdf", 0)
        assert list_instances("laptop", "urdf") == ["laptop/urdf/000"]
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.005), builder)
        obj = add_object(plant, "laptop/urdf/000", RigidTransform([0.8, 0, 0]))
        plant.Finalize()
        assert (obj.q_start, obj.q_goal) == (0.0, 1.5)
        assert [b.name() for b in obj.functional_bodies] == ["screen"]
        ctx = plant.CreateDefaultContext()
        assert obj.joint.GetOnePosition(ctx) == 0.0
    finally:
        unregister_instance("laptop/urdf/000")
    with pytest.raises(ValueError, match="joint_targets"):
        InstanceSource(add_model=add_model, joint_name="j", functional_links=("screen",),
                       joint_targets=(1.0, 1.0))

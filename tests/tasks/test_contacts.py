"""DGT contact positions (dart_drake.tasks.contacts): the hand's contacts on the
functional part from point and hydroelastic contact results, in a chosen frame, per
body set."""

from __future__ import annotations

import numpy as np
import pytest


def _contact_scene(model: str):
    """A palm sphere and a finger sphere pressed 4 mm into a welded "lid" box (the
    functional part); a second welded box "rest" (not functional) at x = 1 m."""
    from types import SimpleNamespace

    from pydrake.geometry import (
        AddCompliantHydroelasticProperties,
        Box,
        ProximityProperties,
        Sphere,
    )
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import (
        AddMultibodyPlantSceneGraph,
        ContactModel,
        CoulombFriction,
    )
    from pydrake.multibody.tree import SpatialInertia, UnitInertia
    from pydrake.systems.framework import DiagramBuilder

    b = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(b, 0.0)
    plant.set_contact_model({"point": ContactModel.kPoint,
                             "hydroelastic": ContactModel.kHydroelastic}[model])
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(0.01, 1e6, props)
    props.AddProperty("material", "coulomb_friction", CoulombFriction(1.0, 1.0))
    M = SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.05))
    bodies = {n: plant.AddRigidBody(n, M) for n in ("palm", "finger", "lid", "rest")}
    for n in ("palm", "finger"):
        plant.RegisterCollisionGeometry(bodies[n], RigidTransform(), Sphere(0.05), n, props)
    for n, x in (("lid", 0.0), ("rest", 1.0)):
        plant.RegisterCollisionGeometry(bodies[n], RigidTransform(), Box(0.2, 0.2, 0.02), n,
                                        props)
        plant.WeldFrames(plant.world_frame(), bodies[n].body_frame(),
                         RigidTransform([x, 0.0, -0.01]))
    plant.Finalize()
    ctx = plant.GetMyMutableContextFromRoot(b.Build().CreateDefaultContext())
    plant.SetFreeBodyPose(ctx, bodies["palm"], RigidTransform([0.03, -0.02, 0.046]))
    plant.SetFreeBodyPose(ctx, bodies["finger"], RigidTransform([1.0, 0.0, 0.046]))
    task = SimpleNamespace(plant=plant, palm_body=bodies["palm"],
                           obj=SimpleNamespace(functional_bodies=[bodies["lid"]],
                                               category="lidded"),
                           _finger_of={bodies["finger"].index(): "ff"})
    return task, ctx, bodies


@pytest.mark.parametrize("model", ["point", "hydroelastic"])
def test_functional_contacts_of_point_and_hydroelastic_contacts(model):
    from pydrake.math import RigidTransform, RollPitchYaw

    from dart_drake.tasks.contacts import FunctionalContacts

    task, ctx, bodies = _contact_scene(model)
    # palm on the lid: one contact, between the sphere's bottom and the lid's top face
    pts = FunctionalContacts(task).points(ctx)
    assert pts.shape == (1, 3)
    np.testing.assert_allclose(pts[0, :2], [0.03, -0.02], atol=1e-6)
    assert -0.004 <= pts[0, 2] <= 0.0
    X_WB = RigidTransform(RollPitchYaw(0.1, 0.2, 0.3), [0.4, -0.5, 0.6])
    np.testing.assert_allclose(X_WB.multiply(FunctionalContacts(task, X_WB).points(ctx).T).T,
                               pts, atol=1e-12)
    # the finger on the non-functional box counts for neither body set ...
    assert len(FunctionalContacts(task, bodies="palm").points(ctx)) == 1
    # ... until it touches the lid too: then only the "hand" set has it
    task.plant.SetFreeBodyPose(ctx, bodies["finger"], RigidTransform([-0.05, 0.05, 0.046]))
    assert len(FunctionalContacts(task).points(ctx)) == 2
    assert len(FunctionalContacts(task, bodies="palm").points(ctx)) == 1
    with pytest.raises(ValueError, match="'wrist'"):
        FunctionalContacts(task, bodies="wrist")



@pytest.mark.parametrize("model", ["point", "hydroelastic"])
def test_points_on_part_moves_contacts_with_the_part_to_its_first_frame_pose(model):
    from pydrake.math import RigidTransform, RollPitchYaw

    from dart_drake.tasks.contacts import FunctionalContacts

    task, ctx, bodies = _contact_scene(model)
    fc = FunctionalContacts(task)
    now = fc.points(ctx)
    # at the first frame the part is where it was: the points are the contacts themselves
    np.testing.assert_allclose(fc.points_on_part(ctx, fc.part_poses(ctx)), now, atol=1e-12)
    # the lid "was" turned 90 deg about z and raised 0.3 m: the contact, 3 cm along x and
    # -2 cm along y of the lid's centre now, sat 3 cm along y and +2 cm along x then
    lid = bodies["lid"].index()
    X_WF0 = {lid: RigidTransform(RollPitchYaw(0.0, 0.0, np.pi / 2), [0.0, 0.0, 0.29])}
    moved = fc.points_on_part(ctx, X_WF0)
    rel = now[0] - np.array([0.0, 0.0, -0.01])  # the contact in the lid's frame
    np.testing.assert_allclose(moved[0], [-rel[1], rel[0], 0.29 + rel[2]], atol=1e-9)
    # one walk gives both, as the env's step info takes them
    both = fc.points_and_points_on_part(ctx, X_WF0)
    np.testing.assert_allclose(both[0], now, atol=1e-12)
    np.testing.assert_allclose(both[1], moved, atol=1e-12)
    # in the base frame, like points()
    X_WB = RigidTransform(RollPitchYaw(0.1, 0.2, 0.3), [0.4, -0.5, 0.6])
    np.testing.assert_allclose(
        X_WB.multiply(FunctionalContacts(task, X_WB).points_on_part(ctx, X_WF0).T).T,
        moved, atol=1e-12)
    # no contact, no point
    task.plant.SetFreeBodyPose(ctx, bodies["palm"], RigidTransform([0.03, -0.02, 0.5]))
    assert fc.points_on_part(ctx, X_WF0).shape == (0, 3)

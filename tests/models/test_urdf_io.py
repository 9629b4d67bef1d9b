"""URDF export (every family: round trip through yourdfpy and Drake against the SDFormat
model) and import (a PartNet-Mobility-layout asset written here, as an env instance)."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yourdfpy
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from urdf_testlib import BODY, HINGE_O, UPPER, write_partnet_box

from dart_drake.models.objects import registry, urdf_instances, urdf_io
from dart_drake.models.objects.registry import (
    add_object,
    categories,
    family_model,
    instance_model,
    joint_targets,
    list_instances,
    parse_instance_id,
)
from dart_drake.models.objects.urdf_check import roundtrip
from dart_drake.models.objects.urdf_export import export_urdf, joint_type
from dart_drake.models.objects.urdf_instances import register_urdf_instance
from dart_drake.models.objects.urdf_io import UrdfAsset, load_asset
from dart_drake.systems.labels import FUNCTIONAL, OBJECT

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "export_urdf.py"
#: the unseen instance 000 of the families has capsules for faucet, bucket and trashcan
ROUNDTRIP_IDS = [f"{c}/unseen/000" for c in categories()]


@pytest.mark.parametrize("iid", ROUNDTRIP_IDS)
def test_export_roundtrip(iid, tmp_path):
    path = export_urdf(iid, tmp_path)
    spec = instance_model(iid)
    # yourdfpy reads the file, its meshes and a valid model
    u = yourdfpy.URDF.load(str(path), load_meshes=True, build_scene_graph=True)
    assert u.validate(), u.errors
    assert sorted(u.link_map) == sorted(link.name for link in spec.links)
    assert u.actuated_joint_names == [spec.joint.name]
    # capsules (no URDF primitive) became OBJ meshes, one file per size, all present
    meshes = {g.geometry.mesh.filename for link in u.robot.links
              for g in [*link.visuals, *link.collisions] if g.geometry.mesh is not None}
    want = {f"meshes/capsule_r{p.size[0]:.6f}_l{p.size[1]:.6f}.obj"
            for link in spec.links for p in link.parts if p.kind == "capsule"}
    assert meshes == want and all((tmp_path / m).is_file() for m in meshes)
    for m in meshes:
        mesh = trimesh.load(str(tmp_path / m), force="mesh")
        r, length = (float(x[1:]) for x in Path(m).stem.split("_")[1:])
        assert mesh.is_watertight and mesh.is_convex
        assert np.allclose(mesh.bounds, [[-r, -r, -length / 2 - r], [r, r, length / 2 + r]],
                           atol=1e-6)
    # Drake and yourdfpy agree with the procedural model at four joint positions
    r = roundtrip(iid, path)
    assert r.yourdfpy_valid
    kind = joint_type(spec)  # revolute (prismatic for a sliding family such as a drawer)
    assert kind in ("revolute", "prismatic") and r.joint_types == (kind, kind, kind)
    assert len(r.positions) == 4 and r.positions[-1] == pytest.approx(joint_targets(iid)[1])
    for name in ("axis_error", "limit_error", "damping_error", "mass_error",
                 "pose_error_drake", "pose_error_yourdfpy"):
        assert getattr(r, name) < 1e-12, (name, getattr(r, name))
    # the record names the functional joint and link
    rec = json.loads((tmp_path / urdf_io.ASSET_FILE).read_text())
    family = family_model(iid.split("/")[0])
    assert rec["functional_joint"] == family.joint_name
    assert rec["functional_links"] == list(family.functional_links)
    assert rec["source_instance"] == iid


def test_roundtrip_detects_a_changed_axis(tmp_path):
    iid = "laptop/seen/000"
    path = export_urdf(iid, tmp_path)
    path.write_text(path.read_text().replace('<axis xyz="0.000000 1.000000 0.000000"/>',
                                             '<axis xyz="0.000000 -1.000000 0.000000"/>'))
    r = roundtrip(iid, path)
    assert r.axis_error == pytest.approx(2.0) and r.pose_error_drake > 0.01
    assert not r.ok()


@pytest.mark.parametrize("iid", ["toilet/seen/000", "bucket/unseen/001"])
def test_exported_asset_imports_back(iid, tmp_path):
    export_urdf(iid, tmp_path / "export", name=f"back_{iid.replace('/', '_')}")
    uid = register_urdf_instance(tmp_path / "export", out_dir=tmp_path / "drake")
    assert uid.startswith(f"{iid.split('/')[0]}/urdf/")
    assert parse_instance_id(uid)[:2] == (iid.split("/")[0], "urdf")
    assert uid in list_instances(iid.split("/")[0], "urdf")
    # registering the same asset again keeps its id
    assert register_urdf_instance(tmp_path / "export", out_dir=tmp_path / "drake") == uid
    a, b = MultibodyPlant(0.0), MultibodyPlant(0.0)
    ha, hb = add_object(a, iid), add_object(b, uid)
    a.Finalize()
    b.Finalize()
    assert (hb.q_start, hb.q_goal) == (ha.q_start, ha.q_goal)
    assert [x.name() for x in hb.functional_bodies] == [x.name() for x in ha.functional_bodies]
    assert hb.floating == ha.floating
    ca, cb = a.CreateDefaultContext(), b.CreateDefaultContext()
    for q in (ha.q_start, 0.5 * (ha.q_start + ha.q_goal), ha.q_goal):
        ha.joint.set_angle(ca, q)
        hb.joint.set_angle(cb, q)
        for name in ("base", ha.joint.child_body().name()):
            Xa = a.GetBodyByName(name).EvalPoseInWorld(ca)
            Xb = b.GetBodyByName(name).EvalPoseInWorld(cb)
            assert np.allclose(Xa.GetAsMatrix4(), Xb.GetAsMatrix4(), atol=1e-12)
        assert np.allclose(ha.grasp_frame.CalcPoseInWorld(ca).translation(),
                           hb.grasp_frame.CalcPoseInWorld(cb).translation(), atol=1e-12)


def _partnet_asset(tmp_path, name="pn_box", **kw) -> UrdfAsset:
    urdf = write_partnet_box(tmp_path / "asset")
    return UrdfAsset(family="box", urdf=str(urdf), name=name, functional_joint="joint_0",
                     place_on_floor=True, **kw)


def test_partnet_asset_becomes_an_instance(tmp_path):
    uid = register_urdf_instance(_partnet_asset(tmp_path, index=41), out_dir=tmp_path / "drake")
    assert uid == "box/urdf/041"
    # the STL (and the OBJs without normals) were converted to OBJ with normals
    converted = sorted(p.name.split("-")[0] + "-" + p.name.split("-")[1]
                       for p in (tmp_path / "drake" / "meshes").glob("*.obj"))
    assert converted == ["original-1", "original-2", "original-3", "original-4"]
    plant, sg = MultibodyPlant(0.0), SceneGraph()
    plant.RegisterAsSourceForSceneGraph(sg)
    h = add_object(plant, uid, scene_graph=sg)
    plant.Finalize()
    assert plant.num_positions() == 1  # the prismatic button joint became fixed
    assert h.joint.name() == "joint_0" and h.joint.type_name() == "revolute"
    assert (h.q_start, h.q_goal) == (0.0, UPPER)
    assert h.joint.position_upper_limits()[0] == pytest.approx(UPPER)
    assert [b.name() for b in h.functional_bodies] == ["link_1"]
    ctx = plant.CreateDefaultContext()
    # place_on_floor lifts the box by half its height and centres its bounding box (the
    # button sticks out 0.03 m at +y); the joint axis is the object's +y
    X_WJ = h.joint.frame_on_child().CalcPoseInWorld(ctx)
    shift = np.array([0.0, -0.015, BODY[2] / 2])
    assert np.allclose(X_WJ.translation(), HINGE_O + shift, atol=1e-9)
    assert np.allclose(X_WJ.rotation().matrix() @ h.joint.revolute_axis(), [0, 1, 0], atol=1e-9)
    # default grasp point: the lid's bounding-box centre
    assert np.allclose(h.grasp_frame.CalcPoseInWorld(ctx).translation(),
                       [0.0, -0.015, BODY[2] + 0.01], atol=1e-9)
    # masses from the collision hulls at density 500 kg/m^3
    assert plant.GetBodyByName("link_0").default_mass() == pytest.approx(np.prod(BODY) * 500)
    # opening the lid swings it up about the back edge
    h.joint.set_angle(ctx, 1.5)
    assert h.grasp_frame.CalcPoseInWorld(ctx).translation()[2] > BODY[2] + 0.1
    # render labels: functional part 1, the rest 2
    inspector = sg.model_inspector()
    for body in h.bodies:
        want = FUNCTIONAL if body.name() == "link_1" else OBJECT
        for g in plant.GetVisualGeometriesForBody(body):
            label = inspector.GetPerceptionProperties(g).GetProperty("label", "id")
            assert int(label) == want, body.name()


@pytest.mark.parametrize("change, message", [
    ({"functional_joint": "joint_9"}, "joint_9"),
    ({"functional_joint": "joint_1"}, "fixed"),
    ({"q_goal": 3.0}, "q_goal"),
    ({"functional_links": ("link_7",)}, "link_7"),
    ({"grasp_link": "nope"}, "nope"),
    ({"functional_joint": "joint_2"}, "prismatic"),   # the box task drives a revolute joint
])
def test_partnet_asset_errors_name_the_value(tmp_path, change, message):
    asset = _partnet_asset(tmp_path)
    for key, value in change.items():
        setattr(asset, key, value)
    with pytest.raises(ValueError, match=message):
        register_urdf_instance(asset, out_dir=tmp_path / "drake")


def test_missing_mesh_and_bad_fields(tmp_path):
    asset = _partnet_asset(tmp_path)
    (tmp_path / "asset" / "textured_objs" / "original-3.stl").unlink()
    with pytest.raises(ValueError, match="original-3.stl"):
        register_urdf_instance(asset, out_dir=tmp_path / "drake")
    with pytest.raises(ValueError, match="scale"):
        UrdfAsset(family="box", urdf="x.urdf", name="a", functional_joint="j", scale=0.0)
    with pytest.raises(ValueError, match="chair"):
        register_urdf_instance(UrdfAsset(family="chair", urdf=asset.urdf, name="c",
                                         functional_joint="joint_0"))
    with pytest.raises(ValueError, match="box/urdf/999"):
        add_object(MultibodyPlant(0.0), "box/urdf/999")
    with pytest.raises(ValueError, match="index"):
        UrdfAsset(family="box", urdf="x.urdf", name="a", functional_joint="j", index=-1)


def test_scale_and_record_from_environment(tmp_path, monkeypatch):
    asset = _partnet_asset(tmp_path, name="pn_half", scale=0.5, index=7)
    record = tmp_path / "asset" / urdf_io.ASSET_FILE
    record.write_text(asset.to_json())
    assert load_asset(tmp_path / "asset") == asset
    # a process that never registered it (a spawned worker) finds it through the variable
    monkeypatch.setattr(urdf_instances, "_REGISTERED", {})
    monkeypatch.setattr(registry, "_SOURCES", {})
    monkeypatch.setenv(urdf_instances.ASSETS_ENV, str(record))
    monkeypatch.setenv(urdf_instances.CACHE_ENV, str(tmp_path / "cache"))
    assert urdf_instances.registered_urdf_instances("box") == ["box/urdf/007"]
    plant = MultibodyPlant(0.0)
    h = add_object(plant, "box/urdf/007")
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    X_WJ = h.joint.frame_on_child().CalcPoseInWorld(ctx)
    assert np.allclose(X_WJ.translation(), 0.5 * (HINGE_O + [0.0, -0.015, BODY[2] / 2]),
                       atol=1e-9)
    assert plant.GetBodyByName("link_0").default_mass() == pytest.approx(
        np.prod(BODY) * 0.125 * 500)
    assert list((tmp_path / "cache").iterdir())


def test_partnet_asset_env_episode(tmp_path):
    from dart_drake.envs import EnvConfig, make_env

    uid = register_urdf_instance(_partnet_asset(tmp_path, name="pn_env"),
                                 out_dir=tmp_path / "drake")
    with pytest.raises(ValueError, match=uid):
        EnvConfig(family="laptop", instances=[uid])
    env = make_env("box", instances=[uid], horizon=20)
    obs, info = env.reset(seed=0)
    assert info["instance_id"] == uid and not info["initial_robot_object_contact"]
    assert env.observation_space.contains(obs)
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(np.zeros(26, np.float32))
        assert np.isfinite(reward) and "failure" not in info
    assert info["progress"] == pytest.approx(0.0, abs=0.02) and not info["is_success"]
    # the camera sees the lid (functional class 0) and the rest of the box (class 1)
    assert {0.0, 1.0} <= set(np.unique(obs["point_cloud"][:512, 3]).tolist())
    p = env.privileged()
    assert p.obj.params.asset.name == "pn_env" and p.obj.joint.name() == "joint_0"
    p.obj.set_joint_position(p.plant_context, 0.98 * UPPER)
    assert p.task.progress(p.plant_context) == pytest.approx(0.98)
    assert p.task.is_success(p.plant_context)
    env.close()


def test_script_help_and_smoke():
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True,
                       text=True, check=True)
    for flag in ("INSTANCE_ID", "--out", "--check", "--test"):
        assert flag in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT), "--test", "laptop/seen/001",
                        "faucet/unseen/000"], capture_output=True, text=True, check=True)
    assert r.stdout.count("[ok:") == 2, r.stdout


def test_script_refuses_unknown_instance(capsys):
    spec = importlib.util.spec_from_file_location("export_urdf_script", SCRIPT)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    with pytest.raises(SystemExit) as e:
        script.main(["chair/seen/000", "--out", "x"])
    assert e.value.code != 0 and "chair" in capsys.readouterr().err


def test_continuous_joint_and_package_uris(tmp_path):
    asset = _partnet_asset(tmp_path, name="pn_cont")
    urdf = Path(asset.urdf)
    text = urdf.read_text().replace('type="revolute"', 'type="continuous"')
    urdf.write_text(text.replace('filename="textured_objs/', 'filename="package://pn/'))
    with pytest.raises(ValueError, match="continuous"):
        register_urdf_instance(asset, out_dir=tmp_path / "drake")
    with pytest.raises(ValueError, match="original-1.obj"):  # package 'pn' is nowhere
        register_urdf_instance(UrdfAsset(**{**asset.__dict__, "q_start": 0.0, "q_goal": 1.5}),
                               out_dir=tmp_path / "drake")
    asset = UrdfAsset(**{**asset.__dict__, "q_start": 0.0, "q_goal": 1.5,
                         "package_dirs": {"pn": str(urdf.parent / "textured_objs")}})
    uid = register_urdf_instance(asset, out_dir=tmp_path / "drake")
    plant = MultibodyPlant(0.0)
    h = add_object(plant, uid)
    plant.Finalize()
    assert (h.q_start, h.q_goal) == (0.0, 1.5)
    assert h.joint.position_upper_limits()[0] == np.inf

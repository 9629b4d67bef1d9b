"""Procedural articulated object families (toilet, laptop, faucet, bucket, trashcan,
box, dispenser), their seen/unseen instance splits and ``add_object``.

See docs/objects.md. Each family module has a params dataclass and
``build_<category>(params) -> str`` (SDFormat 1.9 text) and a ``FAMILY`` descriptor,
which the family's spec (``dart_drake/families/<family>.py``) registers; ``registry``
maps instance ids such as ``laptop/seen/007`` to parameters and adds them to a plant.
"""

from dart_drake.models.objects.box import BoxParams, build_box
from dart_drake.models.objects.bucket import BucketParams, build_bucket
from dart_drake.models.objects.dispenser import DispenserParams, build_dispenser
from dart_drake.models.objects.faucet import FaucetParams, build_faucet
from dart_drake.models.objects.laptop import LaptopParams, build_laptop
from dart_drake.models.objects.poses import nominal_pose, pose_noise, sample_object_pose
from dart_drake.models.objects.registry import (
    SPLITS,
    InstanceSource,
    ObjectHandle,
    add_object,
    categories,
    geometry_hash,
    instance_params,
    instance_sdf,
    list_instances,
    register_instance,
    split_counts,
)
from dart_drake.models.objects.toilet import ToiletParams, build_toilet
from dart_drake.models.objects.trashcan import TrashcanParams, build_trashcan

__all__ = [
    "BoxParams", "BucketParams", "DispenserParams", "FaucetParams", "LaptopParams",
    "ToiletParams", "TrashcanParams", "build_box", "build_bucket", "build_dispenser",
    "build_faucet", "build_laptop", "build_toilet", "build_trashcan", "categories",
    "split_counts", "SPLITS", "InstanceSource", "ObjectHandle", "add_object", "geometry_hash",
    "instance_params", "instance_sdf", "list_instances", "register_instance", "nominal_pose",
    "pose_noise", "sample_object_pose",
]

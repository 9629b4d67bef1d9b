"""The part-centred observation feature (dart_drake/rl/part_feature.py): its geometry
against hand-placed points, the encoder switch, and on a real Box frame the segmenter's
labels against the simulator's."""

from pathlib import Path

import numpy as np
import pytest
import torch
from pydrake.math import RollPitchYaw

from dart_drake.rl.encoder import DEFAULT_POINTNET, EncoderConfig, ObservationEncoder
from dart_drake.rl.part_feature import NEAR, PART_FEATURE_DIM, SCALE, part_features

ROOT = Path(__file__).resolve().parents[2]


def _proprio(p, R):
    prop = np.zeros((1, 46))
    prop[0, 30:33], prop[0, 33:36], prop[0, 36:39] = p, R[:, 0], R[:, 1]
    return prop


def test_feature_is_the_labelled_points_in_the_palm_frame():
    rng = np.random.default_rng(0)
    R = RollPitchYaw(0.4, -0.3, 1.1).ToRotationMatrix().matrix()
    p = np.array([0.6, -0.1, 0.4])
    # in the palm frame: 20 functional points around (0.1, 0, 0), 30 rest-of-object
    # points around (0, 0.3, 0), 10 hand points at the palm; then 5 imagined rows that
    # sit on the palm and would be nearest if they were counted
    func_P = np.array([0.1, 0.0, 0.0]) + rng.normal(scale=0.01, size=(20, 3))
    rest_P = np.array([0.0, 0.3, 0.0]) + rng.normal(scale=0.01, size=(30, 3))
    hand_P = rng.normal(scale=0.005, size=(10, 3))
    pts_P = np.concatenate([func_P, rest_P, hand_P, np.zeros((5, 3))])
    cls = np.array([0] * 20 + [1] * 30 + [2] * 10 + [1] * 5)
    xyz = (p + pts_P @ R.T)[None]
    f = part_features(xyz, cls[None], _proprio(p, R), num_camera_points=60)
    assert f.shape == (1, PART_FEATURE_DIM)
    assert f[0, 0] == pytest.approx(20 / 60)
    np.testing.assert_allclose(f[0, 1:4], SCALE * np.median(func_P, axis=0), atol=1e-9)
    obj = np.concatenate([func_P, rest_P])
    d = np.linalg.norm(obj, axis=1)
    np.testing.assert_allclose(f[0, 4:7], SCALE * obj[np.argsort(d)[:NEAR]].mean(0),
                               atol=1e-6)
    assert f[0, 7] == pytest.approx(SCALE * d.min(), abs=1e-6)
    # nothing labelled object: zeros; a cloud without functional points keeps 4:8
    assert not part_features(xyz, np.full((1, 65), 2), _proprio(p, R), 60).any()
    no_func = part_features(xyz, np.where(cls == 0, 1, cls)[None], _proprio(p, R), 60)
    assert not no_func[0, :4].any() and no_func[0, 7] > 0
    with pytest.raises(ValueError, match="classes"):
        part_features(xyz, cls[None, :10], _proprio(p, R), 60)


def test_encoder_switch_appends_the_feature_and_needs_a_frozen_segmenter():
    kw = dict(pointnet=str(ROOT / DEFAULT_POINTNET), vocab_size=40)
    enc, base = (ObservationEncoder(EncoderConfig(part_feature=True, **kw)),
                 ObservationEncoder(EncoderConfig(**kw)))
    assert enc.obs_dim == base.obs_dim + PART_FEATURE_DIM
    rng = np.random.default_rng(1)
    obs = {"point_cloud": rng.normal(scale=0.3, size=(3, 632, 4)).astype(np.float32),
           "proprioception": rng.normal(size=(3, 46)).astype(np.float32),
           "ltl_tokens": np.zeros((3, 8), np.int64),
           "mpo": rng.normal(size=(3, 3)).astype(np.float32)}
    st = enc.compact(obs)
    assert st["part"].shape == (3, PART_FEATURE_DIM) and st["part"].dtype == np.float32
    np.testing.assert_array_equal(st["pn_feat"], base.compact(obs)["pn_feat"])
    assert enc.stored_specs(8, 632)["part"] == ((PART_FEATURE_DIM,), np.dtype(np.float32))
    o = enc({k: torch.from_numpy(v) for k, v in st.items()})
    np.testing.assert_allclose(o[:, -PART_FEATURE_DIM:].detach().numpy(), st["part"])
    assert not any(p.requires_grad for p in enc.seg_head.parameters())
    for bad in ({"pointnet": "none"}, {"finetune_pointnet": True}):
        with pytest.raises(ValueError, match="part_feature needs a frozen"):
            EncoderConfig(part_feature=True, **{**kw, **bad})


def test_segmenter_labels_give_the_near_surface_of_a_real_box_frame():
    from dart_drake.envs.dart_env import DartEnv

    enc = ObservationEncoder(EncoderConfig(pointnet=str(ROOT / DEFAULT_POINTNET),
                                           vocab_size=40, part_feature=True))
    env = DartEnv(family="box", split="seen")
    try:
        obs, _ = env.reset(seed=0)
    finally:
        env.close()
    o = {k: np.asarray(v)[None] for k, v in obs.items()}
    pc = o["point_cloud"]
    truth = part_features(pc[..., :3], pc[..., 3].astype(int), o["proprioception"], 512)
    got = enc.compact(o)["part"]
    # the nearest object surface: within 1 cm (0.1 dm) of the simulator's labels' one
    np.testing.assert_allclose(got[0, 4:8], truth[0, 4:8], atol=0.1)

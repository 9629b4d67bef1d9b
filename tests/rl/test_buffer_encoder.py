"""Observation encoder (no class labels, LTL once per distinct formula, frozen vs
fine-tuned PointNet) and the replay buffer (compact storage, same-step autoreset o',
round trip, capacity estimate)."""

from pathlib import Path

import numpy as np
import pytest
import torch

from dart_drake.rl.buffer import ReplayBuffer, final_infos, next_observations
from dart_drake.rl.encoder import DEFAULT_POINTNET, EncoderConfig, ObservationEncoder

ROOT = Path(__file__).resolve().parents[2]
N_CAM, N_IMG, L = 512, 120, 32


def env_obs(rng, b):
    pc = rng.normal(scale=0.3, size=(b, N_CAM + N_IMG, 4)).astype(np.float32)
    pc[..., 3] = rng.integers(0, 4, (b, N_CAM + N_IMG))
    tokens = np.zeros((b, L), np.int64)
    tokens[:, :4] = [5, 9, 9, 12]
    tokens[::3, :2] = [7, 20]
    return {"point_cloud": pc, "proprioception": rng.normal(size=(b, 46)).astype(np.float32),
            "ltl_tokens": tokens, "mpo": rng.normal(size=(b, 3)).astype(np.float32)}


def encoder(**kw):
    return ObservationEncoder(EncoderConfig(pointnet=str(ROOT / DEFAULT_POINTNET),
                                            vocab_size=40, **kw))


def test_frozen_features_ignore_class_labels_and_are_compact():
    enc = encoder()
    rng = np.random.default_rng(0)
    obs = env_obs(rng, 6)
    st = enc.compact(obs)
    assert st["pn_feat"].dtype == np.float16 and st["pn_feat"].shape == (6, 256)
    assert st["ltl_tokens"].dtype == np.int16 and "xyz" not in st
    relabeled = {**obs, "point_cloud": obs["point_cloud"].copy()}
    relabeled["point_cloud"][..., 3] = 3 - relabeled["point_cloud"][..., 3]
    assert np.array_equal(enc.compact(relabeled)["pn_feat"], st["pn_feat"])
    moved = {**obs, "point_cloud": obs["point_cloud"].copy()}
    moved["point_cloud"][:, :, 0] += 0.1
    assert not np.array_equal(enc.compact(moved)["pn_feat"], st["pn_feat"])
    assert not any(p.requires_grad for p in enc.pointnet.parameters())
    # the checkpoint's weights are loaded (not a random init)
    ckpt = torch.load(ROOT / DEFAULT_POINTNET, weights_only=True)
    k = next(iter(ckpt["encoder"]))
    assert torch.equal(enc.pointnet.state_dict()[k], ckpt["encoder"][k])
    o = enc({k: torch.from_numpy(v) for k, v in st.items()})
    assert o.shape == (6, enc.obs_dim) == (6, 256 + 32 + 3 + 46)


def test_finetune_switch_stores_xyz_and_trains_pointnet():
    enc = encoder(finetune_pointnet=True)
    st = enc.compact(env_obs(np.random.default_rng(1), 4))
    assert "pn_feat" not in st and st["xyz"].dtype == np.float16
    assert st["xyz"].shape == (4, N_CAM + N_IMG, 3)
    enc({k: torch.from_numpy(v) for k, v in st.items()}).sum().backward()
    assert all(p.grad is not None for p in enc.pointnet.parameters())


def test_observed_flag_marks_camera_rows():
    enc = ObservationEncoder(EncoderConfig(pointnet="none", observed_flag=True,
                                           vocab_size=40))
    x = enc.pointnet_input(env_obs(np.random.default_rng(2), 2)["point_cloud"])
    assert x.shape[-1] == 4 and x[:, :N_CAM, 3].min() == 1 and x[:, N_CAM:, 3].max() == 0
    with pytest.raises(ValueError, match="observed_flag"):
        EncoderConfig(pointnet=DEFAULT_POINTNET, observed_flag=True, vocab_size=40)


def test_ltl_encoder_runs_once_per_distinct_formula():
    enc = encoder()
    seen = []
    enc.ltl.register_forward_hook(lambda m, i, o: seen.append(i[0].shape[0]))
    tokens = torch.from_numpy(env_obs(np.random.default_rng(3), 30)["ltl_tokens"])
    out = enc.encode_ltl(tokens)
    assert seen == [2]  # two distinct formulas in the batch of 30
    with torch.no_grad():
        ref = torch.cat([enc.ltl(tokens[i:i + 1]) for i in range(30)])
    assert torch.allclose(out, ref, atol=1e-5)
    zero = ObservationEncoder(EncoderConfig(pointnet="off", ltl="zero", vocab_size=40))
    assert torch.equal(zero.encode_ltl(tokens), torch.zeros(30, 32))


def test_time_input_off_zeroes_only_the_clock():
    rng = np.random.default_rng(4)
    obs = env_obs(rng, 6)
    on = ObservationEncoder(EncoderConfig(pointnet="off", vocab_size=40))
    off = ObservationEncoder(EncoderConfig(pointnet="off", vocab_size=40, time_input=False))
    off.load_state_dict(on.state_dict())
    stored = on.compact(obs)
    assert np.array_equal(off.compact(obs)["proprio"], stored["proprio"])  # rows keep t/H
    batch = {k: torch.from_numpy(v) for k, v in stored.items()}
    with torch.no_grad():
        a, b = on(batch), off(batch)
    assert torch.equal(a[:, :-1], b[:, :-1]) and torch.all(b[:, -1] == 0)
    assert torch.equal(a[:, -1], batch["proprio"][:, -1])


def test_next_observations_puts_the_final_obs_back():
    rng = np.random.default_rng(4)
    nxt = env_obs(rng, 3)
    final = env_obs(rng, 1)
    infos = {"final_obs": np.array([None, {k: v[0] for k, v in final.items()}, None],
                                   object), "_final_obs": np.array([False, True, False]),
             "final_info": {"is_success": np.array([False, True, False]),
                            "_is_success": np.array([False, True, False]),
                            "reward_terms": {"mpr": np.array([0.0, 0.5, 0.0]),
                                             "_mpr": np.array([False, True, False])}}}
    done = np.array([False, True, False])
    true = next_observations(nxt, infos, done)
    assert np.array_equal(true["point_cloud"][1], final["point_cloud"][0])
    assert np.array_equal(true["point_cloud"][0], nxt["point_cloud"][0])
    assert final_infos(infos, done) == [None, {"is_success": True,
                                               "reward_terms": {"mpr": 0.5}}, None]
    with pytest.raises(ValueError, match="final_obs"):
        next_observations(nxt, {}, done)


def test_buffer_round_trip_and_capacity_estimate():
    enc = encoder()
    rng = np.random.default_rng(5)
    specs = enc.stored_specs(L, N_CAM + N_IMG)
    # the default 1M-transition buffer of frozen features fits in 8 GiB
    assert ReplayBuffer.estimate_bytes(1_000_000, specs, 30) < 8 * 2**30
    with pytest.raises(ValueError, match="GiB"):
        ReplayBuffer(10_000_000, specs, 30)
    buf = ReplayBuffer(10, specs, 30)
    for step in range(3):  # 12 transitions into 10 slots: the ring wraps
        o, o2 = enc.compact(env_obs(rng, 4)), enc.compact(env_obs(rng, 4))
        idx = buf.add(o, rng.uniform(-1, 1, (4, 30)), np.full(4, step), o2,
                      np.array([True, False, False, False]))
    assert len(buf) == 10 and buf.pos == 2 and list(idx) == [8, 9, 0, 1]
    assert np.array_equal(buf.next_obs["pn_feat"][idx], o2["pn_feat"])
    assert buf.obs["pn_feat"].dtype == np.float16
    buf.write_actions(np.array([0, 1]), np.zeros((2, 30)))
    with pytest.raises(ValueError, match="\\[-1, 1\\]"):
        buf.write_actions(np.array([0]), np.full((1, 30), 2.0))
    other = ReplayBuffer(10, specs, 30)
    other.load_state_dict(buf.state_dict())
    a, b = buf.gather(np.arange(10)), other.gather(np.arange(10))
    for key in ("actions", "policy_actions", "rewards", "terminated"):
        assert np.array_equal(a[key], b[key]), key
    assert np.array_equal(a["obs"]["pn_feat"], b["obs"]["pn_feat"])
    assert np.array_equal(b["policy_actions"][:2], np.zeros((2, 30)))

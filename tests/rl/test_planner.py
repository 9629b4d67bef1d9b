"""The contact planner (dart_drake.rl.planner): the success-weighted CP loss, predicted
vs ground-truth object points on a real env frame, checkpoints, the env's MPO hook and
the DGT contacts an oracle episode records (FunctionalContacts' own tests:
tests/tasks/test_contacts.py)."""

from __future__ import annotations

import io
import pickle

import numpy as np
import pytest
import torch

from dart_drake.rl.mpo_provider import PlannerMpoProvider
from dart_drake.rl.planner import ContactPlanner
from dart_drake.rl.planner_config import PlannerConfig

LAPTOP = "laptop/seen/000"


@pytest.fixture(autouse=True)
def _single_thread_torch():
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


# ---- synthetic object: a plate (functional part, class 0) on a block (class 1) -------
X_GOOD = np.array([0.07, 0.05, 0.50])  # where the successful episodes touched
X_BAD = np.array([0.23, 0.15, 0.50])   # where the other instance's episodes touched


def plate_cloud(shift: np.ndarray, rng: np.random.Generator, n: int = 512):
    n_part = n // 2
    part = np.column_stack([rng.uniform(0, 0.3, n_part), rng.uniform(0, 0.2, n_part),
                            np.full(n_part, 0.5)])
    body = np.column_stack([rng.uniform(0, 0.3, n - n_part), rng.uniform(0, 0.2, n - n_part),
                            rng.uniform(0.3, 0.48, n - n_part)])
    xyz = np.concatenate([part, body]) + shift
    labels = np.concatenate([np.zeros(n_part), np.ones(n - n_part)])
    return xyz.astype(np.float32), labels


def episode(planner, rng, target):
    """(object cloud, contacts (M, 3)) of one episode with a random object shift."""
    shift = np.array([*rng.uniform(-0.05, 0.05, 2), 0.0])
    cloud = planner.object_cloud(*plate_cloud(shift, rng))
    contacts = target + shift + rng.normal(0, 0.005, (6, 3))
    return cloud, contacts


def small_config(**kw) -> PlannerConfig:
    base = dict(use_gt_labels=True, num_points=128, top_k=8, min_points=16, window=5,
                min_episodes=1, threshold=0.0, update_every=1, steps=40, batch_size=8,
                lr=3e-3, seed=0)
    return PlannerConfig(**{**base, **kw})


def _dist(planner, cloud, point):
    return float(np.linalg.norm(planner.mpo_of(cloud) - point))


def test_cp_loss_moves_the_mpo_to_successful_contacts_and_ignores_zero_success():
    rng = np.random.default_rng(0)
    with_bad, good_only = ContactPlanner(small_config()), ContactPlanner(small_config())
    good = [episode(with_bad, rng, X_GOOD) for _ in range(6)]
    bad = [episode(with_bad, rng, X_BAD) for _ in range(6)]
    for p in (with_bad, good_only):
        for cloud, contacts in good:
            p.record_episode(LAPTOP, cloud, contacts, True)
    # the other instance succeeded once at X_BAD, then failed its last `window` episodes:
    # sr = 0, its example stays stored but must carry no weight
    with_bad.record_episode("laptop/seen/001", bad[0][0], bad[0][1], True)
    for cloud, contacts in bad[1:]:
        with_bad.record_episode("laptop/seen/001", cloud, contacts, False)
    assert with_bad.success_rate("laptop/seen/001") == 0.0
    assert with_bad.success_rate(LAPTOP) == 1.0
    before = [_dist(with_bad, c, d.mean(0)) for c, d in good]
    m1, m2 = with_bad.maybe_update(), good_only.maybe_update()
    assert m1["planner/updated"] == m2["planner/updated"] == 1.0
    after = [_dist(with_bad, c, d.mean(0)) for c, d in good]
    # the top-K MPO (what the policy gets) now lies at the successful contacts
    assert np.mean(after) < 0.02 < 0.5 * np.mean(before), (before, after)
    assert m1["planner/mpo_error"] == pytest.approx(np.mean(after), rel=1e-6)
    # ... and the zero-success instance changed nothing: same weights, same loss
    assert m1["planner/cp_loss"] == m2["planner/cp_loss"]
    for a, b in zip(with_bad.net.parameters(), good_only.net.parameters(), strict=True):
        assert torch.equal(a, b)
    # a new cloud of the same kind (unseen shift) gets its MPO near X_GOOD as well
    cloud, contacts = episode(with_bad, rng, X_GOOD)
    assert _dist(with_bad, cloud, contacts.mean(0)) < 0.03


def test_success_weights_decide_between_conflicting_instances():
    # Two instances show the planner the same cloud and were touched at different places:
    # no MPO fits both. 003 has more successful examples (7 against 3), but most are old:
    # its success rate over the window is 0.25, 002's is 1. With the sr weights 002 weighs
    # 3 · 1 against 7 · 0.25, and the L2 (not squared) loss has its minimum at the heavier
    # target (the weighted median): 002's; counting examples alone would pick 003's.
    rng = np.random.default_rng(1)
    planner = ContactPlanner(small_config(window=4, steps=60, batch_size=16))
    cloud = planner.object_cloud(*plate_cloud(np.zeros(3), rng))

    def touch(target):
        return target + rng.normal(0, 0.005, (6, 3))

    for success in (True,) * 6 + (False, False, False, True):
        planner.record_episode("laptop/seen/003", cloud, touch(X_BAD), success)
    for _ in range(3):
        planner.record_episode("laptop/seen/002", cloud, touch(X_GOOD), True)
    assert planner.success_rate("laptop/seen/003") == 0.25
    assert planner.success_rate("laptop/seen/002") == 1.0
    assert planner.maybe_update()["planner/num_examples"] == 10
    mpo = planner.mpo_of(cloud)
    assert np.linalg.norm(mpo - X_GOOD) < 0.03, mpo
    assert np.linalg.norm(mpo - X_BAD) > 0.15, mpo


def test_maybe_update_waits_for_the_success_threshold():
    rng = np.random.default_rng(2)
    planner = ContactPlanner(small_config(threshold=0.5, window=4, min_episodes=4, steps=1))
    for success in (True, False, False):
        planner.record_episode(LAPTOP, *episode(planner, rng, X_GOOD), success)
    assert planner.maybe_update()["planner/updated"] == 0.0  # 3 < min_episodes
    planner.record_episode(LAPTOP, *episode(planner, rng, X_GOOD), False)
    m = planner.maybe_update()  # 4 episodes, rolling success 0.25 < 0.5
    assert m["planner/updated"] == 0.0 and m["planner/rolling_success"] == 0.25
    planner.record_episode(LAPTOP, *episode(planner, rng, X_GOOD), True)
    assert planner.maybe_update()["planner/updated"] == 0.0  # window: F F F T → 0.25
    planner.record_episode(LAPTOP, *episode(planner, rng, X_GOOD), True)
    m = planner.maybe_update()  # F F T T → 0.5
    assert m["planner/updated"] == 1.0 and planner.num_updates == 1


def test_state_dict_round_trip_gives_the_same_mpo_and_next_update():
    rng = np.random.default_rng(3)
    planner = ContactPlanner(small_config(steps=3))
    clouds = []
    for k in range(4):
        cloud, contacts = episode(planner, rng, X_GOOD)
        planner.record_episode(LAPTOP, cloud, contacts, k != 2)
        clouds.append(cloud)
    planner.update()
    buf = io.BytesIO()
    torch.save(planner.state_dict(), buf)
    buf.seek(0)
    restored = ContactPlanner.from_state_dict(torch.load(buf, weights_only=True))
    assert restored.success_rate(LAPTOP) == planner.success_rate(LAPTOP) == 0.75
    assert restored.num_updates == 1
    for c in clouds:
        np.testing.assert_array_equal(restored.mpo_of(c), planner.mpo_of(c))
        # the MPO is the mean of the top-K candidates of the affordance map
        s = planner.scores(c)
        assert s.shape == (128,) and 0 < s.min() and s.max() < 1
        top = np.argsort(-np.where(c.candidates, s, -np.inf))[:planner.config.top_k]
        np.testing.assert_allclose(planner.mpo_of(c), c.points[top].mean(0), atol=1e-6)
    m_a, m_b = planner.update(), restored.update()  # same sampler state, same optimizer
    assert m_a == m_b
    with pytest.raises(ValueError, match="part_flag"):
        ContactPlanner(small_config(part_flag=False)).load_state_dict(planner.state_dict())


@pytest.mark.parametrize("field, value", [
    ("top_k", 0), ("top_k", 300), ("num_points", -5), ("window", 2.5), ("threshold", 1.5),
    ("lr", 0.0), ("temperature", float("nan")), ("candidates", "handle"),
    ("min_points", 3), ("device", "tpu"), ("steps", True), ("dgt_frame", "lid"),
    ("cp_loss", "l2"), ("backbone", "msg")])
def test_bad_config_values_raise_naming_the_value(field, value):
    with pytest.raises(ValueError, match=field) as err:
        PlannerConfig(**{field: value})
    assert repr(value) in str(err.value)


def test_remark_applies_the_planners_candidates_rule_to_a_stored_cloud():
    from dart_drake.rl.planner import ObjectCloud

    part = np.zeros(128, bool)
    part[:20] = True
    cloud = ObjectCloud(np.zeros((128, 3), np.float32), part, part.copy())
    assert ContactPlanner(small_config(candidates="object")).remark(cloud).candidates.all()
    np.testing.assert_array_equal(ContactPlanner(small_config()).remark(cloud).candidates,
                                  part)
    few = part & (np.arange(128) < 4)  # fewer functional points than top_k: all points
    assert ContactPlanner(small_config()).remark(
        ObjectCloud(cloud.points, few, few)).candidates.all()
    assert ContactPlanner(small_config()).remark(None) is None


def test_config_loads_from_yaml():
    from pydrake.common.yaml import yaml_load_typed

    cfg = yaml_load_typed(schema=PlannerConfig, data="top_k: 12\nuse_gt_labels: true\n",
                          defaults=PlannerConfig())
    assert cfg.top_k == 12 and cfg.use_gt_labels and cfg.window == PlannerConfig().window
    with pytest.raises(FileNotFoundError, match="nowhere.pt"):
        ContactPlanner(PlannerConfig(segmenter="/nowhere.pt")).classes(np.zeros((8, 3)))


def test_mpo_provider_plans_once_per_episode_and_pickles():
    rng = np.random.default_rng(4)
    planner = ContactPlanner(small_config())
    provider = planner.mpo_provider(num_camera_points=512)
    imagined = np.zeros((120, 4), np.float32)
    imagined[:, 3] = 2

    def obs(shift):
        xyz, labels = plate_cloud(np.asarray(shift), rng)
        return {"point_cloud": np.concatenate([np.column_stack([xyz, labels]), imagined])}

    reset_info = {"instance_id": LAPTOP, "episode_seed": 7}
    o0 = obs([0, 0, 0])
    first = provider(o0, reset_info)
    np.testing.assert_allclose(first, planner.mpo_of(planner.object_cloud_from_observation(o0)))
    for step in (1, 2, 3):  # the object moves: the MPO of the episode stays
        out = provider(obs([0.2, 0, 0]), {**reset_info, "step": step})
        np.testing.assert_array_equal(out, first)
    assert provider.num_plans == 1
    second = provider(obs([0.2, 0, 0]), {"instance_id": LAPTOP, "episode_seed": 8})
    assert provider.num_plans == 2 and second[0] > first[0] + 0.1
    clone = pickle.loads(pickle.dumps(provider))
    assert isinstance(clone, PlannerMpoProvider) and clone.num_plans == 0
    o = obs([0, 0.1, 0])
    np.testing.assert_array_equal(clone(o, reset_info), provider(o, reset_info))
    with pytest.raises(ValueError, match="point_cloud"):
        provider({"point_cloud": np.zeros((100, 4), np.float32)}, reset_info)


# ---- the real environment ---------------------------------------------------------------
def distance_to_functional(env, points_W: np.ndarray) -> list[float]:
    """|signed distance| of each point to the nearest functional-part collision geometry."""
    view = env.privileged()
    plant = view.plant
    query = plant.get_geometry_query_input_port().Eval(view.plant_context)
    inspector = query.inspector()
    functional = {b.index() for b in view.obj.functional_bodies}
    out = []
    for p in points_W:
        d = [abs(r.distance) for r in query.ComputeSignedDistanceToPoint(p, 0.05)
             if plant.GetBodyFromFrameId(inspector.GetFrameId(r.id_G)).index() in functional]
        out.append(min(d) if d else np.inf)
    return out


@pytest.fixture(scope="module")
def laptop_env():
    from dart_drake.envs import DartEnv

    env = DartEnv(family="laptop", instances=[LAPTOP])
    yield env
    env.close()


def test_mpo_from_predicted_and_gt_labels_lies_on_the_functional_part(laptop_env):
    planners = {gt: ContactPlanner(PlannerConfig(use_gt_labels=gt)) for gt in (False, True)}
    n = laptop_env.config.num_points
    for seed in (0, 1, 2):  # three object poses
        obs, _ = laptop_env.reset(seed=seed)
        cam = obs["point_cloud"][:n]
        truth = np.rint(cam[:, 3]).astype(int)
        part = cam[truth == 0, :3]
        assert len(part) >= 30, "the camera must see the laptop's screen"
        for gt, planner in planners.items():
            cloud = planner.object_cloud_from_observation(obs, n)
            assert cloud is not None and cloud.part.sum() >= planner.config.top_k
            mpo = planner.mpo_of(cloud)
            nearest = np.linalg.norm(part - mpo, axis=1).min()
            assert nearest < 0.03, (seed, gt, mpo, nearest)
        # the segmenter's functional points agree with the simulator's labels
        pred = planners[False].classes(cam[:, :3])
        assert np.mean((pred == 0) == (truth == 0)) > 0.8


def test_env_provider_keeps_the_first_frame_mpo_for_the_episode(laptop_env):
    planner = ContactPlanner(PlannerConfig())
    provider = planner.mpo_provider(laptop_env.config.num_points)
    laptop_env.set_mpo_provider(provider)
    try:
        obs, _ = laptop_env.reset(seed=1)
        mpo0 = obs["mpo"].copy()
        cloud = planner.object_cloud_from_observation(obs, laptop_env.config.num_points)
        np.testing.assert_allclose(mpo0, planner.mpo_of(cloud), atol=1e-6)
        action = np.zeros(laptop_env.action_space.shape)
        for _ in range(3):
            obs, *_ = laptop_env.step(action)
            np.testing.assert_array_equal(obs["mpo"], mpo0)
        assert provider.num_plans == 1
        # new weights pushed mid-episode: this episode keeps its MPO, the next one replans
        other = ContactPlanner(PlannerConfig(seed=5))
        fresh = other.mpo_provider(laptop_env.config.num_points)
        laptop_env.set_mpo_provider(fresh)
        obs, *_ = laptop_env.step(action)
        np.testing.assert_array_equal(obs["mpo"], mpo0)
        assert fresh.num_plans == 0
        obs, _ = laptop_env.reset(seed=1)
        cloud = other.object_cloud_from_observation(obs, laptop_env.config.num_points)
        np.testing.assert_allclose(obs["mpo"], other.mpo_of(cloud), atol=1e-6)
        assert fresh.num_plans == 1 and not np.allclose(obs["mpo"], mpo0)
    finally:
        laptop_env.set_mpo_provider(None)


def test_oracle_episode_records_hand_contacts_on_the_functional_part(laptop_env):
    from pydrake.math import RigidTransform, RollPitchYaw

    from dart_drake.envs.diagram import env_scenario
    from dart_drake.oracle import run_env_episode
    from dart_drake.tasks.contacts import FunctionalContacts, dgt_point

    X_WBase = env_scenario(laptop_env.config, LAPTOP).robot_base.GetDeterministicValue()
    X_WB2 = RigidTransform(RollPitchYaw(0.3, -0.2, 1.0), [0.5, -0.2, 0.1])
    state: dict = {}
    per_step: list[np.ndarray] = []
    agree: list[bool] = []
    gaps: list[float] = []
    part_sum: list[np.ndarray] = []

    def first_frame(obs, info):  # the env's MPO hook sees the reset observation
        if "step" not in info:
            state["first_obs"] = obs
        return None

    def on_step(env, oracle, info):
        view = env.privileged()
        if "contacts" not in state:
            state["contacts"] = FunctionalContacts(view.task, X_WBase)
            state["moved"] = FunctionalContacts(view.task, X_WB2)
            state["palm"] = FunctionalContacts(view.task, X_WBase, bodies="palm")
        ctx = view.plant_context
        pts = state["contacts"].points(ctx)
        # the same contacts expressed in a rotated and shifted base frame
        moved = state["moved"].points(ctx)
        np.testing.assert_allclose(X_WB2.multiply(moved.T).T.reshape(-1, 3), pts, atol=1e-12)
        for p in state["palm"].points(ctx):  # the palm's contacts are among the hand's
            assert np.linalg.norm(pts - p, axis=1).min() < 1e-12
        summary = view.task.contact_summary(ctx)
        touching = bool(summary.fingers_on_functional) or summary.palm_on_functional
        agree.append(touching == (len(pts) > 0))
        # the env's step info carries the same contacts (count and sum, base frame)
        assert info["functional_contact_count"] == len(pts)
        np.testing.assert_allclose(info["functional_contact_sum_B"], pts.sum(axis=0),
                                   atol=1e-12)
        np.testing.assert_array_equal(env.unwrapped.functional_contacts(), pts)
        part_sum.append(np.asarray(info["functional_contact_sum_B0"], float))
        per_step.append(pts)
        gaps.extend(distance_to_functional(env, pts))

    laptop_env.set_mpo_provider(first_frame)
    try:
        result = run_env_episode(laptop_env, LAPTOP, 0, on_step=on_step)
    finally:
        laptop_env.set_mpo_provider(None)
    assert result.success, result.to_dict()
    assert all(agree)  # the same contacts as the task's own summary
    steps_in_contact = sum(len(p) > 0 for p in per_step)
    assert steps_in_contact >= 10, steps_in_contact
    # every recorded position lies on the functional part's surface (base = world here:
    # the robot base pose of the env is the identity)
    assert X_WBase.IsExactlyIdentity()
    assert len(gaps) == sum(len(p) for p in per_step) and max(gaps) < 0.005, max(gaps)
    allpts = np.concatenate(per_step)
    dgt = dgt_point(per_step)
    np.testing.assert_allclose(dgt, allpts.mean(0))
    # the part-frame DGT (the contacts moved with the screen back to its first-frame
    # pose) lies on the screen as the first frame's camera saw it; the world-frame one,
    # the mean over the opening arc, need not
    cam = state["first_obs"]["point_cloud"][: laptop_env.config.num_points]
    screen = cam[cam[:, 3] == 0, :3]
    dgt_part = np.sum(part_sum, axis=0) / len(allpts)
    assert np.linalg.norm(screen - dgt_part, axis=1).min() < 0.02
    planner = ContactPlanner(PlannerConfig(use_gt_labels=True))
    cloud = planner.object_cloud_from_observation(state["first_obs"],
                                                  laptop_env.config.num_points)
    err = planner.record_episode(LAPTOP, cloud, allpts, result.success)
    assert err is not None and planner.success_rate(LAPTOP) == 1.0
    assert planner.maybe_update()["planner/num_examples"] == 1.0


def test_provider_travels_to_a_rollout_worker():
    from dart_drake.envs import env_id, make_rollout_workers

    planner = ContactPlanner(PlannerConfig())
    envs = make_rollout_workers(1, "local", env_id("laptop"), {"instances": [LAPTOP]})
    try:
        envs.call("set_mpo_provider", planner.mpo_provider(512))
        obs, _ = envs.reset(seed=3)
        first = {k: v[0] for k, v in obs.items()}
        expected = planner.mpo_of(planner.object_cloud_from_observation(first, 512))
        np.testing.assert_allclose(first["mpo"], expected, atol=1e-6)
        obs, *_ = envs.step(np.zeros((1, envs.single_action_space.shape[0])))
        np.testing.assert_array_equal(obs["mpo"][0], first["mpo"])
    finally:
        envs.close()


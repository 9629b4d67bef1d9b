"""Labeled camera point clouds for PointNet pretraining, captured from the RL environment.

The frames come from the very observation pipeline the learners see
(``gymnasium.make("dart_drake/<Family>-v0")``: station + CommandSystem +
PointCloudSystem with the family's camera pose and crop box): a frame is the first
``num_points`` rows of ``obs["point_cloud"]`` — the camera points, xyz in the robot
base frame and the class id 0..3 (functional part, rest of the object, hand, arm) —
without the imagined finger rows, as DexArt pretrains on the observed cloud.

An episode (:func:`capture_episode`):

1. ``env.reset(seed=s, options={"instance_id": ...})`` — the env draws the object pose
   (``sample_object_pose``) and the point-cloud episode seed from ``s``;
2. the object's functional joint is set to ``q ~ U[q_start, q_goal]`` (at rest) in the
   env's plant context and, with probability ``lock_joint_prob``, locked there for the
   episode (``Joint::Lock``); otherwise it is free (passive: gravity and contact move it);
3. ``steps`` control steps of :class:`ExplorationPolicy`; the cloud is saved at steps
   ``first_frame, first_frame + frame_every, ...``. Episodes do not stop on the env's
   ``terminated`` (a random success) — only on a solver failure (``info["failure"]``).

:class:`ExplorationPolicy` mixes smooth random actions with a privileged approach
term so that the hand visits the functional part and shows up in the view: palm
linear velocity ``w · gain · (p* − palm) + (1 − w) · n_lin`` with ``p*`` the handle
frame's origin (re-read every step: it moves with the part) plus a per-episode offset
in a ball of ``target_radius`` lifted by ``U[lift]``, ``w ~ U[approach_weight]`` per
episode; palm angular velocity ``n_ang``; hand joint targets ``u0 + n_hand`` with a
per-episode posture ``u0 ~ U[-1, 1]^20``. Every ``n`` is an Ornstein–Uhlenbeck
process (mean reversion ``noise_theta`` per step, stationary std as configured), so
actions are smooth in time. All randomness comes from ``default_rng`` seeded by
:func:`episode_seed` (base seed, instance id, episode index): an episode is the same
whatever else is captured, in whatever order.

Crash isolation: :func:`capture_in_worker` runs one episode on an env kept in a module
global, meant to be called in a worker process (``scripts/make_pretrain_data.py`` uses a
one-process ``ProcessPoolExecutor`` and restarts it after a segfault, as Drake 1.51
produced in ``CalcGeometryContactData`` with a locked joint and World contact geometry,
drake #24773, before the env's floor workaround).

No torch here (Drake-facing); ``scripts/make_pretrain_data.py`` writes the shards with
:mod:`dart_drake.nn.pretrain_data`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from dart_drake.models.objects.registry import instance_seed, parse_instance_id
from dart_drake.systems.command import ACTION_SIZE, MAX_LINEAR

NUM_CLASSES = 4


@dataclass
class CaptureConfig:
    """How one episode is run and sampled (see the module docstring).

    steps: control steps per episode (≤ the env's horizon, 250).
    first_frame / frame_every: the cloud is saved after control step
      ``first_frame + k * frame_every`` (1-based) while ≤ ``steps``.
    approach_weight: range of the per-episode weight w of the approach term.
    approach_gain: desired palm speed per metre of error [1/s] (saturates at 0.5 m/s).
    target_radius: radius [m] of the ball the per-episode target offset is drawn from.
    target_lift: range [m] of the extra height of the target above the handle.
    noise_theta: OU mean reversion per control step (0 < θ ≤ 1; smaller = smoother).
    linear_noise / angular_noise / hand_noise: stationary std of the OU noise of the
      normalised palm linear twist, angular twist and hand targets.
    randomize_joint: draw the functional joint angle at reset.
    lock_joint_prob: probability that the functional joint is locked at that angle for
      the whole episode (otherwise it is free: a toilet lid falls shut within ~0.4 s,
      so without locking few frames would show open parts).
    """

    steps: int = 40
    first_frame: int = 5
    frame_every: int = 5
    approach_weight: tuple[float, float] = (0.4, 1.0)
    approach_gain: float = 3.0
    target_radius: float = 0.15
    target_lift: tuple[float, float] = (0.0, 0.15)
    noise_theta: float = 0.15
    linear_noise: float = 0.5
    angular_noise: float = 0.4
    hand_noise: float = 0.3
    randomize_joint: bool = True
    lock_joint_prob: float = 0.5

    def __post_init__(self) -> None:
        for name in ("steps", "first_frame", "frame_every"):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        if self.first_frame > self.steps:
            raise ValueError(f"first_frame ({self.first_frame}) must be <= steps "
                             f"({self.steps})")
        for name in ("approach_weight", "target_lift"):
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise ValueError(f"{name} must be (low, high) with low <= high, got "
                                 f"{getattr(self, name)!r}")
        lo, hi = self.approach_weight
        if lo < 0 or hi > 1:
            raise ValueError(f"approach_weight must lie in [0, 1], got {self.approach_weight!r}")
        if not 0 < self.noise_theta <= 1:
            raise ValueError(f"noise_theta must be in (0, 1], got {self.noise_theta!r}")
        if not 0.0 <= self.lock_joint_prob <= 1.0:
            raise ValueError(f"lock_joint_prob must be in [0, 1], got {self.lock_joint_prob!r}")
        for name in ("approach_gain", "target_radius", "linear_noise", "angular_noise",
                     "hand_noise"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")

    @property
    def frames_per_episode(self) -> int:
        return len(self.frame_steps())

    def frame_steps(self) -> list[int]:
        return list(range(self.first_frame, self.steps + 1, self.frame_every))

    def to_dict(self) -> dict:
        return asdict(self)


def episode_seed(base_seed: int, instance_id: str, episode: int) -> int:
    """Seed of one episode, independent of what else is captured (31 bits, for gym)."""
    parse_instance_id(instance_id)
    ss = np.random.SeedSequence([int(base_seed), instance_seed(instance_id) % (2**63),
                                 int(episode)])
    return int(ss.generate_state(1, np.uint32)[0] >> 1)


class _OU:
    """Ornstein–Uhlenbeck noise with stationary std ``std`` (starts at a stationary draw)."""

    def __init__(self, rng: np.random.Generator, size: int, theta: float, std: float) -> None:
        self.rng, self.theta, self.std = rng, theta, std
        self.step_std = std * np.sqrt(1.0 - (1.0 - theta) ** 2)
        self.x = rng.normal(0.0, std, size)

    def __call__(self) -> np.ndarray:
        self.x = (1.0 - self.theta) * self.x + self.rng.normal(0.0, self.step_std,
                                                                self.x.shape)
        return self.x


class ExplorationPolicy:
    """Smooth random actions plus a privileged approach term (module docstring).

    A plain controller outside the diagram: ``act(palm_xyz, handle_xyz) -> (26,)``.
    """

    def __init__(self, rng: np.random.Generator, config: CaptureConfig) -> None:
        c = self.config = config
        self.weight = float(rng.uniform(*c.approach_weight))
        d = rng.normal(size=3)
        self.offset = (d / np.linalg.norm(d)) * c.target_radius * rng.uniform() ** (1 / 3)
        self.offset[2] += rng.uniform(*c.target_lift)
        self.posture = rng.uniform(-1.0, 1.0, ACTION_SIZE - 6)
        self._lin = _OU(rng, 3, c.noise_theta, c.linear_noise)
        self._ang = _OU(rng, 3, c.noise_theta, c.angular_noise)
        self._hand = _OU(rng, ACTION_SIZE - 6, c.noise_theta, c.hand_noise)

    def target(self, handle_xyz: np.ndarray) -> np.ndarray:
        return np.asarray(handle_xyz, float) + self.offset

    def act(self, palm_xyz: np.ndarray, handle_xyz: np.ndarray) -> np.ndarray:
        err = self.target(handle_xyz) - np.asarray(palm_xyz, float)
        approach = self.config.approach_gain * err / MAX_LINEAR
        norm = float(np.linalg.norm(approach))
        if norm > 1.0:
            approach /= norm
        lin = self.weight * approach + (1.0 - self.weight) * self._lin()
        a = np.concatenate([lin, self._ang(), self.posture + self._hand()])
        return np.clip(a, -1.0, 1.0)


@dataclass
class EpisodeFrames:
    """The frames of one episode: points (F, P, 3) float32, labels (F, P) int8."""

    instance_id: str
    seed: int
    points: np.ndarray
    labels: np.ndarray
    joint_q0: float
    joint_locked: bool = False
    failure: str | None = None

    @property
    def num_frames(self) -> int:
        return len(self.points)

    def class_counts(self) -> np.ndarray:
        """(F, 4) number of points of each class per frame."""
        return np.stack([np.bincount(lab, minlength=NUM_CLASSES) for lab in
                         self.labels.astype(np.int64)]) if len(self.labels) else \
            np.zeros((0, NUM_CLASSES), np.int64)


def _frame(obs: dict, num_points: int) -> tuple[np.ndarray, np.ndarray] | None:
    cloud = np.asarray(obs["point_cloud"])[:num_points]
    cls = cloud[:, 3]
    if np.any(cls < 0):  # the no-valid-point case (every row class -1)
        return None
    return cloud[:, :3].astype(np.float32), cls.astype(np.int8)


def capture_episode(env, instance_id: str, seed: int, config: CaptureConfig) -> EpisodeFrames:
    """Run one episode on ``env`` (a ``DartEnv`` or a gymnasium wrapper of one)."""
    base = env.unwrapped
    num_points = base.config.num_points
    rng = np.random.default_rng([int(seed), 1])
    obs, _ = env.reset(seed=int(seed), options={"instance_id": instance_id})
    view = base.privileged()
    task, plant_ctx = view.task, view.plant_context
    q0 = task.obj.joint_position(plant_ctx)
    if config.randomize_joint:
        lo, hi = sorted((task.q_start, task.q_goal))
        q0 = float(rng.uniform(lo, hi))
        task.obj.set_joint_position(plant_ctx, q0, 0.0)
    locked = bool(rng.uniform() < config.lock_joint_prob)
    if locked:
        task.joint.Lock(plant_ctx)
    else:
        task.joint.Unlock(plant_ctx)
    policy = ExplorationPolicy(rng, config)
    wanted = set(config.frame_steps())
    pts, labs, failure = [], [], None
    for step in range(1, config.steps + 1):
        plant_ctx = base.privileged().plant_context
        a = policy.act(task.palm_position(plant_ctx), task.handle_position(plant_ctx))
        obs, _, _, _, info = env.step(a.astype(np.float32))
        if "failure" in info:
            failure = str(info["failure"])
            break
        if step in wanted:
            frame = _frame(obs, num_points)
            if frame is not None:
                pts.append(frame[0])
                labs.append(frame[1])
    shape = (0, num_points)
    return EpisodeFrames(
        instance_id=instance_id, seed=int(seed),
        points=np.stack(pts) if pts else np.zeros((*shape, 3), np.float32),
        labels=np.stack(labs) if labs else np.zeros(shape, np.int8),
        joint_q0=q0, joint_locked=locked, failure=failure)


_WORKER_ENV: dict = {}


def capture_in_worker(family: str, env_split: str, instance_id: str, seed: int,
                      config: CaptureConfig) -> EpisodeFrames:
    """:func:`capture_episode` on ``gymnasium.make("dart_drake/<Family>-v0",
    split=env_split)``, kept in a module global between calls (one env alive at a time)."""
    import gymnasium

    from dart_drake.envs import env_id

    key = (family, env_split)
    if key not in _WORKER_ENV:
        for k in list(_WORKER_ENV):
            _WORKER_ENV.pop(k).close()
        _WORKER_ENV[key] = gymnasium.make(env_id(family), split=env_split,
                                          max_cached_diagrams=1)
    return capture_episode(_WORKER_ENV[key], instance_id, seed, config)


@dataclass(frozen=True)
class PlannedEpisode:
    split: str  # train / val / test
    family: str
    instance_id: str
    episode: int


def plan_episodes(instances: dict[str, list[str]], seen_episodes: int, unseen_episodes: int,
                  val_fraction: float) -> list[PlannedEpisode]:
    """Every episode to capture, instance-major (one env diagram per instance at a time).

    ``instances``: ``{"seen": [...], "unseen": [...]}`` instance ids. Seen instances give
    train and val: of each instance's ``seen_episodes`` episodes the last
    ``round(val_fraction · seen_episodes)`` go to val (split by episodes, so no val frame
    shares an episode with a train frame). Unseen instances give test.
    """
    if not 0.0 <= val_fraction < 1.0:
        raise ValueError(f"val_fraction must be in [0, 1), got {val_fraction!r}")
    if seen_episodes < 0 or unseen_episodes < 0:
        raise ValueError(f"episode counts must be >= 0, got {seen_episodes}, {unseen_episodes}")
    n_val = int(round(val_fraction * seen_episodes))
    plan = []
    for iid in instances.get("seen", []):
        family = parse_instance_id(iid)[0]
        for e in range(seen_episodes):
            split = "val" if e >= seen_episodes - n_val else "train"
            plan.append(PlannedEpisode(split, family, iid, e))
    for iid in instances.get("unseen", []):
        family = parse_instance_id(iid)[0]
        plan.extend(PlannedEpisode("test", family, iid, e) for e in range(unseen_episodes))
    return plan


__all__ = ["CaptureConfig", "EpisodeFrames", "ExplorationPolicy", "PlannedEpisode",
           "capture_episode", "capture_in_worker", "episode_seed", "plan_episodes"]

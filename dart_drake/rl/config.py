"""Learner configuration dataclasses (YAML via ``pydrake.common.yaml.yaml_load_typed``;
no postponed annotations here: ``yaml_load_typed`` needs real types)."""

from dataclasses import dataclass, field
from pathlib import Path

from dart_drake.envs.config import EnvConfig
from dart_drake.rl.bootstrap_config import (  # noqa: F401 (re-exported)
    BC_LR_SCHEDULES,
    CRITIC_WARM_STARTS,
    EXPERTS,
    BootstrapConfig,
)
from dart_drake.rl.planner_config import PlannerConfig

PLANNERS = ("none", "affordance")
DEFAULT_TRAIN_CONFIG = Path(__file__).resolve().parents[2] / "configs" / "dart" / "laptop.yaml"
LTL_MODES = ("transformer", "zero")
DEFAULT_POINTNET = "results/pretrain/segmentation/best.pt"


@dataclass
class EncoderConfig:
    """Fields:
      pointnet: checkpoint path of the pretrained PointNet, ``none`` (random, trainable:
        the No-Pretrain baseline) or ``off`` (no point cloud: tasks without one).
      pointnet_size: size of a ``none`` PointNet (a checkpoint brings its own).
      finetune_pointnet: train the PointNet with the RL losses (stores xyz, not features).
      observed_flag: add the observed(1)/imagined(0) column to the PointNet input (needs
        ``pointnet: none``: the segmentation checkpoint takes xyz only).
      num_camera_points: rows of ``point_cloud`` that come from the camera (the rest are
        imagined finger points); EnvConfig.num_points.
      ltl: ``transformer`` or ``zero``.
      ltl_d_model, ltl_nhead, ltl_layers, ltl_ff, ltl_out: the Transformer's sizes.
      vocab_size: LTL vocabulary size; 0 = ``len(ltl_vocabulary())`` of the env, filled
        in by the training loop before the encoder is built.
      proprio_dim: length of ``proprioception``.
      time_input: feed t/H (the last ``proprioception`` entry) to the networks; false
        zeroes it in the encoder (stored rows keep it), so that a cloned policy cannot key
        its phase changes on the clock instead of on the state (docs/rl.md).
      use_mpo: include o_MP (3) in ǒ.
      part_feature: append the part-centred feature (8; dart_drake/rl/part_feature.py):
        the object points the segmentation checkpoint's head labels, relative to the
        palm. Needs a segmentation checkpoint, frozen.
      seed: initialisation seed of the trainable parts.
    """

    pointnet: str = DEFAULT_POINTNET
    pointnet_size: str = "small"
    finetune_pointnet: bool = False
    observed_flag: bool = False
    num_camera_points: int = 512
    ltl: str = "transformer"
    ltl_d_model: int = 64
    ltl_nhead: int = 4
    ltl_layers: int = 2
    ltl_ff: int = 128
    ltl_out: int = 32
    vocab_size: int = 0
    proprio_dim: int = 46
    time_input: bool = True
    use_mpo: bool = True
    part_feature: bool = False
    seed: int = 0

    def __post_init__(self) -> None:
        if self.ltl not in LTL_MODES:
            raise ValueError(f"ltl must be one of {list(LTL_MODES)}, got {self.ltl!r}")
        if isinstance(self.vocab_size, bool) or not isinstance(self.vocab_size, int) or (
                self.vocab_size != 0 and self.vocab_size < 3):
            raise ValueError(f"vocab_size must be 0 (filled in from the env) or an int >= 3, "
                             f"got {self.vocab_size!r}")
        for name in ("num_camera_points", "ltl_d_model", "ltl_nhead", "ltl_layers", "ltl_ff",
                     "ltl_out", "proprio_dim"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a positive int, got {v!r}")
        pn = str(self.pointnet).lower()
        if self.observed_flag and pn != "none":
            raise ValueError("observed_flag needs pointnet: none (the pretrained checkpoint "
                             f"takes xyz only), got pointnet={self.pointnet!r}")
        if self.finetune_pointnet and pn == "off":
            raise ValueError("finetune_pointnet needs a PointNet, got pointnet: off")
        if self.part_feature and (pn in ("off", "none") or self.finetune_pointnet):
            raise ValueError("part_feature needs a frozen segmentation checkpoint, got "
                             f"pointnet={self.pointnet!r}, finetune_pointnet="
                             f"{self.finetune_pointnet}")

    @property
    def has_pointnet(self) -> bool:
        return str(self.pointnet).lower() != "off"

    @property
    def trains_pointnet(self) -> bool:
        """True when the PointNet gets RL gradients (fine-tuned, or random init)."""
        return self.has_pointnet and (self.finetune_pointnet
                                      or str(self.pointnet).lower() == "none")


@dataclass
class DartConfig:
    """DART's learner hyper-parameters (paper Sec. III-E; DIPO's values unless noted).

    Fields:
      hidden, layers: width/depth of the noise estimator and of each critic (Mish MLPs).
      diffusion_steps: K. 5: docs/nn.md measures 2.8 ms per action at K = 5 on this CPU
        and a 22 ms batch-256 sample (the TD target samples one per update); QSM uses 5.
      variance: reverse-step noise scale. ``beta`` (√β): the least biased at K = 5 in
        docs/nn.md's two-Gaussian measurement (mode weight 0.682 vs true 0.70; ``paper``
        0.622).
      schedule: β schedule (``vp``: Diffusion-QL's VP-SDE discretisation).
      actor_lr, critic_lr, encoder_lr: Adam learning rates (DIPO 3e-4 / 3e-4).
      gamma, tau: discount, Polyak factor of the target critic (DIPO 0.99 / 0.005).
      action_lr: β of Eq. 11, Adam on the batch's actions (DIPO 0.03).
      action_steps: gradient steps of action improvement per update (DIPO 20).
      action_grad_ratio: the actions' gradient-norm clip is ratio · act_dim (DIPO 0.1).
      grad_clip: gradient-norm clip of every network (DIPO 2.0).
      explore_sigma, deploy_sigma: σ of the reverse chain (paper: 1 / 0).
      prediction: what the actor's network predicts: ``"epsilon"`` (the paper's ε) or
        ``"sample"`` (the clean action; ``nn/actor.py``), same chain and sampling.
      critic_encoder_grad: whether the critic's TD loss also trains the shared encoder
        (the LTL encoder, and PointNet when fine-tuned). True: the paper's joint training.
        False: the encoder learns from the denoising loss only (``dart_bootstrap``: keeps
        the features that behaviour cloning fitted; docs/rl.md).
      action_horizon: H, the actions the actor predicts per sample: the current control
        step's and the next H − 1 (action chunking, as Diffusion Policy does; behaviour
        cloning only: its labels are the demo episode's next H actions, the last one
        repeated past the episode's end). 1: one action, the paper's.
      action_exec: how many of a chunk's actions an episode executes before the actor
        samples again (1 ≤ action_exec ≤ action_horizon; ``rl/evaluation.seeded_actor``,
        ``systems/policy_system.PolicySystem``). 1: re-plan every control step.
      temporal_decay: None (off), or k ≥ 0 for temporal ensembling of chunks (as ACT
        does; needs action_exec 1): every step samples a chunk and executes the mean of
        the actions the last H chunks hold for that step, weight exp(−k·i), i = 0 for the
        oldest chunk (``rl/evaluation.temporal_mean``).
      seed: seed of the learner's torch generator (noise of updates and exploration).
    """

    hidden: int = 256
    layers: int = 3
    diffusion_steps: int = 5
    variance: str = "beta"
    schedule: str = "vp"
    prediction: str = "epsilon"
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    encoder_lr: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    action_lr: float = 0.03
    action_steps: int = 20
    action_grad_ratio: float = 0.1
    grad_clip: float = 2.0
    explore_sigma: float = 1.0
    deploy_sigma: float = 0.0
    critic_encoder_grad: bool = True
    action_horizon: int = 1
    action_exec: int = 1
    temporal_decay: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.critic_encoder_grad, bool):
            raise ValueError(f"critic_encoder_grad must be true or false, got "
                             f"{self.critic_encoder_grad!r}")
        for name in ("hidden", "layers", "diffusion_steps", "action_horizon", "action_exec"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a positive int, got {v!r}")
        if isinstance(self.action_steps, bool) or not isinstance(self.action_steps, int) \
                or self.action_steps < 0:
            raise ValueError(f"action_steps must be an int >= 0, got {self.action_steps!r}")
        for name in ("actor_lr", "critic_lr", "encoder_lr", "action_lr", "action_grad_ratio",
                     "grad_clip"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if not 0.0 <= self.gamma < 1.0:
            raise ValueError(f"gamma must be in [0, 1), got {self.gamma!r}")
        if not 0.0 < self.tau <= 1.0:
            raise ValueError(f"tau must be in (0, 1], got {self.tau!r}")
        for name in ("explore_sigma", "deploy_sigma"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.prediction not in ("epsilon", "sample"):
            raise ValueError(f"prediction must be 'epsilon' or 'sample', got "
                             f"{self.prediction!r}")
        if self.action_exec > self.action_horizon:
            raise ValueError(f"action_exec ({self.action_exec}) must be <= action_horizon "
                             f"({self.action_horizon}): a chunk holds action_horizon actions")
        k = self.temporal_decay
        if k is not None and not (not isinstance(k, bool) and isinstance(k, (int, float))
                                  and 0 <= k < float("inf") and self.action_horizon > 1
                                  and self.action_exec == 1):
            raise ValueError(f"temporal_decay must be None or a finite number >= 0 with "
                             f"action_horizon > 1 and action_exec 1, got {k!r}"
                             f" (action_horizon {self.action_horizon}, action_exec "
                             f"{self.action_exec})")


@dataclass
class TrainConfig:
    """One training run (Algorithm 1). YAML: ``load_train_config``.

    Fields:
      env: the environment of every worker (training split; evaluation swaps the split).
      encoder, dart: the learner (``encoder.vocab_size`` 0 = the env's vocabulary).
      planner: ``none`` (no MPO: the env's o_MP is zeros and r_MPR off) or ``affordance``
        (the contact planner of ``dart_drake.rl.planner``: its first-frame MPO through the
        workers' MPO hook, trained on the episodes' contacts, ``rl/planner_loop.py``).
      contact_planner: the planner's settings (used with ``planner: affordance``).
      env_steps: total environment steps over all workers (0 with ``bootstrap.enabled``:
        the bootstrap phases only, e.g. for a DAgger round's policy).
      workers, backend: rollout workers (``make_rollout_workers``).
      warmup_steps: uniform random actions before the policy acts; updates start then.
      utd: updates per environment step (update-to-data ratio).
      batch_size: replay batch per update.
      buffer_capacity, buffer_max_gib: replay size and its memory cap (checked at start).
      eval_every: env steps between evaluations (0 = only at the end).
      eval_episodes_per_instance, eval_max_instances: evaluation size per split (seen and
        unseen, σ = 0, seeds from ``eval_seed``, disjoint from training's).
      eval_seed: first evaluation episode seed.
      checkpoint_every: env steps between checkpoints (also on SIGINT/SIGTERM and at end).
      save_buffer: put the replay buffer in the checkpoints (large).
      log_every: env steps between metric rows.
      seed: training seed (workers get seed + i, the learner's generator dart.seed).
      device: ``cpu`` or ``cuda``.
      torch_threads: intra-op threads of the learner (1: the workers need the cores).
      bootstrap: oracle-bootstrapped DART (``BootstrapConfig``; off by default).
      reason: free text: why these utd / batch / action_steps (from benchmarks/learner.py).
    """

    env: EnvConfig = field(default_factory=EnvConfig)
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    dart: DartConfig = field(default_factory=DartConfig)
    planner: str = "none"
    contact_planner: PlannerConfig = field(default_factory=PlannerConfig)
    env_steps: int = 1_000_000
    workers: int = 2
    backend: str = "local"
    warmup_steps: int = 10_000
    utd: float = 0.25
    batch_size: int = 256
    buffer_capacity: int = 1_000_000
    buffer_max_gib: float = 8.0
    eval_every: int = 100_000
    eval_episodes_per_instance: int = 2
    eval_max_instances: int = 0
    eval_seed: int = 1_000_000_000
    checkpoint_every: int = 50_000
    save_buffer: bool = False
    log_every: int = 2_000
    seed: int = 0
    device: str = "cpu"
    torch_threads: int = 1
    bootstrap: BootstrapConfig = field(default_factory=BootstrapConfig)
    reason: str = ""

    def __post_init__(self) -> None:
        for name, cls in (("env", EnvConfig), ("encoder", EncoderConfig),
                          ("dart", DartConfig), ("contact_planner", PlannerConfig),
                          ("bootstrap", BootstrapConfig)):
            if isinstance(getattr(self, name), dict):
                setattr(self, name, cls(**getattr(self, name)))
        if self.planner not in PLANNERS:
            raise ValueError(f"planner must be one of {list(PLANNERS)}, got {self.planner!r}")
        if self.backend not in ("local", "ray"):
            raise ValueError(f"backend must be 'local' or 'ray', got {self.backend!r}")
        if self.device not in ("cpu", "cuda"):
            raise ValueError(f"device must be 'cpu' or 'cuda', got {self.device!r}")
        if self.env_steps == 0 and self.bootstrap.enabled:
            pass  # dart_bootstrap's phases only (BC, critic, planner): no online step
        elif isinstance(self.env_steps, bool) or not isinstance(self.env_steps, int) \
                or self.env_steps < 1:
            raise ValueError(f"env_steps must be a positive int (0 only with bootstrap."
                             f"enabled: the bootstrap phases alone), got {self.env_steps!r}")
        if self.dart.action_horizon > 1 and not (self.env_steps == 0
                                                 and self.bootstrap.enabled):
            raise ValueError(f"dart.action_horizon {self.dart.action_horizon} (action chunks) "
                             "is for behaviour cloning only: it needs bootstrap.enabled and "
                             f"env_steps 0 (train.py --steps 0), got env_steps "
                             f"{self.env_steps!r}")
        for name in ("workers", "batch_size", "buffer_capacity", "torch_threads",
                     "eval_episodes_per_instance", "checkpoint_every", "log_every"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a positive int, got {v!r}")
        for name in ("warmup_steps", "eval_every", "eval_max_instances", "eval_seed"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} must be an int >= 0, got {v!r}")
        if not self.utd > 0:
            raise ValueError(f"utd must be > 0, got {self.utd!r}")
        if not self.buffer_max_gib > 0:
            raise ValueError(f"buffer_max_gib must be > 0, got {self.buffer_max_gib!r}")


def load_train_config(filename: str | None = None, data: str | None = None) -> TrainConfig:
    """A TrainConfig from YAML (``yaml_load_typed``: unknown keys are errors)."""
    from pydrake.common.yaml import yaml_load_typed

    config = yaml_load_typed(schema=TrainConfig, filename=filename, data=data,
                             defaults=TrainConfig())
    config.__post_init__()
    return config


def smoke_overrides(config: TrainConfig) -> None:
    """``--test``: every stage of the loop on a budget of seconds (1 worker, 24 steps)."""
    config.env_steps, config.workers, config.warmup_steps = 24, 1, 8
    config.batch_size, config.buffer_capacity, config.utd = 8, 1000, 0.5
    config.eval_every, config.eval_episodes_per_instance, config.eval_max_instances = 16, 1, 1
    config.checkpoint_every, config.log_every = 8, 8
    config.env.horizon = 6
    config.dart.action_steps = 2
    b = config.bootstrap
    b.bc_updates, b.critic_updates = min(b.bc_updates, 4), min(b.critic_updates, 4)
    b.planner_rounds, b.bc_batch_size, b.log_every = min(b.planner_rounds, 1), 8, 2
    # a critic-only start, if any, takes one of the run's few updates, not all of them
    b.critic_only_updates = min(b.critic_only_updates, 1)

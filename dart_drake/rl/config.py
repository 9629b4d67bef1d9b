"""Learner configuration dataclasses (YAML via ``pydrake.common.yaml.yaml_load_typed``;
no postponed annotations here: ``yaml_load_typed`` needs real types)."""

from dataclasses import dataclass

PLANNERS = ("none", "affordance")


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
      seed: seed of the learner's torch generator (noise of updates and exploration).
    """

    hidden: int = 256
    layers: int = 3
    diffusion_steps: int = 5
    variance: str = "beta"
    schedule: str = "vp"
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
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("hidden", "layers", "diffusion_steps"):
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

"""The ``dart_bootstrap`` part of the learner's configuration: :class:`BootstrapConfig`
(``TrainConfig.bootstrap``; ``rl/bootstrap.py`` runs it). Re-exported by
``dart_drake.rl.config``; no postponed annotations (``yaml_load_typed`` needs real
types)."""

from dataclasses import dataclass, field
from pathlib import Path

CRITIC_WARM_STARTS = ("mc", "none")
#: BootstrapConfig.bc_lr_schedule's choices (rl/bootstrap.bc_lr_factor).
BC_LR_SCHEDULES = ("constant", "cosine")
#: The experts that label demos: the phase-machine oracle and the state-feedback one.
EXPERTS = ("oracle", "feedback")


@dataclass
class BootstrapConfig:
    """Oracle-bootstrapped DART (``dart_bootstrap``; ``rl/bootstrap.py``, docs/rl.md).
    Off by default: the paper-faithful DART learns without demonstrations.

    Fields:
      enabled: run the bootstrap phases before Algorithm 1 and mix the demos into its
        batches. Every result of such a run used privileged (oracle) demonstrations.
      demos: the directory ``scripts/collect_demos.py`` wrote (manifest.json + shards).
      dagger: more such directories, DAgger rounds (``collect_demos.py --policy``), whose
        rows join the demos (rl/bootstrap.py).
      demo_episodes_per_instance, demo_action_noise, demo_expert: ``collect_demos.py``'s
        defaults for this config (``--episodes-per-instance``, ``--action-noise``,
        ``--expert``: ``oracle``, the phase-machine oracle, or ``feedback``, the
        state-feedback expert of ``dart_drake/oracle/feedback.py``).
      dagger_expert: the expert whose labels the ``dagger`` directories may carry besides
        ``demo_expert`` ("" = ``demo_expert`` only). ``feedback`` with the oracle's demos:
        the same stroke control law, its phase re-derived from the state, labels the
        policy's own states (the phase machine's labels there follow its own timers).
      bc_updates, bc_batch_size: behaviour cloning: denoising-loss (Eq. 10) steps of the
        actor and the LTL encoder on the demos' actions.
      bc_ema: decay of an exponential moving average of the BC weights (actor and
        trainable encoder; 0 = off, the last iterate). With it the BC ends on the
        average (what ``bc_policy.pt``, the critic warm start and the online phase
        use; warm-up ``min(bc_ema, (1 + k) / (10 + k))`` at update k), and the last
        iterate is kept as ``checkpoints/bc_policy_raw.pt``.
      bc_lr_schedule: the BC learning rate over its updates: ``constant`` (the
        optimizers' rates) or ``cosine`` (those times 0.5 · (1 + cos(π k / bc_updates)) at
        update k, annealed towards 0; the online phase gets the constant rates back).
      bc_obs_noise: input noise during BC: each BC batch's float stored-form features
        (PointNet feature, o_MP, proprioception, part feature) get Gaussian noise of
        this many times each feature's std over the demo rows (0 = off). Its own random
        stream: the batches and the diffusion noise stay those of the run without it.
      critic_warm_start: ``mc``: regress both critics on the demos' discounted
        Monte-Carlo returns (rl/bootstrap.py says why not TD); ``none``.
      critic_updates: steps of the critic warm start.
      planner_rounds: ``ContactPlanner.update`` calls (``contact_planner.steps`` Adam
        steps each) on the demos' DGT with sr = 1 (with ``planner: affordance``).
      demo_share: fraction of every online batch drawn from the demos.
      improve_demo_actions: False (default): action improvement never rewrites the
        oracle's actions (the denoiser keeps fitting them); True treats them as online
        data (improved in the batch, still not written back to the demo set).
      critic_only_updates: the first N online updates step only the critics (TD on the
        mixed batches, ǒ detached); the actor, the encoder and the buffer's actions stay
        as BC left them, so action improvement starts on a critic that has seen online
        data (0: DART's updates from the first).
      eval_after_bc: evaluate (seen and unseen, the config's eval settings) right after
        the bootstrap phases, before any online step: what BC alone achieves.
      log_every: bootstrap updates between ``bootstrap/...`` metric rows.
    With ``enabled`` the policy (not uniform noise) acts during ``warmup_steps``, which
    then only delays the first online update.
    """

    enabled: bool = False
    demos: str = ""
    dagger: list[str] = field(default_factory=list)
    demo_episodes_per_instance: int = 10
    demo_action_noise: float = 0.0
    demo_expert: str = "oracle"
    dagger_expert: str = ""
    bc_updates: int = 2000
    bc_batch_size: int = 256
    bc_ema: float = 0.0
    bc_lr_schedule: str = "constant"
    bc_obs_noise: float = 0.0
    critic_warm_start: str = "mc"
    critic_updates: int = 500
    planner_rounds: int = 5
    demo_share: float = 0.25
    improve_demo_actions: bool = False
    critic_only_updates: int = 0
    eval_after_bc: bool = True
    log_every: int = 100

    def __post_init__(self) -> None:
        if self.enabled and not self.demos:
            raise ValueError("bootstrap.enabled needs bootstrap.demos (a collect_demos.py "
                             "output directory)")
        if self.demo_expert not in EXPERTS:
            raise ValueError(f"bootstrap.demo_expert must be one of {list(EXPERTS)}, got "
                             f"{self.demo_expert!r}")
        if self.dagger_expert not in ("", *EXPERTS):
            raise ValueError(f"bootstrap.dagger_expert must be '' or one of {list(EXPERTS)}, "
                             f"got {self.dagger_expert!r}")
        for d in self.dagger:
            if not isinstance(d, str) or not d:
                raise ValueError(f"bootstrap.dagger entries must be directories, got {d!r}")
        dirs = [str(Path(d).resolve()) for d in (self.demos, *self.dagger) if d]
        twice = sorted({d for d in dirs if dirs.count(d) > 1})
        if twice:  # e.g. train.py --dagger DIR with DIR already in the config
            raise ValueError(f"bootstrap.demos and bootstrap.dagger name {twice} more than "
                             "once: its rows would enter BC twice")
        for name in ("bc_updates", "critic_updates", "planner_rounds", "critic_only_updates"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"bootstrap.{name} must be an int >= 0, got {v!r}")
        if isinstance(self.bc_ema, bool) or not 0.0 <= self.bc_ema < 1.0:
            raise ValueError(f"bootstrap.bc_ema must be in [0, 1), got {self.bc_ema!r}")
        if self.bc_lr_schedule not in BC_LR_SCHEDULES:
            raise ValueError(f"bootstrap.bc_lr_schedule must be one of {list(BC_LR_SCHEDULES)}"
                             f", got {self.bc_lr_schedule!r}")
        if isinstance(self.bc_obs_noise, bool) or not 0.0 <= self.bc_obs_noise < 10.0:
            raise ValueError(f"bootstrap.bc_obs_noise must be in [0, 10) (a multiple of each "
                             f"feature's std), got {self.bc_obs_noise!r}")
        if not self.demo_action_noise >= 0:
            raise ValueError(f"bootstrap.demo_action_noise must be >= 0, got "
                             f"{self.demo_action_noise!r}")
        for name in ("bc_batch_size", "log_every", "demo_episodes_per_instance"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"bootstrap.{name} must be a positive int, got {v!r}")
        if self.critic_warm_start not in CRITIC_WARM_STARTS:
            raise ValueError(f"bootstrap.critic_warm_start must be one of "
                             f"{list(CRITIC_WARM_STARTS)}, got {self.critic_warm_start!r}")
        if not 0.0 <= self.demo_share < 1.0:
            raise ValueError(f"bootstrap.demo_share must be in [0, 1), got "
                             f"{self.demo_share!r}")

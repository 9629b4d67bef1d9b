"""The environment's configuration dataclass (validated in ``__post_init__``, loadable
from YAML with :func:`load_env_config`; no postponed annotations here, as
``yaml_load_typed`` needs real types)."""


from dataclasses import dataclass, field

from dart_drake.ltl import INSTRUCTION_SETS
from dart_drake.models.objects.registry import SPLITS, categories, parse_instance_id
from dart_drake.systems.command import SafetyConfig
from dart_drake.systems.imagined_fingers import shadow_hand_point_count
from dart_drake.systems.point_cloud import AugmentationConfig
from dart_drake.systems.rewards import RewardConfig

SUCCESS_MODES = ("auto", "task", "ltl")
#: Token budget of the progressed formula (every formula reachable by progression from
#: the committed instruction sets has at most 19 tokens; tests/envs checks it).
LTL_MAX_LEN = 32


@dataclass
class EnvConfig:
    """Everything one environment instance needs.

    Fields:
      family: object family (``toilet``, ``laptop``, ...).
      split: ``seen`` or ``unseen``: the instances an episode is drawn from.
      instruction_set: ``full``, ``heterogeneous`` or ``complex`` (dart_drake.ltl.tasks).
      instances: explicit instance ids (overrides ``split``); empty = the split's list.
      instructions: explicit formula texts (overrides ``instruction_set``); empty = the set.
      horizon: control steps before truncation (DexArt: 250).
      randomize_pose: draw the object pose with ``sample_object_pose`` at every reset;
        False = the family's nominal pose.
      num_points: camera points in the cloud (DexArt: 512).
      points_per_finger_link: imagined points per finger link (15 links).
      camera_size: square image size of the depth/label camera (DexArt: 64).
      augmentation: DexArt's depth-noise and camera-pose augmentation of the cloud.
      success: ``task`` = the task's success predicate ends the episode as a success;
        ``ltl`` = the instruction being satisfied does; ``auto`` = ``ltl`` for the
        ``complex`` set (its formulas go on after the object's success: release,
        retreat) and ``task`` otherwise. The episode also terminates whenever the
        instruction is violated or satisfied.
      reward: optional reward terms (r_MPR, TL-MDP ±r_φ).
      safety: the command interface's safety filter.
      max_cached_diagrams: how many per-instance diagrams one env keeps (LRU).
      ltl_max_len: length of the ``ltl_tokens`` observation.
      perception: build the point cloud, imagined fingers and observation; False for
        privileged tools only (the oracle's fast backend): reset/step then return an
        empty observation dict, everything else (physics, reward, LTL, info) unchanged.
    """

    family: str = "laptop"
    split: str = "seen"
    instruction_set: str = "full"
    instances: list[str] = field(default_factory=list)
    instructions: list[str] = field(default_factory=list)
    horizon: int = 250
    randomize_pose: bool = True
    num_points: int = 512
    points_per_finger_link: int = 8
    camera_size: int = 64
    augmentation: AugmentationConfig = field(default_factory=AugmentationConfig)
    success: str = "auto"
    reward: RewardConfig = field(default_factory=RewardConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    max_cached_diagrams: int = 8
    ltl_max_len: int = LTL_MAX_LEN
    perception: bool = True

    def __post_init__(self) -> None:
        if self.family not in categories():
            raise ValueError(f"family must be one of {list(categories())}, got {self.family!r}")
        if self.split not in SPLITS:
            raise ValueError(f"split must be one of {list(SPLITS)}, got {self.split!r}")
        if self.instruction_set not in INSTRUCTION_SETS:
            raise ValueError(f"instruction_set must be one of {list(INSTRUCTION_SETS)}, "
                             f"got {self.instruction_set!r}")
        for iid in self.instances:
            if parse_instance_id(iid)[0] != self.family:
                raise ValueError(f"instances: {iid!r} is not a {self.family} instance")
        for name in ("horizon", "num_points", "points_per_finger_link", "camera_size",
                     "max_cached_diagrams", "ltl_max_len"):
            value = getattr(self, name)
            if isinstance(value, bool) or int(value) != value or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if not isinstance(self.perception, bool):
            raise ValueError(f"perception must be a bool, got {self.perception!r}")
        if self.success not in SUCCESS_MODES:
            raise ValueError(f"success must be one of {list(SUCCESS_MODES)}, got "
                             f"{self.success!r}")
        if isinstance(self.reward, dict):
            self.reward = RewardConfig(**self.reward)
        if isinstance(self.safety, dict):
            self.safety = SafetyConfig(**self.safety)
        if isinstance(self.augmentation, dict):
            self.augmentation = AugmentationConfig(**self.augmentation)

    @property
    def num_imagined_points(self) -> int:
        """Rows of the imagined finger points in the cloud (15 finger links)."""
        return shadow_hand_point_count(self.points_per_finger_link)

    @property
    def success_mode(self) -> str:
        if self.success != "auto":
            return self.success
        return "ltl" if self.instruction_set == "complex" else "task"

    def instance_ids(self) -> list[str]:
        from dart_drake.models.objects.registry import list_instances

        return list(self.instances) or list_instances(self.family, self.split)

    def instruction_texts(self) -> list[str]:
        from dart_drake.ltl import instruction_set

        return list(self.instructions) or instruction_set(self.family, self.instruction_set)


def load_env_config(filename: str | None = None, data: str | None = None,
                    child_name: str | None = None) -> EnvConfig:
    """An EnvConfig from YAML (``pydrake.common.yaml.yaml_load_typed``: unknown keys are
    errors, omitted keys keep their defaults), validated."""
    from pydrake.common.yaml import yaml_load_typed

    config = yaml_load_typed(schema=EnvConfig, filename=filename, data=data,
                             child_name=child_name, defaults=EnvConfig())
    config.__post_init__()
    return config

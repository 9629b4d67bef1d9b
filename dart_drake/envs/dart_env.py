"""``DartEnv``: the Gymnasium environment over one Drake diagram per object instance.

``step(action)`` advances the diagram's Simulator by one control period (0.04 s). See
docs/tasks.md for the spaces, reward terms and success criteria.

Episode protocol:

* ``reset(seed, options)`` draws, from ``self.np_random`` (seeded by ``seed``), the
  instance (uniform over the split), the object pose (``sample_object_pose``), the
  instruction (uniform over the instruction set) and the point-cloud episode seed, in
  that order. ``options`` may fix any of them: ``instance_id``, ``object_pose`` (a
  RigidTransform), ``instruction`` (formula text), ``episode_seed``.
* ``terminated`` when the episode succeeds (``EnvConfig.success_mode``: the task's
  predicate or the satisfied instruction) or the instruction is satisfied or violated,
  **or a Drake solver failure** (a RuntimeError from ``AdvanceTo``, or a non-finite
  plant state): then ``info["failure"]`` holds the message, the observation is the last
  valid one, the reward 0, and ``step`` refuses to continue until ``reset``. A failure is
  never reported as truncation.
* ``truncated`` at ``horizon`` control steps (DexArt: 250) when not terminated.
* Non-finite actions raise ``ValueError`` before anything is stepped (they are bugs of
  the caller, not commands to filter); finite actions outside [−1, 1] are clipped.

Instances: the object geometry is part of the plant, so each instance has its own
diagram, built lazily on first use (~0.3–0.6 s) and kept in an LRU cache of
``max_cached_diagrams`` entries; the object pose is plant state (a locked planar base
joint, ``systems/settable_pose.py``), so a reset never rebuilds.

Privileged tools (the scripted oracle, probes, data capture) read and write the episode's
simulation through :meth:`DartEnv.privileged` (``dart_drake.envs.privileged``).
``EnvConfig(perception=False)`` builds the diagram without the point cloud and
observation (empty observation dicts): the oracle's fast backend.

Step info ``functional_contact_count`` (int) and ``functional_contact_sum_B`` (3,) float64:
how many end-effector (palm + fingers) contacts touch the object's functional part after
the step and the sum of their positions in the robot base frame
(``dart_drake.tasks.contacts``; the (M, 3) positions themselves: ``privileged`` tools or
:meth:`DartEnv.functional_contacts`). Fixed shapes, so gymnasium's vector envs batch them;
an episode's DGT for the contact planner is Σ sum / Σ count over its steps.
``functional_contact_sum_B0`` (3,): the sum of the same contacts moved with the part back
to its pose at the episode's first frame (``FunctionalContacts.points_on_part``), the
DGT of ``PlannerConfig(dgt_frame="part")``.

In-diagram policy (evaluation): ``DartEnv(..., policy_factory=f)`` builds every instance's
diagram with the LeafSystem ``f()`` connected ``observations -> policy -> actions``
(``build_env_diagram``'s ``policy``; ``systems/policy_system.PolicySystem``). ``reset``
is the same code (its option ``policy_seed`` sets the policy's episode seed, default the
drawn ``episode_seed``); :meth:`DartEnv.step_policy` advances one control step with the
diagram's own actions and returns what ``step`` returns, the action in ``info["action"]``.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import fields

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from pydrake.geometry import Meshcat

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.diagram import EnvDiagram, build_env_diagram, ltl_vocabulary
from dart_drake.envs.privileged import Privileged
from dart_drake.ltl import FALSE, TRUE, parse
from dart_drake.models.objects.poses import nominal_pose, sample_object_pose
from dart_drake.systems.command import ACTION_SIZE, CONTROL_PERIOD
from dart_drake.systems.ltl_systems import LtlEvent
from dart_drake.systems.observation import PROPRIOCEPTION_SIZE

MpoProvider = Callable[[dict, dict], "np.ndarray | None"]
XYZ_BOUND = 5.0
#: Bounds of the proprioception entries (observation.py's layout): joint angles, palm
#: position, orientation columns, palm velocities, t/H. Generous physical bounds, not
#: clipped: a state outside them is a simulation failure.
PROPRIOCEPTION_BOUND = np.concatenate([
    np.full(30, 4 * np.pi), np.full(3, XYZ_BOUND), np.ones(6), np.full(3, 20.0),
    np.full(3, 100.0), [1.0]]).astype(np.float32)
assert PROPRIOCEPTION_BOUND.shape == (PROPRIOCEPTION_SIZE,)


class DartEnv(gym.Env):
    """UR10e + Shadow Hand on one family of articulated objects (see module docstring).

    ``DartEnv(family="laptop", split="seen", instruction_set="full", **EnvConfig fields)``
    or ``DartEnv(config=EnvConfig(...))``; ``mpo_provider`` as in :meth:`set_mpo_provider`
    (a picklable callable travels to vectorised workers); ``meshcat`` shows the
    episodes in Meshcat. Privileged users (the scripted oracle, tests) read the
    simulation through :meth:`privileged`; ``instance_id`` names the episode's instance.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": int(round(1 / CONTROL_PERIOD))}

    def __init__(self, config: EnvConfig | None = None, render_mode: str | None = None,
                 mpo_provider: MpoProvider | None = None, meshcat: Meshcat | None = None,
                 policy_factory: Callable[[], object] | None = None, **kwargs) -> None:
        if config is None:
            config = EnvConfig(**kwargs)
        elif kwargs:
            names = {f.name for f in fields(EnvConfig)}
            config = EnvConfig(**{**{n: getattr(config, n) for n in names}, **kwargs})
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = config
        self.render_mode = render_mode
        self._instances = config.instance_ids()
        self._instructions = config.instruction_texts()
        for text in self._instructions:
            ltl_vocabulary().encode_formula(parse(text), config.ltl_max_len)  # raises if long
        self._cache: OrderedDict[str, EnvDiagram] = OrderedDict()
        self._mpo_provider: MpoProvider | None = mpo_provider
        self.current: EnvDiagram | None = None
        self._meshcat = meshcat
        self._policy_factory = policy_factory
        self._needs_reset = True
        self._X_WF0: dict = {}  # functional bodies' poses at the episode's first frame
        self._last_obs: dict | None = None
        self._episode: dict = {}
        n_cloud = config.num_points + config.num_imagined_points
        lo = np.tile(np.array([-XYZ_BOUND, -XYZ_BOUND, -XYZ_BOUND, -1.0], np.float32),
                     (n_cloud, 1))
        hi = np.tile(np.array([XYZ_BOUND, XYZ_BOUND, XYZ_BOUND, 3.0], np.float32), (n_cloud, 1))
        self.action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE,), np.float32)
        self.observation_space = spaces.Dict({
            "point_cloud": spaces.Box(lo, hi, dtype=np.float32),
            "proprioception": spaces.Box(-PROPRIOCEPTION_BOUND, PROPRIOCEPTION_BOUND,
                                         dtype=np.float32),
            "ltl_tokens": spaces.MultiDiscrete(np.full(config.ltl_max_len,
                                                       len(ltl_vocabulary())), dtype=np.int64),
            "mpo": spaces.Box(-XYZ_BOUND, XYZ_BOUND, (3,), np.float32),
        })

    # ---- diagrams ------------------------------------------------------------------
    def diagram_for(self, instance_id: str) -> EnvDiagram:
        """The (cached) diagram of ``instance_id``; builds it on a miss (LRU eviction)."""
        if instance_id in self._cache:
            self._cache.move_to_end(instance_id)
            return self._cache[instance_id]
        policy = None if self._policy_factory is None else self._policy_factory()
        env_diagram = build_env_diagram(self.config, instance_id, self._meshcat, policy)
        self._cache[instance_id] = env_diagram
        while len(self._cache) > self.config.max_cached_diagrams:
            self._cache.popitem(last=False)
        return env_diagram

    @property
    def cached_instances(self) -> list[str]:
        return list(self._cache)

    @property
    def plant_context(self):
        return None if self.current is None else self.current.plant_context()

    def privileged(self) -> Privileged:
        """The simulation state of the current episode (``dart_drake.envs.privileged``);
        RuntimeError before the first reset."""
        if self.current is None:
            raise RuntimeError("DartEnv.privileged() needs an episode: call reset() first")
        return self.current.privileged()

    @property
    def instance_id(self) -> str | None:
        return None if self.current is None else self.current.instance_id

    def robot_object_penetration(self) -> bool:
        """True when a robot body penetrates an object body now (geometric query)."""
        ed = self.current
        sg = ed.station.scene_graph
        query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(
            ed.simulator.get_context()))
        plant, inspector = ed.plant, query.inspector()
        robot = set(plant.GetBodyIndices(ed.station.robot.arm)) | set(
            plant.GetBodyIndices(ed.station.robot.hand_instance))
        obj = set(plant.GetBodyIndices(ed.station.obj.model_instance))
        for pair in query.ComputePointPairPenetration():
            a = plant.GetBodyFromFrameId(inspector.GetFrameId(pair.id_A)).index()
            b = plant.GetBodyFromFrameId(inspector.GetFrameId(pair.id_B)).index()
            if (a in robot and b in obj) or (b in robot and a in obj):
                return True
        return False

    def set_mpo_provider(self, provider: MpoProvider | None) -> None:
        """Attach the contact planner: ``provider(obs, info) -> xyz | None`` is called
        after every reset and step with the new observation (its ``mpo`` still the old
        one); its point (robot base frame) becomes ``obs["mpo"]`` and the o_MP of the
        next step's r_MPR. None (or returning None) = no MPO (zeros, r_MPR off)."""
        self._mpo_provider = provider

    # ---- gym API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"instance_id", "object_pose", "instruction", "episode_seed",
                                  "policy_seed"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}")
        rng = self.np_random
        instance_id = options.get("instance_id") or self._instances[
            int(rng.integers(len(self._instances)))]
        X_WO = options.get("object_pose")
        if X_WO is None:
            category = self.config.family
            X_WO = (sample_object_pose(category, rng) if self.config.randomize_pose
                    else nominal_pose(category))
        instruction = options.get("instruction") or self._instructions[
            int(rng.integers(len(self._instructions)))]
        episode_seed = int(options.get("episode_seed", rng.integers(2**31 - 1)))

        ed = self.diagram_for(instance_id)
        self.current = ed
        ed.reset_episode(X_WO, instruction, episode_seed)
        self._X_WF0 = ed.functional_part_poses()
        if ed.policy is not None:
            ed.policy.set_episode_seed(ed.sub_context(ed.policy),
                                       int(options.get("policy_seed", episode_seed)))
        self._needs_reset = False
        X = ed.privileged().object_pose()
        yaw = float(np.arctan2(X.rotation().matrix()[1, 0], X.rotation().matrix()[0, 0]))
        self._episode = {"instance_id": instance_id, "instruction": instruction,
                         "episode_seed": episode_seed,
                         "object_pose_xy_yaw": np.array([*X.translation()[:2], yaw])}
        obs = self._observation()
        info = {**self._episode_info(),
                "initial_robot_object_contact": self.robot_object_penetration()}
        self._apply_mpo(obs, info)
        if ed.policy is not None:  # its first action, with the episode's seed and MPO
            ed.policy.start_episode(ed.sub_context(ed.policy))
        self._last_obs = obs
        return obs, info

    def step(self, action):
        if self._policy_factory is not None:
            raise RuntimeError("DartEnv.step: this env's diagrams hold a policy "
                               "(policy_factory); use step_policy()")
        self._check_running("step")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (ACTION_SIZE,):
            raise ValueError(f"action must have {ACTION_SIZE} entries, got shape "
                             f"{np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"non-finite action {a.tolist()}")
        return self._advance(np.clip(a, -1.0, 1.0))

    def step_policy(self):
        """One control step commanded by the in-diagram policy (``policy_factory``);
        returns ``step``'s tuple, with ``info["action"]`` the action it applied."""
        if self._policy_factory is None:
            raise RuntimeError("DartEnv.step_policy needs an env built with policy_factory")
        self._check_running("step_policy")
        action = self.current.policy_action()
        out = self._advance(None)
        out[4]["action"] = action
        return out

    def functional_contacts(self) -> np.ndarray:
        """(M, 3) end-effector contact positions on the functional part now (robot base
        frame); the step info carries their count and sum."""
        self._check_running("functional_contacts")
        return self.current.functional_contacts()

    def _check_running(self, name: str) -> None:
        if self._needs_reset or self.current is None:
            raise RuntimeError(f"DartEnv.{name} called before reset() (or after a solver "
                               "failure ended the episode)")

    def _advance(self, action):
        ed = self.current
        step = ed.steps_done() + 1
        failure = ed.step(action)
        if failure is not None:
            self._needs_reset = True
            info = {**self._episode_info(), "failure": failure, "step": step,
                    "is_success": False}
            return self._last_obs, 0.0, True, False, info
        obs = self._observation()
        info = self._step_info(step)
        terminated = bool(info["is_success"] or info["ltl_done"])
        truncated = bool(step >= self.config.horizon and not terminated)
        self._apply_mpo(obs, info)
        self._last_obs = obs
        return obs, float(info.pop("_reward")), terminated, truncated, info

    def render(self):
        """rgb_array: the camera's 64×64 label image coloured by class (H, W, 3) uint8."""
        if self.render_mode != "rgb_array" or self.current is None:
            return None
        from dart_drake.systems.labels import label_image_to_classes

        label = self.current.diagram.GetSubsystemByName("station").GetOutputPort(
            "camera.label_image").Eval(self.current.sub_context(
                self.current.diagram.GetSubsystemByName("station"))).data[:, :, 0]
        classes = label_image_to_classes(label.ravel()).reshape(label.shape)
        palette = np.array([[240, 140, 20], [80, 120, 220], [60, 190, 60], [190, 60, 190],
                            [25, 25, 25]], np.uint8)
        return palette[np.where(classes < 0, 4, classes)]

    def close(self) -> None:
        self._cache.clear()
        self.current = None

    # ---- helpers -------------------------------------------------------------------
    def _observation(self) -> dict:
        if not self.current.perception:
            return {}
        obs = self.current.output("observations")
        return {k: np.array(v, copy=True) for k, v in obs.items()}

    def _step_info(self, step: int) -> dict:
        """The step's info, read from the diagram's outputs only."""
        ed = self.current
        terms = dict(ed.output("reward_terms"))
        r_env = float(ed.output("r_env")[0])
        reward = float(ed.output("reward")[0])
        terms["ltl"] = reward - r_env
        formula = ed.output("ltl_formula")
        task_success = bool(ed.output("task_success")[0])
        satisfied, violated = formula == TRUE, formula == FALSE
        contacts, contacts_on_part = ed.functional_contacts_now_and_on_part(self._X_WF0)
        # A violated instruction is never a success, even if the object got there.
        success = satisfied if self.config.success_mode == "ltl" else (
            task_success and not violated)
        return {**self._episode_info(), "_reward": reward, "reward_terms": terms,
                "stage": int(ed.output("stage")[0]), "progress": float(ed.output("progress")[0]),
                "task_success": task_success, "is_success": bool(success),
                "ltl_event": int(ed.output("ltl_event")[0]), "ltl_satisfied": bool(satisfied),
                "ltl_violated": bool(violated), "ltl_done": bool(satisfied or violated),
                "formula": str(formula),
                "safety_interventions": int(ed.output("safety_interventions")[0]),
                "safety_last_step": bool(ed.output("safety_last_step")[0]),
                "functional_contact_count": len(contacts),
                "functional_contact_sum_B": contacts.sum(axis=0),
                "functional_contact_sum_B0": contacts_on_part.sum(axis=0),
                "step": step}

    def _episode_info(self) -> dict:
        return {k: (v.copy() if isinstance(v, np.ndarray) else v)
                for k, v in self._episode.items()}

    def _set_mpo(self, xyz) -> None:
        if xyz is not None and not np.all(np.isfinite(np.asarray(xyz, float))):
            raise ValueError(f"the MPO provider returned a non-finite point {xyz!r}")
        self.current.set_mpo(xyz)

    def _apply_mpo(self, obs: dict, info: dict) -> None:
        if self._mpo_provider is None:
            return
        xyz = self._mpo_provider(obs, info)
        self._set_mpo(xyz)
        obs["mpo"] = (np.zeros(3) if xyz is None else np.asarray(xyz)).astype(np.float32)


__all__ = ["DartEnv", "LtlEvent"]

"""Look at a policy's episode instead of reading its numbers: a PNG contact sheet of
colour frames at evenly spaced control steps, above the episode's trace (task progress,
reward stage and functional contacts per step). ``scripts/filmstrip.py``.

The episode is re-run with the evaluation's seeds (``dart_drake.rl.evaluation``: σ as
the agent's config, action seeds from the episode seed), so an episode named in an
evaluation JSON is the same episode; :func:`trace_episode` records the plant's positions
at every step. :func:`render_frames` then poses a second station of the same scenario,
whose only camera is a colour camera framed on the robot and the object
(``envs/meshcat_view.framing``), in those positions: the policy's own 64×64 depth
camera is left as it is.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from pydrake.common.schema import Transform
from pydrake.geometry import RenderEngineVtkParams
from pydrake.systems.sensors import CameraConfig

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.dart_env import DartEnv
from dart_drake.envs.meshcat_view import VIEW_DIRECTION, framing
from dart_drake.models.objects.registry import instance_model, joint_targets
from dart_drake.rl.evaluation import run_episode, seeded_actor
from dart_drake.systems.scenario import Scenario, look_at
from dart_drake.systems.station import build_station

#: the framing's distance assumes a 75° vertical field of view (``meshcat_view``)
FOV_Y_DEG = 75.0
RENDERER = "filmstrip_vtk"
VIEWS = ("object", "scene")
#: the "object" view sees VIEW_SCALE × the object's bounding-sphere radius + HAND_MARGIN
#: (m): a bounding sphere overstates a box's extent, and the hand needs room above it
#: (by eye on the replays of Laptop, Box, Toilet and Bucket)
VIEW_SCALE, HAND_MARGIN = 0.75, 0.2


def view_of(privileged, view: str) -> tuple[np.ndarray, np.ndarray]:
    """(eye, target): ``"scene"`` frames the robot's base, its palm and the object (the
    Meshcat replay's framing); ``"object"`` looks closer, from the same direction, at the
    centre of the object's bounding box over its joint's range (closed, half-way, open;
    as the gallery's preview frames it), backed off to see about that box and the hand."""
    if view == "scene":
        return framing(privileged)
    if view != "object":
        raise ValueError(f"view must be one of {VIEWS}, got {view!r}")
    iid = privileged.instance_id
    q_start, q_goal = joint_targets(iid)
    lo, hi = instance_model(iid).bounding_box((q_start, 0.5 * (q_start + q_goal), q_goal))
    target = privileged.object_pose().multiply(0.5 * (lo + hi))
    radius = VIEW_SCALE * 0.5 * float(np.linalg.norm(hi - lo)) + HAND_MARGIN
    direction = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    return target + radius / np.sin(np.deg2rad(FOV_Y_DEG) / 2) * direction, target


@dataclass
class EpisodeTrace:
    """One episode, step by step: index t = 0 is the reset, t = 1… the control steps."""

    record: dict
    scenario: Scenario
    eye: np.ndarray
    target: np.ndarray
    positions: list[np.ndarray] = field(default_factory=list)
    progress: list[float] = field(default_factory=list)
    stage: list[int] = field(default_factory=list)
    contacts: list[int] = field(default_factory=list)
    palm_distance: list[float] = field(default_factory=list)

    def summary(self) -> dict:
        """The record and the per-step trace as JSON-ready lists (no positions)."""
        return {**self.record, "progress": [round(p, 4) for p in self.progress],
                "stage": self.stage, "functional_contacts": self.contacts,
                "palm_distance": [round(d, 4) for d in self.palm_distance]}


def trace_episode(agent, env_config: EnvConfig, instance_id: str, seed: int,
                  mpo_provider=None, view: str = "object") -> EpisodeTrace:
    """Run one σ = deploy_sigma episode of ``agent`` (the evaluation's action seeds) and
    keep the plant positions, progress, stage, functional-contact count and the palm's
    distance to the task's handle point (the reward's stage distance) per step;
    ``view`` (:func:`view_of`) places the camera of :func:`render_frames`."""
    if view not in VIEWS:
        raise ValueError(f"view must be one of {VIEWS}, got {view!r}")
    split = instance_id.split("/")[1]
    env = DartEnv(config=replace(env_config, split=split, instances=[instance_id]),
                  mpo_provider=mpo_provider)
    trace: dict = {"positions": [], "progress": [], "stage": [], "contacts": [],
                   "palm_distance": []}

    def on_step(t: int, info: dict) -> None:
        if t == 0:
            trace["eye"], trace["target"] = view_of(env.privileged(), view)
            trace["scenario"] = env.current.station.scenario
        plant = env.current.station.plant
        trace["positions"].append(plant.GetPositions(env.plant_context).copy())
        trace["progress"].append(float(info.get("progress", 0.0)))
        trace["stage"].append(int(info.get("stage", 0)))
        trace["contacts"].append(int(info.get("functional_contact_count", 0)))
        trace["palm_distance"].append(float(env.privileged().task.palm_distance(
            env.plant_context)))

    try:
        record = run_episode(env, seeded_actor(agent, int(seed)), instance_id, int(seed),
                             on_step=on_step)
    finally:
        env.close()
    return EpisodeTrace(record, trace["scenario"], trace["eye"], trace["target"],
                        trace["positions"], trace["progress"], trace["stage"],
                        trace["contacts"], trace["palm_distance"])


def outline(trace: EpisodeTrace, near: float) -> dict:
    """What a replay shows, in numbers: the palm's closest approach to the handle point
    (m) and its step, the first step with a functional contact (None: never), and
    whether the palm came within ``near`` (the reward's stage distance) and ended farther
    than that again (``left``: it got there and went away). The highest progress is the
    episode record's ``max_progress``."""
    d = np.asarray(trace.palm_distance, float)
    touched = [t for t, c in enumerate(trace.contacts) if c > 0]
    closest = int(np.argmin(d))
    return {"closest_palm_distance": round(float(d[closest]), 4), "closest_step": closest,
            "first_contact_step": touched[0] if touched else None,
            "contact_steps": len(touched), "final_palm_distance": round(float(d[-1]), 4),
            "got_near": bool(d[closest] <= near),
            "left": bool(d[closest] <= near and d[-1] > near)}


def colour_camera(eye, target, width: int, height: int) -> CameraConfig:
    """A colour camera (with the depth and label images a Scenario requires) at ``eye``
    looking at ``target``."""
    if width <= 0 or height <= 0:
        raise ValueError(f"frame size must be positive, got {width}x{height}")
    return CameraConfig(
        name="filmstrip", width=width, height=height,
        focal=CameraConfig.FovDegrees(y=FOV_Y_DEG), z_near=0.05, z_far=8.0,
        clipping_near=0.01, clipping_far=20.0, X_PB=Transform(look_at(eye, target)),
        renderer_name=RENDERER, renderer_class=RenderEngineVtkParams(backend="EGL"),
        rgb=True, depth=True, label=True)


def render_frames(scenario: Scenario, positions: list[np.ndarray], eye, target,
                  width: int = 320, height: int = 240) -> list[np.ndarray]:
    """RGB uint8 (H, W, 3) images of a station of ``scenario`` posed in each of
    ``positions`` (the full plant position vectors of a station of that scenario)."""
    station = build_station(replace(scenario, camera=colour_camera(eye, target, width,
                                                                   height)))
    plant = station.plant
    context = station.diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    sensor_context = station.sensor.GetMyContextFromRoot(context)
    frames = []
    for q in positions:
        q = np.asarray(q, float)
        if q.shape != (plant.num_positions(),):
            raise ValueError(f"positions of shape {q.shape}, the station's plant has "
                             f"{plant.num_positions()}")
        plant.SetPositions(plant_context, q)
        rgba = station.sensor.color_image_output_port().Eval(sensor_context).data
        frames.append(np.array(rgba[:, :, :3], dtype=np.uint8))
    return frames


def frame_steps(num_steps: int, frames: int) -> list[int]:
    """``frames`` evenly spaced trace indices from the reset (0) to the last step."""
    if frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames}")
    return sorted({int(round(x)) for x in np.linspace(0, num_steps, frames)})


def contact_sheet(trace: EpisodeTrace, steps: list[int], frames: list[np.ndarray],
                  title: str, out: str | Path, columns: int = 4) -> Path:
    """Write the frames (captioned with step, stage and progress) above the trace plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = -(-len(frames) // columns)
    h, w = frames[0].shape[:2]
    fig = plt.figure(figsize=(columns * w / 100, rows * h / 100 + 2.4), dpi=100)
    grid = fig.add_gridspec(rows + 1, columns, height_ratios=[h / 100] * rows + [2.0])
    for k, (t, image) in enumerate(zip(steps, frames, strict=True)):
        ax = fig.add_subplot(grid[k // columns, k % columns])
        ax.imshow(image)
        ax.set_axis_off()
        ax.set_title(f"step {t}: stage {trace.stage[t]}, progress {trace.progress[t]:.2f}",
                     fontsize=8)
    ax = fig.add_subplot(grid[rows, :])
    t = np.arange(len(trace.progress))
    ax.plot(t, trace.progress, label="progress (task's joint, 0 → 1)")
    ax.step(t, np.asarray(trace.stage) / 3.0, where="post",
            label="reward stage / 3 (1 reach, 2 near, 3 firm contact)")
    ax.step(t, np.minimum(trace.contacts, 10) / 10.0, where="post", alpha=0.6,
            label="functional contacts / 10")
    ax.plot(t, np.minimum(trace.palm_distance, 1.0), ls="--",
            label="palm to the handle point (m, up to 1)")
    for s in steps:
        ax.axvline(s, color="0.8", lw=0.8, zorder=0)
    ax.set_xlim(0, max(1, len(t) - 1))
    ax.set_ylim(-0.05, 1.1)
    ax.set_xlabel("control step")
    ax.legend(fontsize=7, loc="upper left")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


__all__ = ["VIEWS", "EpisodeTrace", "colour_camera", "contact_sheet", "frame_steps", "outline",
           "render_frames", "trace_episode", "view_of"]

"""One picture per family for docs/tasks.md: the policy camera's view in colour and as
the class-labelled 64×64 image the point cloud is made of, after a short scripted
approach.

  python -m dart_drake.envs.gallery [--out docs/tasks] [--steps 30] [--size 320] [--test]

Each ``<family>.png`` shows, left to right: a ``--size``² colour render from the
family's camera pose (same field of view as the 64×64 policy camera), and the policy
camera's label image coloured by point-cloud class (orange functional part, blue rest
of the object, green hand, magenta arm), upscaled. The scene: instance
``<family>/seen/000``, reset seed 0, then ``--steps`` control steps of
:func:`approach_action`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dart_drake.envs.dart_env import DartEnv
from dart_drake.families import family_names
from dart_drake.models.robot import PALM_CENTER_P


def approach_action(env: DartEnv) -> np.ndarray:
    """Privileged scripted action: palm towards the handle frame (P gain 4/s, at most
    0.5 m/s), wrist centred, fingers open far from it and closing within 8 cm."""
    view = env.privileged()
    pc = view.plant_context
    palm = view.robot.palm_body.EvalPoseInWorld(pc).multiply(PALM_CENTER_P)
    delta = view.task.handle_position(pc) - palm
    a = np.zeros(26)
    a[0:3] = np.clip(4.0 * delta / 0.5, -1.0, 1.0)
    a[6:] = 0.6 if np.linalg.norm(delta) < 0.08 else -0.6
    a[6:8] = 0.0
    return a


def colour_view(env: DartEnv, size: int) -> np.ndarray:
    """A size×size colour render of the env's current state from its camera pose."""
    from dart_drake.envs.diagram import env_scenario
    from dart_drake.systems.station import build_station

    scenario = env_scenario(env.config, env.instance_id)
    scenario.camera.width = scenario.camera.height = size
    scenario.camera.rgb = True
    station = build_station(scenario)
    ctx = station.diagram.CreateDefaultContext()
    pc = station.plant.GetMyMutableContextFromRoot(ctx)
    station.plant.SetPositionsAndVelocities(pc, env.privileged().state())
    rgba = station.diagram.GetOutputPort("camera.rgb_image").Eval(ctx).data
    return np.array(rgba[:, :, :3], dtype=np.uint8)


def family_picture(family: str, steps: int = 30, size: int = 320) -> np.ndarray:
    env = DartEnv(family=family, instances=[f"{family}/seen/000"], render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(approach_action(env))
        if terminated or truncated:
            break
    rgb = colour_view(env, size)
    labels = env.render()
    k = max(1, size // labels.shape[0])
    big = np.kron(labels, np.ones((k, k, 1), np.uint8))
    pad = np.full((size, 8, 3), 255, np.uint8)
    env.close()
    return np.concatenate([rgb, pad, big[:size, :size]], axis=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="docs/tasks", help="output folder for <family>.png")
    parser.add_argument("--steps", type=int, default=30, help="scripted approach steps")
    parser.add_argument("--size", type=int, default=320, help="colour render size (px)")
    parser.add_argument("--families", nargs="+", default=list(family_names()),
                        help="families to render")
    parser.add_argument("--test", action="store_true",
                        help="smoke mode: one family, 2 steps, 64 px, into a temp folder")
    args = parser.parse_args()
    from PIL import Image

    if args.test:
        import tempfile

        args.families, args.steps, args.size = args.families[:1], 2, 64
        args.out = tempfile.mkdtemp(prefix="dart_gallery_")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for family in args.families:
        path = out / f"{family}.png"
        Image.fromarray(family_picture(family, args.steps, args.size)).save(path)
        print(path)


if __name__ == "__main__":
    main()

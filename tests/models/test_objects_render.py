"""Render labels: the functional part is label 1, the rest of the object label 2, in
an RgbdSensor label image (VTK, EGL)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dart_drake.families import family_names
from dart_drake.models.objects.preview import build_preview_scene
from dart_drake.systems.labels import FUNCTIONAL, OBJECT

W, H = 160, 120
FOV_Y = np.deg2rad(45.0)


def _project(scene, p_W: np.ndarray) -> tuple[int, int]:
    """Pinhole projection of a world point into the sensor's image (u, v)."""
    ctx = scene.sensor.GetMyContextFromRoot(scene.simulator.get_context())
    X_WC = scene.sensor.body_pose_in_world_output_port().Eval(ctx).multiply(
        scene.sensor.default_color_render_camera().core().sensor_pose_in_camera_body())
    p_C = X_WC.inverse().multiply(p_W)
    f = (H / 2.0) / np.tan(FOV_Y / 2.0)
    return int(round(W / 2.0 - 0.5 + f * p_C[0] / p_C[2])), int(round(H / 2.0 - 0.5
                                                                       + f * p_C[1] / p_C[2]))


@pytest.mark.parametrize("split", ["seen", "unseen"])
@pytest.mark.parametrize("category", family_names())
def test_label_image_has_functional_and_object_labels(category, split):
    scene = build_preview_scene(f"{category}/{split}/000", W, H, FOV_Y)
    h = scene.handle
    scene.set_joint(h.q_start + 0.3 * (h.q_goal - h.q_start))
    rgb, label = scene.images()
    assert rgb.shape == (H, W, 3) and label.shape == (H, W)
    values, counts = np.unique(label, return_counts=True)
    present = dict(zip(values.tolist(), counts.tolist(), strict=True))
    assert present.get(FUNCTIONAL, 0) > 10 and present.get(OBJECT, 0) > 10, present
    # the functional label lies where the grasp point projects
    plant_ctx = scene.plant.GetMyContextFromRoot(scene.simulator.get_context())
    p_W = h.grasp_frame.CalcPoseInWorld(plant_ctx).translation()
    u, v = _project(scene, p_W)
    window = label[max(v - 3, 0):v + 4, max(u - 3, 0):u + 4]
    assert (window == FUNCTIONAL).any(), (u, v, np.unique(window))
    # closing the lid / turning the part changes which pixels are functional
    scene.set_joint(h.q_goal)
    _, label_goal = scene.images()
    assert (label_goal == FUNCTIONAL).sum() != present[FUNCTIONAL]


def test_gallery_script_smoke():
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, str(root / "scripts" / "gallery.py"), "--test"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "ok" in out.stdout

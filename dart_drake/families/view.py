"""The family camera view: camera pose and point-cloud crop box of the environment
(one ``FamilyView`` per family, in the family's spec: ``dart_drake/families/<family>.py``).

Frames: the robot base is the world origin (the station default), objects stand about
0.8 m in front of it along +x with their front facing the robot (``FamilySpec.nominal_xyz``).
DexArt looks at its objects from the side at about 1 m; here the fixed 64×64
camera (69.4° vertical field of view) sits to the robot's left (+y), a little in front
of and above the object, and looks at the object's upper part, at a distance chosen so
that the object under all of its pose noise and the space just above it, where the hand
works, fill the view (the hand enters the view as it approaches; at its start pose it is
fully in view only for the larger objects). The crop box (robot base frame) contains
every committed instance of the family in every pose ``sample_object_pose`` can draw
(open or closed) plus the space above it where the hand works; it cuts the arm's
shoulder and the far floor.
The numbers are in each family's spec (``FamilySpec.view``); docs/tasks.md tabulates
them, and a test checks that the crop box contains every instance under the pose noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.systems.scenario import look_at

#: Palm-centre height of the robot's home pose (``ROBOT_HOME_ARM_Q``).
HOME_PALM_HEIGHT = 0.60


@dataclass(frozen=True)
class FamilyView:
    """Camera looking at ``target`` (world) from azimuth/elevation/distance; crop box in
    the robot base frame.

    ``azimuth_deg`` is measured in the world xy plane from +x (towards the object's
    back) to +y (the robot's left); 90° would look along −y. ``start_palm_height``: the
    palm centre's height at reset (the home pose raised vertically): tall families start
    higher, or the fingers would start inside some toilets (20 % of resets at 0.6 m).
    """

    target: tuple[float, float, float]
    azimuth_deg: float
    elevation_deg: float
    distance: float
    crop_lower: tuple[float, float, float]
    crop_upper: tuple[float, float, float]
    start_palm_height: float = HOME_PALM_HEIGHT

    def __post_init__(self) -> None:
        if not 0.2 <= self.start_palm_height <= 1.3:
            raise ValueError(f"start_palm_height must be in [0.2, 1.3] m, got "
                             f"{self.start_palm_height}")
        if not self.distance > 0:
            raise ValueError(f"distance must be > 0, got {self.distance}")
        if not -90.0 < self.elevation_deg < 90.0:
            raise ValueError(f"elevation_deg must be in (-90, 90), got {self.elevation_deg}")
        if not np.all(np.less(self.crop_lower, self.crop_upper)):
            raise ValueError(f"crop_lower {self.crop_lower} must be < crop_upper "
                             f"{self.crop_upper}")

    @property
    def eye(self) -> np.ndarray:
        az, el = np.deg2rad(self.azimuth_deg), np.deg2rad(self.elevation_deg)
        return np.asarray(self.target, float) + self.distance * np.array(
            [np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])

    def X_WCamera(self):
        """Pose of the camera body (Drake camera convention, see ``look_at``)."""
        return look_at(self.eye, self.target)

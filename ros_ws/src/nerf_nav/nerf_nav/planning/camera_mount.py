"""Where the stereo cameras sit on the rover: the optical-frame -> base_link transform.

The one home of the camera mount, used by the stereo costmap (points from the left
camera into base_link) and by the simulator (sim/camera.py renders from the same
poses). Frames: base_link x forward, y left, z up, origin on the ground under the rover
centre; optical frames x right, y down, z forward (REP-103 ``*_optical``). The left
camera of a rectified pair with baseline B sits at (mount_x_m, +B/2, mount_height_m),
the right one at (mount_x_m, -B/2, mount_height_m), both pitched down by pitch_down_rad
with parallel optical axes. The baseline is the calibration's (CameraInfo P[0, 3] =
-fx * B of the right camera); the mount parameters are the rover's description
(config/rover.yaml, stereo.*).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require


def optical_to_base_transform(x_m: float, y_m: float, z_m: float, pitch_down_rad: float = 0.0) -> np.ndarray:
    """4x4 T_base_cam of a forward-looking camera at (x, y, z) in base_link, pitched down.

    Maps optical-frame points (x right, y down, z forward) to base_link.
    """
    p = pitch_down_rad
    z_axis = np.array([math.cos(p), 0.0, -math.sin(p)])  # forward, pitched down
    x_axis = np.array([0.0, -1.0, 0.0])  # right
    y_axis = np.cross(z_axis, x_axis)  # down
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2] = x_axis, y_axis, z_axis
    t[:3, 3] = (x_m, y_m, z_m)
    return t


def side_sign(which: str) -> float:
    """+1 for the left camera, -1 for the right one."""
    if which == "left":
        return 1.0
    if which == "right":
        return -1.0
    raise ValueError(f"which={which!r}: expected 'left' or 'right'")


@dataclasses.dataclass(frozen=True)
class CameraMount:
    """The stereo rig's place on the rover (the calibration gives the baseline)."""

    mount_x_m: float = doc_field(0.4, "rig centre ahead of base_link [m]")
    mount_height_m: float = doc_field(1.5, "optical centres above base_link (the ground) [m]")
    pitch_down_rad: float = doc_field(0.25, "optical axes pitched down from base_link's x axis [rad]")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(math.isfinite(self.mount_x_m), n, "mount_x_m", self.mount_x_m, "must be finite")
        require(math.isfinite(self.mount_height_m) and self.mount_height_m > 0, n, "mount_height_m",
                self.mount_height_m, "must be > 0")
        require(-math.pi / 2 < self.pitch_down_rad < math.pi / 2, n, "pitch_down_rad", self.pitch_down_rad,
                "must be in (-pi/2, pi/2)")

    def optical_to_base(self, baseline_m: float, which: str = "left") -> np.ndarray:
        """4x4 camera-to-base_link transform of one camera of a pair with this baseline [m]."""
        return optical_to_base_transform(self.mount_x_m, side_sign(which) * 0.5 * baseline_m, self.mount_height_m,
                                         self.pitch_down_rad)

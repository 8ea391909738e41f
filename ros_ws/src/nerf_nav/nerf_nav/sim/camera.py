"""Pinhole cameras and the rover's stereo rig (docs/method.md section 4).

Conventions
  * Camera frames are OpenCV optical frames: x right, y down, z forward (the ROS
    ``*_optical`` frame convention). Camera poses are 4x4 camera-to-world matrices.
  * Pixel (u, v) = (column, row), pixel centres at integer coordinates, principal
    point at the image centre ((w-1)/2, (h-1)/2); no distortion (rectified images).
  * base_link: x forward, y left, z up, origin on the ground under the rover centre.
    The left camera sits at (mount_x_m, +baseline/2, mount_height_m) in base_link,
    the right one at (mount_x_m, -baseline/2, mount_height_m), both pitched down by
    ``pitch_down_rad`` with parallel optical axes (a rectified pair). The transform
    has one home, planning/camera_mount.py, which the stereo costmap uses too.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.planning.camera_mount import CameraMount, side_sign
from nerf_nav.sim.geometry import OPENCV_TO_OPENGL, look_at, opencv_to_opengl_c2w  # noqa: F401 (re-exported)

_MOUNT = CameraMount()  # the rover's default mount (planning/camera_mount.py)


class PinholeCamera:
    """Ideal pinhole camera: ``width`` x ``height`` pixels, horizontal field of view [deg]."""

    def __init__(self, width: int, height: int, hfov_deg: float) -> None:
        if not (int(width) > 0 and int(height) > 0):
            raise ValueError(f"PinholeCamera: width/height must be > 0, got {width}x{height}")
        if not 0 < hfov_deg < 180:
            raise ValueError(f"PinholeCamera: hfov_deg={hfov_deg!r} must be in (0, 180)")
        self.width = int(width)
        self.height = int(height)
        self.hfov_deg = float(hfov_deg)
        self.fx = 0.5 * self.width / math.tan(math.radians(self.hfov_deg) / 2)
        self.fy = self.fx  # square pixels
        self.cx = 0.5 * (self.width - 1)
        self.cy = 0.5 * (self.height - 1)

    @property
    def K(self) -> np.ndarray:  # noqa: N802 - the standard name
        """3x3 intrinsic matrix [px]."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2 * math.atan(0.5 * self.height / self.fy))

    def rays(self) -> np.ndarray:
        """(H, W, 3) ray directions in the optical frame with z = 1 (pixel centres)."""
        u = np.arange(self.width)
        v = np.arange(self.height)
        uu, vv = np.meshgrid(u, v)
        return np.stack([(uu - self.cx) / self.fx, (vv - self.cy) / self.fy, np.ones_like(uu, dtype=float)], axis=-1)

    def project(self, points_cam: np.ndarray) -> np.ndarray:
        """(N, 3) optical-frame points -> (N, 2) pixel coordinates (u, v)."""
        p = np.asarray(points_cam, dtype=np.float64)
        return np.column_stack([self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy])


@dataclasses.dataclass(frozen=True)
class StereoRig:
    """Rectified stereo pair on the rover mast."""

    width: int = doc_field(320, "image width [px] (paper: 720)")
    height: int = doc_field(240, "image height [px] (paper: 480)")
    hfov_deg: float = doc_field(70.0, "horizontal field of view [deg]")
    baseline_m: float = doc_field(1.0, "distance between the optical centres [m] (paper's rig: 1 m)")
    mount_x_m: float = doc_field(_MOUNT.mount_x_m, "rig centre ahead of base_link [m]")
    mount_height_m: float = doc_field(_MOUNT.mount_height_m, "optical centres above base_link (the ground) [m]")
    pitch_down_rad: float = doc_field(_MOUNT.pitch_down_rad, "optical axes pitched down from base_link's x axis [rad]")
    noise_std_dn: float = doc_field(2.0, "std of additive Gaussian image noise [8-bit DN], 0 = none")
    left_frame_id: str = doc_field("stereo_left_optical", "TF frame of the left camera (OpenCV optical)")
    right_frame_id: str = doc_field("stereo_right_optical", "TF frame of the right camera (OpenCV optical)")

    def __post_init__(self) -> None:
        require(self.width >= 16 and self.height >= 16, "StereoRig", "width/height", (self.width, self.height),
                "must be >= 16 px")
        require(0 < self.hfov_deg < 170, "StereoRig", "hfov_deg", self.hfov_deg, "must be in (0, 170)")
        require(self.baseline_m > 0, "StereoRig", "baseline_m", self.baseline_m, "must be > 0")
        require(self.mount_height_m > 0, "StereoRig", "mount_height_m", self.mount_height_m, "must be > 0")
        require(-math.pi / 2 < self.pitch_down_rad < math.pi / 2, "StereoRig", "pitch_down_rad", self.pitch_down_rad,
                "must be in (-pi/2, pi/2)")
        require(self.noise_std_dn >= 0, "StereoRig", "noise_std_dn", self.noise_std_dn, "must be >= 0")

    @property
    def camera(self) -> PinholeCamera:
        return PinholeCamera(self.width, self.height, self.hfov_deg)

    @property
    def mount(self) -> CameraMount:
        """The rig's place on the rover (planning/camera_mount.py, shared with the stereo costmap)."""
        return CameraMount(self.mount_x_m, self.mount_height_m, self.pitch_down_rad)

    def base_to_camera(self, which: str = "left") -> np.ndarray:
        """4x4 camera-to-base_link transform of one camera (maps optical-frame points to base_link)."""
        return self.mount.optical_to_base(self.baseline_m, which)


def camera_info(rig: StereoRig, which: str = "left") -> dict:
    """CameraInfo contents of one rectified camera as a plain dict (numpy arrays, no ROS types).

    Keys: width, height, distortion_model ("plumb_bob"), D (5,), K (3, 3), R (3, 3),
    P (3, 4) with P[0, 3] = -fx * baseline for the right camera (0 for the left),
    frame_id, baseline_m.
    """
    side = side_sign(which)
    cam = rig.camera
    k = cam.K
    p = np.zeros((3, 4))
    p[:, :3] = k
    if side < 0:
        p[0, 3] = -cam.fx * rig.baseline_m
    return {
        "width": cam.width,
        "height": cam.height,
        "distortion_model": "plumb_bob",
        "D": np.zeros(5),
        "K": k,
        "R": np.eye(3),
        "P": p,
        "frame_id": rig.left_frame_id if side > 0 else rig.right_frame_id,
        "baseline_m": rig.baseline_m,
    }

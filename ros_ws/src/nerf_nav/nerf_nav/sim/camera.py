"""Pinhole cameras and the rover's stereo rig (method.md section 4; issue 3).

Conventions
  * Camera frames are OpenCV optical frames: x right, y down, z forward (the ROS
    ``*_optical`` frame convention). Camera poses are 4x4 camera-to-world matrices.
  * Pixel (u, v) = (column, row), pixel centres at integer coordinates, principal
    point at the image centre ((w-1)/2, (h-1)/2); no distortion (rectified images).
  * base_link: x forward, y left, z up, origin on the ground under the rover centre.
    The left camera sits at (mount_x_m, +baseline/2, mount_height_m) in base_link,
    the right one at (mount_x_m, -baseline/2, mount_height_m), both pitched down by
    ``pitch_down_rad`` with parallel optical axes (a rectified pair).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require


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
    mount_x_m: float = doc_field(0.4, "rig centre ahead of base_link [m]")
    mount_height_m: float = doc_field(1.5, "optical centres above base_link (the ground) [m]")
    pitch_down_rad: float = doc_field(0.25, "optical axes pitched down from base_link's x axis [rad]")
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

    def base_to_camera(self, which: str = "left") -> np.ndarray:
        """4x4 camera-to-base_link transform of one camera (maps optical-frame points to base_link)."""
        side = _side(which)
        p = self.pitch_down_rad
        z_axis = np.array([math.cos(p), 0.0, -math.sin(p)])  # forward, pitched down
        x_axis = np.array([0.0, -1.0, 0.0])  # right
        y_axis = np.cross(z_axis, x_axis)  # down
        t = np.eye(4)
        t[:3, 0], t[:3, 1], t[:3, 2] = x_axis, y_axis, z_axis
        t[:3, 3] = (self.mount_x_m, side * 0.5 * self.baseline_m, self.mount_height_m)
        return t


def _side(which: str) -> float:
    if which == "left":
        return 1.0
    if which == "right":
        return -1.0
    raise ValueError(f"which={which!r}: expected 'left' or 'right'")


def camera_info(rig: StereoRig, which: str = "left") -> dict:
    """CameraInfo contents of one rectified camera as a plain dict (numpy arrays, no ROS types).

    Keys: width, height, distortion_model ("plumb_bob"), D (5,), K (3, 3), R (3, 3),
    P (3, 4) with P[0, 3] = -fx * baseline for the right camera (0 for the left),
    frame_id, baseline_m.
    """
    side = _side(which)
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


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = np.array([0.0, 0.0, 1.0])) -> np.ndarray:
    """4x4 camera-to-world (OpenCV optical axes) of a camera at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:  # looking straight up/down: pick north as image-up
        x = np.cross(z, np.array([0.0, 1.0, 0.0]))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = x, y, z, eye
    return t


OPENCV_TO_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])


def opencv_to_opengl_c2w(c2w_cv: np.ndarray) -> np.ndarray:
    """Camera-to-world with OpenCV axes -> nerfstudio/OpenGL axes (x right, y up, z back)."""
    return np.asarray(c2w_cv) @ OPENCV_TO_OPENGL

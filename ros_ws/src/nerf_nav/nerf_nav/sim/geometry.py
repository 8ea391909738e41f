"""Rigid-body pose helpers of the simulator: REP-103 attitude, 4x4 poses, camera look-at.

One home for the transforms the simulator, its scripts and the test scenes build:
  * ``rotation_rpy`` / ``pose_matrix``: R = Rz(yaw) Ry(pitch) Rx(roll) (REP-103: x
    forward, y left, z up; positive pitch = nose down), positions in metres, angles in
    radians.
  * ``look_along`` / ``look_at``: 4x4 camera-to-world with OpenCV optical axes (x right,
    y down, z forward); ``forward_from_yaw_pitch`` gives the unit viewing direction of a
    camera at heading yaw, pitched down by pitch.
  * ``opencv_to_opengl_c2w``: the same pose with nerfstudio/OpenGL axes (x right, y up,
    z back).
"""
from __future__ import annotations

import math

import numpy as np

#: World up (map z) [unit vector].
UP = np.array([0.0, 0.0, 1.0])
#: Image-up of a camera looking straight up or down (map north, y) [unit vector].
NORTH = np.array([0.0, 1.0, 0.0])


def rotation_rpy(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """R = Rz(yaw) @ Ry(pitch) @ Rx(roll) (REP-103), angles [rad]."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def pose_matrix(x: float, y: float, z: float, yaw: float, pitch: float, roll: float) -> np.ndarray:
    """4x4 transform from (x, y, z) [m] and REP-103 yaw/pitch/roll [rad]."""
    t = np.eye(4)
    t[:3, :3] = rotation_rpy(yaw, pitch, roll)
    t[:3, 3] = (x, y, z)
    return t


def forward_from_yaw_pitch(yaw_rad: float, pitch_down_rad: float) -> np.ndarray:
    """Unit viewing direction at heading ``yaw_rad`` (from map x, counter-clockwise), pitched down."""
    return np.array([math.cos(yaw_rad) * math.cos(pitch_down_rad), math.sin(yaw_rad) * math.cos(pitch_down_rad),
                     -math.sin(pitch_down_rad)])


def look_along(eye: np.ndarray, forward: np.ndarray, up: np.ndarray = UP, min_side_norm: float = 1e-9) -> np.ndarray:
    """4x4 camera-to-world (OpenCV optical axes) of a camera at ``eye`` looking along unit ``forward``.

    Image-right is forward x up, normalised; when its norm is below ``min_side_norm``
    (looking straight up or down) image-up is north instead.
    """
    z = np.asarray(forward, dtype=np.float64)
    x = np.cross(z, up)
    if np.linalg.norm(x) < min_side_norm:
        x = np.cross(z, NORTH)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = x, y, z, eye
    return t


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = UP) -> np.ndarray:
    """4x4 camera-to-world (OpenCV optical axes) of a camera at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - eye
    z /= np.linalg.norm(z)
    return look_along(eye, z, up)


OPENCV_TO_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])


def opencv_to_opengl_c2w(c2w_cv: np.ndarray) -> np.ndarray:
    """Camera-to-world with OpenCV axes -> nerfstudio/OpenGL axes (x right, y up, z back)."""
    return np.asarray(c2w_cv) @ OPENCV_TO_OPENGL

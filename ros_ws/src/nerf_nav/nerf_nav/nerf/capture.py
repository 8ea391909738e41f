"""Aerial capture I/O and camera rays (docs/method.md section 2).

A capture directory holds `transforms.json` (nerfstudio style) plus `images/*.png`
and optionally `depth/*.npy` (float32 z-depth in metres along the optical axis).
Poses are camera-to-world 4x4 matrices in the nerfstudio/OpenGL convention
(camera x right, y up, z back); the world is the `map` frame (x east, y north,
z up, metres). `aabb` = [[xmin, ymin, zmin], [xmax, ymax, zmax]] bounds the terrain.

Ray directions are *not* normalised: a camera ray is `o + t * d` with
`d = R @ [(u - cx) / fx, -(v - cy) / fy, -1]`, so `t` equals the z-depth of the
depth files.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import torch

from nerf_nav.errors import InputError

LOG = logging.getLogger(__name__)

TRANSFORMS = "transforms.json"


@dataclasses.dataclass
class Capture:
    """An aerial capture loaded into memory.

    Attributes:
        images: (N, H, W, 3) uint8 RGB.
        depths: (N, H, W) float32 z-depth [m] (NaN where unknown) or None.
        c2w: (N, 4, 4) float64 camera-to-world (OpenGL convention), map frame.
        intrinsics: (4,) float64 fx, fy, cx, cy [px].
        distortion: (4,) float64 OpenCV k1, k2, p1, p2.
        split: (N,) list of "train" / "test".
        aabb: (2, 3) float64 terrain bounds [m].
        meta: scenario, seed, capture hash and the raw json header.
    """

    images: np.ndarray
    depths: np.ndarray | None
    c2w: np.ndarray
    intrinsics: np.ndarray
    distortion: np.ndarray
    split: list[str]
    aabb: np.ndarray
    meta: dict[str, Any]

    @property
    def width(self) -> int:
        return int(self.images.shape[2])

    @property
    def height(self) -> int:
        return int(self.images.shape[1])

    def indices(self, split: str) -> np.ndarray:
        """Frame indices of one split ("train" or "test")."""
        return np.array([i for i, s in enumerate(self.split) if s == split], dtype=np.int64)

    def intrinsic_matrix(self) -> np.ndarray:
        """(3, 3) pinhole matrix K."""
        fx, fy, cx, cy = self.intrinsics
        return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def capture_hash(capture_dir: str | Path) -> str:
    """Stable id of a capture: sha256 of transforms.json and every image file (16 hex)."""
    capture_dir = Path(capture_dir)
    h = hashlib.sha256()
    meta_path = capture_dir / TRANSFORMS
    h.update(meta_path.read_bytes())
    frames = json.loads(meta_path.read_text())["frames"]
    for fr in frames:
        h.update((capture_dir / fr["file_path"]).read_bytes())
    return h.hexdigest()[:16]


def load_capture(capture_dir: str | Path, with_depth: bool = True) -> Capture:
    """Read a capture directory written by the simulator (or `synthetic.py`).

    Raises:
        InputError: missing transforms.json, unreadable image, inconsistent sizes.
    """
    import cv2  # local: only the capture path needs OpenCV

    capture_dir = Path(capture_dir)
    meta_path = capture_dir / TRANSFORMS
    if not meta_path.is_file():
        raise InputError(f"no {TRANSFORMS} in capture directory {capture_dir}")
    meta = json.loads(meta_path.read_text())
    frames = meta.get("frames") or []
    if not frames:
        raise InputError(f"{meta_path}: no frames")
    if "aabb" not in meta:
        raise InputError(f"{meta_path}: no 'aabb' (terrain bounds) in the header")
    w, h = int(meta["w"]), int(meta["h"])
    images = np.empty((len(frames), h, w, 3), dtype=np.uint8)
    depths = np.full((len(frames), h, w), np.nan, dtype=np.float32) if with_depth else None
    c2w = np.empty((len(frames), 4, 4), dtype=np.float64)
    split = []
    any_depth = False
    for i, fr in enumerate(frames):
        img_path = capture_dir / fr["file_path"]
        img = cv2.imread(str(img_path), cv2.IMREAD_COLOR)
        if img is None:
            raise InputError(f"cannot read image {img_path}")
        if img.shape[:2] != (h, w):
            raise InputError(f"{img_path}: size {img.shape[1]}x{img.shape[0]} != header {w}x{h}")
        images[i] = img[..., ::-1]
        c2w[i] = np.asarray(fr["transform_matrix"], dtype=np.float64)
        split.append(str(fr.get("split", "train")))
        if depths is not None and fr.get("depth_file_path"):
            d = np.load(capture_dir / fr["depth_file_path"]).astype(np.float32)
            d[~np.isfinite(d) | (d <= 0)] = np.nan
            depths[i] = d
            any_depth = True
    if depths is not None and not any_depth:
        depths = None
    intr = np.array([meta["fl_x"], meta["fl_y"], meta["cx"], meta["cy"]], dtype=np.float64)
    dist = np.array([meta.get(k, 0.0) for k in ("k1", "k2", "p1", "p2")], dtype=np.float64)
    header = {k: v for k, v in meta.items() if k != "frames"}
    info = {
        "scenario": meta.get("scenario"),
        "seed": meta.get("seed"),
        "capture_hash": capture_hash(capture_dir),
        "capture_dir": str(capture_dir),
        "header": header,
    }
    return Capture(images, depths, c2w, intr, dist, split, np.asarray(meta["aabb"], dtype=np.float64), info)


def pixel_directions_cam(
    width: int, height: int, intrinsics: np.ndarray, distortion: np.ndarray | None = None
) -> np.ndarray:
    """(H, W, 3) float64 camera-frame ray directions through pixel centres, z = -1.

    OpenCV distortion (k1, k2, p1, p2), when non-zero, is undone with cv2.
    """
    fx, fy, cx, cy = intrinsics
    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    if distortion is not None and np.any(np.abs(distortion) > 0):
        import cv2

        kmat = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
        pts = np.stack([u.ravel(), v.ravel()], -1).reshape(-1, 1, 2)
        und = cv2.undistortPoints(pts, kmat, np.asarray(distortion, dtype=np.float64)).reshape(height, width, 2)
        xn, yn = und[..., 0], und[..., 1]
    else:
        xn, yn = (u - cx) / fx, (v - cy) / fy
    return np.stack([xn, -yn, -np.ones_like(xn)], -1)


def camera_rays(
    c2w: torch.Tensor, dirs_cam: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """World rays for camera-frame directions.

    Args:
        c2w: (..., 4, 4) camera-to-world, broadcastable against dirs_cam[..., :].
        dirs_cam: (..., 3) camera-frame directions with z = -1.
    Returns:
        origins (..., 3), directions (..., 3) (not normalised; t = z-depth).
    """
    rot = c2w[..., :3, :3]
    d = torch.einsum("...ij,...j->...i", rot, dirs_cam)
    o = c2w[..., :3, 3].expand_as(d)
    return o, d


def intrinsics_from_matrix(k: np.ndarray) -> np.ndarray:
    """(3, 3) K -> (4,) fx, fy, cx, cy."""
    k = np.asarray(k, dtype=np.float64)
    if k.shape != (3, 3):
        raise InputError(f"intrinsic matrix must be 3x3, got {k.shape}")
    return np.array([k[0, 0], k[1, 1], k[0, 2], k[1, 2]])

"""Sparse surface points of an aerial capture, triangulated with its known poses.

A drone survey with known camera poses (RTK GNSS, or poses from SfM) yields a sparse
point cloud of the ground for free: features matched between overlapping views and
triangulated. Those points are geometry the colour loss alone does not pin down, so the
map's training can use them as a prior on its elevation (`train.TrainConfig.
point_prior_weight`; the depth-supervised NeRF idea of DS-NeRF, on a height field).

Steps, all on the capture's training views (held-out views never inform the map):
1. SIFT keypoints and descriptors per view (OpenCV).
2. Pairs of views whose ground footprints overlap, with enough baseline for a useful
   triangulation angle: a coarse grid of each view's pixels is cut with the terrain's
   mid-height plane and projected into the other view (known poses; no matching yet).
3. Brute-force matching with Lowe's ratio test, then an epipolar gate with the
   fundamental matrix of the known poses (Sampson distance) instead of RANSAC.
4. Two-view linear triangulation (`cv2.triangulatePoints`), kept when in front of both
   cameras, re-projecting within `max_reproj_px` in both views, with a triangulation
   angle of at least `min_angle_deg`, and inside the terrain's bounds.
5. A standard deviation per point from the two-view geometry: the pixel noise
   `pixel_sigma_px` at the mean range, divided by the sine of the triangulation angle.
   It is the error along the viewing rays and is used as the vertical one, which
   overstates the vertical error of oblique views (a conservative weight).

Why not pycolmap's point triangulator: it needs a reconstruction whose image ids match
its feature database, and its track merging and bundle adjustment are what a known-pose
height prior does not need. OpenCV's SIFT, matcher and DLT are the library parts here;
the pair selection and the gates are the glue. A point seen in several pairs is kept
once per pair (its weight grows with the views that agree on it).
"""
from __future__ import annotations

import dataclasses
import logging
import time
from typing import Any

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError
from nerf_nav.nerf.capture import Capture, pixel_directions_cam

LOG = logging.getLogger(__name__)

#: OpenGL camera axes (x right, y up, z back) <-> OpenCV (x right, y down, z forward).
GL_TO_CV = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclasses.dataclass(frozen=True)
class PointsConfig:
    """Feature triangulation of `surface_points`."""

    n_features: int = doc_field(3000, "SIFT keypoints per view at most [-].")
    contrast_threshold: float = doc_field(
        0.01, "SIFT contrast threshold (OpenCV's default 0.04 keeps ~100 keypoints on a 320x240 regolith view) [-].")
    pairs_per_view: int = doc_field(6, "Partner views per view, most overlapping first [-].")
    min_overlap: float = doc_field(0.3, "Smallest share of a view's ground grid that lands in the partner view [-].")
    min_baseline_ratio: float = doc_field(0.05, "Smallest baseline / mean ground range of a pair [-].")
    ratio_test: float = doc_field(0.75, "Lowe's ratio between the best and second-best match [-].")
    max_epipolar_px: float = doc_field(1.0, "Largest Sampson distance to the known epipolar geometry [px].")
    max_reproj_px: float = doc_field(1.0, "Largest re-projection error of a triangulated point in either view [px].")
    min_angle_deg: float = doc_field(2.0, "Smallest triangulation angle [deg].")
    pixel_sigma_px: float = doc_field(0.5, "Keypoint position noise for the points' standard deviation [px].")
    min_sigma_m: float = doc_field(0.02, "Floor of a point's vertical standard deviation [m].")
    z_margin_m: float = doc_field(1.0, "Points may lie this far above / below the terrain's z bounds [m].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.n_features >= 8, n, "n_features", self.n_features, "must be >= 8")
        require(self.contrast_threshold > 0, n, "contrast_threshold", self.contrast_threshold, "must be > 0")
        require(self.pairs_per_view >= 1, n, "pairs_per_view", self.pairs_per_view, "must be >= 1")
        require(0 < self.min_overlap <= 1, n, "min_overlap", self.min_overlap, "must be in (0, 1]")
        require(self.min_baseline_ratio >= 0, n, "min_baseline_ratio", self.min_baseline_ratio, "must be >= 0")
        require(0 < self.ratio_test < 1, n, "ratio_test", self.ratio_test, "must be in (0, 1)")
        require(self.max_epipolar_px > 0, n, "max_epipolar_px", self.max_epipolar_px, "must be > 0")
        require(self.max_reproj_px > 0, n, "max_reproj_px", self.max_reproj_px, "must be > 0")
        require(0 < self.min_angle_deg < 90, n, "min_angle_deg", self.min_angle_deg, "must be in (0, 90)")
        require(self.pixel_sigma_px > 0, n, "pixel_sigma_px", self.pixel_sigma_px, "must be > 0")
        require(self.min_sigma_m > 0, n, "min_sigma_m", self.min_sigma_m, "must be > 0")
        require(self.z_margin_m >= 0, n, "z_margin_m", self.z_margin_m, "must be >= 0")


@dataclasses.dataclass
class SurfacePoints:
    """Triangulated ground points in the map frame.

    xyz (N, 3) float64 [m]; sigma_z (N,) standard deviation used for the height (the
    two-view error along the rays, an upper bound of the vertical one) [m]; views (N, 2)
    the capture frame indices of the pair that gave each point; stats: the capture's hash,
    counts and times.
    """

    xyz: np.ndarray
    sigma_z: np.ndarray
    views: np.ndarray
    stats: dict[str, Any]

    def __len__(self) -> int:
        return int(self.xyz.shape[0])


def _kmat(cap: Capture) -> np.ndarray:
    return cap.intrinsic_matrix()


def _projection(kmat: np.ndarray, c2w_gl: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P (3, 4), R_w2c (3, 3), t_w2c (3,)) of an OpenGL camera-to-world pose, OpenCV axes."""
    w2c = np.linalg.inv(c2w_gl @ GL_TO_CV)
    r, t = w2c[:3, :3], w2c[:3, 3]
    return kmat @ np.hstack([r, t[:, None]]), r, t


def _project(kmat: np.ndarray, r: np.ndarray, t: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (N, 2) (transforms.json convention) and z-depth (N,) of world points."""
    pc = pts @ r.T + t
    z = pc[:, 2]
    uv = (pc[:, :2] / np.where(np.abs(z) < 1e-9, 1e-9, z)[:, None]) * kmat[[0, 1], [0, 1]] + kmat[[0, 1], [2, 2]]
    return uv, z


def ground_grid(cap: Capture, index: int, n_side: int = 16) -> np.ndarray:
    """(M, 3) points where a coarse pixel grid of view `index` meets the mid-height plane."""
    step_u, step_v = max(1, cap.width // n_side), max(1, cap.height // n_side)
    dirs = pixel_directions_cam(cap.width, cap.height, cap.intrinsics, cap.distortion)[::step_v, ::step_u].reshape(-1, 3)
    c2w = cap.c2w[index]
    d = dirs @ c2w[:3, :3].T
    o = c2w[:3, 3]
    z_mid = 0.5 * (cap.aabb[0, 2] + cap.aabb[1, 2])
    down = d[:, 2] < -1e-6
    t = (z_mid - o[2]) / np.where(down, d[:, 2], -1.0)
    return (o + t[:, None] * d)[down]


def select_pairs(cap: Capture, indices: np.ndarray, cfg: PointsConfig) -> list[tuple[int, int]]:
    """View pairs (i < j, capture frame indices) with overlapping ground and enough baseline."""
    kmat = _kmat(cap)
    cams = [_projection(kmat, cap.c2w[i]) for i in indices]
    centres = cap.c2w[indices, :3, 3]
    chosen: set[tuple[int, int]] = set()
    for a, i in enumerate(indices):
        g = ground_grid(cap, int(i))
        if len(g) == 0:
            continue
        rng = float(np.linalg.norm(g - centres[a], axis=1).mean())
        scores = []
        for b, j in enumerate(indices):
            if a == b:
                continue
            if np.linalg.norm(centres[a] - centres[b]) < cfg.min_baseline_ratio * rng:
                continue
            _, r, t = cams[b]
            uv, z = _project(kmat, r, t, g)
            inside = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < cap.width) & (uv[:, 1] >= 0) & (uv[:, 1] < cap.height)
            share = float(inside.mean())
            if share >= cfg.min_overlap:
                scores.append((share, int(j)))
        scores.sort(key=lambda s: (-s[0], s[1]))
        for _, j in scores[: cfg.pairs_per_view]:
            chosen.add((min(int(i), j), max(int(i), j)))
    return sorted(chosen)


def _fundamental(kmat: np.ndarray, cam1, cam2) -> np.ndarray:
    _, r1, t1 = cam1
    _, r2, t2 = cam2
    r = r2 @ r1.T
    t = t2 - r @ t1
    tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    kinv = np.linalg.inv(kmat)
    return kinv.T @ tx @ r @ kinv


def sampson_px(f: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Sampson distance [px] of correspondences x1 <-> x2 (N, 2) under x2^T F x1 = 0."""
    h1 = np.hstack([x1, np.ones((len(x1), 1))])
    h2 = np.hstack([x2, np.ones((len(x2), 1))])
    fx1 = h1 @ f.T
    ftx2 = h2 @ f
    num = np.einsum("ij,ij->i", h2, fx1)
    den = fx1[:, 0] ** 2 + fx1[:, 1] ** 2 + ftx2[:, 0] ** 2 + ftx2[:, 1] ** 2
    return np.abs(num) / np.sqrt(np.maximum(den, 1e-18))


def surface_points(cap: Capture, cfg: PointsConfig | None = None, indices: np.ndarray | None = None) -> SurfacePoints:
    """Triangulate sparse ground points from the capture's views (default: its training split).

    Raises:
        InputError: fewer than two views, or no view pair overlaps.
    """
    import cv2  # local: only the capture path needs OpenCV

    cfg = cfg or PointsConfig()
    indices = cap.indices("train") if indices is None else np.asarray(indices, dtype=np.int64)
    if len(indices) < 2:
        raise InputError(f"surface points need at least two views, got {len(indices)}")
    if np.any(np.abs(cap.distortion) > 0):
        raise InputError("surface points assume an undistorted pinhole capture; this one has distortion "
                         f"{cap.distortion.tolist()}")
    t0 = time.perf_counter()
    kmat = _kmat(cap)
    cams = {int(i): _projection(kmat, cap.c2w[i]) for i in indices}
    # precise up-scaling: without it OpenCV's SIFT reports keypoints a quarter pixel off its own
    # integer-centre convention (it doubles the image first)
    sift = cv2.SIFT_create(nfeatures=cfg.n_features, contrastThreshold=cfg.contrast_threshold,
                           enable_precise_upscale=True)
    feats: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for i in indices:
        grey = cv2.cvtColor(cap.images[i], cv2.COLOR_RGB2GRAY)
        kps, desc = sift.detectAndCompute(grey, None)
        # OpenCV puts pixel centres at integers; transforms.json at +0.5.
        uv = np.array([k.pt for k in kps], dtype=np.float64).reshape(-1, 2) + 0.5
        feats[int(i)] = (uv, desc if desc is not None else np.zeros((0, 128), np.float32))
    t1 = time.perf_counter()
    pairs = select_pairs(cap, indices, cfg)
    if not pairs:
        raise InputError("surface points: no pair of views overlaps")
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    lo = cap.aabb[0] - np.array([0.0, 0.0, cfg.z_margin_m])
    hi = cap.aabb[1] + np.array([0.0, 0.0, cfg.z_margin_m])
    out_xyz, out_sig, out_views = [], [], []
    n_ratio = n_epi = 0
    cos_min = np.cos(np.radians(cfg.min_angle_deg))
    for i, j in pairs:
        (uv1, d1), (uv2, d2) = feats[i], feats[j]
        if len(d1) < 2 or len(d2) < 2:
            continue
        knn = matcher.knnMatch(d1, d2, k=2)
        good = [m[0] for m in knn if len(m) == 2 and m[0].distance < cfg.ratio_test * m[1].distance]
        n_ratio += len(good)
        if not good:
            continue
        q = np.array([m.queryIdx for m in good])
        tr = np.array([m.trainIdx for m in good])
        x1, x2 = uv1[q], uv2[tr]
        keep = sampson_px(_fundamental(kmat, cams[i], cams[j]), x1, x2) < cfg.max_epipolar_px
        n_epi += int(keep.sum())
        if not keep.any():
            continue
        x1, x2 = x1[keep], x2[keep]
        p1, r1, t1_ = cams[i]
        p2, r2, t2_ = cams[j]
        hom = cv2.triangulatePoints(p1, p2, x1.T.astype(np.float64), x2.T.astype(np.float64))
        w = hom[3]
        ok = np.abs(w) > 1e-12
        xyz = (hom[:3] / np.where(ok, w, 1.0)).T
        uvp1, z1 = _project(kmat, r1, t1_, xyz)
        uvp2, z2 = _project(kmat, r2, t2_, xyz)
        err = np.maximum(np.linalg.norm(uvp1 - x1, axis=1), np.linalg.norm(uvp2 - x2, axis=1))
        c1, c2 = cap.c2w[i, :3, 3], cap.c2w[j, :3, 3]
        v1, v2 = xyz - c1, xyz - c2
        n1, n2 = np.linalg.norm(v1, axis=1), np.linalg.norm(v2, axis=1)
        cosang = np.einsum("ij,ij->i", v1, v2) / np.maximum(n1 * n2, 1e-12)
        inside = np.all((xyz >= lo) & (xyz <= hi), axis=1)
        good_pt = ok & (z1 > 0) & (z2 > 0) & (err < cfg.max_reproj_px) & (cosang < cos_min) & inside
        if not good_pt.any():
            continue
        sin_ang = np.sqrt(np.maximum(1.0 - cosang[good_pt] ** 2, 1e-12))
        rng = 0.5 * (n1[good_pt] + n2[good_pt])
        sigma = np.maximum(cfg.pixel_sigma_px * rng / kmat[0, 0] / sin_ang, cfg.min_sigma_m)
        out_xyz.append(xyz[good_pt])
        out_sig.append(sigma)
        out_views.append(np.tile([i, j], (int(good_pt.sum()), 1)))
    t2 = time.perf_counter()
    xyz = np.concatenate(out_xyz) if out_xyz else np.zeros((0, 3))
    sig = np.concatenate(out_sig) if out_sig else np.zeros(0)
    views = np.concatenate(out_views).astype(np.int64) if out_views else np.zeros((0, 2), np.int64)
    stats = {
        "capture_hash": cap.meta.get("capture_hash"),
        "n_views": int(len(indices)),
        "n_pairs": len(pairs),
        "n_keypoints": int(sum(len(f[0]) for f in feats.values())),
        "n_ratio_matches": int(n_ratio),
        "n_epipolar_matches": int(n_epi),
        "n_points": int(len(xyz)),
        "median_sigma_z_m": float(np.median(sig)) if len(sig) else float("nan"),
        "features_s": t1 - t0,
        "match_triangulate_s": t2 - t1,
    }
    LOG.info("surface points: %d from %d pairs of %d views (median sigma %.3f m, %.0f s)", len(xyz), len(pairs),
             len(indices), stats["median_sigma_z_m"], t2 - t0)
    return SurfacePoints(xyz, sig, views, stats)


def height_errors(points: SurfacePoints, height_fn) -> np.ndarray:
    """Residuals z - h(x, y) [m] of the points against a height function of (N, 2) -> (N,)."""
    if len(points) == 0:
        return np.zeros(0)
    return points.xyz[:, 2] - np.asarray(height_fn(points.xyz[:, :2]), dtype=np.float64)

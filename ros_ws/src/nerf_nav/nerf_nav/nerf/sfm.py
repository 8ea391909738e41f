"""Camera poses from structure-from-motion with pycolmap (docs/method.md section 2).

The paper estimates its aerial poses with COLMAP (SIFT + incremental SfM). Here:
SIFT on every image, exhaustive matching, incremental mapping with the capture's
pinhole intrinsics held fixed (one shared camera). SfM recovers poses up to a
similarity; the reconstruction is brought into the map frame with the similarity
(Umeyama) that best maps the SfM camera centres onto the capture's camera positions
(the role GPS / site survey plays in practice), so the NeRF map stays in map metres.
The residual camera-centre RMSE after that alignment is the reported pose error.

Writes a new capture directory (same images/depth, SfM poses, unregistered frames
dropped) that `train_nerf` reads like any other.
"""
from __future__ import annotations

import json
import logging
import os
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from nerf_nav.errors import NerfNavError

LOG = logging.getLogger(__name__)

OPENCV_TO_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])


class SfmError(NerfNavError):
    """pycolmap is missing or the reconstruction failed."""


def umeyama(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Similarity (s, R, t) minimising sum |s R src_i + t - dst_i|^2; src, dst (N, 3)."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    xs, xd = src - mu_s, dst - mu_d
    cov = xd.T @ xs / len(src)
    u, sig, vt = np.linalg.svd(cov)
    d = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        d[2, 2] = -1
    r = u @ d @ vt
    var_s = (xs**2).sum() / len(src)
    s = float(np.trace(np.diag(sig) @ d) / var_s)
    t = mu_d - s * r @ mu_s
    return s, r, t


def _world_from_cam(image) -> np.ndarray:
    cfw = image.cam_from_world
    cfw = cfw() if callable(cfw) else cfw
    m = np.eye(4)
    m[:3, :4] = np.asarray(cfw.matrix())
    return np.linalg.inv(m)


def estimate_poses(capture_dir: str | Path, out_dir: str | Path, seed: int = 0, num_threads: int = -1) -> dict[str, Any]:
    """Run SfM on a capture and write `out_dir` with the aligned SfM poses.

    Returns statistics: n_images, registered, center_rmse_m, rotation_rmse_deg,
    scale, extract_s, match_s, mapping_s, total_s.

    Raises:
        SfmError: pycolmap not installed, or fewer than 3 images registered.
    """
    try:
        import pycolmap
    except ImportError as exc:
        raise SfmError("pycolmap is not installed: pip install pycolmap==4.2.1") from exc
    capture_dir, out_dir = Path(capture_dir), Path(out_dir)
    meta = json.loads((capture_dir / "transforms.json").read_text())
    if out_dir.exists():
        shutil.rmtree(out_dir)
    ws = out_dir / "colmap"
    ws.mkdir(parents=True)
    db = ws / "database.db"
    names = [Path(fr["file_path"]).name for fr in meta["frames"]]
    image_dir = capture_dir / Path(meta["frames"][0]["file_path"]).parent
    t0 = time.perf_counter()
    reader = pycolmap.ImageReaderOptions()
    reader.camera_model = "PINHOLE"
    reader.camera_params = ",".join(str(float(meta[k])) for k in ("fl_x", "fl_y", "cx", "cy"))
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.num_threads = num_threads
    pycolmap.extract_features(db, image_dir, image_names=names, camera_mode=pycolmap.CameraMode.SINGLE,
                              reader_options=reader, extraction_options=extraction, device=pycolmap.Device.cpu)
    t1 = time.perf_counter()
    pycolmap.match_exhaustive(db, device=pycolmap.Device.cpu)
    t2 = time.perf_counter()
    opts = pycolmap.IncrementalPipelineOptions()
    opts.ba_refine_focal_length = False
    opts.ba_refine_principal_point = False
    opts.ba_refine_extra_params = False
    opts.multiple_models = False
    opts.random_seed = seed
    opts.num_threads = num_threads
    recs = pycolmap.incremental_mapping(db, image_dir, ws / "sparse", opts)
    t3 = time.perf_counter()
    if not recs:
        raise SfmError(f"SfM failed on {capture_dir}: no reconstruction")
    rec = max(recs.values(), key=lambda r: r.num_reg_images())
    by_name = {img.name: img for img in rec.images.values() if img.has_pose}
    if len(by_name) < 3:
        raise SfmError(f"SfM registered only {len(by_name)} of {len(names)} images")
    idx = [i for i, n in enumerate(names) if n in by_name]
    true_c2w = np.array([np.asarray(meta["frames"][i]["transform_matrix"]) for i in idx])
    sfm_c2w = np.array([_world_from_cam(by_name[names[i]]) for i in idx])  # OpenCV axes
    s, r, t = umeyama(sfm_c2w[:, :3, 3], true_c2w[:, :3, 3])
    aligned = []
    rot_err = []
    for k, m in enumerate(sfm_c2w):
        c2w = np.eye(4)
        c2w[:3, :3] = r @ m[:3, :3]
        c2w[:3, 3] = s * r @ m[:3, 3] + t
        c2w = c2w @ OPENCV_TO_OPENGL
        aligned.append(c2w)
        dr = c2w[:3, :3].T @ true_c2w[k, :3, :3]
        rot_err.append(np.degrees(np.arccos(np.clip((np.trace(dr) - 1) / 2, -1, 1))))
    aligned = np.array(aligned)
    rmse = float(np.sqrt(np.mean(np.sum((aligned[:, :3, 3] - true_c2w[:, :3, 3]) ** 2, -1))))
    frames = []
    for k, i in enumerate(idx):
        fr = dict(meta["frames"][i])
        fr["transform_matrix"] = aligned[k].tolist()
        frames.append(fr)
    new_meta = dict(meta, frames=frames, poses="sfm (pycolmap, similarity-aligned to the capture positions)")
    for sub in {Path(fr["file_path"]).parts[0] for fr in frames} | {Path(fr.get("depth_file_path", "x/x")).parts[0] for fr in frames}:
        if (capture_dir / sub).exists():
            os.symlink((capture_dir / sub).resolve(), out_dir / sub)
    (out_dir / "transforms.json").write_text(json.dumps(new_meta, indent=1))
    stats = {
        "n_images": len(names),
        "registered": len(idx),
        "center_rmse_m": rmse,
        "rotation_rmse_deg": float(np.sqrt(np.mean(np.square(rot_err)))),
        "scale": s,
        "extract_s": t1 - t0,
        "match_s": t2 - t1,
        "mapping_s": t3 - t2,
        "total_s": t3 - t0,
    }
    LOG.info("SfM: %d/%d registered, centre RMSE %.3f m, %.0f s", len(idx), len(names), rmse, t3 - t0)
    return stats

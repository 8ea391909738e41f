"""Evaluation of a NeRF map on held-out aerial views (docs/method.md section 2).

PSNR and SSIM (Gaussian 11 x 11 window, sigma 1.5, pytorch-msssim, data range 1) of
the renders of the capture's "test" frames, depth error against the true z-depth,
model file size, training wall time and the CPU. LPIPS is not computed: every LPIPS
package downloads an AlexNet/VGG backbone, which this environment cannot.
"""
from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import numpy as np
import torch

from nerf_nav.machine import cpu_model
from nerf_nav.nerf.capture import Capture, pixel_directions_cam

LOG = logging.getLogger(__name__)

LPIPS_NOTE = "not computed: every LPIPS package downloads an AlexNet/VGG backbone (no network here)"


def psnr(pred: np.ndarray, gt: np.ndarray) -> float:
    """PSNR [dB] of images in [0, 1] (any shape, same for both)."""
    mse = float(np.mean((np.asarray(pred, np.float64) - np.asarray(gt, np.float64)) ** 2))
    return 10.0 * math.log10(1.0 / max(mse, 1e-12))


def ssim(pred: np.ndarray, gt: np.ndarray) -> float:
    """SSIM of (H, W, 3) images in [0, 1]; Gaussian window 11 / sigma 1.5 (pytorch-msssim)."""
    from pytorch_msssim import ssim as _ssim

    a = torch.from_numpy(np.ascontiguousarray(pred, np.float32)).permute(2, 0, 1)[None]
    b = torch.from_numpy(np.ascontiguousarray(gt, np.float32)).permute(2, 0, 1)[None]
    return float(_ssim(a, b, data_range=1.0, size_average=True, win_size=11, win_sigma=1.5))


def cpu_name() -> str:
    """CPU model string and the core count, with torch's thread count."""
    import os

    return f"{cpu_model()} ({os.cpu_count()} cores, torch threads {torch.get_num_threads()})"


def evaluate_map(nerf_map, capture: Capture, split: str = "test", depth_mode: str = "expected") -> dict[str, Any]:
    """Render every frame of `split` and compare with the capture.

    Returns a dict: psnr_db, ssim (whole images), depth_mae_m, depth_median_ae_m,
    depth_rel_mae (MAE / mean true depth) over pixels whose true surface point lies in
    the map AABB, depth_mae_all_pixels_m (every pixel with a depth, horizon included),
    n_views, per_view (list), and `renders` (pred rgb/depth arrays and indices, for
    figures; not JSON).
    """
    idx = capture.indices(split)
    if idx.size == 0:
        raise ValueError(f"capture has no frames in split {split!r}")
    k = capture.intrinsic_matrix()
    rgb, depth = nerf_map.render_views(capture.c2w[idx], k, capture.width, capture.height, depth_mode, capture.distortion)
    per_view = []
    abs_err, true_d, abs_err_all = [], [], []
    dirs_cam = pixel_directions_cam(capture.width, capture.height, capture.intrinsics, capture.distortion)
    lo, hi = capture.aabb[0, :2], capture.aabb[1, :2]
    for n, i in enumerate(idx):
        gt = capture.images[i].astype(np.float32) / 255.0
        row = {"frame": int(i), "psnr_db": psnr(rgb[n], gt), "ssim": ssim(rgb[n], gt)}
        if capture.depths is not None:
            dg = capture.depths[i]
            both = np.isfinite(dg) & np.isfinite(depth[n])
            if both.any():
                abs_err_all.append(np.abs(depth[n][both] - dg[both]))
            # depth error where the true surface point lies inside the map AABB
            pts = capture.c2w[i, :3, 3] + np.nan_to_num(dg)[..., None] * (dirs_cam @ capture.c2w[i, :3, :3].T)
            in_map = ((pts[..., :2] >= lo) & (pts[..., :2] <= hi)).all(-1)
            ok = both & in_map
            if ok.any():
                e = np.abs(depth[n][ok] - dg[ok])
                abs_err.append(e)
                true_d.append(dg[ok])
                row["depth_mae_m"] = float(e.mean())
            row["in_map_frac"] = float((np.isfinite(dg) & in_map).mean())
            row["depth_miss_frac"] = float((np.isfinite(dg) & in_map & ~np.isfinite(depth[n])).sum() / max(1, (np.isfinite(dg) & in_map).sum()))
        per_view.append(row)
    out: dict[str, Any] = {
        "psnr_db": float(np.mean([r["psnr_db"] for r in per_view])),
        "ssim": float(np.mean([r["ssim"] for r in per_view])),
        "n_views": int(idx.size),
        "split": split,
        "lpips": LPIPS_NOTE,
        "per_view": per_view,
        "renders": {"indices": idx, "rgb": rgb, "depth": depth},
    }
    if abs_err:
        e = np.concatenate(abs_err)
        out["depth_mae_m"] = float(e.mean())
        out["depth_median_ae_m"] = float(np.median(e))
        out["depth_rel_mae"] = float(e.mean() / np.concatenate(true_d).mean())
        out["depth_mae_all_pixels_m"] = float(np.concatenate(abs_err_all).mean())
    return out


def comparison_figure(capture: Capture, renders: dict[str, Any], path: str | Path, n_views: int = 3, title: str = "") -> None:
    """PNG: per held-out view, GT rgb | NeRF rgb | GT depth | NeRF depth | |depth error|."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    idx = renders["indices"]
    pick = np.linspace(0, len(idx) - 1, min(n_views, len(idx))).round().astype(int)
    fig, axes = plt.subplots(len(pick), 5, figsize=(17, 2.9 * len(pick)), squeeze=False)
    for row, n in enumerate(pick):
        i = idx[n]
        gt = capture.images[i]
        pr = renders["rgb"][n]
        dg = capture.depths[i] if capture.depths is not None else np.full(gt.shape[:2], np.nan)
        dp = np.where(np.isfinite(renders["depth"][n]), renders["depth"][n], np.nan)
        finite = dg[np.isfinite(dg)]
        vmin, vmax = (np.percentile(finite, [2, 98]) if finite.size else (0, 1))
        err_max = max(1.0, 0.01 * float(np.median(finite))) if finite.size else 1.0  # 1 % of the range
        p = psnr(pr, gt.astype(np.float32) / 255)
        panels = [
            (gt, f"held-out frame {i}: ground truth", {}),
            (pr, f"NeRF render ({p:.1f} dB)", {}),
            (dg, "true depth [m]", {"cmap": "viridis", "vmin": vmin, "vmax": vmax}),
            (dp, "NeRF depth [m]", {"cmap": "viridis", "vmin": vmin, "vmax": vmax}),
            (np.abs(dp - dg), "|depth error| [m]", {"cmap": "magma", "vmin": 0, "vmax": err_max}),
        ]
        for col, (img, name, kw) in enumerate(panels):
            ax = axes[row, col]
            im = ax.imshow(img, **kw)
            ax.set_title(name, fontsize=9)
            ax.axis("off")
            if col >= 2:
                fig.colorbar(im, ax=ax, fraction=0.035)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def json_ready(metrics: dict[str, Any]) -> dict[str, Any]:
    """Copy of the metrics without the render arrays (for json.dump)."""
    return {k: v for k, v in metrics.items() if k != "renders"}

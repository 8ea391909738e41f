"""Hazard features of the NeRF map: geometry a linear cost model can use.

The paper regresses cost on each feature ray's colour and depth. A rock field's
signature in a NeRF is the *spread* of its heights over a few metres, and a spread is
not linear in the heights themselves, so a linear fit on raw rays cannot express it.
These features are that spread, computed once per map from the feature raster Phi
(every cell's N_rays downward rays on a sub-metre patch, colour then depth):

    rough_cell   std of the cell's ray heights about their least-squares plane   [m]
                 (sub-cell relief; a plane, i.e. slope, is not roughness)
    rough_win    mean of rough_cell over a window_m x window_m window               [m]
    relief_win   RMS over the window of the cell heights minus their Gaussian
                 (sigma = window_m / 2) smoothing: metre-scale bumps                [m]
    texture_win  mean over the window of each cell's ray grey std                   [0..1]

The window aggregates are what carries the field: single cells are noisy at the
map's 0.5 m height resolution, a 5 m window is not (docs/planning.md, "NeRF hazard
features"). Each feature is returned as is; `standardise` z-scores them over the map.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from nerf_nav.errors import InputError
from nerf_nav.planning.clusters import feature_rays

NAMES = ("rough_cell", "rough_win", "relief_win", "texture_win")


def _plane_residual_std(h: np.ndarray) -> np.ndarray:
    """(..., k*k) heights on a k x k lattice -> std about their least-squares plane (...,)."""
    n = h.shape[-1]
    k = int(round(np.sqrt(n)))
    if k * k != n or k < 2:
        return np.std(h, axis=-1)
    a = np.arange(k) - (k - 1) / 2.0
    yy, xx = np.meshgrid(a, a, indexing="ij")
    design = np.stack([np.ones(n), xx.ravel(), yy.ravel()], 1)  # (n, 3)
    proj = design @ np.linalg.pinv(design)  # hat matrix (n, n)
    r = h - h @ proj.T
    return np.sqrt(np.mean(r * r, axis=-1))


def hazard_features(features: np.ndarray, cell_size_m: float, window_m: float = 5.0) -> np.ndarray:
    """(H, W, 4 N_rays) NeRF feature raster -> (H, W, len(NAMES)) float32 hazard features.

    Raises:
        InputError: wrong layout, non-finite values, or a bad cell/window size.
    """
    if not (np.isfinite(cell_size_m) and cell_size_m > 0 and np.isfinite(window_m) and window_m > 0):
        raise InputError(f"hazard_features: cell_size_m={cell_size_m} and window_m={window_m} must be finite and > 0")
    rays = feature_rays(features, np.float64, min_rays=1, ndim=3, who="hazard_features")
    if not np.all(np.isfinite(rays)):
        raise InputError("hazard_features: features hold NaN/inf")
    height = -rays[..., 3]  # depth below the feature camera -> height (up to a constant)
    grey = rays[..., :3].mean(axis=-1)
    rough_cell = _plane_residual_std(height)
    win = max(1, int(round(window_m / cell_size_m)))
    rough_win = ndimage.uniform_filter(rough_cell, win, mode="nearest")
    z = height.mean(axis=-1)
    bumps = z - ndimage.gaussian_filter(z, max(window_m / 2.0 / cell_size_m, 0.5), mode="nearest")
    relief_win = np.sqrt(np.maximum(ndimage.uniform_filter(bumps * bumps, win, mode="nearest"), 0.0))
    texture_win = ndimage.uniform_filter(grey.std(axis=-1), win, mode="nearest")
    return np.stack([rough_cell, rough_win, relief_win, texture_win], -1).astype(np.float32)


def with_hinges(z: np.ndarray, knots: tuple[float, ...] = (1.0, 2.0)) -> np.ndarray:
    """Append max(0, rough_win - k) for each knot k to z-scored features (..., len(NAMES)).

    With non-negative weights the fitted cost is then a monotone piecewise-linear
    function of the 5 m roughness: the capture's dense centre is somewhat rougher in
    the NeRF everywhere, a rock field much rougher, and one slope cannot fit both.
    """
    rw = z[..., NAMES.index("rough_win")]
    return np.concatenate([z, np.stack([np.maximum(rw - k, 0.0) for k in knots], -1)], -1).astype(np.float32)


def standardise(f: np.ndarray) -> np.ndarray:
    """Z-score each feature over all cells (a constant feature becomes 0)."""
    f = np.asarray(f, np.float64)
    flat = f.reshape(-1, f.shape[-1])
    mu, sd = flat.mean(0), flat.std(0)
    return ((f - mu) / np.where(sd > 0, sd, 1.0)).astype(np.float32)

"""Terrain clusters of the global map (docs/method.md section 7, step 3).

The paper segments a top-down render with Segment Anything; its weights cannot be
downloaded here, so this module segments unsupervised on per-cell features of the
top-down RGB + height render:

    albedo     = G_s * gray                                    [0..1]
    texture    = sqrt(G_s * gray^2 - (G_s * gray)^2)           [0..1] local std of gray
    slope      = |grad(G_s * height)|                          [m/m]
    roughness  = sqrt(G_s * (height - G_s * height)^2)         [m]

with G_s a Gaussian of std feature_sigma_m. Each feature is standardised (z-score
over the map) and weighted. Methods:

- 'kmeans' (default, chosen by measurement, see docs/planning.md): k-means
  (scipy's kmeans2, k-means++ seeding, seeded RNG) on the weighted features into n_clusters classes,
  then each class is split into 8-connected components and components smaller than
  min_cluster_area_m2 are merged into the nearest larger component.
- 'felzenszwalb': scikit-image's graph segmentation of the
  3-channel image (albedo, texture, roughness) rescaled to [0, 1], then the same
  small-component merge.

Labels are int32 0..K-1, row i along map y, column j along map x (grid layout).
"""
from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
from scipy import ndimage

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError


@dataclasses.dataclass(frozen=True)
class ClusterConfig:
    """Parameters of the unsupervised terrain segmentation."""

    method: str = doc_field("kmeans", "'kmeans' (features + k-means + connected components) or 'felzenszwalb'")
    n_clusters: int = doc_field(4, "k-means classes [count]")
    feature_sigma_m: float = doc_field(3.0, "Gaussian std of the local feature window [m]")
    # Weights chosen on the NeRF renders (scripts/eval_clusters.py, docs/planning.md): the NeRF's
    # colour texture also rises wherever the drone flew low (capture density), while the
    # height roughness of its depth follows the rocks, so roughness leads.
    w_albedo: float = doc_field(0.1, "weight of the standardised albedo feature [-]")
    w_texture: float = doc_field(0.3, "weight of the standardised texture (local grey std) feature [-]")
    w_slope: float = doc_field(0.3, "weight of the standardised slope feature [-]")
    w_rough: float = doc_field(1.0, "weight of the standardised height roughness feature [-]")
    split_connected: bool = doc_field(True, "split every class into 8-connected components (spatial clusters) [-]")
    min_cluster_area_m2: float = doc_field(200.0, "components smaller than this are merged into the nearest larger one [m^2]")
    kmeans_iters: int = doc_field(30, "k-means Lloyd iterations [count]")
    kmeans_max_samples: int = doc_field(20000, "k-means is fitted on at most this many random cells, then all are assigned [count]")
    felzenszwalb_scale: float = doc_field(1000.0, "felzenszwalb scale (larger = bigger segments) [-]")
    seed: int = doc_field(0, "seed of the k-means RNG [-]")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.method in ("kmeans", "felzenszwalb"), n, "method", self.method, "'kmeans' or 'felzenszwalb'")
        require(isinstance(self.n_clusters, int) and self.n_clusters >= 1, n, "n_clusters", self.n_clusters, "int >= 1")
        require(math.isfinite(self.feature_sigma_m) and self.feature_sigma_m > 0, n, "feature_sigma_m",
                self.feature_sigma_m, "must be finite and > 0")
        for f in ("w_albedo", "w_texture", "w_slope", "w_rough", "min_cluster_area_m2", "felzenszwalb_scale"):
            v = getattr(self, f)
            require(math.isfinite(v) and v >= 0, n, f, v, "must be finite and >= 0")
        require(isinstance(self.kmeans_iters, int) and self.kmeans_iters >= 1, n, "kmeans_iters", self.kmeans_iters, ">= 1")
        require(isinstance(self.kmeans_max_samples, int) and self.kmeans_max_samples >= self.n_clusters, n,
                "kmeans_max_samples", self.kmeans_max_samples, ">= n_clusters")


def terrain_features(rgb: np.ndarray, height: np.ndarray, resolution_m: float, sigma_m: float,
                     cell_texture: np.ndarray | None = None) -> np.ndarray:
    """(H, W, 4) float32 [albedo, texture, slope, roughness] (see module docstring for units).

    cell_texture: optional (H, W) grey std *within* each cell from a finer render; when
    given, texture = G_s * cell_texture (sub-cell rocks are invisible at cell resolution).
    """
    gray = rgb.mean(axis=2)
    s = sigma_m / resolution_m
    g_mean = ndimage.gaussian_filter(gray, s)
    if cell_texture is not None:
        texture = ndimage.gaussian_filter(np.asarray(cell_texture, dtype=np.float64), s)
    else:
        texture = np.sqrt(np.maximum(ndimage.gaussian_filter(gray * gray, s) - g_mean ** 2, 0.0))
    h_s = ndimage.gaussian_filter(height, s)
    gy, gx = np.gradient(h_s, resolution_m)
    slope = np.hypot(gx, gy)
    rough = np.sqrt(ndimage.gaussian_filter((height - h_s) ** 2, s))
    return np.stack([g_mean, texture, slope, rough], axis=-1).astype(np.float32)


def _kmeans(x: np.ndarray, k: int, iters: int, rng: np.random.Generator, max_samples: int) -> np.ndarray:
    """k-means (scipy's kmeans2: k-means++ seeding, Lloyd iterations) fitted on a random subsample
    of the rows; returns the label of every row (nearest centre, scipy's vq)."""
    from scipy.cluster.vq import kmeans2, vq

    n = x.shape[0]
    sub = x if n <= max_samples else x[rng.choice(n, max_samples, replace=False)]
    with warnings.catch_warnings():  # an empty cluster keeps its centre (missing="warn"): not an error here
        warnings.simplefilter("ignore", UserWarning)
        centers, _ = kmeans2(sub, k, iter=iters, minit="++", missing="warn", seed=rng)
    return vq(x, centers, check_finite=False)[0]


def _merge_small(labels: np.ndarray, min_cells: int, split: bool) -> np.ndarray:
    """Split classes into 8-connected components (if split) and merge small ones into the nearest big one."""
    if split:
        comp = np.zeros(labels.shape, np.int64)
        nxt = 0
        for c in np.unique(labels):  # loop over classes (few), not cells
            cc, n = ndimage.label(labels == c, structure=np.ones((3, 3)))
            comp[cc > 0] = cc[cc > 0] + nxt
            nxt += n
        comp -= 1
    else:
        comp = labels.astype(np.int64)
    sizes = np.bincount(comp.ravel())
    small = sizes[comp] < min_cells
    if np.any(small) and not np.all(small):
        _, (ii, jj) = ndimage.distance_transform_edt(small, return_indices=True)
        comp = comp[ii, jj]
    _, out = np.unique(comp, return_inverse=True)
    return out.reshape(labels.shape).astype(np.int32)


def segment_terrain(rgb: np.ndarray, height: np.ndarray, resolution_m: float,
                    config: ClusterConfig | None = None, cell_texture: np.ndarray | None = None) -> np.ndarray:
    """Unsupervised clusters of a top-down render.

    Args:
        rgb: (H, W, 3) float in [0, 1] top-down colour (grid layout).
        height: (H, W) terrain height [m].
        resolution_m: cell size [m].
        cell_texture: optional (H, W) grey std within each cell of a finer top-down render
            (see ``cell_texture_from_fine``); strongly recommended when rocks are smaller
            than a cell (the simulator's rock fields are invisible at 1 m per pixel).
    Returns:
        (H, W) int32 labels 0..K-1.
    Raises:
        InputError: shape mismatch or NaN/inf.
    """
    config = config or ClusterConfig()
    rgb = np.asarray(rgb, dtype=np.float64)
    height = np.asarray(height, dtype=np.float64)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or height.shape != rgb.shape[:2]:
        raise InputError(f"segment_terrain: need rgb (H, W, 3) and height (H, W), got {rgb.shape}, {height.shape}")
    if not (np.all(np.isfinite(rgb)) and np.all(np.isfinite(height))):
        raise InputError("segment_terrain: rgb or height holds NaN/inf")
    if cell_texture is not None and (np.shape(cell_texture) != height.shape or not np.all(np.isfinite(cell_texture))):
        raise InputError(f"segment_terrain: cell_texture must be finite (H, W)={height.shape}, got {np.shape(cell_texture)}")
    if not (math.isfinite(resolution_m) and resolution_m > 0):
        raise InputError(f"resolution_m={resolution_m!r}: must be finite and > 0")
    f = terrain_features(rgb, height, resolution_m, config.feature_sigma_m, cell_texture).astype(np.float64)
    std = f.reshape(-1, 4).std(axis=0)
    f = (f - f.reshape(-1, 4).mean(axis=0)) / np.where(std > 1e-12, std, 1.0)
    f *= np.array([config.w_albedo, config.w_texture, config.w_slope, config.w_rough])
    min_cells = max(1, int(round(config.min_cluster_area_m2 / resolution_m ** 2)))
    h, w = height.shape
    if config.method == "kmeans":
        rng = np.random.default_rng(config.seed)
        lab = _kmeans(f.reshape(-1, 4), config.n_clusters, config.kmeans_iters, rng,
                      config.kmeans_max_samples).reshape(h, w)
        return _merge_small(lab, min_cells, config.split_connected)
    from skimage import segmentation

    img = f[..., [0, 1, 3]]
    img = (img - img.min(axis=(0, 1))) / np.maximum(np.ptp(img, axis=(0, 1)), 1e-12)
    lab = segmentation.felzenszwalb(img, scale=config.felzenszwalb_scale, sigma=0.8, min_size=min_cells)
    return _merge_small(lab, min_cells, False)


def cell_texture_from_fine(gray_fine: np.ndarray, factor: int) -> np.ndarray:
    """(H*f, W*f) fine grey image -> (H, W) std of grey within each f x f block (one cell)."""
    g = np.asarray(gray_fine, dtype=np.float64)
    if g.ndim != 2 or factor < 1 or g.shape[0] % factor or g.shape[1] % factor:
        raise InputError(f"cell_texture_from_fine: shape {g.shape} not a multiple of factor {factor}")
    h, w = g.shape[0] // factor, g.shape[1] // factor
    return g.reshape(h, factor, w, factor).std(axis=(1, 3))


def feature_rays(features: np.ndarray, dtype=np.float32, min_rays: int = 1, ndim: int | None = None,
                 who: str = "feature_rays") -> np.ndarray:
    """(..., 4 N_rays) NeRF features -> a copy shaped (..., N_rays, 4), each ray [r, g, b, d].

    The one place that knows Phi(x)'s layout (nerf/map.py: rays side by side, each
    colour then depth). `ndim` (of the input) and `min_rays` are checked, with `who`
    named in the error.
    """
    f = np.array(features, dtype=dtype)
    if (ndim is not None and f.ndim != ndim) or f.ndim < 1 or f.shape[-1] % 4 or f.shape[-1] < 4 * min_rays:
        dims = "" if ndim is None else f"{ndim}-D "
        raise InputError(f"{who}: need a {dims}(..., 4*N_rays) array with N_rays >= {min_rays}, got {f.shape}")
    return f.reshape(*f.shape[:-1], -1, 4)


def cell_texture_from_features(features: np.ndarray) -> np.ndarray:
    """(H, W, 4 N_rays) NeRF features [r, g, b, d] per ray -> (H, W) grey std over each cell's rays.

    The N_rays downward rays of Phi(x) sample the cell on a sub-metre patch, so their
    grey spread is the sub-cell texture that `cell_texture_from_fine` gets from a
    fine render, at no extra rendering cost.
    """
    rays = feature_rays(features, np.float64, min_rays=2, ndim=3, who="cell_texture_from_features")
    return rays[..., :3].mean(axis=3).std(axis=2)


def best_cluster_iou(labels: np.ndarray, mask: np.ndarray) -> float:
    """Largest IoU between one cluster (labels == k) and a boolean mask (e.g. the rock field)."""
    labels = np.asarray(labels)
    mask = np.asarray(mask, dtype=bool)
    if labels.shape != mask.shape:
        raise InputError(f"best_cluster_iou: labels {labels.shape} and mask {mask.shape} differ")
    if not mask.any():
        return 0.0
    _, lab = np.unique(labels, return_inverse=True)
    lab = lab.ravel()
    m = mask.ravel()
    inter = np.bincount(lab[m], minlength=lab.max() + 1)
    size = np.bincount(lab, minlength=lab.max() + 1)
    union = size + m.sum() - inter
    return float(np.max(inter / union))

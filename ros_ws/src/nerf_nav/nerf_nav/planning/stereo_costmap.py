"""Stereo pair -> local traversability costmap (docs/method.md section 4, AutoNav/GESTALT style).

Pipeline (all vectorised, no Python loop over cells or pixels):

1. ``disparity``: OpenCV StereoSGBM on the rectified pair -> float32 disparity [px]
   (<= 0 means invalid).
2. ``points_from_disparity``: depth Z = fx * B / d [m] (pinhole, rectified pair), then
   X = (u - cx) Z / fx, Y = (v - cy) Z / fy in the left camera's optical frame
   (x right, y down, z forward), then ``T_base_cam`` (4x4, optical -> base_link) gives
   points in base_link (x forward, y left, z up). Pixels with d <= 0 or Z > max_depth_m
   are dropped.
3. ``grid_from_points``: a grid of ``cell_size_m`` cells, ``d_thresh_m`` ahead by
   ``2 d_thresh_m`` across, rover at the middle of the near edge: grid origin
   (0, -d_thresh_m) in base_link, yaw 0. Per cell with n >= min_points points, a
   least-squares plane z = a x + b y + c is fitted in metres (coordinates centred on the
   cell's point mean for conditioning):
       slope      = sqrt(a^2 + b^2)                [m/m, rise over run, = tan(incline)]
       roughness  = sqrt(mean((z - plane)^2))      [m, residual RMS about the plane]
       step       = q_hi(z - plane) - q_lo(z - plane)   [m, robust peak-to-peak residual]
       cost       = w_slope * slope_x + w_rough * rough_x + w_step * step_x   [cost units]
   where the _x terms are what the stereo noise at the cell's range r does not explain:
       slope_x = sqrt(max(0, slope^2 - (noise_slope_per_m r)^2)),
       rough_x = max(0, roughness - (noise_rough_m + noise_rough_per_m r)),
       step_x  = max(0, step - (noise_step_m + noise_step_per_m r)).
   Depth noise grows with range, so on rock-free ground the raw terms grow about
   linearly with r (measured on the simulator, docs/planning.md: the raw cost of benign
   ground goes from 0.6 at 2 m to 4.8 at 20 m, true cost 0.15; medians: slope noise
   0.016 r, roughness 0.002 + 0.003 r, step 0.012 + 0.0085 r [m]). The defaults are 0
   (raw terms, the paper's): with the measured medians subtracted the closed loop was
   worse (the rock fields' contrast at range went too), see docs/planning.md.
   and cost = lethal_cost when step >= lethal_step_height_m + lethal_step_per_m * range
   (a rock taller than the rover's clearance; the threshold grows with the cell's
   distance from base_link because stereo height noise does) or slope >= max_slope. Costs are clipped to
   [0, lethal_cost]. Cells with fewer than min_points points, or whose points are
   degenerate for a plane fit (collinear), are NaN (unknown).
   Image-contrast channel (``contrast_layer``): per cell, the coefficient of variation
   of the grey level of the stereo-valid left-image pixels that land in it,
       contrast = std(grey) / mean(grey)               [-]
   A rock field at a low sun is a field of small shadows and lit faces: its cells'
   grey level varies far more than regolith's, and this is visible at 5-15 m where
   the 320x240 rig's height noise hides 0.1-0.2 m rocks (docs/planning.md, "Sensor
   model"). With w_contrast > 0 it adds
       w_contrast * clip((contrast - contrast_floor) / (contrast_full - contrast_floor), 0, 1)
   to the geometric cost of the cell (never lethal by itself: shadows are not
   obstacles, only evidence of them: the sum is capped at lethal_cost - 0.1). Needs >= min_points pixels like the plane fit.
   Contrast needs no depth precision, only the pixel's cell, so it reaches further
   than the plane fit (contrast_max_depth_m): a cell beyond max_depth_m that only the
   contrast layer sees gets far_ground_cost plus its contrast term.
   Pooling (contrast_window_cells = k > 1): the term uses the mean contrast of the
   known cells in the k x k window around the cell instead of the cell's own. A rock
   field is an area of many shadowed cells while regolith's high-contrast cells are
   isolated noise, so the window mean tells them apart at range far better
   (docs/planning.md, "Sensor model"). Unknown cells stay unknown, and the lethal
   rule below keeps each cell's own contrast: a rock is a cell, a field an area.
   Fusion (off by default, contrast_lethal = 0): a step that alone is too low to be
   lethal (>= fused_step_ratio of the lethal step at the cell's range) is lethal where
   the contrast is >= contrast_lethal. On medium rocks (0.15, 0.3) raises the lethal
   recall within 10 m from 0.07 to 0.66 at precision 0.67, but it also marks 10 % of a
   passable small-rock field lethal, which walls in a rover whose global plan crosses
   it (docs/planning.md, "Sensor model").
   Rock classifier (off by default, rock_model): a logistic score of three per-cell inputs
   and the sun,
       score = rock_bias + rock_w_step_ratio * step_ratio + rock_w_contrast * contrast
               + rock_w_contrast_pooled * mean contrast of the rock_window_cells window
               + rock_w_sun_shadow / tan(sun_elevation_deg),
   with step_ratio = step / lethal step at the cell's range, decides lethal (score >= 0)
   instead of the step and fused rules, on every cell that has all three inputs; a slope
   >= max_slope stays lethal. The weights are fitted on simulated training sites by
   scripts/bench_rock_model.py (nerf_nav.eval.rock_model; docs/planning.md, "The rock
   classifier"), which also scores them on generated sites it never saw.
4. ``grid_to_map``: the same grid re-posed in ``map`` with the rover pose.

The authors' code used cell indices as metres for the gradient; here every quantity is
in metres and the slope is dimensionless.
"""
from __future__ import annotations

import dataclasses
import logging
import math
from typing import NamedTuple

import cv2
import numpy as np
from scipy.ndimage import uniform_filter

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError
from nerf_nav.planning.camera_mount import optical_to_base_transform  # noqa: F401 - re-exported
from nerf_nav.planning.grid import Grid2D

logger = logging.getLogger(__name__)


@dataclasses.dataclass(frozen=True)
class StereoCostmapConfig:
    """Parameters of the stereo local costmap (docs/method.md section 4)."""

    cell_size_m: float = doc_field(1.0, "edge of one local costmap cell [m]")
    d_thresh_m: float = doc_field(20.0, "grid extent ahead of the rover; the grid is d_thresh ahead x 2*d_thresh across [m]")
    # 10 m: beyond it the 320x240 rig's height noise is as large as a rock field's signal
    # (docs/planning.md, "noise vs range"); with 25 m the KRR learnt range noise and the
    # closed loop on small_rocks cost 2-3x more (measured, docs/planning.md).
    max_depth_m: float = doc_field(10.0, "points with depth (optical z) beyond this are dropped [m]")
    min_points: int = doc_field(10, "cells with fewer 3-D points are unknown (NaN) [count]")
    w_slope: float = doc_field(1.0, "weight of the plane-fit slope (rise over run) [cost units per m/m]")
    w_rough: float = doc_field(20.0, "weight of the roughness (residual RMS about the plane) [cost units per m]")
    w_step: float = doc_field(10.0, "weight of the step height (robust peak-to-peak residual) [cost units per m]")
    noise_slope_per_m: float = doc_field(0.0, "stereo slope noise per metre of range, removed in quadrature [m/m per m]")
    noise_rough_m: float = doc_field(0.0, "stereo roughness noise at zero range, subtracted [m]")
    noise_rough_per_m: float = doc_field(0.0, "stereo roughness noise growth per metre of range, subtracted [m/m]")
    noise_step_m: float = doc_field(0.0, "stereo step noise at zero range, subtracted [m]")
    noise_step_per_m: float = doc_field(0.0, "stereo step noise growth per metre of range, subtracted [m/m]")
    lethal_step_height_m: float = doc_field(0.12, "step height at or above which a cell is lethal, at zero range [m] (sim clearance)")
    lethal_step_per_m: float = doc_field(0.01, "the lethal step threshold grows by this per metre of cell range (stereo noise) [m/m]")
    drop_beyond_disparity_range: bool = doc_field(True, "drop pixels whose flat-ground disparity exceeds the SGBM search range [-]")
    max_slope: float = doc_field(1.0, "plane slope at or above which a cell is lethal [m/m] (1.0 = 45 deg)")
    lethal_cost: float = doc_field(10.0, "cost of a lethal cell; also the clip limit of every cost [cost units]")
    step_quantile: float = doc_field(0.95, "quantile of the height above (and 1-q below) the local ground plane for the step [fraction]")
    ground_window_cells: int = doc_field(5, "the local ground plane for the step is fitted on this k x k window of cells, odd [cells]")
    sgbm_min_disparity: int = doc_field(0, "StereoSGBM minDisparity [px]")
    sgbm_num_disparities: int = doc_field(96, "StereoSGBM numDisparities, multiple of 16 [px]; min depth = fx*B/num")
    sgbm_block_size: int = doc_field(5, "StereoSGBM blockSize, odd [px]")
    sgbm_p1: int = doc_field(8, "StereoSGBM P1 per channel per block pixel: P1 = sgbm_p1 * cn * block^2 [-]")
    sgbm_p2: int = doc_field(32, "StereoSGBM P2 per channel per block pixel: P2 = sgbm_p2 * cn * block^2 [-]")
    sgbm_uniqueness_ratio: int = doc_field(10, "StereoSGBM uniquenessRatio [percent]")
    sgbm_speckle_window_size: int = doc_field(100, "StereoSGBM speckleWindowSize, 0 disables speckle filtering [px]")
    sgbm_speckle_range: int = doc_field(2, "StereoSGBM speckleRange (x16 internally) [px]")
    sgbm_disp12_max_diff: int = doc_field(1, "StereoSGBM disp12MaxDiff, left-right check, <0 disables [px]")
    sgbm_pre_filter_cap: int = doc_field(31, "StereoSGBM preFilterCap [intensity]")
    w_contrast: float = doc_field(0.0, "cost added at full image contrast (0: geometric cost only; the layer is still computed) [cost units]")
    contrast_floor: float = doc_field(0.06, "grey-level std/mean at or below which the contrast term is 0 [-]")
    contrast_full: float = doc_field(0.2, "grey-level std/mean at or above which the contrast term is w_contrast [-]")
    contrast_lethal: float = doc_field(0.0, "a cell with contrast >= this and a step >= fused_step_ratio x the lethal "
                                       "step is lethal (0: off) [-]")
    fused_step_ratio: float = doc_field(0.3, "the step, as a fraction of the lethal step at the cell's range, that "
                                        "strong contrast makes lethal [-]")
    contrast_max_depth_m: float = doc_field(16.0, "the contrast layer also uses pixels up to this depth (0: max_depth_m); "
                                            "beyond max_depth_m a cell has no plane fit [m]")
    contrast_window_cells: int = doc_field(1, "the contrast cost term uses the mean contrast of the known cells in "
                                           "this k x k window, odd (1: the cell alone); the lethal rule and "
                                           "last_contrast keep each cell's own contrast [cells]")
    far_ground_cost: float = doc_field(1.0, "cost of a cell seen only by the contrast layer, before its contrast term "
                                       "(typical benign ground) [cost units]")
    sgbm_mode: str = doc_field("hh", "StereoSGBM mode: 'hh' (full 8-path, most accurate here), 'sgbm' (5 paths), '3way', 'hh4'")
    # Rock classifier (off by default): a logistic score of the cell's step ratio, its own contrast and the
    # mean contrast of its window decides lethal instead of the step and fused rules. The defaults are the
    # weights scripts/bench_rock_model.py fits on its training sites (docs/results/rock_model.json).
    rock_model: bool = doc_field(False, "lethal where the rock score >= 0, instead of the step and fused rules, on "
                                 "cells with a plane fit and a contrast; a slope >= max_slope stays lethal [-]")
    rock_bias: float = doc_field(-1.32227, "rock score at zero step ratio and contrast [-]")
    rock_w_step_ratio: float = doc_field(-0.00735266, "rock score per unit of step ratio (step / lethal step at the range) [-]")
    rock_w_contrast: float = doc_field(8.36219, "rock score per unit of the cell's own grey-level std/mean [-]")
    rock_w_contrast_pooled: float = doc_field(6.11169, "rock score per unit of the mean contrast of the cell's "
                                              "rock_window_cells window [-]")
    rock_window_cells: int = doc_field(3, "window of the pooled contrast of the rock score, odd [cells]")
    rock_w_sun_shadow: float = doc_field(-0.155599, "rock score per unit of the sun's shadow length per metre of height, "
                                              "1 / tan(sun_elevation_deg) (a lower sun casts longer shadows) [-]")
    sun_elevation_deg: float = doc_field(0.0, "the sun's elevation above the horizon during the mission, from the "
                                              "ephemeris (the launcher gives the scenario's); 0: not known [deg]")

    def __post_init__(self) -> None:
        n = type(self).__name__
        for f in ("cell_size_m", "d_thresh_m", "max_depth_m", "lethal_step_height_m", "max_slope", "lethal_cost"):
            v = getattr(self, f)
            require(isinstance(v, (int, float)) and math.isfinite(v) and v > 0, n, f, v, "must be finite and > 0")
        require(isinstance(self.contrast_floor, (int, float)) and isinstance(self.contrast_full, (int, float))
                and 0 <= self.contrast_floor < self.contrast_full, n, "contrast_full", self.contrast_full,
                "need 0 <= contrast_floor < contrast_full")
        for f in ("w_slope", "w_rough", "w_step", "w_contrast", "contrast_lethal", "fused_step_ratio", "contrast_max_depth_m", "far_ground_cost", "lethal_step_per_m", "noise_slope_per_m", "noise_rough_m",
                  "noise_rough_per_m", "noise_step_m", "noise_step_per_m"):
            v = getattr(self, f)
            require(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0, n, f, v, "must be finite and >= 0")
        require(self.d_thresh_m / self.cell_size_m >= 1, n, "d_thresh_m", self.d_thresh_m, "must be >= cell_size_m")
        require(abs(self.d_thresh_m / self.cell_size_m - round(self.d_thresh_m / self.cell_size_m)) < 1e-6,
                n, "d_thresh_m", self.d_thresh_m, "must be a whole number of cells")
        require(isinstance(self.min_points, int) and self.min_points >= 3, n, "min_points", self.min_points,
                "must be an int >= 3 (a plane needs 3 points)")
        require(0.5 < self.step_quantile <= 1.0, n, "step_quantile", self.step_quantile, "must be in (0.5, 1]")
        require(isinstance(self.ground_window_cells, int) and self.ground_window_cells >= 1
                and self.ground_window_cells % 2 == 1, n, "ground_window_cells", self.ground_window_cells,
                "must be an odd int >= 1")
        require(isinstance(self.contrast_window_cells, int) and self.contrast_window_cells >= 1
                and self.contrast_window_cells % 2 == 1, n, "contrast_window_cells", self.contrast_window_cells,
                "must be an odd int >= 1")
        require(isinstance(self.sgbm_num_disparities, int) and self.sgbm_num_disparities > 0
                and self.sgbm_num_disparities % 16 == 0, n, "sgbm_num_disparities", self.sgbm_num_disparities,
                "must be a positive multiple of 16")
        require(isinstance(self.sgbm_block_size, int) and self.sgbm_block_size >= 1 and self.sgbm_block_size % 2 == 1,
                n, "sgbm_block_size", self.sgbm_block_size, "must be an odd int >= 1")
        require(0 <= self.sgbm_p1 < self.sgbm_p2, n, "sgbm_p1", self.sgbm_p1, "need 0 <= sgbm_p1 < sgbm_p2")
        require(self.sgbm_min_disparity >= 0, n, "sgbm_min_disparity", self.sgbm_min_disparity, "must be >= 0")
        require(0 <= self.sgbm_uniqueness_ratio <= 100, n, "sgbm_uniqueness_ratio", self.sgbm_uniqueness_ratio, "0..100")
        require(self.sgbm_speckle_window_size >= 0, n, "sgbm_speckle_window_size", self.sgbm_speckle_window_size, ">= 0")
        require(self.sgbm_speckle_range >= 0, n, "sgbm_speckle_range", self.sgbm_speckle_range, ">= 0")
        require(1 <= self.sgbm_pre_filter_cap <= 63, n, "sgbm_pre_filter_cap", self.sgbm_pre_filter_cap, "1..63")
        require(self.sgbm_mode in _SGBM_MODES, n, "sgbm_mode", self.sgbm_mode, f"one of {sorted(_SGBM_MODES)}")
        require(isinstance(self.rock_model, bool), n, "rock_model", self.rock_model, "must be a bool")
        for f in ("rock_bias", "rock_w_step_ratio", "rock_w_contrast", "rock_w_contrast_pooled", "rock_w_sun_shadow"):
            v = getattr(self, f)
            require(isinstance(v, (int, float)) and math.isfinite(v), n, f, v, "must be finite")
        require(isinstance(self.rock_window_cells, int) and self.rock_window_cells >= 1
                and self.rock_window_cells % 2 == 1, n, "rock_window_cells", self.rock_window_cells,
                "must be an odd int >= 1")
        require(not (self.rock_model and self.contrast_lethal > 0), n, "contrast_lethal", self.contrast_lethal,
                "must be 0 with rock_model (the rock score replaces the fused rule)")
        require(isinstance(self.sun_elevation_deg, (int, float)) and math.isfinite(self.sun_elevation_deg)
                and 0.0 <= self.sun_elevation_deg <= 90.0, n, "sun_elevation_deg", self.sun_elevation_deg,
                "must be in [0, 90]")
        require(not (self.rock_model and self.rock_w_sun_shadow != 0 and self.sun_elevation_deg <= 0), n,
                "sun_elevation_deg", self.sun_elevation_deg,
                "must be > 0 with rock_model and rock_w_sun_shadow != 0 (the rock score's sun term needs the "
                "sun's elevation)")


_SGBM_MODES = {
    "sgbm": cv2.STEREO_SGBM_MODE_SGBM,
    "hh": cv2.STEREO_SGBM_MODE_HH,
    "3way": cv2.STEREO_SGBM_MODE_SGBM_3WAY,
    "hh4": cv2.STEREO_SGBM_MODE_HH4,
}


def _to_gray_u8(img: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(img)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    if a.ndim == 3 and a.shape[2] == 3:
        if a.dtype != np.uint8:
            a = _float_to_u8(a, name)
        return cv2.cvtColor(np.ascontiguousarray(a), cv2.COLOR_RGB2GRAY)
    if a.ndim == 2:
        if a.dtype != np.uint8:
            a = _float_to_u8(a, name)
        return np.ascontiguousarray(a)
    raise InputError(f"{name}: expected (H, W) mono8 or (H, W, 3) rgb8, got shape {a.shape} dtype {a.dtype}")


def _float_to_u8(a: np.ndarray, name: str) -> np.ndarray:
    if not np.issubdtype(a.dtype, np.floating):
        raise InputError(f"{name}: unsupported dtype {a.dtype} (uint8 or float in [0, 1])")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name}: image holds NaN/inf")
    return np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)


def _check_k(k: np.ndarray) -> np.ndarray:
    k = np.asarray(k, dtype=np.float64)
    if k.shape != (3, 3) or not np.all(np.isfinite(k)):
        raise InputError(f"K must be a finite 3x3 matrix, got shape {k.shape}")
    if not (k[0, 0] > 0 and k[1, 1] > 0):
        raise InputError(f"K: fx={k[0, 0]} and fy={k[1, 1]} must be > 0")
    if not np.allclose(k[2], [0.0, 0.0, 1.0]):
        raise InputError(f"K: last row must be [0, 0, 1], got {k[2].tolist()}")
    return k


def _check_transform(t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, dtype=np.float64)
    if t.shape != (4, 4) or not np.all(np.isfinite(t)):
        raise InputError(f"T_base_cam must be a finite 4x4 matrix, got shape {t.shape}")
    r = t[:3, :3]
    if not np.allclose(r @ r.T, np.eye(3), atol=1e-6) or not np.allclose(t[3], [0, 0, 0, 1]):
        raise InputError("T_base_cam: rotation block not orthonormal or last row not [0, 0, 0, 1]")
    return t


def _ground_disparity(k: np.ndarray, t: np.ndarray, baseline_m: float, shape: tuple[int, int]) -> np.ndarray:
    """(H, W) disparity [px] the flat ground z_base = 0 would have at each pixel (0 above the horizon).

    Pixels whose ground disparity exceeds the search range would get a wrong (aliased)
    match, so they are dropped (the near field right in front of the rover).
    """
    h, w = shape
    rz = t[2, :3]
    ybar = (np.arange(h) - k[1, 2]) / k[1, 1]
    xbar = (np.arange(w) - k[0, 2]) / k[0, 0]
    dz = rz[0] * xbar[None, :] + rz[1] * ybar[:, None] + rz[2]  # base z of the ray per unit optical z
    with np.errstate(divide="ignore", invalid="ignore"):
        z_opt = np.where(dz < 0, -t[2, 3] / dz, np.inf)
    return np.where(z_opt > 0, k[0, 0] * baseline_m / z_opt, 0.0)


def grid_to_map(grid_base: Grid2D, rover_x: float, rover_y: float, rover_yaw: float) -> Grid2D:
    """Re-pose a base_link grid in ``map`` given the rover pose (x, y [m], yaw [rad]).

    The returned origin is the grid corner in map, with yaw = rover_yaw + grid yaw.
    """
    c, s = math.cos(rover_yaw), math.sin(rover_yaw)
    ox = rover_x + c * grid_base.origin_x_m - s * grid_base.origin_y_m
    oy = rover_y + s * grid_base.origin_x_m + c * grid_base.origin_y_m
    yaw = math.atan2(math.sin(rover_yaw + grid_base.origin_yaw_rad), math.cos(rover_yaw + grid_base.origin_yaw_rad))
    return Grid2D(grid_base.data, grid_base.resolution_m, ox, oy, yaw)


class StereoCostmap:
    """Stereo -> local costmap in base_link (see module docstring for the formulas)."""

    def __init__(self, config: StereoCostmapConfig | None = None) -> None:
        self.config = config or StereoCostmapConfig()
        c = self.config
        self._n_ahead = int(round(c.d_thresh_m / c.cell_size_m))
        self._matchers: dict[int, cv2.StereoSGBM] = {}
        self.last_contrast: np.ndarray | None = None  # (H, W) contrast layer of the last grid, NaN unknown
        #: (H, W) layers of the last grid, NaN unknown: 'step_ratio', 'contrast', 'contrast_pooled' (the rock
        #: score's inputs, also what bench_rock_model.py fits on)
        self.last_layers: dict[str, np.ndarray] = {}

    def _matcher(self, channels: int) -> cv2.StereoSGBM:
        if channels not in self._matchers:
            c = self.config
            area = channels * c.sgbm_block_size ** 2
            self._matchers[channels] = cv2.StereoSGBM_create(
                minDisparity=c.sgbm_min_disparity,
                numDisparities=c.sgbm_num_disparities,
                blockSize=c.sgbm_block_size,
                P1=c.sgbm_p1 * area,
                P2=c.sgbm_p2 * area,
                disp12MaxDiff=c.sgbm_disp12_max_diff,
                preFilterCap=c.sgbm_pre_filter_cap,
                uniquenessRatio=c.sgbm_uniqueness_ratio,
                speckleWindowSize=c.sgbm_speckle_window_size,
                speckleRange=c.sgbm_speckle_range,
                mode=_SGBM_MODES[c.sgbm_mode],
            )
        return self._matchers[channels]

    def disparity(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """Rectified pair (H, W) mono8 or (H, W, 3) rgb8 (or float [0, 1]) -> (H, W) float32 disparity [px].

        Matching runs on the grey image. Invalid pixels get a value <= 0.

        Raises:
            InputError: sizes differ, unsupported layout/dtype, NaN in a float image.
        """
        lg = _to_gray_u8(left, "left")
        rg = _to_gray_u8(right, "right")
        if lg.shape != rg.shape:
            raise InputError(f"left {lg.shape} and right {rg.shape} images differ in size")
        if min(lg.shape) < self.config.sgbm_block_size or lg.shape[1] <= self.config.sgbm_num_disparities:
            raise InputError(f"image {lg.shape} too small for block {self.config.sgbm_block_size} "
                             f"and {self.config.sgbm_num_disparities} disparities")
        d16 = self._matcher(1).compute(lg, rg)
        return d16.astype(np.float32) * np.float32(1.0 / 16.0)

    def points_from_disparity(self, disp: np.ndarray, K: np.ndarray, baseline_m: float,
                              T_base_cam: np.ndarray, return_pixels: bool = False):
        """(H, W) disparity [px] -> (N, 3) float64 points in base_link [m].

        Depth Z = fx * baseline_m / d; pixels with d <= 0 (or NaN) or Z > max_depth_m dropped.
        With return_pixels, also the (row, column) index arrays of the kept pixels.

        Raises:
            InputError: bad K, baseline, transform or disparity shape.
        """
        k = _check_k(K)
        t = _check_transform(T_base_cam)
        if not (math.isfinite(baseline_m) and baseline_m > 0):
            raise InputError(f"baseline_m={baseline_m!r}: must be finite and > 0")
        d = np.asarray(disp, dtype=np.float32)
        if d.ndim != 2:
            raise InputError(f"disparity must be (H, W), got {d.shape}")
        fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
        c = self.config
        min_d = fx * baseline_m / (max(c.max_depth_m, c.contrast_max_depth_m) if return_pixels else c.max_depth_m)
        d_max = c.sgbm_min_disparity + c.sgbm_num_disparities - 1  # largest disparity SGBM can report
        with np.errstate(invalid="ignore"):
            valid = (d > max(min_d, 0.0)) & (d < d_max)
        if c.drop_beyond_disparity_range:
            valid &= _ground_disparity(k, t, baseline_m, d.shape) < d_max
        v, u = np.nonzero(valid)
        dv = d[v, u].astype(np.float64)
        z = fx * baseline_m / dv
        x = (u - cx) * z / fx
        y = (v - cy) * z / fy
        p = np.stack([x, y, z], axis=1) @ t[:3, :3].T + t[:3, 3]
        return (p, (v, u)) if return_pixels else p

    def grid_from_points(self, points: np.ndarray, grey: np.ndarray | None = None,
                         geometric: np.ndarray | None = None) -> Grid2D:
        """(N, 3) base_link points [m] -> Grid2D in base_link (origin (0, -d_thresh), yaw 0).

        `grey` (N,) is each point's grey level (any scale); with it the contrast layer is
        computed (`self.last_contrast`, NaN where unknown) and, if w_contrast > 0, added
        to the cost. `geometric` (N,) bool selects the points of the plane fit (default all).

        Raises:
            InputError: wrong shape or NaN/inf in points.
        """
        c = self.config
        p = np.asarray(points, dtype=np.float64)
        if p.ndim != 2 or p.shape[1] != 3:
            raise InputError(f"points must be (N, 3), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise InputError("points hold NaN/inf")
        n_ahead = self._n_ahead
        h, w = 2 * n_ahead, n_ahead
        res = c.cell_size_m
        j = np.floor(p[:, 0] / res)
        i = np.floor((p[:, 1] + c.d_thresh_m) / res)
        keep = (j >= 0) & (j < w) & (i >= 0) & (i < h)
        cell_all = (i * w + j)
        geo = keep if geometric is None else keep & np.asarray(geometric, bool).ravel()
        p = p[geo]
        cell = cell_all[geo].astype(np.int64)
        fit = _plane_fit_costs(p, cell, h, w, c)
        data, step_ratio = fit.cost, fit.step_ratio
        self.last_contrast = None
        self.last_layers = {"step_ratio": step_ratio.reshape(h, w)}
        if grey is not None:
            g = np.asarray(grey, dtype=np.float64).ravel()
            if g.shape[0] != keep.shape[0] or not np.all(np.isfinite(g)):
                raise InputError(f"grey must be (N,) finite, one per point; got {np.shape(grey)} for {keep.shape[0]} points")
            contrast = contrast_per_cell(g[keep], cell_all[keep].astype(np.int64), h * w, c.min_points)
            self.last_contrast = contrast.reshape(h, w).astype(np.float32)
            pooled_rock = window_mean(contrast.reshape(h, w), c.rock_window_cells).ravel()
            self.last_layers.update(contrast=contrast.reshape(h, w), contrast_pooled=pooled_rock.reshape(h, w))
            if c.rock_model:  # the classifier decides lethal where it has all three inputs
                score = rock_score(step_ratio, contrast, pooled_rock, c)
                decided = np.isfinite(score)
                data[decided] = np.where((score[decided] >= 0) | fit.steep[decided], c.lethal_cost,
                                         fit.base_cost[decided])
            elif c.contrast_lethal > 0:  # weak geometric step + strong contrast: a rock seen by both
                data[(contrast >= c.contrast_lethal) & (step_ratio >= c.fused_step_ratio)] = c.lethal_cost
            if c.w_contrast > 0:
                pooled = window_mean(contrast.reshape(h, w), c.contrast_window_cells).ravel()
                term = np.clip((pooled - c.contrast_floor) / (c.contrast_full - c.contrast_floor), 0.0, 1.0)
                far = np.isnan(data) & np.isfinite(term)
                data[far] = c.far_ground_cost
                known = np.isfinite(data) & np.isfinite(term) & (data < c.lethal_cost)
                # capped just below lethal: contrast is evidence of rocks, not an obstacle
                data[known] = np.minimum(data[known] + c.w_contrast * term[known], c.lethal_cost - 0.1)
        return Grid2D(data.reshape(h, w).astype(np.float32), res, 0.0, -c.d_thresh_m, 0.0)

    def compute(self, left: np.ndarray, right: np.ndarray, K: np.ndarray, baseline_m: float,
                T_base_cam: np.ndarray) -> Grid2D:
        """Whole pipeline: rectified pair + calibration -> base_link Grid2D (contrast layer included)."""
        return self.compute_from_disparity(self.disparity(left, right), left, K, baseline_m, T_base_cam)

    def compute_from_disparity(self, disp: np.ndarray, left: np.ndarray, K: np.ndarray, baseline_m: float,
                               T_base_cam: np.ndarray) -> Grid2D:
        """`compute` after SGBM: one disparity can serve several configs (the benches compare them)."""
        pts, (v, u) = self.points_from_disparity(disp, K, baseline_m, T_base_cam, return_pixels=True)
        grey = _to_gray_u8(left, "left")[v, u]
        depth = float(np.asarray(K, float)[0, 0]) * baseline_m / disp[v, u]
        return self.grid_from_points(pts, grey, geometric=depth <= self.config.max_depth_m)


def sun_shadow(elevation_deg: float) -> float:
    """Shadow length per metre of height, 1 / tan(elevation); 0 for an unknown sun (elevation 0)."""
    if not (math.isfinite(elevation_deg) and 0.0 <= elevation_deg <= 90.0):
        raise InputError(f"sun elevation {elevation_deg!r} deg: must be in [0, 90]")
    return 0.0 if elevation_deg <= 0.0 else 1.0 / math.tan(math.radians(elevation_deg))


def rock_score(step_ratio: np.ndarray, contrast: np.ndarray, contrast_pooled: np.ndarray,
               config: StereoCostmapConfig) -> np.ndarray:
    """The rock classifier's logit per cell (>= 0: lethal), NaN where an input is unknown:
        score = rock_bias + rock_w_step_ratio * step_ratio + rock_w_contrast * contrast
                + rock_w_contrast_pooled * contrast_pooled + rock_w_sun_shadow * sun_shadow(sun_elevation_deg)
    (the sun term is one number per mission: it moves the operating point with the light)"""
    c = config
    sun = c.rock_w_sun_shadow * sun_shadow(c.sun_elevation_deg) if c.rock_w_sun_shadow else 0.0
    return (c.rock_bias + sun + c.rock_w_step_ratio * np.asarray(step_ratio, float) + c.rock_w_contrast
            * np.asarray(contrast, float) + c.rock_w_contrast_pooled * np.asarray(contrast_pooled, float))


def window_mean(layer: np.ndarray, k: int) -> np.ndarray:
    """Mean of the finite cells of `layer` in each k x k window (scipy.ndimage.uniform_filter on the values and
    on the known mask), NaN where the centre cell itself is NaN: pooling sharpens a cell's value but never
    makes an unknown cell known."""
    if k <= 1:
        return layer
    known = np.isfinite(layer)
    total = uniform_filter(np.where(known, layer, 0.0), k, mode="constant")
    count = uniform_filter(known.astype(np.float64), k, mode="constant")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(known, total / count, np.nan)


def contrast_per_cell(grey: np.ndarray, cell: np.ndarray, n_cells: int, min_n: int) -> np.ndarray:
    """Per cell std/mean of the grey levels of its pixels (NaN below min_n pixels or a black cell)."""
    n = np.bincount(cell, minlength=n_cells).astype(np.float64)
    s1 = np.bincount(cell, grey, n_cells)
    s2 = np.bincount(cell, grey * grey, n_cells)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = s1 / n
        var = np.maximum(s2 / n - mean * mean, 0.0)
        out = np.sqrt(var) / mean
    out[(n < min_n) | ~(mean > 0)] = np.nan
    return out


def _fit_planes(s1, sx, sy, sz, sxx, sxy, syy, sxz, syz, min_n):
    """Least-squares planes z = mz + a (x - mx) + b (y - my) from raw moment sums (per cell arrays)."""
    n = np.maximum(s1, 1.0)
    mx, my, mz = sx / n, sy / n, sz / n
    cxx = sxx - sx * mx
    cxy = sxy - sx * my
    cyy = syy - sy * my
    cxz = sxz - sx * mz
    cyz = syz - sy * mz
    det = cxx * cyy - cxy * cxy
    scale = (cxx + cyy) ** 2
    ok = (s1 >= min_n) & (scale > 0) & (det > 1e-9 * np.maximum(scale, 1e-30))
    safe = np.where(ok, det, 1.0)
    a = np.where(ok, (cyy * cxz - cxy * cyz) / safe, 0.0)
    b = np.where(ok, (cxx * cyz - cxy * cxz) / safe, 0.0)
    return ok, a, b, mx, my, mz


class _PlaneFit(NamedTuple):
    """Flat (h*w) per-cell outputs of the plane fit, NaN (False for steep) where unknown."""

    cost: np.ndarray  # cost with the step and slope lethal rules applied
    step_ratio: np.ndarray  # step / lethal step at the cell's range
    base_cost: np.ndarray  # cost before the lethal rules, clipped to [0, lethal_cost]
    steep: np.ndarray  # slope >= max_slope


def _plane_fit_costs(p: np.ndarray, cell: np.ndarray, h: int, w: int, c: StereoCostmapConfig) -> _PlaneFit:
    """Per-cell plane fit -> cost and its parts (see _PlaneFit and the module docstring)."""
    n_cells = h * w
    out = np.full(n_cells, np.nan)
    if p.shape[0] == 0:
        return _PlaneFit(out, out.copy(), out.copy(), np.zeros(n_cells, bool))
    # coordinates relative to the point's cell centre keep the moment sums well conditioned
    res = c.cell_size_m
    ci, cj = np.divmod(cell, w)
    x = p[:, 0] - (cj + 0.5) * res
    y = p[:, 1] - (ci + 0.5) * res
    z = p[:, 2] - p[:, 2].mean()
    n = np.bincount(cell, minlength=n_cells).astype(np.float64)
    mom = [np.bincount(cell, v, n_cells) for v in (x, y, z, x * x, x * y, y * y, x * z, y * z)]
    ok, a, b, mx, my, mz = _fit_planes(n, *mom, c.min_points)
    r = z - (mz[cell] + a[cell] * (x - mx[cell]) + b[cell] * (y - my[cell]))  # residual about own plane [m]
    rough = np.sqrt(np.bincount(cell, r * r, n_cells) / np.maximum(n, 1.0))
    slope = np.hypot(a, b)
    # ground plane of the k x k window around each cell: shift each cell's moments to the
    # window centre's coordinates, then box-sum them (moments are additive).
    k = c.ground_window_cells
    if k > 1:
        r_g = _window_residual(n, mom, x, y, z, cell, h, w, k, res, c.min_points)
        r_g = np.where(np.isnan(r_g), r, r_g)
    else:
        r_g = r
    lo, hi = _quantiles(r_g, cell, n, c.step_quantile)
    step = np.maximum(hi, -lo)  # height of a bump above / depth of a hole below the local ground [m]
    cc = np.arange(h * w)
    range_m = np.hypot((cc % w + 0.5) * res, (cc // w + 0.5) * res - c.d_thresh_m)  # cell centre to base_link [m]
    slope_x = np.sqrt(np.maximum(0.0, slope ** 2 - (c.noise_slope_per_m * range_m) ** 2))
    rough_x = np.maximum(0.0, rough - (c.noise_rough_m + c.noise_rough_per_m * range_m))
    step_x = np.maximum(0.0, step - (c.noise_step_m + c.noise_step_per_m * range_m))
    cost = c.w_slope * slope_x + c.w_rough * rough_x + c.w_step * step_x
    steep = ok & (slope >= c.max_slope)
    lethal = (step >= c.lethal_step_height_m + c.lethal_step_per_m * range_m) | steep
    base = np.clip(cost, 0.0, c.lethal_cost)
    out[ok] = np.where(lethal, c.lethal_cost, base)[ok]
    step_ratio = np.full(n_cells, np.nan)
    step_ratio[ok] = (step / (c.lethal_step_height_m + c.lethal_step_per_m * range_m))[ok]
    base_out = np.full(n_cells, np.nan)
    base_out[ok] = base[ok]
    return _PlaneFit(out, step_ratio, base_out, steep)


def _window_residual(n, mom, x, y, z, cell, h, w, k, res, min_n):
    """Residual of every point about the plane fitted to all points of its cell's k x k window."""
    half = k // 2
    m = np.stack([n, *mom]).reshape(9, h, w)  # n, sx, sy, sz, sxx, sxy, syy, sxz, syz
    pad = np.zeros((9, h + 2 * half, w + 2 * half))
    pad[:, half:half + h, half:half + w] = m
    acc = np.zeros((9, h, w))
    # window sums in the coordinates of the window-centre cell: neighbour (i+di, j+dj) has its
    # local x shifted by dx = dj*res and y by dy = di*res (loop over the k*k offsets, not cells)
    for di in range(-half, half + 1):
        for dj in range(-half, half + 1):
            dx, dy = dj * res, di * res
            n0, x0, y0, z0, xx0, xy0, yy0, xz0, yz0 = pad[:, half + di:half + di + h, half + dj:half + dj + w]
            acc[0] += n0
            acc[1] += x0 + dx * n0
            acc[2] += y0 + dy * n0
            acc[3] += z0
            acc[4] += xx0 + 2 * dx * x0 + dx * dx * n0
            acc[5] += xy0 + dx * y0 + dy * x0 + dx * dy * n0
            acc[6] += yy0 + 2 * dy * y0 + dy * dy * n0
            acc[7] += xz0 + dx * z0
            acc[8] += yz0 + dy * z0
    s1, wx, wy, wz, wxx, wxy, wyy, wxz, wyz = (v.ravel() for v in acc)
    ok, a, b, mx, my, mz = _fit_planes(s1, wx, wy, wz, wxx, wxy, wyy, wxz, wyz, min_n)
    rg = z - (mz[cell] + a[cell] * (x - mx[cell]) + b[cell] * (y - my[cell]))
    return np.where(ok[cell], rg, np.nan)


def _quantiles(r: np.ndarray, cell: np.ndarray, n: np.ndarray, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Per cell (1-q)- and q-quantiles of r (nearest rank), vectorised by one sort; 0 for empty cells."""
    r_min = float(r.min()) if r.size else 0.0
    span = (float(r.max()) - r_min if r.size else 0.0) + 1.0
    order = np.argsort(cell * span + (r - r_min))  # sorts by cell, then by r (one float key)
    rs = r[order]
    counts = n.astype(np.int64)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    has = counts > 0
    hi_idx = starts + np.floor(q * (counts - 1)).astype(np.int64)
    lo_idx = starts + np.ceil((1.0 - q) * (counts - 1)).astype(np.int64)
    lo = np.zeros(n.shape[0])
    hi = np.zeros(n.shape[0])
    lo[has] = rs[lo_idx[has]]
    hi[has] = rs[hi_idx[has]]
    return lo, hi


def hazard_precision_recall(grid: Grid2D, truth_hazard: np.ndarray, threshold: float) -> tuple[float, float, int]:
    """Precision and recall of cells with cost >= threshold against a boolean truth mask.

    Only known (finite) cells count. Returns (precision, recall, n_known); NaN when undefined.
    """
    truth = np.asarray(truth_hazard, dtype=bool)
    if truth.shape != grid.shape:
        raise InputError(f"truth mask {truth.shape} != grid {grid.shape}")
    known = np.isfinite(grid.data)
    flagged = known & (np.nan_to_num(grid.data, nan=-np.inf) >= threshold)
    tp = int(np.sum(flagged & truth))
    n_flag = int(flagged.sum())
    n_true = int(np.sum(known & truth))
    precision = tp / n_flag if n_flag else float("nan")
    recall = tp / n_true if n_true else float("nan")
    return precision, recall, int(known.sum())

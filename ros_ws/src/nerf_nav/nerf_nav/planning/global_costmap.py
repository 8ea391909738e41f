"""Local-to-global costmap update with per-cluster linear KRR (docs/method.md section 7).

Given the prior global costmap C_prior (a Grid2D in map), per-cell cluster labels and
the per-cell feature raster Phi (H, W, D) (the NeRF features of every cell centre,
computed once per map), each ``update(samples_xy, costs)``:

1. maps the samples (map metres) to global cells (samples outside the grid or with a
   non-finite cost are ignored); several samples in one cell in one batch are averaged;
2. records them as observed: the observed raster keeps the newest value per cell
   (``observation_fusion`` 'newest', default) or the running mean of the cell's
   non-lethal views ('mean', planning/cell_fusion.py: averages the views' noise; a newest
   lethal view stays lethal); the fused value is what the steps below see;
3. for every touched cluster k (a cluster holding a new sample): appends the samples
   to that cluster's history (newest value per cell wins; at most
   max_samples_per_cluster cells, the oldest dropped), fits ``LinearKRR(lambda_)`` on
   (Phi(cell), cost) of the history and predicts c_hat = w^T Phi + b for every cell of
   the cluster, clipped to [0, max_predicted_cost];
4. merges: 'replace' writes c_hat over the prior in the cluster (authors' code),
   'max' writes max(C_prior, c_hat) (never lowers the prior);
5. finally every observed cell takes its observed cost;
6. optional field evidence (``field_evidence_radius_m`` > 0, off by default): the
   published map is max(step 5's map, a floor that grows with the share of lethal
   marks among the observed cells of a (2r + 1) m square window around each cell).

Cells of untouched clusters keep their current value (the cluster restriction),
except for the prior calibration: the paper's intensity prior (0.1 mean(RGB), i.e.
0..0.1) and the stereo cost (about 1-2 on benign ground: slope, roughness and the
stereo noise floor) are on different scales. Uncalibrated ('none', the paper), every
observed cluster looks worse than every unobserved one and the planner keeps heading
into the unknown ("the grass is greener"): the rock field's cluster, unseen until the
rover reaches its edge, is the cheapest ground on the map. With prior_calibration
'offset' (default), cells neither observed nor predicted yet take
prior + max(0, quantile_q(observed terrain cost) - median(prior at the observed cells)),
a global shift that keeps the prior's spatial pattern; lethal observed cells are left
out of the quantile (with 5-10 % of the cells lethal, a 0.9-0.95 quantile of all cells
jumped between ~3 and the lethal cost as that share moved). q sets how wary the planner
is of unseen terrain: below ~0.8 unseen ground costs about what seen ground does and
the short route through the field wins again (closed-loop measurements in
docs/planning.md, "Prior calibration").

Field evidence (step 6): stereo's lethal marks are capped at max_observed_cost so that
its false marks do not wall the rover in, but in a rock field the planner then sees
9.9-cost cells with cheap observed gaps between them and routes into the next gap
(docs/planning.md, the no-progress pilots). The floor makes the marks' density, not
each mark, the evidence: the window's lethal share s gives every cell of the window
(observed or not, once the window holds at least field_evidence_min_observed observed
cells) at least field_evidence_cost * min(1, s / field_evidence_share); a lone false
mark among ~50 observed cells adds about nothing, a field's cluster of marks prices its
gaps and a margin of r around it. It never makes a cell lethal. The floor is recomputed
from all observations at every update and kept apart from the map it raises, so it
falls again where later views show the marks were few.
With field_evidence_model 'nerf_roughness' (needs the NeRF feature raster: 'krr_nerf'
or 'krr_nerf_hazard'; off by default) the share is not read off each window but
predicted from the NeRF: the map's cells are put in field_evidence_bins quantile bins of
the NeRF's 5 m roughness (planning/hazard_features.py, rough_win), the windows with
evidence give each bin the mean lethal share of its cells' windows, an isotonic fit
(scipy.optimize.isotonic_regression, weighted by the cells) makes that share a
non-decreasing function of the roughness over the bins holding at least
field_evidence_min_support such cells, held constant beyond the roughest and below the
smoothest of them, and every cell, seen or not, takes the floor of its bin's share. So
the marks the rover has seen at a field's edge price the rest of the field, which the
NeRF shows as equally rough, before the rover sees it: the stop risk is spread by the
NeRF, not by position. The control 'krr_position' has no NeRF and cannot use it.

Regressors of 'krr_nerf' (``depth_features``): the paper's Phi holds each ray's
colour and depth. The absolute depth is the cell's altitude below the virtual camera,
and a linear fit on a few hundred observed cells turns the site's relief (2.5 m RMS
over hundreds of metres) into a cost ramp across a cluster of tens of thousands of
cells: measured on small_rocks, after the first frame the 58 000-cell cluster was
predicted at 2.9 mean with its top 5 % at the 9.9 clip, from observations of 1.2
mean and 2.4 max. The default 'relative' subtracts each patch's mean depth, which
keeps the patch's shape and drops the altitude (same frame: 1.1 mean, 1.5 top 5 %).

Method 'krr_nerf_hazard' (experimental; not the default, see docs/planning.md for its
closed-loop measurements): one regression shared by all clusters on the NeRF's
hazard features (planning/hazard_features.py: the height spread of the NeRF over a
cell and a 5 m window, z-scored over the map, with two hinges of the 5 m spread at
1 and 2 standard deviations), plus a ridge-shrunk offset per cluster:
    c_hat(x) = b + w . h(x) + o_k(x),   w >= 0
fitted online on every observed cell (scipy.optimize.lsq_linear on the ridge-augmented
system; weights bounded below by 0 because a rougher NeRF surface never makes ground
cheaper, which keeps a noisy fit from lowering a rock field). Once it has
min_samples_shared observed cells it predicts every unobserved cell, in every cluster,
seen or not: it replaces the blanket calibrated prior where it has evidence, so the
rover's first look at part of a field raises the rest of that field, and unseen open
ground stays at what open ground costs. Before that, the calibrated prior holds.
With shared_model 'isotonic' the model is instead c_hat(x) = f(rough_win(x)), f
non-decreasing and otherwise free (scipy.optimize.isotonic_regression), no clusters:
the NeRF's 5 m roughness tells a rock field from the rest of a map far better than from
its immediate ring (docs/planning.md), and its field values are tens of times the open
ground's, a tail a linear fit in z-scores spends one slope on. f is only used up to
the roughness the rover has evidence for (isotonic_min_support observed cells as rough
or rougher); ground rougher than anything seen keeps the calibrated prior, so an
unseen field stays priced as unknown until part of it is seen, and then costs what its
seen part costs. With isotonic_beyond_support 'extend' that ground instead costs what the
roughest seen ground cost (f held at its top): nothing is priced as unknown once the fit
exists, so the rover heads for an unseen field as if it were the roughest ground it has
seen, and the field's price rises as soon as stereo's cost in its seen part does. The
support rule then does not apply: f's top rests on the roughest observed cells, however
few (a lone lethal observation there prices all rougher ground at max_predicted_cost, a
lone cheap one prices it low).

Methods (the experiment's switch): 'krr_nerf' (the paper: per-cluster KRR on the
raw ray colour and depth),
'krr_position' (the same KRR on features (x, y) of the cell centre in map metres,
i.e. a plane per cluster; no NeRF), 'krr_nerf_position' (experimental: the same KRR on
both, krr_nerf's regressors with the cell centre appended, so a cluster's fit is a plane
in the position plus a linear function of the rays; against 'krr_position' the difference
is the NeRF's; its closed-loop measurements are in docs/planning.md, "The rays and the
position together"), 'naive' (only step 5: observed cells),
'none' (baseline: the prior, never changed), 'oracle' (the true cost from the start).
"""
from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError
from nerf_nav.planning.cell_fusion import POLICIES as FUSION_POLICIES, CellFusion
from nerf_nav.planning.clusters import feature_rays
from scipy.ndimage import uniform_filter
from scipy.optimize import isotonic_regression, lsq_linear

from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.hazard_features import NAMES as HAZARD_NAMES, hazard_features, standardise, with_hinges
from nerf_nav.planning.krr import LinearKRR

logger = logging.getLogger(__name__)

METHODS = ("krr_nerf", "krr_nerf_hazard", "krr_nerf_position", "none", "naive", "krr_position", "oracle")
NERF_METHODS = ("krr_nerf", "krr_nerf_hazard", "krr_nerf_position")  # the methods that read the NeRF raster
KRR_METHODS = ("krr_nerf", "krr_nerf_position", "krr_position")  # the per-cluster LinearKRR methods
SHARED_MODELS = ("linear", "isotonic")
BEYOND_SUPPORT = ("prior", "extend")
FIELD_EVIDENCE_MODELS = ("window", "nerf_roughness")


@dataclasses.dataclass(frozen=True)
class GlobalCostmapConfig:
    """Parameters of the global costmap updater (docs/method.md section 7)."""

    method: str = doc_field("krr_nerf", "'krr_nerf' (the paper: per-cluster KRR on NeRF rays), 'krr_nerf_hazard' "
                            "(shared regression on NeRF hazard features), 'krr_nerf_position' (per-cluster KRR on NeRF "
                            "rays and the cell position), 'none' (baseline), 'naive', 'krr_position', 'oracle'")
    lambda_: float = doc_field(1.0, "ridge penalty of the per-cluster linear KRR [cost^2 per feature^2] (authors: 1)")
    fit_intercept: bool = doc_field(True, "fit an unregularised bias per cluster (False = sklearn KernelRidge) [-]")
    merge_policy: str = doc_field("replace", "prediction vs prior in a touched cluster: 'replace' (authors) or 'max'")
    max_samples_per_cluster: int = doc_field(20000, "bound of each cluster's sample history, newest cells kept [count]")
    min_samples_to_fit: int = doc_field(5, "a cluster with fewer history cells gets no prediction, only observed cells [count]")
    lethal_cost: float = doc_field(10.0, "cost of a lethal cell [cost units]")
    max_predicted_cost: float = doc_field(9.9, "KRR predictions are clipped to [0, this] (<= lethal_cost) [cost units]")
    max_observed_cost: float = doc_field(10.0, "observed cells enter the map clipped to this (<= lethal_cost; below it, "
                                         "stereo's lethal cells are very costly, not walls, in the global map; the arcs "
                                         "still see them lethal) [cost units]")
    ignore_label: int = doc_field(-1, "cells with this cluster label never receive predictions [-]")
    prior_calibration: str = doc_field("offset", "'offset': cells not yet observed or predicted take prior + "
                                       "quantile(observed) - median(prior there), 'none': the raw prior (the "
                                       "paper; see module docstring)")
    depth_features: str = doc_field("relative", "'krr_nerf' regressors: 'relative' (each ray's depth minus its patch "
                                    "mean, i.e. local shape) or 'absolute' (the paper's raw depth; see module docstring)")
    hazard_window_m: float = doc_field(5.0, "'krr_nerf_hazard': window of the NeRF hazard features [m]")
    shared_lambda: float = doc_field(0.01, "'krr_nerf_hazard': ridge penalty of the shared weights per observed cell "
                                     "(mean-squared-error scale) [cost^2 per std^2]")
    offset_lambda: float = doc_field(20.0, "'krr_nerf_hazard': ridge penalty of each cluster's offset, in observed cells: "
                                     "a cluster seen in n cells keeps n / (n + this) of its mean residual [cells]")
    min_samples_shared: int = doc_field(50, "'krr_nerf_hazard': observed cells before the shared model predicts [count]")
    max_samples_shared: int = doc_field(40000, "'krr_nerf_hazard': at most this many observed cells in a fit (evenly "
                                        "strided, deterministic) [count]")
    shared_model: str = doc_field("linear", "'krr_nerf_hazard' model: 'linear' (b + w . h + cluster offsets) or "
                                  "'isotonic' (cost a non-decreasing function of the NeRF's 5 m roughness alone, "
                                  "no clusters; module docstring) [-]")
    isotonic_min_support: int = doc_field(20, "'isotonic': a cell is predicted only where at least this many observed "
                                          "cells are as rough or rougher; rougher ground keeps the calibrated "
                                          "prior [count]")
    isotonic_beyond_support: str = doc_field("prior", "'isotonic': ground rougher than the support keeps the "
                                             "calibrated 'prior', or costs f's top, what the roughest seen ground "
                                             "cost ('extend': isotonic_min_support then does not apply) [-]")
    prior_calibration_quantile: float = doc_field(0.95, "'offset' lifts the prior to this quantile of the observed "
                                                  "non-lethal costs [fraction] (higher = warier of unseen terrain)")
    observation_fusion: str = doc_field("newest", "repeated views of a cell: 'newest' (the newest view wins) or 'mean' "
                                        "(running mean of its non-lethal views; a newest lethal view stays lethal; "
                                        "planning/cell_fusion.py)")
    observation_fusion_max_count: int = doc_field(4, "'mean': a new view weighs 1 / min(views, this), so the mean "
                                                  "follows the nearest views [count]")
    field_evidence_radius_m: float = doc_field(0.0, "half-width of the square window of the field-evidence floor; "
                                               "0 = off (module docstring, step 6) [m]")
    field_evidence_cost: float = doc_field(6.0, "field-evidence floor where the window's lethal share reaches "
                                           "field_evidence_share (< lethal_cost) [cost units]")
    field_evidence_share: float = doc_field(0.1, "share of lethal marks among a window's observed cells that gives "
                                            "the full floor; less gives a proportional floor [fraction]")
    field_evidence_min_observed: int = doc_field(10, "a window with fewer observed cells gives no floor [count]")
    field_evidence_model: str = doc_field("window", "where the floor's lethal share comes from: 'window' (each "
                                          "window's observed cells) or 'nerf_roughness' (an isotonic function of "
                                          "the NeRF's 5 m roughness fitted on the windows with evidence, for every "
                                          "cell; module docstring) [-]")
    field_evidence_bins: int = doc_field(64, "'nerf_roughness': quantile bins of the map's NeRF roughness [count]")
    field_evidence_min_support: int = doc_field(50, "'nerf_roughness': a bin enters the fit once this many of its "
                                                "cells have window evidence [count]")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.method in METHODS, n, "method", self.method, f"one of {METHODS}")
        require(isinstance(self.lambda_, (int, float)) and math.isfinite(self.lambda_) and self.lambda_ > 0, n,
                "lambda_", self.lambda_, "must be finite and > 0")
        require(self.depth_features in ("relative", "absolute"), n, "depth_features", self.depth_features,
                "'relative' or 'absolute'")
        require(self.merge_policy in ("replace", "max"), n, "merge_policy", self.merge_policy, "'replace' or 'max'")
        require(self.observation_fusion in FUSION_POLICIES, n, "observation_fusion", self.observation_fusion,
                f"one of {FUSION_POLICIES}")
        require(isinstance(self.observation_fusion_max_count, int) and self.observation_fusion_max_count >= 1, n,
                "observation_fusion_max_count", self.observation_fusion_max_count, "int >= 1")
        require(self.prior_calibration in ("offset", "none"), n, "prior_calibration", self.prior_calibration,
                "'offset' or 'none'")
        require(isinstance(self.prior_calibration_quantile, (int, float))
                and 0.0 <= self.prior_calibration_quantile <= 1.0, n, "prior_calibration_quantile",
                self.prior_calibration_quantile, "must be in [0, 1]")
        for f in ("hazard_window_m", "shared_lambda", "offset_lambda"):
            v = getattr(self, f)
            require(isinstance(v, (int, float)) and math.isfinite(v) and v > 0, n, f, v, "must be finite and > 0")
        require(self.shared_model in SHARED_MODELS, n, "shared_model", self.shared_model, f"one of {SHARED_MODELS}")
        require(self.isotonic_beyond_support in BEYOND_SUPPORT, n, "isotonic_beyond_support",
                self.isotonic_beyond_support, f"one of {BEYOND_SUPPORT}")
        for f in ("min_samples_shared", "max_samples_shared", "isotonic_min_support"):
            require(isinstance(getattr(self, f), int) and getattr(self, f) >= 1, n, f, getattr(self, f), "int >= 1")
        require(isinstance(self.max_samples_per_cluster, int) and self.max_samples_per_cluster >= 1, n,
                "max_samples_per_cluster", self.max_samples_per_cluster, "int >= 1")
        require(isinstance(self.min_samples_to_fit, int) and self.min_samples_to_fit >= 1, n,
                "min_samples_to_fit", self.min_samples_to_fit, "int >= 1")
        require(math.isfinite(self.lethal_cost) and self.lethal_cost > 0, n, "lethal_cost", self.lethal_cost, "> 0")
        require(isinstance(self.field_evidence_radius_m, (int, float)) and math.isfinite(self.field_evidence_radius_m)
                and self.field_evidence_radius_m >= 0, n, "field_evidence_radius_m", self.field_evidence_radius_m,
                "must be finite and >= 0 (0 = off)")
        require(isinstance(self.field_evidence_cost, (int, float)) and math.isfinite(self.field_evidence_cost)
                and 0 <= self.field_evidence_cost < self.lethal_cost, n, "field_evidence_cost",
                self.field_evidence_cost, "must be in [0, lethal_cost): the floor never makes a cell lethal")
        require(isinstance(self.field_evidence_share, (int, float)) and 0 < self.field_evidence_share <= 1, n,
                "field_evidence_share", self.field_evidence_share, "must be in (0, 1]")
        require(isinstance(self.field_evidence_min_observed, int) and self.field_evidence_min_observed >= 1, n,
                "field_evidence_min_observed", self.field_evidence_min_observed, "int >= 1")
        require(self.field_evidence_model in FIELD_EVIDENCE_MODELS, n, "field_evidence_model",
                self.field_evidence_model, f"one of {FIELD_EVIDENCE_MODELS}")
        if self.field_evidence_model == "nerf_roughness":
            require(self.method in NERF_METHODS, n, "field_evidence_model",
                    self.field_evidence_model, f"needs the NeRF feature raster: a method of {NERF_METHODS}, "
                    f"not {self.method!r}")
            require(self.field_evidence_radius_m > 0, n, "field_evidence_model", self.field_evidence_model,
                    "needs the floor on (field_evidence_radius_m > 0)")
        require(isinstance(self.field_evidence_bins, int) and self.field_evidence_bins >= 2, n,
                "field_evidence_bins", self.field_evidence_bins, "int >= 2")
        require(isinstance(self.field_evidence_min_support, int) and self.field_evidence_min_support >= 1, n,
                "field_evidence_min_support", self.field_evidence_min_support, "int >= 1")
        require(math.isfinite(self.max_predicted_cost) and 0 <= self.max_predicted_cost <= self.lethal_cost, n,
                "max_predicted_cost", self.max_predicted_cost, "must be in [0, lethal_cost]")
        require(math.isfinite(self.max_observed_cost) and 0 <= self.max_observed_cost <= self.lethal_cost, n,
                "max_observed_cost", self.max_observed_cost, "must be in [0, lethal_cost]")


@dataclasses.dataclass(frozen=True)
class UpdateResult:
    """Result of one update.

    Attributes:
        costmap: the updated global Grid2D (map frame; a copy, safe to keep).
        touched_clusters: labels of the clusters refitted in this update.
        n_samples: samples used (inside the grid, finite cost).
    """

    costmap: Grid2D
    touched_clusters: tuple[int, ...]
    n_samples: int


def initial_costmap_from_top_down(rgb: np.ndarray, resolution_m: float, origin_x_m: float = 0.0,
                                  origin_y_m: float = 0.0, origin_yaw_rad: float = 0.0, scale: float = 0.1,
                                  row0_is_max_y: bool = False) -> Grid2D:
    """The paper's basic strategy: cost = scale * mean(RGB) per cell (code: 0.1 * mean(RGB) / 255).

    Args:
        rgb: (H, W, 3) uint8 (0..255) or float in [0, 1], one pixel per cell.
        row0_is_max_y: True for an image whose first row is the north (max y) edge;
            it is flipped to grid layout (row 0 = min y).
    """
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3:
        raise InputError(f"rgb must be (H, W, 3), got {a.shape}")
    a = a.astype(np.float64) / 255.0 if a.dtype == np.uint8 else a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise InputError("rgb holds NaN/inf")
    if row0_is_max_y:
        a = a[::-1]
    return Grid2D((scale * a.mean(axis=2)).astype(np.float32), resolution_m, origin_x_m, origin_y_m, origin_yaw_rad)


def window_lethal_share(seen: np.ndarray, lethal: np.ndarray, half: int, min_observed: int):
    """(share, has) per cell of a grid: the share of lethal cells among the observed cells of the
    (2 half + 1)-cell square window around it (outside the grid counts as unobserved), and whether that
    window holds at least `min_observed` observed cells (share 0 where it does not). `seen` and `lethal`
    are (H, W) bool. The field-evidence floor's figure (step 6), also measured by eval/perception.py."""
    size = 2 * half + 1
    # window sums (mean * cells)
    n_seen = uniform_filter(np.asarray(seen, np.float64), size, mode="constant") * size * size
    n_lethal = uniform_filter(np.asarray(lethal, np.float64), size, mode="constant") * size * size
    has = n_seen >= min_observed - 0.5
    return np.divide(n_lethal, n_seen, out=np.zeros(n_seen.shape), where=has), has


def relative_depth_features(features: np.ndarray) -> np.ndarray:
    """(..., 4 N_rays) NeRF features [r, g, b, d] per ray -> the same with d minus the patch's mean d.

    The depths of a patch's rays carry its local shape (slope, bumps) and, in their
    mean, the cell's altitude; only the shape relates to traversability.
    """
    rays = feature_rays(features, who="relative_depth_features")
    rays[..., 3] -= rays[..., 3].mean(axis=-1, keepdims=True)
    return rays.reshape(*rays.shape[:-2], -1)


class GlobalCostmapUpdater:
    """Pushes local observations into the global costmap (see module docstring).

    Args:
        config: GlobalCostmapConfig.
        prior: the initial global costmap (map frame).
        labels: (H, W) int cluster label per cell.
        features: (H, W, D) float32 features per cell (the NERF_METHODS; may be None otherwise).
        oracle_cost: (H, W) true cost ('oracle' only).
    """

    def __init__(self, config: GlobalCostmapConfig, prior: Grid2D, labels: np.ndarray,
                 features: np.ndarray | None = None, oracle_cost: np.ndarray | None = None) -> None:
        self.config = config
        self.prior = prior
        h, w = prior.shape
        labels = np.asarray(labels)
        if labels.shape != (h, w) or not np.issubdtype(labels.dtype, np.integer):
            raise InputError(f"labels must be an (H, W)={(h, w)} int array, got {labels.shape} {labels.dtype}")
        self.labels = labels.astype(np.int64)
        m = config.method
        self._hazard = None
        self._rough_bin: np.ndarray | None = None  # 'nerf_roughness': each cell's roughness bin (H * W,)
        if m in NERF_METHODS:
            if features is None:
                raise InputError(f"method {m!r} needs the feature raster")
            f = np.asarray(features, dtype=np.float32)
            if f.ndim != 3 or f.shape[:2] != (h, w):
                raise InputError(f"features must be (H, W, D) with (H, W)={(h, w)}, got {f.shape}")
            if not np.all(np.isfinite(f)):
                raise InputError("features hold NaN/inf")
            # the hazard features, once, for the shared model and the NeRF-spread floor alike
            raw = (hazard_features(f, prior.resolution_m, config.hazard_window_m)
                   if m == "krr_nerf_hazard" or config.field_evidence_model == "nerf_roughness" else None)
            if config.field_evidence_model == "nerf_roughness":
                rough = raw[..., HAZARD_NAMES.index("rough_win")].ravel()
                inner = np.linspace(0.0, 1.0, config.field_evidence_bins + 1)[1:-1]
                self._rough_bin = np.searchsorted(np.quantile(rough, inner), rough, side="right").astype(np.int64)
            if m == "krr_nerf_hazard":
                if config.shared_model == "isotonic":
                    self._hazard = raw[..., HAZARD_NAMES.index("rough_win")].ravel().astype(np.float64)
                else:
                    self._hazard = with_hinges(standardise(raw)).reshape(h * w, -1).astype(np.float64)
                f = None
            elif config.depth_features == "relative":
                f = relative_depth_features(f)
            if m == "krr_nerf_position":
                f = np.concatenate([f, prior.cell_centers_map().astype(np.float32)], axis=-1)
        elif m == "krr_position":
            f = prior.cell_centers_map().astype(np.float32)
        else:
            f = None
        if m == "oracle":
            if oracle_cost is None or np.shape(oracle_cost) != (h, w):
                raise InputError(f"method 'oracle' needs oracle_cost of shape {(h, w)}")
            self._oracle = np.asarray(oracle_cost, dtype=np.float32).copy()
        flat_labels = self.labels.ravel()
        self._order = np.argsort(flat_labels, kind="stable")
        self._uniq, starts, counts = np.unique(flat_labels[self._order], return_index=True, return_counts=True)
        self._starts = starts
        self._ends = starts + counts
        # features of each cluster stored contiguously: a cluster's rows are a view
        self._feat_sorted = None if f is None else np.ascontiguousarray(f.reshape(h * w, -1)[self._order])
        self.reset()

    def reset(self) -> None:
        """Forget every observation: back to the prior (or the oracle)."""
        h, w = self.prior.shape
        base = self._oracle if self.config.method == "oracle" else self.prior.data
        self._current = np.array(base, dtype=np.float32).ravel()
        self._observed = np.full(h * w, np.nan, np.float32)
        self._fusion = CellFusion(h * w, self.config.observation_fusion, self.config.observation_fusion_max_count,
                                  self.config.lethal_cost)
        self._history: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._batch = 0
        self._predicted = np.zeros(h * w, bool)  # cells written by a cluster prediction
        self.shared_model_: dict | None = None  # 'krr_nerf_hazard': the last shared fit (weights, offsets, n)
        self._evidence: np.ndarray | None = None  # the field-evidence floor (H * W,), step 6
        self.field_evidence_model_: dict | None = None  # 'nerf_roughness': the last fit (bins, shares)

    @property
    def costmap(self) -> Grid2D:
        """The current global costmap (a copy): steps 1-5, raised to the field-evidence floor if on."""
        data = self._current if self._evidence is None else np.maximum(self._current, self._evidence)
        return self.prior.with_data(data.reshape(self.prior.shape).copy())

    @property
    def field_evidence(self) -> np.ndarray | None:
        """(H, W) float32 field-evidence floor of the latest update (step 6), None while off or unobserved."""
        return None if self._evidence is None else self._evidence.reshape(self.prior.shape).copy()

    @property
    def observed(self) -> np.ndarray:
        """(H, W) float32 observed cost per cell (its newest view, or the fused mean: `observation_fusion`),
        NaN where never observed."""
        return self._observed.reshape(self.prior.shape).copy()

    def update(self, samples_xy: np.ndarray, costs: np.ndarray) -> UpdateResult:
        """Add local observations (N, 2) map metres with costs (N,) and return the new costmap.

        Raises:
            InputError: wrong shapes or non-finite sample positions.
        """
        xy = np.asarray(samples_xy, dtype=np.float64)
        c = np.asarray(costs, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2 or c.shape != (xy.shape[0],):
            raise InputError(f"update: need samples_xy (N, 2) and costs (N,), got {xy.shape} and {c.shape}")
        if not np.all(np.isfinite(xy)):
            raise InputError("update: samples_xy holds NaN/inf")
        m = self.config.method
        i, j, inside = self.prior.world_to_cell(xy)
        keep = inside & np.isfinite(c)
        w = self.prior.shape[1]
        cells_all = (i * w + j)[keep]
        n_used = int(cells_all.size)
        if n_used == 0 or m in ("none", "oracle"):
            return UpdateResult(self.costmap, (), n_used)
        cells, inv = np.unique(cells_all, return_inverse=True)
        vals = np.bincount(inv, c[keep]) / np.bincount(inv)
        vals = self._fusion.add(cells, vals)
        self._observed[cells] = vals
        self._batch += 1
        touched: list[int] = []
        if m == "krr_nerf_hazard":
            if self._fit_shared():
                touched = [int(k) for k in np.unique(self.labels.ravel()[cells])]
        elif m in KRR_METHODS:
            labs = self.labels.ravel()[cells]
            for lab in np.unique(labs):
                if lab == self.config.ignore_label:
                    continue
                sel = labs == lab
                if self._refit(int(lab), cells[sel], vals[sel]):
                    touched.append(int(lab))
        obs = np.isfinite(self._observed)
        if self.config.prior_calibration == "offset":
            self._calibrate_prior(obs)
        self._current[obs] = np.minimum(self._observed[obs], self.config.max_observed_cost)
        if self.config.field_evidence_radius_m > 0:
            self._evidence = self._field_evidence_floor(obs)
        logger.debug("update: %d samples, %d cells, clusters %s", n_used, cells.size, touched)
        return UpdateResult(self.costmap, tuple(touched), n_used)

    def _refit(self, lab: int, cells: np.ndarray, vals: np.ndarray) -> bool:
        cfg = self.config
        old = self._history.get(lab)
        batch = np.full(cells.size, self._batch, np.int64)
        if old is not None:
            cells = np.concatenate([cells, old[0]])
            vals = np.concatenate([vals, old[1]])
            batch = np.concatenate([batch, old[2]])
            # newest first already (new batch concatenated in front); unique keeps the first occurrence
            _, first = np.unique(cells, return_index=True)
            first.sort()
            cells, vals, batch = cells[first], vals[first], batch[first]
        if cells.size > cfg.max_samples_per_cluster:
            newest = np.argsort(-batch, kind="stable")[: cfg.max_samples_per_cluster]
            newest.sort()
            cells, vals, batch = cells[newest], vals[newest], batch[newest]
        self._history[lab] = (cells, vals, batch)
        if cells.size < cfg.min_samples_to_fit:
            return False
        k = int(np.searchsorted(self._uniq, lab))
        s, e = self._starts[k], self._ends[k]
        # rows of the sorted feature table for the history cells: position of each cell in _order
        pos = self._rank_of(cells)
        model = LinearKRR(cfg.lambda_, cfg.fit_intercept).fit(self._feat_sorted[pos], vals)
        pred = np.clip(model.predict(self._feat_sorted[s:e]), 0.0, cfg.max_predicted_cost).astype(np.float32)
        idx = self._order[s:e]
        self._predicted[idx] = True
        if cfg.merge_policy == "replace":
            self._current[idx] = pred
        else:
            self._current[idx] = np.maximum(self.prior.data.ravel()[idx], pred)
        return True

    def _fit_shared(self) -> bool:
        """'krr_nerf_hazard': refit b + w.h + o_k on every observed cell and predict all cells."""
        cfg = self.config
        obs_idx = np.flatnonzero(np.isfinite(self._observed))
        if obs_idx.size < cfg.min_samples_shared:
            return False
        if obs_idx.size > cfg.max_samples_shared:
            obs_idx = obs_idx[np.linspace(0, obs_idx.size - 1, cfg.max_samples_shared).round().astype(np.int64)]
        y = np.clip(self._observed[obs_idx].astype(np.float64), 0.0, cfg.lethal_cost)
        if cfg.shared_model == "isotonic":
            return self._fit_isotonic(obs_idx, y)
        hx = self._hazard[obs_idx]
        labs = self.labels.ravel()[obs_idx]
        clusters, col = np.unique(labs, return_inverse=True)
        n, d, k = obs_idx.size, hx.shape[1], clusters.size
        a = np.zeros((n + d + k, 1 + d + k))
        a[:n, 0] = 1.0
        a[:n, 1:1 + d] = hx
        a[np.arange(n), 1 + d + col] = 1.0
        a[n + np.arange(d), 1 + np.arange(d)] = np.sqrt(cfg.shared_lambda * n)  # ridge rows
        a[n + d + np.arange(k), 1 + d + np.arange(k)] = np.sqrt(cfg.offset_lambda)
        rhs = np.concatenate([y, np.zeros(d + k)])
        lower = np.full(1 + d + k, -np.inf)
        lower[1:1 + d] = 0.0  # a rougher NeRF surface never lowers the cost
        sol = lsq_linear(a, rhs, bounds=(lower, np.full(1 + d + k, np.inf)), method="bvls")
        b, wts, offs = sol.x[0], sol.x[1:1 + d], sol.x[1 + d:]
        offset_of = np.zeros(int(self.labels.max()) + 2)
        offset_of[clusters] = offs
        pred = b + self._hazard @ wts + offset_of[self.labels.ravel()]
        self._current[:] = np.clip(pred, 0.0, cfg.max_predicted_cost).astype(np.float32)
        self._predicted[:] = True
        self.shared_model_ = {"intercept": float(b), "weights": wts.tolist(), "n": int(n), "clusters": int(k)}
        return True

    def _fit_isotonic(self, obs_idx: np.ndarray, y: np.ndarray) -> bool:
        """'isotonic': cost = f(rough_win), f non-decreasing, fitted (scipy.optimize.isotonic_regression,
        tied roughness pooled with its count as weight) on the observed cells; predicts the cells no
        rougher than the isotonic_min_support-th roughest observed cell. Rougher cells have no evidence
        yet: they keep (or return to) the prior, which calibration prices ('prior'), or take f's top
        ('extend': np.interp holds the last fitted value beyond the roughest observed level)."""
        cfg = self.config
        rough = self._hazard
        ux, inv = np.unique(rough[obs_idx], return_inverse=True)
        counts = np.bincount(inv).astype(np.float64)
        means = np.bincount(inv, y) / counts
        fit = isotonic_regression(means, weights=counts, increasing=True).x
        # the isotonic_min_support-th roughest observed cell, from the pooled ties (no second sort)
        k = min(cfg.isotonic_min_support, obs_idx.size)
        top = ux[::-1][int(np.searchsorted(np.cumsum(counts[::-1]), k))]
        covered = rough <= top if cfg.isotonic_beyond_support == "prior" else np.ones(rough.shape, bool)
        self._current[covered] = np.clip(np.interp(rough[covered], ux, fit), 0.0, cfg.max_predicted_cost)
        self._current[~covered] = self.prior.data.ravel()[~covered]  # observed cells are rewritten by update()
        self._predicted[:] = covered
        self.shared_model_ = {"model": "isotonic", "n": int(obs_idx.size), "support_max_rough": float(top),
                              "covered_cells": int(covered.sum()), "cost_range": [float(fit[0]), float(fit[-1])]}
        return True

    def _calibrate_prior(self, obs: np.ndarray) -> None:
        """Shift the prior of never-observed, never-predicted cells onto the observed scale."""
        prior = self.prior.data.ravel()
        # the quantile of the terrain cost, lethal cells left out: with 5-10 % of the observed
        # cells lethal (rocks, stereo outliers) a high quantile of all cells jumps to the
        # lethal cost and back as that share crosses 1 - q
        q = self.config.prior_calibration_quantile
        seen = self._observed[obs]
        terrain = seen[seen < self.config.lethal_cost]
        if terrain.size == 0:
            return
        offset = max(0.0, float(np.quantile(terrain, q) - np.median(prior[obs])))
        untouched = ~obs & ~self._predicted
        self._current[untouched] = np.minimum(prior[untouched] + offset, self.config.max_predicted_cost)
        self.prior_offset_ = offset

    def _field_evidence_floor(self, obs: np.ndarray) -> np.ndarray:
        """Step 6: field_evidence_cost * min(1, lethal share / field_evidence_share) per window (module docstring)."""
        cfg = self.config
        shape = self.prior.shape
        half = int(round(cfg.field_evidence_radius_m / self.prior.resolution_m))
        seen = obs.reshape(shape)
        lethal = seen & (np.nan_to_num(self._observed.reshape(shape), nan=0.0) >= cfg.lethal_cost)
        share, has = window_lethal_share(seen, lethal, half, cfg.field_evidence_min_observed)
        if self._rough_bin is not None:
            share = self._share_from_roughness(share.ravel(), has.ravel())
        floor = cfg.field_evidence_cost * np.minimum(1.0, share / cfg.field_evidence_share)
        return floor.astype(np.float32).ravel()

    def _share_from_roughness(self, share: np.ndarray, has: np.ndarray) -> np.ndarray:
        """'nerf_roughness': the windows' lethal share as a non-decreasing function of the NeRF roughness
        bin, fitted on the cells with window evidence and read for every cell (module docstring)."""
        cfg = self.config
        n_bins = cfg.field_evidence_bins
        b = self._rough_bin[has]
        count = np.bincount(b, minlength=n_bins).astype(np.float64)
        total = np.bincount(b, share[has], minlength=n_bins)
        ok = np.flatnonzero(count >= cfg.field_evidence_min_support)
        if ok.size == 0:
            self.field_evidence_model_ = {"bins_fitted": 0}
            return np.zeros_like(share)
        fit = isotonic_regression(total[ok] / count[ok], weights=count[ok], increasing=True).x
        per_bin = np.interp(np.arange(n_bins), ok, fit)  # held at the ends beyond the fitted bins
        self.field_evidence_model_ = {"bins_fitted": int(ok.size), "share_range": [float(fit[0]), float(fit[-1])],
                                      "roughest_bin_fitted": int(ok[-1])}
        return per_bin[self._rough_bin]

    def _rank_of(self, cells: np.ndarray) -> np.ndarray:
        if not hasattr(self, "_rank"):
            self._rank = np.empty(self._order.size, np.int64)
            self._rank[self._order] = np.arange(self._order.size)
        return self._rank[cells]

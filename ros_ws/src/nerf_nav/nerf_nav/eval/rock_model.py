"""Fitting the stereo costmap's rock classifier (StereoCostmapConfig.rock_*), on the equal-range frames.

Stereo's lethal rules mark a cell from its step alone, or from a weak step plus strong image contrast
(the fused rule). Each looks at one or two thresholds. The rock classifier is a logistic regression of
"this 1 m cell holds a rock taller than the clearance" on three per-cell inputs the costmap already has,
and the sun:

    step_ratio       the robust step above the local ground / the lethal step at the cell's range
    contrast         the grey-level std/mean of the cell's own pixels (shadows and lit faces)
    contrast_pooled  the mean contrast of the known cells of its window (a field of rocks, not a lone dark patch)
    sun_shadow       1 / tan(sun elevation), the shadow length per metre of height: one number per mission
                     (StereoCostmapConfig.sun_elevation_deg), so it moves the operating point with the light;
                     a low sun gives regolith long shadows and contrast too, a high sun gives rocks little

A rock is a tall step with a shadow beside it inside a field of contrast; passable small rocks give
contrast with low steps, regolith noise a lone step without contrast. The fit runs on the cells within
10 m of field-edge frames and their open-ground twins (perception.render_frames) of the training sites,
the small-rock sites contributing only negatives (their rocks are below the clearance).

The operating point is fixed on the training sites by one rule: of the thresholds whose precision is
>= the target on *every* training site that has rock cells, the one with the highest recall on its
worst such site. The threshold is folded into the bias, so the costmap marks lethal where score >= 0.

The fit is plain L2-regularised logistic regression on standardised inputs by scipy's L-BFGS (the
pinned environment has no scikit-learn; the objective is convex with an analytic gradient).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import minimize

from nerf_nav.eval.perception import frame_cells
from nerf_nav.planning.stereo_costmap import StereoCostmap, StereoCostmapConfig, sun_shadow

FEATURES = ("step_ratio", "contrast", "contrast_pooled", "sun_shadow")


@dataclasses.dataclass
class RockCells:
    """Known cells near the rover with all rock-score inputs: features, truth and which frame saw them."""

    X: np.ndarray  # (n, len(FEATURES)) in FEATURES order; NaN rows: cells the score cannot decide
    rock: np.ndarray  # (n,) a rock taller than the clearance in the cell
    field_frame: np.ndarray  # (n,) seen from a field-edge pose (False: its open-ground twin)
    fixed: np.ndarray  # (n,) lethal whatever the score: steep, or undecided and lethal by the step rule

    def __post_init__(self) -> None:
        n = len(self.X)
        if self.X.ndim != 2 or self.X.shape[1] != len(FEATURES) or not (len(self.rock) == len(self.field_frame)
                                                                         == len(self.fixed) == n):
            raise ValueError(f"RockCells: X {self.X.shape}, rock {self.rock.shape}, field_frame "
                             f"{self.field_frame.shape}, fixed {self.fixed.shape} disagree")

    @property
    def decided(self) -> np.ndarray:
        """Cells with every input (the ones the fit uses)."""
        return np.all(np.isfinite(self.X), axis=1)

    @staticmethod
    def concat(parts: list[RockCells]) -> RockCells:
        return RockCells(*(np.concatenate([getattr(p, f.name) for p in parts]) for f in dataclasses.fields(RockCells)))


def rock_cells(frames: dict, config: StereoCostmapConfig, disparities: dict, max_range_m: float = 10.0) -> RockCells:
    """Every known cell within max_range_m of render_frames' poses: the rock-score inputs, the truth, and
    whether the costmap marks it lethal whatever the score (`fixed`: the costmap under a rock score that
    never fires), so an operating point is scored on what the costmap will publish. The sun is
    `config.sun_elevation_deg` (the frames' light)."""
    never = StereoCostmap(dataclasses.replace(config, rock_model=True, contrast_lethal=0.0, rock_bias=-1e9,
                                              rock_w_step_ratio=0.0, rock_w_contrast=0.0, rock_w_contrast_pooled=0.0,
                                              rock_w_sun_shadow=0.0))
    shadow = sun_shadow(config.sun_elevation_deg)
    gt = frames["world"].ground_truth(1.0)
    parts = []
    for kind in ("field", "open"):
        for i, f in enumerate(frames[kind]):
            fc = frame_cells(f, never, gt, disparity=disparities[kind][i], geometric=False)
            near = fc.range_m < max_range_m
            x = np.stack([fc.step_ratio, fc.contrast, fc.contrast_pooled, np.full(fc.contrast.shape, shadow)],
                         axis=1)[near]
            parts.append(RockCells(x, fc.rock[near].astype(bool), np.full(int(near.sum()), kind == "field"),
                                   fc.cost[near] >= never.config.lethal_cost))
    if not parts:
        return RockCells(np.zeros((0, len(FEATURES))), *(np.zeros(0, bool) for _ in range(3)))
    return RockCells.concat(parts)


def fit_logistic(X: np.ndarray, y: np.ndarray, l2: float = 1e-2) -> tuple[float, np.ndarray]:
    """L2-regularised logistic regression -> (bias, weights) in the inputs' own units (logit = bias + X @ w).

    The inputs are standardised for the fit (the penalty then weighs every input alike; the bias is not
    penalised), and the result is mapped back so the costmap needs no scaler.

    Raises:
        ValueError: empty, non-finite or one-class data.
    """
    X = np.asarray(X, float)
    y = np.asarray(y, float).ravel()
    if X.ndim != 2 or X.shape[0] != y.shape[0] or X.shape[0] == 0:
        raise ValueError(f"need (n, d) inputs and (n,) labels with n > 0, got {X.shape} and {y.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("inputs hold NaN/inf")
    if y.min() == y.max():
        raise ValueError("labels are all one class; a logistic fit needs both")
    mu, sd = X.mean(axis=0), X.std(axis=0)
    sd = np.where(sd > 0, sd, 1.0)
    Z = np.c_[(X - mu) / sd, np.ones(len(X))]
    penal = np.r_[np.ones(X.shape[1]), 0.0]

    def objective(w):
        s = Z @ w
        loss = np.logaddexp(0.0, s) - y * s
        grad = Z.T @ (0.5 * (1.0 + np.tanh(0.5 * s)) - y)  # sigmoid without overflow
        return loss.mean() + l2 * float(penal @ (w * w)), grad / len(y) + 2.0 * l2 * penal * w

    res = minimize(objective, np.zeros(Z.shape[1]), jac=True, method="L-BFGS-B")
    if not res.success:
        raise RuntimeError(f"logistic fit did not converge: {res.message}")
    w = res.x[:-1] / sd
    return float(res.x[-1] - w @ mu), w


def precision_recall(score: np.ndarray, cells: RockCells, threshold: float) -> tuple[float, float]:
    """Precision and recall of what the costmap marks lethal (score >= threshold, or `fixed`) against the rock
    mask, on the field-edge frames' cells. NaN scores never reach the threshold."""
    with np.errstate(invalid="ignore"):
        marked = ((np.nan_to_num(score, nan=-np.inf) >= threshold) | cells.fixed) & cells.field_frame
    truth = cells.rock & cells.field_frame
    tp = int((marked & truth).sum())
    return (tp / int(marked.sum()) if marked.any() else math.nan, tp / int(truth.sum()) if truth.any() else math.nan)


def choose_threshold(scores: list[np.ndarray], cells: list[RockCells], min_precision: float) -> dict:
    """The operating point of the rule in the module docstring, over the sites with rock cells.

    Returns {'threshold', 'worst_precision', 'worst_recall', 'met'}; when no threshold reaches the precision
    on every site, the one with the best worst-site precision (met False).
    """
    sites = [(s, c) for s, c in zip(scores, cells) if (c.rock & c.field_frame).any()]
    if not sites:
        raise ValueError("no site has rock cells on its field-edge frames")
    pool = np.concatenate([s for s, _ in sites])
    pool = pool[np.isfinite(pool)]
    best = None
    fallback = None
    for t in np.unique(np.quantile(pool, np.linspace(0.5, 0.9995, 600))):
        pr = [precision_recall(s, c, t) for s, c in sites]
        p = min((x for x, _ in pr), key=lambda v: -math.inf if math.isnan(v) else v)
        r = min(x for _, x in pr)
        if math.isnan(p):
            continue
        if p >= min_precision and (best is None or r > best["worst_recall"]):
            best = {"threshold": float(t), "worst_precision": p, "worst_recall": r, "met": True}
        if fallback is None or p > fallback["worst_precision"]:
            fallback = {"threshold": float(t), "worst_precision": p, "worst_recall": r, "met": False}
    if best is None and fallback is None:
        raise ValueError("no threshold marks any cell of the field-edge frames")
    return best or fallback


def rock_config(config: StereoCostmapConfig, bias: float, weights: np.ndarray, threshold: float) -> StereoCostmapConfig:
    """`config` with the rock classifier on: the fitted logit shifted so that score >= 0 is the operating point."""
    w = [float(v) for v in weights]
    return dataclasses.replace(config, rock_model=True, contrast_lethal=0.0, rock_bias=float(bias - threshold),
                               rock_w_step_ratio=w[0], rock_w_contrast=w[1], rock_w_contrast_pooled=w[2],
                               rock_w_sun_shadow=w[3])

"""How well each NeRF feature tells a rock field from its surroundings (AUC per feature).

Cells: every 1 m cell of the region; positives are inside a rock field, negatives are
outside it but within `ring_m` of it (the ground a detour would use), and, in `auc_all`,
every cell outside it (the ground a map-wide cost model must tell it from). `median_ratio`:
a non-negative hazard feature's median in the field over its median outside. Compared: the
paper's regressors (each cell's mean ray colour and mean ray height) and the hazard
features of planning/hazard_features.py.

`capture_band_aucs` asks whether a feature carries the field or the capture: the aerial
capture (sim/aerial.py) flies its low rings over the region's middle, so the detail the
NeRF holds, and with it the roughness it renders, falls off with the capture's ring
coordinate (`look_ellipse_radius`). Field and outside cells are compared within bands of
that coordinate, where the capture gave both the same detail; `matched` pools the bands,
each weighted by its field cells (a stratified AUC).
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from nerf_nav.eval.perception import auc
from nerf_nav.nerf.map import NerfMap
from nerf_nav.planning.clusters import feature_rays
from nerf_nav.planning.hazard_features import NAMES, hazard_features
from nerf_nav.sim.aerial import look_ellipse_radius
from nerf_nav.sim.scenario import Scenario
from nerf_nav.sim.world import World


def _raster_and_field(nerf: NerfMap, scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """The map's 1 m feature raster over the scenario's region and the rock-field mask of the same cells."""
    r = scenario.region
    phi = nerf.feature_raster(r.x_min, r.y_min, r.x_max, r.y_max, 1.0)
    field = World.from_scenario(scenario).ground_truth(1.0).rock_field_mask
    if field.shape != phi.shape[:2]:
        raise ValueError(f"truth {field.shape} and feature raster {phi.shape[:2]} differ")
    return phi, field


def feature_aucs(nerf: NerfMap, scenario: Scenario, ring_m: float = 40.0, window_m: float = 5.0) -> dict:
    phi, field = _raster_and_field(nerf, scenario)
    ring = ndimage.binary_dilation(field, iterations=int(ring_m)) & ~field
    rays = feature_rays(phi, np.float64)
    channels = {"mean_colour (paper)": rays[..., :3].mean(axis=(-1, -2)),
                "mean_height (paper)": -rays[..., 3].mean(axis=-1)}
    hf = hazard_features(phi, 1.0, window_m)
    channels.update({n: hf[..., i] for i, n in enumerate(NAMES)})
    other = ~field
    return {"n_field": int(field.sum()), "n_ring": int(ring.sum()), "n_other": int(other.sum()), "ring_m": ring_m,
            "map_hash": nerf.map_hash,
            "auc": {k: round(auc(v[field], v[ring]), 3) for k, v in channels.items()},
            "auc_all": {k: round(auc(v[field], v[other]), 3) for k, v in channels.items()},
            "median_ratio": {k: round(float(np.median(channels[k][field]) / np.median(channels[k][other])), 2)
                             for k in NAMES if np.median(channels[k][other]) > 0}}


BAND_EDGES = (0.0, 0.1, 0.2, 0.3, 0.4, 0.6)  #: bands of the capture's ring coordinate (lowest ring: 0.15)
MIN_BAND_CELLS = 50  #: a band with fewer field or outside cells is left out


def band_aucs(channels: dict, field: np.ndarray, rho: np.ndarray, edges=BAND_EDGES,
              min_cells: int = MIN_BAND_CELLS) -> dict:
    """Field vs outside AUC of each channel within each band [lo, hi) of rho (all (H, W)).

    Returns {"bands": [{lo, hi, n_field, n_other, auc: {name: AUC}, median_field: {..},
    median_other: {..}}], "matched": {name: AUC weighted by each band's field cells},
    "n_field_matched": field cells in the kept bands}; bands with fewer than min_cells field
    or outside cells (or an undefined AUC) are left out, so `matched` speaks for
    n_field_matched of the field's cells only.
    """
    field = np.asarray(field, bool)
    rho = np.asarray(rho, float)
    if field.shape != rho.shape or any(np.shape(v) != field.shape for v in channels.values()):
        raise ValueError(f"field {field.shape}, rho {rho.shape} and channels must share one shape")
    bands = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (rho >= lo) & (rho < hi)
        pos, neg = inside & field, inside & ~field
        if pos.sum() < max(min_cells, 1) or neg.sum() < max(min_cells, 1):
            continue
        aucs = {k: auc(v[pos], v[neg]) for k, v in channels.items()}
        if not all(np.isfinite(list(aucs.values()))):
            continue
        bands.append({"lo": float(lo), "hi": float(hi), "n_field": int(pos.sum()), "n_other": int(neg.sum()),
                      "auc": {k: round(a, 3) for k, a in aucs.items()},
                      "median_field": {k: float(np.median(v[pos])) for k, v in channels.items()},
                      "median_other": {k: float(np.median(v[neg])) for k, v in channels.items()}})
    weights = np.array([b["n_field"] for b in bands], float)
    matched = {k: (round(float(np.dot(weights, [b["auc"][k] for b in bands]) / weights.sum()), 3) if bands else None)
               for k in channels}
    return {"bands": bands, "matched": matched, "n_field_matched": int(weights.sum())}


def capture_band_aucs(nerf: NerfMap, scenario: Scenario, window_m: float = 5.0, edges=BAND_EDGES) -> dict:
    """`band_aucs` of the hazard features on a map's 1 m raster, bands of the capture's ring coordinate."""
    r = scenario.region
    phi, field = _raster_and_field(nerf, scenario)
    h, w = field.shape
    xc = r.x_min + np.arange(w) + 0.5
    yc = r.y_min + np.arange(h) + 0.5
    rho = look_ellipse_radius(r, xc[None, :], yc[:, None])
    hf = hazard_features(phi, 1.0, window_m)
    channels = {n: hf[..., i] for i, n in enumerate(NAMES)}
    out = band_aucs(channels, field, rho, edges)
    out.update({"map_hash": nerf.map_hash, "n_field": int(field.sum()),
                "auc_all": {k: round(auc(v[field], v[~field]), 3) for k, v in channels.items()},
                "field_rho": ([round(float(rho[field].min()), 3), round(float(rho[field].max()), 3)]
                              if field.any() else None)})
    return out


SIGMA_EDGES_M = (0.05, 0.1, 0.2, 0.5)  #: vertical standard deviations the point support is counted below


def point_support(xyz: np.ndarray, sigma_z: np.ndarray, scenario: Scenario, sigma_edges=SIGMA_EDGES_M,
                  groups: np.ndarray | None = None) -> dict:
    """How much triangulated geometry lands in the rock field, and how accurate it is.

    xyz (N, 3) map-frame points [m] and their vertical standard deviation sigma_z (N,) [m]
    (nerf/points.py). Returns the points' error against the simulator's true height
    (`abs_error_m`: median and 90th percentile; `within_2_sigma`), and for each sigma
    threshold the points below it per 1 m cell inside the field and outside it, with the
    field's rock heights from the scenario (`rock_height_m`: the smallest and largest rock
    of its fields) to read them against. groups: an optional (N,) label per point (e.g. the
    altitude of the view that saw it); `by_group` then gives each label's count, median
    sigma_z and median error.
    """
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    sigma_z = np.asarray(sigma_z, dtype=np.float64).reshape(-1)
    if len(xyz) != len(sigma_z):
        raise ValueError(f"{len(xyz)} points but {len(sigma_z)} sigmas")
    world = World.from_scenario(scenario)
    field = world.ground_truth(1.0).rock_field_mask
    r = scenario.region
    j = np.floor(xyz[:, 0] - r.x_min).astype(np.int64)
    i = np.floor(xyz[:, 1] - r.y_min).astype(np.int64)
    ok = (i >= 0) & (i < field.shape[0]) & (j >= 0) & (j < field.shape[1])
    in_field = np.zeros(len(xyz), bool)
    in_field[ok] = field[i[ok], j[ok]]
    err = np.abs(xyz[:, 2] - world.height_at(xyz[:, 0], xyz[:, 1])) if len(xyz) else np.zeros(0)
    n_field, n_out = int(field.sum()), int(field.size - field.sum())
    ratio = float(scenario.terrain.rock_height_ratio)
    diam = [d for f in scenario.rock_fields for d in f.diameter_m]
    per = []
    for s in sigma_edges:
        k = sigma_z < s
        per.append({"sigma_below_m": s, "n_points": int(k.sum()), "n_field": int((k & in_field).sum()),
                    "per_field_cell": round(float((k & in_field).sum()) / max(n_field, 1), 4),
                    "per_outside_cell": round(float((k & ok & ~in_field).sum()) / max(n_out, 1), 4)})
    by_group = None
    if groups is not None:
        groups = np.asarray(groups).reshape(-1)
        if len(groups) != len(xyz):
            raise ValueError(f"{len(xyz)} points but {len(groups)} group labels")
        by_group = [{"group": g.item() if hasattr(g, "item") else g, "n_points": int((groups == g).sum()),
                     "median_sigma_z_m": round(float(np.median(sigma_z[groups == g])), 3),
                     "median_abs_error_m": round(float(np.median(err[groups == g])), 3)} for g in np.unique(groups)]
    return {"n_points": int(len(xyz)), "n_in_region": int(ok.sum()), "n_field_points": int(in_field.sum()),
            "by_group": by_group,
            "n_field_cells": n_field,
            "abs_error_m": {"median": round(float(np.median(err)), 3) if len(err) else None,
                            "p90": round(float(np.percentile(err, 90)), 3) if len(err) else None},
            "within_2_sigma": round(float(np.mean(err <= 2 * sigma_z)), 3) if len(err) else None,
            "median_sigma_z_m": round(float(np.median(sigma_z)), 3) if len(sigma_z) else None,
            "rock_height_m": ([round(min(diam) * ratio, 3), round(max(diam) * ratio, 3)] if diam else None),
            "by_sigma": per}

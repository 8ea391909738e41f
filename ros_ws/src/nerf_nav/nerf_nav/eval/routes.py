"""Where a run's true cost came from: inside a rock field or on the way around it.

A run's true cost (sim/rover.py) is one contact cost per rock touched plus the terrain
cost C* (no lethal term) integrated along the path. `route_breakdown` splits the
terrain part of a recorded trajectory into what was driven inside a scenario rock field
and what was driven outside, and says how close the route came to a field. So a method
that avoids a field by a long detour (cost outside, distance up) reads apart from one
that cuts through it (cost inside, contacts up).

Approximation: the summaries record the pose every sensor period (2 s, up to ~7 m), and
the path between two poses is taken as their chord, resampled every `step_m`; the
rover drove an arc. `terrain_cost + contacts` therefore differs a little from the
recorded `true_cost`; the breakdown keeps that residual so a reader can see how little.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from nerf_nav.sim.world import GroundTruth, GroundTruthConfig


def field_distance_m(gt: GroundTruth) -> np.ndarray:
    """(H, W) distance [m] from each cell centre to the nearest rock-field cell (0 inside)."""
    if not gt.rock_field_mask.any():
        return np.full(gt.shape, np.inf)
    return ndimage.distance_transform_edt(~gt.rock_field_mask) * gt.resolution_m


def resample_path(xy: np.ndarray, step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points at the middle of pieces at most `step_m` long along the polyline `xy` (N, 2),
    and each piece's length [m]."""
    xy = np.asarray(xy, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"path must be (N, 2) x, y, got shape {xy.shape}")
    if not np.isfinite(xy).all():
        raise ValueError("path has non-finite points")
    if not step_m > 0:
        raise ValueError(f"step_m must be > 0, got {step_m}")
    if len(xy) < 2:
        return np.zeros((0, 2)), np.zeros(0)
    seg = np.diff(xy, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    n = np.maximum(1, np.ceil(length / step_m).astype(int))
    idx = np.repeat(np.arange(len(seg)), n)
    first = np.cumsum(n) - n
    frac = (np.arange(idx.size) - first[idx] + 0.5) / n[idx]
    return xy[idx] + frac[:, None] * seg[idx], (length / n)[idx]


def route_breakdown(trajectory, gt: GroundTruth, step_m: float = 0.25, dist: np.ndarray | None = None) -> dict:
    """Split a trajectory's terrain cost into inside / outside the rock fields.

    trajectory: rows (t, x, y, ...) as in a run's summary.json. Points outside the
    grid are counted in `off_grid_m` and priced nowhere. `min_field_distance_m` is None on a
    site without rock fields. `dist`: `field_distance_m(gt)`,
    passed in when many runs share one ground truth.
    """
    traj = np.asarray(trajectory, dtype=np.float64)
    if traj.ndim != 2 or traj.shape[1] < 3:
        raise ValueError(f"trajectory must be rows of (t, x, y, ...), got shape {traj.shape}")
    pts, ds = resample_path(traj[:, 1:3], step_m)
    r, c = gt.cell_of(pts[:, 0], pts[:, 1])
    on = (r >= 0) & (r < gt.shape[0]) & (c >= 0) & (c < gt.shape[1])
    r, c, d_on = r[on], c[on], ds[on]
    inside = gt.rock_field_mask[r, c]
    cost = gt.passable_cost[r, c].astype(np.float64) * d_on
    dist = field_distance_m(gt) if dist is None else dist
    near = dist[r, c]
    return {"path_m": float(ds.sum()), "field_m": float(d_on[inside].sum()),
            "terrain_cost_field": float(cost[inside].sum()), "terrain_cost_outside": float(cost[~inside].sum()),
            "min_field_distance_m": float(near.min()) if near.size and np.isfinite(near.min()) else None,
            "off_grid_m": float(ds[~on].sum())}


def run_breakdown(summary: dict, gt: GroundTruth, step_m: float = 0.25, dist: np.ndarray | None = None,
                  contact_cost: float = GroundTruthConfig().rock_contact_cost) -> dict:
    """`route_breakdown` of one run's summary.json, with its outcome, contacts and the residual
    of terrain cost + contacts (at `contact_cost` each) against the recorded true cost."""
    for key in ("trajectory", "true_cost", "collisions", "outcome"):
        if key not in summary:
            raise ValueError(f"run summary {summary.get('run', '?')!r} has no {key!r}")
    b = route_breakdown(summary["trajectory"], gt, step_m, dist)
    total = b["terrain_cost_field"] + b["terrain_cost_outside"] + contact_cost * float(summary["collisions"])
    return {"run": summary.get("run"), "method": summary.get("method"), "seed": summary.get("seed"),
            "map_hash": summary.get("map_hash"), "outcome": summary["outcome"],
            "true_cost": float(summary["true_cost"]), "collisions": int(summary["collisions"]),
            "field_collisions": int(summary.get("field_collisions", 0)), **b,
            "true_cost_residual": float(summary["true_cost"]) - total}


def _median(values: list) -> float | None:
    """Median of the values that are not None (None if there are none)."""
    kept = [v for v in values if v is not None]
    return float(np.median(kept)) if kept else None


def summarise(rows: list[dict]) -> dict:
    """Per-method medians of a group of `run_breakdown` rows, and how many runs entered a field."""
    keys = ("true_cost", "path_m", "field_m", "terrain_cost_field", "terrain_cost_outside",
            "min_field_distance_m", "collisions", "true_cost_residual")
    out = {}
    for method in sorted({r["method"] for r in rows}):
        mine = [r for r in rows if r["method"] == method]
        out[method] = {"n": len(mine), "entered_field": sum(r["field_m"] > 0 for r in mine),
                       "reached": sum(r["outcome"] == "reached" for r in mine),
                       **{f"median_{k}": _median([r[k] for r in mine]) for k in keys}}
    return out

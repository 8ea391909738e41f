"""Does the global map price a rock field above the ground around it?

The method's promise is that once the rover has seen part of a hazard, the NeRF tells
the global map where the rest of it is. This module measures that on recorded frames:
for each global costmap, the cost of the cells inside a scenario rock field against the
cells of a ring around it (within `ring_m` outside the field), as medians and as the
probability that a field cell costs more than a ring cell (the AUC, Mann-Whitney U over
the cells: 0.5 = the map does not tell the field from its surroundings, ties count
half), and the share of the frame's plan that runs inside a field.

It reads only numpy arrays and polygons; `scripts/eval_field_pricing.py` takes them from a
recorded bag (/global_costmap, /plan, /odom) and the scenario. This is evaluation code: the
planner never sees a scenario's fields.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy import ndimage, stats


@dataclasses.dataclass(frozen=True)
class FieldRegions:
    """Cells of one grid geometry: inside a rock field, in the ring around the fields, and each
    cell's distance to the nearest field cell [m]."""

    inside: np.ndarray  # (H, W) bool
    ring: np.ndarray  # (H, W) bool
    distance_m: np.ndarray  # (H, W) float, 0 inside


def regions(field_mask: np.ndarray, resolution_m: float, ring_m: float) -> FieldRegions:
    """The field cells (`field_mask`, True inside a field), the ring of cells within `ring_m` of a
    field cell and outside every field, and the distance transform. ValueError on an empty
    field mask (a site without a rock field has nothing to price) or a non-positive ring."""
    inside = np.asarray(field_mask, dtype=bool)
    if inside.ndim != 2:
        raise ValueError(f"field mask must be 2-D, got shape {inside.shape}")
    if not inside.any():
        raise ValueError("no cell of the grid lies in a rock field: nothing to price")
    if not (np.isfinite(resolution_m) and resolution_m > 0 and np.isfinite(ring_m) and ring_m > 0):
        raise ValueError(f"resolution_m ({resolution_m}) and ring_m ({ring_m}) must be finite and > 0")
    dist = ndimage.distance_transform_edt(~inside) * resolution_m
    return FieldRegions(inside, (~inside) & (dist <= ring_m), dist)


def auc_greater(a: np.ndarray, b: np.ndarray) -> float:
    """P(a > b) + P(a == b) / 2 over all pairs of finite values (Mann-Whitney U / (n_a n_b));
    NaN where either side has no finite value."""
    a, b = np.asarray(a, dtype=np.float64).ravel(), np.asarray(b, dtype=np.float64).ravel()
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if not a.size or not b.size:
        return float("nan")
    if np.ptp(np.concatenate([a, b])) == 0:
        return 0.5  # every value equal (scipy's U is undefined without any spread)
    return float(stats.mannwhitneyu(a, b, alternative="two-sided").statistic / (a.size * b.size))


def price_frame(cost: np.ndarray, reg: FieldRegions, lethal_cost: float) -> dict:
    """One costmap (H, W) [cost units, NaN unknown] against the field and ring cells."""
    cost = np.asarray(cost, dtype=np.float64)
    if cost.shape != reg.inside.shape:
        raise ValueError(f"costmap shape {cost.shape} != field mask shape {reg.inside.shape}")
    f, r = cost[reg.inside], cost[reg.ring]

    def med(v):
        v = v[np.isfinite(v)]
        return float(np.median(v)) if v.size else None

    known = np.isfinite(f)
    with np.errstate(invalid="ignore"):
        costly = f >= 0.99 * lethal_cost
    return {"field_median": med(f), "ring_median": med(r), "auc_field_vs_ring": auc_greater(f, r),
            "field_unknown_share": float(1.0 - known.mean()),
            "field_lethal_share": float(costly[known].mean()) if known.any() else None}


def plan_field_share(path_xy: np.ndarray, field_mask: np.ndarray, origin_xy, resolution_m: float) -> float | None:
    """Share of a plan's poses whose cell lies inside a field (None for an empty plan); poses off
    the grid count as outside."""
    p = np.asarray(path_xy, dtype=np.float64).reshape(-1, 2)
    p = p[np.isfinite(p).all(axis=1)]
    if not len(p):
        return None
    j = np.floor((p[:, 0] - origin_xy[0]) / resolution_m).astype(int)
    i = np.floor((p[:, 1] - origin_xy[1]) / resolution_m).astype(int)
    h, w = field_mask.shape
    on = (i >= 0) & (i < h) & (j >= 0) & (j < w)
    inside = np.zeros(len(p), dtype=bool)
    inside[on] = field_mask[i[on], j[on]]
    return float(inside.mean())


def cluster_composition(labels: np.ndarray, inside: np.ndarray, min_share: float = 0.05) -> list[dict]:
    """The terrain clusters that hold at least `min_share` of the field's cells, largest share
    first: each cluster's label, size, share of the field and purity (its share of cells inside a
    field). A pure cluster that holds the whole field lets the regression price the field apart;
    a field spread over clusters that are mostly open ground gets open ground's price."""
    labels = np.asarray(labels)
    if labels.shape != inside.shape:
        raise ValueError(f"labels shape {labels.shape} != field mask shape {inside.shape}")
    valid = labels >= 0
    n_field = int((inside & valid).sum())
    if not n_field:
        return []
    ids, field_counts = np.unique(labels[inside & valid], return_counts=True)
    out = []
    for k, n in zip(ids, field_counts):
        size = int((labels == k).sum())
        if n / n_field >= min_share:
            out.append({"label": int(k), "cells": size, "share_of_field": float(n / n_field),
                        "purity": float(n / size)})
    return sorted(out, key=lambda c: -c["share_of_field"])


def summarise(frames: list[dict], near_m: float) -> dict:
    """The frames' story: how many there were, how many had the rover within `near_m` of a field,
    the first such frame and the last frame before the rover was first inside a field (or the last
    frame when it never was), and the medians over the near frames."""
    near = [f for f in frames if f.get("rover_field_distance_m") is not None and f["rover_field_distance_m"] <= near_m]
    entered = next((k for k, f in enumerate(frames) if f.get("rover_field_distance_m") == 0.0), None)
    before = frames[entered - 1] if entered else (frames[-1] if frames and entered is None else None)

    def median_of(key):
        v = [f[key] for f in near if f.get(key) is not None and np.isfinite(f[key])]
        return float(np.median(v)) if v else None

    keys = ("field_median", "ring_median", "auc_field_vs_ring", "plan_field_share")
    return {"frames": len(frames), "near_frames": len(near), "near_m": near_m,
            "entered_field_at_s": frames[entered]["t"] if entered is not None else None,
            "first_near": near[0] if near else None, "last_before_entry": before,
            "near_medians": {k: median_of(k) for k in keys}, "largest_drop": largest_drop(frames)}


def largest_drop(frames: list[dict]) -> dict | None:
    """The one update that lowered the field's median cost most: its time, the median before and
    after and the AUC before and after (None when no update lowered it)."""
    best = None
    for a, b in zip(frames, frames[1:]):
        if a.get("field_median") is None or b.get("field_median") is None:
            continue
        drop = a["field_median"] - b["field_median"]
        if drop > 0 and (best is None or drop > best[0]):
            best = (drop, a, b)
    if best is None:
        return None
    _, a, b = best
    return {"t": b["t"], "field_median_before": a["field_median"], "field_median_after": b["field_median"],
            "auc_before": a["auc_field_vs_ring"], "auc_after": b["auc_field_vs_ring"],
            "rover_field_distance_m": b.get("rover_field_distance_m")}


def price_run(maps, plans, odoms, field_mask_of, lethal_cost: float, ring_m: float, near_m: float,
              clusters=None) -> dict:
    """Every global costmap of a run priced against the fields.

    maps: (t, cost (H, W), origin_xy, resolution_m) in time order; plans: (t, (N, 2) poses);
    odoms: (t, x, y); field_mask_of(shape, origin_xy, resolution_m) -> (H, W) bool, the fields on
    that grid (called once per grid geometry). Each costmap is paired with the newest plan and pose
    stamped at or before it. clusters: optional (labels (H, W), origin_xy, resolution_m), the terrain
    clusters of the run's map (their composition against the fields is reported)."""
    frames, cache = [], {}
    plan_t = np.array([p[0] for p in plans]) if plans else np.zeros(0)
    odom_t = np.array([o[0] for o in odoms]) if odoms else np.zeros(0)
    for t, cost, origin, res in maps:
        key = (cost.shape, tuple(origin), res)
        if key not in cache:
            mask = field_mask_of(cost.shape, origin, res)
            cache[key] = (mask, regions(mask, res, ring_m))
        mask, reg = cache[key]
        frame = {"t": float(t), **price_frame(cost, reg, lethal_cost), "plan_field_share": None,
                 "rover_xy": None, "rover_field_distance_m": None}
        k = int(np.searchsorted(plan_t, t + 1e-6)) - 1
        if k >= 0:
            frame["plan_field_share"] = plan_field_share(plans[k][1], mask, origin, res)
        k = int(np.searchsorted(odom_t, t + 1e-6)) - 1
        if k >= 0:
            x, y = float(odoms[k][1]), float(odoms[k][2])
            frame["rover_xy"] = [round(x, 2), round(y, 2)]
            j, i = int(np.floor((x - origin[0]) / res)), int(np.floor((y - origin[1]) / res))
            if 0 <= i < mask.shape[0] and 0 <= j < mask.shape[1]:
                frame["rover_field_distance_m"] = float(reg.distance_m[i, j])
        frames.append(frame)
    composition = None
    if clusters is not None:
        labels, origin, res = clusters
        composition = cluster_composition(labels, field_mask_of(np.shape(labels), origin, res))
    return {"ring_m": ring_m, "frames": frames, "summary": summarise(frames, near_m), "field_clusters": composition}


def read_bag_frames(bag, lethal_cost: float) -> tuple[list, list, list, tuple | None]:
    """(maps, plans, odoms, clusters) of `price_run` from a recorded bag's /global_costmap
    (OccupancyGrid, Nav2 cost scale: `planning.occupancy`, back to cost units), /plan and /odom,
    stamped with their header times [s], and the first /global_costmap/clusters (labels modulo 100,
    as the costmap_updater publishes them; None if the bag has none). ValueError on a rotated
    costmap (the global map is axis-aligned in `map`)."""
    from nerf_nav.bag.reader import iter_messages
    from nerf_nav.planning.occupancy import occupancy_to_cost

    maps, plans, odoms, clusters = [], [], [], None
    for topic, _, m in iter_messages(bag, ["/global_costmap", "/plan", "/odom", "/global_costmap/clusters"]):
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        if topic == "/global_costmap/clusters":
            if clusters is None:
                info = m.info
                clusters = (np.asarray(m.data, dtype=np.int8).reshape(info.height, info.width).astype(np.int16),
                            (float(info.origin.position.x), float(info.origin.position.y)), float(info.resolution))
        elif topic == "/global_costmap":
            info = m.info
            q = info.origin.orientation
            if abs(q.z) > 1e-9 or abs(q.x) > 1e-9 or abs(q.y) > 1e-9:
                raise ValueError(f"{bag}: /global_costmap at t={t:.1f} s is rotated; only axis-aligned maps are priced")
            occ = np.asarray(m.data, dtype=np.int8).reshape(info.height, info.width)
            maps.append((t, occupancy_to_cost(occ, lethal_cost),
                         (float(info.origin.position.x), float(info.origin.position.y)), float(info.resolution)))
        elif topic == "/plan":
            plans.append((t, np.array([[p.pose.position.x, p.pose.position.y] for p in m.poses]).reshape(-1, 2)))
        else:
            odoms.append((t, m.pose.pose.position.x, m.pose.pose.position.y))
    for seq in (maps, plans, odoms):
        seq.sort(key=lambda item: item[0])
    return maps, plans, odoms, clusters


def detour_premium(cost: np.ndarray, field_mask: np.ndarray, origin_xy, resolution_m: float, start_xy, goal_xy,
                   astar_config, inflation) -> dict | None:
    """What keeping out of the field costs the planner on this costmap.

    The planner's best path (A* on the inflated map, as the global planner plans it) against
    the best path with every field cell lethal. `break_even_premium` is the cost every field cell
    would need on top of its own for the two to cost the same: (avoiding - best) / (metres of
    the best path in the field), to first order (the inflation's halo around a raised field
    is left out); None when the best path keeps out of the field already. Field cells within
    the inflation radius plus two cells of the rover stay as they are, so that a rover at the
    field's edge is not walled in. None when either search finds no path (a rover shut in, or
    a goal behind the field only)."""
    from nerf_nav.errors import NerfNavError
    from nerf_nav.planning import astar
    from nerf_nav.planning.grid import Grid2D
    from nerf_nav.planning.inflation import inflate

    lethal = astar_config.lethal_cost
    grid = Grid2D(np.asarray(cost, dtype=np.float32), resolution_m, float(origin_xy[0]), float(origin_xy[1]))
    h, w = field_mask.shape
    yy, xx = np.mgrid[0:h, 0:w]
    near_rover = np.hypot(origin_xy[0] + (xx + 0.5) * resolution_m - start_xy[0],
                          origin_xy[1] + (yy + 0.5) * resolution_m - start_xy[1]) <= inflation.radius_m + 2 * resolution_m
    walled = np.where(field_mask & ~near_rover, np.float32(lethal), grid.data).astype(np.float32)
    try:
        best = astar.plan(inflate(grid, lethal, inflation), start_xy, goal_xy, astar_config)
        avoid = astar.plan(inflate(grid.with_data(walled), lethal, inflation), start_xy, goal_xy, astar_config)
    except NerfNavError:
        return None
    in_field = field_mask[best.cells[:, 0], best.cells[:, 1]]
    field_m = float(in_field.sum() * resolution_m)
    return {"best_cost": best.cost, "avoid_cost": avoid.cost, "best_length_m": best.length_m,
            "avoid_length_m": avoid.length_m, "best_field_m": field_m,
            "break_even_premium": (avoid.cost - best.cost) / field_m if field_m > 0 else None}


def read_goal(bag) -> tuple[float, float] | None:
    """The mission goal (x, y) of a recorded bag's first /goal_pose; None if it has none."""
    from nerf_nav.bag.reader import iter_messages

    for _, _, m in iter_messages(bag, ["/goal_pose"]):
        return float(m.pose.position.x), float(m.pose.position.y)
    return None

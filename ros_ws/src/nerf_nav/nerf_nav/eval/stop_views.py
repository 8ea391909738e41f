"""What the local costmap showed of the rock that stopped the rover, in the frames before the stop.

A rover stopped by a rock either never saw it as lethal (perception missed it) or saw it
and drove into it later (the arcs forgot it, or had no way out). This module reads the
frames of a recorded run, each a local costmap in `map` with the rover's pose, and for the
last frames before the stop reports the rock's range from the rover, the cost of the cell
that holds it and the largest cost of its 3 x 3 neighbourhood (the footprint inflation grows
a lethal neighbour over the rock's cell), NaN where the frame does not see it.

Plain numpy; `scripts/eval_stop_views.py` takes the frames from a bag and the rock from the
simulator's scenario. Evaluation code: the planner never sees the scenario's rocks.
"""
from __future__ import annotations

import math

import numpy as np

from nerf_nav.planning.grid import Grid2D


def rock_views(frames: list[tuple[float, tuple[float, float, float], Grid2D]], rock_xy, lethal_cost: float,
               last: int = 6) -> list[dict]:
    """The last `last` frames (t [s], rover pose (x, y, yaw), map-frame local Grid2D), oldest first:
    {'t', 'range_m', 'cell_cost', 'neighbourhood_max', 'lethal'} for the rock at `rock_xy`.

    'lethal': the rock's cell or one of its 8 neighbours costs >= lethal_cost in that frame.
    ValueError on a non-positive `last` or lethal cost.
    """
    if not (isinstance(last, int) and last >= 1) or not (math.isfinite(lethal_cost) and lethal_cost > 0):
        raise ValueError(f"rock_views: need last >= 1 and a finite lethal cost > 0, got {last!r}, {lethal_cost!r}")
    rx, ry = float(rock_xy[0]), float(rock_xy[1])
    rows = []
    for t, pose, grid in frames[-last:]:
        i, j = (int(v) for v in grid.cell_index(np.array([rx, ry])))
        h, w = grid.shape
        cell = float(grid.data[i, j]) if 0 <= i < h and 0 <= j < w else math.nan
        block = grid.data[max(i - 1, 0):max(i + 2, 0), max(j - 1, 0):max(j + 2, 0)]
        near = block[np.isfinite(block)] if block.size else block
        hood = float(near.max()) if near.size else math.nan
        rows.append({"t": float(t), "range_m": math.hypot(rx - pose[0], ry - pose[1]), "cell_cost": cell,
                     "neighbourhood_max": hood, "lethal": bool(np.isfinite(hood) and hood >= lethal_cost)})
    return rows


def summarise_views(rows: list[dict]) -> dict:
    """Whether the rock was seen lethal before the last frame, and how the last frame saw it:
    {'seen_lethal_before_last', 'frames_from_last_lethal_view', 'range_at_last_lethal_view_m',
    'last_frame': its row}; the first three None when no earlier frame saw it lethal."""
    if not rows:
        raise ValueError("summarise_views: no frames")
    earlier = [k for k, r in enumerate(rows[:-1]) if r["lethal"]]
    k = earlier[-1] if earlier else None
    return {"seen_lethal_before_last": bool(earlier),
            "frames_from_last_lethal_view": None if k is None else len(rows) - 1 - k,
            "range_at_last_lethal_view_m": None if k is None else rows[k]["range_m"],
            "last_frame": rows[-1]}


def read_local_frames(bag, lethal_cost: float) -> list[tuple[float, tuple[float, float, float], Grid2D]]:
    """(t [s], rover pose, map-frame local Grid2D in cost units, OccupancyGrid 100 = lethal_cost) of every
    /local_costmap of a bag, each with the /odom of the same stamp (else the latest before it), oldest first."""
    from nerf_nav.bag.reader import iter_messages
    from nerf_nav.planning.occupancy import occupancy_to_cost

    grids, odoms = [], []
    for topic, _, m in iter_messages(bag, ["/local_costmap", "/odom"]):
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        if topic == "/odom":
            q = m.pose.pose.orientation
            odoms.append((t, (m.pose.pose.position.x, m.pose.pose.position.y,
                              2.0 * math.atan2(q.z, q.w))))
        else:
            info = m.info
            q = info.origin.orientation
            occ = np.asarray(m.data, dtype=np.int8).reshape(info.height, info.width)
            grids.append((t, Grid2D(occupancy_to_cost(occ, lethal_cost), float(info.resolution),
                                    float(info.origin.position.x), float(info.origin.position.y),
                                    2.0 * math.atan2(q.z, q.w))))
    odoms.sort(key=lambda o: o[0])
    times = np.array([o[0] for o in odoms])
    frames = []
    for t, grid in sorted(grids, key=lambda g: g[0]):
        k = int(np.searchsorted(times, t + 1e-6)) - 1
        if k >= 0:
            frames.append((t, odoms[k][1], grid))
    return frames

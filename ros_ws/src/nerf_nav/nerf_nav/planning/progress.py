"""No progress on the path: tell the global planner that the way ahead is shut.

The global map can price a stretch as costly but passable (stereo's lethal cells capped
below lethal, `max_observed_cost`), while the arc selector, which sees those cells
lethal in the local costmap, finds no admissible arc there. The planner then keeps
sending the rover into the same edge and the rover dithers in front of it until the time
budget runs out. Nav2 answers a controller that makes no progress (its progress checker:
the robot must move `required_movement_radius` within `movement_time_allowance`) with a
recovery and a new plan; here the new plan must also avoid the stretch that stopped the
rover, or it is the same plan.

* `ProgressChecker`: the rover must get `radius_m` away from where it was marked within
  `timeout_s` of sim time; when it does, the mark moves to it. When it does not, the
  check fires once and the mark moves to the rover (the next firing needs another
  `timeout_s`). Sim time only, so a run is the same under any host load; time that
  goes back (a replay restarted) re-marks.
* `blocked_way`: the cells within `radius_m` of the stretch of the current path from
  `start_m` to `start_m + length_m` ahead of the rover (along the path). The planner
  keeps them lethal for the rest of the goal (planning/replanner.py), except near the
  rover, so that the rover's own cell never becomes an obstacle.

Plain numpy/scipy, no ROS.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from nerf_nav.planning.grid import Grid2D


class ProgressChecker:
    """Has the rover moved `radius_m` within `timeout_s`? (Nav2's SimpleProgressChecker, in sim time.)"""

    def __init__(self, radius_m: float, timeout_s: float) -> None:
        self.radius_m = float(radius_m)
        self.timeout_s = float(timeout_s)
        self.reset()

    def reset(self) -> None:
        self.mark_xy: np.ndarray | None = None
        self.mark_t = -math.inf

    def stalled(self, pose_xy, now_s: float) -> bool:
        """True once per `timeout_s` that the rover stays within `radius_m` of the mark."""
        xy = np.asarray(pose_xy, dtype=np.float64)[:2]
        if (self.mark_xy is None or now_s < self.mark_t
                or float(np.hypot(*(xy - self.mark_xy))) > self.radius_m):
            self.mark_xy, self.mark_t = xy, float(now_s)
            return False
        if now_s - self.mark_t < self.timeout_s:
            return False
        self.mark_xy, self.mark_t = xy, float(now_s)
        return True


def blocked_way(costmap: Grid2D, path_cells: np.ndarray, start_m: float, length_m: float,
                radius_m: float) -> np.ndarray:
    """(H, W) bool: the cells within `radius_m` of the path stretch [start_m, start_m + length_m].

    path_cells: (M, 2) int (row, col), the dense path from the rover's cell on.
    Distances along the path and to it are in metres of the grid's resolution.
    """
    mask = np.zeros(costmap.shape, dtype=bool)
    cells = np.asarray(path_cells, dtype=np.int64).reshape(-1, 2)
    if len(cells) == 0:
        return mask
    res = costmap.resolution_m
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(cells, axis=0).T) * res)])
    stretch = cells[(along >= start_m) & (along <= start_m + length_m)]
    if len(stretch) == 0:
        return mask
    mask[stretch[:, 0], stretch[:, 1]] = True
    # distance of every cell to the stretch (scipy's exact Euclidean distance transform)
    return ndimage.distance_transform_edt(~mask) * res <= radius_m


def near(costmap: Grid2D, xy, radius_m: float) -> np.ndarray:
    """(H, W) bool: the cells whose centre lies within `radius_m` of xy (map frame)."""
    centres = costmap.cell_centers_map()
    return np.hypot(centres[..., 0] - xy[0], centres[..., 1] - xy[1]) <= radius_m

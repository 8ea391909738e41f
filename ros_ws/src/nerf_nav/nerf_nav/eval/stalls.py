"""How long a run's rover stayed put: the longest spell within a radius (no ROS).

The measure the global planner's no-progress check uses (planning/progress.py), applied
to a committed trajectory: a mark is set at the first pose and moves to the rover
whenever it gets farther than `radius_m` from it; a spell is the sim time since the mark.
"""
from __future__ import annotations

import numpy as np

from nerf_nav.planning.progress import ProgressChecker


def longest_stall_s(trajectory, radius_m: float) -> float:
    """The longest sim time [s] the rover stayed within `radius_m` of a mark.

    trajectory: (N, >= 3) rows (t [s], x [m], y [m], ...), time-ordered; fewer than 2 rows: 0.
    """
    a = np.asarray(trajectory, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] < 2 or a.shape[1] < 3:
        return 0.0
    mark_t, mark_xy, longest = a[0, 0], a[0, 1:3], 0.0
    for t, x, y in a[1:, :3]:
        if np.hypot(x - mark_xy[0], y - mark_xy[1]) > radius_m:
            mark_t, mark_xy = t, np.array([x, y])
        longest = max(longest, float(t - mark_t))
    return longest


def checks_fired(trajectory, radius_m: float, timeout_s: float) -> int:
    """How often the global planner's no-progress check (planning.progress.ProgressChecker) fires on
    this trajectory's poses, one check per row (the trajectory holds one row per sensor frame)."""
    a = np.asarray(trajectory, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] < 2 or a.shape[1] < 3:
        return 0
    checker = ProgressChecker(radius_m, timeout_s)
    return sum(checker.stalled(row[1:3], row[0]) for row in a)

"""Helpers shared by the simulator-core tests (import as `from sim_helpers import ...`)."""
from __future__ import annotations

import numpy as np

from nerf_nav.sim.terrain import RockSet


def make_rocks(xs, ys, heights, radius=0.15, ground=0.0) -> RockSet:
    """Round hemi-ellipsoid rocks at (xs, ys) with given protrusions [m] on flat ground."""
    xs = np.asarray(xs, dtype=float)
    n = xs.size
    r = np.full(n, radius)
    return RockSet(x=xs, y=np.asarray(ys, dtype=float), z_base=np.full(n, ground), r1=r, r2=r.copy(),
                   yaw=np.zeros(n), height=np.asarray(heights, dtype=float), diameter=2 * r, albedo=np.full(n, 0.5),
                   field=np.zeros(n, dtype=np.int32))

"""Short-term memory of the lethal cells stereo saw near the rover (the arc selector's obstacle memory).

The local costmap has no memory: each frame is scored on its own. Up close a rock is
marked lethal in one frame and, after the rover turned in place, not in the next (another
view angle, the cell at the edge of the image, a few pixels fewer on the rock), and the
arcs then drive into it. Nav2's obstacle layer keeps a mark until a ray through the cell
clears it; stereo cannot clear by ray tracing, so here a mark is kept for a number of
frames, and only a view from nearer clears it earlier:

* a cell of the local costmap (map frame) with cost >= lethal_cost whose centre lies within
  `range_m` of the rover is remembered as a point in map, with the frame count and its range
  (the near field, where stereo's step is reliable; far marks are not kept);
* a remembered point is forgotten after `frames` frames, or earlier when a later frame sees
  its cell known and below lethal from at least `clear_m` nearer than the nearest view that
  marked it (a nearer view is the better one); a later lethal view renews it;
* `apply` writes the remembered points into a local costmap as lethal cells, before the
  footprint inflation, so the arcs treat them as the stereo frame's own marks.

Points are kept on a map lattice of half the local cell size, so a mark seen again from a
rotated grid renews its point rather than adding one. Everything counts frames, never wall
time (lockstep determinism). Plain numpy, no ROS.
"""
from __future__ import annotations

import math

import numpy as np

from nerf_nav.errors import InputError
from nerf_nav.planning.grid import Grid2D


class LethalMemory:
    """Remembered lethal points in map: where, the frame that last marked them, and their nearest marking range."""

    def __init__(self, frames: int, range_m: float, clear_m: float, lethal_cost: float) -> None:
        if not (isinstance(frames, int) and frames >= 0):
            raise InputError(f"LethalMemory: frames={frames!r} must be an int >= 0")
        for name, v in (("range_m", range_m), ("clear_m", clear_m)):
            if not (math.isfinite(v) and v >= 0):
                raise InputError(f"LethalMemory: {name}={v!r} must be finite and >= 0")
        if not (math.isfinite(lethal_cost) and lethal_cost > 0):
            raise InputError(f"LethalMemory: lethal_cost={lethal_cost!r} must be finite and > 0")
        self.frames = frames
        self.range_m = float(range_m)
        self.clear_m = float(clear_m)
        self.lethal_cost = float(lethal_cost)
        self.reset()

    @property
    def enabled(self) -> bool:
        return self.frames > 0 and self.range_m > 0

    def reset(self) -> None:
        """Forget everything (a replay started over)."""
        self.frame = 0
        self._keys = np.zeros((0, 2), np.int64)  # lattice index of each point
        self.xy = np.zeros((0, 2))  # map position of each point [m]
        self._marked = np.zeros(0, np.int64)  # frame that last marked it
        self._range = np.zeros(0)  # nearest range it was marked from [m]

    def __len__(self) -> int:
        return len(self.xy)

    def update(self, local: Grid2D, pose) -> None:
        """One frame: renew, clear, add and expire points with the local costmap (map frame) seen at `pose`."""
        if not self.enabled:
            return
        x, y = float(pose[0]), float(pose[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InputError(f"LethalMemory.update: pose {pose!r} is not finite")
        self.frame += 1
        data = local.data
        # the remembered points seen by this frame: clear (nearer and below lethal) or renew (lethal)
        if len(self.xy):
            i, j, inside = local.world_to_cell(self.xy)
            cost = np.where(inside, data[i, j], np.nan)
            rng = np.hypot(self.xy[:, 0] - x, self.xy[:, 1] - y)
            with np.errstate(invalid="ignore"):
                lethal = cost >= self.lethal_cost
                cleared = (cost < self.lethal_cost) & (rng <= self._range - self.clear_m)
            renew = lethal & (rng <= self.range_m)
            self._marked[renew] = self.frame
            self._range[renew] = np.minimum(self._range[renew], rng[renew])
            keep = ~cleared & (self.frame - self._marked < self.frames)
            self._select(keep)
        # this frame's near lethal cells
        with np.errstate(invalid="ignore"):
            lethal = data >= self.lethal_cost
        if lethal.any():
            centres = local.cell_centers_map()[lethal]
            rng = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
            near = rng <= self.range_m
            centres, rng = centres[near], rng[near]
            step = local.resolution_m / 2.0
            keys = np.floor(centres / step).astype(np.int64)
            keys, first = np.unique(keys, axis=0, return_index=True)
            if len(self.xy):
                known = {tuple(k) for k in self._keys}
                new = np.array([tuple(k) not in known for k in keys], bool)
            else:
                new = np.ones(len(keys), bool)
            if new.any():
                self._keys = np.concatenate([self._keys, keys[new]])
                self.xy = np.concatenate([self.xy, centres[first][new]])
                self._marked = np.concatenate([self._marked, np.full(int(new.sum()), self.frame, np.int64)])
                self._range = np.concatenate([self._range, rng[first][new]])

    def _select(self, keep: np.ndarray) -> None:
        self._keys, self.xy, self._marked, self._range = (
            self._keys[keep], self.xy[keep], self._marked[keep], self._range[keep])

    def apply(self, local: Grid2D) -> Grid2D:
        """`local` with every remembered point's cell lethal (a copy; `local` itself unchanged)."""
        if not self.enabled or not len(self.xy):
            return local
        i, j, inside = local.world_to_cell(self.xy)
        if not inside.any():
            return local
        data = local.data.copy()
        data[i[inside], j[inside]] = self.lethal_cost
        return local.with_data(data)

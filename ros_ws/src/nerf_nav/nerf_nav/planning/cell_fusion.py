"""Fusing repeated observations of one map cell (the stereo layer's memory).

A rover that drives towards a rock field sees each cell ahead several times, every
frame from nearer. One frame's cost of a cell 7-10 m away is noisy: few pixels, a
grazing view, a contrast estimate from a handful of grey levels. Two policies:

* ``newest`` (the default, the behaviour before this module): a cell holds its newest
  observation; earlier views are forgotten.
* ``mean``: a cell holds the running mean of its non-lethal observations, with the
  weight of a new one 1 / min(n, max_count) (n = the cell's views so far). Up to
  max_count views it is the plain mean; beyond, an exponential mean that still follows
  the newest (nearest) views. Lethality is not averaged: a cell whose newest view is
  lethal is lethal (as with ``newest``), so a rock seen is never diluted by the views
  from afar that missed it, and a lethal mark that a nearer view clears is cleared.

Plain numpy on flat cell indices, so the global costmap (whole map) and the perception
bench (a region grid) share it.
"""
from __future__ import annotations

import numpy as np

from nerf_nav.errors import ConfigError, InputError

POLICIES = ("newest", "mean")


class CellFusion:
    """Per-cell fused observation over ``n_cells`` flat cells (NaN = never observed)."""

    def __init__(self, n_cells: int, policy: str = "newest", max_count: int = 4, lethal_cost: float = 10.0) -> None:
        if policy not in POLICIES:
            raise ConfigError(f"CellFusion: policy {policy!r} is not one of {POLICIES}")
        if not (isinstance(max_count, (int, np.integer)) and max_count >= 1):
            raise ConfigError(f"CellFusion: max_count must be an int >= 1, got {max_count!r}")
        if not (np.isfinite(lethal_cost) and lethal_cost > 0):
            raise ConfigError(f"CellFusion: lethal_cost must be finite and > 0, got {lethal_cost!r}")
        self.policy, self.max_count, self.lethal_cost = policy, int(max_count), float(lethal_cost)
        self.value = np.full(int(n_cells), np.nan, np.float32)
        self._mean = np.full(int(n_cells), np.nan, np.float64)
        self._count = np.zeros(int(n_cells), np.int32)

    def add(self, cells: np.ndarray, vals: np.ndarray) -> np.ndarray:
        """Fold one frame's observations in (unique flat cells, costs; +inf = lethal).

        Returns the cells' fused values (float64).

        Raises:
            InputError: shapes differ, a cell repeats or is out of range, or a cost is NaN.
        """
        cells = np.asarray(cells, np.int64)
        vals = np.asarray(vals, np.float64)
        if cells.ndim != 1 or vals.shape != cells.shape:
            raise InputError(f"CellFusion.add: need cells (N,) and vals (N,), got {cells.shape} and {vals.shape}")
        if cells.size and (cells.min() < 0 or cells.max() >= self.value.size):
            raise InputError(f"CellFusion.add: cell index outside [0, {self.value.size})")
        if np.unique(cells).size != cells.size:
            raise InputError("CellFusion.add: cells must be unique (average a frame's samples per cell first)")
        if np.isnan(vals).any():
            raise InputError("CellFusion.add: NaN cost")
        if self.policy == "newest":
            self.value[cells] = vals
            return vals
        lethal = vals >= self.lethal_cost
        c, x = cells[~lethal], vals[~lethal]
        n = np.minimum(self._count[c] + 1, self.max_count)
        self._count[c] = n
        m = self._mean[c]
        self._mean[c] = np.where(np.isnan(m), x, m + (x - m) / n)
        out = np.where(lethal, vals, self._mean[cells])
        self.value[cells] = out
        return out

"""Float cost <-> Nav2 OccupancyGrid int8 value (graph.md "Costs in OccupancyGrid").

The mapping (one unit of the int8 scale = lethal_cost / 100 cost units):

    cost is NaN                      -> -1   (unknown)
    cost >= lethal_cost              -> 100  (lethal / untraversable)
    0 <= cost < lethal_cost          -> clip(round(100 * cost / lethal_cost), 0, 99)
    cost < 0                         -> 0    (clipped; costs are non-negative by design)

and the inverse

    -1  -> NaN,   100 -> lethal_cost,   v in 0..99 -> v * lethal_cost / 100.

So occupancy -> cost -> occupancy is exact for every value in {-1, 0..100}, and
cost -> occupancy -> cost is within lethal_cost / 200 for costs below
0.995 * lethal_cost (costs in [0.995, 1) * lethal_cost become 99, i.e. 0.99 * lethal).
"""
from __future__ import annotations

import math

import numpy as np

from nerf_nav.errors import InputError

LETHAL_OCCUPANCY = 100
UNKNOWN_OCCUPANCY = -1
MAX_NONLETHAL_OCCUPANCY = 99


def _check_lethal(lethal_cost: float) -> None:
    if not (math.isfinite(lethal_cost) and lethal_cost > 0):
        raise InputError(f"lethal_cost={lethal_cost!r}: must be finite and > 0")


def cost_to_occupancy(data: np.ndarray, lethal_cost: float) -> np.ndarray:
    """Float cost array (any shape) [cost units] -> int8 OccupancyGrid values."""
    _check_lethal(lethal_cost)
    c = np.asarray(data, dtype=np.float64)
    unknown = np.isnan(c)
    with np.errstate(invalid="ignore"):
        lethal = c >= lethal_cost
        scaled = np.clip(np.rint(100.0 * np.nan_to_num(c, nan=0.0, posinf=lethal_cost) / lethal_cost), 0, MAX_NONLETHAL_OCCUPANCY)
    out = scaled.astype(np.int8)
    out[lethal] = LETHAL_OCCUPANCY
    out[unknown] = UNKNOWN_OCCUPANCY
    return out


def occupancy_to_cost(occ: np.ndarray, lethal_cost: float) -> np.ndarray:
    """int8 OccupancyGrid values (any shape) -> float32 cost [cost units] (NaN unknown).

    Raises:
        InputError: a value outside {-1, 0..100}.
    """
    _check_lethal(lethal_cost)
    v = np.asarray(occ).astype(np.int16)
    bad = (v < -1) | (v > 100)
    if np.any(bad):
        raise InputError(f"occupancy values must be -1 or 0..100, got e.g. {v[bad].ravel()[:5].tolist()}")
    out = v.astype(np.float32) * np.float32(lethal_cost / 100.0)
    out[v == LETHAL_OCCUPANCY] = np.float32(lethal_cost)
    out[v == UNKNOWN_OCCUPANCY] = np.nan
    return out

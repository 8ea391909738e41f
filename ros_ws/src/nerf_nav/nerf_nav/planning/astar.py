"""A* on a Grid2D costmap (docs/method.md section 6) and the replanning hysteresis (section 9).

Graph: one node per cell, 4- or 8-connected. Edge cost between neighbouring cells u, v

    e(u, v) = L(u, v) * (base_cost + (c_u + c_v) / 2)           [cost units * m]

with L the centre-to-centre step length (resolution_m, or sqrt(2) resolution_m for a
diagonal) and c the cell cost (trapezoid rule of the line integral of base + c along
the step; symmetric, so start and goal are interchangeable). Cells with
c >= lethal_cost are impassable; unknown (NaN) cells cost unknown_cost, or are
impassable when unknown_impassable is set. The path cost is the sum of its edge costs.

Heuristic: h(n) = heuristic_scale * (base_cost + c_min) * d(n, goal), c_min the
smallest passable cell cost of the map, d the Euclidean distance in metres
('euclidean', as in the paper) or the grid distance (Manhattan for 4-, octile for
8-connectivity: 'grid', tighter, same optimality). Every path from n to the goal
costs at least (base + c_min) * d, so h is admissible and consistent for
heuristic_scale <= 1 and A* returns an optimal path; > 1 is weighted A* (faster, not
optimal).

Implementation: a binary-heap A* compiled with numba (falls back to the same
algorithm in pure Python when numba is missing).
"""
from __future__ import annotations

import dataclasses
import logging
import math
import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import (
    GoalOccupiedError, InputError, NoPathFoundError, OutOfMapError, SearchBudgetError, StartOccupiedError,
)
from nerf_nav.planning.grid import Grid2D

logger = logging.getLogger(__name__)

try:  # numba is pinned in requirements.txt; the fallback keeps the package importable without it
    import numba

    HAVE_NUMBA = True

    def _njit(f):
        try:
            return numba.njit(cache=True, nogil=True)(f)
        except RuntimeError:  # no writable cache location: compile per process instead
            return numba.njit(nogil=True)(f)
except ImportError:  # pragma: no cover - exercised only without numba
    HAVE_NUMBA = False

    def _njit(f):
        return f


@dataclasses.dataclass(frozen=True)
class AStarConfig:
    """Parameters of the global A* planner (docs/method.md section 6)."""

    connectivity: int = doc_field(4, "neighbourhood: 4 (paper) or 8 [count]")
    base_cost: float = doc_field(0.25, "cost per metre of driving on a zero-cost cell [cost units per m]; small, "
                                 "as in the authors' code (edge cost ~ cell cost), so hazards outweigh detours")
    lethal_cost: float = doc_field(10.0, "cells with cost >= this are impassable [cost units]")
    unknown_cost: float = doc_field(1.0, "cost of an unknown (NaN) cell [cost units]")
    unknown_impassable: bool = doc_field(False, "treat unknown (NaN) cells as impassable instead of unknown_cost [-]")
    heuristic: str = doc_field("grid", "'grid' (Manhattan for 4-, octile for 8-connectivity; tightest admissible) or 'euclidean' (paper)")
    heuristic_scale: float = doc_field(1.0, "multiplier of the admissible heuristic [-]; <= 1 keeps A* optimal")
    waypoint_spacing_m: float = doc_field(2.0, "the output path is thinned to waypoints about this far apart [m]")
    max_expansions: int = doc_field(0, "search budget: give up (SearchBudgetError) after this many expansions; 0 = unlimited [count]")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.connectivity in (4, 8), n, "connectivity", self.connectivity, "must be 4 or 8")
        require(math.isfinite(self.base_cost) and self.base_cost > 0, n, "base_cost", self.base_cost,
                "must be finite and > 0 (keeps the heuristic informative and edges positive)")
        require(math.isfinite(self.lethal_cost) and self.lethal_cost > 0, n, "lethal_cost", self.lethal_cost, "> 0")
        require(math.isfinite(self.unknown_cost) and 0 <= self.unknown_cost < self.lethal_cost, n,
                "unknown_cost", self.unknown_cost, "must be in [0, lethal_cost)")
        require(self.heuristic in ("euclidean", "grid"), n, "heuristic", self.heuristic, "'euclidean' or 'grid'")
        require(math.isfinite(self.heuristic_scale) and self.heuristic_scale >= 0, n, "heuristic_scale",
                self.heuristic_scale, "must be finite and >= 0")
        require(math.isfinite(self.waypoint_spacing_m) and self.waypoint_spacing_m >= 0, n, "waypoint_spacing_m",
                self.waypoint_spacing_m, "must be finite and >= 0 (0 keeps every cell)")
        require(isinstance(self.max_expansions, int) and self.max_expansions >= 0, n, "max_expansions",
                self.max_expansions, "must be an int >= 0")


@dataclasses.dataclass(frozen=True)
class PlanResult:
    """A planned path.

    Attributes:
        path_xy: (N, 2) waypoints in the costmap frame (map) [m]; first = start, last = goal.
        headings_rad: (N,) heading of each waypoint toward the next (last repeats) [rad].
        cost: total edge cost of the dense cell path [cost units * m].
        expanded: number of nodes expanded by the search.
        cells: (M, 2) int (row, col) of every cell of the dense path, start to goal.
        length_m: length of the dense cell path [m].
    """

    path_xy: np.ndarray
    headings_rad: np.ndarray
    cost: float
    expanded: int
    cells: np.ndarray
    length_m: float


def node_costs(data: np.ndarray, config: AStarConfig) -> np.ndarray:
    """(H, W) cell costs used by the search: float64, +inf where impassable."""
    c = np.asarray(data, dtype=np.float64)
    unk = np.isnan(c)
    out = np.where(unk, np.inf if config.unknown_impassable else config.unknown_cost, c)
    out = np.where(out >= config.lethal_cost, np.inf, np.maximum(out, 0.0))
    return out


@_njit
def _astar_kernel(costp, start, goal, conn, res, base, hscale, hmode, cmin, max_exp):  # pragma: no cover - compiled
    """A* on a cost raster padded with an inf border (no bounds checks needed).

    start, goal: flat indices into the padded raster. Binary min-heap on f = g + h with
    lazy deletion (stale entries skipped when popped closed).
    Returns (cost to goal or inf, parent (flat padded, -1 none), expanded count; negative
    when the expansion budget max_exp ran out).
    """
    hp, wp = costp.shape
    n = hp * wp
    flat = costp.ravel()
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    cap = max(1024, n // 4)
    heap_f = np.empty(cap, np.float64)
    heap_n = np.empty(cap, np.int64)
    gi = goal // wp
    gj = goal % wp
    s2 = res * math.sqrt(2.0)
    if conn == 4:
        off = np.array([-wp, wp, -1, 1])
        step = np.array([res, res, res, res])
        di = np.array([-1, 1, 0, 0])
        dj = np.array([0, 0, -1, 1])
    else:
        off = np.array([-wp, wp, -1, 1, -wp - 1, -wp + 1, wp - 1, wp + 1])
        step = np.array([res, res, res, res, s2, s2, s2, s2])
        di = np.array([-1, 1, 0, 0, -1, -1, 1, 1])
        dj = np.array([0, 0, -1, 1, -1, 1, -1, 1])
    hk = hscale * (base + cmin) * res  # heuristic per cell of grid distance
    sq2m1 = math.sqrt(2.0) - 1.0
    g[start] = 0.0
    heap_f[0] = 0.0
    heap_n[0] = start
    size = 1
    expanded = 0
    while size > 0:
        u = heap_n[0]  # pop the minimum, sift the last entry down
        size -= 1
        if size > 0:
            last_f = heap_f[size]
            last_n = heap_n[size]
            k = 0
            while True:
                c1 = 2 * k + 1
                if c1 >= size:
                    break
                m = c1
                if c1 + 1 < size and heap_f[c1 + 1] < heap_f[c1]:
                    m = c1 + 1
                if heap_f[m] < last_f:
                    heap_f[k] = heap_f[m]
                    heap_n[k] = heap_n[m]
                    k = m
                else:
                    break
            heap_f[k] = last_f
            heap_n[k] = last_n
        if closed[u]:
            continue
        closed[u] = True
        expanded += 1
        if u == goal:
            break
        if max_exp > 0 and expanded >= max_exp:
            return np.inf, parent, -expanded
        ui = u // wp
        uj = u - ui * wp
        cu = flat[u]
        gu = g[u]
        for kk in range(conn):
            v = u + off[kk]
            cv = flat[v]
            if cv == np.inf or closed[v]:
                continue
            ng = gu + step[kk] * (base + 0.5 * (cu + cv))  # documented edge cost
            if ng < g[v]:
                g[v] = ng
                parent[v] = u
                ai = abs(ui + di[kk] - gi)
                aj = abs(uj + dj[kk] - gj)
                if hmode == 0:
                    hd = math.sqrt(ai * ai + aj * aj)
                elif conn == 4:
                    hd = ai + aj
                else:
                    hd = max(ai, aj) + sq2m1 * min(ai, aj)
                fv = ng + hk * hd
                if size == cap:  # grow the heap
                    cap *= 2
                    nf = np.empty(cap, np.float64)
                    nn = np.empty(cap, np.int64)
                    nf[:size] = heap_f[:size]
                    nn[:size] = heap_n[:size]
                    heap_f = nf
                    heap_n = nn
                k = size  # push: sift up
                size += 1
                while k > 0:
                    p = (k - 1) >> 1
                    if heap_f[p] > fv:
                        heap_f[k] = heap_f[p]
                        heap_n[k] = heap_n[p]
                        k = p
                    else:
                        break
                heap_f[k] = fv
                heap_n[k] = v
    return g[goal], parent, expanded


def _endpoints(costmap: Grid2D, start_xy, goal_xy, cost: np.ndarray) -> tuple[int, int]:
    pts = np.array([start_xy, goal_xy], dtype=np.float64).reshape(2, 2)
    if not np.all(np.isfinite(pts)):
        raise InputError(f"start {start_xy} / goal {goal_xy} must be finite")
    i, j, inside = costmap.world_to_cell(pts)
    w = costmap.shape[1]
    if not inside[0]:
        raise OutOfMapError(f"start {tuple(pts[0])} is outside the costmap")
    if not inside[1]:
        raise OutOfMapError(f"goal {tuple(pts[1])} is outside the costmap")
    if not np.isfinite(cost[i[0], j[0]]):
        raise StartOccupiedError(f"start {tuple(pts[0])} is in a lethal/impassable cell ({i[0]}, {j[0]})")
    if not np.isfinite(cost[i[1], j[1]]):
        raise GoalOccupiedError(f"goal {tuple(pts[1])} is in a lethal/impassable cell ({i[1]}, {j[1]})")
    return int(i[0] * w + j[0]), int(i[1] * w + j[1])


def _cmin(cost: np.ndarray) -> float:
    finite = cost[np.isfinite(cost)]
    return float(finite.min()) if finite.size else 0.0


def plan(costmap: Grid2D, start_xy, goal_xy, config: AStarConfig | None = None) -> PlanResult:
    """Optimal (heuristic_scale <= 1) A* path from start to goal, both in the costmap frame [m].

    Raises:
        OutOfMapError: start or goal outside the grid.
        StartOccupiedError / GoalOccupiedError: start / goal cell impassable.
        NoPathFoundError: no passable connection (SearchBudgetError: budget spent first).
        InputError: non-finite start/goal.
    """
    config = config or AStarConfig()
    cost = node_costs(costmap.data, config)
    s, gl = _endpoints(costmap, start_xy, goal_xy, cost)
    hmode = 0 if config.heuristic == "euclidean" else 1
    h, w = cost.shape
    padded = np.full((h + 2, w + 2), np.inf)
    padded[1:-1, 1:-1] = cost
    wp = w + 2
    sp = (s // w + 1) * wp + s % w + 1
    gp = (gl // w + 1) * wp + gl % w + 1
    total, parent, expanded = _astar_kernel(padded, sp, gp, config.connectivity, float(costmap.resolution_m),
                                            float(config.base_cost), float(config.heuristic_scale), hmode, _cmin(cost),
                                            int(config.max_expansions))
    if expanded < 0:
        raise SearchBudgetError(f"search budget of {config.max_expansions} expansions exhausted from "
                               f"{tuple(start_xy)} to {tuple(goal_xy)}")
    if not math.isfinite(total):
        raise NoPathFoundError(f"no path from {tuple(start_xy)} to {tuple(goal_xy)} ({expanded} nodes expanded)")
    cells = _trace(parent, sp, gp, wp) - 1
    return _result(costmap, cells, float(total), int(expanded), start_xy, goal_xy, config)


def _trace(parent: np.ndarray, s: int, gl: int, w: int) -> np.ndarray:
    out = [gl]
    u = gl
    while u != s:
        u = int(parent[u])
        out.append(u)
    idx = np.array(out[::-1], dtype=np.int64)
    return np.stack([idx // w, idx % w], axis=1)


def _result(costmap: Grid2D, cells: np.ndarray, total: float, expanded: int, start_xy, goal_xy,
            config: AStarConfig) -> PlanResult:
    res = costmap.resolution_m
    g = np.stack([(cells[:, 1] + 0.5) * res, (cells[:, 0] + 0.5) * res], axis=1)
    dense = costmap.grid_to_parent(g)
    dense[0] = np.asarray(start_xy, dtype=np.float64)[:2]
    if len(dense) > 1:
        dense[-1] = np.asarray(goal_xy, dtype=np.float64)[:2]
    steps = np.diff(cells, axis=0)
    length = float(np.sum(np.hypot(steps[:, 0], steps[:, 1])) * res)
    path = thin_path(dense, config.waypoint_spacing_m)
    return PlanResult(path, path_headings(path), total, expanded, cells, length)


def thin_path(path_xy: np.ndarray, spacing_m: float) -> np.ndarray:
    """Keep the first point, then the first point at least spacing_m (arc length) past the last kept, and the last."""
    p = np.asarray(path_xy, dtype=np.float64)
    if spacing_m <= 0 or len(p) <= 2:
        return p.copy()
    seg = np.hypot(*np.diff(p, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    bins = np.floor(cum / spacing_m).astype(np.int64)
    keep = np.concatenate([[True], bins[1:] != bins[:-1]])
    keep[-1] = True
    return p[keep]


def path_headings(path_xy: np.ndarray) -> np.ndarray:
    """(N,) heading of each point toward the next [rad]; the last repeats the previous (0 for one point)."""
    p = np.asarray(path_xy, dtype=np.float64)
    if len(p) < 2:
        return np.zeros(len(p))
    d = np.diff(p, axis=0)
    hd = np.arctan2(d[:, 1], d[:, 0])
    return np.concatenate([hd, hd[-1:]])


def path_cost(costmap: Grid2D, cells: np.ndarray, config: AStarConfig | None = None) -> float:
    """Cost of a dense cell path (M, 2) (row, col) on a (new) costmap with the planner's edge cost.

    Returns inf when a cell is impassable or off the grid, or two consecutive cells
    are not neighbours under the connectivity.
    """
    config = config or AStarConfig()
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    h, w = costmap.shape
    if len(cells) == 0:
        return math.inf
    if np.any((cells < 0) | (cells >= [h, w])):
        return math.inf
    cost = node_costs(costmap.data, config)
    c = cost[cells[:, 0], cells[:, 1]]
    if not np.all(np.isfinite(c)):
        return math.inf
    d = np.abs(np.diff(cells, axis=0))
    if np.any(d.max(axis=1, initial=0) > 1) or (config.connectivity == 4 and np.any(d.sum(axis=1) > 1)):
        return math.inf
    length = np.where(d.sum(axis=1) == 2, math.sqrt(2.0), 1.0) * costmap.resolution_m
    length = np.where(d.sum(axis=1) == 0, 0.0, length)
    return float(np.sum(length * (config.base_cost + 0.5 * (c[:-1] + c[1:]))))


def goal_region_reachable(costmap: Grid2D, start_xy, goal_xy, radius_m: float,
                          config: AStarConfig | None = None) -> bool:
    """Whether any passable cell within radius_m of the goal is connected to the start cell.

    The proof behind an "unreachable goal": A* failing to reach the goal *cell* (lethal,
    or walled off) proves nothing when the goal counts as reached within a tolerance, and
    a lethal start cell (the rover inside a grown obstacle) proves nothing either (True
    is returned then). Connected components of the passable cells (scipy.ndimage.label,
    the search's own connectivity).
    """
    from scipy import ndimage

    config = config or AStarConfig()
    passable = np.isfinite(node_costs(costmap.data, config))
    si, sj, s_in = costmap.world_to_cell(np.asarray(start_xy, dtype=np.float64))
    if not bool(s_in) or not passable[si, sj]:
        return True
    structure = ndimage.generate_binary_structure(2, 1 if config.connectivity == 4 else 2)
    labels, _ = ndimage.label(passable, structure=structure)
    centers = costmap.cell_centers_map()
    near = np.hypot(centers[..., 0] - goal_xy[0], centers[..., 1] - goal_xy[1]) <= radius_m
    return bool(np.any(labels[near] == labels[si, sj]))


def should_replace_path(old_cost_on_new_map: float, new_cost: float, margin: float) -> bool:
    """Replanning hysteresis (docs/method.md section 9).

    Keep the current path unless it became impassable (inf/NaN cost on the new map) or
    the new path is cheaper by more than the relative ``margin`` (e.g. 0.05 = 5 %):
    replace iff new_cost < (1 - margin) * old_cost_on_new_map. An old path that
    crosses newly costly cells gets a higher old_cost_on_new_map and so is replaced.
    """
    if not (0.0 <= margin < 1.0):
        raise InputError(f"margin={margin!r}: must be in [0, 1)")
    if not math.isfinite(new_cost):
        return False
    if not math.isfinite(old_cost_on_new_map):
        return True
    return new_cost < (1.0 - margin) * old_cost_on_new_map


def warmup() -> None:
    """Compile the numba kernel now (first call costs ~1-2 s; cached on disk afterwards)."""
    g = Grid2D(np.zeros((3, 3), np.float32), 1.0)
    plan(g, (0.5, 0.5), (2.5, 2.5))

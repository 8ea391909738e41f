"""Slow reference implementations the tests (and benchmarks) check the planning cores against.

``plan_reference``: a straightforward heapq A* with the same edge cost and heuristic as
``nerf_nav.planning.astar.plan`` (same cost, same number of expansions).
``dual_krr_reference``: linear KRR solved in the dual, to check ``LinearKRR``'s primal solve.
"""
from __future__ import annotations

import heapq
import math

import numpy as np

from nerf_nav.errors import NoPathFoundError
from nerf_nav.planning import astar
from nerf_nav.planning.grid import Grid2D


def plan_reference(costmap: Grid2D, start_xy, goal_xy, config: astar.AStarConfig | None = None) -> astar.PlanResult:
    """Straightforward heapq A* with the same edge cost and heuristic (slow reference)."""
    config = config or astar.AStarConfig()
    cost = astar.node_costs(costmap.data, config)
    s, gl = astar._endpoints(costmap, start_xy, goal_xy, cost)
    h, w = cost.shape
    res = float(costmap.resolution_m)
    moves = [(-1, 0, res), (1, 0, res), (0, -1, res), (0, 1, res)]
    if config.connectivity == 8:
        moves += [(di, dj, res * math.sqrt(2.0)) for di in (-1, 1) for dj in (-1, 1)]
    hk = config.heuristic_scale * (config.base_cost + astar._cmin(cost))
    gi, gj = divmod(gl, w)

    def heur(i: int, j: int) -> float:
        ai, aj = abs(i - gi), abs(j - gj)
        if config.heuristic == "euclidean":
            return hk * res * math.hypot(ai, aj)
        if config.connectivity == 4:
            return hk * res * (ai + aj)
        return hk * res * (max(ai, aj) + (math.sqrt(2.0) - 1.0) * min(ai, aj))

    g = {s: 0.0}
    parent = {s: -1}
    closed = set()
    heap = [(0.0, s)]
    expanded = 0
    while heap:
        _, u = heapq.heappop(heap)
        if u in closed:
            continue
        closed.add(u)
        expanded += 1
        if u == gl:
            break
        ui, uj = divmod(u, w)
        for di, dj, length in moves:
            vi, vj = ui + di, uj + dj
            if not (0 <= vi < h and 0 <= vj < w):
                continue
            v = vi * w + vj
            if v in closed or not math.isfinite(cost[vi, vj]):
                continue
            ng = g[u] + length * (config.base_cost + 0.5 * (cost[ui, uj] + cost[vi, vj]))
            if ng < g.get(v, math.inf):
                g[v] = ng
                parent[v] = u
                heapq.heappush(heap, (ng + heur(vi, vj), v))
    if gl not in closed:
        raise NoPathFoundError(f"no path from {tuple(start_xy)} to {tuple(goal_xy)}")
    par = np.full(h * w, -1, np.int64)
    for k, v in parent.items():
        par[k] = v
    cells = astar._trace(par, s, gl, w)
    return astar._result(costmap, cells, g[gl], expanded, start_xy, goal_xy, config)


def dual_krr_reference(Phi: np.ndarray, c: np.ndarray, lambda_: float, fit_intercept: bool = True):
    """Slow reference: (coef, intercept) via the dual alpha = (K + lambda I)^-1 c, K = Phi Phi^T."""
    x = np.asarray(Phi, dtype=np.float64)
    y = np.asarray(c, dtype=np.float64)
    xm = x.mean(axis=0) if fit_intercept else np.zeros(x.shape[1])
    ym = y.mean() if fit_intercept else 0.0
    xc, yc = x - xm, y - ym
    alpha = np.linalg.solve(xc @ xc.T + lambda_ * np.eye(x.shape[0]), yc)
    w = xc.T @ alpha
    return w, ym - xm @ w

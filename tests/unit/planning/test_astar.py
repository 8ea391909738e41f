"""A*: optimality vs Dijkstra, vs the heapq reference, admissibility, lethal/unknown, errors."""
import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from nerf_nav.errors import (ConfigError, GoalOccupiedError, NoPathFoundError, OutOfMapError,
                             StartOccupiedError)
from nerf_nav.planning.astar import AStarConfig, node_costs, path_cost, plan, should_replace_path
from nerf_nav.planning.grid import Grid2D
from support.reference_solvers import plan_reference


def _graph(data, cfg, res):
    """Sparse graph with the documented edge cost e = L * (base + (c_u + c_v) / 2)."""
    cost = node_costs(data, cfg)
    h, w = cost.shape
    moves = [(0, 1, 1.0), (1, 0, 1.0)]
    if cfg.connectivity == 8:
        moves += [(1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))]
    rows, cols, vals = [], [], []
    ii, jj = np.mgrid[0:h, 0:w]
    for di, dj, ln in moves:
        vi, vj = ii + di, jj + dj
        ok = (vi >= 0) & (vi < h) & (vj >= 0) & (vj < w)
        a = (ii * w + jj)[ok]
        b = (vi * w + vj)[ok]
        e = ln * res * (cfg.base_cost + 0.5 * (cost.ravel()[a] + cost.ravel()[b]))
        fin = np.isfinite(e)
        rows += [a[fin], b[fin]]
        cols += [b[fin], a[fin]]
        vals += [e[fin], e[fin]]
    return coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)).tocsr()


def _random_grid(rng, shape, lethal_frac=0.15, unknown_frac=0.05):
    d = rng.uniform(0, 3, shape).astype(np.float32)
    d[rng.random(shape) < lethal_frac] = 10.0
    d[rng.random(shape) < unknown_frac] = np.nan
    return d


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("heuristic", ["grid", "euclidean"])
def test_astar_optimal_vs_dijkstra_on_random_grids(connectivity, heuristic):
    rng = np.random.default_rng(connectivity)
    cfg = AStarConfig(connectivity=connectivity, heuristic=heuristic)
    n_checked = 0
    for trial in range(8):
        d = _random_grid(rng, (25, 35))
        g = Grid2D(d, 0.5, 3.0, -1.0)
        graph = _graph(d, cfg, 0.5)
        free = np.argwhere(np.isfinite(node_costs(d, cfg)))
        s, t = free[rng.choice(len(free), 2, replace=False)]
        sxy, txy = g.cell_center(*s), g.cell_center(*t)
        dist = dijkstra(graph, indices=s[0] * 35 + s[1])[t[0] * 35 + t[1]]
        if not np.isfinite(dist):
            with pytest.raises(NoPathFoundError):
                plan(g, sxy, txy, cfg)
            continue
        r = plan(g, sxy, txy, cfg)
        assert r.cost == pytest.approx(dist, rel=1e-9)
        assert path_cost(g, r.cells, cfg) == pytest.approx(r.cost, rel=1e-9)  # path really has that cost
        assert tuple(r.cells[0]) == tuple(s) and tuple(r.cells[-1]) == tuple(t)
        n_checked += 1
    assert n_checked >= 4


@pytest.mark.parametrize("connectivity", [4, 8])
def test_astar_matches_heapq_reference(connectivity):
    rng = np.random.default_rng(10 + connectivity)
    cfg = AStarConfig(connectivity=connectivity)
    d = _random_grid(rng, (60, 80), lethal_frac=0.1)
    d[2, 2] = d[57, 77] = 0.5
    g = Grid2D(d, 1.0)
    fast = plan(g, (2.5, 2.5), (77.5, 57.5), cfg)
    slow = plan_reference(g, (2.5, 2.5), (77.5, 57.5), cfg)
    assert fast.cost == pytest.approx(slow.cost, rel=1e-12)
    assert fast.expanded == slow.expanded


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("heuristic", ["grid", "euclidean"])
def test_astar_heuristic_is_admissible(connectivity, heuristic):
    """h(n) <= true cost-to-go (Dijkstra from the goal) for every reachable cell."""
    rng = np.random.default_rng(20)
    cfg = AStarConfig(connectivity=connectivity, heuristic=heuristic)
    d = _random_grid(rng, (30, 30))
    d[15, 15] = 0.0
    cost = node_costs(d, cfg)
    to_go = dijkstra(_graph(d, cfg, 1.0), indices=15 * 30 + 15).reshape(30, 30)
    ii, jj = np.mgrid[0:30, 0:30]
    ai, aj = np.abs(ii - 15), np.abs(jj - 15)
    if heuristic == "euclidean":
        hd = np.hypot(ai, aj)
    elif connectivity == 4:
        hd = ai + aj
    else:
        hd = np.maximum(ai, aj) + (math.sqrt(2) - 1) * np.minimum(ai, aj)
    h = (cfg.base_cost + cost[np.isfinite(cost)].min()) * hd
    ok = np.isfinite(to_go)
    assert np.all(h[ok] <= to_go[ok] + 1e-9)


def test_astar_avoids_lethal_and_unknown_by_parameter():
    d = np.zeros((5, 7), np.float32)
    d[1:5, 3] = 10.0  # lethal wall with a gap at row 0
    d[0, 3] = np.nan  # the gap is unknown
    g = Grid2D(d, 1.0)
    r = plan(g, (0.5, 2.5), (6.5, 2.5), AStarConfig(unknown_cost=1.0))
    assert (0, 3) in {tuple(c) for c in r.cells}
    assert not np.any(d[r.cells[:, 0], r.cells[:, 1]] >= 10.0)
    with pytest.raises(NoPathFoundError):
        plan(g, (0.5, 2.5), (6.5, 2.5), AStarConfig(unknown_impassable=True))


def test_astar_errors():
    d = np.zeros((5, 5), np.float32)
    d[0, 0] = 10.0
    d[4, 4] = np.nan
    g = Grid2D(d, 1.0)
    with pytest.raises(StartOccupiedError):
        plan(g, (0.5, 0.5), (2.5, 2.5))
    with pytest.raises(GoalOccupiedError):
        plan(g, (2.5, 2.5), (4.5, 4.5), AStarConfig(unknown_impassable=True))
    with pytest.raises(OutOfMapError):
        plan(g, (2.5, 2.5), (7.5, 2.5))
    with pytest.raises(OutOfMapError):
        plan(g, (-0.1, 2.5), (2.5, 2.5))
    with pytest.raises(ConfigError, match="connectivity"):
        AStarConfig(connectivity=6)


def test_astar_path_waypoints_and_headings():
    g = Grid2D(np.zeros((3, 21), np.float32), 1.0, 10.0, 20.0)
    r = plan(g, (10.5, 21.5), (30.5, 21.5), AStarConfig(waypoint_spacing_m=5.0, base_cost=1.0))
    # straight 20 m path along +x: waypoints every 5 m, heading 0
    assert np.allclose(r.path_xy[:, 0], [10.5, 15.5, 20.5, 25.5, 30.5]) and np.allclose(r.path_xy[:, 1], 21.5)
    assert np.allclose(r.headings_rad, 0.0)
    assert r.length_m == pytest.approx(20.0) and r.cost == pytest.approx(20.0)


def test_should_replace_path_hysteresis():
    assert not should_replace_path(100.0, 97.0, 0.05)  # only 3 % cheaper: keep
    assert should_replace_path(100.0, 90.0, 0.05)
    assert should_replace_path(math.inf, 500.0, 0.05)  # old path now blocked
    assert not should_replace_path(100.0, math.inf, 0.05)


def test_astar_expansion_budget_raises():
    g = Grid2D(np.zeros((50, 50), np.float32), 1.0)
    with pytest.raises(NoPathFoundError, match="budget"):
        plan(g, (0.5, 0.5), (49.5, 49.5), AStarConfig(max_expansions=10))
    assert plan(g, (0.5, 0.5), (49.5, 49.5), AStarConfig(max_expansions=100000)).cost > 0

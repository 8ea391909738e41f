"""Grid2D geometry and the cost <-> OccupancyGrid mapping."""
import math

import numpy as np
import pytest

from nerf_nav.errors import InputError
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import cost_to_occupancy, occupancy_to_cost


def test_grid_cell_centers_match_world_to_cell_with_yaw():
    g = Grid2D(np.arange(12, dtype=np.float32).reshape(3, 4), 0.5, 10.0, -2.0, 0.7)
    centers = g.cell_centers_map()
    i, j, inside = g.world_to_cell(centers)
    assert inside.all()
    ii, jj = np.mgrid[0:3, 0:4]
    assert np.array_equal(i, ii) and np.array_equal(j, jj)
    # cell (0, 1) centre: grid-frame (0.75, 0.25) rotated by 0.7 rad plus origin
    c, s = math.cos(0.7), math.sin(0.7)
    assert np.allclose(centers[0, 1], [10.0 + c * 0.75 - s * 0.25, -2.0 + s * 0.75 + c * 0.25])


def test_grid_sample_outside_is_nan():
    g = Grid2D(np.ones((2, 2), np.float32), 1.0)
    out = g.sample(np.array([[0.5, 0.5], [-0.1, 0.5], [2.5, 0.5], [np.nan, 0.0]]))
    assert out[0] == 1.0 and np.all(np.isnan(out[1:]))


def test_grid_rejects_bad_input():
    with pytest.raises(InputError):
        Grid2D(np.ones(3), 1.0)
    with pytest.raises(InputError):
        Grid2D(np.ones((2, 2)), 0.0)


def test_occupancy_round_trip_is_exact_on_int_values():
    occ = np.array([-1, 0, 1, 50, 98, 99, 100], np.int8)
    assert np.array_equal(cost_to_occupancy(occupancy_to_cost(occ, 10.0), 10.0), occ)


def test_occupancy_cost_round_trip_within_half_unit():
    rng = np.random.default_rng(0)
    c = rng.uniform(0, 9.95, 1000).astype(np.float32)
    back = occupancy_to_cost(cost_to_occupancy(c, 10.0), 10.0)
    assert np.max(np.abs(back - c)) <= 10.0 / 200 + 1e-6


def test_occupancy_special_values():
    occ = cost_to_occupancy(np.array([np.nan, 10.0, 25.0, -3.0, 9.99, np.inf]), 10.0)
    assert occ.tolist() == [-1, 100, 100, 0, 99, 100]
    assert np.isnan(occupancy_to_cost(np.array([-1]), 10.0)[0])
    with pytest.raises(InputError):
        occupancy_to_cost(np.array([101]), 10.0)


def test_grid_known_cells_map_skips_unknown():
    g = Grid2D(np.array([[1.0, np.nan], [2.0, 3.0]], np.float32), 2.0, 10.0, 0.0)
    xy, c = g.known_cells_map()
    assert c.tolist() == [1.0, 2.0, 3.0]
    assert np.allclose(xy, [[11.0, 1.0], [11.0, 3.0], [13.0, 3.0]])

import numpy as np
import pytest

from nerf_nav.errors import InputError
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig, inflate


def test_inflation_grows_lethal_by_radius_in_metres():
    data = np.zeros((7, 7), np.float32)
    data[3, 3] = 10.0
    data[0, 0] = np.nan
    g = inflate(Grid2D(data, 1.0), 10.0, InflationConfig(radius_m=1.2, decay_radius_m=0.0))
    # hand-computed: 4-neighbours (1.0 m) become lethal, diagonals (1.41 m) do not
    lethal = g.data >= 10.0
    assert lethal.sum() == 5 and lethal[2, 3] and lethal[3, 4] and not lethal[2, 2]
    assert np.isnan(g.data[0, 0])  # far unknown stays unknown
    # the same radius on a 0.5 m grid reaches two cells
    g2 = inflate(Grid2D(np.pad(np.array([[10.0]], np.float32), 4), 0.5), 10.0, InflationConfig(radius_m=1.2, decay_radius_m=0.0))
    # offsets with 0.5 m * |(di, dj)| <= 1.2 m, i.e. di^2 + dj^2 <= 5.76: the centre,
    # 4 at 1, 4 at sqrt(2), 4 at 2, 8 at sqrt(5) -> 21 cells
    assert (g2.data >= 10).sum() == 21


def test_inflation_decay_band_below_lethal_and_noop_without_lethal():
    data = np.zeros((1, 9), np.float32)
    data[0, 0] = 10.0
    g = inflate(Grid2D(data, 1.0), 10.0, InflationConfig(radius_m=1.0, decay_radius_m=3.0, decay_cost=2.0,
                                                             halo_slope_per_m=0.0))
    np.testing.assert_allclose(g.data[0, :5], [10, 10, 1.0, 0.0, 0.0], atol=1e-6)
    free = Grid2D(np.ones((3, 3), np.float32), 1.0)
    assert inflate(free, 10.0, InflationConfig(halo_slope_per_m=0.0)) is free


def test_cell_texture_from_features_is_grey_std_over_rays():
    from nerf_nav.planning.clusters import cell_texture_from_features

    # one cell, 4 rays: grey values 0.1, 0.3, 0.1, 0.3 (rgb equal), depths irrelevant -> std 0.1
    rays = np.array([[0.1] * 3 + [5.0], [0.3] * 3 + [9.0], [0.1] * 3 + [1.0], [0.3] * 3 + [2.0]])
    f = rays.reshape(1, 1, 16)
    np.testing.assert_allclose(cell_texture_from_features(f), [[0.1]])
    for bad in (f.reshape(1, 16), np.zeros((1, 1, 4)), np.zeros((1, 1, 10))):  # not (H, W, ...), 1 ray, not 4k
        with pytest.raises(InputError, match="cell_texture_from_features"):
            cell_texture_from_features(bad)


def test_cone_halo_keeps_paths_off_high_but_passable_cost():
    data = np.zeros((20, 40), np.float32)
    data[5:15, 20:30] = 6.0  # a KRR-predicted field: high, not lethal
    data[0, 0] = np.nan
    cfg = InflationConfig(radius_m=1.2, decay_radius_m=0.0, halo_slope_per_m=1.5, halo_radius_m=5.0)
    g = inflate(Grid2D(data, 1.0), 10.0, cfg).data
    assert np.allclose(g[10, 16:21], [0.0, 1.5, 3.0, 4.5, 6.0])  # 6 - 1.5 m^-1 * distance, west of the field
    assert g[10, 10] == 0.0 and np.isnan(g[0, 0])  # beyond the halo; unknown stays unknown
    assert np.all(g[5:15, 20:30] == 6.0) and np.nanmax(g) < 10.0  # the field itself unchanged, nothing made lethal
    off = inflate(Grid2D(data, 1.0), 10.0, InflationConfig(decay_radius_m=0.0, halo_slope_per_m=0.0)).data
    assert np.array_equal(off, data, equal_nan=True)


def test_inflate_near_equals_inflate_within_reach():
    from nerf_nav.planning.inflation import inflate_near

    rng = np.random.default_rng(7)
    data = rng.uniform(0, 3, (60, 90)).astype(np.float32)
    data[rng.uniform(size=data.shape) < 0.03] = 10.0  # scattered lethal cells
    data[20:30, 40:55] = 7.0  # a high, passable field (cone halo)
    data[rng.uniform(size=data.shape) < 0.02] = np.nan
    grid = Grid2D(data, 1.0, -12.0, 5.0)
    config = InflationConfig(radius_m=0.0, decay_radius_m=3.0, decay_cost=2.0, halo_slope_per_m=1.5, halo_radius_m=5.0)
    full = inflate(grid, 10.0, config).data
    centres = [(20.3, 30.7), (-11.5, 5.2), (77.9, 64.6), (40.0, 40.0), (-15.0, 2.0), (300.0, 300.0)]
    # inside, corners, just off the grid (cells within reach), far out
    for cx, cy in centres:
        near = inflate_near(grid, 10.0, config, (cx, cy), 12.0)
        assert near.shape == grid.shape and near.origin_x_m == grid.origin_x_m
        ii, jj = np.mgrid[0:60, 0:90]
        within = (np.abs(ii + 0.5 + 5.0 - cy) <= 12.0) & (np.abs(jj + 0.5 - 12.0 - cx) <= 12.0)
        np.testing.assert_array_equal(near.data[within], full[within])
    assert inflate_near(grid, 10.0, config, (300.0, 300.0), 12.0) is grid  # nothing within reach

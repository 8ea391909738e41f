"""Terrain determinism and height queries."""
import dataclasses

import numpy as np

from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.terrain import RockIndex, crater_profile
from nerf_nav.sim.world import World

from sim_helpers import make_rocks


def _heights(world, n=400, seed=0):
    rng = np.random.default_rng(seed)
    r = world.region
    x = rng.uniform(r.x_min, r.x_max, n)
    y = rng.uniform(r.y_min, r.y_max, n)
    return world.height_at(x, y)


def test_terrain_same_seed_same_heights(tiny_scenario, tiny_world):
    again = World.from_scenario(load_scenario("tiny"))
    np.testing.assert_array_equal(again.fine.z, tiny_world.fine.z)
    np.testing.assert_array_equal(again.rocks.x, tiny_world.rocks.x)
    np.testing.assert_array_equal(_heights(again), _heights(tiny_world))


def test_terrain_other_terrain_seed_other_site(tiny_scenario, tiny_world):
    other = World.from_scenario(dataclasses.replace(tiny_scenario, terrain_seed=tiny_scenario.terrain_seed + 1))
    diff = np.abs(_heights(other) - _heights(tiny_world))
    assert diff.mean() > 0.1  # [m] a different site, not a perturbation


def test_terrain_run_seed_moves_rocks_not_site(tiny_scenario, tiny_world):
    other = World.from_scenario(tiny_scenario.with_seed(3))
    # same large-scale relief (coarse grid), different details and rock placement
    np.testing.assert_array_equal(other.coarse.z, tiny_world.coarse.z)
    assert not np.array_equal(other.fine.z, tiny_world.fine.z)
    assert len(other.rocks) != len(tiny_world.rocks) or not np.array_equal(other.rocks.x, tiny_world.rocks.x)
    # the fields stay where the scenario puts them: the field rocks' centroid barely moves
    a = tiny_world.rocks.field >= 0
    b = other.rocks.field >= 0
    assert abs(tiny_world.rocks.x[a].mean() - other.rocks.x[b].mean()) < 1.0
    assert abs(tiny_world.rocks.y[a].mean() - other.rocks.y[b].mean()) < 1.0


def test_terrain_height_includes_rocks(tiny_world):
    r = tiny_world.rocks
    i = int(np.argmax(r.height))
    top = tiny_world.height_at(np.array([r.x[i]]), np.array([r.y[i]]))[0]
    ground = tiny_world.ground_height_at(np.array([r.x[i]]), np.array([r.y[i]]))[0]
    assert abs(top - ground - r.height[i]) < 0.02  # z_base is the ground at the centre


def test_terrain_vectorised_matches_loop(tiny_world):
    rng = np.random.default_rng(1)
    x = rng.uniform(40, 80, (7, 9))
    y = rng.uniform(20, 60, (7, 9))
    vec = tiny_world.height_at(x, y)
    loop = np.array([[tiny_world.height_at(np.array([x[i, j]]), np.array([y[i, j]]))[0] for j in range(9)]
                     for i in range(7)])
    assert vec.shape == (7, 9)
    np.testing.assert_allclose(vec, loop, atol=1e-9)


def test_rock_index_matches_brute_force():
    rng = np.random.default_rng(2)
    n = 300
    rocks = make_rocks(rng.uniform(0, 10, n), rng.uniform(0, 10, n), rng.uniform(0.05, 0.3, n), radius=0.2)
    idx = RockIndex(rocks)
    px, py = rng.uniform(0, 10, 2000), rng.uniform(0, 10, 2000)
    fast = idx.rock_height(px, py, k=12)
    d2 = ((px[:, None] - rocks.x[None]) ** 2 + (py[:, None] - rocks.y[None]) ** 2) / 0.2 ** 2
    slow = (rocks.height[None] * np.sqrt(np.clip(1 - d2, 0, None))).max(axis=1)
    np.testing.assert_allclose(fast, slow, atol=1e-12)


def test_crater_profile_bowl_and_rim():
    r = np.array([0.0, 1.0, 1.6, 3.0])
    z = crater_profile(r, depth=1.2, rim=0.3)
    np.testing.assert_allclose(z, [-1.2, 0.3, 0.0, 0.0])


def test_terrain_fine_and_coarse_agree_at_fine_border(tiny_world):
    f, c = tiny_world.fine, tiny_world.coarse
    y = np.linspace(f.y0 + 1, f.y1 - 1, 50)
    x = np.full_like(y, f.x0 + 1e-3)
    np.testing.assert_allclose(f.sample(x, y), c.sample(x, y), atol=2e-3)  # detail tapered to 0 there


def test_sun_horizon_grid_matches_brute_force_march():
    import math

    from nerf_nav.sim.terrain import sun_horizon_grid

    def bump(x, y):  # a 6 m hill at the origin
        return 6.0 * np.exp(-(np.asarray(x) ** 2 + np.asarray(y) ** 2) / (2 * 6.0 ** 2))

    el, az = math.radians(15.0), math.radians(100.0)  # sun low in the east, a little south
    sun = np.array([math.sin(az) * math.cos(el), math.cos(az) * math.cos(el), math.sin(el)])
    res = 0.1
    grid = sun_horizon_grid(bump, (-40.0, -30.0, 40.0, 30.0), res, sun, reach_m=80.0)
    rng = np.random.default_rng(4)
    px, py = rng.uniform(-39, 39, 300), rng.uniform(-29, 29, 300)
    u = sun[:2] / np.linalg.norm(sun[:2])
    t = np.arange(0.01, 80.0, 0.01)[None, :]
    brute = (bump(px[:, None] + t * u[0], py[:, None] + t * u[1]) - t * math.tan(el)).max(axis=1)
    fast = grid.sample(px, py)
    # discretisation (sweep step + two bilinear resamplings): |error| <= 2 res (tan(el) + max slope 0.61)
    err = np.abs(fast - brute)
    assert err.max() < 2 * res * (math.tan(el) + 0.61)
    assert np.median(err) < res * math.tan(el) + 0.01
    # the lee side of the hill is in its shadow, the sunlit side is not
    assert bump(-10.0, 0.0) < grid.sample(np.array([-10.0]), np.array([0.0]))[0]
    assert bump(8.0, 0.0) > grid.sample(np.array([8.0]), np.array([0.0]))[0]


def test_terrain_names_live_in_focused_modules_and_configs_carry_units():
    from nerf_nav.sim import craters, heightfield, rock_index, rocks, sun_horizon, terrain

    assert terrain.HeightGrid is heightfield.HeightGrid and terrain.build_grids is heightfield.build_grids
    assert terrain.crater_profile is craters.crater_profile and terrain.RockSet is rocks.RockSet
    assert terrain.RockIndex is rock_index.RockIndex and terrain.sun_horizon_grid is sun_horizon.sun_horizon_grid
    assert (terrain.DETAIL_CUTOFF_M, terrain.TAPER_M) == (8.0, 20.0)
    for cls in (heightfield.TerrainLayersConfig, rocks.RockShapeConfig, rock_index.RockIndexConfig):
        for f in dataclasses.fields(cls):
            assert f.metadata.get("doc", "").rstrip(".").endswith("]"), f"{cls.__name__}.{f.name}: unit in the doc"

"""Ground truth: rock-hazard mask, rock-field mask, true cost and the blind prior."""
import dataclasses

import numpy as np
from scipy.ndimage import binary_dilation

from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.world import World


def test_ground_truth_layout(tiny_world):
    gt = tiny_world.ground_truth(1.0)
    r = tiny_world.region
    assert gt.cost.shape == (int(r.height_m), int(r.width_m))  # rows = y, cols = x
    assert gt.cost.dtype == np.float32 and gt.rock_mask.dtype == bool
    assert gt.origin_xy == (r.x_min, r.y_min) and gt.resolution_m == 1.0
    # row i <-> y = origin_y + (i + 0.5) res: the cell of a hazardous rock's centre is in the mask
    rk = tiny_world.rocks
    i = int(np.argmax(rk.height))
    row, col = gt.cell_of(rk.x[i], rk.y[i])
    assert gt.rock_mask[row, col]


def test_ground_truth_rock_mask_inside_rock_field(tiny_world):
    gt = tiny_world.ground_truth(1.0)
    assert gt.rock_mask.sum() > 50  # the medium field is full of hazards
    near_field = binary_dilation(gt.rock_field_mask, iterations=1)  # rocks straddle the outline
    assert not np.any(gt.rock_mask & ~near_field)
    assert np.all(gt.cost[gt.rock_mask] > 100 * np.median(gt.cost))


def test_ground_truth_prior_does_not_reveal_rock_field(tiny_scenario, tiny_world):
    gt = tiny_world.ground_truth(1.0)
    no_rocks = World.from_scenario(dataclasses.replace(tiny_scenario, rock_fields=()))
    gt0 = no_rocks.ground_truth(1.0)
    # the prior is the same with and without the field ...
    np.testing.assert_allclose(gt.prior_cost, gt0.prior_cost, atol=1e-6)
    # ... and statistically the same inside and outside it, while C* differs hugely
    inside, outside = gt.prior_cost[gt.rock_field_mask], gt.prior_cost[~gt.rock_field_mask]
    assert abs(inside.mean() - outside.mean()) < 0.15 * outside.mean()
    assert gt.cost[gt.rock_field_mask].mean() > 10 * gt.cost[~gt.rock_field_mask].mean()


def test_ground_truth_small_rocks_costly_but_passable():
    sc = load_scenario("small_rocks")
    # a shrunken copy keeps the test fast: the field and 40 m around it
    from nerf_nav.sim.scenario import Region
    sc = dataclasses.replace(sc, region=Region(230.0, 60.0, 380.0, 240.0), start=dataclasses.replace(sc.start, x=240.0),
                             goal=(370.0, 150.0))
    w = World.from_scenario(sc)
    gt = w.ground_truth(1.0)
    assert not gt.rock_mask.any()  # 0.1-0.2 m rocks stay under the clearance
    assert gt.cost[gt.rock_field_mask].mean() > 2.0 * gt.cost[~gt.rock_field_mask].mean()


def test_ground_truth_slope_of_tilted_plane(flat_region):
    w = World.from_height_function(flat_region, lambda x, y: 0.1 * x - 0.05 * y)
    gt = w.ground_truth(1.0)
    np.testing.assert_allclose(gt.slope, np.hypot(0.1, 0.05), rtol=1e-4)
    assert gt.roughness_m.max() < 1e-4  # a plane has no roughness after detrending

"""The nadir renderer of the evaluations (nerf_nav.eval.nadir) and the AUC they report."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.eval.perception import auc


def _ranks_auc(pos, neg):
    """The Mann-Whitney AUC by ordinal ranks (exact without ties)."""
    ranks = np.argsort(np.argsort(np.concatenate([pos, neg]))) + 1
    return float((ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def test_auc_is_the_mann_whitney_probability():
    rng = np.random.default_rng(0)
    pos, neg = rng.normal(1.0, 1.0, 300), rng.normal(0.0, 1.0, 200)
    assert auc(pos, neg) == pytest.approx(_ranks_auc(pos, neg), abs=1e-12)
    assert auc([2.0, 3.0], [0.0, 1.0]) == 1.0 and auc([0.0], [1.0]) == 0.0
    assert auc([1.0, 1.0], [1.0, 1.0]) == 0.5  # ties count half
    assert np.isnan(auc([], [1.0]))


def test_top_down_render_of_a_plane_is_its_height_in_grid_layout():
    from nerf_nav.eval.nadir import top_down_render
    from nerf_nav.sim.scenario import Region
    from nerf_nav.sim.world import World

    region = Region(x_min=0.0, y_min=0.0, x_max=8.0, y_max=6.0)
    a, b, c = 0.05, 0.1, 1.0
    world = World.from_height_function(Region(x_min=-50.0, y_min=-50.0, x_max=50.0, y_max=50.0),
                                       lambda x, y: a * x + b * y + c)
    rgb, hgt = top_down_render(world, region, px_m=0.5, tile_m=4.0, alt_m=10.0)
    assert rgb.shape == (12, 16, 3) and rgb.dtype == np.uint8 and hgt.shape == (12, 16)
    yy, xx = (np.mgrid[0:12, 0:16] + 0.5) * 0.5
    inner = (slice(1, -1), slice(1, -1))
    assert np.allclose(hgt[inner], (a * xx + b * yy + c)[inner], atol=0.1)  # row 0 = south (y_min)

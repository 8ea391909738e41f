"""The costmap updater's core: region, start-up steps, answer checks, backoff, oracle, updates."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.errors import InputError, NerfNavError
from nerf_nav.planning.clusters import ClusterConfig
from nerf_nav.planning.costmap_updater import Backoff, CostmapUpdaterCore, checked_region
from nerf_nav.planning.global_costmap import GlobalCostmapConfig
from nerf_nav.planning.grid import Grid2D

H, W = 20, 30


def core(method: str = "krr_nerf", chunk_points: int = 250) -> CostmapUpdaterCore:
    return CostmapUpdaterCore(GlobalCostmapConfig(method=method, prior_calibration="none"), ClusterConfig(),
                              [10.0, -5.0, 10.0 + W, -5.0 + H], 1.0, 0.1, chunk_points)


def render(c: CostmapUpdaterCore) -> None:
    rng = np.random.default_rng(0)
    rgb = rng.integers(60, 200, (H, W, 3), dtype=np.uint8)
    c.set_render(rgb, np.full((H, W), 49.0, np.float32), (H, W), (10.0, -5.0), 50.0)


def features(c: CostmapUpdaterCore, dim: int = 8) -> None:
    rng = np.random.default_rng(1)
    while c.next_step() == "features":
        n = len(c.feature_points())
        c.add_features(n, dim, rng.uniform(0.1, 1.0, n * dim).astype(np.float32))


@pytest.mark.parametrize("region", [None, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, float("nan"), 1.0]])
def test_the_region_must_be_a_non_empty_finite_box(region):
    with pytest.raises(NerfNavError, match="region_m"):
        checked_region(region)
    assert checked_region([0, -1, 2, 3]) == (0.0, -1.0, 2.0, 3.0)


def test_backoff_doubles_to_its_cap_and_warns_once_per_outage():
    b = Backoff()
    assert b.fail(0.0) and not b.fail(1.0) and b.waiting(2.9) and not b.waiting(3.0)
    for _ in range(10):
        b.fail(0.0)
    assert b.delay_s == 30.0
    b.succeed()
    assert b.delay_s == 1.0 and b.fail(100.0)


def test_start_up_renders_then_asks_features_in_chunks_then_finishes():
    c = core()
    assert c.next_step() == "render"
    render(c)
    assert c.prior.shape == (H, W) and (c.prior.origin_x_m, c.prior.origin_y_m) == (10.0, -5.0)
    assert c.next_step() == "features"
    first = c.feature_points()
    assert first.shape == (250, 2) and np.allclose(first[0], [10.5, -4.5])
    features(c)
    assert c.features.shape == (H, W, 8) and c.next_step() == "finish"
    costmap = c.finish()
    assert c.ready and c.labels.shape == (H, W) and np.array_equal(costmap.data, c.prior.data)
    local = Grid2D(np.full((4, 4), 6.0, np.float32), 1.0, 20.0, 0.0)
    c.update(local)
    assert c.updates == 1 and np.all(c.costmap.data[5:9, 10:14] == 6.0)


def test_malformed_answers_are_refused_and_leave_the_state_as_it_was():
    c = core()
    rgb = np.zeros((H, W, 3), np.uint8)
    with pytest.raises(InputError, match="sizes differ"):
        c.set_render(rgb, np.zeros((H, W - 1), np.float32), (H, W), (10.0, -5.0), 50.0)
    with pytest.raises(InputError, match="not finite"):
        c.set_render(rgb, np.zeros((H, W), np.float32), (H, W), (float("nan"), -5.0), 50.0)
    assert c.prior is None
    render(c)
    n = len(c.feature_points())
    for args, match in [((n - 1, 8, np.zeros((n - 1) * 8)), "n_points"), ((n, 0, []), "feature_dim"),
                        ((n, 8, np.zeros(n * 8 - 3)), "values"), ((n, 8, np.full(n * 8, np.nan)), "NaN")]:
        with pytest.raises(InputError, match=match):
            c.add_features(*args)
    assert c._chunk == 0 and c.features is None


def test_oracle_waits_for_the_true_costmap_and_publishes_it_clipped():
    c = core("oracle")
    render(c)
    features(c)
    assert c.next_step() == "truth"
    truth = np.linspace(0, 20, H * W, dtype=np.float32).reshape(H, W)
    c.set_true_cost(Grid2D(truth, 1.0, 10.0, -5.0))
    assert c.next_step() == "finish"
    assert np.array_equal(c.finish().data, np.minimum(truth, 10.0))
    wrong = core("oracle")
    render(wrong)
    features(wrong)
    wrong.set_true_cost(Grid2D(np.zeros((H, W + 1), np.float32), 1.0, 10.0, -5.0))
    with pytest.raises(NerfNavError, match="oracle grid"):
        wrong.finish()

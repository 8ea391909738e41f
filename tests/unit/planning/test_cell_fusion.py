"""Fusing repeated views of a cell: newest wins, or a running mean that keeps lethality."""
import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.cell_fusion import CellFusion
from nerf_nav.planning.global_costmap import GlobalCostmapConfig, GlobalCostmapUpdater
from nerf_nav.planning.grid import Grid2D


def test_newest_keeps_the_last_view():
    f = CellFusion(5, "newest")
    f.add(np.array([0, 1]), np.array([2.0, 3.0]))
    out = f.add(np.array([1, 2]), np.array([5.0, 1.0]))
    assert out.tolist() == [5.0, 1.0]
    assert f.value[:3].tolist() == [2.0, 5.0, 1.0] and np.isnan(f.value[3:]).all()


def test_mean_is_the_plain_mean_up_to_max_count_then_follows_the_newest():
    f = CellFusion(1, "mean", max_count=3)
    seen = [f.add(np.array([0]), np.array([v]))[0] for v in (3.0, 6.0, 0.0)]
    assert seen == pytest.approx([3.0, 4.5, 3.0])  # 3, (3+6)/2, (3+6+0)/3
    assert f.add(np.array([0]), np.array([6.0]))[0] == pytest.approx(3.0 + (6.0 - 3.0) / 3)  # weight 1/3 from now on


def test_mean_averages_noise_down():
    rng = np.random.default_rng(0)
    f = CellFusion(2000, "mean", max_count=8)
    cells = np.arange(2000)
    for _ in range(8):
        out = f.add(cells, 2.0 + rng.normal(0, 1.0, 2000))
    assert np.std(out) == pytest.approx(1 / np.sqrt(8), rel=0.1)


@pytest.mark.parametrize("lethal", [10.0, np.inf])
def test_a_newest_lethal_view_is_lethal_and_a_nearer_clear_view_clears_it(lethal):
    f = CellFusion(1, "mean", max_count=4, lethal_cost=10.0)
    f.add(np.array([0]), np.array([2.0]))
    assert f.add(np.array([0]), np.array([lethal]))[0] == lethal  # not diluted by the earlier view
    assert f.add(np.array([0]), np.array([4.0]))[0] == pytest.approx(3.0)  # mean of the non-lethal views 2, 4


def test_bad_input_is_refused_and_changes_nothing():
    f = CellFusion(3, "mean")
    f.add(np.array([0]), np.array([1.0]))
    for cells, vals in (([0, 0], [1.0, 2.0]), ([3], [1.0]), ([-1], [1.0]), ([1], [np.nan]), ([1, 2], [1.0])):
        with pytest.raises(InputError):
            f.add(np.array(cells), np.array(vals))
    assert f.value[0] == 1.0 and np.isnan(f.value[1:]).all()
    for kw in ({"policy": "median"}, {"max_count": 0}, {"lethal_cost": np.nan}):
        with pytest.raises(ConfigError):
            CellFusion(3, **kw)
    with pytest.raises(ConfigError, match="observation_fusion"):
        GlobalCostmapConfig(observation_fusion="median")


def test_global_costmap_mean_fusion_averages_observed_cells():
    prior = Grid2D(np.full((4, 4), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    labels = np.zeros((4, 4), np.int64)
    xy = prior.cell_centers_map()[0, :2]
    ups = {p: GlobalCostmapUpdater(GlobalCostmapConfig(method="krr_position", observation_fusion=p), prior, labels)
           for p in ("newest", "mean")}
    for costs in ([2.0, 1.0], [4.0, 10.0]):
        for up in ups.values():
            up.update(xy, np.array(costs))
    assert ups["newest"].observed[0, :2].tolist() == [4.0, 10.0]
    assert ups["mean"].observed[0, :2].tolist() == [3.0, 10.0]

"""Global costmap updater: cluster restriction, rock-field raise, methods, history."""
import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.clusters import segment_terrain
from nerf_nav.planning.global_costmap import (GlobalCostmapConfig, GlobalCostmapUpdater,
                                              initial_costmap_from_top_down, relative_depth_features)
from nerf_nav.planning.grid import Grid2D
from support.planning_synthetic import TEXTURE_LED_CLUSTERS, rock_field_scene


def _toy(h=20, w=30, d=3, seed=0):
    """Three vertical-band clusters; cost is linear in the features inside each cluster."""
    rng = np.random.default_rng(seed)
    labels = np.zeros((h, w), np.int32)
    labels[:, 10:20] = 1
    labels[:, 20:] = 2
    feats = rng.uniform(0, 1, (h, w, d)).astype(np.float32)
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 100.0, 200.0, 0.0)
    return prior, labels, feats


def _cfg(**kw):
    """Config for the toy's generic features (not the [r, g, b, depth] ray layout)."""
    kw.setdefault("method", "krr_nerf")
    return GlobalCostmapConfig(depth_features="absolute", **kw)


def _xy(prior, ii, jj):
    return prior.cell_centers_map()[ii, jj].reshape(-1, 2)


def test_global_costmap_cluster_restriction():
    prior, labels, feats = _toy()
    # calibration off: it shifts unobserved cells on purpose (tested below)
    up = GlobalCostmapUpdater(_cfg(prior_calibration="none"), prior, labels, feats)
    ii, jj = np.mgrid[5:10, 12:16]  # inside cluster 1 only
    r = up.update(_xy(prior, ii, jj), np.full(ii.size, 4.0))
    assert r.touched_clusters == (1,) and r.n_samples == ii.size
    out = labels != 1
    assert np.array_equal(r.costmap.data[out], prior.data[out])
    assert np.allclose(r.costmap.data[labels == 1], 4.0, atol=1e-5)  # constant targets -> constant fit


def test_global_costmap_recovers_linear_cost_in_cluster():
    prior, labels, feats = _toy(d=4, seed=1)
    w = np.array([1.0, -2.0, 0.5, 3.0])
    truth = feats @ w + 2.0
    up = GlobalCostmapUpdater(_cfg(lambda_=1e-6, max_predicted_cost=10.0), prior, labels, feats)
    ii, jj = np.mgrid[0:20:2, 20:30:3]  # sparse samples in cluster 2
    r = up.update(_xy(prior, ii, jj), truth[ii, jj].ravel())
    assert np.allclose(r.costmap.data[labels == 2], np.clip(truth[labels == 2], 0, 10), atol=1e-3)


def test_global_costmap_raises_whole_rock_cluster_after_seeing_its_edge():
    sc = rock_field_scene(np.random.default_rng(0), shape=(80, 160), resolution_m=2.0, sub=6)
    labels = segment_terrain(sc.rgb, sc.height_m, sc.resolution_m, TEXTURE_LED_CLUSTERS, cell_texture=sc.cell_texture)
    prior = initial_costmap_from_top_down(sc.rgb, sc.resolution_m)
    up = GlobalCostmapUpdater(GlobalCostmapConfig(method="krr_nerf"), prior, labels, sc.features)
    # a local-costmap footprint (40 x 20 m) on the west edge of the field
    cols = np.nonzero(sc.rock_mask.any(axis=0))[0]
    ii, jj = np.mgrid[30:50, cols.min() - 5: cols.min() + 5]
    r = up.update(_xy(prior, ii, jj), sc.true_cost[ii, jj].ravel())
    seen = np.zeros_like(sc.rock_mask)
    seen[ii, jj] = True
    far_field = sc.rock_mask & ~seen
    assert far_field.sum() > 3 * (sc.rock_mask & seen).sum()  # most of the field is unseen
    # the unseen bulk of the field is raised well above the prior and the outside stays low
    assert r.costmap.data[far_field].mean() > 0.5 * sc.true_cost[sc.rock_mask].mean()
    assert r.costmap.data[far_field].mean() > 20 * prior.data[far_field].mean()
    outside = ~sc.rock_mask & ~seen
    assert np.median(r.costmap.data[outside]) < 1.0


def test_global_costmap_methods_none_naive_oracle():
    prior, labels, feats = _toy()
    ii, jj = np.mgrid[5:7, 12:14]
    xy, c = _xy(prior, ii, jj), np.full(4, 3.0)
    none = GlobalCostmapUpdater(_cfg(method="none"), prior, labels, feats).update(xy, c)
    assert np.array_equal(none.costmap.data, prior.data)
    naive = GlobalCostmapUpdater(_cfg(method="naive", prior_calibration="none"), prior,
                                 labels).update(xy, c)
    changed = naive.costmap.data != prior.data
    assert changed.sum() == 4 and np.all(naive.costmap.data[ii, jj] == 3.0)
    oracle = np.full(prior.shape, 7.0, np.float32)
    up = GlobalCostmapUpdater(_cfg(method="oracle"), prior, labels, oracle_cost=oracle)
    assert np.all(up.costmap.data == 7.0) and np.all(up.update(xy, c).costmap.data == 7.0)


def test_observed_lethal_cells_enter_the_map_capped_below_lethal_when_asked():
    prior, labels, feats = _toy()
    ii, jj = np.mgrid[5:7, 12:14]
    xy, c = _xy(prior, ii, jj), np.array([10.0, 10.0, 3.0, 3.0])
    walls = GlobalCostmapUpdater(_cfg(method="naive", prior_calibration="none"), prior, labels).update(xy, c)
    assert sorted(walls.costmap.data[ii, jj].ravel()) == [3.0, 3.0, 10.0, 10.0]  # default: lethal stays lethal
    capped = GlobalCostmapUpdater(_cfg(method="naive", prior_calibration="none", max_observed_cost=9.5), prior,
                                  labels).update(xy, c)
    assert sorted(capped.costmap.data[ii, jj].ravel()) == [3.0, 3.0, 9.5, 9.5]
    with pytest.raises(ConfigError, match="max_observed_cost"):
        _cfg(max_observed_cost=11.0)


def test_global_costmap_krr_position_fits_plane():
    prior, labels, _ = _toy()
    centers = prior.cell_centers_map()
    truth = 0.1 * (centers[..., 0] - 100.0) + 0.05 * (centers[..., 1] - 200.0)
    up = GlobalCostmapUpdater(_cfg(method="krr_position", lambda_=1e-6), prior, labels)
    ii, jj = np.mgrid[0:20:4, 0:10:3]
    r = up.update(_xy(prior, ii, jj), truth[ii, jj].ravel())
    assert np.allclose(r.costmap.data[labels == 0], truth[labels == 0], atol=1e-3)


def test_krr_nerf_position_regresses_on_the_rays_and_the_cell_position_together():
    """Cost = features . w + a plane in the position: neither method alone recovers it, the joint one does."""
    prior, labels, feats = _toy(d=3, seed=5)
    centers = prior.cell_centers_map()
    truth = feats @ np.array([2.0, -1.0, 1.5]) + 0.1 * (centers[..., 0] - 100.0) + 3.0
    ii, jj = np.mgrid[0:20:2, 0:10:2]  # sparse samples in cluster 0
    xy, c = _xy(prior, ii, jj), truth[ii, jj].ravel()
    err = {}
    for m in ("krr_nerf", "krr_position", "krr_nerf_position"):
        up = GlobalCostmapUpdater(_cfg(method=m, lambda_=1e-6, max_predicted_cost=10.0, prior_calibration="none"),
                                  prior, labels, feats)
        out = up.update(xy, c).costmap.data
        err[m] = float(np.abs(out - np.clip(truth, 0, 10))[labels == 0].max())
        assert np.array_equal(out[labels != 0], prior.data[labels != 0])  # the cluster restriction holds
    assert err["krr_nerf_position"] < 1e-3 < 0.2 < min(err["krr_nerf"], err["krr_position"])


def test_krr_nerf_position_prices_an_unseen_patch_the_rays_flag_and_a_trend_the_rays_miss():
    """In one cluster: a patch whose NeRF features say 'rough' far from the seen cells takes the cost
    of the seen rough cells (position alone cannot), and a cost trend with flat features is
    extrapolated along the position (the rays alone cannot)."""
    h, w = 20, 60
    rng = np.random.default_rng(6)
    labels = np.zeros((h, w), np.int32)
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    feats = rng.normal(0.0, 0.01, (h, w, 2)).astype(np.float32)
    rough = np.zeros((h, w), bool)
    rough[5:10, 10:14] = rough[5:10, 50:54] = True  # a seen rough patch and an unseen one 40 m east
    feats[rough, 0] = 1.0
    cost = np.where(rough, 6.0, 1.0)
    ii, jj = np.mgrid[0:h, 0:20]  # the west third is seen
    cfg = dict(lambda_=1e-3, prior_calibration="none")
    up = GlobalCostmapUpdater(_cfg(method="krr_nerf_position", **cfg), prior, labels, feats)
    pos = GlobalCostmapUpdater(_cfg(method="krr_position", **cfg), prior, labels, feats)
    joint, plane = (u.update(_xy(prior, ii, jj), cost[ii, jj].ravel()).costmap.data for u in (up, pos))
    far = rough.copy()
    far[:, :20] = False
    assert joint[far].mean() > 5.0 > 2.0 > plane[far].mean()
    open_far = ~rough
    open_far[:, :40] = False
    assert abs(float(joint[open_far].mean()) - 1.0) < 0.5
    # a trend with flat features: cost rising eastward over the seen third
    trend = 1.0 + 0.1 * np.arange(w)[None, :].repeat(h, 0)
    flat = np.zeros((h, w, 2), np.float32)
    joint_t = GlobalCostmapUpdater(_cfg(method="krr_nerf_position", **cfg), prior, labels, flat).update(
        _xy(prior, ii, jj), trend[ii, jj].ravel()).costmap.data
    rays_t = GlobalCostmapUpdater(_cfg(method="krr_nerf", **cfg), prior, labels, flat).update(
        _xy(prior, ii, jj), trend[ii, jj].ravel()).costmap.data
    assert np.allclose(joint_t[:, 40:], trend[:, 40:], atol=0.05)
    assert rays_t[:, 40:].mean() < trend[:, 40:].mean() - 2.0


def test_global_costmap_newest_sample_wins_and_history_bound():
    prior, labels, feats = _toy()
    cfg = _cfg(max_samples_per_cluster=6, min_samples_to_fit=1)
    up = GlobalCostmapUpdater(cfg, prior, labels, feats)
    ii, jj = np.mgrid[0:2, 0:4]
    up.update(_xy(prior, ii, jj), np.full(8, 1.0))
    r = up.update(_xy(prior, ii[:, :2], jj[:, :2]), np.full(4, 5.0))
    assert np.all(r.costmap.data[ii[:, :2], jj[:, :2]] == 5.0)  # observed cells take the newest cost
    cells, vals, _ = up._history[0]
    assert cells.size == 6 and np.sum(vals == 5.0) == 4


def test_global_costmap_max_policy_never_lowers_prior():
    prior, labels, feats = _toy()
    prior = prior.with_data(np.full(prior.shape, 2.0, np.float32))
    up = GlobalCostmapUpdater(_cfg(merge_policy="max"), prior, labels, feats)
    ii, jj = np.mgrid[0:5, 0:5]
    r = up.update(_xy(prior, ii, jj), np.full(25, 0.5))
    unobserved = (labels == 0)
    unobserved[ii, jj] = False
    assert np.all(r.costmap.data[unobserved] == 2.0)


def test_global_costmap_ignores_outside_and_nan_samples():
    prior, labels, feats = _toy()
    up = GlobalCostmapUpdater(_cfg(), prior, labels, feats)
    r = up.update(np.array([[0.0, 0.0], [105.5, 205.5]]), np.array([3.0, np.nan]))
    assert r.n_samples == 0 and r.touched_clusters == ()


def test_global_costmap_bad_input():
    prior, labels, feats = _toy()
    with pytest.raises(InputError):
        GlobalCostmapUpdater(_cfg(), prior, labels[:, :5], feats)
    with pytest.raises(InputError):
        GlobalCostmapUpdater(_cfg(), prior, labels, None)
    with pytest.raises(InputError):
        GlobalCostmapUpdater(_cfg(method="oracle"), prior, labels)
    up = GlobalCostmapUpdater(_cfg(), prior, labels, feats)
    with pytest.raises(InputError):
        up.update(np.zeros((3, 3)), np.zeros(3))
    with pytest.raises(ConfigError, match="merge_policy"):
        GlobalCostmapConfig(merge_policy="min")


def test_initial_costmap_from_top_down_intensity():
    rgb = np.zeros((2, 3, 3), np.uint8)
    rgb[0, 0] = 255
    rgb[1, 2] = [51, 102, 153]
    g = initial_costmap_from_top_down(rgb, 2.0, 5.0, 6.0)
    # 0.1 * mean(RGB) / 255: white -> 0.1, (51, 102, 153) -> 0.1 * 102 / 255 = 0.04
    assert g.data[0, 0] == pytest.approx(0.1) and g.data[1, 2] == pytest.approx(0.04)
    assert (g.resolution_m, g.origin_x_m, g.origin_y_m) == (2.0, 5.0, 6.0)
    flipped = initial_costmap_from_top_down(rgb, 2.0, row0_is_max_y=True)
    assert flipped.data[1, 0] == pytest.approx(0.1)


def test_global_costmap_prior_calibration_shifts_only_unseen_unpredicted_cells():
    prior, labels, feats = _toy()
    up = GlobalCostmapUpdater(_cfg(prior_calibration="offset"), prior, labels, feats)
    ii, jj = np.mgrid[5:10, 12:16]  # inside cluster 1 only
    r = up.update(_xy(prior, ii, jj), np.full(ii.size, 4.0))
    # hand-computed: offset = median(observed 4.0) - median(prior at those cells)
    offset = 4.0 - float(np.median(prior.data[ii, jj]))
    out = labels != 1
    np.testing.assert_allclose(r.costmap.data[out], np.minimum(prior.data[out] + offset, 9.9), atol=1e-5)
    assert np.allclose(r.costmap.data[labels == 1], 4.0, atol=1e-5)  # the fitted cluster is untouched by it
    assert up.prior_offset_ == pytest.approx(offset, abs=1e-6)
    none = GlobalCostmapUpdater(_cfg(method="none"), prior, labels, feats)
    assert np.array_equal(none.update(_xy(prior, ii, jj), np.full(ii.size, 4.0)).costmap.data, prior.data)


def test_prior_calibration_quantile_of_terrain_cost_ignores_lethal_cells():
    prior, labels, feats = _toy()
    cfg = _cfg(prior_calibration="offset", prior_calibration_quantile=0.9)
    ii, jj = np.mgrid[5:10, 12:16]  # 20 cells of cluster 1
    costs = np.linspace(1.0, 3.0, ii.size)
    costs[:3] = cfg.lethal_cost  # 15 % lethal: a plain 0.9-quantile would be the lethal cost
    up = GlobalCostmapUpdater(cfg, prior, labels, feats)
    up.update(_xy(prior, ii, jj), costs)
    expect = float(np.quantile(costs[3:], 0.9)) - float(np.median(prior.data[ii, jj]))
    assert up.prior_offset_ == pytest.approx(expect, abs=1e-5) and up.prior_offset_ < 3.0
    laxer = GlobalCostmapUpdater(_cfg(prior_calibration="offset", prior_calibration_quantile=0.5), prior,
                                  labels, feats)
    laxer.update(_xy(prior, ii, jj), costs)
    assert laxer.prior_offset_ < up.prior_offset_  # a higher quantile is warier of unseen ground
    with pytest.raises(ConfigError, match="prior_calibration_quantile"):
        GlobalCostmapConfig(prior_calibration_quantile=1.5)


def test_relative_depth_features_drop_altitude_keep_shape():
    rng = np.random.default_rng(3)
    rays = rng.uniform(0, 1, (5, 7, 9, 4)).astype(np.float32)  # (H, W, N_rays, [r, g, b, d])
    f = rays.reshape(5, 7, 36)
    lifted = rays.copy()
    lifted[..., 3] += 40.0  # the same patches 40 m lower
    out, out_lifted = relative_depth_features(f), relative_depth_features(lifted.reshape(5, 7, 36))
    assert np.allclose(out, out_lifted, atol=1e-4)  # altitude gone
    o = out.reshape(5, 7, 9, 4)
    assert np.allclose(o[..., :3], rays[..., :3])  # colours kept
    assert np.allclose(o[..., 3], rays[..., 3] - rays[..., 3].mean(-1, keepdims=True), atol=1e-5)  # shape kept
    with pytest.raises(InputError):
        relative_depth_features(np.zeros((2, 2, 6)))


def test_krr_nerf_relative_depth_does_not_turn_relief_into_cost():
    """A cost trend seen on a small part of a tilted cluster: absolute depth extrapolates it as an
    altitude ramp over the whole cluster, relative depth spreads about the observed mean."""
    h, w, n = 40, 200, 9
    rng = np.random.default_rng(4)
    labels = np.zeros((h, w), np.int32)
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    rays = np.empty((h, w, n, 4), np.float32)
    rays[..., :3] = rng.uniform(0.3, 0.35, (h, w, n, 3))
    depth = 100.0 - 0.05 * np.arange(w)[None, :, None] + rng.normal(0, 0.02, (h, w, n))  # a 10 m rise west -> east
    rays[..., 3] = depth
    # benign cost seen in the west 20 columns, rising a little eastward (e.g. a crater rim)
    cost = 1.5 + 0.02 * np.arange(20)[None, :] + rng.normal(0, 0.3, (h, 20))
    ii, jj = np.mgrid[0:h, 0:20]
    xy = _xy(prior, ii, jj)
    spread = {}
    for mode in ("absolute", "relative"):
        up = GlobalCostmapUpdater(GlobalCostmapConfig(method="krr_nerf", depth_features=mode), prior, labels, rays.reshape(h, w, 4 * n))
        east = up.update(xy, cost.ravel()).costmap.data[:, 150:]
        spread[mode] = abs(float(east.mean()) - 1.5)
    assert spread["relative"] < 0.5 < 1.5 < spread["absolute"]


def _evidence_scene(period: int | None):
    """A fully observed 40 x 60 toy: a 10 x 12 field (rows 15-25, cols 30-42) with a lethal mark on every
    period-th diagonal (share 1 / period; None: no marks), two isolated lethal marks on open ground,
    every other cell cost 1.5."""
    prior = Grid2D(np.full((40, 60), 0.05, np.float32), 1.0, 100.0, 200.0, 0.0)
    labels = np.zeros((40, 60), np.int32)
    cost = np.full((40, 60), 1.5)
    field = np.zeros((40, 60), bool)
    field[15:25, 30:42] = True
    ii, jj = np.mgrid[0:40, 0:60]
    if period is not None:
        cost[field & ((ii + jj) % period == 0)] = 10.0
    cost[5, 5] = cost[30, 10] = 10.0  # lone false marks on open ground
    return prior, labels, _xy(prior, ii, jj), cost.ravel(), field


def test_field_evidence_prices_a_fields_gaps_not_a_lone_mark():
    prior, labels, xy, cost, field = _evidence_scene(3)
    cfg = dict(method="naive", prior_calibration="none", max_observed_cost=9.9)
    off = GlobalCostmapUpdater(_cfg(**cfg), prior, labels).update(xy, cost).costmap.data
    up = GlobalCostmapUpdater(_cfg(field_evidence_radius_m=3.0, field_evidence_cost=6.0, field_evidence_share=0.1,
                                   **cfg), prior, labels)
    on = up.update(xy, cost).costmap.data
    gaps = field & (cost.reshape(field.shape) < 10)
    assert np.all(off[gaps] == 1.5)
    # the field's cheap gaps take the full floor: its mark share (1/3) is above field_evidence_share
    inner = np.zeros_like(field)
    inner[18:22, 33:39] = True
    assert np.allclose(on[gaps & inner], 6.0)
    # a lone mark among 49 observed cells: share 1/49, floor 6 * 0.2 = 1.2 < 1.5, the map is unchanged there
    assert on[5, 5] == pytest.approx(9.9) and on[4, 4] == pytest.approx(1.5) and on[30, 11] == pytest.approx(1.5)
    # the marks stay capped, never lethal; the floor reaches r = 3 cells beyond the field and no further
    assert on.max() == pytest.approx(9.9)
    # (20, 27)'s window holds the field's column 30 with 2 marks: floor 6 * (2/49) / 0.1 = 2.45
    assert on[20, 27] == pytest.approx(6.0 * 2 / 49 / 0.1) and on[20, 26] == pytest.approx(1.5)
    assert up.field_evidence.shape == field.shape and up.field_evidence[5, 5] == pytest.approx(6.0 / 49 / 0.1)


def test_field_evidence_floor_is_proportional_to_the_share_and_falls_with_later_views():
    prior, labels, xy, cost, field = _evidence_scene(None)
    c = cost.reshape(field.shape).copy()
    c[20, 36] = 10.0  # one mark inside the field's 7 x 7 window at (20, 36): share 1/49
    up = GlobalCostmapUpdater(_cfg(method="naive", prior_calibration="none", field_evidence_radius_m=3.0,
                                   field_evidence_cost=6.0, field_evidence_share=0.5), prior, labels)
    assert up.costmap.data[20, 36] == pytest.approx(0.05) and up.field_evidence is None  # nothing observed yet
    up.update(xy, c.ravel())
    assert up.field_evidence[20, 37] == pytest.approx(6.0 * (1 / 49) / 0.5)
    dense = c.copy()
    dense[17:24, 33:40:2] = 10.0  # 28 marks of 49
    up.update(xy, dense.ravel())
    assert up.field_evidence[20, 36] == pytest.approx(6.0 * min(1.0, 28 / 49 / 0.5))
    # later views clear the marks: the floor is recomputed from the observations, not kept
    up.update(xy, cost)
    assert np.allclose(up.costmap.data[field], 1.5) and np.all(up.field_evidence[field] == 0.0)


def test_field_evidence_needs_observed_cells_and_valid_parameters():
    prior, labels, xy, cost, field = _evidence_scene(2)
    few = np.zeros(field.shape, bool)
    few[20, 36:39] = True  # three observed cells, all lethal: below field_evidence_min_observed
    up = GlobalCostmapUpdater(_cfg(method="naive", prior_calibration="none", field_evidence_radius_m=3.0,
                                   field_evidence_min_observed=10), prior, labels)
    up.update(xy[few.ravel()], np.full(3, 10.0))
    assert up.field_evidence.max() == 0.0
    assert up.costmap.data[20, 33] == pytest.approx(0.05)
    for bad in (dict(field_evidence_radius_m=-1.0), dict(field_evidence_radius_m=float("nan")),
                dict(field_evidence_cost=10.0), dict(field_evidence_share=0.0),
                dict(field_evidence_min_observed=0)):
        with pytest.raises(ConfigError, match=next(iter(bad))):
            _cfg(**bad)

"""NeRF hazard features and the shared 'krr_nerf_hazard' regression."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.global_costmap import GlobalCostmapConfig, GlobalCostmapUpdater
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.hazard_features import NAMES, hazard_features, standardise


def _rays(h, w, rough_mask, rng, tilt=0.0):
    """A (h, w, 36) feature raster: 3x3 rays per cell, bumpy depths where rough_mask, a tilted plane elsewhere."""
    a = np.arange(3) - 1.0
    yy, xx = np.meshgrid(a, a, indexing="ij")
    plane = tilt * xx.ravel() / 3.0
    depth = 50.0 + np.broadcast_to(plane, (h, w, 9)).copy()
    depth[rough_mask] += rng.normal(0.0, 0.08, (int(rough_mask.sum()), 9))
    rgb = np.full((h, w, 9, 3), 0.3)
    rays = np.concatenate([rgb, depth[..., None]], -1)
    return rays.reshape(h, w, 36).astype(np.float32)


def test_rough_patch_stands_out_and_a_plane_is_not_rough():
    rng = np.random.default_rng(0)
    mask = np.zeros((40, 60), bool)
    mask[10:30, 20:40] = True
    f = hazard_features(_rays(40, 60, mask, rng, tilt=2.0), 1.0, 5.0)
    assert f.shape == (40, 60, len(NAMES))
    rough_cell, rough_win = f[..., 0], f[..., 1]
    assert rough_cell[~mask].max() < 1e-4  # a tilted plane has no roughness
    assert rough_cell[mask].mean() > 0.05
    assert rough_win[15:25, 25:35].min() > rough_win[:, :10].max()
    z = standardise(f)
    np.testing.assert_allclose(z.reshape(-1, len(NAMES))[:, :3].mean(0), 0.0, atol=1e-4)


def test_hazard_features_reject_bad_input():
    with pytest.raises(InputError):
        hazard_features(np.zeros((4, 4, 7)), 1.0)
    bad = np.zeros((4, 4, 36), np.float32)
    bad[0, 0, 3] = np.nan
    with pytest.raises(InputError, match="NaN"):
        hazard_features(bad, 1.0)
    with pytest.raises(InputError):
        hazard_features(np.zeros((4, 4, 36)), 0.0)


def test_shared_model_raises_the_unseen_part_of_a_rough_field_in_another_cluster():
    """Seeing the west half of a rough field raises its east half (another cluster), not open ground."""
    rng = np.random.default_rng(1)
    h, w = 40, 80
    field = np.zeros((h, w), bool)
    field[10:30, 30:50] = True
    feats = _rays(h, w, field, rng)
    labels = np.zeros((h, w), np.int64)
    labels[:, 40:] = 1  # the field's east half and the east open ground: another cluster
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    cfg = GlobalCostmapConfig(method="krr_nerf_hazard", min_samples_shared=20)
    up = GlobalCostmapUpdater(cfg, prior, labels, feats)
    seen = np.zeros((h, w), bool)
    seen[:, 22:40] = True  # open ground west of the field and the field's west half
    ii, jj = np.nonzero(seen)
    cost = np.where(field[ii, jj], 6.0, 1.0) + rng.normal(0, 0.2, ii.size)
    res = up.update(prior.cell_centers_map()[ii, jj], cost)
    c = res.costmap.data
    east_field = c[12:28, 43:48].mean()
    east_open = c[:, 60:].mean()
    assert east_field > 3.0 > 1.8 > east_open > 0.3, (east_field, east_open)
    assert min(up.shared_model_["weights"]) >= 0.0
    np.testing.assert_allclose(c[ii, jj], np.asarray(up.observed)[ii, jj])  # observed cells keep their cost


def test_shared_model_waits_for_evidence():
    rng = np.random.default_rng(2)
    h, w = 20, 20
    feats = _rays(h, w, np.zeros((h, w), bool), rng)
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    up = GlobalCostmapUpdater(GlobalCostmapConfig(method="krr_nerf_hazard", min_samples_shared=50), prior,
                              np.zeros((h, w), np.int64), feats)
    up.update(prior.cell_centers_map()[0, :10], np.ones(10))
    assert up.shared_model_ is None  # 10 cells: the calibrated prior holds
    up.update(prior.cell_centers_map()[1:6].reshape(-1, 2), np.ones(100))
    assert up.shared_model_ is not None and up.shared_model_["n"] == 110


def _isotonic_site(rng):
    """A 40 x 80 site with a rough field at columns 30-49 and the isotonic updater on it (one cluster)."""
    h, w = 40, 80
    field = np.zeros((h, w), bool)
    field[10:30, 30:50] = True
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    cfg = GlobalCostmapConfig(method="krr_nerf_hazard", shared_model="isotonic", min_samples_shared=20,
                              isotonic_min_support=20)
    return field, prior, GlobalCostmapUpdater(cfg, prior, np.zeros((h, w), np.int64), _rays(h, w, field, rng))


def test_isotonic_model_prices_the_unseen_field_as_its_seen_part_and_unseen_open_ground_as_seen_open_ground():
    rng = np.random.default_rng(3)
    field, prior, up = _isotonic_site(rng)
    seen = np.zeros(field.shape, bool)
    seen[:, 22:36] = True  # open ground west of the field and its west edge (6 columns)
    ii, jj = np.nonzero(seen)
    up.update(prior.cell_centers_map()[ii, jj], np.where(field[ii, jj], 6.0, 1.0) + rng.normal(0, 0.2, ii.size))
    c = up.costmap.data
    unseen_field = c[12:28, 40:48]
    unseen_open = c[:, 60:]
    assert unseen_field.mean() > 4.5 and unseen_field.min() > 3.0, unseen_field.mean()
    assert abs(unseen_open.mean() - 1.0) < 0.3, unseen_open.mean()
    assert up.shared_model_["model"] == "isotonic" and up.shared_model_["cost_range"][0] <= up.shared_model_["cost_range"][1]
    np.testing.assert_allclose(c[ii, jj], np.asarray(up.observed)[ii, jj])  # observed cells keep their cost


def test_isotonic_model_keeps_the_prior_on_ground_rougher_than_any_evidence():
    """Only open ground seen: the field, rougher than anything seen, stays at the calibrated prior
    (the 0.95-quantile of the seen costs), not at open ground's cost."""
    rng = np.random.default_rng(4)
    field, prior, up = _isotonic_site(rng)
    ii, jj = np.nonzero(np.arange(80)[None, :].repeat(40, 0) < 20)
    costs = 1.0 + rng.uniform(-0.5, 0.5, ii.size)
    up.update(prior.cell_centers_map()[ii, jj], costs)
    c = up.costmap.data
    calibrated = 0.05 + np.quantile(costs, 0.95) - 0.05
    np.testing.assert_allclose(c[15:25, 35:45], calibrated, rtol=1e-4)
    assert abs(c[:, 60:].mean() - 1.0) < 0.2  # unseen smooth ground: what seen smooth ground cost
    assert not up._predicted.reshape(field.shape)[15:25, 35:45].any()


def test_isotonic_model_extended_beyond_its_support_prices_rougher_ground_as_the_roughest_seen():
    """'extend': the same open-ground-only evidence; the unseen field costs f's top (what the
    roughest seen ground cost), not the calibrated prior, and counts as predicted."""
    rng = np.random.default_rng(4)
    field, prior, _ = _isotonic_site(rng)
    cfg = GlobalCostmapConfig(method="krr_nerf_hazard", shared_model="isotonic", min_samples_shared=20,
                              isotonic_min_support=20, isotonic_beyond_support="extend")
    up = GlobalCostmapUpdater(cfg, prior, np.zeros(field.shape, np.int64), _rays(*field.shape, field, rng))
    ii, jj = np.nonzero(np.arange(80)[None, :].repeat(40, 0) < 20)
    costs = 1.0 + rng.uniform(-0.5, 0.5, ii.size)
    up.update(prior.cell_centers_map()[ii, jj], costs)
    c = up.costmap.data
    top = up.shared_model_["cost_range"][1]
    np.testing.assert_allclose(c[15:25, 35:45], top, rtol=1e-5)
    assert top < np.quantile(costs, 0.95) + 0.05  # below what the calibrated prior would have given
    assert up._predicted.all()
    # then stereo sees the field's west edge expensive: the rest of the field follows at once
    kk, ll = np.nonzero(field & (np.arange(80)[None, :] < 34))
    up.update(prior.cell_centers_map()[kk, ll], 6.0 + rng.normal(0, 0.2, kk.size))
    c = up.costmap.data
    assert c[12:28, 40:48].mean() > 4.5 and abs(c[:, 60:].mean() - 1.0) < 0.3


def test_shared_model_name_is_checked():
    with pytest.raises(ConfigError, match="shared_model"):
        GlobalCostmapConfig(method="krr_nerf_hazard", shared_model="spline")
    with pytest.raises(ConfigError, match="isotonic_beyond_support"):
        GlobalCostmapConfig(method="krr_nerf_hazard", isotonic_beyond_support="clamp")


def _risk_site(rng, **kw):
    """The 40 x 80 site of _isotonic_site with krr_nerf and the field-evidence floor's share read off the
    NeRF roughness ('nerf_roughness'), or off each window ('window')."""
    h, w = 40, 80
    field = np.zeros((h, w), bool)
    field[10:30, 30:50] = True
    prior = Grid2D(np.full((h, w), 0.05, np.float32), 1.0, 0.0, 0.0, 0.0)
    cfg = dict(method="krr_nerf", prior_calibration="none", max_observed_cost=9.9, field_evidence_radius_m=3.0,
               field_evidence_cost=6.0, field_evidence_share=0.1, field_evidence_model="nerf_roughness",
               field_evidence_bins=16, field_evidence_min_support=10)
    cfg.update(kw)
    rays = _rays(h, w, field, rng).reshape(h, w, 9, 4)
    rays[..., 3] += rng.normal(0.0, 0.005, (h, w, 9))  # open ground a little rough too, as a NeRF's is
    up = GlobalCostmapUpdater(GlobalCostmapConfig(**cfg), prior, np.zeros((h, w), np.int64), rays.reshape(h, w, 36))
    return field, prior, up


def _edge_view(field, upto_col):
    """Observed cells west of upto_col: open ground costs 1 with two lone false marks, the field a mark in
    every third cell (share 1/3) and 3 between them."""
    ii, jj = np.nonzero(np.arange(field.shape[1])[None, :].repeat(field.shape[0], 0) < upto_col)
    cost = np.where(field[ii, jj], np.where((ii + jj) % 3 == 0, 10.0, 3.0), 1.0)
    cost[(ii == 5) & (jj == 5)] = 10.0
    cost[(ii == 35) & (jj == 12)] = 10.0
    return ii, jj, cost


def test_nerf_roughness_floor_prices_the_unseen_part_of_a_field_from_the_marks_at_its_edge():
    rng = np.random.default_rng(5)
    field, prior, up = _risk_site(rng)
    ii, jj, cost = _edge_view(field, 36)  # open ground and the field's west edge (columns 30-35)
    up.update(prior.cell_centers_map()[ii, jj], cost)
    floor, c = up.field_evidence, up.costmap.data
    # the field's unseen part (columns 40-49, rough as its seen edge) takes the full floor, before it is seen
    assert np.allclose(floor[13:27, 40:48], 6.0) and np.all(c[13:27, 40:48] >= 6.0 - 1e-6)
    # open ground, seen or not, mostly keeps the lone marks' share, far below it; the bin of the roughest
    # open ground also holds the field's blurred margin next to the seen marks, and is priced with it
    for open_ground in (floor[:, 60:], floor[0:8, 0:20]):
        assert np.median(open_ground) < 0.5 and np.mean(open_ground < 1.0) > 0.85
    assert up.field_evidence_model_["bins_fitted"] >= 2
    # the window model prices only the windows it has seen: nothing east of column 38
    _, _, win = _risk_site(np.random.default_rng(5), field_evidence_model="window")
    win.update(prior.cell_centers_map()[ii, jj], cost)
    assert np.all(win.field_evidence[:, 39:] == 0.0) and win.field_evidence[13:27, 40:48].max() == 0.0


def test_nerf_roughness_floor_does_not_invent_a_field_from_open_ground_alone():
    """Only open ground seen: the field, rougher than any evidence, takes the share of the roughest seen
    ground (the lone marks'), not a field's; once its edge is seen, the rest of it follows."""
    rng = np.random.default_rng(6)
    field, prior, up = _risk_site(rng)
    ii, jj, cost = _edge_view(field, 22)
    up.update(prior.cell_centers_map()[ii, jj], cost)
    assert up.field_evidence[field].max() < 1.0
    ii, jj, cost = _edge_view(field, 36)
    up.update(prior.cell_centers_map()[ii, jj], cost)
    assert np.allclose(up.field_evidence[13:27, 40:48], 6.0)


def test_nerf_roughness_floor_without_enough_evidence_gives_no_floor():
    rng = np.random.default_rng(7)
    field, prior, up = _risk_site(rng, field_evidence_min_support=10_000)
    ii, jj, cost = _edge_view(field, 36)
    up.update(prior.cell_centers_map()[ii, jj], cost)
    assert np.all(up.field_evidence == 0.0) and up.field_evidence_model_ == {"bins_fitted": 0}


@pytest.mark.parametrize("kw, match", [
    (dict(method="krr_position", field_evidence_radius_m=3.0), "needs the NeRF feature raster"),
    (dict(method="krr_nerf", field_evidence_radius_m=0.0), "needs the floor on"),
    (dict(method="krr_nerf", field_evidence_radius_m=3.0, field_evidence_bins=1), "field_evidence_bins"),
    (dict(method="krr_nerf", field_evidence_radius_m=3.0, field_evidence_min_support=0), "field_evidence_min_support"),
])
def test_nerf_roughness_floor_config_is_checked(kw, match):
    with pytest.raises(ConfigError, match=match):
        GlobalCostmapConfig(field_evidence_model="nerf_roughness", **kw)
    with pytest.raises(ConfigError, match="field_evidence_model"):
        GlobalCostmapConfig(field_evidence_model="density")


def test_nerf_roughness_floor_works_beside_the_shared_hazard_model():
    """'krr_nerf_hazard' computes the hazard features once for its own model and for the floor: the floor
    is the one 'krr_nerf' gets from the same view."""
    floors = []
    for method in ("krr_nerf", "krr_nerf_hazard"):
        field, prior, up = _risk_site(np.random.default_rng(5), method=method, shared_model="isotonic")
        ii, jj, cost = _edge_view(field, 36)
        up.update(prior.cell_centers_map()[ii, jj], cost)
        floors.append(up.field_evidence)
    np.testing.assert_array_equal(floors[0], floors[1])
    assert np.allclose(floors[1][13:27, 40:48], 6.0)

"""eval/field_pricing: the global map's cost of a rock field against the ground around it."""
import numpy as np
import pytest

from nerf_nav.eval.field_pricing import (auc_greater, cluster_composition, largest_drop, plan_field_share, price_frame, price_run, regions,
                                         summarise)


def _field(h=20, w=30):
    mask = np.zeros((h, w), dtype=bool)
    mask[5:15, 10:20] = True  # a 10 x 10 m field on a 1 m grid, origin (0, 0)
    return mask


def test_regions_ring_lies_outside_the_field_within_the_ring_distance():
    reg = regions(_field(), 1.0, 3.0)
    assert not (reg.ring & reg.inside).any()
    assert reg.ring[10, 7] and reg.ring[10, 9] and not reg.ring[10, 6]  # 3 m and 1 m west of x = 10; 4 m is out
    assert reg.distance_m[10, 12] == 0.0 and reg.distance_m[10, 7] == pytest.approx(3.0)
    with pytest.raises(ValueError, match="no cell"):
        regions(np.zeros((4, 4), bool), 1.0, 3.0)
    with pytest.raises(ValueError, match="ring_m"):
        regions(_field(), 1.0, 0.0)


def test_auc_is_the_probability_that_a_field_cell_costs_more_ties_half():
    assert auc_greater([3.0, 4.0], [1.0, 2.0]) == 1.0
    assert auc_greater([1.0], [2.0]) == 0.0
    assert auc_greater([2.0, 2.0], [2.0]) == 0.5
    assert auc_greater([2.0, 3.0], [2.0]) == 0.75
    assert np.isnan(auc_greater([np.nan], [1.0]))


def test_a_map_that_prices_the_field_like_its_ring_reads_as_chance_and_a_priced_one_as_separated():
    reg = regions(_field(), 1.0, 3.0)
    flat = np.full(reg.inside.shape, 2.5, dtype=np.float32)
    same = price_frame(flat, reg, 10.0)
    assert same["auc_field_vs_ring"] == 0.5 and same["field_median"] == same["ring_median"] == 2.5
    priced = flat.copy()
    priced[reg.inside] = 7.0
    priced[7, 12] = 10.0
    priced[8, 12] = np.nan
    out = price_frame(priced, reg, 10.0)
    assert out["auc_field_vs_ring"] == 1.0 and out["field_median"] == 7.0
    assert out["field_unknown_share"] == pytest.approx(0.01) and out["field_lethal_share"] == pytest.approx(1 / 99)
    with pytest.raises(ValueError, match="shape"):
        price_frame(flat[:-1], reg, 10.0)


def test_plan_field_share_counts_poses_in_field_cells_and_off_grid_as_outside():
    mask = _field()
    path = np.array([[0.5, 10.5], [12.5, 10.5], [15.5, 10.5], [-5.0, 10.0], [np.nan, 1.0]])
    assert plan_field_share(path, mask, (0.0, 0.0), 1.0) == pytest.approx(2 / 4)
    assert plan_field_share(np.zeros((0, 2)), mask, (0.0, 0.0), 1.0) is None


def test_price_run_pairs_each_costmap_with_the_newest_plan_and_pose_and_finds_the_entry():
    mask = _field()
    cost = np.full(mask.shape, 2.0, dtype=np.float32)
    cost[mask] = 6.0
    maps = [(float(t), cost, (0.0, 0.0), 1.0) for t in (0, 2, 4, 6)]
    plans = [(0.0, np.array([[1.0, 1.0], [2.0, 1.0]])), (4.0, np.array([[12.5, 10.5], [25.0, 10.5]]))]
    odoms = [(0.0, 2.5, 10.5), (2.0, 7.5, 10.5), (4.0, 9.5, 10.5), (6.0, 12.5, 10.5)]
    calls = []

    def mask_of(shape, origin, res):
        calls.append(shape)
        return mask

    r = price_run(maps, plans, odoms, mask_of, 10.0, ring_m=3.0, near_m=3.0)
    assert len(calls) == 1  # one grid geometry: the fields rasterised once
    f = r["frames"]
    assert [x["plan_field_share"] for x in f] == [0.0, 0.0, 0.5, 0.5]
    assert [x["rover_field_distance_m"] for x in f] == [pytest.approx(8.0), pytest.approx(3.0), pytest.approx(1.0), 0.0]
    s = r["summary"]
    assert s["entered_field_at_s"] == 6.0 and s["last_before_entry"]["t"] == 4.0
    assert s["near_frames"] == 3 and s["first_near"]["t"] == 2.0
    assert s["near_medians"]["auc_field_vs_ring"] == 1.0


def test_summarise_without_entry_reads_the_last_frame_and_without_frames_nothing():
    frames = [{"t": 0.0, "rover_field_distance_m": 20.0}, {"t": 2.0, "rover_field_distance_m": 10.0}]
    s = summarise(frames, near_m=15.0)
    assert s["entered_field_at_s"] is None and s["last_before_entry"]["t"] == 2.0 and s["near_frames"] == 1
    empty = summarise([], near_m=15.0)
    assert empty["frames"] == 0 and empty["last_before_entry"] is None and empty["first_near"] is None


def test_largest_drop_finds_the_update_that_lowered_the_field_most():
    frames = [{"t": float(t), "field_median": m, "auc_field_vs_ring": a, "rover_field_distance_m": 5.0}
              for t, m, a in ((0, 7.0, 0.8), (2, 6.5, 0.8), (4, 2.4, 0.48), (6, 3.0, 0.6), (8, None, None), (10, 1.0, 0.4))]
    d = largest_drop(frames)
    assert d["t"] == 4.0 and d["field_median_before"] == 6.5 and d["field_median_after"] == 2.4
    assert d["auc_before"] == 0.8 and d["auc_after"] == 0.48  # the gap at t = 8 pairs nothing
    assert largest_drop([{"t": 0.0, "field_median": 1.0}, {"t": 2.0, "field_median": 2.0}]) is None


def test_cluster_composition_reports_the_clusters_holding_the_field_with_their_purity():
    mask = _field()  # 100 field cells
    labels = np.zeros(mask.shape, dtype=np.int16)  # cluster 0: open ground
    labels[5:15, 10:18] = 1  # 80 field cells, pure
    labels[5:15, 18:25] = 2  # 20 field cells + 50 open cells
    labels[0, 0] = -1
    out = cluster_composition(labels, mask)
    assert [c["label"] for c in out] == [1, 2]
    assert out[0] == {"label": 1, "cells": 80, "share_of_field": 0.8, "purity": 1.0}
    assert out[1]["share_of_field"] == pytest.approx(0.2) and out[1]["purity"] == pytest.approx(20 / 70)
    assert cluster_composition(labels, mask, min_share=0.5) == [out[0]]
    with pytest.raises(ValueError, match="shape"):
        cluster_composition(labels[:-1], mask)


def test_detour_premium_prices_what_keeping_out_of_the_field_costs_the_planner():
    from nerf_nav.eval.field_pricing import detour_premium
    from nerf_nav.planning.astar import AStarConfig
    from nerf_nav.planning.inflation import InflationConfig

    h, w = 21, 41
    mask = np.zeros((h, w), dtype=bool)
    mask[3:18, 18:23] = True  # a 5 m wide field across the straight line, with a way round north and south
    cost = np.full((h, w), 1.0, dtype=np.float32)
    cost[mask] = 1.5  # priced only a little above the ground around it
    none = InflationConfig(radius_m=0.0, decay_radius_m=0.0, halo_slope_per_m=0.0)
    config = AStarConfig(connectivity=4, base_cost=0.25)
    d = detour_premium(cost, mask, (0.0, 0.0), 1.0, (2.5, 10.5), (38.5, 10.5), config, none)
    assert d["best_field_m"] == 5.0 and d["avoid_length_m"] > d["best_length_m"]
    # raising every field cell by the premium makes the crossing cost what the detour costs
    raised = np.where(mask, cost + d["break_even_premium"], cost).astype(np.float32)
    again = detour_premium(raised, mask, (0.0, 0.0), 1.0, (2.5, 10.5), (38.5, 10.5), config, none)
    assert again["best_cost"] == pytest.approx(d["avoid_cost"], rel=1e-6)
    # a field priced well above the detour: the best path keeps out, nothing to break even
    costly = np.where(mask, 9.0, cost).astype(np.float32)
    assert detour_premium(costly, mask, (0.0, 0.0), 1.0, (2.5, 10.5), (38.5, 10.5), config, none)[
        "break_even_premium"] is None
    # a rover at the field's edge is not walled in by it
    assert detour_premium(cost, mask, (0.0, 0.0), 1.0, (17.5, 10.5), (38.5, 10.5), config, none) is not None
    # a field that closes the map leaves no way round: no answer
    wall = np.zeros((h, w), dtype=bool)
    wall[:, 18:23] = True
    assert detour_premium(cost, wall, (0.0, 0.0), 1.0, (2.5, 10.5), (38.5, 10.5), config, none) is None

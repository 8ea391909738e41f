"""Triangulated points read against the simulator's truth (nerf_nav.eval.hazard.point_support)."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.eval.hazard import point_support
from support.sites import scenario_and_world


@pytest.fixture(scope="module")
def site():
    return scenario_and_world("tiny_small_rocks.yaml")


def test_points_on_the_truth_counted_in_and_outside_the_field(site):
    sc, world = site
    field = world.ground_truth(1.0).rock_field_mask
    r = sc.region
    fi, fj = np.nonzero(field)
    oi, oj = np.nonzero(~field)
    # 2 accurate points in each of the first 10 field cells, 1 rough point in 30 outside cells
    x = np.concatenate([np.repeat(r.x_min + fj[:10] + 0.5, 2), r.x_min + oj[:30] + 0.5])
    y = np.concatenate([np.repeat(r.y_min + fi[:10] + 0.5, 2), r.y_min + oi[:30] + 0.5])
    z = world.height_at(x, y)
    z[20:] += 0.3  # the outside points are off by 0.3 m
    sigma = np.concatenate([np.full(20, 0.03), np.full(30, 0.4)])
    out = point_support(np.column_stack([x, y, z]), sigma, sc)
    assert out["n_points"] == 50 and out["n_field_points"] == 20 and out["n_field_cells"] == int(field.sum())
    by = {b["sigma_below_m"]: b for b in out["by_sigma"]}
    assert by[0.05]["n_field"] == 20 and by[0.05]["n_points"] == 20
    assert by[0.05]["per_field_cell"] == round(20 / field.sum(), 4)
    assert by[0.5]["n_points"] == 50 and by[0.5]["per_outside_cell"] == round(30 / (~field).sum(), 4)
    assert out["abs_error_m"]["median"] == pytest.approx(0.3, abs=1e-3)  # 30 of 50 are 0.3 m off
    assert out["within_2_sigma"] == 1.0
    lo, hi = sc.rock_fields[0].diameter_m
    assert out["rock_height_m"] == [round(lo * sc.terrain.rock_height_ratio, 3), round(hi * sc.terrain.rock_height_ratio, 3)]


def test_groups_split_the_counts_and_errors(site):
    sc, world = site
    x = sc.region.x_min + np.array([1.5, 2.5, 3.5, 4.5])
    y = np.full(4, sc.region.y_min + 1.5)
    z = world.height_at(x, y) + np.array([0.0, 0.0, 1.0, 1.0])
    out = point_support(np.column_stack([x, y, z]), np.array([0.1, 0.1, 2.0, 2.0]), sc,
                        groups=np.array([10.0, 10.0, 200.0, 200.0]))
    assert out["by_group"] == [
        {"group": 10.0, "n_points": 2, "median_sigma_z_m": 0.1, "median_abs_error_m": 0.0},
        {"group": 200.0, "n_points": 2, "median_sigma_z_m": 2.0, "median_abs_error_m": 1.0}]
    assert point_support(np.column_stack([x, y, z]), np.full(4, 0.1), sc)["by_group"] is None


def test_mismatched_sizes_raise(site):
    sc, _ = site
    with pytest.raises(ValueError, match="sigmas"):
        point_support(np.zeros((3, 3)), np.zeros(2), sc)
    with pytest.raises(ValueError, match="group labels"):
        point_support(np.zeros((3, 3)), np.zeros(3), sc, groups=np.zeros(2))

"""Stereo costmap: plane slope, a rock's cell, SGBM depth on a warped plane, validation."""
import math

import cv2
import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.stereo_costmap import (StereoCostmap, StereoCostmapConfig, grid_to_map,
                                              optical_to_base_transform)
from support.planning_synthetic import random_texture


#: No stereo-noise subtraction: the raw plane-fit terms (the default).
RAW = dict(noise_slope_per_m=0.0, noise_rough_m=0.0, noise_rough_per_m=0.0, noise_step_m=0.0, noise_step_per_m=0.0)
#: The medians measured on the simulator's rock-free ground (docs/planning.md).
MEASURED_NOISE = dict(noise_slope_per_m=0.016, noise_rough_m=0.002, noise_rough_per_m=0.003, noise_step_m=0.012,
                      noise_step_per_m=0.0085)


def _plane_points(rng, slope_x, slope_y, n=40000, d=20.0, noise=0.0):
    x = rng.uniform(0, d, n)
    y = rng.uniform(-d, d, n)
    z = slope_x * x + slope_y * y + 0.3 + noise * rng.standard_normal(n)
    return np.stack([x, y, z], 1)


def test_stereo_costmap_plane_gives_slope_cost():
    rng = np.random.default_rng(0)
    cfg = StereoCostmapConfig(w_slope=1.0, w_rough=0.0, w_step=0.0, **RAW)
    g = StereoCostmap(cfg).grid_from_points(_plane_points(rng, 0.2, -0.1))
    # rise over run of z = 0.2 x - 0.1 y is sqrt(0.2^2 + 0.1^2) = 0.2236 [m/m], in every cell
    assert g.data.shape == (40, 20)
    assert np.all(np.isfinite(g.data))
    assert np.allclose(g.data, math.hypot(0.2, 0.1), atol=1e-6)


def test_stereo_costmap_slope_is_independent_of_cell_size():
    rng = np.random.default_rng(1)
    p = _plane_points(rng, 0.3, 0.0)
    for cell in (0.5, 1.0, 2.0):
        cfg = StereoCostmapConfig(cell_size_m=cell, w_rough=0.0, w_step=0.0, **RAW)
        g = StereoCostmap(cfg).grid_from_points(p)
        assert np.nanmax(np.abs(g.data - 0.3)) < 1e-6, cell


def test_stereo_costmap_rock_is_lethal_in_its_cell():
    rng = np.random.default_rng(2)
    p = _plane_points(rng, 0.0, 0.0, noise=0.005)
    # a 0.3 m rock of radius 0.3 m centred at x = 7.5 m, y = 2.5 m (base_link)
    r = np.hypot(p[:, 0] - 7.5, p[:, 1] - 2.5)
    p[:, 2] += np.where(r < 0.3, 0.3 * np.sqrt(np.clip(1 - (r / 0.3) ** 2, 0, None)), 0.0)
    cfg = StereoCostmapConfig()
    g = StereoCostmap(cfg).grid_from_points(p)
    # the cell holding (7.5, 2.5): column floor(7.5 / 1) = 7, row floor((2.5 + 20) / 1) = 22
    i, j, inside = g.world_to_cell(np.array([[7.5, 2.5]]))
    assert inside[0] and (i[0], j[0]) == (22, 7)
    assert g.data[22, 7] == cfg.lethal_cost
    others = np.delete(g.data.ravel(), 22 * 20 + 7)
    assert np.nanmax(others) < 1.0


def test_stereo_costmap_removes_range_noise_so_benign_ground_costs_the_same_far_and_near():
    rng = np.random.default_rng(4)
    p = _plane_points(rng, 0.0, 0.0, n=80000)
    rng_m = np.hypot(p[:, 0], p[:, 1])
    p[:, 2] += 0.003 * rng_m * rng.standard_normal(len(p))  # height noise growing with range, like stereo's
    raw = StereoCostmap(StereoCostmapConfig(**RAW)).grid_from_points(p)
    net = StereoCostmap(StereoCostmapConfig(**MEASURED_NOISE)).grid_from_points(p)
    c = raw.cell_centers_map()
    cell_range = np.hypot(c[..., 0], c[..., 1])
    near, far = cell_range < 5.0, (cell_range > 14.0) & (cell_range < 20.0)
    assert np.nanmedian(raw.data[far]) > 3 * np.nanmedian(raw.data[near])  # raw cost is mostly range noise
    assert np.nanmedian(net.data[far]) < 0.5 * np.nanmedian(raw.data[far])
    assert np.nanmedian(net.data[far]) < np.nanmedian(raw.data[near]) + 0.5


def test_stereo_costmap_too_few_points_unknown():
    p = np.array([[0.5, 0.5, 0.0], [0.6, 0.5, 0.0], [0.5, 0.7, 0.1]])
    g = StereoCostmap().grid_from_points(p)
    assert np.all(np.isnan(g.data))


@pytest.mark.parametrize("window", [1, 3, 5])
def test_stereo_costmap_vectorised_matches_loop_reference(window):
    rng = np.random.default_rng(3)
    p = _plane_points(rng, 0.1, 0.05, n=3000, noise=0.05)
    cfg = StereoCostmapConfig(step_quantile=1.0, ground_window_cells=window, **MEASURED_NOISE)
    g = StereoCostmap(cfg).grid_from_points(p)
    # slow reference: lstsq per cell (slope, roughness) and per k x k window (ground for the step)
    j = np.floor(p[:, 0]).astype(int)
    i = np.floor(p[:, 1] + 20).astype(int)
    half = window // 2
    for ci in range(40):
        for cj in range(20):
            own = (i == ci) & (j == cj)
            q = p[own]
            if len(q) < cfg.min_points:
                assert np.isnan(g.data[ci, cj])
                continue
            a = np.c_[q[:, 0], q[:, 1], np.ones(len(q))]
            coef, *_ = np.linalg.lstsq(a, q[:, 2], rcond=None)
            res = q[:, 2] - a @ coef
            win = p[(np.abs(i - ci) <= half) & (np.abs(j - cj) <= half)]
            aw = np.c_[win[:, 0], win[:, 1], np.ones(len(win))]
            coef_w, *_ = np.linalg.lstsq(aw, win[:, 2], rcond=None)
            res_g = q[:, 2] - a @ coef_w
            step = max(res_g.max(), -res_g.min())
            range_m = math.hypot(cj + 0.5, ci + 0.5 - 20.0)  # cell centre to base_link
            # the part of each term the range-dependent stereo noise does not explain
            slope_x = math.sqrt(max(0.0, math.hypot(coef[0], coef[1]) ** 2 - (cfg.noise_slope_per_m * range_m) ** 2))
            rough_x = max(0.0, np.sqrt(np.mean(res ** 2)) - cfg.noise_rough_m - cfg.noise_rough_per_m * range_m)
            step_x = max(0.0, step - cfg.noise_step_m - cfg.noise_step_per_m * range_m)
            cost = cfg.w_slope * slope_x + cfg.w_rough * rough_x + cfg.w_step * step_x
            if step >= cfg.lethal_step_height_m + cfg.lethal_step_per_m * range_m:
                cost = cfg.lethal_cost
            assert g.data[ci, cj] == pytest.approx(min(cost, cfg.lethal_cost), rel=1e-4, abs=1e-5)


def _warped_plane_pair(rng, fx=277.0, size=(240, 320), baseline=0.3, cam_h=1.5, pitch=0.3):
    """Left = random texture; right(u, v) = left(u + d(v), v) with d the analytic disparity of z_base = 0."""
    h, w = size
    k = np.array([[fx, 0, w / 2], [0, fx, h / 2], [0, 0, 1.0]])
    t = optical_to_base_transform(0.0, 0.0, cam_h, pitch)
    v = np.arange(h, dtype=np.float64)
    ybar = (v - k[1, 2]) / fx
    # ground: cam_h + Z * (R[2, :] . [xbar, ybar, 1]) = 0, R[2, 0] = 0 (no roll)
    denom = t[2, 1] * ybar + t[2, 2]
    with np.errstate(divide="ignore"):
        depth = np.where(denom < 0, -cam_h / denom, np.inf)
    disp = np.where(np.isfinite(depth), fx * baseline / depth, 0.0)
    left = (random_texture(rng, size, 0.7) * 255).astype(np.float32)
    uu, vv = np.meshgrid(np.arange(w, dtype=np.float32), v.astype(np.float32))
    right = cv2.remap(left, uu + disp[:, None].astype(np.float32), vv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return left.astype(np.uint8), right.astype(np.uint8), k, t, baseline, depth


def test_stereo_costmap_sgbm_depth_on_warped_plane():
    rng = np.random.default_rng(4)
    left, right, k, t, b, depth = _warped_plane_pair(rng)
    sc = StereoCostmap()
    d = sc.disparity(left, right)
    z_true = np.broadcast_to(depth[:, None], d.shape)
    ok = (d > 0) & (z_true < 20.0)
    ok[:, : sc.config.sgbm_num_disparities] = False  # left border has no match
    assert ok.sum() > 0.8 * (z_true[:, 64:] < 20.0).sum()
    z = k[0, 0] * b / d[ok]
    rel = np.abs(z - z_true[ok]) / z_true[ok]
    # stated tolerance (docs/planning.md): median relative depth error < 1 %, 95th percentile < 4 %
    assert np.median(rel) < 0.01
    assert np.percentile(rel, 95) < 0.04


def test_stereo_costmap_compute_flat_ground_is_cheap():
    rng = np.random.default_rng(5)
    left, right, k, t, b, _ = _warped_plane_pair(rng)
    # geometry only: the synthetic texture's grey spread (std/mean ~0.5) is no regolith's
    g = StereoCostmap(StereoCostmapConfig(max_depth_m=25.0, w_contrast=0.0)).compute(
        np.dstack([left] * 3), np.dstack([right] * 3), k, b, t)
    known = g.data[np.isfinite(g.data)]
    assert known.size > 50
    assert np.median(known) < 1.0 and np.all(known < StereoCostmapConfig().lethal_cost)


def test_stereo_costmap_points_in_base_link():
    # one pixel on the optical axis with disparity 10 px: Z = fx B / d = 277 * 0.3 / 10 = 8.31 m ahead
    k = np.array([[277.0, 0, 2.0], [0, 277.0, 2.0], [0, 0, 1]])
    d = np.zeros((5, 5), np.float32)
    d[2, 2] = 10.0
    t = optical_to_base_transform(0.5, 0.0, 1.5, 0.0)
    p = StereoCostmap().points_from_disparity(d, k, 0.3, t)
    assert p.shape == (1, 3)
    assert np.allclose(p[0], [0.5 + 8.31, 0.0, 1.5])


def test_stereo_costmap_rejects_bad_input():
    sc = StereoCostmap()
    a = np.zeros((100, 200), np.uint8)
    with pytest.raises(InputError):
        sc.disparity(a, np.zeros((100, 201), np.uint8))
    with pytest.raises(InputError):
        sc.disparity(np.full((100, 200), np.nan), a)
    with pytest.raises(InputError):
        sc.disparity(np.zeros((100, 200, 4), np.uint8), np.zeros((100, 200, 4), np.uint8))
    t = np.eye(4)
    with pytest.raises(InputError):
        sc.points_from_disparity(np.zeros((5, 5)), np.eye(2), 0.3, t)
    with pytest.raises(InputError):
        sc.points_from_disparity(np.zeros((5, 5)), np.diag([-1.0, 1.0, 1.0]), 0.3, t)
    with pytest.raises(InputError):
        sc.points_from_disparity(np.zeros((5, 5)), np.eye(3), 0.0, t)
    with pytest.raises(InputError):
        sc.grid_from_points(np.array([[np.nan, 0.0, 0.0]]))
    with pytest.raises(ConfigError, match="sgbm_num_disparities"):
        StereoCostmapConfig(sgbm_num_disparities=50)
    with pytest.raises(ConfigError, match="cell_size_m"):
        StereoCostmapConfig(cell_size_m=-1.0)


def test_stereo_costmap_grid_to_map_origin():
    g = Grid2D(np.zeros((40, 20), np.float32), 1.0, 0.0, -20.0, 0.0)
    m = grid_to_map(g, 100.0, 50.0, math.pi / 2)
    # rover facing +y: base (0, -20) -> map (100 + 20, 50)
    assert (m.origin_x_m, m.origin_y_m) == pytest.approx((120.0, 50.0))
    assert m.origin_yaw_rad == pytest.approx(math.pi / 2)
    # the cell 5 m ahead of the rover, on the centre line (base (5.5, 0.5)) is at map (99.5, 55.5)
    i, j, inside = m.world_to_cell(np.array([[99.5, 55.5]]))
    assert inside[0] and (i[0], j[0]) == (20, 5)


def test_stereo_costmap_hazard_precision_recall_hand_computed():
    from nerf_nav.planning.stereo_costmap import hazard_precision_recall

    g = Grid2D(np.array([[10.0, 10.0, 0.5], [np.nan, 0.1, 10.0]], np.float32), 1.0)
    truth = np.array([[True, False, True], [True, False, True]])
    # known cells: 5; flagged: (0,0), (0,1), (1,2) -> tp 2 of 3 flagged; true & known: (0,0), (0,2), (1,2) -> 2 of 3
    p, r, n = hazard_precision_recall(g, truth, 10.0)
    assert (p, r, n) == (pytest.approx(2 / 3), pytest.approx(2 / 3), 5)


def test_stereo_costmap_drops_pixels_beyond_disparity_range():
    # camera 1.5 m up, pitched 0.3 rad down, B = 1 m: the ground in the bottom rows is
    # closer than fx B / 95 px = 2.9 m, so SGBM (96 disparities) cannot match it
    k = np.array([[228.0, 0, 160.0], [0, 228.0, 120.0], [0, 0, 1.0]])
    t = optical_to_base_transform(0.0, 0.0, 1.5, 0.3)
    d = np.full((240, 320), 50.0, np.float32)
    keep = StereoCostmap().points_from_disparity(d, k, 1.0, t)
    drop_off = StereoCostmap(StereoCostmapConfig(drop_beyond_disparity_range=False)).points_from_disparity(d, k, 1.0, t)
    assert len(drop_off) == d.size
    # flat-ground depth of row v: 1.5 / sin(0.3 + atan((v - 120) / 228)); disparity 228 / Z_opt >= 95 near the bottom
    v = np.arange(240)
    ang = 0.3 + np.arctan((v - 120) / 228.0)
    z_opt = 1.5 / np.sin(ang) * np.cos(np.arctan((v - 120) / 228.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        n_bad_rows = int(np.sum((ang > 0) & (228.0 / z_opt >= 95)))
    assert n_bad_rows > 0
    assert len(keep) == (240 - n_bad_rows) * 320


def test_contrast_layer_adds_cost_where_the_grey_level_varies():
    """Two flat cells, one of uniform grey and one of shadow/lit pixels: only the second pays w_contrast."""
    rng = np.random.default_rng(9)
    cfg = StereoCostmapConfig(w_contrast=6.0, contrast_floor=0.06, contrast_full=0.2)
    pts, grey = [], []
    for (x, y), spread in (((5.5, 0.5), 0.01), ((5.5, 3.5), 0.5)):
        p = np.column_stack([x + rng.uniform(-0.45, 0.45, 200), y + rng.uniform(-0.45, 0.45, 200), np.zeros(200)])
        pts.append(p)
        grey.append(100.0 * (1.0 + spread * rng.choice([-1.0, 1.0], 200)))
    core = StereoCostmap(cfg)
    flat = core.grid_from_points(np.vstack(pts))
    g = core.grid_from_points(np.vstack(pts), np.concatenate(grey))
    i_low, j = flat.world_to_cell(np.array([[5.5, 0.5]]))[:2]
    i_high, _ = flat.world_to_cell(np.array([[5.5, 3.5]]))[:2]
    assert abs(g.data[i_low[0], j[0]] - flat.data[i_low[0], j[0]]) < 1e-6
    assert g.data[i_high[0], j[0]] == pytest.approx(flat.data[i_high[0], j[0]] + 6.0, abs=1e-4)
    assert core.last_contrast[i_high[0], j[0]] == pytest.approx(0.5, rel=0.05)
    with pytest.raises(InputError, match="grey"):
        core.grid_from_points(np.vstack(pts), np.ones(3))


def test_contrast_layer_reaches_cells_without_a_plane_fit():
    """Points excluded from the plane fit (beyond max_depth_m) still give a contrast cell at far_ground_cost + term."""
    rng = np.random.default_rng(10)
    p = np.column_stack([15.5 + rng.uniform(-0.4, 0.4, 100), 0.5 + rng.uniform(-0.4, 0.4, 100), np.zeros(100)])
    grey = 100.0 * (1.0 + 0.5 * rng.choice([-1.0, 1.0], 100))
    core = StereoCostmap(StereoCostmapConfig(w_contrast=6.0, far_ground_cost=1.0))
    g = core.grid_from_points(p, grey, geometric=np.zeros(100, bool))
    assert np.nanmax(g.data) == pytest.approx(7.0, abs=1e-4) and np.isfinite(g.data).sum() == 1
    assert np.isnan(core.grid_from_points(p, None, geometric=np.zeros(100, bool)).data).all()


def test_contrast_never_makes_a_cell_lethal():
    rng = np.random.default_rng(11)
    p = np.column_stack([5.5 + rng.uniform(-0.4, 0.4, 100), 0.5 + rng.uniform(-0.4, 0.4, 100),
                         rng.normal(0.0, 0.04, 100)])
    grey = 100.0 * (1.0 + 0.6 * rng.choice([-1.0, 1.0], 100))
    cfg = StereoCostmapConfig(w_contrast=50.0, contrast_lethal=0.0)  # the additive term alone
    g = StereoCostmap(cfg).grid_from_points(p, grey)
    assert np.nanmax(g.data) == pytest.approx(cfg.lethal_cost - 0.1, abs=1e-4)


def test_contrast_and_a_low_step_together_are_lethal():
    """A 0.08 m bump (under half the lethal step at 5.5 m) is lethal only where the grey level also varies strongly."""
    rng = np.random.default_rng(12)
    pts, grey = [], []
    for y, spread in ((0.5, 0.01), (3.5, 0.5)):
        xy = np.column_stack([5.5 + rng.uniform(-0.45, 0.45, 300), y + rng.uniform(-0.45, 0.45, 300)])
        z = np.where(np.hypot(xy[:, 0] - 5.5, xy[:, 1] - y) < 0.15, 0.08, 0.0)  # a small bump in a flat cell
        pts.append(np.column_stack([xy, z]))
        grey.append(100.0 * (1.0 + spread * rng.choice([-1.0, 1.0], 300)))
    cfg = StereoCostmapConfig(ground_window_cells=1, contrast_lethal=0.15, fused_step_ratio=0.3)
    core = StereoCostmap(cfg)
    g = core.grid_from_points(np.vstack(pts), np.concatenate(grey))
    i, j, _ = g.world_to_cell(np.array([[5.5, 0.5], [5.5, 3.5]]))
    assert g.data[i[0], j[0]] < cfg.lethal_cost and g.data[i[1], j[1]] == cfg.lethal_cost
    off = StereoCostmap(StereoCostmapConfig(ground_window_cells=1, contrast_lethal=0.0))
    assert off.grid_from_points(np.vstack(pts), np.concatenate(grey)).data[i[1], j[1]] < cfg.lethal_cost


def test_window_mean_averages_known_cells_and_keeps_unknown_cells_unknown():
    from nerf_nav.planning.stereo_costmap import window_mean

    layer = np.full((5, 5), np.nan)
    layer[1:4, 1:4] = 0.1
    layer[2, 2] = 1.0  # one bright cell among dim ones
    layer[0, 0] = 0.4  # an isolated known cell
    out = window_mean(layer, 3)
    assert np.array_equal(np.isfinite(out), np.isfinite(layer))
    assert out[2, 2] == pytest.approx((8 * 0.1 + 1.0) / 9)
    assert out[1, 1] == pytest.approx((3 * 0.1 + 1.0 + 0.4) / 5)  # its window: 3 dim, the bright one, the isolated one
    assert out[0, 0] == pytest.approx((0.4 + 0.1) / 2)
    assert window_mean(layer, 1) is layer
    with pytest.raises(ConfigError, match="contrast_window_cells"):
        StereoCostmapConfig(contrast_window_cells=2)


def test_pooled_contrast_term_follows_the_field_not_an_isolated_cell():
    """A 3 x 3 patch of shadowed cells and one isolated shadowed cell on uniform ground: with a 3-cell window the
    patch keeps a high term and the isolated cell's term drops; the lethal rule still sees each cell's own contrast."""
    rng = np.random.default_rng(13)
    spread = {(x, y): 0.01 for x in range(3, 10) for y in range(-3, 4)}
    for x in range(4, 7):
        for y in range(-1, 2):
            spread[(x, y)] = 0.5  # the patch
    spread[(8, 3)] = 0.5  # the isolated cell
    pts, grey = [], []
    for (x, y), s in spread.items():
        pts.append(np.column_stack([x + 0.5 + rng.uniform(-0.45, 0.45, 60), y + 0.5 + rng.uniform(-0.45, 0.45, 60),
                                    np.zeros(60)]))
        grey.append(100.0 * (1.0 + s * rng.choice([-1.0, 1.0], 60)))
    pts, grey = np.vstack(pts), np.concatenate(grey)
    cell = StereoCostmap(StereoCostmapConfig(w_contrast=6.0))
    pooled = StereoCostmap(StereoCostmapConfig(w_contrast=6.0, contrast_window_cells=3))
    flat = StereoCostmap().grid_from_points(pts)
    g1, g3 = cell.grid_from_points(pts, grey), pooled.grid_from_points(pts, grey)
    i, j, _ = flat.world_to_cell(np.array([[5.5, 0.5], [8.5, 3.5], [3.5, -2.5]]))
    centre, isolated, plain = zip(i, j)
    assert g1.data[centre] - flat.data[centre] == pytest.approx(6.0, abs=1e-3)
    assert g3.data[centre] - flat.data[centre] == pytest.approx(6.0, abs=1e-3)  # all 9 window cells shadowed
    assert g1.data[isolated] - flat.data[isolated] == pytest.approx(6.0, abs=1e-3)
    assert g3.data[isolated] - flat.data[isolated] < 2.0  # diluted by its uniform neighbours
    assert g3.data[plain] == pytest.approx(flat.data[plain], abs=1e-3)
    assert np.array_equal(np.isfinite(g3.data), np.isfinite(g1.data))
    assert np.allclose(pooled.last_contrast, cell.last_contrast, equal_nan=True)  # the layer is the cell's own


def _bump_cells(rng, cells):
    """Flat 1 m cells at x = 5.5 m with a bump of `height` [m] in the middle and grey levels of the given
    relative spread: {(y, height, spread)} -> (points, grey)."""
    pts, grey = [], []
    for y, height, spread in cells:
        xy = np.column_stack([5.5 + rng.uniform(-0.45, 0.45, 300), y + rng.uniform(-0.45, 0.45, 300)])
        z = np.where(np.hypot(xy[:, 0] - 5.5, xy[:, 1] - y) < 0.15, height, 0.0)
        pts.append(np.column_stack([xy, z]))
        grey.append(100.0 * (1.0 + spread * rng.choice([-1.0, 1.0], 300)))
    return np.vstack(pts), np.concatenate(grey)


def test_rock_model_decides_lethal_by_its_score_instead_of_the_step_rule():
    """Score = -2 + 1 x step_ratio + 8 x contrast: a low bump with shadows is lethal, a tall bump on uniform grey
    is not (the score replaces the step rule), and the layers hold the score's inputs."""
    from nerf_nav.planning.stereo_costmap import rock_score

    rng = np.random.default_rng(14)
    # lone cells 3 m apart: each pooled window holds only the cell itself
    pts, grey = _bump_cells(rng, [(0.5, 0.08, 0.5), (3.5, 0.08, 0.01), (6.5, 0.4, 0.01)])
    cfg = StereoCostmapConfig(ground_window_cells=1, rock_model=True, rock_bias=-2.0, rock_w_step_ratio=1.0,
                              rock_w_contrast=8.0, rock_w_contrast_pooled=0.0, rock_w_sun_shadow=0.0)
    core = StereoCostmap(cfg)
    g = core.grid_from_points(pts, grey)
    i, j, _ = g.world_to_cell(np.array([[5.5, 0.5], [5.5, 3.5], [5.5, 6.5]]))
    shadowed, plain, tall = (g.data[a, b] for a, b in zip(i, j))
    assert shadowed == cfg.lethal_cost and plain < cfg.lethal_cost and tall < cfg.lethal_cost
    geometric = StereoCostmap(StereoCostmapConfig(ground_window_cells=1)).grid_from_points(pts, grey)
    assert geometric.data[i[2], j[2]] == cfg.lethal_cost  # the step rule alone marks the tall bump
    layers = core.last_layers
    assert set(layers) == {"step_ratio", "contrast", "contrast_pooled"}
    sr, con = layers["step_ratio"][i[0], j[0]], layers["contrast"][i[0], j[0]]
    assert con == pytest.approx(0.5, rel=0.05) and layers["contrast_pooled"][i[0], j[0]] == pytest.approx(con)
    assert rock_score(sr, con, con, cfg) == pytest.approx(-2.0 + sr + 8.0 * con)
    # without grey levels the score has no input: the step rule decides
    assert core.grid_from_points(pts).data[i[2], j[2]] == cfg.lethal_cost


def test_rock_model_keeps_steep_cells_lethal_and_validates_its_parameters():
    rng = np.random.default_rng(15)
    x, y = rng.uniform(5.0, 6.0, 400), rng.uniform(0.0, 1.0, 400)
    pts = np.column_stack([x, y, 1.5 * x])  # a 56 deg face
    cfg = StereoCostmapConfig(rock_model=True, rock_bias=-100.0, sun_elevation_deg=12.0)
    g = StereoCostmap(cfg).grid_from_points(pts, np.full(400, 100.0))
    assert np.nanmax(g.data) == cfg.lethal_cost
    with pytest.raises(ConfigError, match="contrast_lethal"):
        StereoCostmapConfig(rock_model=True, contrast_lethal=0.15)
    with pytest.raises(ConfigError, match="rock_window_cells"):
        StereoCostmapConfig(rock_window_cells=2)
    with pytest.raises(ConfigError, match="rock_w_contrast"):
        StereoCostmapConfig(rock_w_contrast=math.nan)
    with pytest.raises(ConfigError, match="sun_elevation_deg"):  # the sun term needs the sun
        StereoCostmapConfig(rock_model=True, rock_w_sun_shadow=-0.2, sun_elevation_deg=0.0)
    for bad in (-1.0, 91.0, math.nan):
        with pytest.raises(ConfigError, match="sun_elevation_deg"):
            StereoCostmapConfig(sun_elevation_deg=bad)
    StereoCostmapConfig(rock_model=True, rock_w_sun_shadow=0.0, sun_elevation_deg=0.0)  # no sun term: no sun needed


def test_the_rock_scores_sun_term_moves_the_operating_point_with_the_light():
    """score += rock_w_sun_shadow / tan(elevation): one shift per mission, larger for a lower sun."""
    from nerf_nav.planning.stereo_costmap import rock_score, sun_shadow

    assert sun_shadow(45.0) == pytest.approx(1.0) and sun_shadow(0.0) == 0.0
    assert sun_shadow(8.0) > sun_shadow(20.0) > 0
    with pytest.raises(InputError):
        sun_shadow(95.0)
    low, high = (StereoCostmapConfig(rock_model=True, rock_w_sun_shadow=-0.5, sun_elevation_deg=e) for e in (8.0, 20.0))
    x = (np.array([0.5]), np.array([0.3]), np.array([0.2]))
    off = StereoCostmapConfig(rock_model=True, rock_w_sun_shadow=0.0)
    assert rock_score(*x, low)[0] == pytest.approx(rock_score(*x, off)[0] - 0.5 / math.tan(math.radians(8.0)))
    assert rock_score(*x, low)[0] < rock_score(*x, high)[0] < rock_score(*x, off)[0]

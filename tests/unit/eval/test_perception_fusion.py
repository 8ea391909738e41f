"""The approach protocol of the fusion bench: poses, and the fused map's scoring."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from nerf_nav.eval import perception
from support.sites import scenario_and_world


@pytest.fixture(scope="module")
def site():
    return scenario_and_world("small_rocks.yaml")


def test_approaches_drive_straight_at_an_edge_and_their_twins_are_one_shift_away(site):
    sc, world = site
    seqs = perception.approach_sequences(sc, world)
    assert seqs
    gt = world.ground_truth(1.0)
    for field, open_ in seqs:
        assert len(field) == len(open_) == len(perception.APPROACH_RANGES_M)
        xy, oxy = np.array(field)[:, :2], np.array(open_)[:, :2]
        steps = np.diff(xy, axis=0)
        assert np.allclose(np.hypot(*steps.T), 3.0)  # one frame every 3 m
        yaw = field[0][2]
        assert all(p[2] == yaw for p in field + open_)
        assert np.allclose(steps / 3.0, [math.cos(yaw), math.sin(yaw)])  # driving forwards, farthest first
        shift = oxy - xy
        assert np.allclose(shift, shift[0])  # the twin approach is the same approach moved along the edge
        ahead = xy[-1] + 6.0 * np.array([math.cos(yaw), math.sin(yaw)])  # 1 m past the edge at 5 m
        assert gt.lookup(gt.rock_field_mask.astype(float), ahead[:1], ahead[1:], 0.0)[0] > 0.5


def test_fused_scores_use_memory_and_mean_beats_a_single_noisy_frame(site, monkeypatch):
    """Synthetic frames: each sees every cell within 15 m ahead, field cells cost 1 more, noise sd 1.5."""
    sc, world = site
    gt = world.ground_truth(1.0)
    (field, open_), *_ = perception.approach_sequences(sc, world)
    rng = np.random.default_rng(0)

    def fake_cells(f, core, gt_, **_):
        x, y, yaw = f.pose
        u, v = np.meshgrid(np.arange(2.5, 15.0, 1.0), np.arange(-6.5, 7.0, 1.0))
        cx, cy = x + u * math.cos(yaw) - v * math.sin(yaw), y + u * math.sin(yaw) + v * math.cos(yaw)
        cx, cy = np.floor(cx.ravel()) + 0.5, np.floor(cy.ravel()) + 0.5
        fld = gt.lookup(gt.rock_field_mask.astype(float), cx, cy, 0.0) > 0.5
        cost = 2.0 + fld + rng.normal(0, 1.5, cx.size)
        return perception.FrameCells(cost, cost, cost / 10, np.hypot(cx - x, cy - y), fld, fld, cx, cy, cost / 10,
                                     cost / 10)

    monkeypatch.setattr(perception, "frame_cells", fake_cells)
    frames = {"world": world,
              "field": [[SimpleNamespace(pose=p) for p in field]] * 3,
              "open": [[SimpleNamespace(pose=p) for p in open_]] * 3}
    reg = sc.region
    out = perception.measure_fusion(frames, (reg.x_min, reg.x_max, reg.y_min, reg.y_max), n_resamples=100)
    b = out["bands"]["4-7"]
    assert b["single"]["n_field"] > 0
    assert b["newest"]["n_field"] >= b["single"]["n_field"]
    assert b["mean"]["auc_cost"] > b["single"]["auc_cost"] + 0.05  # averaging views beats one noisy view
    gain = b["mean_minus_single"]["cost"]
    assert gain["value"] == pytest.approx(b["mean"]["auc_cost"] - b["single"]["auc_cost"])
    assert 0 < gain["ci95"][0] <= gain["value"] <= gain["ci95"][1]
    assert 0.55 < b["single"]["auc_cost"] < 0.85 and abs(b["newest"]["auc_cost"] - b["single"]["auc_cost"]) < 0.1


def _pose_cells(n, sep, rng, ranges=(5.5, 8.5, 12.0), field=True):
    """FrameCells of one synthetic pose: n cells per range band, field cells `sep` costlier."""
    r = np.repeat(ranges, n)
    cost = rng.normal(0.0, 1.0, r.size) + (sep if field else 0.0)
    fld = np.full(r.size, field)
    return perception.FrameCells(cost, cost, cost, r, fld, np.zeros(r.size, bool), r, r, cost, cost)


def _patched_frames(monkeypatch, world, field, open_):
    """Frames whose cells are the given FrameCells (field poses, then their open-ground twins); calls recorded."""
    cells, calls = field + open_, []

    def frame_cells(f, core, gt, geometric=True, **_):
        calls.append(geometric)
        return cells[f.k]

    monkeypatch.setattr(perception, "frame_cells", frame_cells)
    return {"world": world, "field": [SimpleNamespace(k=k) for k in range(len(field))],
            "open": [SimpleNamespace(k=len(field) + k) for k in range(len(open_))]}, calls


def test_equal_range_aucs_carry_a_pose_bootstrap_interval(site, monkeypatch):
    _, world = site
    rng = np.random.default_rng(1)
    # 10 pose pairs: the field separates strongly everywhere but in the 4-7 m band, which only 3 poses see
    field = [_pose_cells(30, 1.5, rng, (5.5, 8.5, 12.0) if k < 3 else (8.5, 12.0)) for k in range(10)]
    open_ = [_pose_cells(30, 0.0, rng, field=False) for _ in range(10)]
    frames, _ = _patched_frames(monkeypatch, world, field, open_)
    out = perception.measure(frames, n_resamples=300)
    for band in ("4-7", "7-10", "10-15"):
        b = out["bands"][band]
        lo, hi = b["auc_cost_ci95"]
        assert lo <= b["auc_cost"] <= hi, (band, b)
        assert lo > 0.7 and hi <= 1.0  # a 1.5 sd separation: AUC ~0.86
    b = out["bands"]["4-7"]
    assert b["n_field"] == 90
    assert 0 < b["auc_cost_ci95_n_defined"] < 300  # resamples without any of the 3 near poses are left out
    assert "auc_cost_ci95_n_defined" not in out["bands"]["7-10"]
    no_ci = perception.measure(frames, n_resamples=0)["bands"]["7-10"]
    assert "auc_cost_ci95" not in no_ci and no_ci["auc_cost"] == out["bands"]["7-10"]["auc_cost"]
    open_cost = np.concatenate([c.cost for c in open_])  # N(0, 1): the quantiles of a standard normal
    assert out["open_cost_quantiles"]["0.95"] == pytest.approx(np.quantile(open_cost, 0.95))
    assert 1.4 < out["open_cost_quantiles"]["0.95"] < 1.9 and out["open_cost_quantiles"]["0.5"] < 0.3


def test_pose_interval_spans_chance_when_field_and_open_ground_look_alike(site, monkeypatch):
    _, world = site
    rng = np.random.default_rng(2)
    frames, _ = _patched_frames(monkeypatch, world, [_pose_cells(20, 0.0, rng) for _ in range(8)],
                                [_pose_cells(20, 0.0, rng, field=False) for _ in range(8)])
    lo, hi = perception.measure(frames, n_resamples=300)["bands"]["7-10"]["auc_cost_ci95"]
    assert lo < 0.5 < hi


def test_measure_narrows_channels_and_rejects_unknown_ones(site, monkeypatch):
    _, world = site
    rng = np.random.default_rng(3)
    frames, seen = _patched_frames(monkeypatch, world, [_pose_cells(20, 1.0, rng) for _ in range(4)],
                                   [_pose_cells(20, 0.0, rng, field=False) for _ in range(4)])
    full = perception.measure(frames, n_resamples=50)["bands"]["7-10"]
    cost = perception.measure(frames, n_resamples=50, channels=("cost",))["bands"]["7-10"]
    assert {"auc_cost", "auc_geometric", "auc_contrast", "auc_contrast_ci95"} <= set(full)
    assert "auc_geometric" not in cost and "auc_contrast_ci95" not in cost
    assert cost["auc_cost"] == full["auc_cost"] and cost["auc_cost_ci95"] == full["auc_cost_ci95"]
    assert seen == [True] * 8 + [False] * 8  # the geometric costmap is skipped when nobody asks for it
    with pytest.raises(ValueError, match="unknown channels"):
        perception.measure(frames, channels=("cost", "colour"))


def test_one_disparity_per_frame_serves_every_costmap_config(site):
    import dataclasses

    from nerf_nav.planning.stereo_costmap import StereoCostmapConfig

    sc, world = site
    frames = perception.render_frames(sc, world, max_poses=2)
    cfg = StereoCostmapConfig(w_contrast=6.0)
    disp = perception.stereo_disparities(frames, cfg)
    assert len(disp["field"]) == len(frames["field"]) == 2
    for c in (cfg, dataclasses.replace(cfg, contrast_window_cells=3)):
        np.testing.assert_equal(perception.measure(frames, c, n_resamples=20, disparities=disp),
                                perception.measure(frames, c, n_resamples=20))  # NaN equals NaN here
    blind = {**disp, **{k: [np.zeros_like(d) for d in disp[k]] for k in ("field", "open")}}
    assert perception.measure(frames, cfg, n_resamples=0, disparities=blind)["bands"]["4-7"]["n_field"] == 0
    with pytest.raises(ValueError, match="SGBM"):
        perception.measure(frames, dataclasses.replace(cfg, sgbm_block_size=cfg.sgbm_block_size + 2),
                           disparities=disp)

"""The approach protocol of the fusion bench: poses, and the fused map's scoring."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from nerf_nav.eval import perception
from nerf_nav.paths import scenario_path
from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.world import World


@pytest.fixture(scope="module")
def site():
    sc = load_scenario(scenario_path("small_rocks.yaml"))
    return sc, World.from_scenario(sc)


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

    def fake_cells(f, core, gt_):
        x, y, yaw = f.pose
        u, v = np.meshgrid(np.arange(2.5, 15.0, 1.0), np.arange(-6.5, 7.0, 1.0))
        cx, cy = x + u * math.cos(yaw) - v * math.sin(yaw), y + u * math.sin(yaw) + v * math.cos(yaw)
        cx, cy = np.floor(cx.ravel()) + 0.5, np.floor(cy.ravel()) + 0.5
        fld = gt.lookup(gt.rock_field_mask.astype(float), cx, cy, 0.0) > 0.5
        cost = 2.0 + fld + rng.normal(0, 1.5, cx.size)
        return perception.FrameCells(cost, cost, cost / 10, np.hypot(cx - x, cy - y), fld, fld, cx, cy)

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

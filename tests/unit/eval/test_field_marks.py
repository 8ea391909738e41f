"""Stereo's density of lethal marks at a field's edge (eval/perception.mark_shares)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from nerf_nav.eval import perception
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig

LETHAL = StereoCostmapConfig().lethal_cost


def _frames(monkeypatch):
    """A field frame: a 10 x 10 m block of field cells 3-9 m ahead whose 3 x 3 corner is lethal (9 of 100), and
    one lethal field cell 15 m away (out of range), the step ratio x / 10; an open frame of 50 benign cells; a frame of 5 cells."""
    def cells(kind):
        if kind == "field":
            xx, yy = np.meshgrid(np.arange(10) + 0.5, np.arange(10) + 0.5)
            x, y = np.append(xx.ravel(), 15.5), np.append(yy.ravel(), 0.5)
            cost = np.where((x < 3) & (y < 3), LETHAL, 2.0)
            cost[-1] = LETHAL
            fld = np.ones(x.size, bool)
            rng = np.where(x > 15, 15.0, 5.0)
        elif kind == "open":
            x, y = np.arange(50) % 10 + 0.5, np.arange(50) // 10 + 0.5
            cost, fld, rng = np.full(50, 2.0), np.zeros(50, bool), np.full(50, 6.0)
        else:
            x, y = np.arange(5) + 0.5, np.zeros(5) + 0.5
            cost, fld, rng = np.full(5, LETHAL), np.ones(5, bool), np.full(5, 6.0)
        nan = np.full(x.size, np.nan)
        step = x / 10.0 if kind == "field" else nan  # the step ratio rises across the block
        return perception.FrameCells(cost, nan, nan, rng, fld, np.zeros(x.size, bool), x, y, step, nan)

    monkeypatch.setattr(perception, "frame_cells", lambda f, core, gt, disparity=None, geometric=True: cells(f.kind))
    cfg = StereoCostmapConfig(w_contrast=6.0)
    frames = {"world": SimpleNamespace(ground_truth=lambda res: None),
              "field": [SimpleNamespace(kind="field"), SimpleNamespace(kind="few")],
              "open": [SimpleNamespace(kind="open"), SimpleNamespace(kind="open")]}
    disp = {"field": [None] * 2, "open": [None] * 2, "matcher": perception._matcher_key(cfg)}
    return frames, cfg, disp


def test_frame_and_window_shares_of_lethal_marks_within_range(monkeypatch):
    frames, cfg, disp = _frames(monkeypatch)
    s = perception.mark_shares(frames, cfg, disp, radius_m=1.0, min_observed=4)
    # the 15 m mark is out of range: 9 of the 100 cells within 10 m
    assert s["field"]["frame"][0] == pytest.approx(0.09)
    # a 3 x 3 window inside the lethal corner is all marks
    assert s["field"]["window"][0] == pytest.approx(1.0)
    assert s["open"]["frame"] == [0.0, 0.0] and s["open"]["window"] == [0.0, 0.0]
    # the step ratio's 0.9 quantile over the 100 cells within range (0.05 ... 0.95, ten of each); none seen: NaN
    assert s["field"]["step_q90"][0] == pytest.approx(0.86)
    assert all(math.isnan(v) for v in s["open"]["step_q90"])
    # 5 cells: enough for min_observed 4, not for 10
    assert s["field"]["frame"][1] == 1.0
    wide = perception.mark_shares(frames, cfg, disp, radius_m=3.0, min_observed=10)
    assert math.isnan(wide["field"]["frame"][1]) and math.isnan(wide["field"]["window"][1])
    # a 7 x 7 window holds at most the 9 marks of the corner; at the grid corner it holds 16 cells
    assert wide["field"]["window"][0] == pytest.approx(9 / 16)


def test_refuses_disparities_of_another_matcher_and_bad_windows(monkeypatch):
    frames, cfg, disp = _frames(monkeypatch)
    with pytest.raises(ValueError, match="SGBM"):
        perception.mark_shares(frames, cfg, {**disp, "matcher": ()})
    with pytest.raises(ValueError, match="min_observed"):
        perception.mark_shares(frames, cfg, disp, min_observed=0)

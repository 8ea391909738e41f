"""The fused lethal rule's scores (eval/perception.lethal_rule_scores) and the tune-set choice."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from nerf_nav.eval import perception
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig

LETHAL = StereoCostmapConfig().lethal_cost


def _frames(monkeypatch, n_field=4, n_open=2):
    """Frames whose cells mark lethal what the fake rule says: contrast >= contrast_lethal and
    step (stored as `geometric`) >= fused_step_ratio. Per field frame: 2 rocks (contrast 0.3, step 0.9), 2
    passable cells (contrast 0.2, step 0.5), one far rock (12 m); per open frame: 1 passable (0.2, 0.5)."""
    def cells(kind):
        if kind == "field":
            contrast, step = np.array([0.3, 0.3, 0.2, 0.2, 0.3]), np.array([0.9, 0.9, 0.5, 0.5, 0.9])
            rng, rock = np.array([5.0, 6.0, 5.0, 8.0, 12.0]), np.array([True, True, False, False, True])
        else:
            contrast, step, rng, rock = np.array([0.2]), np.array([0.5]), np.array([6.0]), np.array([False])
        return contrast, step, rng, rock

    def frame_cells(f, core, gt, disparity=None, geometric=True):
        contrast, step, rng, rock = cells(f.kind)
        c = core.config
        cost = np.where((contrast >= c.contrast_lethal) & (step >= c.fused_step_ratio) & (c.contrast_lethal > 0),
                        LETHAL, 1.0)
        return perception.FrameCells(cost, np.full(cost.shape, np.nan), contrast, rng, rock.copy(), rock, rng, rng,
                                     step, contrast)

    monkeypatch.setattr(perception, "frame_cells", frame_cells)
    cfg = StereoCostmapConfig(w_contrast=6.0)
    frames = {"world": SimpleNamespace(ground_truth=lambda res: None),
              "field": [SimpleNamespace(kind="field")] * n_field, "open": [SimpleNamespace(kind="open")] * n_open}
    disp = {"field": [None] * n_field, "open": [None] * n_open, "matcher": perception._matcher_key(cfg)}
    return frames, cfg, disp


def test_each_rule_is_scored_against_the_rocks_within_range_and_counts_false_marks_per_frame(monkeypatch):
    frames, cfg, disp = _frames(monkeypatch)
    off, loose, strict = perception.lethal_rule_scores(frames, cfg, disp, [(0.0, 0.3), (0.15, 0.3), (0.25, 0.6)])
    assert off["contrast_lethal"] == 0.0 and math.isnan(off["precision"]) and off["recall"] == 0.0
    assert off["false_marks_per_field_frame"] == 0.0 and off["n_rock_cells"] == 8  # the 12 m rock is out of range
    # loose: both rocks and both passable cells of each field frame, and the open frames' passable cell
    assert loose["precision"] == pytest.approx(0.5) and loose["recall"] == 1.0
    assert loose["false_marks_per_field_frame"] == 2.0 and loose["false_marks_per_open_frame"] == 1.0
    # strict: the rocks only
    assert strict["precision"] == 1.0 and strict["recall"] == 1.0 and strict["false_marks_per_field_frame"] == 0.0
    with pytest.raises(ValueError, match="SGBM"):
        perception.lethal_rule_scores(frames, cfg, {**disp, "matcher": ()}, [(0.15, 0.3)])


def test_the_choice_meets_both_targets_with_the_fewest_false_marks_else_the_best_f1():
    def s(p, r, false):
        return {"precision": p, "recall": r, "false_marks_per_field_frame": false}
    scores = [s(0.9, 0.5, 0.0), s(0.7, 0.7, 3.0), s(0.65, 0.62, 1.0), s(0.61, 0.8, 1.0), s(math.nan, 0.0, 0.0)]
    assert perception.choose_lethal_rule(scores, 0.6, 0.6) is scores[3]  # tie on false marks: the higher recall
    assert perception.choose_lethal_rule(scores[:1] + scores[4:], 0.6, 0.6) is scores[0]  # none meets both: F1


def test_rule_differences_are_paired_over_poses_with_intervals(monkeypatch):
    frames, cfg, disp = _frames(monkeypatch)
    import dataclasses
    loose = perception.lethal_scores(frames, dataclasses.replace(cfg, contrast_lethal=0.15), disp, per_frame=True)
    strict = perception.lethal_scores(frames, dataclasses.replace(cfg, contrast_lethal=0.25, fused_step_ratio=0.6),
                                      disp, per_frame=True)
    assert loose["per_frame"]["marked"] == [4] * 4 and loose["per_frame"]["false_open"] == [1, 1]
    assert {k: loose[k] for k in perception.LETHAL_FIGURES} == {"precision": 0.5, "recall": 1.0,
                                                                 "false_marks_per_field_frame": 2.0,
                                                                 "false_marks_per_open_frame": 1.0}
    diff = perception.lethal_differences(loose, strict, n_resamples=200)
    assert diff["precision"]["value"] == pytest.approx(0.5) and diff["recall"]["value"] == 0.0
    assert diff["false_marks_per_field_frame"]["value"] == -2.0
    # every pose gives the same difference: the interval is that point
    assert diff["false_marks_per_field_frame"]["ci95"] == pytest.approx([-2.0, -2.0])
    same = perception.lethal_differences(loose, loose, n_resamples=200)
    assert all(same[k]["value"] == 0.0 for k in perception.LETHAL_FIGURES)

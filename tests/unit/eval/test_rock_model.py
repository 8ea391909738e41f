"""The rock classifier's fit (eval/rock_model): logistic weights in raw units, the worst-site operating
point, the costmap config it gives, and the shipped defaults against the committed bench result."""
import dataclasses
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from nerf_nav.eval import perception, rock_model
from nerf_nav.eval.rock_model import RockCells, choose_threshold, fit_logistic, precision_recall, rock_config
from nerf_nav.paths import REPO_ROOT
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig, rock_score


def test_fit_recovers_the_logit_of_a_logistic_model_in_the_inputs_units():
    rng = np.random.default_rng(0)
    n = 40000
    X = np.column_stack([rng.uniform(0, 2, n), rng.normal(0.1, 0.05, n), rng.normal(0.1, 0.03, n)])
    bias, w = -3.0, np.array([1.5, 10.0, 20.0])
    y = rng.random(n) < 1.0 / (1.0 + np.exp(-(bias + X @ w)))
    b_fit, w_fit = fit_logistic(X, y, l2=0.0)
    assert b_fit == pytest.approx(bias, abs=0.25)
    assert w_fit == pytest.approx(w, rel=0.15)
    b_reg, w_reg = fit_logistic(X, y, l2=1.0)
    assert np.all(np.abs(w_reg * X.std(axis=0)) < np.abs(w_fit * X.std(axis=0)))  # the penalty shrinks


def test_fit_refuses_bad_data():
    with pytest.raises(ValueError, match="one class"):
        fit_logistic(np.ones((5, 3)), np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        fit_logistic(np.full((2, 3), np.nan), np.array([0, 1]))
    with pytest.raises(ValueError, match="labels"):
        fit_logistic(np.ones((5, 3)), np.zeros(4))


def _site(rng, n, rock_mean):
    """One site's cells: a score per cell, rocks scoring around rock_mean, other cells around 0."""
    rock = rng.random(n) < 0.2
    score = np.where(rock, rng.normal(rock_mean, 1.0, n), rng.normal(0.0, 1.0, n))
    cells = RockCells(np.column_stack([score, np.zeros(n), np.zeros(n), np.zeros(n)]), rock, np.ones(n, bool),
                      np.zeros(n, bool))
    return score, cells


def test_the_operating_point_meets_the_precision_on_every_site_with_the_best_worst_recall():
    rng = np.random.default_rng(1)
    easy, hard = _site(rng, 4000, 3.0), _site(rng, 4000, 2.0)
    op = choose_threshold([easy[0], hard[0]], [easy[1], hard[1]], 0.6)
    assert op["met"]
    p_easy, r_easy = precision_recall(easy[0], easy[1], op["threshold"])
    p_hard, r_hard = precision_recall(hard[0], hard[1], op["threshold"])
    assert min(p_easy, p_hard) >= 0.6 and op["worst_recall"] == pytest.approx(min(r_easy, r_hard))
    # a lower threshold breaks the precision of the harder site; pooled, the easy site would carry it
    lower = op["threshold"] - 0.05
    assert precision_recall(hard[0], hard[1], lower)[0] < 0.6 or precision_recall(easy[0], easy[1], lower)[0] < 0.6
    # a site without rock cells does not constrain the precision
    none_score, none_cells = _site(rng, 500, 0.0)
    none_cells.rock[:] = False
    assert choose_threshold([easy[0], none_score], [easy[1], none_cells], 0.6)["threshold"] == pytest.approx(
        choose_threshold([easy[0]], [easy[1]], 0.6)["threshold"])
    # unreachable precision: the best worst-site precision, flagged
    noise = _site(rng, 2000, 0.0)
    assert not choose_threshold([noise[0]], [noise[1]], 0.99)["met"]
    with pytest.raises(ValueError, match="no site has rock cells"):
        choose_threshold([none_score], [none_cells], 0.6)
    unmarked = RockCells(noise[1].X, noise[1].rock, np.zeros(len(noise[0]), bool), noise[1].fixed)
    with pytest.raises(ValueError, match="no site has rock cells"):
        choose_threshold([noise[0]], [unmarked], 0.6)


def test_rock_config_puts_the_operating_point_at_score_zero():
    base = StereoCostmapConfig(contrast_lethal=0.15)
    base = dataclasses.replace(base, sun_elevation_deg=45.0)  # the sun term's input: 1 / tan(45 deg) = 1
    cfg = rock_config(base, -4.0, np.array([1.0, 5.0, 10.0, -2.0]), 0.5)
    assert cfg.rock_model and cfg.contrast_lethal == 0.0 and cfg.rock_w_sun_shadow == -2.0
    x = np.array([[1.0, 0.2, 0.1, 1.0]])
    raw = -4.0 + x @ np.array([1.0, 5.0, 10.0, -2.0])
    assert rock_score(*x[:, :3].T, cfg) == pytest.approx(raw - 0.5)


def test_rock_cells_keep_the_near_cells_and_what_the_costmap_marks_whatever_the_score(monkeypatch):
    def frame_cells(f, core, gt, disparity=None, geometric=True):
        c = core.config
        assert c.rock_model and c.contrast_lethal == 0.0  # a score that never fires: what is left is fixed
        assert rock_score(5.0, 1.0, 1.0, c) < -1e6
        rng = np.array([5.0, 9.0, 12.0, 6.0])
        sr = np.array([0.5, 0.8, 0.9, np.nan])
        cost = np.array([1.0, 1.0, 1.0, c.lethal_cost])  # the undecided cell is lethal by the step rule
        rock = np.array([False, True, True, False])
        return perception.FrameCells(cost, sr, sr / 2, rng, rock, rock, rng, rng, sr, sr / 3)
    monkeypatch.setattr(rock_model, "frame_cells", frame_cells)
    frames = {"world": SimpleNamespace(ground_truth=lambda res: None), "field": [object()], "open": [object(), object()]}
    cells = rock_model.rock_cells(frames, StereoCostmapConfig(contrast_lethal=0.15, sun_elevation_deg=45.0),
                                  {"field": [None], "open": [None, None]})
    assert cells.X.shape == (9, 4) and cells.field_frame.tolist() == [True] * 3 + [False] * 6
    assert cells.X[1].tolist() == pytest.approx([0.8, 0.4, 0.8 / 3, 1.0])  # the sun: 1 / tan(45 deg)
    assert cells.rock.tolist() == [False, True, False] * 3
    assert cells.decided.tolist() == [True, True, False] * 3 and cells.fixed.tolist() == [False, False, True] * 3
    # the fixed mark counts against the precision whatever the threshold
    score = np.array([1.0, 2.0, np.nan] * 3)
    assert precision_recall(score, cells, 1.5) == (0.5, 1.0)


def test_the_shipped_rock_parameters_are_the_committed_fit():
    """config defaults = docs/results/rock_model.json (scripts/bench_rock_model.py writes it)."""
    result = json.loads((REPO_ROOT / "docs" / "results" / "rock_model.json").read_text())
    cfg = StereoCostmapConfig()
    for name, value in result["parameters"].items():
        assert getattr(cfg, name) == pytest.approx(value, rel=1e-3, abs=1e-4), name
    assert math.isfinite(result["operating_point"]["threshold"])

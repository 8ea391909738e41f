"""What the local costmap showed of the stopping rock (eval/stop_views.py, scripts/eval_stop_views.py)."""
import json
import math

import numpy as np
import pytest

from nerf_nav.eval.stop_views import read_local_frames, rock_views, summarise_views
from nerf_nav.paths import REPO_ROOT
from nerf_nav.planning.grid import Grid2D
from support.scripts import load_script

LETHAL = 10.0


def _grid(cost_at_rock: float, yaw: float = 0.0, neighbour: float | None = None) -> Grid2D:
    """A 10 x 10 m map-frame local costmap at (0, 0) (rotated by yaw), the rock at (5.5, 5.5)."""
    g = Grid2D(np.full((10, 10), 1.0, np.float32), 1.0, 0.0, 0.0, yaw)
    i, j = (int(v) for v in g.cell_index(np.array([5.5, 5.5])))
    data = g.data.copy()
    data[i, j] = cost_at_rock
    if neighbour is not None:
        data[i + 1, j] = neighbour
    return g.with_data(data)


def test_the_views_follow_the_rock_cell_its_neighbourhood_and_range():
    frames = [(0.0, (0.5, 5.5, 0.0), _grid(2.0)),
              (2.0, (2.5, 5.5, 0.0), _grid(LETHAL)),  # seen lethal at 3 m
              (4.0, (2.5, 5.5, 0.5), _grid(np.nan, neighbour=LETHAL)),  # unknown, a lethal neighbour
              (6.0, (2.5, 5.5, 0.9), _grid(3.0))]  # after the turn: below lethal
    rows = rock_views(frames, (5.5, 5.5), LETHAL, last=3)
    assert [r["t"] for r in rows] == [2.0, 4.0, 6.0]
    assert rows[0]["range_m"] == pytest.approx(3.0) and rows[0]["cell_cost"] == LETHAL and rows[0]["lethal"]
    assert math.isnan(rows[1]["cell_cost"]) and rows[1]["neighbourhood_max"] == LETHAL and rows[1]["lethal"]
    assert rows[2]["cell_cost"] == 3.0 and not rows[2]["lethal"]
    s = summarise_views(rows)
    assert s["seen_lethal_before_last"] and s["frames_from_last_lethal_view"] == 1
    assert s["range_at_last_lethal_view_m"] == pytest.approx(3.0) and s["last_frame"] is rows[-1]
    never = summarise_views(rock_views(frames[:1], (5.5, 5.5), LETHAL))
    assert not never["seen_lethal_before_last"] and never["frames_from_last_lethal_view"] is None


def test_a_rock_off_the_grid_is_unseen_and_bad_arguments_are_refused():
    rows = rock_views([(0.0, (0.0, 0.0, 0.0), _grid(LETHAL))], (50.0, 50.0), LETHAL)
    assert math.isnan(rows[0]["cell_cost"]) and math.isnan(rows[0]["neighbourhood_max"]) and not rows[0]["lethal"]
    for kw in ({"last": 0}, {"lethal_cost": float("nan")}):
        with pytest.raises(ValueError):
            rock_views([], (0, 0), **{"lethal_cost": LETHAL, **kw})
    with pytest.raises(ValueError):
        summarise_views([])


def _run_dir(tmp_path, bag, outcome="stuck", message="blocked by rock 0 (protrudes 0.2 m > clearance 0.12 m)"):
    run = tmp_path / "run"
    run.mkdir(exist_ok=True)
    (run / "summary.json").write_text(json.dumps({"bag": str(bag), "scenario": "tiny", "scenario_file": "tiny.yaml",
                                                  "method": "krr_nerf", "seed": None, "outcome": outcome,
                                                  "message": message}))
    return run


def test_the_sample_bag_is_read_frame_by_frame_with_its_poses():
    frames = read_local_frames(REPO_ROOT / "bags" / "sample", LETHAL)
    assert frames and all(np.all(np.isfinite(p)) for _, p, _ in frames)
    assert [t for t, _, _ in frames] == sorted(t for t, _, _ in frames)


def test_the_cli_reports_a_stop_and_lists_other_outcomes(tmp_path):
    sv = load_script("eval_stop_views.py")
    out = tmp_path / "sv.json"
    assert sv.main([str(_run_dir(tmp_path, REPO_ROOT / "bags" / "sample")), "--last", "3", "--out", str(out)]) == 0
    run = json.loads(out.read_text())["runs"][0]
    assert run["rock"] == 0 and len(run["views"]) == 3 and all(v["range_m"] >= 0 for v in run["views"])
    assert run["lethal_memory_frames"] == 0  # the sample bag ran the shipped defaults
    reached = tmp_path / "r"
    reached.mkdir()
    assert sv.main([str(_run_dir(reached, tmp_path / "gone", outcome="reached", message="goal")),
                    "--out", str(out)]) == 0
    assert "views" not in json.loads(out.read_text())["runs"][0]


def test_the_cli_names_a_missing_bag_or_summary_or_a_foreign_rock(tmp_path, capsys):
    sv = load_script("eval_stop_views.py")
    assert sv.main([str(_run_dir(tmp_path, tmp_path / "gone"))]) == 2
    assert "recorded no bag that is still here" in capsys.readouterr().err
    assert sv.main([str(tmp_path / "nothing")]) == 2
    assert "no readable summary.json" in capsys.readouterr().err
    other = tmp_path / "o"
    other.mkdir()
    assert sv.main([str(_run_dir(other, REPO_ROOT / "bags" / "sample", message="blocked by rock 999999 (x)"))]) == 2
    assert "is not a rock of" in capsys.readouterr().err


def test_the_memory_of_a_run_comes_from_the_overrides_its_bag_keeps(tmp_path):
    sv = load_script("eval_stop_views.py")
    assert sv.lethal_memory_frames(tmp_path / "gone") is None
    assert sv.lethal_memory_frames(tmp_path) == 0
    (tmp_path / "nerf_nav_params.yaml").write_text("arc_selector:\n  ros__parameters:\n    lethal_memory_frames: 5\n")
    assert sv.lethal_memory_frames(tmp_path) == 5


def test_result_files_round_every_float_of_the_tree():
    from nerf_nav.eval import rounded

    tree = {"a": 1.23456, "b": [2.34567, {"c": 3.45678, "n": 7, "s": "x"}], "nan": float("nan")}
    out = rounded(tree, 2)
    assert out["a"] == 1.23 and out["b"][0] == 2.35 and out["b"][1] == {"c": 3.46, "n": 7, "s": "x"}
    assert math.isnan(out["nan"]) and tree["a"] == 1.23456  # a copy; NaN stays NaN

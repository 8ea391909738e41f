"""scripts/eval_field_pricing.py on the committed sample bag, and its errors."""
import json

from nerf_nav.paths import REPO_ROOT
from support.scripts import load_script


def _script():
    return load_script("eval_field_pricing.py")


def _run_dir(tmp_path, bag):
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"bag": str(bag), "scenario": "tiny", "scenario_file": "tiny.yaml",
                                                  "method": "krr_nerf", "seed": None, "map_hash": "6e76da9b19980125",
                                                  "outcome": "reached"}))
    return run


def test_the_sample_bag_is_priced_frame_by_frame(tmp_path):
    from nerf_nav.bag.reader import summarize

    out = tmp_path / "fp.json"
    assert _script().main([str(_run_dir(tmp_path, REPO_ROOT / "bags" / "sample")), "--out", str(out)]) == 0
    r = json.loads(out.read_text())
    n_maps = next(t.count for t in summarize(REPO_ROOT / "bags" / "sample").topics if t.name == "/global_costmap")
    run = r["runs"][0]
    assert len(run["frames"]) == n_maps > 0 and run["method"] == "krr_nerf" and run["outcome"] == "reached"
    assert all(0.0 <= f["auc_field_vs_ring"] <= 1.0 for f in run["frames"])
    assert run["field_clusters"] and abs(sum(c["share_of_field"] for c in run["field_clusters"]) - 1.0) < 0.2


def test_a_run_without_its_bag_or_summary_is_a_clear_error(tmp_path, capsys):
    fp = _script()
    assert fp.main([str(_run_dir(tmp_path, tmp_path / "gone"))]) == 2
    assert "recorded no bag that is still here" in capsys.readouterr().err
    assert fp.main([str(tmp_path / "nothing")]) == 2
    assert "no readable summary.json" in capsys.readouterr().err


def test_a_bag_whose_grid_holds_no_field_cell_is_a_clear_error(tmp_path, capsys, monkeypatch):
    fp = _script()
    monkeypatch.setattr(fp, "in_rock_field", lambda field, x, y: x > 1e9)  # every field off the map
    assert fp.main([str(_run_dir(tmp_path, REPO_ROOT / "bags" / "sample")), "--out", str(tmp_path / "o.json")]) == 2
    assert "no cell of the grid lies in a rock field" in capsys.readouterr().err
    assert not (tmp_path / "o.json").exists()

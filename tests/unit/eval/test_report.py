"""Generated README/docs sections equal what scripts/write_results.py writes from the committed results."""
from __future__ import annotations

import json

from nerf_nav.eval.report import render, targets, update_text
from nerf_nav.paths import REPO_ROOT


def test_committed_generated_sections_are_up_to_date():
    files = targets(REPO_ROOT)
    assert any(f.name == "README.md" for f in files), "README.md has no generated result section"
    stale = [str(f.relative_to(REPO_ROOT)) for f in files if update_text(f.read_text(), REPO_ROOT) != f.read_text()]
    assert not stale, f"run scripts/write_results.py: stale generated sections in {stale}"


def test_update_replaces_only_marked_sections(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "hazard_features.json").write_text(json.dumps(
        {"site_a": {"map_hash": "abc", "n_field": 10, "n_ring": 20, "auc": {"rough_win": 0.9123}}}))
    text = "intro 0.5\n<!-- generated:hazard_features -->\nold 0.1\n<!-- /generated:hazard_features -->\ntail\n"
    out = update_text(text, tmp_path)
    assert out.startswith("intro 0.5\n") and out.endswith("<!-- /generated:hazard_features -->\ntail\n")
    assert "| site_a | abc | 10 / 20 | 0.91 |" in out and "old 0.1" not in out
    assert "no result file" in render("perception", tmp_path)  # a missing file is said, not invented


def test_fresh_clone_section_reports_each_run_and_its_failures(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "fresh_clone.json").write_text(json.dumps({
        "commit": "abc1234", "date": "2026-01-01 00:00 UTC", "cpus": 2, "load": "python -c 'while 1: pass'",
        "test_runs": [{"run": 1, "rc": 0, "total_s": 600, "passed": 10, "failed": 0, "errors": 0, "pytest_s": 420.0,
                       "failures": []},
                      {"run": 2, "rc": 1, "total_s": 660, "passed": 9, "failed": 1, "errors": 0, "pytest_s": 480.0,
                       "failures": ["tests/a.py::test_b"]}],
        "demo": {"rc": 0, "total_s": 1200, "outcome": "reached", "true_cost": 223.4, "collisions": 7,
                 "distance_m": 438.2, "time_s": 230.0, "wall_s": 22.0, "map_hash": "69a07065"}}))
    out = render("fresh_clone", tmp_path)
    assert "Fresh clones of abc1234" in out and "while 1: pass" in out
    assert "| `scripts/test.sh` | 1 | 10 passed, 0 failed, 0 errors | 10.0 min | 7.0 min |" in out
    assert "1 failed, 0 errors (`tests/a.py::test_b`)" in out  # a failure is named, not hidden
    assert "reached: true cost 223, 7 collisions, 438 m" in out
    assert "(killed at the time limit)" not in out


def test_verify_script_reads_pytest_summaries():
    import importlib.util

    spec = importlib.util.spec_from_file_location("verify", REPO_ROOT / "scripts" / "verify_fresh_clone.py")
    verify = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(verify)
    text = "x\nFAILED tests/a.py::test_b - boom\n==== 1 failed, 323 passed, 2 skipped in 350.10s (0:05:50) ====\n"
    assert verify.pytest_counts(text) == {"passed": 323, "failed": 1, "errors": 0, "skipped": 2, "pytest_s": 350.1}
    assert verify.failed_tests(text) == ["tests/a.py::test_b"]
    assert verify.pytest_counts("no summary")["passed"] == 0


def test_experiment_targets_compare_krr_nerf_with_none_and_the_oracle_per_paired_seed(tmp_path):
    import csv

    out = tmp_path / "docs" / "results" / "experiment"
    out.mkdir(parents=True)
    cols = ["scenario", "method", "seed", "reached", "stuck", "true_cost", "collisions", "field_collisions",
            "distance_m", "wall_s"]
    rows = [("site", "none", 0, 1, 0, 200.0, 10, 8, 100.0, 30.0), ("site", "none", 1, 1, 0, 200.0, 10, 8, 100.0, 40.0),
            ("site", "krr_nerf", 0, 1, 0, 100.0, 0, 0, 120.0, 50.0),
            ("site", "krr_nerf", 1, 0, 1, 60.0, 3, 1, 100.0, 60.0),
            ("site", "oracle", 0, 1, 0, 40.0, 0, 0, 100.0, 20.0), ("site", "oracle", 1, 1, 0, 60.0, 2, 0, 100.0, 20.0),
            ("site", "krr_nerf", 2, 1, 0, 1.0, 0, 0, 1.0, 1.0)]  # seed 2 has no baseline: not paired, left out
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        w.writerows(rows)
    text = render("experiment_targets", tmp_path)
    # mean cost 80 vs 200: -60 %; distance 110 vs 100: +10 %; median collisions 1.5 -> "2", in fields 0.5 -> "0"
    # (round half to even); the oracle's 1 / 0; cost ratio over seed 0, the one both reached: 100 / 40
    assert "| site | 2 | 1 / 2 | -60 % | +10 % | 2 / 0; 1 / 0 | 2.50 (1) |" in text, text


def test_throughput_section_lists_each_sweeps_timing(tmp_path):
    assert "no result file" in render("throughput", tmp_path)
    d = tmp_path / "docs" / "results" / "experiment_quick"
    d.mkdir(parents=True)
    (d / "timing.json").write_text(json.dumps({
        "runs_done": 12, "slots": 2, "run_task_s_mean": 33.84, "runs_per_core_hour": 106.4,
        "sweep_runs_per_core_hour": 61.6, "spec": "quick", "maps_s": 212.6, "machine": "cpu, 2 cores",
        "load_avg_1min": [1.25, 3.5]}))
    out = render("throughput", tmp_path)
    assert "| `docs/results/experiment_quick/` | quick | 12 | 2 | 33.84 | 106.4 | 61.6 | 213 | cpu, 2 cores | 1.2 -> 3.5 |" \
        in out

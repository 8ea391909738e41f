"""Generated README/docs sections equal what scripts/write_results.py writes from the committed results."""
from __future__ import annotations

import json
import math

import pytest

from nerf_nav.eval.report import render, targets, update_text
from nerf_nav.paths import REPO_ROOT


def test_committed_generated_sections_are_up_to_date():
    files = targets(REPO_ROOT)
    assert any(f.name == "README.md" for f in files), "README.md has no generated result section"
    stale = [str(f.relative_to(REPO_ROOT)) for f in files if update_text(f.read_text(), REPO_ROOT) != f.read_text()]
    assert not stale, f"run scripts/write_results.py: stale generated sections in {stale}"


def test_every_opening_marker_in_the_docs_is_a_rendered_section():
    import re

    from nerf_nav.eval.report import MARK, SECTIONS

    for f in targets(REPO_ROOT):
        text = f.read_text()
        opened = re.findall(r"<!-- generated:(\S+) -->", text)
        matched = [m.group("name") for m in MARK.finditer(text)]
        assert opened == matched, f"{f.name}: markers the generator does not match: {sorted(set(opened) - set(matched))}"
        assert set(matched) <= set(SECTIONS), f"{f.name}: unknown sections {sorted(set(matched) - set(SECTIONS))}"


def test_a_section_name_with_digits_is_rendered(tmp_path):
    text = "<!-- generated:field_price_map0 -->\n<!-- /generated:field_price_map0 -->\n"
    out = update_text(text, tmp_path)
    assert "no result file `docs/results/experiment_field_price_map0/table.md`" in out, out


def test_update_replaces_only_marked_sections(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "hazard_features.json").write_text(json.dumps(
        {"site_a": {"map_hash": "abc", "n_field": 10, "n_ring": 20, "auc": {"rough_win": 0.9123}}}))
    text = "intro 0.5\n<!-- generated:hazard_features -->\nold 0.1\n<!-- /generated:hazard_features -->\ntail\n"
    out = update_text(text, tmp_path)
    assert out.startswith("intro 0.5\n") and out.endswith("<!-- /generated:hazard_features -->\ntail\n")
    assert "| site_a | abc | 10 / 20 | 0.91 |" in out and "old 0.1" not in out
    assert "no result file" in render("perception", tmp_path)  # a missing file is said, not invented
    assert "every other cell" not in out  # an older file without the map-wide AUCs: the ring table only


def test_hazard_features_section_adds_the_map_wide_table_when_the_file_has_it(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "hazard_features.json").write_text(json.dumps(
        {"site_a": {"map_hash": "abc", "n_field": 10, "n_ring": 20, "n_other": 90,
                    "auc": {"mean_colour (paper)": 0.55, "rough_win": 0.86},
                    "auc_all": {"mean_colour (paper)": 0.5, "rough_win": 0.981}, "median_ratio": {"rough_win": 31.85}}}))
    out = render("hazard_features", tmp_path)
    assert "| site_a | abc | 10 / 20 | 0.55 | 0.86 |" in out, out
    assert "| site | map | field / other cells | AUC mean_colour (paper) | AUC rough_win | median ratio rough_win |" in out
    assert "| site_a | abc | 10 / 90 | 0.50 | 0.98 | 31.9 |" in out, out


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
    from support.scripts import load_script

    verify = load_script("verify_fresh_clone.py", "verify")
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

    def targets_of(rs):
        with open(out / "runs.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols)
            w.writerows(rs)
        return render("experiment_targets", tmp_path)

    text = targets_of(rows)
    # mean cost 80 vs 200: -60 %; distance 110 vs 100: +10 %; median collisions 1.5 -> "2", in fields 0.5 -> "0"
    # (round half to even); the oracle's 1 / 0 and its own cost 50 vs 200 (-75 %) at distance 100 vs 100 (+0 %);
    # cost ratio over seed 0, the one both reached: 100 / 40
    assert "| site | 2 | 1 / 2 | -60 %; -75 % | +10 %; +0 % | 2 / 0; 1 / 0 | 2.500 (1) |" in text, text
    # the oracle on seed 1 only, none's costs differing per seed: its figures pair with none's seed 1 (cost 300,
    # distance 150) and say on how many paired runs they rest
    uneven = [("site", "none", 0, 1, 0, 200.0, 10, 8, 100.0, 30.0), ("site", "none", 1, 1, 0, 300.0, 10, 8, 150.0, 40.0),
              ("site", "krr_nerf", 0, 1, 0, 100.0, 0, 0, 120.0, 50.0), ("site", "krr_nerf", 1, 1, 0, 150.0, 0, 0, 180.0, 60.0),
              ("site", "oracle", 1, 1, 0, 60.0, 0, 0, 120.0, 20.0)]
    text = targets_of(uneven)
    assert "| site | 2 | 2 / 2 | -50 %; -80 % (1) | +20 %; -20 % (1) |" in text, text
    text = targets_of([r for r in rows if r[1] != "oracle"])  # no oracle runs: said, not invented
    assert "| site | 2 | 1 / 2 | -60 %; n/a | +10 %; n/a | 2 / 0; n/a | n/a |" in text, text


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
    assert "pieces" not in out, out
    full = tmp_path / "docs" / "results" / "experiment_full"
    full.mkdir()
    piece = {"runs_done": 125, "slots": 2, "run_task_s_mean": 71.3, "runs_per_core_hour": 50.5,
             "sweep_runs_per_core_hour": 50.4, "maps_s": 0, "machine": "AMD EPYC, 2 cores", "sweep_s": 4500.0,
             "load_avg_1min": [0.8, 4.8]}
    (full / "timing.json").write_text(json.dumps({
        **piece, "spec": "full", "pieces": [{**piece, "scope": "a maps 0; 5 methods; 25 seeds"},
                                            {**piece, "scope": "b maps 0; 5 methods; 25 seeds", "maps_s": 600.0}],
        "pieces_sweep_s": 9000.0, "pieces_runs_done": 250}))
    out = render("throughput", tmp_path)
    assert ("| `docs/results/experiment_full/`, piece 1 of 2 (a maps 0; 5 methods; 25 seeds) | full | 125 | 2 | 71.3 | "
            "50.5 | 50.4 | 0 | AMD EPYC, 2 cores | 0.8 -> 4.8 |") in out, out
    assert "piece 2 of 2 (b maps 0; 5 methods; 25 seeds) | full | 125 | 2 | 71.3 | 50.5 | 50.4 | 600 |" in out, out
    assert "_`docs/results/experiment_full/` ran in 2 pieces: 250 runs in 2.50 h of sweep wall time in all._" in out


def _perception_site(set_name, auc_4_7, auc_7_10, rock_cells, fused=(0.0, math.nan)):
    band = lambda auc: {"n_field": 10, "n_open": 20, "auc_cost": auc, "auc_geometric": 0.5,  # noqa: E731
                        "auc_contrast": 0.6}
    return {"set": set_name, "sun_azimuth_deg": 120.0, "sun_elevation_deg": 12.0,
            "bands": {"4-7": band(auc_4_7), "7-10": band(auc_7_10), "10-15": band(0.99)},
            "lethal_precision_10m": 0.3, "lethal_recall_10m": 0.1, "n_rock_cells_10m": rock_cells,
            "fused_lethal_precision_10m": fused[0], "fused_lethal_recall_10m": fused[1]}


def test_perception_targets_count_the_sites_per_band_from_unrounded_aucs(tmp_path):
    assert "no result file" in render("perception_targets", tmp_path)
    (tmp_path / "docs" / "results").mkdir(parents=True)
    sites = {"a": _perception_site("tune", 0.86, 0.70, 40, (0.7, 0.8)),
             "b": _perception_site("report", 0.7955, 0.81, 30, (0.3, 0.4)),  # shown as 0.80, still a miss
             "c": _perception_site("report", 0.52, 0.60, 0)}
    (tmp_path / "docs" / "results" / "perception.json").write_text(json.dumps({"sites": sites}))
    out = render("perception_targets", tmp_path)
    assert "| 4-7 m | 1 of 3: a (tune) 0.860 | b (report) 0.795, c (report) 0.520 |" in out, out
    assert "| 7-10 m | 1 of 3: b (report) 0.810 | a (tune) 0.700, c (report) 0.600 |" in out, out
    assert "10-15" not in out  # outside the 4-10 m target band
    assert "| geometric | 0 of 2 | a (0.30 / 0.10), b (0.30 / 0.10) |" in out, out
    assert "| contrast + step fusion | 1 of 2: a (0.70 / 0.80) | b (0.30 / 0.40) |" in out, out  # c: no rock cells


def test_perception_sections_show_the_pose_intervals_and_count_the_clear_verdicts(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    a = _perception_site("tune", 0.86, 0.70, 40, (0.7, 0.8))
    b = _perception_site("report", 0.7955, 0.81, 30, (0.3, 0.4))
    a["bands"]["4-7"]["auc_cost_ci95"] = [0.81, 0.9]  # clearly above
    a["bands"]["7-10"]["auc_cost_ci95"] = [0.6, 0.79]  # clearly below
    b["bands"]["4-7"]["auc_cost_ci95"] = [0.7, 0.88]  # open
    for s, value in ((a, 0.93), (b, 0.79)):  # the pooled contrast: 4-7 m only, b without an interval
        s["bands"]["4-7"].update(auc_cost_pool3=value, auc_cost_pool3_ci95=[0.85, 0.97] if s is a else None)
    (tmp_path / "docs" / "results" / "perception.json").write_text(json.dumps(
        {"poses_per_site": 16, "bootstrap_resamples": 500, "pooled_windows": [3], "sites": {"a": a, "b": b}}))
    table = render("perception", tmp_path)
    assert "16 field-edge poses per site" in table and "(500 resamples)" in table
    assert "| AUC contrast only | AUC local cost, contrast pooled 3 x 3 |" in table, table
    assert "| a | tune | 120 / 12 | 4-7 | 10 / 20 | 0.86 [0.81, 0.90] | 0.50 | 0.60 | 0.93 [0.85, 0.97] |" in table, table
    out = render("perception_targets", tmp_path)
    assert "| AUC local cost, field vs open ground, >= 0.80 | 4-7 m | 1 of 2: a (tune) 0.860 [0.81, 0.90] | b (report) 0.795 [0.70, 0.88] |" in out, out
    assert "| AUC local cost, field vs open ground, >= 0.80 | 7-10 m | 1 of 2: b (report) 0.810 | a (tune) 0.700 [0.60, 0.79] |" in out, out
    assert ("| AUC local cost, contrast pooled 3 x 3, field vs open ground, >= 0.80 | 4-7 m | 1 of 2: "
            "a (tune) 0.930 [0.85, 0.97] | b (report) 0.790 |") in out, out
    assert "_AUC local cost: of the 3 site-bands" in out, out
    assert "above 0.80 on 1, wholly below it on 1, and includes it on 1._" in out, out
    assert "_AUC local cost, contrast pooled 3 x 3: of the 1 site-bands" in out, out


def test_perception_open_cost_section_sets_the_pooled_quantiles_beside_the_own_contrast_ones(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    a = _perception_site("tune", 0.86, 0.70, 40)
    path = tmp_path / "docs" / "results" / "perception.json"
    path.write_text(json.dumps({"pooled_windows": [3], "sites": {"a": a}}))
    assert "predates" in render("perception_open_cost", tmp_path)
    a["open_cost_quantiles"] = {"0.5": 1.4, "0.95": 3.771, "0.975": 4.5}
    a["open_cost_quantiles_pool3"] = {"0.5": 1.5, "0.95": 3.254, "0.975": 3.8}
    path.write_text(json.dumps({"pooled_windows": [3], "sites": {"a": a}}))
    out = render("perception_open_cost", tmp_path)
    assert "| site | set | q0.5, own contrast | q0.95, own contrast | q0.975, own contrast | q0.5, pooled 3 x 3 |" in out
    assert "| a | tune | 1.40 | 3.77 | 4.50 | 1.50 | 3.25 | 3.80 |" in out, out


def test_perception_fusion_section_tabulates_each_band_and_counts_sites(tmp_path):
    assert "no result file" in render("perception_fusion", tmp_path)

    def approach(cost, contrast):
        return {"auc_cost": cost, "auc_contrast": contrast, "n_field": 12, "n_open": 34}

    def band(single, mean, ci):
        return {"single": approach(single, 0.61), "newest": approach(0.5, 0.62), "mean": approach(mean, 0.71),
                "mean_minus_single": {"cost": {"value": mean - single, "ci95": ci},
                                      "contrast": {"value": 0.1, "ci95": [0.0, 0.2]}}}

    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "perception_fusion.json").write_text(json.dumps({
        "sequences_per_site": 6, "max_count": 8,
        "sites": {"a": {"set": "tune", "sun_azimuth_deg": 120.0, "sun_elevation_deg": 12.0, "n_sequences": 6,
                        "bands": {"4-7": band(0.70, 0.85, [0.05, 0.25]), "7-10": band(0.70, 0.65, [-0.1, -0.01])}},
                  "b": {"set": "report", "sun_azimuth_deg": 160.0, "sun_elevation_deg": 9.0, "n_sequences": 5,
                        "bands": {"4-7": band(0.70, 0.7999, [-0.02, 0.2]), "7-10": band(0.6, 0.7, [0.01, 0.2])}}}}))
    out = render("perception_fusion", tmp_path)
    assert "6 approach sequences per site, `max_count` 8" in out
    assert "| a | tune | 4-7 | 6 | 12 / 34 | 0.70 / 0.50 / 0.85 | 0.61 / 0.71 | +0.150 [+0.050, +0.250] |" in out, out
    assert "| a | tune | 7-10 | 6 | 12 / 34 | 0.70 / 0.50 / 0.65 | 0.61 / 0.71 | -0.050 [-0.100, -0.010] |" in out, out
    assert ("* 4-7 m: mean-fused cost AUC >= 0.80 (unrounded) on 1 of 2 sites; the gain's 95 % interval excludes 0 "
            "on 1 of 2 (1 above 0, 0 below).") in out, out
    assert ("* 7-10 m: mean-fused cost AUC >= 0.80 (unrounded) on 0 of 2 sites; the gain's 95 % interval excludes 0 "
            "on 2 of 2 (1 above 0, 1 below).") in out, out


def _write_runs_csv(path, rows):
    import csv

    path.parent.mkdir(parents=True, exist_ok=True)
    cols = ["scenario", "method", "seed", "map_seed", "outcome", "reached", "stuck", "true_cost", "distance_m"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        w.writerows(rows)


@pytest.mark.parametrize("section, pilot_dir, label", [
    ("fusion_pilot_vs_perception", "experiment_fusion_pilot", "(fusion)"),
    ("pooled_pilot_vs_perception", "experiment_pooled_pilot", "(pooled contrast)"),
    ("prior_pilot_vs_perception", "experiment_pooled_prior_pilot", "(pooled, prior q0.975)"),
    ("blocked_pilot_vs_perception", "experiment_blocked_pilot", "(no-progress block)"),
    ("stall_pilot_vs_perception", "experiment_stall_pilot", "(stall-lethal)"),
    ("lethal_rule_pilot_vs_perception", "experiment_lethal_rule_pilot", "(lethal rule 0.5)"),
    ("field_evidence_pilot_vs_perception", "experiment_field_evidence_pilot", "(field evidence)"),
    ("field_evidence_heldout_vs_perception", "experiment_field_evidence_heldout", "(field evidence)"),
    ("rock_model_pilot_vs_perception", "experiment_rock_model_pilot", "(rock classifier)"),
    ("rock_model_heldout_vs_perception", "experiment_rock_model_heldout", "(rock classifier)"),
    ("nerf_risk_pilot_vs_perception", "experiment_nerf_risk_pilot", "(NeRF risk)"),
    ("lethal_memory_pilot_vs_perception", "experiment_lethal_memory_pilot", "(lethal memory)")])
def test_pilot_vs_perception_pairs_each_method_by_site_map_and_seed(tmp_path, section, pilot_dir, label):
    assert "no result file" in render(section, tmp_path)
    results = tmp_path / "docs" / "results"
    perception = [("site", "krr_nerf", s, m, "reached", 1, 0, 100.0 + s, 500.0) for m in (0, 1) for s in range(3)]
    perception += [("site", "none", s, 0, "stuck", 0, 1, 50.0, 200.0) for s in range(3)]
    _write_runs_csv(results / "experiment_perception" / "runs.csv", perception)
    assert f"no result file `docs/results/{pilot_dir}/runs.csv`" in render(section, tmp_path)
    # the pilot: map 1 only, and one seed the perception spec did not run (not paired)
    pilot = [("site", "krr_nerf", s, 1, "reached", 1, 0, 90.0 + s, 480.0) for s in range(4)]
    _write_runs_csv(results / pilot_dir / "runs.csv", pilot)
    out = render(section, tmp_path)
    assert f"| site | krr_nerf {label} | krr_nerf | 3 | 3 / 3 | 1 | -10.00" in out, out
    assert f"none {label}" not in out  # a method the pilot did not run is not compared


_POOLED_BASE = ("experiment_pooled_pilot", [("site", "krr_nerf", s, 1, "timeout" if s < 2 else "reached", int(s >= 2),
                                              0, 150.0, 540.0) for s in range(5)])
_FULL_BASE = ("experiment_full", [("site", m, s, 1, "rejected_goal" if s == 1 else "reached", int(s != 1), 0, 120.0,
                                   560.0) for m in ("krr_nerf", "krr_position") for s in range(5)])


@pytest.mark.parametrize("section, base, pilot_dir, label, counts", [
    ("backup_pilot_vs_pooled", _POOLED_BASE, "experiment_pooled_backup_pilot", "(pooled + back-up)", "5 / 3"),
    ("prior_pilot_vs_pooled", _POOLED_BASE, "experiment_pooled_prior_pilot", "(pooled, prior q0.975)", "5 / 3"),
    ("clear_pilot_vs_full", _FULL_BASE, "experiment_clear_pilot", "(clear around)", "5 / 4"),
    ("clear_heldout_vs_full", _FULL_BASE, "experiment_clear_heldout", "(clear around)", "5 / 4"),
    ("full_recheck_vs_full", _FULL_BASE, "experiment_full_recheck", "(recheck)", "5 / 4"),
    ("perception_heldout_vs_full", _FULL_BASE, "experiment_perception_heldout", "(perception)", "5 / 4"),
    ("nerf_risk_heldout_vs_perception_heldout", ("experiment_perception_heldout", _FULL_BASE[1]),
     "experiment_nerf_risk_heldout", "(NeRF risk)", "5 / 4"),
    ("rock_model_sun_medium_vs_rock_model_medium", ("experiment_rock_model_medium", _FULL_BASE[1]),
     "experiment_rock_model_sun_medium", "(sun fit)", "5 / 4"),
    ("rock_model_sun_medium_vs_base", ("experiment_rock_model_medium_base", _FULL_BASE[1]),
     "experiment_rock_model_sun_medium", "(rock classifier, sun fit)", "5 / 4"),
    ("lethal_memory_heldout_vs_perception_heldout", ("experiment_perception_heldout", _FULL_BASE[1]),
     "experiment_lethal_memory_heldout", "(lethal memory)", "5 / 4"),
    ("nerf_risk_heldout_vs_window", ("experiment_field_evidence_map0", _FULL_BASE[1]),
     "experiment_nerf_risk_heldout", "(NeRF risk)", "5 / 4"),
    ("field_evidence_map0_vs_perception_heldout", ("experiment_perception_heldout", _FULL_BASE[1]),
     "experiment_field_evidence_map0", "(field evidence)", "5 / 4"),
    ("field_price_map0_vs_nerf_risk", ("experiment_nerf_risk_heldout", _FULL_BASE[1]),
     "experiment_field_price_map0", "(NeRF risk at 9)", "5 / 4"),
    ("field_price_map0_vs_perception_heldout", ("experiment_perception_heldout", _FULL_BASE[1]),
     "experiment_field_price_map0", "(NeRF risk at 9)", "5 / 4"),
    ("field_price_map0_vs_window", ("experiment_field_price_window_map0", _FULL_BASE[1]),
     "experiment_field_price_map0", "(NeRF risk at 9)", "5 / 4"),
    ("field_price_window_map0_vs_field_evidence_map0", ("experiment_field_evidence_map0", _FULL_BASE[1]),
     "experiment_field_price_window_map0", "(window at 9)", "5 / 4"),
    ("field_price_window_map0_vs_perception_heldout", ("experiment_perception_heldout", _FULL_BASE[1]),
     "experiment_field_price_window_map0", "(window at 9)", "5 / 4"),
    ("cluster_support_map0_vs_perception_heldout", ("experiment_perception_heldout", _FULL_BASE[1]),
     "experiment_cluster_support_map0", "(cluster support 200)", "5 / 4")])
def test_runs_read_against_the_spec_they_extend_pair_by_site_map_method_and_seed(tmp_path, section, base, pilot_dir,
                                                                                 label, counts):
    results = tmp_path / "docs" / "results"
    _write_runs_csv(results / base[0] / "runs.csv", base[1])
    assert f"no result file `docs/results/{pilot_dir}/runs.csv`" in render(section, tmp_path)
    pilot = [("site", "krr_nerf", s, 1, "reached", 1, 0, 100.0, 520.0) for s in range(5)]
    _write_runs_csv(results / pilot_dir / "runs.csv", pilot)
    out = render(section, tmp_path)
    assert f"| site | krr_nerf {label} | krr_nerf | 5 | {counts} |" in out, out
    assert f"krr_position {label}" not in out  # a method the pilot did not run is not compared


def _perception_spec(tmp_path, section: str, body: str):
    """A perception spec with `body` (methods, seeds, maps, sites) under tmp_path, after checking that
    `section` says the spec is missing; returns the spec's runs directory."""
    spec_rel = "ros_ws/src/nerf_nav/config/experiments/perception.yaml"
    assert "no result file" in render(section, tmp_path)
    (tmp_path / spec_rel).parent.mkdir(parents=True)
    (tmp_path / spec_rel).write_text("name: perception\nout: docs/results/experiment_perception\n" + body)
    return tmp_path / "docs" / "results" / "experiment_perception" / "runs"


def test_perception_progress_lists_seeds_with_terminal_summaries_against_the_plan(tmp_path):
    runs = _perception_spec(tmp_path, "experiment_perception_progress",
                            "methods: [none, krr_nerf]\nseeds: 4\nmaps: {seeds: [0, 1]}\nsites:\n  tune: [medium_rocks]\n"
                            "  report:\n    - {generate: 101, rocks: small}\n")

    def summary(name, **fields):
        (runs / name).mkdir(parents=True)
        (runs / name / "summary.json").write_text(json.dumps(fields))

    for seed in (0, 1, 3):
        summary(f"medium_rocks_m0_krr_nerf_s{seed}", scenario="medium_rocks", map_seed=0, method="krr_nerf",
                seed=seed, outcome="reached", map_hash="aaaa", task_wall_s=1800.0,
                map_build={"cpu": "AMD EPYC (2 cores, torch threads 1)"})
    summary("medium_rocks_m0_none_s0", scenario="medium_rocks", map_seed=0, method="none", seed=0, outcome="stuck")
    summary("medium_rocks_m0_none_s1", scenario="medium_rocks", map_seed=0, method="none", seed=1, outcome="failed")
    summary("medium_rocks_m0_none_s9", scenario="medium_rocks", map_seed=0, method="none", seed=9,
            outcome="reached")  # not in the plan: not counted
    summary("generated_101_small_m1_none_s2", scenario="generated_101_small", map_seed=1, method="none", seed=2,
            outcome="timeout", task_wall_s=3600.0)
    (runs / "medium_rocks_m1_none_s0").mkdir()
    (runs / "medium_rocks_m1_none_s0" / "summary.json").write_text('{"scenario": "medi')  # half-written
    out = render("experiment_perception_progress", tmp_path)
    assert "| site | set | map | none | krr_nerf | runs done / planned | run tasks [core-h] | map builds |" in out, out
    assert "| medium_rocks | tune | 0 | 0 | 0-1, 3 | 4 / 8 | 1.50 | aaaa (AMD EPYC), hash n/a (CPU n/a) |" in out, out
    assert "| medium_rocks | tune | 1 | - | - | 0 / 8 | 0.00 | - |" in out, out
    assert "| generated_101_small | report | 0 | - | - | 0 / 8 | 0.00 | - |" in out, out
    assert "| generated_101_small | report | 1 | 2 | - | 1 / 8 | 1.00 | hash n/a (CPU n/a) |" in out, out
    # medium_rocks: 3 timed runs at 0.5 core-h each, 12 to do -> 6; generated_101_small: 1 run at 1.0 core-h,
    # 15 to do -> 15 (at the pooled 2.5 / 4 both would come to 16.9)
    assert ("In all 5 of 32 planned runs are done. Their run tasks took 2.50 core-hours (4 with a task time), "
            "so the other 27 runs need about 21.0 more at each site's own rate so far (the overall rate at a site "
            "without one), plus their map builds.") in out, out
    assert render("experiment_perception_progress", tmp_path) == out  # deterministic


def test_perception_stalls_sets_the_timed_out_runs_longest_spells_beside_the_reached_runs(tmp_path):
    runs = _perception_spec(tmp_path, "perception_stalls",
                            "methods: [krr_nerf]\nseeds: 3\nmaps: {seeds: [0]}\nsites:\n  tune: [medium_rocks]\n"
                            "  report: []\n")
    t = [2.0 * k for k in range(100)]
    driving = [[ti, 1.5 * ti, 0.0] for ti in t]
    dithering = [[ti, min(ti, 20.0) * 1.5 + (k % 2), 0.0] for k, ti in enumerate(t)]  # put from t = 20 s on
    for seed, outcome, traj in ((0, "reached", driving), (1, "timeout", dithering), (2, "stuck", dithering),
                                (3, "failed", dithering), (4, "rejected_goal", driving)):
        (runs / f"r{seed}").mkdir(parents=True)
        (runs / f"r{seed}" / "summary.json").write_text(json.dumps(
            {"scenario": "medium_rocks", "method": "krr_nerf", "seed": seed, "outcome": outcome, "trajectory": traj}))
    out = render("perception_stalls", tmp_path)
    assert "| medium_rocks | krr_nerf | 4 | 1 / 1 / 1 / 1 | 2 / 178 / 178 | 0 / 1 / 1 |" in out, out  # failed: left out


def test_perception_heldout_stalls_read_that_specs_runs(tmp_path):
    spec_rel = "ros_ws/src/nerf_nav/config/experiments/perception_heldout.yaml"
    assert f"no result file `{spec_rel}`" in render("perception_heldout_stalls", tmp_path)
    (tmp_path / spec_rel).parent.mkdir(parents=True)
    (tmp_path / spec_rel).write_text("name: perception_heldout\nout: docs/results/experiment_perception_heldout\n"
                                     "methods: [krr_nerf]\nseeds: 2\nmaps: {seeds: [0]}\nsites:\n  tune: []\n"
                                     "  report: [medium_rocks]\n")
    runs = tmp_path / "docs" / "results" / "experiment_perception_heldout" / "runs"
    t = [2.0 * k for k in range(100)]
    for seed, outcome, traj in ((0, "reached", [[ti, 1.5 * ti, 0.0] for ti in t]),
                                (1, "stuck", [[ti, min(ti, 20.0) * 1.5, 0.0] for ti in t])):
        (runs / f"r{seed}").mkdir(parents=True)
        (runs / f"r{seed}" / "summary.json").write_text(json.dumps(
            {"scenario": "medium_rocks", "method": "krr_nerf", "seed": seed, "outcome": outcome, "trajectory": traj}))
    # the perception spec's own section does not see these runs
    assert "no result file" in render("perception_stalls", tmp_path)
    out = render("perception_heldout_stalls", tmp_path)
    assert "| medium_rocks | krr_nerf | 2 | 1 / 0 / 1 / 0 | 2 / - / 178 | 0 / 0 / 1 |" in out, out


def test_blocked_pilot_outcomes_pair_the_runs_and_count_the_rescued_and_the_lost(tmp_path):
    assert "no result file" in render("blocked_pilot_outcomes", tmp_path)
    results = tmp_path / "docs" / "results"
    t = [2.0 * k for k in range(100)]
    driving = [[ti, 1.5 * ti, 0.0] for ti in t]
    dithering = [[ti, 30.0 + ti % 4 / 2, 0.0] for ti in t]  # 100 s within 5 m: the check fires twice

    def summary(spec_dir, seed, reached, traj, outcome=None, map_hash="aaaa"):
        d = results / spec_dir / "runs" / f"site_m0_krr_nerf_s{seed}"
        d.mkdir(parents=True)
        d.joinpath("summary.json").write_text(json.dumps(
            {"scenario": "site", "map_seed": 0, "map_hash": map_hash, "method": "krr_nerf", "seed": seed,
             "reached": reached, "outcome": outcome or ("reached" if reached else "timeout"), "trajectory": traj}))

    for seed, (base, pilot) in enumerate([(True, True), (False, True), (True, False), (False, False)]):
        summary("experiment_perception", seed, base, driving if base else dithering)
        summary("experiment_blocked_pilot", seed, pilot, dithering)
    summary("experiment_blocked_pilot", 7, True, driving)  # no perception run: not paired
    summary("experiment_perception", 8, True, driving)
    summary("experiment_blocked_pilot", 8, False, driving, outcome="failed")  # not terminal: not paired
    summary("experiment_perception", 9, True, driving)
    summary("experiment_blocked_pilot", 9, False, dithering, map_hash="bbbb")  # another map build: not paired
    out = render("blocked_pilot_outcomes", tmp_path)
    assert "| krr_nerf | 4 | 4 | 2 | 1 | 1 | 1 | 1 |" in out, out
    # the summaries are parsed once per content: a rewritten summary is read again
    lost = results / "experiment_blocked_pilot" / "runs" / "site_m0_krr_nerf_s2" / "summary.json"
    lost.write_text(lost.read_text().replace('"reached": false', '"reached": true').replace('"timeout"', '"reached"'))
    assert "| krr_nerf | 4 | 4 | 2 | 2 | 1 | 0 | 1 |" in render("blocked_pilot_outcomes", tmp_path)


def test_lethal_rule_section_sets_the_profile_and_the_tune_choice_side_by_side_and_checks_the_target(tmp_path):
    assert "no result file `docs/results/lethal_rule.json`" in render("lethal_rule", tmp_path)

    def rule(c, r, p, rc, n, ff, fo):
        return {"contrast_lethal": c, "fused_step_ratio": r, "precision": p, "recall": rc, "n_rock_cells": n,
                "false_marks_per_field_frame": ff, "false_marks_per_open_frame": fo}
    sites = {"medium_rocks": {"set": "tune", "rules": [rule(0.0, 0.3, 0.2, 0.1, 50, 0.1, 0.0),
                                                        rule(0.15, 0.3, 0.65, 0.7, 50, 3.0, 1.0),
                                                        rule(0.25, 0.6, 0.8, 0.61, 50, 1.0, 0.5)]},
             "gen_small": {"set": "report", "rules": [rule(0.0, 0.3, 0.0, math.nan, 0, 0.2, 0.1),
                                                      rule(0.15, 0.3, 0.0, math.nan, 0, 5.0, 2.0),
                                                      rule(0.25, 0.6, 0.0, math.nan, 0, 1.5, 0.5)]},
             "gen_medium": {"set": "report", "rules": [rule(0.0, 0.3, 0.2, 0.1, 40, 0.1, 0.0),
                                                       rule(0.15, 0.3, 0.5, 0.64, 40, 3.0, 1.0),
                                                       rule(0.25, 0.6, 0.7, 0.55, 40, 1.2, 0.4)]}}
    out_file = tmp_path / "docs" / "results" / "lethal_rule.json"
    out_file.parent.mkdir(parents=True)
    out_file.write_text(json.dumps({"profile_rule": [0.15, 0.3], "chosen_rule": [0.25, 0.6], "poses_per_site": "all",
                                    "targets": {"precision": 0.6, "recall": 0.6}, "tune_rock_site": "medium_rocks",
                                    "sites": sites}))
    out = render("lethal_rule", tmp_path)
    assert "| medium_rocks | tune | chosen (0.25, 0.6) | 0.80 / 0.61 (50) | 1.00 / 0.50 |" in out, out
    assert "| gen_small | report | profile (0.15, 0.3) | - (0) | 5.00 / 2.00 |" in out
    assert "| gen_medium | report | geometric (0, -) | 0.20 / 0.10 (40) | 0.10 / 0.00 |" in out
    assert "met on 1 of 2: medium_rocks (tune) 0.80 / 0.61; missed on gen_medium (report) 0.70 / 0.55" in out
    assert "targets: medium_rocks 2 of 3 (highest precision 0.80); gen_medium 0 of 3 (highest precision 0.70)" in out


@pytest.mark.parametrize("section, spec_dir", [("field_price_map0", "experiment_field_price_map0"),
                                               ("field_price_window_map0", "experiment_field_price_window_map0"),
                                               ("cluster_support_map0", "experiment_cluster_support_map0")])
def test_a_spec_table_section_is_the_sweeps_own_table_file(tmp_path, section, spec_dir):
    assert f"no result file `docs/results/{spec_dir}/table.md`" in render(section, tmp_path)
    table = tmp_path / "docs" / "results" / spec_dir / "table.md"
    table.parent.mkdir(parents=True)
    table.write_text("| scenario | method |\n|---|---|\n| site | krr_nerf |\n")
    assert render(section, tmp_path).startswith("| scenario | method |\n|---|---|\n| site | krr_nerf |")


def test_stop_places_say_where_a_rock_stopped_the_method_on_that_map_per_spec(tmp_path):
    assert "no result file" in render("field_price_map0_stops", tmp_path)
    base = {"scenario": "generated_102_medium", "map_seed": 0, "map_hash": "h", "method": "krr_nerf"}
    runs = {"experiment_perception_heldout": [
                dict(base, seed=0, outcome="stuck", trajectory=[[0.0, 100.0, 100.0], [2.0, 240.0, 150.0]]),
                dict(base, seed=1, outcome="stuck", trajectory=[[0.0, 100.0, 100.0], [2.0, 254.5, 170.25]]),
                dict(base, seed=2, outcome="reached", trajectory=[[0.0, 100.0, 100.0], [2.0, 470.0, 138.0]]),
                dict(base, seed=3, outcome="stuck", method="krr_position", trajectory=[[0.0, 1.0, 1.0]]),
                dict(base, seed=4, outcome="stuck", map_seed=1, trajectory=[[0.0, 1.0, 1.0]])],
            "experiment_field_price_map0": [dict(base, seed=0, outcome="timeout", trajectory=[[0.0, 5.0, 5.0]])],
            "experiment_field_price_window_map0": [
                dict(base, seed=0, outcome="stuck", trajectory=[[0.0, 100.0, 100.0], [2.0, 255.0, 170.5]])]}
    for spec, summaries in runs.items():
        for k, summary in enumerate(summaries):
            d = tmp_path / "docs" / "results" / spec / "runs" / f"r{k}"
            d.mkdir(parents=True)
            (d / "summary.json").write_text(json.dumps(summary))
    out = render("field_price_map0_stops", tmp_path)
    # another method and another map are left out; a reached run is not a stop
    assert "The median of all 3 stops below is (254.5, 170.2) [m]." in out, out
    assert "| `experiment_perception_heldout` | 3 | 2 | (247.2, 160.1) | 1 of 2 |" in out, out
    assert "| `experiment_field_price_window_map0` | 1 | 1 | (255.0, 170.5) | 1 of 1 |" in out, out
    assert "| `experiment_field_price_map0` | 1 | 0 | - | 0 of 0 |" in out, out
    assert "experiment_nerf_risk_heldout" not in out  # no runs there: no row


def test_field_marks_section_sets_field_and_open_quantiles_side_by_side_with_the_medium_vs_small_aucs(tmp_path):
    assert "no result file `docs/results/field_marks.json`" in render("field_marks", tmp_path)

    def site(set_name, rocks, lo):
        qs = {f"{k}_quantiles_{kind}": [lo + d for d in (0.0, 0.05, 0.1, 0.15, 0.2)] if kind == "field" else [0.0] * 5
              for k in ("frame", "window", "step_q90") for kind in ("field", "open")}
        return {"set": set_name, "rocks": rocks, "n_field_poses": 7, **qs, "auc_frame_field_vs_open": 0.9,
                "auc_window_field_vs_open": 0.85, "auc_step_q90_field_vs_open": math.nan}
    out_file = tmp_path / "docs" / "results" / "field_marks.json"
    out_file.parent.mkdir(parents=True)
    out_file.write_text(json.dumps({
        "stereo_config": {"w_contrast": 6.0, "contrast_lethal": 0.15, "fused_step_ratio": 0.3}, "window_m": 7,
        "min_observed": 10, "max_range_m": 10.0, "poses_per_site": "all",
        "sites": {"med": site("tune", "medium", 0.4), "gen_small": site("report", "small", 0.3)},
        "medium_vs_small": {"tune": {"frame": 0.62, "window": 0.7, "step_q90": 0.5}}}))
    out = render("field_marks", tmp_path)
    assert ("| med | tune | medium | 7 | 0.40 / 0.50 / 0.60 ; 0.00 / 0.00 / 0.00 | 0.40 / 0.50 / 0.60 ; "
            "0.00 / 0.00 / 0.00 | 0.40 / 0.50 / 0.60 ; 0.00 / 0.00 / 0.00 | 0.90, 0.85, n/a |") in out, out
    assert "| gen_small | report | small | 7 | 0.30 / 0.40 / 0.50 ;" in out
    assert "_Tune sites, P(a medium-rock field frame's figure > a small-rock field frame's): frame share 0.62, " \
           "window share 0.70, step ratio q90 0.50" in out
    assert "Report sites" not in out  # no pair of report sites in this file: no line invented


def test_isotonic_pilot_sections_pair_the_pilot_within_itself_and_against_the_full_specs_none(tmp_path):
    from nerf_nav.experiment.aggregate import write_csv

    assert "no result file" in render("hazard_isotonic_pilot", tmp_path)
    assert "no result file" in render("hazard_isotonic_pilot_vs_none", tmp_path)
    results = tmp_path / "docs" / "results"

    def row(method, seed, cost):
        return {"scenario": "small_rocks", "method": method, "seed": seed, "map_seed": 0, "map_hash": "aaaa",
                "reached": 1, "stuck": 0, "outcome": "reached", "true_cost": cost, "distance_m": 400.0, "set": "tune"}

    pilot = [row(m, k, c + k) for k in range(5) for m, c in (("krr_nerf", 80.0), ("krr_nerf_hazard", 100.0),
                                                              ("krr_position", 110.0))]
    write_csv(pilot, results / "experiment_hazard_isotonic_pilot" / "runs.csv")
    write_csv([row("none", k, 250.0) for k in range(5)], results / "experiment_full" / "runs.csv")
    within = render("hazard_isotonic_pilot", tmp_path)
    assert "| small_rocks | krr_nerf_hazard | krr_nerf | 5 | 5 / 5 | 1 | +20.00 [+20.00, +20.00]" in within, within
    assert "| small_rocks | krr_nerf | krr_position | 5 |" in within and "| none |" not in within
    vs_none = render("hazard_isotonic_pilot_vs_none", tmp_path)
    assert "| small_rocks | krr_nerf (profile) | none | 5 | 5 / 5 | 1 | -168.00 [-169.20, -166.80]" in vs_none, vs_none


def test_perception_heldout_table_pairs_the_nerf_method_against_its_position_only_control(tmp_path):
    from nerf_nav.experiment.aggregate import write_csv

    assert "no result file" in render("experiment_perception_heldout", tmp_path)

    def row(method, seed, reached, cost, site="generated_102_medium"):
        return {"scenario": site, "method": method, "seed": seed, "map_seed": 0, "map_hash": "aaaa",
                "reached": int(reached), "stuck": 0, "outcome": "reached" if reached else "timeout",
                "true_cost": cost, "distance_m": 500.0, "set": "report"}

    runs = [row("krr_nerf", k, True, 90.0 + k) for k in range(6)]
    runs += [row("krr_position", k, k % 2 == 0, 100.0 + k) for k in range(6)]
    runs += [row(m, k, True, 80.0, "generated_101_small") for m in ("krr_nerf", "krr_position") for k in range(6)]
    write_csv(runs, tmp_path / "docs" / "results" / "experiment_perception_heldout" / "runs.csv")
    out = render("experiment_perception_heldout", tmp_path)
    assert "| generated_102_medium | krr_nerf | krr_position | 6 | 6 / 3 | 0.25 | -10.00 [-10.00, -10.00]" in out, out
    assert "| all report sites | krr_nerf | krr_position | 12 | 12 / 9 | 0.25 | -5.00" in out, out
    assert "| none |" not in out


def test_extend_pilot_sections_pair_the_variant_against_the_isotonic_pilots_methods(tmp_path):
    from nerf_nav.experiment.aggregate import write_csv

    for name in ("hazard_extend_pilot_vs_krr_nerf", "hazard_extend_pilot_vs_none"):
        assert "no result file" in render(name, tmp_path)
    results = tmp_path / "docs" / "results"

    def row(method, seed, cost, map_hash="aaaa"):
        return {"scenario": "small_rocks", "method": method, "seed": seed, "map_seed": 0, "map_hash": map_hash,
                "reached": 1, "stuck": 0, "outcome": "reached", "true_cost": cost, "distance_m": 400.0, "set": "tune"}

    isotonic = [row(m, k, c + k) for k in range(5) for m, c in (("krr_nerf", 80.0), ("krr_nerf_hazard", 100.0),
                                                                 ("krr_position", 110.0))]
    write_csv(isotonic, results / "experiment_hazard_isotonic_pilot" / "runs.csv")
    # the variant on the same build (seeds 0-4), plus a run on another build that must not pair
    write_csv([row("krr_nerf_hazard", k, 70.0 + k) for k in range(5)] + [row("krr_nerf_hazard", 0, 1.0, "bbbb")],
              results / "experiment_hazard_extend_pilot" / "runs.csv")
    write_csv([row("none", k, 250.0) for k in range(5)], results / "experiment_full" / "runs.csv")
    for base, delta in (("krr_nerf", "-10.00"), ("krr_position", "-40.00"), ("krr_nerf_hazard", "-30.00")):
        out = render(f"hazard_extend_pilot_vs_{base}", tmp_path)
        assert f"| small_rocks | krr_nerf_hazard (extend) | {base} | 5 | 5 / 5 | 1 | {delta} [{delta}, {delta}]" \
            in out, out
    assert "| krr_nerf_hazard (extend) | none | 5 | 5 / 5 | 1 | -178.00" in render("hazard_extend_pilot_vs_none",
                                                                                   tmp_path)


def test_nerf_risk_pilot_sections_pair_its_krr_nerf_with_each_bases_nerf_and_position_runs(tmp_path):
    from nerf_nav.experiment.aggregate import write_csv

    names = ("nerf_risk_pilot_vs_field_evidence", "nerf_risk_pilot_vs_perception_position",
             "nerf_risk_pilot_vs_field_evidence_position")
    for name in names:
        assert "no result file" in render(name, tmp_path)
    results = tmp_path / "docs" / "results"

    def row(method, seed, cost, reached=1):
        return {"scenario": "small_rocks", "method": method, "seed": seed, "map_seed": 1, "map_hash": "aaaa",
                "reached": reached, "stuck": 0, "outcome": "reached" if reached else "timeout", "true_cost": cost,
                "distance_m": 500.0, "set": "tune"}

    for base, nerf, position in (("experiment_perception", 100.0, 130.0),
                                 ("experiment_field_evidence_pilot", 110.0, 150.0)):
        write_csv([row("krr_nerf", k, nerf) for k in range(5)] + [row("krr_position", k, position, int(k > 1))
                                                                  for k in range(5)], results / base / "runs.csv")
    write_csv([row("krr_nerf", k, 90.0) for k in range(5)], results / "experiment_nerf_risk_pilot" / "runs.csv")
    assert "| small_rocks | krr_nerf (NeRF risk) | krr_nerf | 5 | 5 / 5 | 1 | -20.00" in render(names[0], tmp_path)
    assert "| small_rocks | krr_nerf (NeRF risk) | krr_position | 5 | 5 / 3 | 0.5 | -40.00" in render(names[1],
                                                                                                     tmp_path)
    assert "| small_rocks | krr_nerf (NeRF risk) | krr_position | 5 | 5 / 3 | 0.5 | -60.00" in render(names[2],
                                                                                                     tmp_path)


def test_nerf_position_sections_pair_the_joint_method_with_the_bases_nerf_and_position_runs(tmp_path):
    from nerf_nav.experiment.aggregate import write_csv

    results = tmp_path / "docs" / "results"

    def row(method, seed, cost, reached=1):
        return {"scenario": "generated_101_small", "method": method, "seed": seed, "map_seed": 0, "map_hash": "bbbb",
                "reached": reached, "stuck": 0, "outcome": "reached" if reached else "timeout", "true_cost": cost,
                "distance_m": 500.0, "set": "report"}

    for spec, base in (("pilot", "experiment_perception"), ("heldout", "experiment_perception_heldout")):
        names = [f"nerf_position_{spec}_vs_{m}" for m in ("krr_nerf", "krr_position")]
        for name in names:
            assert "no result file" in render(name, tmp_path)
        write_csv([row("krr_nerf", k, 100.0, int(k > 2)) for k in range(5)]
                  + [row("krr_position", k, 130.0) for k in range(5)], results / base / "runs.csv")
        write_csv([row("krr_nerf_position", k, 90.0) for k in range(5)],
                  results / f"experiment_nerf_position_{spec}" / "runs.csv")
        label = "(pilot)" if spec == "pilot" else "(held out)"
        assert (f"| generated_101_small | krr_nerf_position {label} | krr_nerf | 5 | 5 / 2 | 0.25 | -10.00"
                in render(names[0], tmp_path))
        assert (f"| generated_101_small | krr_nerf_position {label} | krr_position | 5 | 5 / 5 | 1 | -40.00"
                in render(names[1], tmp_path))


@pytest.mark.parametrize("section, pilot_dir, label", [
    ("nerf_risk_heldout_vs_position", "experiment_nerf_risk_heldout", "(NeRF risk)"),
    ("field_price_map0_vs_position", "experiment_field_price_map0", "(NeRF risk at 9)")])
def test_held_out_floor_runs_are_read_against_the_held_out_specs_position_runs(tmp_path, section, pilot_dir, label):
    results = tmp_path / "docs" / "results"
    assert "no result file" in render(section, tmp_path)
    _write_runs_csv(results / "experiment_perception_heldout" / "runs.csv", _FULL_BASE[1])
    _write_runs_csv(results / pilot_dir / "runs.csv",
                    [("site", "krr_nerf", s, 1, "reached", 1, 0, 100.0, 520.0) for s in range(5)])
    out = render(section, tmp_path)
    assert f"| site | krr_nerf {label} | krr_position | 5 | 5 / 4 | 1 | -20.00" in out, out


def test_a_summary_without_an_integer_seed_is_left_out_not_fatal(tmp_path):
    from nerf_nav.eval.report import terminal_summaries

    good = {"scenario": "s", "method": "none", "seed": 1, "map_seed": 0, "map_hash": "h", "outcome": "reached"}
    for name, s in (("good", good), ("bad", {**good, "seed": None}), ("worse", {**good, "map_seed": "x"})):
        (tmp_path / name).mkdir()
        (tmp_path / name / "summary.json").write_text(json.dumps(s))
    assert [v["seed"] for v in terminal_summaries(tmp_path).values()] == [1]


def test_run_cpu_section_gives_each_processs_median_and_share(tmp_path):
    from nerf_nav.eval.report import run_cpu

    runs = tmp_path / "docs" / "results" / "exp" / "runs"
    assert "records its CPU seconds per process yet" in run_cpu(tmp_path, "docs/results/exp/runs")

    def summary(name, seed, cpu, outcome="reached", wall=20.0):
        d = runs / name
        d.mkdir(parents=True)
        s = {"scenario": "site", "method": "krr_nerf", "seed": seed, "map_seed": 0, "map_hash": "h",
             "outcome": outcome, "wall_s": wall}
        if cpu is not None:
            s["node_cpu_s"] = cpu
        (d / "summary.json").write_text(json.dumps(s))

    summary("a", 0, {"sim_node": 6.0, "global_planner": 2.0, "launch": 2.0})
    summary("b", 1, {"sim_node": 8.0, "global_planner": 4.0, "launch": 2.0}, wall=30.0)
    summary("c", 2, None)  # an older run without the figures: left out
    summary("d", 3, {"sim_node": 99.0, "launch": 1.0}, outcome="running")  # not terminal: left out
    # bad entries are dropped, not fatal: this run counts with its launcher figure only
    summary("e", 4, {"sim_node": None, "global_planner": "x", "recorder": float("nan"), "launch": 2.0}, wall=math.nan)
    out = run_cpu(tmp_path, "docs/results/exp/runs")
    assert ("| site | method | runs | sim_node [s] | global_planner [s] | launch [s] | total CPU [s] | "
            "mission wall [s] |") in out, out
    # medians 7 / 3 over the two runs that have them, 2 over all three, of a median total 10 (totals 10, 14, 2)
    assert "| site | krr_nerf | 3 | 7.0 (70 %), n 2 | 3.0 (30 %), n 2 | 2.0 (20 %) | 10.0 | 25.0 |" in out, out
    summary("f", 0, {"launch": 0.0})  # another method's own row; a zero total gives no shares
    (runs / "f" / "summary.json").write_text((runs / "f" / "summary.json").read_text().replace("krr_nerf", "none"))
    out = run_cpu(tmp_path, "docs/results/exp/runs")
    assert "| site | none | 1 | - | - | 0.0 | 0.0 | 20.0 |" in out, out


@pytest.mark.parametrize("section", ["field_pricing", "field_pricing_small", "field_pricing_price9"])
def test_field_pricing_section_reads_each_recorded_run(tmp_path, section):
    assert f"no result file `docs/results/{section}.json`" in render(section, tmp_path)
    frame = {"t": 10.0, "field_median": 2.9, "ring_median": 2.6, "auc_field_vs_ring": 0.63, "plan_field_share": 0.13}
    run = {"scenario": "site", "map_hash": "aaaa", "method": "krr_nerf", "seed": 0, "outcome": "stuck",
           "summary": {"frames": 100, "near_frames": 40, "entered_field_at_s": 326.0, "last_before_entry": frame,
                       "near_medians": {k: v for k, v in frame.items() if k != "t"},
                       "largest_drop": {"t": 224.0, "rover_field_distance_m": 5.0, "field_median_before": 7.0,
                                        "field_median_after": 2.4, "auc_before": 0.76, "auc_after": 0.48},
                       "detour_at_first_near": {"best_field_m": 24.0, "break_even_premium": 3.34},
                       "detour_at_last_frame": {"best_field_m": 0.0, "break_even_premium": None}}}
    run["field_clusters"] = [{"label": 3, "cells": 900, "share_of_field": 0.6, "purity": 0.3},
                             {"label": 5, "cells": 400, "share_of_field": 0.2, "purity": 0.25}]
    never = {**run, "method": "oracle", "outcome": "reached",
             "summary": {**run["summary"], "entered_field_at_s": None, "largest_drop": None, "detour_at_first_near": None,
                         "near_medians": {
                 "field_median": 10.0, "ring_median": 2.0, "auc_field_vs_ring": 1.0, "plan_field_share": None}}}
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / f"{section}.json").write_text(json.dumps(
        {"command": "scripts/eval_field_pricing.py X", "ring_m": 15.0, "near_m": 15.0, "runs": [run, never]}))
    out = render(section, tmp_path)
    assert ("| site | aaaa | krr_nerf | 0 | stuck | 40 / 100 | 326 | 2.90 / 2.60 | 0.63 | 0.13 | 2.90 / 2.60, 0.63, 0.13 | "
            "224 (5), 7.00 -> 2.40, 0.76 -> 0.48 | 24 m, +3.3 / 0 m |") in out, out
    assert "| oracle | 0 | reached | 40 / 100 | - | 10.00 / 2.00 | 1.00 | n/a |" in out and "| none | n/a / 0 m |\n" in out, out
    assert out.count("| site | aaaa | 0.60 (0.30), 0.20 (0.25) |") == 1, out  # once per map


def test_exit_failures_section_counts_nodes_that_did_not_exit_0_over_every_experiment(tmp_path):
    assert "no result file" in render("exit_failures", tmp_path)
    for spec, name, fields in (("experiment_a", "r0", {"exit_failures": {}}),
                               ("experiment_a", "r1", {"exit_failures": {"stereo_costmap": -9}}),
                               ("experiment_b", "r2", {"exit_failures": {"stereo_costmap": -9, "sim_node": 1}}),
                               ("experiment_b", "r3", {}),
                               ("experiment_b", "r4", {"exit_failures": {}, "teardown_hangs": ["sim_node"]}),
                               ("experiment_b", "r5", {"exit_failures": {}, "teardown_hangs": []})):
        d = tmp_path / "docs" / "results" / spec / "runs" / name
        d.mkdir(parents=True)
        (d / "summary.json").write_text(json.dumps({"outcome": "reached" if name != "r2" else "stuck", **fields}))
    out = render("exit_failures", tmp_path)
    assert "6 runs, 2 with a node that did not exit 0" in out, out
    assert "2 of the runs were made with the shutdown watchdog; 1 of those had a node hung" in out, out
    assert "| stereo_costmap | -9 | 2 | reached 1, stuck 1 |" in out and "| sim_node | 1 | 1 | stuck 1 |" in out, out


def test_run_repeats_counts_units_that_repeat_exactly_across_two_specs(tmp_path):
    from nerf_nav.eval.report import run_repeats

    assert "no result file" in run_repeats(tmp_path, "docs/results/a", "docs/results/b")
    base = {"scenario": "site", "map_seed": 1, "map_hash": "h1", "method": "krr_nerf", "outcome": "reached",
            "true_cost": 10.0, "distance_m": 100.0, "time_s": 50.0, "replans": 3, "frames": 25, "collisions": 0,
            "perceived_cost": 20.0, "params_sha256": "p"}
    runs = {"a": [dict(base, seed=0), dict(base, seed=1), dict(base, seed=2), dict(base, seed=3, map_hash="h0")],
            "b": [dict(base, seed=0), dict(base, seed=1, true_cost=10.5), dict(base, seed=2, params_sha256="q"),
                  dict(base, seed=3), dict(base, seed=4)]}
    for spec, summaries in runs.items():
        for s in summaries:
            d = tmp_path / "docs" / "results" / spec / "runs" / f"r{s['seed']}"
            d.mkdir(parents=True)
            (d / "summary.json").write_text(json.dumps(s))
    out = run_repeats(tmp_path, "docs/results/a", "docs/results/b")
    # seed 2: other parameters; seed 3: another map build; seed 4: only in b
    assert "| site | krr_nerf | 2 | 1 | m1 s1: true_cost |" in out, out


def _comparison(reached=(10, 10), p=1.0, both=(-1.0, -2.0, 0.5), all_units=(-1.0, -2.0, 0.5)):
    from types import SimpleNamespace

    iv = lambda m, lo, hi: {"mean": m, "low": lo, "high": hi, "n": 20}  # noqa: E731
    return SimpleNamespace(reached_method=reached[0], reached_baseline=reached[1], reached_p=p,
                           true_cost_reached=iv(*both), true_cost=iv(*all_units), n_pairs=20)


def test_heldout_rule_one_reads_both_wordings_of_the_committed_rule():
    from nerf_nav.eval.report import heldout_rule_one

    assert heldout_rule_one(_comparison(reached=(18, 10), p=0.01))["amended"]["confirmed"]  # reached, krr_nerf ahead
    assert not heldout_rule_one(_comparison(reached=(10, 18), p=0.01))["amended"]["confirmed"]  # position ahead
    assert not heldout_rule_one(_comparison())["amended"]["confirmed"]  # nothing significant
    # cheaper over the units both reached, dearer over all units: the two wordings part
    r = heldout_rule_one(_comparison(both=(-5.0, -8.0, -1.0), all_units=(+5.0, +1.0, +9.0)))
    assert r["amended"]["confirmed"] and not r["first"]["confirmed"] and r["first"]["cost_against"]
    # a significant win in reached does not confirm when the cost significantly favours position
    assert not heldout_rule_one(_comparison(reached=(18, 10), p=0.01, both=(4.0, 1.0, 7.0)))["amended"]["confirmed"]


def test_perception_heldout_verdict_waits_for_every_run_then_applies_the_rule(tmp_path):
    import csv
    import shutil

    from nerf_nav.eval.report import PERCEPTION_HELDOUT_SPEC, perception_heldout_verdict
    from nerf_nav.experiment.spec import load_spec

    (tmp_path / PERCEPTION_HELDOUT_SPEC).parent.mkdir(parents=True)
    shutil.copy(REPO_ROOT / PERCEPTION_HELDOUT_SPEC, tmp_path / PERCEPTION_HELDOUT_SPEC)
    out = tmp_path / "docs" / "results" / "experiment_perception_heldout"
    out.mkdir(parents=True)
    assert "no result file" in perception_heldout_verdict(tmp_path)
    jobs = load_spec(REPO_ROOT / PERCEPTION_HELDOUT_SPEC).runs()
    fields = ["scenario", "set", "method", "seed", "map_seed", "map_hash", "outcome", "reached", "stuck",
              "true_cost", "distance_m", "collisions", "replans"]

    def write(jobs_in):
        with open(out / "runs.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            for j in jobs_in:
                reached = int(j.method == "krr_position" or j.seed % 2 == 0)  # krr_nerf reaches half as often
                w.writerow({"scenario": j.site, "set": j.set, "method": j.method, "seed": j.seed,
                            "map_seed": j.map_seed, "map_hash": f"h{j.map_seed}",
                            "outcome": "reached" if reached else "stuck", "reached": reached, "stuck": 1 - reached,
                            "true_cost": 100.0 + j.seed, "distance_m": 500.0, "collisions": 0, "replans": 1})

    write(jobs[:-1])
    assert perception_heldout_verdict(tmp_path) == (
        f"No verdict yet (rule 3): {len(jobs) - 1} of {len(jobs)} planned runs in "
        "`docs/results/experiment_perception_heldout/runs.csv`.\n")
    write(jobs)
    text = perception_heldout_verdict(tmp_path)
    assert f"All {len(jobs)} planned runs are in" in text and "reached 78 / 150" in text, text
    assert text.count("**not confirmed**") == 2 and "Rule 2 is not reached" in text, text


def test_hazard_bands_section_shows_all_cells_and_band_matched_aucs(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    band = {"lo": 0.1, "hi": 0.2, "n_field": 30, "n_other": 70, "auc": {"rough_win": 0.7},
            "median_field": {"rough_win": 0.03}, "median_other": {"rough_win": 0.02}}
    (tmp_path / "docs" / "results" / "hazard_bands.json").write_text(json.dumps(
        [{"site": "site_a", "map_hash": "abc", "n_field": 40, "n_field_matched": 30, "field_rho": [0.05, 0.35],
          "auc_all": {"rough_win": 0.981}, "matched": {"rough_win": 0.7}, "bands": [band]}]))
    out = render("hazard_bands", tmp_path)
    assert "| site_a | abc | 40 (30) | 0.05-0.35 | 0.98 | 0.70 |" in out, out
    assert "| site_a | abc | 0.1-0.2 | 30 / 70 | 0.70 | 0.030 | 0.020 | 1.5 |" in out, out


def test_hazard_bands_capture_section_names_each_maps_rings_and_nerf_metrics(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    rec = {"site": "site_a", "map_hash": "abc", "n_field": 30, "field_rho": [0.05, 0.35], "bands": [],
           "auc_all": {"rough_win": 0.9}, "matched": {"rough_win": None},
           "capture": {"pattern": "grid", "altitudes_m": [25.0, 50.0], "psnr_db": 30.52, "ssim": 0.8071,
                       "height_cell_m": 0.25}}
    prior = {**rec, "map_hash": "def", "capture": {**rec["capture"], "point_prior_weight": 0.001,
                                                    "points_image_size": [1280, 960], "depth_median_ae_m": 0.1884}}
    (tmp_path / "docs" / "results" / "hazard_bands_capture.json").write_text(json.dumps([rec, {**rec, "capture": None}, prior]))
    out = render("hazard_bands_capture", tmp_path)
    # builds before the prior existed: weight 0; no depth error recorded: n/a
    assert "| site_a | abc | grid, 25/50 | none | 0.25 | 0 | 30.52 | 0.807 | n/a | 30 | 0.05-0.35 | 0.90 | n/a |" in out, out
    assert "| site_a | abc | n/a | none | n/a | 0 | n/a | n/a | n/a | 30 |" in out, out
    assert ("| site_a | def | grid, 25/50 | none | 0.25 | 0.001 (points from 1280x960 px) | 30.52 | 0.807 | 0.188 "
            "| 30 |") in out, out


def test_hazard_bands_detail_section_names_the_patch_and_shows_relief_band_by_band(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    band = {"lo": 0.1, "hi": 0.2, "n_field": 20, "n_other": 40, "auc": {"rough_win": 0.7, "relief_win": 0.9},
            "median_field": {"rough_win": 0.03, "relief_win": 0.2}, "median_other": {"rough_win": 0.02, "relief_win": 0.1}}
    rec = {"site": "site_a", "map_hash": "abc", "n_field": 30, "n_field_matched": 20, "field_rho": [0.05, 0.35],
           "bands": [band], "auc_all": {"rough_win": 0.9, "relief_win": 0.95},
           "matched": {"rough_win": 0.7, "relief_win": 0.9},
           "capture": {"pattern": "rings", "altitudes_m": [10.0, 25.0], "height_cell_m": 0.25, "detail_fraction": 0.45,
                       "detail_color_cell_m": 0.2, "detail_height_cell_m": 0.25}}
    (tmp_path / "docs" / "results" / "hazard_bands_detail.json").write_text(json.dumps([rec]))
    out = render("hazard_bands_detail", tmp_path)
    assert "| site_a | abc | rings, 10/25 | central 45 %, 0.2 m colour | 0.25 |" in out, out
    assert "`relief_win` band by band" in out and "| site_a | abc | 0.1-0.2 | 20 / 40 | 0.90 | 0.200 | 0.100 | 2.0 |" in out


@pytest.mark.parametrize("base_dir, pilot_dir, section", [
    ("experiment_perception", "experiment_detail_patch_pilot", "detail_patch_pilot"),
    ("experiment_perception_heldout", "experiment_detail_patch_heldout", "detail_patch_heldout"),
    ("experiment_perception_heldout", "experiment_detail_patch_heldout_maps12", "detail_patch_heldout_maps12"),
    ("experiment_perception", "experiment_detail_patch_pilot_map0", "detail_patch_pilot_map0")])
def test_detail_patch_specs_pair_across_two_builds_of_each_map(tmp_path, base_dir, pilot_dir, section):
    results = tmp_path / "docs" / "results"
    base = [("site", "krr_nerf", s, 1, "reached" if s else "timeout", int(s > 0), 0, 100.0 + s, 500.0)
            for s in range(5)]
    _write_runs_csv(results / base_dir / "runs.csv", base)
    assert f"no result file `docs/results/{pilot_dir}/runs.csv`" in render(
        f"{section}_vs_{base_dir.removeprefix('experiment_')}", tmp_path)
    pilot = [("site", "krr_nerf", s, 1, "reached", 1, 0, 90.0 + s, 480.0) for s in range(5)]
    _write_runs_csv(results / pilot_dir / "runs.csv", pilot)
    # the two specs' maps are two builds of map 1, their hashes differ: paired by site, map seed and seed
    for name, h in ((base_dir, "aaa"), (pilot_dir, "bbb")):
        path = results / name / "runs.csv"
        lines = path.read_text().splitlines()
        path.write_text("\n".join([lines[0] + ",map_hash"] + [ln + f",{h}" for ln in lines[1:]]) + "\n")
    out = render(f"{section}_vs_{base_dir.removeprefix('experiment_')}", tmp_path)
    assert "| site | krr_nerf (detail patch) | krr_nerf | 5 | 5 / 4 |" in out, out
    outcomes = render(f"{section}_outcomes", tmp_path)
    assert "| krr_nerf | 5 | timeout | reached | 1 |" in outcomes and "another build of it" in outcomes, outcomes


@pytest.mark.parametrize("base_dir, first, second, section", [
    ("experiment_perception_heldout", "experiment_detail_patch_heldout", "experiment_detail_patch_heldout_maps12",
     "detail_patch_heldout_three_maps"),
    ("experiment_perception", "experiment_detail_patch_pilot_map0", "experiment_detail_patch_pilot",
     "detail_patch_pilot_three_maps")])
def test_detail_patch_three_maps_read_both_sittings_as_one_site(tmp_path, base_dir, first, second, section):
    results = tmp_path / "docs" / "results"
    # plain maps: map 0 stopped on seeds 0-2, maps 1-2 reached; the patch reached everything
    plain = [("site", "krr_nerf", s, k, "stuck" if k == 0 and s < 3 else "reached", int(not (k == 0 and s < 3)), 0,
              100.0, 500.0) for k in range(3) for s in range(4)]
    _write_runs_csv(results / base_dir / "runs.csv", plain)
    _write_runs_csv(results / first / "runs.csv",
                    [("site", "krr_nerf", s, 0, "reached", 1, 0, 90.0, 480.0) for s in range(4)])
    # the second sitting is missing: the pooled sections say so, not a one-map reading
    versus = f"{section}_vs_{base_dir.removeprefix('experiment_')}"
    for name in (section, versus):
        assert f"no result file `docs/results/{second}/runs.csv`" in render(name, tmp_path)
    _write_runs_csv(results / second / "runs.csv",
                    [("site", "krr_nerf", s, k, "reached", 1, 0, 90.0, 480.0) for k in (1, 2) for s in range(4)])
    table = render(section, tmp_path)
    assert "| site | krr_nerf | 12 | 100% |" in table, table
    out = render(versus, tmp_path)
    assert "| site | krr_nerf (detail patch) | krr_nerf | 12 | 12 / 9 |" in out, out


def test_without_map_hash_lets_two_builds_of_a_map_pair():
    from nerf_nav.eval.report import _without_map_hash
    from nerf_nav.experiment.stats import pair_key

    a = {"scenario": "s", "map_seed": "1", "map_hash": "aaa", "seed": "3"}
    b = {**a, "map_hash": "bbb"}
    assert pair_key(a) != pair_key(b)
    assert pair_key(_without_map_hash([a])[0]) == pair_key(_without_map_hash([b])[0])


def test_surface_points_section_tables_sites_sigma_thresholds_and_altitudes(tmp_path):
    (tmp_path / "docs" / "results").mkdir(parents=True)
    site = {"site": "site_a", "image_size": [320, 240], "triangulation": {"n_pairs": 12}, "n_points": 40,
            "median_sigma_z_m": 0.5, "abs_error_m": {"median": 0.2, "p90": 0.9}, "within_2_sigma": 0.95,
            "rock_height_m": [0.06, 0.12],
            "by_sigma": [{"sigma_below_m": 0.1, "per_field_cell": 0.0012, "per_outside_cell": 0.0},
                         {"sigma_below_m": 0.5, "per_field_cell": 0.05, "per_outside_cell": 0.01}],
            "by_group": [{"group": 10.0, "n_points": 4, "median_sigma_z_m": 0.14, "median_abs_error_m": 0.03}]}
    empty = {**site, "site": "site_b", "n_points": 0, "median_sigma_z_m": None, "abs_error_m": {"median": None, "p90": None},
             "within_2_sigma": None, "by_group": None}
    (tmp_path / "docs" / "results" / "surface_points.json").write_text(json.dumps({"sites": [site, empty]}))
    out = render("surface_points", tmp_path)
    assert "sigma_z < 0.1 m: per field cell / per outside cell | sigma_z < 0.5 m:" in out, out
    assert "| site_a | 320x240 | 12 | 40 | 0.50 | 0.20 (0.90) | 0.95 | 0.06-0.12 | 0.0012 / 0.0000 | 0.0500 / 0.0100 |" in out, out
    assert "| site_b | 320x240 | 12 | 0 | n/a | n/a (n/a) | n/a |" in out, out
    assert "| site_a | 320x240 | 10 | 4 | 0.14 | 0.03 |" in out, out


def test_bench_mission_section_gives_each_site_and_profile_against_the_target(tmp_path):
    assert "no result file `docs/results/bench_mission.json`" in render("bench_mission", tmp_path)
    group = {"site": "small_rocks", "profile": "perception", "runs": 3, "outcomes": ["reached", "reached", "stuck"],
             "wall_median_s": 41.0, "wall_max_s": 75.5, "frames_median": 237, "wall_per_frame_ms": 171.2,
             "cycle_p95_ms_median": 138.0, "load_1min_before_max": 0.4}
    fast = dict(group, profile="default", wall_max_s=30.0)
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "bench_mission.json").write_text(json.dumps(
        {"target_wall_s": 60.0, "method": "krr_nerf", "cpus": 2, "cpu": "x86_64", "date": "2026-12-25",
         "command": "scripts/bench_mission.py --sites small_rocks", "groups": [fast, group],
         "runs": [{"load_1min_before": 0.3}]}))
    out = render("bench_mission", tmp_path)
    assert "1-min load 0.30 before the first run" in out, out
    assert "| small_rocks | perception | 3 | 2 reached, 1 stuck | 41.0 / 75.5, **missed** | 237 | 171 | 138 |" in out, out
    assert "| small_rocks | default | 3 | 2 reached, 1 stuck | 41.0 / 30.0, met |" in out, out


def test_outcome_pairs_count_each_units_move_from_the_baselines_outcome(tmp_path):
    section = "lethal_memory_heldout_outcomes"
    assert "no result file `docs/results/experiment_perception_heldout/runs.csv`" in render(section, tmp_path)
    results = tmp_path / "docs" / "results"
    base = [("g", "krr_nerf", s, 0, "stuck" if s < 3 else "reached", int(s >= 3), int(s < 3), 50.0, 200.0)
            for s in range(5)]
    base += [("g", "krr_position", 0, 0, "stuck", 0, 1, 50.0, 200.0)]
    _write_runs_csv(results / "experiment_perception_heldout" / "runs.csv", base)
    assert "no result file `docs/results/experiment_lethal_memory_heldout/runs.csv`" in render(section, tmp_path)
    new = [("g", "krr_nerf", s, 0, {0: "reached", 1: "reached", 2: "stuck", 3: "reached", 4: "timeout"}[s],
            int(s in (0, 1, 3)), int(s == 2), 90.0, 500.0) for s in range(5)]
    new += [("g", "krr_nerf", 9, 0, "reached", 1, 0, 90.0, 500.0)]  # no baseline run: not paired
    _write_runs_csv(results / "experiment_lethal_memory_heldout" / "runs.csv", new)
    out = render(section, tmp_path)
    assert "| krr_nerf | 5 | stuck | reached | 2 |" in out, out
    assert "| krr_nerf | 5 | stuck | stuck | 1 |" in out and "| krr_nerf | 5 | reached | timeout | 1 |" in out, out
    assert "| krr_nerf | 5 | reached | reached | 1 |" in out and "krr_position" not in out, out


def test_stop_views_show_each_stop_frame_by_frame(tmp_path):
    assert "no result file `docs/results/stop_views.json`" in render("stop_views", tmp_path)
    view = {"t": 1.0, "range_m": 3.04, "cell_cost": 10.0, "neighbourhood_max": 10.0, "lethal": True}
    later = {"t": 2.0, "range_m": 3.0, "cell_cost": 3.2, "neighbourhood_max": 3.9, "lethal": False}
    unseen = {"t": 3.0, "range_m": 1.0, "cell_cost": math.nan, "neighbourhood_max": math.nan, "lethal": False}
    out_file = tmp_path / "docs" / "results" / "stop_views.json"
    out_file.parent.mkdir(parents=True)
    out_file.write_text(json.dumps({"command": "scripts/eval_stop_views.py /tmp/a /tmp/b", "last": 3, "lethal_cost": 10.0,
                                    "runs": [{"scenario": "g", "method": "krr_nerf", "seed": 0, "outcome": "stuck",
                                              "lethal_memory_frames": 5, "rock": 324,
                                              "views": [view, later, unseen],
                                              "summary": {"seen_lethal_before_last": True,
                                                          "frames_from_last_lethal_view": 2,
                                                          "range_at_last_lethal_view_m": 3.04, "last_frame": unseen}},
                                             {"scenario": "g", "method": "krr_nerf", "seed": 1, "outcome": "reached",
                                              "lethal_memory_frames": 0}]}))
    out = render("stop_views", tmp_path)
    assert "| g | krr_nerf | 0 | 5 frames | stuck | 324 | 3.0 / L / L; 3.0 / 3.2 / 3.9; 1.0 / - / - | yes: 2, 3.0 |" \
        in out, out
    assert "| g | krr_nerf | 1 | off | reached | - | - | - |" in out, out


def test_the_rock_model_section_reads_a_result_from_before_the_sun_input(tmp_path):
    """An older rock_model.json (no sun, no sunless twin) still renders: no sun column value, no sunless lines."""
    assert "no result file `docs/results/rock_model.json`" in render("rock_model", tmp_path)
    fig = {"value": 0.1, "ci95": [0.05, 0.15]}
    rule = {"precision": 0.7, "recall": 0.65, "n_rock_cells": 100, "false_marks_per_field_frame": 1.0,
            "false_marks_per_open_frame": 0.5}
    site = {"set": "report", "rules": {"geometric": rule, "fused_profile": rule, "rock_model": rule},
            "rock_model_minus_fused": {k: fig for k in ("precision", "recall", "false_marks_per_field_frame",
                                                        "false_marks_per_open_frame")}}
    out_file = tmp_path / "docs" / "results" / "rock_model.json"
    out_file.parent.mkdir(parents=True)
    out_file.write_text(json.dumps({"operating_point": {"worst_precision": 0.6, "worst_recall": 0.62, "met": True},
                                    "targets": {"precision": 0.6, "recall": 0.6}, "parameters": {"rock_bias": -2.0},
                                    "poses_per_site": "all", "n_train_cells": 10, "n_train_rock_cells": 2,
                                    "features": ["step_ratio", "contrast", "contrast_pooled"],
                                    "profile_rule": [0.15, 0.3], "sites": {"g": site}}))
    out = render("rock_model", tmp_path)
    assert "| g | report | n/a | rock classifier | 0.70 / 0.65 (100) |" in out, out
    assert "met on 1 of 1" in out and "Without the sun input" not in out and "without the sun, with" not in out
    assert "rock classifier without the sun" not in out

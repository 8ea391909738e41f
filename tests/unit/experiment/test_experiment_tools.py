"""Scenario generator and experiment aggregation, without the graph."""
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "scripts"))

from nerf_nav.experiment.aggregate import COLUMNS, aggregate, markdown_table, read_csv, write_csv  # noqa: E402


def test_make_scenario_is_deterministic_and_valid(tmp_path):
    import make_scenario

    from nerf_nav.sim.scenario import load_scenario

    a, b, c = make_scenario.make_scenario(5), make_scenario.make_scenario(5), make_scenario.make_scenario(6)
    assert a == b and a != c
    out = tmp_path / "gen.yaml"
    assert make_scenario.main(["--seed", "5", "--rocks", "medium", "--out", str(out)]) == 0
    scenario = load_scenario(out)
    assert abs(scenario.start_goal_distance_m - 345.0) < 1e-6
    field = scenario.rock_fields[0]
    xs = [p[0] for p in field.polygon]
    ys = [p[1] for p in field.polygon]
    # the field lies between start and goal and straddles the straight route (y = start.y)
    assert scenario.start.x < min(xs) < max(xs) < scenario.goal[0]
    assert min(ys) < scenario.start.y < max(ys)


def test_aggregate_mean_std_rates_and_csv_round_trip(tmp_path):
    rows = [dict(scenario="s", method="m", seed=k, reached=int(k != 2), stuck=int(k == 2), true_cost=float(k),
                 perceived_cost=2.0 * k, collisions=k, time_s=10.0, distance_m=100.0 + k, replans=1,
                 cycle_p95_ms=50.0, cycle_p50_ms=40.0, outcome="reached", wall_s=1.0) for k in range(4)]
    table = aggregate(rows)
    assert len(table) == 1
    e = table[0]
    assert e["n"] == 4 and e["success_rate"] == 0.75 and e["stuck_rate"] == 0.25
    assert e["true_cost_mean"] == 1.5 and math.isclose(e["true_cost_std"], np.std([0, 1, 2, 3], ddof=1))
    assert e["true_cost_reached_mean"] == (0 + 1 + 3) / 3 and e["distance_m_reached_mean"] == (100 + 101 + 103) / 3
    path = tmp_path / "runs.csv"
    write_csv(rows, path)
    header = path.read_text().splitlines()[0].split(",")
    assert tuple(header) == COLUMNS
    back = read_csv(path)
    assert [r["seed"] for r in back] == [0, 1, 2, 3] and back[3]["distance_m"] == 103.0
    assert "| s | m | 4 | 75% | 25% |" in markdown_table(table)


def test_a_goal_proven_unreachable_is_a_failure_of_the_method_not_a_crash():
    base = dict(scenario="s", method="m", stuck=0, true_cost=1.0, collisions=0, distance_m=10.0)
    rows = [dict(base, seed=0, reached=1, outcome="reached"), dict(base, seed=1, reached=0, outcome="rejected_goal"),
            dict(base, seed=2, reached=0, outcome="crashed")]
    (e,) = aggregate(rows)
    assert e["n"] == 2 and e["success_rate"] == 0.5 and e["stuck_rate"] == 0.0 and e["failed"] == 1


def test_resume_skips_only_runs_finished_in_this_checkout(tmp_path):
    import json

    import run_experiment

    def run_dir(name, summary=None, log=True):
        d = tmp_path / name
        d.mkdir()
        if summary is not None:
            (d / "summary.json").write_text(summary if isinstance(summary, str) else json.dumps(summary))
        if log:
            (d / "launch.log").write_text("...")
        return d

    assert run_experiment.finished_here(run_dir("done", {"outcome": "stuck"}))
    # a committed summary (no launch log: logs are not committed) is re-run, not reused
    assert not run_experiment.finished_here(run_dir("cloned", {"outcome": "reached"}, log=False))
    assert not run_experiment.finished_here(run_dir("crashed", {"outcome": "crashed"}))
    assert not run_experiment.finished_here(run_dir("killed_mid_write", '{"outcome": "rea'))
    assert not run_experiment.finished_here(run_dir("never_started", None))


def test_wall_time_groups_give_each_site_and_profile_its_medians_and_maximum():
    from nerf_nav.experiment.aggregate import wall_time_groups

    def run(site, profile, wall, frames, outcome="reached"):
        return {"site": site, "profile": profile, "wall_s": wall, "frames": frames, "cycle_p95_ms": frames / 2.0,
                "outcome": outcome, "load_1min_before": wall / 100.0}

    runs = [run("b", "default", 10.0, 100), run("b", "default", 30.0, 100, "stuck"), run("b", "default", 20.0, 400),
            run("a", "perception", 50.0, 250), {**run("a", "perception", 0.0, 0, "crashed"), "wall_s": None}]
    a, b = wall_time_groups(runs)
    assert (a["site"], a["profile"], a["runs"], a["outcomes"], a["wall_max_s"]) == ("a", "perception", 1, ["reached"],
                                                                                   50.0)
    assert b["runs"] == 3 and b["outcomes"] == ["reached", "reached", "stuck"]
    assert (b["wall_median_s"], b["wall_max_s"], b["frames_median"]) == (20.0, 30.0, 100.0)
    assert b["wall_per_frame_ms"] == 100.0  # per-run ratios 100, 300 and 50 ms: the median, not a ratio of medians
    assert b["cycle_p95_ms_median"] == 50.0 and b["load_1min_before_max"] == 0.3

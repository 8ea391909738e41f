"""The CI version of the paper's experiment: the quick spec (config/experiments/quick.yaml:
the tiny sites, three paired seeds each, 1 s cycles from tiny_cycle.yaml) through
scripts/run_experiment.py, every run a task on a 2-worker Dask LocalCluster and the
real graph. Asserts the paper's qualitative result:
- medium rocks (site `tiny`): the baseline gets stuck in every seed, NeRF replanning
  reaches the goal in most (measured: 2 of 3; one seed is not enough, the outcome of a
  single seed on the 27 m approach flips with small changes);
- small rocks (`tiny_small_rocks`): NeRF replanning has the lower true cost (measured:
  27 / 24 / 15 vs the baseline's 61 / 51 / 44). On the full site it is lower on average
  but not in every seed (README, "The experiment"), so here the mean over the three
  seeds and at least two of them must be lower.
And the sweep's own contract: a row per run with the map's hash, two workers, each
concurrent run in its own ROS domain, resume keeps every finished run. And the graph's:
in every run every node exited 0, and every run's bag ends with the terminal
/rover/status that its summary reports."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nerf_nav.bag.reader import iter_messages
from nerf_nav.experiment.aggregate import read_csv
from nerf_nav.launch.monitor import OUTCOMES
from support.exits import unclean_exits

pytestmark = pytest.mark.system

#: Wall limit of one sweep: the quick spec's 12 runs (600 s each at most, 2 at a time) and
#: a tiny map build, with room for a loaded host.
SWEEP_TIMEOUT_S = 2400


@pytest.mark.timeout(2 * SWEEP_TIMEOUT_S + 60)  # the sweep, then its resume
def test_quick_experiment_reproduces_the_papers_result(tmp_path, repo_root):
    out = tmp_path / "experiment"

    def experiment():
        cmd = [sys.executable, str(repo_root / "scripts" / "run_experiment.py"), "--spec", "quick", "--jobs", "2",
               "--out", str(out)]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=SWEEP_TIMEOUT_S)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        return proc.stdout + proc.stderr

    first = experiment()
    assert "LocalCluster of 2 workers" in first
    assert "0 runs to do, 12 finished runs kept" in experiment()  # resumed: the finished runs are kept
    rows = read_csv(out / "runs.csv")
    assert len(rows) == 12
    # every row names its map; both workers ran runs; overlapping runs had their own domains
    assert all(len(r["map_hash"] or "") == 16 and r["set"] == "tune" for r in rows)
    assert {len({r["map_hash"] for r in rows if r["scenario"] == s}) for s in ("tiny", "tiny_small_rocks")} == {1}
    assert len({r["worker"] for r in rows}) == 2
    runs = [json.loads(p.read_text()) for p in (out / "runs").glob("*/summary.json")]
    assert all(json.loads(r["map_build"]) and r["map_train_seed"] is not None for r in rows)
    tiny_hash = next(r["map_hash"] for r in rows if r["scenario"] == "tiny")
    assert all(s["map_hash"] == tiny_hash for s in runs if s["scenario"] == "tiny")
    assert len({r["domain_id"] for r in rows}) >= 2
    # every node exited 0 (or hung in its DDS teardown, named); every bag holds its run's outcome as its last status
    assert len(runs) == 12
    for summary in runs:
        assert not unclean_exits(summary), unclean_exits(summary)
        statuses = [msg for _t, _ts, msg in iter_messages(summary["bag"], ["/rover/status"])]
        assert statuses, summary["bag"]
        assert OUTCOMES.get(statuses[-1].state) == summary["outcome"], (summary["bag"], statuses[-1])
    table = (out / "table.md").read_text()
    assert "| tiny_small_rocks | krr_nerf | none | 3 |" in table and "McNemar" in table
    timing = json.loads((out / "timing.json").read_text())
    assert timing["runs_done"] == 12 and timing["slots"] == 2 and timing["runs_per_core_hour"] > 0
    # the resume ran nothing, so the file is the first sweep's: one piece, the whole spec
    assert [(p["scope"], p["runs_done"]) for p in timing["pieces"]] == [("whole spec", 12)], timing["pieces"]
    # the paper's qualitative result
    medium = {(r["method"], r["seed"]): r for r in rows if r["scenario"] == "tiny"}
    base = [medium[("none", s)] for s in (0, 1, 2)]
    ours = [medium[("krr_nerf", s)] for s in (0, 1, 2)]
    assert all(r["stuck"] == 1 and r["reached"] == 0 for r in base), [(r["outcome"], r["time_s"]) for r in base]
    assert sum(r["reached"] for r in ours) >= 2, [r["outcome"] for r in ours]
    small = {(r["method"], r["seed"]): r for r in rows if r["scenario"] == "tiny_small_rocks"}
    small_base = [small[("none", s)] for s in (0, 1, 2)]
    small_ours = [small[("krr_nerf", s)] for s in (0, 1, 2)]
    assert all(r["reached"] == 1 and r["replans"] == 0 for r in small_base), small_base  # passable, fixed plan
    assert all(r["reached"] == 1 and r["replans"] >= 1 for r in small_ours), small_ours
    cost_base = [r["true_cost"] for r in small_base]
    cost_ours = [r["true_cost"] for r in small_ours]
    assert sum(cost_ours) < sum(cost_base), (cost_ours, cost_base)
    assert sum(o < b for o, b in zip(cost_ours, cost_base)) >= 2, (cost_ours, cost_base)
    assert "| tiny | none | 3 | 0% | 100% | 0-56% |" in table  # Wilson interval of 0/3

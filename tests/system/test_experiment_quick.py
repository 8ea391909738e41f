"""The CI version of the paper's experiment (issue 8): the small tiny sites, three seeds
each, through scripts/run_experiment.py and the real graph (1 s cycles, see
tiny_cycle.yaml). Asserts the paper's qualitative result:
- medium rocks (site `tiny`): the baseline gets stuck in every seed, NeRF replanning
  reaches the goal in most (measured: 2 of 3; one seed is not enough, the outcome of a
  single seed on the 27 m approach flips with small changes);
- small rocks (`tiny_small_rocks`): NeRF replanning has the lower true cost (measured:
  27 / 24 / 15 vs the baseline's 61 / 51 / 44). On the full site it is lower on average
  but not in every seed (README, "The experiment"), so here the mean over the three
  seeds and at least two of them must be lower."""
from __future__ import annotations

import subprocess
import sys

import pytest

from nerf_nav.experiment.aggregate import read_csv

pytestmark = pytest.mark.system


def test_quick_experiment_reproduces_the_papers_result(tmp_path, repo_root):
    out = tmp_path / "experiment"

    def experiment(scenario):
        cmd = [sys.executable, str(repo_root / "scripts" / "run_experiment.py"), "--scenarios", scenario,
               "--methods", "none", "krr_nerf", "--seed-list", "0", "1", "2", "--out", str(out),
               "--map-preset", "tiny", "--timeout-s", "600", "--jobs", "2",
               "--params", str(repo_root / "tests" / "system" / "tiny_cycle.yaml")]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        return proc.stdout

    experiment("tiny")  # medium rocks
    experiment("tiny_small_rocks")
    assert "[experiment] 0 runs to do" in experiment("tiny")  # resumed: the finished runs are kept
    rows = read_csv(out / "runs.csv")
    assert len(rows) == 12
    medium = {(r["method"], r["seed"]): r for r in rows if r["scenario"] == "tiny"}
    base = [medium[("none", s)] for s in (0, 1, 2)]
    ours = [medium[("krr_nerf", s)] for s in (0, 1, 2)]
    assert all(r["stuck"] == 1 and r["reached"] == 0 for r in base)
    assert sum(r["reached"] for r in ours) >= 2, [r["outcome"] for r in ours]
    small = {(r["method"], r["seed"]): r for r in rows if r["scenario"] == "tiny_small_rocks"}
    small_base = [small[("none", s)] for s in (0, 1, 2)]
    small_ours = [small[("krr_nerf", s)] for s in (0, 1, 2)]
    assert all(r["reached"] == 1 and r["replans"] == 0 for r in small_base)  # passable field, fixed plan
    assert all(r["reached"] == 1 and r["replans"] >= 1 for r in small_ours)
    cost_base = [r["true_cost"] for r in small_base]
    cost_ours = [r["true_cost"] for r in small_ours]
    assert sum(cost_ours) < sum(cost_base), (cost_ours, cost_base)
    assert sum(o < b for o, b in zip(cost_ours, cost_base)) >= 2, (cost_ours, cost_base)
    table = (out / "table.md").read_text()
    assert "| tiny | none | 3 | 0% | 100% |" in table

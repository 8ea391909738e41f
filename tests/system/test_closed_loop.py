"""The whole graph, closed loop, on the tiny scenario (the end-to-end test).

One launcher run (lockstep, method krr_nerf) is shared by the checks below:
the mission ends on its own, the plan was re-routed after the hazard was seen,
the bag is complete and zero-loss, the topic contract holds while it runs, and a
sensor re-run of the bag reproduces /cmd_vel.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest
from nerf_nav_msgs.msg import RoverStatus

from nerf_nav.bag.reader import iter_messages, summarize
from support.exits import unclean_exits
from support.maps import BUILD_TIMEOUT_S
from support.ros_graph import next_domain_id

#: wall-clock limits [s], sized for 2 shared cores: the tiny mission (start-up ~30 s, ~1 min of
#: lockstep frames) and the sensor re-run of its bag; each test's pytest timeout covers its waits.
MISSION_TIMEOUT_S = 300
LAUNCH_TIMEOUT_S = MISSION_TIMEOUT_S + 240  # + graph start-up (--startup-timeout-s 180) and shutdown
RERUN_TIMEOUT_S = 420
#: whichever test of the module runs first (the whole module, or any one test on its own) runs the
#: module fixture's map build and mission inside its own timeout, so every test's covers them
FIXTURE_TIMEOUT_S = BUILD_TIMEOUT_S + LAUNCH_TIMEOUT_S + 60

pytestmark = [pytest.mark.system, pytest.mark.timeout(FIXTURE_TIMEOUT_S)]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory, repo_root, tiny_map):
    out = tmp_path_factory.mktemp("tiny_run")
    bag = out / "bag"
    cmd = [sys.executable, str(repo_root / "scripts" / "launch.py"), "--scenario", "tiny.yaml",
           "--method", "krr_nerf", "--record", str(bag), "--run-dir", str(out / "run"),
           "--domain-id", str(next_domain_id()), "--timeout-s", str(MISSION_TIMEOUT_S), "--quiet",
           "--params", str(repo_root / "tests" / "system" / "tiny_cycle.yaml")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=LAUNCH_TIMEOUT_S)
    summary_file = out / "run" / "summary.json"
    assert proc.returncode == 0, f"launcher failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return {"summary": json.loads(summary_file.read_text()), "bag": bag, "stdout": proc.stdout, "out": out}


def test_closed_loop_completes_the_mission(tiny_run):
    """The mission ends on its own (goal or a rock), not by the sim-time budget. Whether the
    rover gets around the field is an outcome measured over seeds by
    tests/system/test_experiment_quick.py (seed 0 here is one of the tiny site's
    stuck seeds with the current defaults)."""
    s = tiny_run["summary"]
    assert s["outcome"] in ("reached", "stuck"), s["message"]
    assert s["reached"] != s["stuck"]
    assert s["distance_m"] > 25.0  # it drove to the field (27 m away), not stopped at the start
    assert ("REACHED" if s["reached"] else "STUCK") in tiny_run["stdout"]


def test_closed_loop_every_node_exits_cleanly(tiny_run):
    """Every node exits 0 when the launcher stops the graph (SIGINT), and none is a failure (a node
    hung in its DDS teardown after its messages were delivered is named, not failed)."""
    s = tiny_run["summary"]
    assert not unclean_exits(s), unclean_exits(s)
    assert s["node_failures"] == []


def test_closed_loop_replans_after_seeing_the_hazard(tiny_run):
    """The plan changed shape during the run (the prior plan crossed the rock field)."""
    plans = [m for _, _, m in iter_messages(tiny_run["bag"], ["/plan"]) if m.poses]
    assert len(plans) >= 2
    first = [(p.pose.position.x, p.pose.position.y) for p in plans[0].poses]
    changed = [p for p in plans[1:] if [(q.pose.position.x, q.pose.position.y) for q in p.poses][-1] == first[-1]
               and len(p.poses) != len(first)]
    assert changed, "the global plan never changed"
    assert tiny_run["summary"]["replans"] >= 1


def test_closed_loop_bag_is_complete_and_zero_loss(tiny_run):
    s = summarize(tiny_run["bag"])
    counts = {t.name: t.count for t in s.topics}
    frames = tiny_run["summary"]["frames"]
    assert frames > 3
    for topic in ("/stereo/left/image_rect", "/stereo/right/image_rect", "/odom"):
        assert counts[topic] >= frames, f"{topic}: {counts[topic]} recorded, {frames} frames published"
    # The frame that ends the mission (goal or rock) may go unanswered: the launcher stops
    # the graph on that frame's terminal status while the planning chain still works on it
    # (a race seen in CI); every earlier frame has its costmap and its command.
    for topic in ("/local_costmap", "/cmd_vel_stamped"):
        assert counts[topic] >= frames - 1, f"{topic}: {counts[topic]} recorded, {frames} frames published"
    statuses = [m for _, _, m in iter_messages(tiny_run["bag"], ["/rover/status"])]
    assert statuses[-1].frames == frames
    # the recorder stops last and drains: the bag ends with the run's terminal status
    outcome_state = {"reached": RoverStatus.STATE_GOAL_REACHED, "stuck": RoverStatus.STATE_STUCK,
                     "timeout": RoverStatus.STATE_TIMEOUT}[tiny_run["summary"]["outcome"]]
    assert statuses[-1].state == outcome_state, (statuses[-1].state, statuses[-1].message)
    assert counts["/goal_pose"] == 1 and counts["/global_costmap/clusters"] >= 1
    info = json.loads((tiny_run["bag"] / "nerf_nav_run.json").read_text())
    assert info["method"] == "krr_nerf"


@pytest.mark.timeout(FIXTURE_TIMEOUT_S + RERUN_TIMEOUT_S + 120)
def test_closed_loop_bag_info_and_rerun_reproduce_commands(tiny_run, repo_root):
    info = subprocess.run([sys.executable, str(repo_root / "scripts" / "bag_info.py"), str(tiny_run["bag"])],
                          capture_output=True, text=True, timeout=60)
    assert info.returncode == 0 and "/cmd_vel_stamped" in info.stdout
    rerun = subprocess.run([sys.executable, str(repo_root / "scripts" / "replay.py"), str(tiny_run["bag"]),
                            "--rerun", "--domain-id", str(next_domain_id()),
                            "--log-dir", str(tiny_run["out"] / "rerun")],
                           capture_output=True, text=True, timeout=RERUN_TIMEOUT_S)
    assert rerun.returncode == 0, rerun.stdout[-2000:] + rerun.stderr[-2000:]
    assert "MATCH" in rerun.stdout

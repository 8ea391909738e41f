"""The launched graph while it runs: topic contract, a NeRF server killed mid-run,
and Ctrl-C or SIGTERM to the launcher ending everything with a valid bag."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from nerf_nav_msgs.msg import RoverStatus

from nerf_nav.bag.reader import summarize
from nerf_nav.launch.processes import stop_process
from nerf_nav.nodes import qos
from support.maps import BUILD_TIMEOUT_S
from support.ros_graph import wait_until
from support.tests_contract import check_contract

pytestmark = pytest.mark.system

#: wall-clock waits [s], sized for 2 shared cores (measured: the graph is up and driving within
#: ~20 s, the whole crawl mission of _crawl_params takes well under a minute)
START_WAIT_S = 240  # > the launcher's --startup-timeout-s (180 s)
FRAMES_WAIT_S = 120
MISSION_WAIT_S = 300


def _launch(repo_root: Path, out: Path, domain_id: int, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, str(repo_root / "scripts" / "launch.py"), "--scenario", "tiny.yaml",
           "--run-dir", str(out / "run"), "--record", str(out / "bag"), "--domain-id", str(domain_id),
           "--timeout-s", "600", "--quiet", *extra]
    log = open(out / "launch.log", "wb")  # noqa: SIM115 - closed with the process
    # SIGINT back to its default in the child: a test runner started in the background
    # (nohup, `&` without job control) ignores SIGINT, the launcher would inherit that,
    # and Python installs no KeyboardInterrupt handler for an ignored SIGINT.
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _node_pids(module: str, domain_id: int) -> list[int]:
    """Pids of processes running `python -m <module>` in ROS domain `domain_id`."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().split(b"\0")
            environ = (entry / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if module.encode() in cmdline and f"ROS_DOMAIN_ID={domain_id}".encode() in environ:
            pids.append(int(entry.name))
    return pids


def _follow_until_running(test_node, launcher: subprocess.Popen, out: Path) -> list:
    """Subscribe to /rover/status and wait until the mission has published two frames."""
    statuses: list = []
    test_node.create_subscription(RoverStatus, "/rover/status", statuses.append, qos.RELIABLE)
    wait_until(lambda: len(statuses) >= 2 or launcher.poll() is not None, START_WAIT_S, test_node.spin,
               "the run to start")
    assert launcher.poll() is None, _log(out)
    return statuses


def _log(out: Path) -> str:
    return (out / "launch.log").read_text(errors="replace")[-4000:]


@pytest.mark.timeout(BUILD_TIMEOUT_S + START_WAIT_S + 60 + FRAMES_WAIT_S + MISSION_WAIT_S + 60)  # + the contract's 60 s
def test_running_graph_honours_contract_and_survives_nerf_server_death(ros_graph, test_node, tmp_path, repo_root,
                                                                       tiny_map):
    launcher = _launch(repo_root, tmp_path, ros_graph.domain_id, "--params", _crawl_params(tmp_path))
    try:
        statuses = _follow_until_running(test_node, launcher, tmp_path)
        check_contract(test_node, test_node.spin,
                       {"sim_node", "stereo_costmap", "costmap_updater", "global_planner", "arc_selector",
                        "launcher"})
        # Kill the NeRF server: the updater holds the feature raster, the run goes on.
        pids = _node_pids("nerf_nav.nodes.nerf_server_node", ros_graph.domain_id)
        assert pids, "nerf_server process not found"
        for pid in pids:
            os.kill(pid, signal.SIGKILL)
        frames_at_kill = statuses[-1].frames
        wait_until(lambda: statuses[-1].frames >= frames_at_kill + 3 or launcher.poll() is not None, FRAMES_WAIT_S,
                   test_node.spin, "frames after the NeRF server died")
        assert launcher.poll() is None, _log(tmp_path)
        # The mission runs to its end; the launcher reports the dead node (exit 2).
        code = launcher.wait(timeout=MISSION_WAIT_S)
    finally:
        stop_process(launcher)
    assert code == 2, _log(tmp_path)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] in ("reached", "stuck", "timeout"), summary
    # the killed server is the only failure: every other node exited 0 when the graph stopped
    assert summary["node_failures"] == ["nerf_server"] and "nerf_server" in summary["message"]
    assert list(summary["exit_failures"]) == ["nerf_server"], summary["exit_codes"]
    assert summary["frames"] >= frames_at_kill + 3
    assert "continues on the last map" in _log(tmp_path)
    assert summarize(tmp_path / "bag").message_count > 0  # bag closed and readable


def _crawl_params(out: Path) -> str:
    """The rover crawls, so the mission (ended by a 400 s sim-time budget, 200 frames) is
    still running when the test acts on it; a tiny-site mission at full speed can end
    within seconds of its first frames."""
    path = out / "crawl.yaml"
    path.write_text("arc_selector:\n  ros__parameters:\n    v_m_s: 0.05\n"
                    "sim_node:\n  ros__parameters:\n    max_sim_time_s: 400.0\n")
    return str(path)


@pytest.mark.timeout(BUILD_TIMEOUT_S + START_WAIT_S + 120)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_to_launcher_stops_graph_and_closes_bag(ros_graph, test_node, tmp_path, repo_root, tiny_map, sig):
    launcher = _launch(repo_root, tmp_path, ros_graph.domain_id, "--params", _crawl_params(tmp_path))
    try:
        statuses = _follow_until_running(test_node, launcher, tmp_path)
        launcher.send_signal(sig)
        code = launcher.wait(timeout=60)
    finally:
        stop_process(launcher)
    assert code == 130, _log(tmp_path)
    time.sleep(0.5)
    for module in ("sim_node", "stereo_costmap_node", "nerf_server_node", "recorder_node"):
        assert not _node_pids(f"nerf_nav.nodes.{module}", ros_graph.domain_id), f"{module} still running"
    s = summarize(tmp_path / "bag")
    assert {t.name for t in s.topics} >= {"/rover/status", "/odom", "/cmd_vel"}
    assert s.message_count > 0
    # stopped mid-run (mid-callback, for the nodes busy with a frame): every node exits 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "interrupted"
    assert len(summary["exit_codes"]) == 7 and summary["exit_failures"] == {}, summary["exit_codes"]

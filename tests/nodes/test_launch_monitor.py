"""The launcher's readiness check (nerf_nav.launch.monitor) against nodes of this process, and
scripts/launch.py's run_mission end to end with stand-in children (its exit statuses and summary)."""
import rclpy
from nav_msgs.msg import Odometry

from nerf_nav.launch.monitor import RunMonitor
from nerf_nav.nodes import qos
from support.ros_graph import wait_until


def _lacking_until_subscribed(test_node, name: str, check_lacking) -> None:
    """A stand-in node `name` appears; `check_lacking(missing)` holds before it subscribes
    /odom; once it has, "<name> on /odom" is no longer missing."""
    monitor = RunMonitor(goal_xy=(1.0, 0.0), context=test_node.context)
    node = rclpy.create_node(name, context=test_node.context)
    try:
        wait_until(lambda: name in monitor.get_node_names(), 30, test_node.spin, "the node")
        lacking = monitor.missing([name])
        assert f"{name} on /odom" in lacking
        check_lacking(lacking)
        node.create_subscription(Odometry, "/odom", lambda _msg: None, qos.RELIABLE)
        wait_until(lambda: f"{name} on /odom" not in monitor.missing([name]), 30, test_node.spin,
                   "the subscription seen")
    finally:
        node.destroy_node()
        monitor.destroy_node()


def test_ready_only_once_frame_subscribers_are_subscribed(ros_graph, test_node):
    # A node is visible before its start-up is done (the planner compiles A* first); the goal
    # (and with it frame 0, on volatile topics) must wait for the node's subscriptions.
    def check(lacking):
        assert not any(item.startswith("arc_selector") for item in lacking)  # not part of this graph
    _lacking_until_subscribed(test_node, "global_planner", check)


def test_ready_only_once_the_recorder_subscribes_every_volatile_topic(ros_graph, test_node):
    # frames published before the recorder's subscriptions exist are not in the bag (a CI run
    # lost frames 0-3 that way): the recorder counts like a subscriber of every volatile topic
    def check(lacking):
        assert "recorder on /stereo/left/image_rect" in lacking
        assert "recorder on /plan" not in lacking  # latched: the bag gets it on subscription
    _lacking_until_subscribed(test_node, "recorder", check)


class _StandInChild:
    def __init__(self, name, code):
        self.name, self.proc = name, type("Proc", (), {"returncode": code})()

    def log_tail(self, n=30):
        return f"<{self.name} log>"


def _run_mission(tmp_path, monkeypatch, domain_id, die=None):
    """scripts/launch.py's run_mission with stand-in children (no processes): the monitor is
    the real RunMonitor node with readiness granted and the run reached after a few spins."""
    import signal
    from types import SimpleNamespace

    from nerf_nav.launch import mission
    from nerf_nav.launch import monitor as monitor_module

    class Group:
        def __init__(self, domain_id, log_dir):
            self.started, self.turn = [], 0

        def start_python(self, name, argv):
            self.started.append(name)

        def dead(self):
            self.turn += 1
            return [_StandInChild(die, -9)] if die and self.turn >= 2 else []

        def stop_all(self, grace_s):
            return {name: (-9 if name == die else 0) for name in self.started}

        def cpu_seconds(self):
            return {name: 0.5 for name in self.started if name != die}

    class Monitor(monitor_module.RunMonitor):
        spins = 0

        def missing(self, names):
            return []

        def send_goal(self):
            pass

        @property
        def finished(self):
            Monitor.spins += 1
            if Monitor.spins > 5:
                self.result.outcome = "reached"
            return Monitor.spins > 5

    monkeypatch.setattr(mission, "ProcessGroup", Group)
    monkeypatch.setattr(monitor_module, "RunMonitor", Monitor)
    monkeypatch.setattr(mission, "map_identity_or_unknown",
                        lambda path: {"map_hash": None, "train_seed": None, "build": None})
    map_path = tmp_path / "tiny.nerfmap"
    map_path.write_text("stand-in")
    args = SimpleNamespace(scenario="tiny.yaml", method="krr_nerf", seed=None, lockstep=True, map=map_path,
                           map_preset=None, run_dir=tmp_path / "run", record=None, no_record=True, params=None,
                           domain_id=domain_id, startup_timeout_s=30.0, timeout_s=60.0, respawn=False, quiet=True)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return mission.run_mission(args)
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)


def test_run_mission_reached_writes_summary_and_exits_0(ros_graph, tmp_path, monkeypatch, capsys):
    import json

    assert _run_mission(tmp_path, monkeypatch, ros_graph.domain_id) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "reached" and summary["bag"] is None
    assert summary["node_failures"] == [] and summary["exit_failures"] == {} and len(summary["exit_codes"]) == 6
    cpu = summary["node_cpu_s"]  # each node's CPU seconds at the mission's end, and the launcher's own
    assert set(cpu) == set(summary["exit_codes"]) | {"launch"} and cpu["launch"] > 0, cpu
    out = capsys.readouterr().out
    assert "[launch] graph ready: sending the goal" in out and "[launch] REACHED: time" in out


def test_run_mission_nerf_server_death_goes_on_and_exits_2(ros_graph, tmp_path, monkeypatch, capsys):
    import json

    assert _run_mission(tmp_path, monkeypatch, ros_graph.domain_id, die="nerf_server") == 2
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "reached"
    assert summary["node_failures"] == ["nerf_server"] and "nerf_server" in summary["message"]
    assert list(summary["exit_failures"]) == ["nerf_server"]
    assert "continues on the last map" in capsys.readouterr().out


def test_run_mission_critical_death_is_a_crash_exit_2(ros_graph, tmp_path, monkeypatch, capsys):
    import json

    assert _run_mission(tmp_path, monkeypatch, ros_graph.domain_id, die="global_planner") == 2
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "crashed" and summary["message"].startswith("global_planner crashed")
    assert "[launch] node global_planner crashed (exit -9)" in capsys.readouterr().err

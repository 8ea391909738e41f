"""The mission launcher's policies (nerf_nav.launch.mission) without a ROS graph: readiness,
deaths during the run, exit statuses, summary and run-info files."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path
from types import SimpleNamespace

import pytest

from nerf_nav.launch import mission
from nerf_nav.launch.mission import ChildCrashed, account_failures, death_action, follow_mission, wait_ready


class FakeClock:
    def __init__(self, step: float = 1.0):
        self.t, self.step = 0.0, step

    def __call__(self) -> float:
        self.t += self.step
        return self.t


class FakeChild:
    def __init__(self, name: str, code: int = -9):
        self.name, self.proc = name, SimpleNamespace(returncode=code)

    def log_tail(self, n: int = 30) -> str:
        return f"<{self.name} log>"


class FakeGroup:
    def __init__(self, dead_after: dict[int, list[FakeChild]] | None = None):
        self.dead_after, self.turn, self.restarted = dead_after or {}, 0, []

    def dead(self):
        self.turn += 1
        return [c for t, cs in self.dead_after.items() if self.turn >= t for c in cs if c.name not in self.restarted]

    def restart(self, child):
        self.restarted.append(child.name)


class FakeMonitor:
    def __init__(self, ready_after: int = 0, finish_after: int | None = None):
        self.ready_after, self.finish_after, self.calls, self.turns = ready_after, finish_after, 0, 0
        self.result = SimpleNamespace(time_s=1.5, message="", outcome="running")
        self.goal_sent = False

    def missing(self, names):
        self.calls += 1
        return [] if self.calls > self.ready_after else list(names)

    def send_goal(self):
        self.goal_sent = True

    @property
    def finished(self) -> bool:
        self.turns += 1
        return self.finish_after is not None and self.turns > self.finish_after

    def progress_line(self) -> str:
        return "progress"


def _noop(*_a):
    pass


def test_death_policy():
    assert death_action("nerf_server", respawn=False, failed=[]) == "continue"
    assert death_action("nerf_server", respawn=False, failed=["nerf_server"]) == "ignore"
    assert death_action("sim_node", respawn=False, failed=[]) == "crash"
    assert death_action("sim_node", respawn=True, failed=[]) == "respawn"
    assert death_action("recorder", respawn=True, failed=[]) == "crash"  # never respawned
    assert mission.NON_CRITICAL == ("nerf_server",)


def test_wait_ready_true_once_nothing_is_missing():
    monitor = FakeMonitor(ready_after=3)
    assert wait_ready(monitor, FakeGroup(), ["a", "b"], 100.0, _noop, _noop, FakeClock())
    assert monitor.calls == 4


def test_wait_ready_times_out_with_the_missing_names(capsys):
    assert not wait_ready(FakeMonitor(ready_after=10**6), FakeGroup(), ["sim_node"], 5.0, _noop, _noop, FakeClock())
    assert "[launch] graph not ready after 5 s; missing: ['sim_node']" in capsys.readouterr().err


def test_wait_ready_a_death_during_startup_is_a_crash_even_non_critical():
    with pytest.raises(ChildCrashed) as exc:
        wait_ready(FakeMonitor(ready_after=10), FakeGroup({2: [FakeChild("nerf_server")]}), ["x"], 100.0, _noop,
                   _noop, FakeClock())
    assert exc.value.child.name == "nerf_server"


def test_wait_ready_stops_on_a_signal():
    def check_stop():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        wait_ready(FakeMonitor(ready_after=10), FakeGroup(), ["x"], 100.0, _noop, check_stop, FakeClock())


def _follow(monitor, group, failed, **kw):
    opts = dict(respawn=False, timeout_s=1000.0, quiet=True, spin=_noop, check_stop=_noop, clock=FakeClock())
    opts.update(kw)
    return follow_mission(monitor, group, failed, **opts)


def test_follow_mission_non_critical_death_is_reported_once_and_the_run_goes_on(capsys):
    monitor, failed = FakeMonitor(finish_after=6), []
    assert _follow(monitor, FakeGroup({2: [FakeChild("nerf_server")]}), failed) is None
    assert monitor.goal_sent and failed == ["nerf_server"]
    out = capsys.readouterr().out
    assert out.startswith("[launch] graph ready: sending the goal\n")
    assert out.count("the run continues on the last map") == 1 and "nerf_server died (exit -9) at t=1.5 s" in out


def test_follow_mission_critical_death_crashes():
    with pytest.raises(ChildCrashed) as exc:
        _follow(FakeMonitor(finish_after=10), FakeGroup({3: [FakeChild("global_planner")]}), [])
    assert exc.value.child.name == "global_planner"


def test_follow_mission_respawns_with_respawn(capsys):
    group = FakeGroup({2: [FakeChild("arc_selector", 1)]})
    assert _follow(FakeMonitor(finish_after=5), group, [], respawn=True) is None
    assert group.restarted == ["arc_selector"]
    assert "[launch] arc_selector died (exit 1); respawning" in capsys.readouterr().out


def test_follow_mission_wall_clock_limit_is_a_timeout():
    monitor = FakeMonitor(finish_after=None)
    assert _follow(monitor, FakeGroup(), [], timeout_s=10.0) == "timeout"
    assert monitor.result.message == "wall-clock limit 10 s reached"


def test_follow_mission_progress_lines_unless_quiet(capsys):
    _follow(FakeMonitor(finish_after=4), FakeGroup(), [], quiet=False, clock=FakeClock(step=3.0))
    assert "[launch] progress" in capsys.readouterr().out


def _result(outcome="reached", message=""):
    return SimpleNamespace(outcome=outcome, message=message)


def test_exit_status_policy():
    all_ok = {"sim_node": 0, "recorder": 0}
    assert account_failures(_result(), 0, [], all_ok) == (0, {})
    assert account_failures(_result("rejected_goal"), 0, [], all_ok)[0] == 4
    assert account_failures(_result("crashed"), 2, [], all_ok)[0] == 2
    assert account_failures(_result("interrupted"), 130, [], {"sim_node": -2})[0] == 130  # the first status wins
    # the NeRF server died during the run (and exited non-zero): one failure, exit 2
    result, failed = _result(), ["nerf_server"]
    status, exit_failures = account_failures(result, 0, failed, {"nerf_server": -9, "sim_node": 0})
    assert (status, exit_failures, failed) == (2, {"nerf_server": -9}, ["nerf_server"])
    assert result.message == "died during the run: ['nerf_server']"
    # a node with a non-zero exit at shutdown
    result, failed = _result(message="goal reached"), []
    status, exit_failures = account_failures(result, 0, failed, {"global_planner": 1, "sim_node": None})
    assert status == 2 and failed == ["global_planner", "sim_node"]
    assert result.message == "goal reached; non-zero exit: global_planner=1, sim_node=None"


def test_a_node_hung_in_its_dds_teardown_is_named_not_failed(tmp_path):
    from nerf_nav.launch.mission import teardown_hangs
    from nerf_nav.nodes.shutdown import DESTROYED, FLUSHED, TEARDOWN_STARTED

    logs = {"sim_node": f"[sim_node] {FLUSHED} in 0.1 s\n[sim_node] {TEARDOWN_STARTED}\n[sim_node] {DESTROYED} in 1 s\n",
            "global_planner": f"[global_planner] {FLUSHED} in 0.1 s\n[global_planner] {TEARDOWN_STARTED}\nThread 0x..\n",
            "costmap_updater": f"[costmap_updater] {FLUSHED} in 0.1 s\n",  # hung before its teardown
            "arc_selector": f"[arc_selector] {TEARDOWN_STARTED}\n"}  # started, but not stopped by us
    children = []
    for name, text in logs.items():
        (tmp_path / f"{name}.log").write_text(text)
        children.append(SimpleNamespace(name=name, log_path=tmp_path / f"{name}.log"))
    children.append(SimpleNamespace(name="recorder", log_path=tmp_path / "missing.log"))  # no log: not hung
    codes = {"sim_node": 0, "global_planner": -9, "costmap_updater": -9, "recorder": 0}
    hung = teardown_hangs(SimpleNamespace(children=children), codes)
    assert hung == ["global_planner"]
    result, failed = _result(message="goal reached"), []
    status, exit_failures = account_failures(result, 0, failed, codes, hung)
    assert (status, exit_failures, failed) == (2, {"costmap_updater": -9}, ["costmap_updater"])
    assert account_failures(_result(), 0, [], {"sim_node": 0, "global_planner": -9}, ["global_planner"]) == (0, {})
    assert teardown_hangs(SimpleNamespace(), codes) == []  # a group without children: skipped, never raises


def test_summary_keys_and_run_info(tmp_path):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    params = tmp_path / "over.yaml"
    params.write_text("sim_node: {ros__parameters: {max_sim_time_s: 5.0}}\n")
    ident = {"map_hash": "abc", "train_seed": 3, "build": {"train_config": {"threads": 2}}}
    summary = mission.build_summary(run_name="r", scenario_name="tiny", scenario_file=Path("/s/tiny.yaml"),
                                    method="krr_nerf", seed=None, lockstep=True, map_path=Path("/m.nerfmap"),
                                    ident=ident, bag_path=bag, codes={"sim_node": 0}, exit_failures={},
                                    failed=[], result={"outcome": "reached", "time_s": 1.0})
    assert list(summary) == ["run", "scenario", "scenario_file", "method", "seed", "lockstep", "map", "map_hash",
                             "map_train_seed", "map_build", "bag", "exit_codes", "exit_failures", "teardown_hangs",
                             "node_failures",
                             "node_cpu_s", "outcome", "time_s"]
    assert summary["node_cpu_s"] == {}  # none given
    path = mission.write_summary(tmp_path, summary)
    assert json.loads(path.read_text()) == summary and path == tmp_path / "summary.json"
    mission.write_run_info(bag, summary, ident, "tiny", params)
    info = json.loads((bag / "nerf_nav_run.json").read_text())
    assert info == {"scenario_file": "/s/tiny.yaml", "method": "krr_nerf", "seed": None, "lockstep": True,
                    "map": "/m.nerfmap", "map_hash": "abc",
                    "map_build": {"preset": "tiny", "train_seed": 3, "threads": 2},
                    "params_file": "nerf_nav_params.yaml"}
    assert (bag / "nerf_nav_params.yaml").read_text() == params.read_text()
    # no closed bag (or no bag): no run info
    assert mission.write_run_info(tmp_path / "none", summary, ident, "tiny", None) is None
    assert mission.write_run_info(None, summary, ident, "tiny", None) is None


def test_run_info_without_a_known_map_has_no_recipe(tmp_path):
    (tmp_path / "metadata.yaml").write_text("{}\n")
    summary = {k: None for k in mission.RUN_INFO_KEYS}
    mission.write_run_info(tmp_path, summary, {"map_hash": None, "train_seed": None, "build": None}, "default", None)
    assert json.loads((tmp_path / "nerf_nav_run.json").read_text()) == summary


def test_summary_line_and_run_name():
    result = SimpleNamespace(outcome="reached", time_s=12.34, distance_m=5.0, true_cost=1.0, perceived_cost=2.0,
                             collisions=0, field_collisions=0, replans=3, cycle_p95_ms=40.4)
    assert mission.summary_line(result, Path("/r/summary.json")) == (
        "[launch] REACHED: time 12.3 s, distance 5.0 m, true cost 1.00, perceived cost 2.00, collisions 0 "
        "(0 in rock fields), "
        "replans 3, cycle p95 40 ms -> /r/summary.json")
    now = datetime(2026, 1, 2, 3, 4, 5)
    assert mission.make_run_name(now, "tiny", "krr_nerf", None) == "20260102-030405-tiny-krr_nerf"
    assert mission.make_run_name(now, "tiny", "krr_nerf", 7) == "20260102-030405-tiny-krr_nerf-s7"
    assert mission.launch_nodes(None)[0] == "nerf_server" and "recorder" in mission.launch_nodes(Path("b"))


def test_missing_scenario_is_exit_1(capsys):
    args = SimpleNamespace(scenario="no_such_scenario.yaml", method="krr_nerf", seed=None, lockstep=True, map=None,
                           map_preset=None, run_dir=None, record=None, no_record=False)
    assert mission.run_mission(args) == 1
    assert "[launch] scenario no_such_scenario.yaml not found" in capsys.readouterr().err


def test_mission_module_needs_no_rclpy():
    code = "import sys, nerf_nav.launch.mission, nerf_nav.launch.maps; assert 'rclpy' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def _teardown_script(step: str, timeout_s: float, after: str) -> list[str]:
    code = (f"import time, sys\nfrom nerf_nav.launch.mission import bounded_teardown\n"
            f"bounded_teardown([lambda: {step}], timeout_s={timeout_s})\n{after}\n")
    return [sys.executable, "-c", code]


def test_bounded_teardown_ends_a_hung_teardown_with_exit_1_and_a_traceback():
    t0 = time.monotonic()
    # a step that never returns in time (time.sleep releases the GIL, the C watchdog needs none)
    proc = subprocess.run(_teardown_script("time.sleep(60)", 1.0, "print('returned')"), capture_output=True,
                          text=True, timeout=50)
    assert proc.returncode == 1 and "returned" not in proc.stdout
    assert "Timeout" in proc.stderr and "bounded_teardown" in proc.stderr
    assert time.monotonic() - t0 < 40


def test_bounded_teardown_that_returns_disarms_the_watchdog():
    # the steps return at once; the process then outlives the timeout and exits 0
    proc = subprocess.run(_teardown_script("None", 0.5, "time.sleep(1.5); print('returned')"), capture_output=True,
                          text=True, timeout=50)
    assert proc.returncode == 0 and proc.stdout.strip() == "returned", proc.stderr


def test_bounded_teardown_works_when_sys_stderr_has_no_file_descriptor(monkeypatch):
    import io
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # what pytest's capture and some loggers install
    calls = []
    mission.bounded_teardown([lambda: calls.append(1), lambda: calls.append(2)], timeout_s=5.0)
    assert calls == [1, 2]


def test_process_group_cpu_seconds_counts_running_children_only(tmp_path):
    from nerf_nav.launch.processes import ProcessGroup

    group = ProcessGroup(domain_id=0, log_dir=tmp_path)
    burn = ("import time\nt = time.process_time()\nwhile time.process_time() - t < 0.4:\n    pass\n"
            "print('burnt', flush=True)\ntime.sleep(60)\n")
    busy = group.start_python("busy", ["-c", burn])
    idle = group.start_python("idle", ["-c", "import time; print('up', flush=True); time.sleep(60)"])
    done = group.start_python("done", ["-c", "pass"])
    try:
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and ("burnt" not in busy.log_path.read_text(errors="replace")
                                               or "up" not in idle.log_path.read_text(errors="replace")
                                               or done.alive):
            time.sleep(0.05)
        assert not done.alive, "the short child did not exit in 20 s"
        cpu = group.cpu_seconds()
        assert set(cpu) == {"busy", "idle"}  # an exited child is left out
        assert cpu["busy"] >= 0.35 and cpu["busy"] > cpu["idle"], cpu
    finally:
        group.stop_all(grace_s=2.0)
    assert group.cpu_seconds() == {}


def test_process_cpu_seconds_adds_the_launcher_and_never_raises(capsys):
    class Broken:
        def cpu_seconds(self):
            raise OSError("no /proc")

    class Fine:
        def cpu_seconds(self):
            return {"sim_node": 1.25}

    cpu = mission.process_cpu_seconds(Fine())
    assert cpu["sim_node"] == 1.25 and cpu["launch"] > 0
    cpu = mission.process_cpu_seconds(Broken())  # a figure is missing, the run is not lost
    assert list(cpu) == ["launch"] and "CPU times unknown: no /proc" in capsys.readouterr().err

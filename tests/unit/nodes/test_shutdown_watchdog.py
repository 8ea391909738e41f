"""ShutdownWatchdog's policy without a process: which exit in which stage, nothing once done,
and the log check the launcher uses (the real process cases: tests/nodes/test_node_shutdown_watchdog.py)."""
from __future__ import annotations

import io
import threading

import pytest

from nerf_nav.nodes.shutdown import (DESTROYED, EXIT_SHUTDOWN_HUNG, FAULTHANDLER_TIMEOUT, FLUSHED, PROCESS_STARTED,
                                     TEARDOWN, TEARDOWN_ABANDONED, TEARDOWN_STARTED, ShutdownWatchdog, teardown_hung)


def _watchdog(limit_s=0.2):
    exits, exited = [], threading.Event()

    def fake_exit(code):
        exits.append(code)
        exited.set()

    stream = io.StringIO()
    dog = ShutdownWatchdog("planner", limit_s, exit_fn=fake_exit, stream=stream)
    dog.start()
    return dog, exits, exited, stream


def test_a_hung_teardown_of_a_clean_shutdown_is_abandoned_with_exit_0():
    dog, exits, exited, stream = _watchdog()
    dog.arm()
    dog.enter(TEARDOWN, 0)
    assert exited.wait(5)
    assert exits == [0]
    assert f"[planner] {TEARDOWN_ABANDONED} 0.2 s after the stop signal" in stream.getvalue()


@pytest.mark.parametrize("code", [1, EXIT_SHUTDOWN_HUNG])
def test_a_hung_teardown_after_a_failure_keeps_the_failure(code):
    dog, exits, exited, stream = _watchdog()
    dog.arm()
    dog.enter(TEARDOWN, code)  # e.g. the bag's close raised (1), or a message went unacknowledged (3)
    assert exited.wait(5)
    assert exits == [code]
    assert TEARDOWN_ABANDONED not in stream.getvalue()
    assert f"shutdown: stage '{TEARDOWN}' hung" in stream.getvalue()


@pytest.mark.parametrize("stage", ["building the node", "finishing the callback in progress", "draining",
                                   "flushing publishers", "closing outputs"])
def test_any_other_stage_that_hangs_is_a_failure(stage):
    dog, exits, exited, stream = _watchdog()
    dog.arm()
    dog.enter(stage)
    assert exited.wait(5)
    assert exits == [EXIT_SHUTDOWN_HUNG]
    assert f"[planner] shutdown: stage '{stage}' hung" in stream.getvalue()


def test_a_shutdown_that_ends_in_time_is_left_alone():
    dog, exits, exited, _ = _watchdog(limit_s=0.3)
    dog.arm()
    dog.arm()  # a second signal does not restart the clock
    dog.enter(TEARDOWN, 0)
    dog.done()
    assert not exited.wait(0.8)
    assert exits == []


def test_an_unarmed_watchdog_never_fires_and_a_bad_limit_is_refused():
    _, exits, exited, _ = _watchdog()
    assert not exited.wait(0.4) and exits == []
    with pytest.raises(ValueError, match="must be > 0"):
        ShutdownWatchdog("x", 0.0)


def test_teardown_hung_reads_the_stage_lines_and_the_evidence_of_the_exit():
    started = f"[nerf_nav] {PROCESS_STARTED}, pid 7\n[planner] {FLUSHED} in 0.2 s\n[planner] {TEARDOWN_STARTED}\n"
    assert teardown_hung("planner", started, -9)  # killed by the launcher
    assert teardown_hung("planner", started + f"{FAULTHANDLER_TIMEOUT}0:00:14)!\nThread 0x1\n", 1)  # the backstop
    assert teardown_hung("planner", started + f"[planner] {TEARDOWN_ABANDONED} 12.5 s after\n", 0)
    assert not teardown_hung("planner", started + "Traceback (most recent call last):\n", 1)  # an exception
    assert not teardown_hung("planner", started, 0) and not teardown_hung("planner", started, -11)
    assert not teardown_hung("planner", started + f"[planner] {DESTROYED} in 0.4 s\n", -9)
    assert not teardown_hung("planner", f"[planner] {FLUSHED} in 0.2 s\n", -9)  # hung before the teardown
    assert not teardown_hung("sim_node", started, -9)  # another node's lines


def test_teardown_hung_reads_only_the_last_process_of_a_respawned_node():
    first = f"[nerf_nav] {PROCESS_STARTED}, pid 7\n[planner] {TEARDOWN_STARTED}\n[planner] {DESTROYED} in 1 s\n"
    second = f"[nerf_nav] {PROCESS_STARTED}, pid 9\n[planner] {FLUSHED} in 0.2 s\n[planner] {TEARDOWN_STARTED}\n"
    assert teardown_hung("planner", first + second, -9)  # the first process's DESTROYED is not this one's
    leftover = f"[nerf_nav] {PROCESS_STARTED}, pid 7\n[planner] {TEARDOWN_STARTED}\n"
    assert not teardown_hung("planner", leftover + f"[nerf_nav] {PROCESS_STARTED}, pid 9\n", -9)  # hung earlier


def test_the_tests_exit_check_excuses_only_named_teardown_hangs(tmp_path):
    from support.exits import unclean_exits

    (tmp_path / "logs").mkdir()
    (tmp_path / "logs" / "stereo_costmap.log").write_text("line\nlast words\n")
    ok = {"run": "r", "exit_codes": {"sim_node": 0, "global_planner": -9}, "exit_failures": {},
          "teardown_hangs": ["global_planner"], "bag": str(tmp_path / "bag")}
    assert unclean_exits(ok) == ""
    bad = dict(ok, exit_codes={"sim_node": 0, "stereo_costmap": -9}, exit_failures={"stereo_costmap": -9})
    assert "stereo_costmap (exit -9)" in unclean_exits(bad) and "last words" in unclean_exits(bad)
    assert unclean_exits(dict(ok, exit_codes={})) != ""  # no exit codes at all is not clean


def test_the_launchers_grace_outlasts_both_watchdogs():
    """One set of constants: the launcher's SIGINT grace is derived from the nodes' limits."""
    import inspect

    from nerf_nav.launch import mission
    from nerf_nav.nodes import runtime, shutdown

    assert runtime.SHUTDOWN_LIMIT_S == shutdown.LIMIT_S
    assert shutdown.LAUNCHER_GRACE_S > shutdown.LIMIT_S + shutdown.BACKSTOP_S
    assert shutdown.LAUNCHER_GRACE_S == 15.0  # the grace the committed runs were made with
    assert "stop_all(grace_s=LAUNCHER_GRACE_S)" in inspect.getsource(mission._run_graph)

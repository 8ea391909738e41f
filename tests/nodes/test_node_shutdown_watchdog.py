"""The shutdown watchdog ends a node whose shutdown hangs, in a real process: a middleware
teardown that hangs is abandoned with exit 0 (also when the hung call holds the GIL, then by
faulthandler's C watchdog with exit 1 and the launcher's log check), any other stage exits 3;
every case leaves the stage and the stacks in the log."""
from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

from nerf_nav.nodes.shutdown import EXIT_SHUTDOWN_HUNG, TEARDOWN_ABANDONED, teardown_hung
from support.ros_graph import wait_until

SCRIPT = Path(__file__).resolve().parents[1] / "support" / "hanging_node.py"
LIMIT_S = 2.0


def _run(ros_graph, mode: str):
    child = ros_graph.start("hanging_node", [sys.executable, str(SCRIPT), mode, str(LIMIT_S)])
    wait_until(lambda: "READY" in child.log_path.read_text(errors="replace") or (ros_graph.assert_alive() or False),
               120, None, "the node to spin")
    child.proc.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    code = child.proc.wait(timeout=30)
    return code, time.monotonic() - t0, child.log_path.read_text(errors="replace")


def test_a_teardown_that_releases_the_gil_is_abandoned_with_exit_0(ros_graph):
    code, took_s, log = _run(ros_graph, "sleep")
    assert code == 0, log
    assert LIMIT_S - 0.5 < took_s < LIMIT_S + 10, took_s
    assert f"[hanging_node] {TEARDOWN_ABANDONED}" in log
    assert "Thread 0x" in log and "destroy_node" in log  # the stacks, the hung call among them
    assert teardown_hung("hanging_node", log, code)


def test_a_teardown_that_holds_the_gil_ends_by_the_c_backstop(ros_graph):
    code, took_s, log = _run(ros_graph, "hold_gil")
    assert code == 1, log  # faulthandler's _exit(1): the launcher reads the log
    assert "Thread 0x" in log and "destroy_node" in log  # the hung call's stack
    assert teardown_hung("hanging_node", log, code)


def test_a_callback_that_never_ends_is_a_failure(ros_graph):
    code, took_s, log = _run(ros_graph, "callback")
    assert code == EXIT_SHUTDOWN_HUNG, log
    assert LIMIT_S - 0.5 < took_s < LIMIT_S + 10, took_s
    assert "[hanging_node] shutdown: stage 'finishing the callback in progress' hung" in log
    assert not teardown_hung("hanging_node", log, code)  # a failure for the launcher, not a teardown hang


def test_a_teardown_hang_after_a_failed_close_keeps_the_failure(ros_graph):
    code, _, log = _run(ros_graph, "close_fails")
    assert code == 1, log  # the close's failure, not the abandoned teardown's 0
    assert "closing outputs: OSError: disk full" in log
    assert TEARDOWN_ABANDONED not in log and not teardown_hung("hanging_node", log, code)

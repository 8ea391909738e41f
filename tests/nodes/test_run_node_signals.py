"""run_node's shutdown: a signal during a node's build (a JIT warm-up, a map load) must
still end the node, exit 0, without a traceback. Once, a KeyboardInterrupt raised inside
numba's compile was swallowed by a ctypes callback and the global planner spun on forever."""
from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

import pytest

from support.ros_graph import wait_until

SCRIPT = Path(__file__).resolve().parents[1] / "support" / "slow_build_node.py"
BUILD_S = 3.0


@pytest.mark.timeout(120)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_the_build_ends_the_node_after_it(ros_graph, sig):
    child = ros_graph.start_python("slow_build", [str(SCRIPT), str(BUILD_S)])
    wait_until(lambda: "BUILDING" in child.log_tail() or (ros_graph.assert_alive() or False), 60, None,
               "the build to start")
    sent = time.monotonic()
    child.proc.send_signal(sig)
    code = child.proc.wait(timeout=BUILD_S + 30)
    log = child.log_tail(200)
    assert code == 0, f"exited {code}:\n{log}"
    assert "BUILT" in log, log  # the first signal lets the build end ...
    assert "Traceback" not in log, log  # ... no exception lost in a callback
    assert time.monotonic() - sent < BUILD_S + 30


@pytest.mark.timeout(120)
def test_a_second_signal_during_the_build_stops_at_once(ros_graph):
    child = ros_graph.start_python("slow_build", [str(SCRIPT), "600"])
    wait_until(lambda: "BUILDING" in child.log_tail() or (ros_graph.assert_alive() or False), 60, None,
               "the build to start")
    child.proc.send_signal(signal.SIGINT)
    time.sleep(0.5)
    # A second signal raises at once (here it ends the busy callback; the launcher escalates
    # SIGINT to SIGTERM the same way).
    child.proc.send_signal(signal.SIGTERM)
    assert child.proc.wait(timeout=30) == 0, child.log_tail()

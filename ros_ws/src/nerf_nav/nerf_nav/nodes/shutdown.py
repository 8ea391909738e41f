"""A node's shutdown, bounded: the stages it goes through, a watchdog that ends a stage that
hangs, and the log lines the launcher reads afterwards (no rclpy here).

After the first SIGINT/SIGTERM a node goes through these stages: it finishes the callback it is
in, drains what is queued (the recorder), flushes its reliable publishers, closes its outputs
(the recorder's bag, the simulator's GL context), then the middleware teardown (`destroy_node`,
`rclpy.try_shutdown`). Every stage but the last has its own bound. The teardown has none, and
Fast DDS 2.14 can deadlock in it (in ~DataWriterImpl, holding the GIL): now and then the
launcher killed a node (exit -9) after its grace period, with every message of the run
already delivered.

`ShutdownWatchdog` bounds the shutdown from the first signal, within the launcher's grace:
- at `limit_s` its thread (started with the node, idle until the signal) writes every thread's
  stack to the log and ends the process: in a clean node's middleware teardown (everything
  before it went well: messages acknowledged, outputs closed) with exit 0 and
  TEARDOWN_ABANDONED, in any other stage or after any failure with a non-zero exit;
- a hang that holds the GIL stops that thread too, so `faulthandler`'s C watchdog dumps the
  stacks and exits 1 at `limit_s + BACKSTOP_S`.
A node logs PROCESS_STARTED first, then TEARDOWN_STARTED (only when clean) and DESTROYED
around the teardown; `teardown_hung` reads from the log of a node that did not exit cleanly
whether it hung there, and how it was ended.
"""
from __future__ import annotations

import faulthandler
import os
import sys
import threading
import time

EXIT_SHUTDOWN_HUNG = 3
LIMIT_S = 12.5  #: the watchdog ends a node this long after its first signal
BACKSTOP_S = 1.5  #: faulthandler's C watchdog ends it this much later (a hang that holds the GIL)
MARGIN_S = 1.0  #: time left to the launcher to see the exit before its own SIGTERM
#: how long the launcher waits for each node after SIGINT (launch/mission.py): every node has
#: ended by then, by itself or by one of its two watchdogs
LAUNCHER_GRACE_S = LIMIT_S + BACKSTOP_S + MARGIN_S
BUILDING = "building the node"
TEARDOWN = "middleware teardown"
PROCESS_STARTED = "node process started"
FLUSHED = "shutdown: publishers flushed"
TEARDOWN_STARTED = "shutdown: middleware teardown started"
DESTROYED = "shutdown: node destroyed and rclpy shut down"
TEARDOWN_ABANDONED = "shutdown: middleware teardown abandoned"
FAULTHANDLER_TIMEOUT = "Timeout ("  # the header of faulthandler's dump_traceback_later


def stream_with_fd():
    """sys.stderr if it has a file descriptor (faulthandler writes to one), else the process's own
    stderr (sys.__stderr__); None if neither has one."""
    for stream in (sys.stderr, sys.__stderr__):
        try:
            stream.fileno()
            return stream
        except (AttributeError, OSError, ValueError):  # io.UnsupportedOperation is both
            continue
    return None


class ShutdownWatchdog:
    """Track the shutdown stage; end the process if the shutdown outlives limit_s.

    `start()` once the process runs (the thread waits, idle, for `arm()`); `arm()` from the
    signal handler only sets an Event and arms faulthandler's C watchdog (no thread is started
    inside a signal handler); `enter(stage, exit_code)` names the stage and the exit code to use
    if it hangs; `done()` when the teardown returned."""

    def __init__(self, label: str, limit_s: float, exit_fn=os._exit, clock=time.monotonic, stream=None):
        if not limit_s > 0:
            raise ValueError(f"shutdown limit {limit_s!r} s must be > 0")
        self.label, self.limit_s = label, float(limit_s)
        self._exit, self._clock, self._stream = exit_fn, clock, stream
        self.stage, self.exit_code = BUILDING, EXIT_SHUTDOWN_HUNG
        self._armed, self._done = threading.Event(), threading.Event()
        self._thread: threading.Thread | None = None
        self.armed_at: float | None = None

    @property
    def stream(self):
        return self._stream or sys.stderr

    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._watch, name="shutdown-watchdog", daemon=True)
            self._thread.start()

    def arm(self) -> None:
        """Start the clock (the first signal, or the clean-up); later calls do nothing."""
        if self._armed.is_set():
            return
        self.armed_at = self._clock()
        self._armed.set()
        try:
            stream = self._stream or stream_with_fd()
            if stream is not None:
                faulthandler.dump_traceback_later(self.limit_s + BACKSTOP_S, exit=True, file=stream)
        except Exception:  # noqa: BLE001 - a stream without a file descriptor: no C backstop
            pass

    def enter(self, stage: str, exit_code: int = EXIT_SHUTDOWN_HUNG) -> None:
        """Now in `stage`; `exit_code` is the exit status if the shutdown hangs in it."""
        self.stage, self.exit_code = stage, exit_code

    def done(self) -> None:
        """The teardown returned. faulthandler's backstop stays armed through the interpreter's
        finalization (it fires only past the launcher's grace anyway)."""
        self._done.set()

    def _watch(self) -> None:
        self._armed.wait()
        left = self.limit_s - (self._clock() - (self.armed_at or self._clock()))
        if self._done.wait(max(0.0, left)):
            return
        code = self.exit_code
        abandoned = self.stage == TEARDOWN and code == 0
        head = TEARDOWN_ABANDONED if abandoned else f"shutdown: stage '{self.stage}' hung"
        verdict = ("exiting 0 without it (messages acknowledged, outputs closed)" if abandoned
                   else f"exiting {code}")
        try:
            print(f"[{self.label}] {head} {self.limit_s:.1f} s after the stop signal; {verdict}; stacks:",
                  file=self.stream, flush=True)
            faulthandler.dump_traceback(file=self.stream, all_threads=True)
        except Exception:  # noqa: BLE001 - the exit below must happen
            pass
        finally:
            self._exit(code)


def teardown_hung(name: str, log_text: str, exit_code: int | None) -> bool:
    """True when node `name`'s last process (the log after its last PROCESS_STARTED line) started
    its middleware teardown clean, never finished it, and was ended for that: abandoned by its
    watchdog (exit 0, TEARDOWN_ABANDONED), by faulthandler's backstop (exit 1, its timeout dump)
    or killed by the launcher (-9). Any other exit (a traceback's 1, -6, -11) is not excused."""
    last = log_text.rfind(PROCESS_STARTED)
    text = log_text[last:] if last >= 0 else log_text
    started = f"[{name}] {TEARDOWN_STARTED}"
    if started not in text or f"[{name}] {DESTROYED}" in text:
        return False
    after = text[text.index(started):]
    if exit_code == 0:
        return f"[{name}] {TEARDOWN_ABANDONED}" in after
    if exit_code == 1:
        return FAULTHANDLER_TIMEOUT in after
    return exit_code == -9

"""A node's shutdown, bounded: the stages it goes through, a watchdog that ends a stage that
hangs, and the log lines the launcher reads afterwards (no rclpy here).

After the first SIGINT/SIGTERM a node goes through these stages: it finishes the callback it is
in, drains what is queued (the recorder), flushes its reliable publishers, closes its outputs
(the recorder's bag), then the middleware teardown (`destroy_node`, `rclpy.try_shutdown`).
Every stage but the last has its own bound. The teardown has none, and Fast DDS 2.14 can
deadlock in it (in ~DataWriterImpl, holding the GIL): now and then the launcher killed a node
(exit -9) after its grace period, with every message of the run already delivered.

`ShutdownWatchdog` bounds the shutdown from the first signal, within the launcher's grace:
- at `limit_s` a Python thread writes every thread's stack to the log and ends the process:
  exit 0 with TEARDOWN_ABANDONED in the middleware teardown (nothing of the run is lost),
  exit EXIT_SHUTDOWN_HUNG in any other stage (a failure);
- a hang that holds the GIL stops that thread too, so `faulthandler`'s C watchdog dumps the
  stacks and exits 1 at `limit_s + BACKSTOP_S`.
A node logs TEARDOWN_STARTED (only when everything before went well) and DESTROYED around the
teardown; `teardown_hung` reads from its log whether a node that did not exit 0 hung there.
"""
from __future__ import annotations

import faulthandler
import io
import os
import sys
import threading
import time

EXIT_SHUTDOWN_HUNG = 3
BACKSTOP_S = 1.0
TEARDOWN = "middleware teardown"
FLUSHED = "shutdown: publishers flushed"
TEARDOWN_STARTED = "shutdown: middleware teardown started"
DESTROYED = "shutdown: node destroyed and rclpy shut down"
TEARDOWN_ABANDONED = "shutdown: middleware teardown abandoned"


class ShutdownWatchdog:
    """Track the shutdown stage; end the process if the shutdown outlives limit_s."""

    def __init__(self, label: str, limit_s: float, exit_fn=os._exit, clock=time.monotonic, stream=None):
        if not limit_s > 0:
            raise ValueError(f"shutdown limit {limit_s!r} s must be > 0")
        self.label, self.limit_s = label, float(limit_s)
        self._exit, self._clock, self._stream = exit_fn, clock, stream
        self.stage = "finishing the callback in progress"
        self._done = threading.Event()
        self._thread: threading.Thread | None = None
        self.started_at: float | None = None

    @property
    def stream(self):
        return self._stream or sys.stderr

    def arm(self) -> None:
        """Start the clock (the first signal); later calls do nothing."""
        if self._thread is not None:
            return
        self.started_at = self._clock()
        try:
            faulthandler.dump_traceback_later(self.limit_s + BACKSTOP_S, exit=True, file=self.stream)
        except (ValueError, OSError, AttributeError, io.UnsupportedOperation):  # no file descriptor (tests)
            pass
        self._thread = threading.Thread(target=self._watch, name="shutdown-watchdog", daemon=True)
        self._thread.start()

    def enter(self, stage: str) -> None:
        self.stage = stage

    def done(self) -> None:
        self._done.set()
        faulthandler.cancel_dump_traceback_later()

    def _watch(self) -> None:
        if self._done.wait(self.limit_s):
            return
        in_teardown = self.stage == TEARDOWN
        head = TEARDOWN_ABANDONED if in_teardown else f"shutdown: stage '{self.stage}' hung"
        verdict = "exiting 0 without it (messages flushed, outputs closed)" if in_teardown else \
            f"exiting {EXIT_SHUTDOWN_HUNG}"
        try:
            print(f"[{self.label}] {head} {self.limit_s:.1f} s after the stop signal; {verdict}; stacks:",
                  file=self.stream, flush=True)
            faulthandler.dump_traceback(file=self.stream, all_threads=True)
        except Exception:  # noqa: BLE001 - the exit below must happen
            pass
        finally:
            self._exit(0 if in_teardown else EXIT_SHUTDOWN_HUNG)


def teardown_hung(name: str, log_text: str) -> bool:
    """True when node `name`'s log shows it started its middleware teardown (everything before
    went well: messages flushed, outputs closed) and never finished it."""
    return f"[{name}] {TEARDOWN_STARTED}" in log_text and f"[{name}] {DESTROYED}" not in log_text

"""The jazzy-shaped `main()` shared by every node, per-process thread caps, and the
one rule for every callback (`InputGuard`).

Seven node processes share two cores: each caps torch/BLAS threads (1 by default,
NERF_NAV_THREADS to change) before any heavy import, and spins an executor that
sleeps when idle (no busy polling).

No callback may let an exception kill its node: every subscription, service and
timer of a node is created through its `InputGuard`, which rejects a bad input
with one throttled warning per input (naming the field and the value, from the
exception's message), counts it, and publishes the counts of every node as
diagnostic_msgs/DiagnosticArray on /diagnostics (the ROS convention, what
`rqt_robot_monitor` and the diagnostic aggregator read).
"""
from __future__ import annotations

import logging
import os
import signal
import sys
import time
import traceback
from typing import Any, Callable

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import shutdown


def cap_threads(n_threads: int | None = None) -> int:
    """Limit BLAS/OpenMP/torch threads of this process; returns the cap."""
    n = int(n_threads or os.environ.get("NERF_NAV_THREADS", "1"))
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, str(n))
    if "torch" in sys.modules:
        import torch

        torch.set_num_threads(n)
    try:
        import cv2

        cv2.setNumThreads(n)
    except ImportError:
        pass
    return n


def wall_timer(node, period_s: float, callback):
    """A timer on the steady clock: it fires even while sim time (/clock) stands still,
    e.g. before the run starts or while the simulator waits in lockstep."""
    from rclpy.clock import Clock, ClockType

    return node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


def require_positive(**values: float) -> None:
    """ConfigError naming the first parameter that is not a finite number > 0 (rates, sizes, periods)."""
    import math

    from nerf_nav.errors import ConfigError

    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ConfigError(f"parameter {name}={value!r}: must be a finite number > 0")


#: /diagnostics: the ROS default profile (reliable, volatile, depth 10).
DIAGNOSTICS_TOPIC = "/diagnostics"


class InputGuard:
    """Rejects bad inputs of one node instead of letting them kill it; counts them.

    `subscription`, `service` and `timer` create the node's endpoints with the
    callback wrapped: a `NerfNavError` is a rejected input (the message names the
    field and value), any other exception an internal error (its traceback logged
    once); both are counted per input name and warned about at most once per
    warn_period_s per input. Counts go out on /diagnostics every period_s (wall).
    """

    def __init__(self, node, period_s: float = 1.0, warn_period_s: float = 5.0):
        from diagnostic_msgs.msg import DiagnosticArray

        from nerf_nav.nodes import qos

        self._node = node
        self.warn_period_s = float(warn_period_s)
        self.rejected: dict[str, int] = {}  #: input name -> rejected messages / requests
        self.errors: dict[str, int] = {}  #: input name -> internal errors (bugs) caught
        self._last_warn: dict[str, float] = {}
        self._pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, qos.RELIABLE)
        self._timer = wall_timer(node, period_s, self._publish_safely)

    @property
    def total(self) -> int:
        return sum(self.rejected.values()) + sum(self.errors.values())

    # --- counting ----------------------------------------------------------
    def _warn(self, what: str, text: str) -> None:
        now = time.monotonic()
        if now - self._last_warn.get(what, -float("inf")) >= self.warn_period_s:
            self._last_warn[what] = now
            try:
                self._node.get_logger().warning(text)
            except Exception:  # the logger is gone after shutdown: fall back to stderr
                print(text, file=sys.stderr, flush=True)

    def reject(self, what: str, why: Any) -> None:
        """Count a rejected input `what` (e.g. '/odom') and warn (throttled per input)."""
        n = self.rejected[what] = self.rejected.get(what, 0) + 1
        self._warn(what, f"{what} rejected: {why} ({n} rejected so far)")

    def error(self, what: str, exc: BaseException) -> None:
        """Count an unexpected exception in the handling of `what`; its traceback is logged once."""
        n = self.errors[what] = self.errors.get(what, 0) + 1
        detail = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)) if n == 1 else ""
        self._warn(what, f"{what}: internal error {type(exc).__name__}: {exc} ({n} so far); input dropped\n{detail}")

    def call(self, what: str, fn: Callable, *args, on_reject: Callable | None = None):
        """fn(*args); on an exception count it, run on_reject(*args) (also guarded) and return None."""
        from nerf_nav.errors import NerfNavError

        try:
            return fn(*args)
        except NerfNavError as exc:
            self.reject(what, exc)
        except Exception as exc:  # noqa: BLE001 - the rule: no callback kills the node
            self.error(what, exc)
        if on_reject is not None:
            try:
                on_reject(*args)
            except Exception as exc:  # noqa: BLE001
                self.error(f"{what} (fallback)", exc)
        return None

    def wrap(self, what: str, fn: Callable, on_reject: Callable | None = None) -> Callable:
        """The guarded callback: what rclpy calls instead of fn."""
        def guarded(*args):
            return self.call(what, fn, *args, on_reject=on_reject)
        guarded.__wrapped__ = fn  # type: ignore[attr-defined]
        guarded.__name__ = getattr(fn, "__name__", "callback")
        return guarded

    # --- endpoints -----------------------------------------------------------
    def subscription(self, msg_type, topic: str, fn: Callable, qos_profile, on_reject: Callable | None = None,
                     **kwargs):
        """create_subscription with `fn` guarded; `on_reject(msg)` answers a message that failed."""
        return self._node.create_subscription(msg_type, topic, self.wrap(topic, fn, on_reject), qos_profile, **kwargs)

    def service(self, srv_type, name: str, fn: Callable):
        """create_service whose handler never raises: a failure is success=false with the reason."""
        def handle(request, response):
            out = self.call(name, fn, request, response, on_reject=lambda *_: None)
            if out is None:
                if hasattr(response, "success"):
                    response.success = False
                if hasattr(response, "message") and not response.message:
                    response.message = "request rejected (see the server's log)"
                return response
            return out
        return self._node.create_service(srv_type, name, handle)

    def timer(self, period_s: float, fn: Callable, what: str = "timer", wall: bool = True):
        """A guarded timer (on the steady clock by default, see wall_timer)."""
        guarded = self.wrap(what, fn)
        return wall_timer(self._node, period_s, guarded) if wall else self._node.create_timer(period_s, guarded)

    # --- /diagnostics ----------------------------------------------------------
    def diagnostic_array(self):
        """DiagnosticArray with this node's counts: level OK, WARN (rejections) or ERROR (internal errors)."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        status = DiagnosticStatus()
        status.name = f"{self._node.get_name()}: inputs"
        status.hardware_id = self._node.get_fully_qualified_name()
        n_rejected, n_errors = sum(self.rejected.values()), sum(self.errors.values())
        if n_errors:
            status.level, status.message = DiagnosticStatus.ERROR, f"{n_errors} internal errors, {n_rejected} inputs rejected"
        elif n_rejected:
            status.level, status.message = DiagnosticStatus.WARN, f"{n_rejected} inputs rejected"
        else:
            status.level, status.message = DiagnosticStatus.OK, "no input rejected"
        status.values = [KeyValue(key="rejected_total", value=str(n_rejected)),
                         KeyValue(key="internal_errors_total", value=str(n_errors))]
        status.values += [KeyValue(key=f"rejected {k}", value=str(v)) for k, v in sorted(self.rejected.items())]
        status.values += [KeyValue(key=f"internal_errors {k}", value=str(v)) for k, v in sorted(self.errors.items())]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self._node.get_clock().now().to_msg()
        return msg

    def publish(self) -> None:
        self._pub.publish(self.diagnostic_array())

    def _publish_safely(self) -> None:
        try:
            self.publish()
        except Exception:  # noqa: BLE001 - e.g. the context shutting down under the timer
            pass


def diagnostic_counts(msg) -> dict[str, dict[str, int]]:
    """{status name: {key: int value}} of a DiagnosticArray (tests, tools)."""
    out: dict[str, dict[str, int]] = {}
    for status in msg.status:
        values = {}
        for kv in status.values:
            try:
                values[kv.key] = int(kv.value)
            except ValueError:
                continue
        out[status.name] = values
    return out


#: the longest a first message waits for its topic's subscriptions to be matched [s]
MATCH_WAIT_S = 30.0


def declare_graph_nodes(node) -> tuple[str, ...]:
    """The `graph_nodes` parameter: the node names the launcher started, comma separated
    (empty: unknown, e.g. a node run by hand). A publisher of frame 0 waits to be matched
    with those of them that subscribe its topic (`contract.expected_subscribers`)."""
    text = str(node.declare_parameter("graph_nodes", "").value)
    return tuple(n.strip() for n in text.split(",") if n.strip())


def wanted_subscriptions(node, topic: str, expected: frozenset[str] = frozenset()) -> int:
    """How many subscriptions a publisher on `topic` must be matched with: every one the node
    sees, plus one per `expected` node it does not see yet. By name, not by count: a
    subscriber from outside the graph (the launcher's monitor, a test, rqt) must not stand in
    for a graph node the middleware has not matched yet (a loaded CI run's arc selector
    counted the launcher and a test node, opened its gate, and the recorder, matched seconds
    later, missed the first twelve /cmd_vel_stamped)."""
    seen = [info.node_name for info in node.get_subscriptions_info_by_topic(topic)]
    return len(seen) + len(set(expected) - set(seen))


class MatchedPublisher:
    """A publisher whose first messages wait until every subscription the node sees on the
    topic is matched to it (at most max_wait_s; then they go anyway, with one warning).

    Why: a subscription shows in the ROS graph before the middleware has matched it to each
    publisher, and a volatile message sent in between is lost to that reader. A node's own
    graph view can lag too (a loaded run's simulator saw no subscriber 2 s after its start):
    `expected` names the nodes the launcher's graph says will subscribe
    (`wanted_subscriptions`). The launcher
    starts a run once every subscription is visible; in a loaded CI run the updater and the
    arc selector still missed frame 0's /local_costmap, so frame 0 went unanswered for the
    simulator's full lockstep timeout. The gate holds only until the topic is first fully
    matched (or the wait ran out): a subscriber that comes later, or one whose QoS never
    matches, is not waited for. Messages keep their order. Single-threaded executors only.
    """

    def __init__(self, node, guard: "InputGuard", msg_type, topic: str, qos_profile,
                 expected: frozenset[str] = frozenset(),
                 max_wait_s: float = MATCH_WAIT_S, check_period_s: float = 0.02):
        self._node = node
        if isinstance(expected, str):
            raise TypeError(f"expected: a set of node names, got the string {expected!r}")
        self.expected = frozenset(expected)  # nodes known to subscribe (the node's own graph view may lag)
        self.pub = node.create_publisher(msg_type, topic, qos_profile)
        self.max_wait_s = float(max_wait_s)
        self._queue: list[Any] = []
        self._since = 0.0
        self._gate_open = False
        self._timer = guard.timer(check_period_s, self._flush, f"{topic}: matching wait")
        self._timer.cancel()

    @property
    def topic_name(self) -> str:
        return self.pub.topic_name

    def matched(self) -> bool:
        """Every subscription this node sees on the topic, and one of each `expected` node, is matched."""
        return self.pub.get_subscription_count() >= wanted_subscriptions(self._node, self.pub.topic_name,
                                                                          self.expected)

    def publish(self, msg) -> None:
        if self._gate_open or (not self._queue and self.matched()):
            self._gate_open = True
            self.pub.publish(msg)
            return
        if not self._queue:
            self._since = time.monotonic()
            self._timer.reset()
        self._queue.append(msg)

    def _flush(self) -> None:
        if not self._queue:
            self._timer.cancel()
            return
        if not self.matched():
            if time.monotonic() - self._since <= self.max_wait_s:
                return
            self._node.get_logger().warning(
                f"{self.pub.topic_name}: {self._node.count_subscribers(self.pub.topic_name)} subscriptions seen "
                f"(expected nodes: {', '.join(sorted(self.expected)) or 'none'}), "
                f"{self.pub.get_subscription_count()} matched after {self.max_wait_s:.0f} s: publishing anyway")
        self._gate_open = True
        self._timer.cancel()
        queue, self._queue = self._queue, []
        for msg in queue:
            self.pub.publish(msg)


def flush_reliable(node, timeout_s: float = 5.0) -> bool:
    """Wait (at most timeout_s in all) until every reliable publisher's messages are
    acknowledged by their subscribers: a node that exits right after publishing (the
    simulator's terminal status) must not take its last messages with it (a reader that has
    not taken a sample from a writer's shared memory loses it when the writer exits).
    5 s: 2 s lost a recorder's last image frame while a map build shared the 2 cores; the
    launcher waits shutdown.LAUNCHER_GRACE_S before it escalates to SIGTERM."""
    from rclpy.duration import Duration
    from rclpy.qos import ReliabilityPolicy

    deadline = time.monotonic() + timeout_s
    acked = True
    for pub in list(node.publishers):
        if pub.qos_profile.reliability != ReliabilityPolicy.RELIABLE:
            continue
        left = deadline - time.monotonic()
        if left <= 0:
            return False
        try:
            acked = pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and acked
        except Exception:  # noqa: BLE001 - a publisher already gone: nothing to flush
            continue
    return acked


SHUTDOWN_LIMIT_S = shutdown.LIMIT_S  # + shutdown.BACKSTOP_S + MARGIN_S = the launcher's grace (shutdown.LAUNCHER_GRACE_S)


def run_node(make_node: Callable[[], object], args: list[str] | None = None, multithreaded: bool = False,
             shutdown_limit_s: float = SHUTDOWN_LIMIT_S) -> int:
    """Init rclpy, build the node, spin until SIGINT/SIGTERM; always clean up.

    A NerfNavError while building the node (bad config, missing map) is a clear
    one-line error and exit status 1, not a traceback wall or a crash loop.

    Shutdown is ours, not rclpy's signal handler's: SIGINT or SIGTERM only sets a
    flag, the executor finishes the callback it is in (a signal never lands in the
    middle of one, nor shuts the context down under a message being taken), the
    node may drain what is queued (`drain(executor)`, the recorder), its reliable
    publishers are flushed (`flush_reliable`), it closes its outputs (`close_outputs()`,
    the recorder's bag) and the node exits 0. A signal while the node is
    still being built lets the build end, then exits without spinning; a second signal stops at
    once (still exit 0; the launcher escalates SIGINT to SIGTERM). The whole shutdown is bounded
    by `shutdown_limit_s` from the first signal (`shutdown.ShutdownWatchdog`): the middleware
    teardown of a clean shutdown that hangs is abandoned (exit 0, logged); a hang anywhere else,
    or after anything went wrong, exits non-zero.
    """
    import threading

    import rclpy
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from nerf_nav.nodes.shutdown import (DESTROYED, EXIT_SHUTDOWN_HUNG, FLUSHED, PROCESS_STARTED, TEARDOWN,
                                         TEARDOWN_STARTED, ShutdownWatchdog)

    cap_threads()
    print(f"[nerf_nav] {PROCESS_STARTED}, pid {os.getpid()}", file=sys.stderr, flush=True)  # a respawn's log starts here
    stop = threading.Event()
    watchdog = ShutdownWatchdog("node", shutdown_limit_s)
    watchdog.start()  # idle until armed: no thread is started inside the signal handler

    def on_signal(signum, _frame) -> None:
        if stop.is_set():
            raise KeyboardInterrupt  # a second signal: stop now
        # Only a flag, also during the build: a KeyboardInterrupt raised in the middle of the
        # build lands in whatever Python code runs (numba's compile reaches Python through
        # llvmlite's ctypes callbacks, which print the exception as "ignored" and go on) and is
        # lost. The build (a few seconds: a map load, a JIT warm-up) ends, then the spin loop
        # below is skipped.
        stop.set()
        watchdog.arm()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    # Cores log with the logging module: show INFO and up.
    logging.basicConfig(level=logging.INFO, format="[%(levelname)s] [%(name)s]: %(message)s")
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    status = 0
    clean = False  # the shutdown went well up to the outputs: every message acknowledged
    try:
        node = make_node()
        watchdog.label = node.get_name()
        watchdog.enter("finishing the callback in progress")
        executor = MultiThreadedExecutor(num_threads=2) if multithreaded else SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set():  # also skipped when a signal came during the build
            executor.spin_once(timeout_sec=0.1)  # a signal is seen within 0.1 s
        drain = getattr(node, "drain", None)
        if drain is not None:
            watchdog.enter("draining")
            drain(executor)
        # one line per shutdown stage, so that a node killed for outliving the launcher's grace
        # periods leaves in its log the stage it was in (docs/robustness.md, "Shutdown")
        watchdog.enter("flushing publishers")
        t0 = time.monotonic()
        acked = flush_reliable(node)
        print(f"[{node.get_name()}] {FLUSHED} in {time.monotonic() - t0:.2f} s"
              + ("" if acked else " (not every message acknowledged)"), file=sys.stderr, flush=True)
        clean = acked
    except KeyboardInterrupt:
        pass
    except NerfNavError as exc:
        name = getattr(node, "get_name", lambda: "node")() if node is not None else "node"
        print(f"[{name}] fatal: {exc}", file=sys.stderr, flush=True)
        status = 1
    except Exception as exc:  # noqa: BLE001
        if not stop.is_set():
            raise  # not a shutdown: a real failure, shown with its traceback
        # A second signal raised KeyboardInterrupt inside rclpy's C++ (e.g. while take_message
        # converts a message, which then reports "Unable to convert call argument"): shutdown.
        print(f"[node] stopped during {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)  # the clean-up below runs to its end
        watchdog.arm()  # also bounds a clean-up that came without a signal (a fatal build error, a crash)
        t0 = time.monotonic()
        label = node.get_name() if node is not None else "node"
        if node is not None:
            close = getattr(node, "close_outputs", None)
            if close is not None:
                watchdog.enter("closing outputs", status or EXIT_SHUTDOWN_HUNG)
                try:
                    close()
                except Exception as exc:  # noqa: BLE001 - reported; the teardown still runs
                    print(f"[{label}] closing outputs: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
                    status, clean = status or 1, False
            clean = clean and status == 0
            # a hang from here on: exit 0 only after a clean shutdown (shutdown.teardown_hung)
            watchdog.enter(TEARDOWN, 0 if clean else status or EXIT_SHUTDOWN_HUNG)
            if clean:
                print(f"[{label}] {TEARDOWN_STARTED}", file=sys.stderr, flush=True)
            try:
                node.destroy_node()
            except Exception as exc:  # noqa: BLE001 - reported, but the node still ends cleanly
                print(f"[node] destroy: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        else:
            watchdog.enter(TEARDOWN, status or EXIT_SHUTDOWN_HUNG)
        rclpy.try_shutdown()
        watchdog.done()
        print(f"[{label}] {DESTROYED} in {time.monotonic() - t0:.2f} s",
              file=sys.stderr, flush=True)
    return status

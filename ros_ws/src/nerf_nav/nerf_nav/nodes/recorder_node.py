"""recorder: every contract topic, raw, into a rosbag2 directory with MCAP storage.

Subscribes with `raw=True` (no deserialization), with the contract's reliability
and durability and a deep history so nothing is dropped while the writer works,
and stamps each message with its receive time like `ros2 bag record`. SIGINT or
SIGTERM closes the bag, so metadata.yaml is always written.

Parameters: bag_path (directory to create), topics (names; default: all of the
contract; a name that is not a contract topic is a start-up error), writes a
per-topic count to the log at shutdown.

Shutdown: the launcher stops the recorder after every other node; on SIGINT it
first drains what its subscriptions still hold (`drain`: until nothing new came
for drain_quiet_s, at most drain_max_s), so the terminal /rover/status of a run
is in its bag. A message the writer cannot take is counted on /diagnostics.
"""
from __future__ import annotations

import importlib
import logging
import time

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from nerf_nav.bag.writer import BagWriter
from nerf_nav.contract import TOPICS
from nerf_nav.nodes import qos as graph_qos
from nerf_nav.errors import ConfigError
from nerf_nav.nodes.runtime import SHUTDOWN_LIMIT_S, InputGuard, require_positive, run_node

MAX_DRAIN_S = 4.0  # + flush_reliable's 5 s + the bag's close, within SHUTDOWN_LIMIT_S


def message_class(msg_type: str):
    """'nav_msgs/msg/Path' -> nav_msgs.msg.Path."""
    package, kind, name = msg_type.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def recording_qos(profile_name: str) -> QoSProfile:
    """The contract profile with a deep history: the recorder must not drop."""
    base = graph_qos.BY_NAME[profile_name]
    # sensor topics are offered reliable (nodes/qos.py SENSOR_OUT): ask for it, lose no frame
    reliability = ReliabilityPolicy.RELIABLE if profile_name == "sensor" else base.reliability
    return QoSProfile(depth=max(base.depth, 200), reliability=reliability,
                      durability=base.durability, history=base.history)


class RecorderNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("recorder", **node_kwargs)
        bag_path = self.declare_parameter("bag_path", "bags/recording").value
        wanted = list(self.declare_parameter("topics", [t.name for t in TOPICS]).value)
        self.drain_quiet_s = float(self.declare_parameter("drain_quiet_s", 0.3).value)
        self.drain_max_s = float(self.declare_parameter("drain_max_s", 3.0).value)
        require_positive(drain_quiet_s=self.drain_quiet_s, drain_max_s=self.drain_max_s)
        if self.drain_max_s > MAX_DRAIN_S:
            raise ConfigError(f"drain_max_s={self.drain_max_s} > {MAX_DRAIN_S}: the drain, the flush (5 s) and the "
                              f"bag's close must end within the shutdown limit ({SHUTDOWN_LIMIT_S} s)")
        unknown = sorted(set(wanted) - {t.name for t in TOPICS})
        if unknown:
            raise ConfigError(f"parameter topics: {unknown} not in the graph contract "
                              f"(known: {[t.name for t in TOPICS]})")
        specs = [t for t in TOPICS if t.name in wanted]
        self.writer = BagWriter(bag_path, specs)
        self.guard = InputGuard(self)
        for spec in specs:
            self.guard.subscription(message_class(spec.msg_type), spec.name,
                                    self._make_callback(spec.name), recording_qos(spec.qos), raw=True)
        self.get_logger().info(f"recording {len(specs)} topics to {bag_path}")

    def _make_callback(self, topic: str):
        def on_message(raw: bytes) -> None:
            self.writer.write(topic, self.get_clock().now().nanoseconds, raw)
        return on_message

    def drain(self, executor) -> int:
        """Take what is still queued after a stop request: spin until no message came for
        drain_quiet_s (at most drain_max_s). Returns the number of messages taken."""
        start_count = total = sum(self.writer.counts.values())
        deadline = time.monotonic() + self.drain_max_s
        last_change = time.monotonic()
        while time.monotonic() < deadline and time.monotonic() - last_change < self.drain_quiet_s:
            executor.spin_once(timeout_sec=0.05)
            now_total = sum(self.writer.counts.values())
            if now_total != total:
                total, last_change = now_total, time.monotonic()
        logging.getLogger("recorder").info("stop requested: %d more messages taken before closing the bag",
                                           total - start_count)
        return total - start_count

    def close_outputs(self) -> None:
        """Finish the bag (run_node calls this before the middleware teardown, which the
        shutdown watchdog may abandon: the bag is complete by then)."""
        if self.writer.closed:
            return
        self.writer.close()
        counts = ", ".join(f"{t}={n}" for t, n in sorted(self.writer.counts.items()))
        # After SIGINT the context is already shut down: report through Python
        # logging (the node's rosout publisher is gone).
        logging.getLogger("recorder").info("bag closed: %s", counts)

    def destroy_node(self):
        self.close_outputs()  # idempotent: also when destroyed outside run_node
        return super().destroy_node()


def main(args=None):
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""recorder: every contract topic, raw, into a rosbag2 directory with MCAP storage.

Subscribes with `raw=True` (no deserialization), with the contract's reliability
and durability and a deep history so nothing is dropped while the writer works,
and stamps each message with its receive time like `ros2 bag record`. SIGINT or
SIGTERM closes the bag, so metadata.yaml is always written.

Parameters: bag_path (directory to create), topics (names; default: all of the
contract), writes a per-topic count to the log at shutdown.
"""
from __future__ import annotations

import importlib
import logging

from rclpy.node import Node
from rclpy.qos import QoSProfile

from nerf_nav.bag.writer import BagWriter
from nerf_nav.contract import TOPICS
from nerf_nav.nodes import qos as graph_qos
from nerf_nav.nodes.runtime import run_node

_PROFILES = {"sensor": graph_qos.SENSOR, "reliable": graph_qos.RELIABLE, "local_costmap": graph_qos.LOCAL_COSTMAP,
             "latched": graph_qos.LATCHED, "clock": graph_qos.CLOCK}


def message_class(msg_type: str):
    """'nav_msgs/msg/Path' -> nav_msgs.msg.Path."""
    package, kind, name = msg_type.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def recording_qos(profile_name: str) -> QoSProfile:
    """The contract profile with a deep history: the recorder must not drop."""
    base = _PROFILES[profile_name]
    return QoSProfile(depth=max(base.depth, 200), reliability=base.reliability,
                      durability=base.durability, history=base.history)


class RecorderNode(Node):
    def __init__(self):
        super().__init__("recorder")
        bag_path = self.declare_parameter("bag_path", "bags/recording").value
        wanted = list(self.declare_parameter("topics", [t.name for t in TOPICS]).value)
        specs = [t for t in TOPICS if t.name in wanted]
        self.writer = BagWriter(bag_path, specs)
        for spec in specs:
            self.create_subscription(message_class(spec.msg_type), spec.name,
                                     self._make_callback(spec.name), recording_qos(spec.qos), raw=True)
        self.get_logger().info(f"recording {len(specs)} topics to {bag_path}")

    def _make_callback(self, topic: str):
        def on_message(raw: bytes) -> None:
            self.writer.write(topic, self.get_clock().now().nanoseconds, raw)
        return on_message

    def destroy_node(self):
        # After SIGINT the context is already shut down: report through Python
        # logging (the node's rosout publisher is gone).
        self.writer.close()
        counts = ", ".join(f"{t}={n}" for t, n in sorted(self.writer.counts.items()))
        logging.getLogger("recorder").info("bag closed: %s", counts)
        return super().destroy_node()


def main(args=None):
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

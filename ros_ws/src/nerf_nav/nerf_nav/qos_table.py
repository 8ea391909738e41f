"""The contract's QoS profiles by name as plain data (no rclpy): reliability,
durability and history depth of each profile name of `contract.TopicSpec.qos`.

One table, two readers: `nerf_nav.nodes.qos` builds its rclpy profiles from it
(`BY_NAME`, `PUBLISHED_BY_NAME`) and `nerf_nav.bag.writer` the rosbags QoS
descriptions a bag stores. History is keep-last throughout.
"""
from __future__ import annotations

from dataclasses import dataclass

RELIABLE = "reliable"
BEST_EFFORT = "best_effort"
VOLATILE = "volatile"
TRANSIENT_LOCAL = "transient_local"


@dataclass(frozen=True)
class QosSpec:
    reliability: str  #: reliable | best_effort
    durability: str  #: volatile | transient_local
    depth: int  #: keep-last history depth


#: The contract's profile of each name (docs/graph.md): what subscribers ask for, and
#: what a bag stores as the topic's offered QoS.
PROFILES: dict[str, QosSpec] = {
    "sensor": QosSpec(BEST_EFFORT, VOLATILE, 5),  # rclpy's qos_profile_sensor_data
    "reliable": QosSpec(RELIABLE, VOLATILE, 10),
    "local_costmap": QosSpec(RELIABLE, VOLATILE, 1),
    "latched": QosSpec(RELIABLE, TRANSIENT_LOCAL, 1),
    "clock": QosSpec(RELIABLE, VOLATILE, 10),  # rosgraph default QoS of the real simulator clocks
}

#: ... as the graph's publishers offer them: the simulator publishes the sensor topics
#: reliable with depth 10 (a reliable publisher matches best-effort subscribers too).
PUBLISHED: dict[str, QosSpec] = {**PROFILES, "sensor": QosSpec(RELIABLE, VOLATILE, 10)}

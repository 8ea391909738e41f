"""Contract check helper: every topic and service of docs/graph.md exists with its type and QoS, as the
real `ros2 topic list/info -v` would show it (graph API of a running graph)."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from nerf_nav.contract import SERVICES, TOPICS
from support.ros_graph import wait_until

#: The test's oracle: the offered reliability and durability per profile name, written from
#: docs/graph.md independently of the package's table (nerf_nav/qos_table.py, which
#: tests/unit/bag/test_qos_tables.py checks against this one).
EXPECTED_QOS = {
    # offered reliable (nodes/qos.py SENSOR_OUT); the stereo costmap subscribes best effort
    "sensor": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    "reliable": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    "local_costmap": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    "latched": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
    "clock": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
}


def check_contract(node, spin, publishers_of: set[str], timeout_s: float = 60.0) -> None:
    """Assert the graph seen by `node` offers the contract (for the nodes in publishers_of)."""
    wanted = [t for t in TOPICS if t.publisher in publishers_of]

    def all_published():
        # wait for the publishing node's name too: DDS can report an endpoint before the
        # node that owns it (its name is unknown for a moment on a loaded machine)
        types = dict(node.get_topic_names_and_types())
        return all(t.name in types and any(i.node_name == t.publisher
                                           for i in node.get_publishers_info_by_topic(t.name)) for t in wanted)

    wait_until(all_published, timeout_s, spin, "every contract topic to have a publisher")
    types = dict(node.get_topic_names_and_types())
    for t in wanted:
        assert types[t.name] == [t.msg_type], f"{t.name}: type {types[t.name]} != {t.msg_type}"
        infos = [i for i in node.get_publishers_info_by_topic(t.name) if i.node_name == t.publisher]
        assert infos, f"{t.name}: no publisher from node {t.publisher}"
        reliability, durability = EXPECTED_QOS[t.qos]
        for info in infos:
            assert info.qos_profile.reliability == reliability, f"{t.name}: reliability {info.qos_profile.reliability}"
            assert info.qos_profile.durability == durability, f"{t.name}: durability {info.qos_profile.durability}"
    services = dict(node.get_service_names_and_types())
    for name, srv_type in SERVICES.items():
        if "nerf_server" in publishers_of:
            assert services.get(name) == [srv_type], f"service {name}: {services.get(name)}"

"""The node-graph contract (docs/graph.md) as data: topic names, types, QoS.

Plain data (no rclpy), so the recorder, replay, the launcher and the contract
test all read the same table. `qos` names a profile of `nerf_nav.nodes.qos`
(and, for bags, `nerf_nav.bag.writer.QOS_PROFILES`).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the graph."""

    name: str  #: absolute topic name
    msg_type: str  #: ROS 2 type, e.g. "nav_msgs/msg/OccupancyGrid"
    qos: str  #: profile name: sensor | reliable | local_costmap | latched | clock
    publisher: str  #: node that publishes it
    #: nodes that must be subscribed before the first sensor frame goes out (volatile
    #: topics only: a frame published before a subscription exists is lost to it)
    subscribers: tuple[str, ...] = ()
    #: nodes that subscribe only in lockstep (the simulator's /cmd_vel_stamped)
    lockstep_subscribers: tuple[str, ...] = ()


TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec("/clock", "rosgraph_msgs/msg/Clock", "clock", "sim_node"),
    TopicSpec("/odom", "nav_msgs/msg/Odometry", "reliable", "sim_node",
              ("stereo_costmap", "global_planner", "arc_selector")),
    TopicSpec("/stereo/left/image_rect", "sensor_msgs/msg/Image", "sensor", "sim_node", ("stereo_costmap",)),
    TopicSpec("/stereo/right/image_rect", "sensor_msgs/msg/Image", "sensor", "sim_node", ("stereo_costmap",)),
    TopicSpec("/stereo/left/camera_info", "sensor_msgs/msg/CameraInfo", "sensor", "sim_node", ("stereo_costmap",)),
    TopicSpec("/stereo/right/camera_info", "sensor_msgs/msg/CameraInfo", "sensor", "sim_node", ("stereo_costmap",)),
    TopicSpec("/rover/status", "nerf_nav_msgs/msg/RoverStatus", "reliable", "sim_node"),
    TopicSpec("/sim/true_costmap", "nav_msgs/msg/OccupancyGrid", "latched", "sim_node"),
    TopicSpec("/local_costmap", "nav_msgs/msg/OccupancyGrid", "local_costmap", "stereo_costmap",
              ("costmap_updater", "arc_selector", "sim_node")),
    TopicSpec("/global_costmap", "nav_msgs/msg/OccupancyGrid", "latched", "costmap_updater"),
    TopicSpec("/global_costmap/clusters", "nav_msgs/msg/OccupancyGrid", "latched", "costmap_updater"),
    TopicSpec("/goal_pose", "geometry_msgs/msg/PoseStamped", "latched", "launcher"),
    TopicSpec("/plan", "nav_msgs/msg/Path", "latched", "global_planner"),
    TopicSpec("/goal_unreachable", "std_msgs/msg/String", "latched", "global_planner"),
    TopicSpec("/cmd_vel", "geometry_msgs/msg/Twist", "reliable", "arc_selector"),
    TopicSpec("/cmd_vel_stamped", "geometry_msgs/msg/TwistStamped", "reliable", "arc_selector",
              lockstep_subscribers=("sim_node",)),
)

SERVICES: dict[str, str] = {
    "/nerf/get_features": "nerf_nav_msgs/srv/GetTerrainFeatures",
    "/nerf/render_top_down": "nerf_nav_msgs/srv/RenderTopDown",
}

#: Topics a sensor-replay re-run feeds into fresh planning nodes.
SENSOR_TOPICS = ("/clock", "/odom", "/stereo/left/image_rect", "/stereo/right/image_rect",
                 "/stereo/left/camera_info", "/stereo/right/camera_info", "/goal_pose", "/rover/status",
                 "/sim/true_costmap")


def expected_subscribers(name: str, graph_nodes, lockstep: bool = True) -> frozenset[str]:
    """The graph's nodes that subscribe topic `name`: its contract subscribers (and lockstep
    subscribers) among `graph_nodes`, plus the recorder on a volatile topic (it records every
    topic). The names a publisher waits to be matched with before frame 0."""
    spec = topic(name)
    nodes = set(graph_nodes)
    wanted = set(spec.subscribers) | (set(spec.lockstep_subscribers) if lockstep else set())
    if "recorder" in nodes and spec.qos != "latched":
        wanted.add("recorder")
    return frozenset(wanted & nodes)


def topic(name: str) -> TopicSpec:
    """The spec of topic `name` (KeyError if it is not in the contract)."""
    for spec in TOPICS:
        if spec.name == name:
            return spec
    raise KeyError(f"{name} is not a topic of the graph contract")

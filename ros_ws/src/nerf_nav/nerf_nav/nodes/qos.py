"""QoS profiles of the graph contract (shared/graph.md), in one place.

Latched maps use transient-local durability on BOTH publisher and subscriber
(Nav2 issue #4146: a volatile subscriber gets nothing from a latched publisher).
"""
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

#: /stereo/* images and camera infos (best effort, keep last 5).
SENSOR = qos_profile_sensor_data

#: /local_costmap: reliable, depth 1, volatile.
LOCAL_COSTMAP = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)

#: /global_costmap, /global_costmap/clusters, /goal_pose, /plan: latched.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL, history=HistoryPolicy.KEEP_LAST)

#: /odom, /cmd_vel, /cmd_vel_stamped, /rover/status: reliable, volatile, depth 10.
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)

#: /clock (rosgraph default QoS of the real simulator clocks).
CLOCK = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)

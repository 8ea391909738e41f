"""QoS profiles of the graph contract (docs/graph.md), in one place.

Built from the plain-data table `nerf_nav.qos_table` (reliability, durability, depth
per profile name), which the bag writer also reads; `BY_NAME` maps the profile names
of `contract.TopicSpec.qos` to these profiles (subscriber side), `PUBLISHED_BY_NAME`
to the profiles the graph's publishers offer.

Latched maps use transient-local durability on BOTH publisher and subscriber
(a volatile subscriber gets nothing from a latched publisher).
"""
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from nerf_nav import qos_table

_RELIABILITY = {qos_table.RELIABLE: ReliabilityPolicy.RELIABLE, qos_table.BEST_EFFORT: ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {qos_table.VOLATILE: DurabilityPolicy.VOLATILE,
               qos_table.TRANSIENT_LOCAL: DurabilityPolicy.TRANSIENT_LOCAL}


def profile(spec: qos_table.QosSpec, depth: int | None = None) -> QoSProfile:
    """The rclpy profile of a table entry (keep last `depth`, default the entry's)."""
    return QoSProfile(depth=spec.depth if depth is None else depth, reliability=_RELIABILITY[spec.reliability],
                      durability=_DURABILITY[spec.durability], history=HistoryPolicy.KEEP_LAST)


#: /stereo/* images and camera infos as subscribed: best effort, keep last 5 (sensor data).
SENSOR = profile(qos_table.PROFILES["sensor"])  # == rclpy qos_profile_sensor_data

#: ... as the simulator publishes them: reliable, keep last 10. A reliable publisher
#: matches best-effort sensor-data subscribers (the stereo costmap, RViz) and reliable
#: ones alike, so the recorder can ask for reliable delivery and keeps every frame even
#: on a loaded machine (best effort dropped 7 of 80 image frames in a loaded test run).
SENSOR_OUT = profile(qos_table.PUBLISHED["sensor"])

#: /local_costmap: reliable, depth 1, volatile.
LOCAL_COSTMAP = profile(qos_table.PROFILES["local_costmap"])

#: /global_costmap, /global_costmap/clusters, /goal_pose, /plan: latched.
LATCHED = profile(qos_table.PROFILES["latched"])

#: /odom, /cmd_vel, /cmd_vel_stamped, /rover/status: reliable, volatile, depth 10.
RELIABLE = profile(qos_table.PROFILES["reliable"])

#: /clock (rosgraph default QoS of the real simulator clocks).
CLOCK = profile(qos_table.PROFILES["clock"])

#: History of the `_IN` profiles: more than a burst of messages that reach a busy node.
#: In a run of the live bad-input probes (tests/system/test_bad_input.py: a dozen probe
#: frames in about a second), the updater, busy with them, published nine global
#: costmaps within milliseconds, and a history of 5 dropped the oldest of them before
#: the arc selector took them (a real frame's local costmap was lost the same way).
IN_DEPTH = 20

#: What a node that must answer every frame subscribes those topics with: the contract's
#: reliability and durability (so it matches the same publishers), with a history of
#: IN_DEPTH instead of 1. A reader keeps only its newest `depth` samples, so messages of
#: other stamps (a second publisher, a replay, probes) arriving while the node is busy
#: would replace the frame's own, and the frame would go unanswered.
LOCAL_COSTMAP_IN = profile(qos_table.PROFILES["local_costmap"], depth=IN_DEPTH)
LATCHED_IN = profile(qos_table.PROFILES["latched"], depth=IN_DEPTH)

#: profile name (contract.TopicSpec.qos) -> the contract's profile (as subscribed)
BY_NAME: dict[str, QoSProfile] = {"sensor": SENSOR, "reliable": RELIABLE, "local_costmap": LOCAL_COSTMAP,
                                  "latched": LATCHED, "clock": CLOCK}
#: profile name -> the profile the graph's publishers offer (sensor topics: SENSOR_OUT)
PUBLISHED_BY_NAME: dict[str, QoSProfile] = {**BY_NAME, "sensor": SENSOR_OUT}

#: history of a volatile replay publisher
REPLAY_DEPTH = 1000


def replay_qos(name: str) -> QoSProfile:
    """What a bag replay publishes profile `name` with: the publishers' reliability and
    durability; volatile ones get a deep history (a replay faster than real time would
    otherwise overwrite samples a reliable subscriber has not acknowledged yet), latched
    ones keep theirs (depth 1)."""
    p = PUBLISHED_BY_NAME[name]
    if p.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        return p
    return QoSProfile(depth=max(p.depth, REPLAY_DEPTH), reliability=p.reliability, durability=p.durability,
                      history=p.history)

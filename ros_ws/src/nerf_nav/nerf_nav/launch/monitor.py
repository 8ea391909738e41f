"""The launcher's own node: waits for the graph, sends the goal, follows the run.

Readiness means: every node name is in the graph, the NeRF services answer, and
the first /global_costmap (latched) has arrived, i.e. the updater has its prior.
Only then is /goal_pose published; sim_node starts driving when it receives it,
or ends the run at once with the terminal state REJECTED_GOAL if the goal is not
finite or outside the map (outcome "rejected_goal").
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid, Path
from rclpy.node import Node

from nerf_nav.contract import TOPICS
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import pose_stamped, stamp_key


def _rejected_goal_code() -> int:
    from nerf_nav_msgs.msg import RoverStatus

    return int(getattr(RoverStatus, "STATE_REJECTED_GOAL", 5))  # as sim_node publishes it


#: RoverStatus.state -> the run's outcome, for the terminal states
OUTCOMES = {2: "reached", 3: "stuck", 4: "timeout", _rejected_goal_code(): "rejected_goal"}
#: outcomes that end a run (a completed mission, or one that could not start on its goal)
TERMINAL_OUTCOMES = ("reached", "stuck", "timeout", "rejected_goal")


@dataclass
class RunResult:
    """Outcome of one run, written as the run's JSON summary."""

    outcome: str = "running"  #: reached | stuck | timeout | rejected_goal | crashed | interrupted | not_ready
    reached: bool = False
    stuck: bool = False
    true_cost: float = 0.0  #: integral of C* along the driven path
    perceived_cost: float = 0.0  #: local cost along the driven path (paper's metric)
    collisions: int = 0
    field_collisions: int = 0
    time_s: float = 0.0  #: sim time
    distance_m: float = 0.0
    replans: int = 0  #: /plan messages whose waypoints changed
    frames: int = 0
    command_timeouts: int = 0
    cycle_p50_ms: float = float("nan")  #: wall latency sensor frame -> /cmd_vel_stamped
    cycle_p95_ms: float = float("nan")
    wall_s: float = 0.0
    message: str = ""
    trajectory: list = field(default_factory=list)  #: [[t, x, y], ...] one per frame

    def as_dict(self) -> dict:
        return asdict(self)


class RunMonitor(Node):
    def __init__(self, goal_xy: tuple[float, float], context=None):
        super().__init__("launcher", context=context)
        self.goal_xy = goal_xy
        self.goal_pub = self.create_publisher(PoseStamped, "/goal_pose", qos.LATCHED)
        from nerf_nav_msgs.msg import RoverStatus
        from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

        self.status = None
        self.first_costmap = False
        self.result = RunResult()
        self._last_plan: np.ndarray | None = None
        self._frame_wall: dict[tuple[int, int], float] = {}
        self._latencies_ms: list[float] = []
        self._t_start = time.monotonic()
        self.create_subscription(RoverStatus, "/rover/status", self._on_status, qos.RELIABLE)
        self.create_subscription(OccupancyGrid, "/global_costmap", self._on_costmap, qos.LATCHED)
        self.create_subscription(Path, "/plan", self._on_plan, qos.LATCHED)
        self.create_subscription(TwistStamped, "/cmd_vel_stamped", self._on_cmd, qos.RELIABLE)
        self.features_client = self.create_client(GetTerrainFeatures, "/nerf/get_features")
        self.render_client = self.create_client(RenderTopDown, "/nerf/render_top_down")

    # --- readiness ---------------------------------------------------------
    def missing(self, node_names: list[str]) -> list[str]:
        """What the graph still lacks before the run may start (empty: ready)."""
        present = set(self.get_node_names())
        lacking = [n for n in node_names if n not in present]
        # A node is visible as soon as it exists, but it may still be starting up (the
        # planner compiles its A* kernel first) and miss frame 0 of a volatile topic:
        # seen once, a fresh clone's first run waited 10 s for a plan and diverged.
        for spec in TOPICS:
            wanted = [n for n in spec.subscribers if n in node_names and n in present]
            if "recorder" in node_names and "recorder" in present and spec.qos != "latched":
                wanted.append("recorder")  # a volatile message sent before it subscribes is not in the bag
            if wanted:
                subscribed = {info.node_name for info in self.get_subscriptions_info_by_topic(spec.name)}
                lacking += [f"{n} on {spec.name}" for n in wanted if n not in subscribed]
        if not self.features_client.service_is_ready():
            lacking.append("/nerf/get_features")
        if not self.render_client.service_is_ready():
            lacking.append("/nerf/render_top_down")
        if not self.first_costmap:
            lacking.append("first /global_costmap")
        return lacking

    def send_goal(self) -> None:
        self.goal_pub.publish(pose_stamped(self.goal_xy[0], self.goal_xy[1], 0.0, self.get_clock().now().to_msg()))
        self._t_start = time.monotonic()

    # --- following ---------------------------------------------------------
    def _on_costmap(self, _msg) -> None:
        self.first_costmap = True

    def _on_plan(self, msg: Path) -> None:
        xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses]).reshape(-1, 2)
        if self._last_plan is None or xy.shape != self._last_plan.shape or not np.allclose(xy, self._last_plan):
            if self._last_plan is not None and len(xy):
                self.result.replans += 1
            self._last_plan = xy

    def _on_status(self, msg) -> None:
        self.status = msg
        self._frame_wall.setdefault(stamp_key(msg.header.stamp), time.monotonic())
        r = self.result
        r.true_cost, r.perceived_cost = msg.true_cost, msg.perceived_cost
        r.collisions, r.distance_m, r.frames = msg.collisions, msg.distance_m, msg.frames
        r.field_collisions = msg.field_collisions
        r.command_timeouts = msg.command_timeouts
        r.time_s = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        r.reached, r.stuck, r.message = msg.goal_reached, msg.stuck, msg.message
        if not r.trajectory or r.trajectory[-1][0] != r.time_s:
            r.trajectory.append([round(r.time_s, 3), round(msg.pose.position.x, 3), round(msg.pose.position.y, 3)])
        r.outcome = OUTCOMES.get(msg.state, "running")

    def _on_cmd(self, msg: TwistStamped) -> None:
        t0 = self._frame_wall.pop(stamp_key(msg.header.stamp), None)
        if t0 is not None:
            self._latencies_ms.append(1e3 * (time.monotonic() - t0))

    @property
    def finished(self) -> bool:
        return self.result.outcome in TERMINAL_OUTCOMES

    def finalize(self, outcome: str | None = None) -> RunResult:
        r = self.result
        if outcome is not None:
            r.outcome = outcome
        if self._latencies_ms:
            r.cycle_p50_ms = float(np.percentile(self._latencies_ms, 50))
            r.cycle_p95_ms = float(np.percentile(self._latencies_ms, 95))
        r.wall_s = time.monotonic() - self._t_start
        return r

    def progress_line(self) -> str:
        s = self.status
        if s is None:
            return "waiting for /rover/status"
        d = s.distance_to_goal_m
        return (f"t={self.result.time_s:7.1f} s  to goal {d:6.1f} m  driven {s.distance_m:6.1f} m  "
                f"collisions {s.collisions}  true cost {s.true_cost:7.2f}  {s.message}")

"""arc_selector: /local_costmap + /plan + /odom + /goal_pose -> /cmd_vel (method.md section 5).

For every local costmap (one per sensor frame) the core
(`planning.arcs.ArcSelector`) scores the constant-curvature arcs against the
local goal (the point of /plan at lookahead_m, or the goal when close) and this
node publishes the chosen Twist on /cmd_vel and, with the sensor frame's stamp,
on /cmd_vel_stamped (the simulator's lockstep handshake).

With global_layer='max' the arcs are also scored on /global_costmap (the
updater's map of the same frame; lethal cells kept as marked, a decaying cost
halo around them from global_inflation.*), the Nav2 static layer under the
stereo obstacle layer (planning/arcs.py says why). The local costmap's lethal
cells are grown by the footprint first (local_inflation.*, planning/arcs.py
LOCAL_LAYER_INFLATION): the arcs are checked at the rover's centre.

Lockstep: the answer to frame t uses the /plan the planner computed from frame
t's update (the planner stamps /plan with the costmap stamp) and the
/global_costmap of frame t, so a run is deterministic; if they are not there
within plan_wait_s (wall) the latest ones are used and a warning says so. Within goal_tolerance_m of /goal_pose it
commands zero velocity.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import occupancy_to_arrays, path_to_xy, pose2d_from_pose, stamp_key
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import run_node, wall_timer
from nerf_nav.planning.arcs import (
    GLOBAL_LAYER_INFLATION, LOCAL_LAYER_INFLATION, ArcSelector, ArcSelectorConfig, goal_reached, local_goal_from_path,
)
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig, inflate, inflate_near
from nerf_nav.planning.occupancy import occupancy_to_cost


class ArcSelectorNode(Node):
    def __init__(self):
        super().__init__("arc_selector")
        self.config = declare_config(self, ArcSelectorConfig)
        self.lockstep = bool(self.declare_parameter("lockstep", True).value)
        self.plan_wait_s = float(self.declare_parameter("plan_wait_s", 10.0).value)
        self.global_inflation = declare_config(self, InflationConfig, prefix="global_inflation.",
                                               **dataclasses.asdict(GLOBAL_LAYER_INFLATION))
        self.local_inflation = declare_config(self, InflationConfig, prefix="local_inflation.",
                                              **dataclasses.asdict(LOCAL_LAYER_INFLATION))
        self.core = ArcSelector(self.config)
        self.use_global = self.config.global_layer != "none"
        self.global_maps: dict[tuple[int, int], Grid2D] = {}  # raw /global_costmap by stamp
        self.global_prior: Grid2D | None = None
        self.goal_xy: tuple[float, float] | None = None
        self.plan_xy = np.zeros((0, 2))
        self.plan_stamp = None
        self.odom: dict[tuple[int, int], tuple[float, float, float]] = {}
        self.pending: tuple[OccupancyGrid, float] | None = None  # costmap waiting for its plan
        self.cmd_pub = self.create_publisher(Twist, "/cmd_vel", qos.RELIABLE)
        self.stamped_pub = self.create_publisher(TwistStamped, "/cmd_vel_stamped", qos.RELIABLE)
        self.create_subscription(OccupancyGrid, "/local_costmap", self.on_costmap, qos.LOCAL_COSTMAP)
        self.create_subscription(Path, "/plan", self.on_plan, qos.LATCHED)
        self.create_subscription(Odometry, "/odom", self.on_odom, qos.RELIABLE)
        self.create_subscription(PoseStamped, "/goal_pose", self.on_goal, qos.LATCHED)
        if self.use_global:
            self.create_subscription(OccupancyGrid, "/global_costmap", self.on_global_costmap, qos.LATCHED)
        # Fallback for a plan that never comes (planner down): checked at 5 Hz, idle otherwise.
        wall_timer(self, 0.2, self.check_pending)
        self.get_logger().info(f"arc selector: lockstep={self.lockstep}; {describe_config(self.config)}; "
                               f"global_inflation: {describe_config(self.global_inflation)}; "
                               f"local_inflation: {describe_config(self.local_inflation)}")

    def _ready(self, msg: OccupancyGrid) -> bool:
        """Lockstep: this frame's plan and (global layer) global costmap are here."""
        key = stamp_key(msg.header.stamp)
        return (self.goal_xy is not None and self.plan_stamp == key
                and (not self.use_global or key in self.global_maps))

    def _answer_pending_if_ready(self) -> None:
        if self.pending is not None and self._ready(self.pending[0]):
            self.answer(self.pending[0])

    def on_goal(self, msg: PoseStamped) -> None:
        self.goal_xy = (msg.pose.position.x, msg.pose.position.y)
        self._answer_pending_if_ready()

    def on_global_costmap(self, msg: OccupancyGrid) -> None:
        try:
            values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
            # kept raw: the halo is added per frame, near the rover only (inflate_near)
            grid = Grid2D(occupancy_to_cost(values, self.config.lethal_cost), res, ox, oy, oyaw)
        except NerfNavError as exc:
            self.get_logger().warning(f"global costmap ignored: {exc}", throttle_duration_sec=5.0)
            return
        if self.goal_xy is None:
            # The prior (published before the launcher sends the goal) shares t = 0 with
            # frame 0's update: kept apart, so frame 0 waits for its update (determinism).
            self.global_prior = grid
            return
        self.global_maps[stamp_key(msg.header.stamp)] = grid
        while len(self.global_maps) > 5:
            self.global_maps.pop(next(iter(self.global_maps)))
        self._answer_pending_if_ready()

    def on_odom(self, msg: Odometry) -> None:
        self.odom[stamp_key(msg.header.stamp)] = pose2d_from_pose(msg.pose.pose)
        while len(self.odom) > 20:
            self.odom.pop(next(iter(self.odom)))

    def on_plan(self, msg: Path) -> None:
        try:
            self.plan_xy = path_to_xy(msg)
        except NerfNavError as exc:
            self.get_logger().warning(f"plan ignored: {exc}", throttle_duration_sec=5.0)
            return
        # Every plan answers one frame's costmap: the planner never plans on the prior, whose
        # stamp (the clock before the start) is no frame's (sim_node.stamp).
        self.plan_stamp = stamp_key(msg.header.stamp)
        self._answer_pending_if_ready()

    def on_costmap(self, msg: OccupancyGrid) -> None:
        if self.lockstep and not self._ready(msg):
            self.pending = (msg, time.monotonic())  # wait for the plan (and global map) of this frame
            return
        self.answer(msg)

    def check_pending(self) -> None:
        if self.pending is not None and time.monotonic() - self.pending[1] > self.plan_wait_s:
            self.get_logger().warning(f"no /plan (or /global_costmap) for this frame after {self.plan_wait_s:.0f} s: "
                                      "using the latest", throttle_duration_sec=10.0)
            self.answer(self.pending[0])

    def answer(self, msg: OccupancyGrid) -> None:
        self.pending = None
        cmd = Twist()
        key = stamp_key(msg.header.stamp)
        pose = self.odom.get(key) or (next(reversed(self.odom.values())) if self.odom else None)
        if pose is None or self.goal_xy is None:
            self.get_logger().warning("no odometry or goal yet: commanding stop", throttle_duration_sec=5.0)
        elif goal_reached(pose, self.goal_xy, self.config.goal_tolerance_m):
            self.get_logger().info("goal reached: stopping", once=True)
        else:
            try:
                values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
                grid = Grid2D(occupancy_to_cost(values, self.config.lethal_cost), res, ox, oy, oyaw)
                grid = inflate(grid, self.config.lethal_cost, self.local_inflation)
                local_goal = local_goal_from_path(self.plan_xy, pose, self.config.lookahead_m, self.goal_xy)
                global_map = None
                if self.use_global:
                    global_map = self.global_maps.get(key) or (
                        next(reversed(self.global_maps.values())) if self.global_maps else self.global_prior)
                    if global_map is not None:  # the arcs reach at most v * horizon from the rover
                        reach_m = self.config.v_m_s * self.config.arc_horizon_s
                        global_map = inflate_near(global_map, self.config.lethal_cost, self.global_inflation,
                                                  pose[:2], reach_m)
                choice = self.core.select(grid, pose, local_goal, global_map)
            except NerfNavError as exc:
                self.get_logger().warning(f"arc selection failed, stopping: {exc}", throttle_duration_sec=5.0)
            else:
                cmd.linear.x, cmd.angular.z = float(choice.v_m_s), float(choice.omega_rad_s)
                if choice.mode == "blocked":
                    self.get_logger().warning(choice.reason, throttle_duration_sec=5.0)
                elif choice.mode == "rotate":
                    self.get_logger().info(choice.reason, throttle_duration_sec=5.0)
        self.cmd_pub.publish(cmd)
        stamped = TwistStamped()
        stamped.header.stamp = msg.header.stamp
        stamped.header.frame_id = "base_link"
        stamped.twist = cmd
        self.stamped_pub.publish(stamped)


def main(args=None):
    return run_node(ArcSelectorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""global_planner: /global_costmap + /odom + /goal_pose -> /plan (method.md section 6).

A* (`planning.astar.plan`) from the rover to the goal on every new global
costmap (lethal cells first grown by the rover footprint, `planning.inflation`), at most max_rate_hz (sim time); between replans, and whenever the new
path is not cheaper than the remaining current path by replace_margin
(hysteresis, method.md section 9: planners that always take the newest path
flip between near-equal routes), the current path is republished. Every costmap
with its frame's odometry (same stamp) is answered with a /plan stamped like it,
which the arc selector's lockstep relies on; the prior, stamped before the first
frame, has none and is not planned on. Failures (goal off the map, start/goal lethal, no path) are logged
and answered with an empty Path: the rover then heads for the goal directly.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    occupancy_to_arrays, path_msg, pose2d_from_pose, seconds_from_stamp, stamp_key,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import run_node
from nerf_nav.planning import astar
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig, inflate
from nerf_nav.planning.occupancy import occupancy_to_cost


class GlobalPlannerNode(Node):
    def __init__(self):
        super().__init__("global_planner")
        self.config = declare_config(self, astar.AStarConfig)
        self.inflation = declare_config(self, InflationConfig, prefix="inflation.")
        self.max_rate_hz = float(self.declare_parameter("max_rate_hz", 1.0).value)
        self.replace_margin = float(self.declare_parameter("replace_margin", 0.05).value)
        astar.warmup()
        self.raw_costmap: Grid2D | None = None  # the latest /global_costmap, inflated only when A* runs
        self.costmap: Grid2D | None = None  # the inflated map of the latest replan
        self.pose: tuple[float, float, float] | None = None
        self.poses: dict[tuple[int, int], tuple[float, float, float]] = {}  # odometry by stamp
        self.waiting: OccupancyGrid | None = None  # a costmap that came before the goal or its odometry
        self.goal_xy: tuple[float, float] | None = None
        self.current: astar.PlanResult | None = None
        self.last_plan_time_s = -math.inf
        self.replans = 0
        self.pub = self.create_publisher(Path, "/plan", qos.LATCHED)
        self.create_subscription(OccupancyGrid, "/global_costmap", self.on_costmap, qos.LATCHED)
        self.create_subscription(Odometry, "/odom", self.on_odom, qos.RELIABLE)
        self.create_subscription(PoseStamped, "/goal_pose", self.on_goal, qos.LATCHED)
        self.get_logger().info(f"global planner: max_rate_hz={self.max_rate_hz}, "
                               f"replace_margin={self.replace_margin}; {describe_config(self.config)}; {describe_config(self.inflation)}")

    def on_odom(self, msg: Odometry) -> None:
        key = stamp_key(msg.header.stamp)
        self.poses[key] = pose2d_from_pose(msg.pose.pose)
        while len(self.poses) > 20:
            self.poses.pop(next(iter(self.poses)))
        if self.waiting is not None and self.goal_xy is not None and stamp_key(self.waiting.header.stamp) == key:
            msg, self.waiting = self.waiting, None  # the costmap that came before its frame's odometry
            self.on_costmap(msg)

    def on_goal(self, msg: PoseStamped) -> None:
        self.goal_xy = (msg.pose.position.x, msg.pose.position.y)
        self.current = None  # a new goal always replans
        self.last_plan_time_s = -math.inf
        if self.waiting is not None:  # answer the costmap that came first
            msg, self.waiting = self.waiting, None
            self.on_costmap(msg)

    def on_costmap(self, msg: OccupancyGrid) -> None:
        try:
            values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
            grid = Grid2D(occupancy_to_cost(values, self.config.lethal_cost), res, ox, oy, oyaw)
            self.raw_costmap = grid
        except NerfNavError as exc:
            self.get_logger().warning(f"global costmap ignored: {exc}", throttle_duration_sec=5.0)
            return
        # The rover pose of this costmap's frame (the updater stamps each update with its
        # sensor frame's stamp, the odometry's). A costmap without one waits for it: the
        # prior (stamped before the first frame) is never planned on, so which of the prior
        # and frame 0's update reached this node first cannot change the plan.
        pose = self.poses.get(stamp_key(msg.header.stamp))
        if self.goal_xy is None or pose is None:
            self.waiting = msg  # answered once the goal / its odometry is there
            return
        self.pose = pose
        now_s = seconds_from_stamp(msg.header.stamp)
        # Rate limit in sim time; a costmap of the same instant as the last plan always replans.
        if self.current is not None and 0.0 < now_s - self.last_plan_time_s < 1.0 / self.max_rate_hz:
            self.publish(self.current, msg)  # rate limit: answer with the current path
            return
        self.last_plan_time_s = now_s
        self.publish(self.replan(), msg)

    def replan(self) -> astar.PlanResult | None:
        # inflation (footprint, decay band, cone halo: ~40 ms on 600 x 300) only for a replan,
        # not for the rate-limited costmaps answered with the current path
        self.costmap = inflate(self.raw_costmap, self.config.lethal_cost, self.inflation)
        start = self.pose[:2]
        try:
            new = astar.plan(self.costmap, start, self.goal_xy, self.config)
        except NerfNavError as exc:
            self.get_logger().warning(f"no plan: {type(exc).__name__}: {exc}", throttle_duration_sec=5.0)
            return None
        if self.current is not None:
            remaining = self._remaining_cells(self.current.cells)
            old_cost = astar.path_cost(self.costmap, remaining, self.config)
            if not astar.should_replace_path(old_cost, new.cost, self.replace_margin):
                return self.current
        if self.current is None or not np.array_equal(new.cells, self.current.cells):
            self.replans += 1
            self.get_logger().info(f"new plan #{self.replans}: {new.length_m:.0f} m, cost {new.cost:.1f}")
        self.current = new
        return new

    def _remaining_cells(self, cells: np.ndarray) -> np.ndarray:
        """The current path from the cell nearest to the rover on."""
        i, j, inside = self.costmap.world_to_cell(np.asarray(self.pose[:2]))
        if not inside:
            return cells
        k = int(np.argmin(np.abs(cells[:, 0] - i) + np.abs(cells[:, 1] - j)))
        return cells[k:]

    def publish(self, result: astar.PlanResult | None, costmap_msg: OccupancyGrid) -> None:
        stamp = costmap_msg.header.stamp
        if result is None:
            self.pub.publish(path_msg(np.zeros((0, 2)), np.zeros(0), stamp))
        else:
            self.pub.publish(path_msg(result.path_xy, result.headings_rad, stamp))


def main(args=None):
    return run_node(GlobalPlannerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

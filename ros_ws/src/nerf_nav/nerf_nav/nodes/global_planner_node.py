"""global_planner: /global_costmap + /odom + /goal_pose -> /plan, /goal_unreachable
(docs/method.md section 6).

Wires one `planning.replanner.Replanner` (rate limit in sim time, A* on the inflated
map, path hysteresis, unreachable-goal policy) to ROS. Every costmap with its frame's
odometry (same stamp) is answered with a /plan stamped like it, which the arc
selector's lockstep relies on; the prior, stamped before the first frame, has none
and is not planned on. A frame on which A* finds no path is answered with an empty
Path (the rover then heads for the goal directly). After unreachable_after_replans
consecutive replans that prove the goal unreachable (goal cell lethal, or no passable
connection), the reason is published once on /goal_unreachable (std_msgs/String,
reliable, transient local); sim_node ends the run with the terminal status
REJECTED_GOAL. With progress_timeout_s > 0, a rover that makes no progress has the
way ahead on its path blocked for the planner (planning/progress.py); the node logs it.

Bad input (runtime.InputGuard, counted on /diagnostics): an odometry with a
non-finite pose is rejected; a goal that is not finite or lies outside the
global costmap is rejected and clears the goal (nothing is planned toward it;
sim_node ends the run with a rejected-goal status); a malformed global costmap
is rejected and its frame answered with the current path. Parameters are
checked at start-up (max_rate_hz > 0, 0 <= replace_margin < 1,
unreachable_after_replans >= 0).
"""
from __future__ import annotations

from collections import OrderedDict

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node
from std_msgs.msg import String

from nerf_nav.errors import InputError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    goal_xy, occupancy_to_grid, odometry_pose2d, path_msg, seconds_from_stamp, stamp_key,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import InputGuard, run_node
from nerf_nav.planning import astar
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig
from nerf_nav.planning.replanner import Replanner, ReplannerConfig


#: costmaps kept waiting for the goal or their frame's odometry; the oldest beyond it is
#: answered with the current path (a frame never goes without its /plan)
MAX_WAITING = 20


class GlobalPlannerNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("global_planner", **node_kwargs)
        self.config = declare_config(self, astar.AStarConfig)
        self.inflation = declare_config(self, InflationConfig, prefix="inflation.")
        self.policy = declare_config(self, ReplannerConfig)
        self.core = Replanner(self.config, self.inflation, self.policy)
        astar.warmup()
        self.raw_costmap: Grid2D | None = None  # the latest /global_costmap, inflated only when A* runs
        self.poses: dict[tuple[int, int], tuple[float, float, float]] = {}  # odometry by stamp
        # costmaps that came before the goal or their frame's odometry, by stamp (bounded)
        self.waiting: OrderedDict[tuple[int, int], OccupancyGrid] = OrderedDict()
        self.pub = self.create_publisher(Path, "/plan", qos.LATCHED)
        self.unreachable_pub = self.create_publisher(String, "/goal_unreachable", qos.LATCHED)
        self.guard = InputGuard(self)
        self.guard.subscription(OccupancyGrid, "/global_costmap", self.on_costmap, qos.LATCHED_IN,
                                on_reject=self.answer_with_current)
        self.guard.subscription(Odometry, "/odom", self.on_odom, qos.RELIABLE)
        self.guard.subscription(PoseStamped, "/goal_pose", self.on_goal, qos.LATCHED, on_reject=self.clear_goal)
        self.get_logger().info(f"global planner: {describe_config(self.policy)}; {describe_config(self.config)}; "
                               f"{describe_config(self.inflation)}")

    @property
    def goal_xy(self) -> tuple[float, float] | None:
        return self.core.goal_xy

    @property
    def replans(self) -> int:
        return self.core.replans

    def on_odom(self, msg: Odometry) -> None:
        key = stamp_key(msg.header.stamp)
        self.poses[key] = odometry_pose2d(msg)
        while len(self.poses) > 20:
            self.poses.pop(next(iter(self.poses)))
        if self.goal_xy is not None and key in self.waiting:
            self.on_costmap(self.waiting.pop(key))  # the costmap that came before its frame's odometry

    def on_goal(self, msg: PoseStamped) -> None:
        xy = goal_xy(msg)
        if self.raw_costmap is not None and not self.raw_costmap.world_to_cell(np.asarray(xy))[2]:
            g = self.raw_costmap
            raise InputError(f"goal pose.position=({xy[0]:.2f}, {xy[1]:.2f}) is outside the global costmap "
                             f"({g.shape[1]}x{g.shape[0]} cells at ({g.origin_x_m:g}, {g.origin_y_m:g}) m)")
        self.core.set_goal(xy)  # a new goal always replans
        waiting, self.waiting = self.waiting, OrderedDict()
        for msg in waiting.values():  # answer the costmaps that came first (those with their odometry)
            self.on_costmap(msg)

    def clear_goal(self, _msg=None) -> None:
        """A rejected goal: no goal any more (costmaps wait, nothing is planned toward it)."""
        self.core.clear_goal()

    def answer_with_current(self, msg: OccupancyGrid) -> None:
        """A global costmap that could not be used still gets its frame's answer: the current path."""
        if self.goal_xy is not None:
            self.publish(self.core.current, msg)

    def on_costmap(self, msg: OccupancyGrid) -> None:
        self.raw_costmap = occupancy_to_grid(msg, self.config.lethal_cost)
        # The rover pose of this costmap's frame (the updater stamps each update with its
        # sensor frame's stamp, the odometry's). A costmap without one waits for it: the
        # prior (stamped before the first frame) is never planned on, so which of the prior
        # and frame 0's update reached this node first cannot change the plan.
        pose = self.poses.get(stamp_key(msg.header.stamp))
        if self.goal_xy is None or pose is None:
            self.waiting[stamp_key(msg.header.stamp)] = msg  # answered once the goal / its odometry is there
            while len(self.waiting) > MAX_WAITING:
                self.answer_with_current(self.waiting.popitem(last=False)[1])  # bounded, but answered
            return
        out = self.core.step(self.raw_costmap, pose[:2], seconds_from_stamp(msg.header.stamp))
        if out.failure:
            self.get_logger().warning(f"no plan: {out.failure}", throttle_duration_sec=5.0)
        if out.blocked:
            self.get_logger().warning(out.blocked)
        if out.cleared:
            self.get_logger().warning(out.cleared, throttle_duration_sec=5.0)
        if out.changed:
            self.get_logger().info(f"new plan #{self.core.replans}: {out.path.length_m:.0f} m, cost {out.path.cost:.1f}")
        if out.unreachable:
            self.get_logger().error(out.unreachable)
            self.unreachable_pub.publish(String(data=out.unreachable))
        self.publish(out.path, msg)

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

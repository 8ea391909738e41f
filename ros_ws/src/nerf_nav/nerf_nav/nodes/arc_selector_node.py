"""arc_selector: /local_costmap + /plan + /odom + /goal_pose -> /cmd_vel (docs/method.md section 5).

For every local costmap (one per sensor frame) the core
(`planning.arc_cycle.ArcCycle`, which holds each frame's inputs by stamp and calls
`planning.arcs.ArcSelector`) scores the constant-curvature arcs against the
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
within plan_wait_s (wall, 30 s: the planner and the updater answer every frame, so
only a dead or starved node trips it, well before the simulator's 60 s lockstep
timeout) the latest ones are used and a warning says so. Within goal_tolerance_m of /goal_pose it
commands zero velocity. In both modes a costmap waits (at most plan_wait_s) for
a goal and for the odometry of its own frame (same stamp), so the pose an answer
uses never depends on which message came first.

Bad input (runtime.InputGuard): an odometry or goal with a non-finite pose, a
plan with NaN waypoints or a malformed global costmap is rejected and counted
(/diagnostics); a rejected goal clears the goal (the rover stops). A malformed
/local_costmap is answered at once with a stop command on /cmd_vel_stamped, so
the simulator's lockstep never waits for it.
"""
from __future__ import annotations

import dataclasses
import time

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.node import Node

from nerf_nav.contract import expected_subscribers
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    goal_xy, occupancy_to_arrays, occupancy_to_grid, odometry_pose2d, path_to_xy, stamp_key,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import InputGuard, MatchedPublisher, declare_graph_nodes, require_positive, run_node
from nerf_nav.planning.arc_cycle import ArcCycle
from nerf_nav.planning.arcs import GLOBAL_LAYER_INFLATION, LOCAL_LAYER_INFLATION, ArcSelectorConfig
from nerf_nav.planning.inflation import InflationConfig


class ArcSelectorNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("arc_selector", **node_kwargs)
        self.config = declare_config(self, ArcSelectorConfig)
        self.lockstep = bool(self.declare_parameter("lockstep", True).value)
        self.plan_wait_s = float(self.declare_parameter("plan_wait_s", 30.0).value)
        require_positive(plan_wait_s=self.plan_wait_s)
        self.global_inflation = declare_config(self, InflationConfig, prefix="global_inflation.",
                                               **dataclasses.asdict(GLOBAL_LAYER_INFLATION))
        self.local_inflation = declare_config(self, InflationConfig, prefix="local_inflation.",
                                              **dataclasses.asdict(LOCAL_LAYER_INFLATION))
        self.core = ArcCycle(self.config, self.local_inflation, self.global_inflation, self.lockstep)
        self.cmd_pub = self.create_publisher(Twist, "/cmd_vel", qos.RELIABLE)
        self.guard = InputGuard(self)
        # frame 0's command waits until the simulator and the recorder are matched
        expected = expected_subscribers("/cmd_vel_stamped", declare_graph_nodes(self), self.lockstep)
        self.stamped_pub = MatchedPublisher(self, self.guard, TwistStamped, "/cmd_vel_stamped", qos.RELIABLE,
                                            expected=expected)
        self.guard.subscription(OccupancyGrid, "/local_costmap", self.on_costmap, qos.LOCAL_COSTMAP_IN,
                                on_reject=self.answer_stop)
        self.guard.subscription(Path, "/plan", self.on_plan, qos.LATCHED_IN)
        self.guard.subscription(Odometry, "/odom", self.on_odom, qos.RELIABLE)
        self.guard.subscription(PoseStamped, "/goal_pose", self.on_goal, qos.LATCHED, on_reject=self.clear_goal)
        if self.core.use_global:
            self.guard.subscription(OccupancyGrid, "/global_costmap", self.on_global_costmap, qos.LATCHED_IN)
        # Fallback for a plan that never comes (planner down): checked at 5 Hz, idle otherwise.
        self.guard.timer(0.2, self.check_pending, "plan_wait timer")
        self.get_logger().info(f"arc selector: lockstep={self.lockstep}; {describe_config(self.config)}; "
                               f"global_inflation: {describe_config(self.global_inflation)}; "
                               f"local_inflation: {describe_config(self.local_inflation)}")

    @property
    def goal_xy(self) -> tuple[float, float] | None:
        return self.core.goal_xy

    @property
    def odom(self) -> dict:
        return self.core.odom

    @property
    def pending(self) -> dict:
        return self.core.pending

    def _answer_pending_if_ready(self) -> None:
        for msg in self.core.take_ready():
            self.answer(msg)

    def on_goal(self, msg: PoseStamped) -> None:
        self.core.set_goal(goal_xy(msg))
        self._answer_pending_if_ready()

    def clear_goal(self, _msg=None) -> None:
        """A rejected goal replaces the goal by none: the rover stops (the run ends at sim_node)."""
        self.core.clear_goal()

    def on_global_costmap(self, msg: OccupancyGrid) -> None:
        self.core.add_global_map(stamp_key(msg.header.stamp), occupancy_to_grid(msg, self.config.lethal_cost))
        if self.core.goal_xy is not None:
            self._answer_pending_if_ready()

    def on_odom(self, msg: Odometry) -> None:
        self.core.add_pose(stamp_key(msg.header.stamp), odometry_pose2d(msg))
        self._answer_pending_if_ready()

    def on_plan(self, msg: Path) -> None:
        # stamped like the costmap it answers: the planner never plans on the prior, whose
        # stamp (the clock before the start) is no frame's (sim_node.stamp)
        self.core.add_plan(stamp_key(msg.header.stamp), path_to_xy(msg))
        self._answer_pending_if_ready()

    def on_costmap(self, msg: OccupancyGrid) -> None:
        occupancy_to_arrays(msg)  # a malformed grid is rejected here and answered at once (answer_stop)
        key = stamp_key(msg.header.stamp)
        if not self.core.ready(key):  # wait for the goal, odometry (and plan, global map) of this frame
            for oldest in self.core.wait(key, msg, time.monotonic()):  # bounded: answered with what is there
                self.answer(oldest)
            return
        self.answer(msg)

    def check_pending(self) -> None:
        for msg in self.core.take_overdue(time.monotonic(), self.plan_wait_s):
            self.get_logger().warning(f"no goal, odometry, /plan or /global_costmap for this frame after "
                                      f"{self.plan_wait_s:.0f} s: using the latest", throttle_duration_sec=10.0)
            self.answer(msg)

    def answer_stop(self, msg: OccupancyGrid) -> None:
        """Answer the frame of `msg` with zero velocity (it could not be processed)."""
        self.publish_command(Twist(), msg.header.stamp)

    def answer(self, msg: OccupancyGrid) -> None:
        self.core.forget(stamp_key(msg.header.stamp))
        cmd = self.guard.call("arc selection", self.command_for, msg)
        self.publish_command(cmd if cmd is not None else Twist(), msg.header.stamp)

    def command_for(self, msg: OccupancyGrid) -> Twist:
        out = self.core.command(stamp_key(msg.header.stamp), lambda: occupancy_to_grid(msg, self.config.lethal_cost))
        log = self.get_logger()  # one call site per reason: each is throttled on its own
        if out.log == "no_input":
            log.warning(out.message, throttle_duration_sec=5.0)
        elif out.log == "reached":
            log.info(out.message, once=True)
        elif out.log == "failed":
            log.warning(out.message, throttle_duration_sec=5.0)
        elif out.log == "blocked":
            log.warning(out.message, throttle_duration_sec=5.0)
        elif out.log == "backup":
            log.warning(out.message, throttle_duration_sec=5.0)
        elif out.log == "rotate":
            log.info(out.message, throttle_duration_sec=5.0)
        elif out.log == "slow":
            log.info(out.message, throttle_duration_sec=5.0)
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = out.v_m_s, out.omega_rad_s
        return cmd

    def publish_command(self, cmd: Twist, stamp) -> None:
        self.cmd_pub.publish(cmd)
        stamped = TwistStamped()
        stamped.header.stamp = stamp
        stamped.header.frame_id = "base_link"
        stamped.twist = cmd
        self.stamped_pub.publish(stamped)


def main(args=None):
    return run_node(ArcSelectorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

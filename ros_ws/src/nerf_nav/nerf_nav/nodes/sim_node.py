"""sim_node: the simulated lunar site and rover (`sim.simulation.Simulation`) on the graph.

The run loop (start, lockstep handshake, timeouts, real-time stepping, the end of a run)
is the core `sim.lockstep.RunLoop`; this node wires it and the simulation to topics.

Publishes /clock, /odom, the rectified stereo pair + camera infos (one sensor
frame, every topic with the same stamp) and /rover/status; drives the rover with
/cmd_vel (real time) or /cmd_vel_stamped (lockstep). Starts when /goal_pose
arrives (the launcher sends it once the graph is ready).

Lockstep (default): publish frame t, wait for the /cmd_vel_stamped whose stamp is
t, apply it, advance replan_period_s of sim time in physics_dt_s steps, publish
frame t + period. A command that does not come within lockstep_timeout_s (wall)
is counted in RoverStatus.command_timeouts and logged, and the rover is held
still for that period: a missing planner never hangs the run silently.
Real time: the rover integrates the latest /cmd_vel with the wall clock and a
frame is published every replan_period_s.

Stamps: once the mission starts, sim time t is stamped t + 1 ns. The clock before the
start reads 0, and the prior global costmap is stamped then; frame 0 would share that
stamp otherwise, and a node that got the prior late (after frame 0's odometry) could
not tell it from frame 0's update (a lockstep race seen in `replay.py --rerun`).

Goals are validated where they enter: a /goal_pose that is not finite or lies
outside the scenario's region ends the run (before or during it) with the
terminal state REJECTED_GOAL (message "rejected_goal: ..."), repeated like every
terminal status; the rover never drives toward it. So does a goal the global planner
proves unreachable (/goal_unreachable, its reason in the message). Other bad input (a malformed
/local_costmap, a non-finite command) is rejected and counted on /diagnostics
(runtime.InputGuard); a rejected lockstep command holds the rover still for
that period.

The true costmap of the site (the oracle's map, `Simulation.true_costmap`) goes out
once at start-up on /sim/true_costmap (latched, stamped with the clock before the start).

Perceived cost (the paper's metric) is the latest /local_costmap's cost under
the rover, integrated along the driven path.
"""
from __future__ import annotations

import time

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from nerf_nav.contract import expected_subscribers
from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    array_to_image, camera_info_msg, goal_xy, grid_to_occupancy, occupancy_to_grid, odometry_msg, rover_state_code,
    rover_status_msg, stamp_from_seconds, stamp_key,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import InputGuard, declare_graph_nodes, require_positive, run_node, wanted_subscriptions
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import cost_to_occupancy
from nerf_nav.sim.lockstep import REJECTED_GOAL, TERMINAL_STATES, RunLoop, Step  # noqa: F401 - re-exported
from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.simulation import Simulation, SimulationConfig

state_code = rover_state_code  # RoverStatus.state of a run state


class SimNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("sim_node", **node_kwargs)
        from nerf_nav_msgs.msg import RoverStatus

        scenario_path = self.declare_parameter("scenario_path", "").value
        seed = int(self.declare_parameter("seed", -1).value)
        lockstep = bool(self.declare_parameter("lockstep", True).value)
        period_s = float(self.declare_parameter("replan_period_s", 2.0).value)  # [s]
        timeout_s = float(self.declare_parameter("lockstep_timeout_s", 60.0).value)
        self.lethal_cost = float(self.declare_parameter("lethal_cost", 10.0).value)
        config = declare_config(self, SimulationConfig)
        self.graph_nodes = declare_graph_nodes(self)  # frame 0 waits for those that subscribe (RunLoop.set_goal)
        if not scenario_path:
            raise NerfNavError("parameter scenario_path is empty")
        require_positive(replan_period_s=period_s, lockstep_timeout_s=timeout_s, lethal_cost=self.lethal_cost)
        self.scenario = load_scenario(scenario_path, seed=None if seed < 0 else seed)
        r = self.scenario.region
        self.region = (r.x_min, r.y_min, r.x_max, r.y_max)
        self.sim = Simulation(self.scenario, config)
        self.sim.set_perceived_cost_lookup(self._perceived_cost_at)
        self.loop = RunLoop(self.sim, lockstep, period_s, timeout_s)
        self.local_costmap: Grid2D | None = None

        self.clock_pub = self.create_publisher(Clock, "/clock", qos.CLOCK)
        self.odom_pub = self.create_publisher(Odometry, "/odom", qos.RELIABLE)
        self.image_pubs = {side: self.create_publisher(Image, f"/stereo/{side}/image_rect", qos.SENSOR_OUT)
                           for side in ("left", "right")}
        self.info_pubs = {side: self.create_publisher(CameraInfo, f"/stereo/{side}/camera_info", qos.SENSOR_OUT)
                          for side in ("left", "right")}
        # the frame publishers and the graph nodes each must be matched with before frame 0
        self.frame_pubs = [(p, expected_subscribers(p.topic_name, self.graph_nodes))
                           for p in (self.odom_pub, *self.image_pubs.values(), *self.info_pubs.values())]
        self.status_pub = self.create_publisher(RoverStatus, "/rover/status", qos.RELIABLE)
        self.truth_pub = self.create_publisher(OccupancyGrid, "/sim/true_costmap", qos.LATCHED)
        self.guard = InputGuard(self)
        self.guard.subscription(PoseStamped, "/goal_pose", self.on_goal, qos.LATCHED)
        self.guard.subscription(String, "/goal_unreachable", self.on_goal_unreachable, qos.LATCHED)
        self.guard.subscription(OccupancyGrid, "/local_costmap", self.on_local_costmap, qos.LOCAL_COSTMAP_IN)
        if lockstep:
            self.guard.subscription(TwistStamped, "/cmd_vel_stamped", self.on_cmd_stamped, qos.RELIABLE,
                                    on_reject=lambda _msg: self.run(self.loop.command_rejected()))
        else:
            self.guard.subscription(Twist, "/cmd_vel", self.on_cmd, qos.RELIABLE)
        self.loop.last_wall_s = time.monotonic()
        self.guard.timer(0.05, self.on_tick, "tick")
        self.publish_true_costmap()
        self.get_logger().info(
            f"sim {self.scenario.name} seed {self.scenario.seed}: {'lockstep' if lockstep else 'real time'}, "
            f"period {period_s} s; {describe_config(config)}")

    # --- inputs ------------------------------------------------------------
    def on_goal(self, msg: PoseStamped) -> None:
        if self.loop.rejected_goal is not None:
            return  # the run has ended
        try:
            x, y = goal_xy(msg, self.region)
            step = self.loop.set_goal(x, y, time.monotonic(), matched=self.frame_subscribers_matched())
        except NerfNavError as exc:
            self.run(self.loop.end_on_rejected_goal(str(exc), time.monotonic()))
            raise  # counted by the guard
        self.run(step)

    def on_goal_unreachable(self, msg: String) -> None:
        """The planner proved the goal unreachable on its map: the run ends (REJECTED_GOAL)."""
        self.run(self.loop.goal_unreachable(msg.data, time.monotonic()))

    def on_tick(self) -> None:
        pending = self.loop.start_pending_s is not None
        self.run(self.loop.tick(time.monotonic(), matched=pending and self.frame_subscribers_matched()))

    def frame_subscribers_matched(self) -> bool:
        """Every subscription this node sees on a frame topic is matched to its publisher (the
        graph view comes before the match; a frame sent in between is lost to that reader)."""
        return all(p.get_subscription_count() >= wanted_subscriptions(self, p.topic_name, expected)
                   for p, expected in self.frame_pubs)

    def on_local_costmap(self, msg: OccupancyGrid) -> None:
        self.local_costmap = occupancy_to_grid(msg, self.lethal_cost)
        self.run(self.loop.observed(stamp_key(msg.header.stamp)))  # a command held for it goes on

    def _perceived_cost_at(self, x: float, y: float) -> float | None:
        if self.local_costmap is None:
            return None
        c = float(self.local_costmap.sample(np.array([[x, y]]))[0])
        return c if np.isfinite(c) else None

    def on_cmd_stamped(self, msg: TwistStamped) -> None:
        self.run(self.loop.command_for(stamp_key(msg.header.stamp), msg.twist.linear.x, msg.twist.angular.z,
                                       time.monotonic(), hold=self.count_publishers("/local_costmap") > 0))

    def on_cmd(self, msg: Twist) -> None:
        self.loop.real_time_command(msg.linear.x, msg.angular.z)

    # --- outputs -----------------------------------------------------------
    def run(self, step: Step) -> None:
        """Do what the run loop says: log, count a refused command, publish clock, frame, status."""
        log = self.get_logger()
        for level, message in step.logs:  # one call site per level (rclpy refuses a site changing level)
            if level == "error":
                log.error(message)
            elif level == "warning":
                log.warning(message)
            else:
                log.info(message)
        if step.rejected_command:
            self.guard.reject("/cmd_vel_stamped", step.rejected_command)
        if step.clock:
            self.publish_clock()
        if step.frame:
            self.publish_frame()
        if step.status:
            self.publish_status()

    def stamp(self, t_s: float):
        """Sim time -> stamp: + 1 ns once started, so time 0 before the start (the prior's) is no frame's."""
        return stamp_from_seconds(t_s, offset_ns=self.loop.stamp_offset_ns)

    def publish_clock(self) -> None:
        self.clock_pub.publish(Clock(clock=self.stamp(self.sim.sim_time_s)))
    def publish_frame(self) -> None:
        frame = self.sim.sensor_frame()
        stamp = self.stamp(frame.stamp_s)
        self.publish_clock()
        st = self.sim.status()
        self.odom_pub.publish(odometry_msg(frame.pose, st.speed_m_s, st.yaw_rate_rad_s, stamp))
        for side, info in (("left", frame.left_info), ("right", frame.right_info)):
            self.info_pubs[side].publish(camera_info_msg(info, stamp, info["frame_id"]))
        self.image_pubs["left"].publish(array_to_image(frame.left_rgb, stamp, frame.left_info["frame_id"]))
        self.image_pubs["right"].publish(array_to_image(frame.right_rgb, stamp, frame.right_info["frame_id"]))
        self.loop.frame_sent(stamp_key(stamp), time.monotonic())
        self.publish_status(stamp)

    def publish_true_costmap(self) -> None:
        """The site's true costmap (the oracle's map), stamped with the clock before the start."""
        truth = self.sim.true_costmap()
        self.truth_pub.publish(grid_to_occupancy(truth, cost_to_occupancy(truth.data, self.lethal_cost),
                                                 self.stamp(0.0)))

    def publish_status(self, stamp=None) -> None:
        st = self.sim.status()
        state, message = self.loop.state_and_message()
        self.status_pub.publish(rover_status_msg(st, stamp or self.stamp(st.sim_time_s), self.loop.command_timeouts,
                                                 state, message))

    def close_outputs(self) -> None:
        """Release the GL context before the middleware teardown (run_node; idempotent)."""
        self.sim.close()

    def destroy_node(self):
        self.close_outputs()
        return super().destroy_node()


def main(args=None):
    return run_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

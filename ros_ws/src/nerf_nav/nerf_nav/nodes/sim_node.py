"""sim_node: the simulated lunar site and rover (`sim.simulation.Simulation`) on the graph.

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

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    BASE_FRAME, MAP_FRAME, array_to_image, camera_info_msg, occupancy_to_arrays, quaternion_from_rpy,
    stamp_from_seconds, stamp_key,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import run_node, wall_timer
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import occupancy_to_cost
from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.simulation import Simulation, SimulationConfig

_STATE_CODES = {"waiting": 0, "driving": 1, "goal_reached": 2, "stuck": 3, "timeout": 4}


class SimNode(Node):
    def __init__(self):
        super().__init__("sim_node")
        from nerf_nav_msgs.msg import RoverStatus

        self._status_type = RoverStatus
        scenario_path = self.declare_parameter("scenario_path", "").value
        seed = int(self.declare_parameter("seed", -1).value)
        self.lockstep = bool(self.declare_parameter("lockstep", True).value)
        self.period_s = float(self.declare_parameter("replan_period_s", 2.0).value)  # [s]
        self.timeout_s = float(self.declare_parameter("lockstep_timeout_s", 60.0).value)
        self.lethal_cost = float(self.declare_parameter("lethal_cost", 10.0).value)
        config = declare_config(self, SimulationConfig)
        if not scenario_path:
            raise NerfNavError("parameter scenario_path is empty")
        if not self.period_s > 0:
            raise NerfNavError(f"replan_period_s={self.period_s}: must be > 0")
        self.scenario = load_scenario(scenario_path, seed=None if seed < 0 else seed)
        self.sim = Simulation(self.scenario, config)
        self.sim.set_perceived_cost_lookup(self._perceived_cost_at)
        self.local_costmap: Grid2D | None = None
        self.rig = config.stereo

        self.clock_pub = self.create_publisher(Clock, "/clock", qos.CLOCK)
        self.odom_pub = self.create_publisher(Odometry, "/odom", qos.RELIABLE)
        self.image_pubs = {side: self.create_publisher(Image, f"/stereo/{side}/image_rect", qos.SENSOR)
                           for side in ("left", "right")}
        self.info_pubs = {side: self.create_publisher(CameraInfo, f"/stereo/{side}/camera_info", qos.SENSOR)
                          for side in ("left", "right")}
        self.status_pub = self.create_publisher(RoverStatus, "/rover/status", qos.RELIABLE)
        self.create_subscription(PoseStamped, "/goal_pose", self.on_goal, qos.LATCHED)
        self.create_subscription(OccupancyGrid, "/local_costmap", self.on_local_costmap, qos.LOCAL_COSTMAP)
        if self.lockstep:
            self.create_subscription(TwistStamped, "/cmd_vel_stamped", self.on_cmd_stamped, qos.RELIABLE)
        else:
            self.create_subscription(Twist, "/cmd_vel", self.on_cmd, qos.RELIABLE)

        self.started = False
        self.awaiting: tuple[int, int] | None = None  # stamp of the frame waiting for its command
        self.sent_wall = 0.0
        self.command_timeouts = 0
        self.next_frame_s = 0.0
        self.last_wall = time.monotonic()
        self.tick_s = 0.05
        wall_timer(self, self.tick_s, self.tick)
        self.get_logger().info(
            f"sim {self.scenario.name} seed {self.scenario.seed}: {'lockstep' if self.lockstep else 'real time'}, "
            f"period {self.period_s} s; {describe_config(config)}")

    # --- inputs ------------------------------------------------------------
    def on_goal(self, msg: PoseStamped) -> None:
        try:
            self.sim.set_goal(msg.pose.position.x, msg.pose.position.y)
        except NerfNavError as exc:
            self.get_logger().warning(f"goal ignored: {exc}")
            return
        if not self.started:
            self.started = True
            self.get_logger().info(f"goal ({msg.pose.position.x:.1f}, {msg.pose.position.y:.1f}): starting")
            self.last_wall = time.monotonic()
            if self.lockstep:
                self.publish_frame()

    def on_local_costmap(self, msg: OccupancyGrid) -> None:
        try:
            values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
            self.local_costmap = Grid2D(occupancy_to_cost(values, self.lethal_cost), res, ox, oy, oyaw)
        except NerfNavError as exc:
            self.get_logger().warning(f"local costmap ignored: {exc}", throttle_duration_sec=5.0)

    def _perceived_cost_at(self, x: float, y: float) -> float | None:
        if self.local_costmap is None:
            return None
        c = float(self.local_costmap.sample(np.array([[x, y]]))[0])
        return c if np.isfinite(c) else None

    def on_cmd_stamped(self, msg: TwistStamped) -> None:
        if self.awaiting is None or stamp_key(msg.header.stamp) != self.awaiting:
            return  # an answer to an older frame (after a timeout): ignored
        self.step_lockstep(msg.twist.linear.x, msg.twist.angular.z)

    def on_cmd(self, msg: Twist) -> None:
        try:
            self.sim.apply_command(msg.linear.x, msg.angular.z)
        except NerfNavError as exc:
            self.get_logger().warning(f"command ignored: {exc}", throttle_duration_sec=5.0)

    # --- stepping ----------------------------------------------------------
    def step_lockstep(self, v: float, omega: float) -> None:
        self.awaiting = None
        try:
            self.sim.apply_command(v, omega)
        except NerfNavError as exc:
            self.get_logger().warning(f"command rejected, holding still: {exc}", throttle_duration_sec=5.0)
            self.sim.apply_command(0.0, 0.0)
        status = self.sim.advance(self.period_s)
        if status.state in ("goal_reached", "stuck", "timeout"):
            self.get_logger().info(f"run ended: {status.state}: {status.message}")
            self.publish_clock()
            self.publish_status()
            return
        self.publish_frame()

    def tick(self) -> None:
        now = time.monotonic()
        if not self.started:
            self.publish_clock()  # sim-time nodes get a time before the run starts
            return
        state = self.sim.status().state
        if state in ("goal_reached", "stuck", "timeout"):
            if now - self.sent_wall > 1.0:  # the final status, repeated for late listeners
                self.publish_status()
                self.sent_wall = now
            return
        if self.lockstep:
            if self.awaiting is not None and now - self.sent_wall > self.timeout_s:
                self.command_timeouts += 1
                self.get_logger().warning(f"no /cmd_vel_stamped for frame {self.awaiting} within "
                                          f"{self.timeout_s:.0f} s (timeout #{self.command_timeouts}): holding still")
                self.step_lockstep(0.0, 0.0)
            return
        dt = now - self.last_wall
        self.last_wall = now
        self.sim.advance(min(dt, 0.5))
        self.publish_clock()
        if self.sim.sim_time_s >= self.next_frame_s:
            self.publish_frame()
            self.next_frame_s += self.period_s

    # --- outputs -----------------------------------------------------------
    def stamp(self, t_s: float):
        """Sim time -> stamp: + 1 ns once started, so time 0 before the start (the prior's) is no frame's."""
        stamp = stamp_from_seconds(t_s)
        if self.started:
            ns = stamp.sec * 1_000_000_000 + stamp.nanosec + 1
            stamp.sec, stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        return stamp

    def publish_clock(self) -> None:
        self.clock_pub.publish(Clock(clock=self.stamp(self.sim.sim_time_s)))

    def publish_frame(self) -> None:
        frame = self.sim.sensor_frame()
        stamp = self.stamp(frame.stamp_s)
        self.publish_clock()
        x, y, z, yaw, pitch, roll = frame.pose
        st = self.sim.status()
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, MAP_FRAME, BASE_FRAME
        odom.pose.pose.position.x, odom.pose.pose.position.y, odom.pose.pose.position.z = x, y, z
        odom.pose.pose.orientation = quaternion_from_rpy(roll, pitch, yaw)
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = st.speed_m_s, st.yaw_rate_rad_s
        self.odom_pub.publish(odom)
        for side, info in (("left", frame.left_info), ("right", frame.right_info)):
            self.info_pubs[side].publish(camera_info_msg(info, stamp, info["frame_id"]))
        self.image_pubs["left"].publish(array_to_image(frame.left_rgb, stamp, frame.left_info["frame_id"]))
        self.image_pubs["right"].publish(array_to_image(frame.right_rgb, stamp, frame.right_info["frame_id"]))
        self.awaiting = stamp_key(stamp)
        self.sent_wall = time.monotonic()
        self.publish_status(stamp)

    def publish_status(self, stamp=None) -> None:
        st = self.sim.status()
        msg = self._status_type()
        msg.header.stamp = stamp or self.stamp(st.sim_time_s)
        msg.header.frame_id = MAP_FRAME
        x, y, z, yaw, pitch, roll = st.pose
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
        msg.pose.orientation = quaternion_from_rpy(roll, pitch, yaw)
        msg.speed_m_s, msg.yaw_rate_rad_s = float(st.speed_m_s), float(st.yaw_rate_rad_s)
        msg.distance_m, msg.true_cost, msg.perceived_cost = float(st.distance_m), float(st.true_cost), \
            float(st.perceived_cost)
        msg.collisions, msg.frames, msg.commands = int(st.collisions), int(st.frames), int(st.commands)
        msg.command_timeouts = self.command_timeouts
        msg.distance_to_goal_m = float(st.distance_to_goal_m)
        msg.stuck, msg.goal_reached = bool(st.stuck), bool(st.goal_reached)
        msg.state = _STATE_CODES[st.state]
        msg.message = st.message
        self.status_pub.publish(msg)

    def destroy_node(self):
        self.sim.close()
        return super().destroy_node()


def main(args=None):
    return run_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())

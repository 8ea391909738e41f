"""sim_node in its own domain: commands move the rover, /odom and /rover/status follow."""
from __future__ import annotations

import pytest
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import pose_stamped, stamp_key
from nerf_nav.paths import scenario_path
from support.ros_graph import wait_until


def _start_sim(ros_graph, lockstep: bool, period_s: float = 1.0):
    return ros_graph.start_python("sim_node", [
        "-m", "nerf_nav.nodes.sim_node", "--ros-args",
        "-p", f"scenario_path:={scenario_path('tiny.yaml')}", "-p", f"lockstep:={str(lockstep).lower()}",
        "-p", f"replan_period_s:={period_s}", "-p", "lockstep_timeout_s:=30.0"])


def _goal_publisher(node):
    from geometry_msgs.msg import PoseStamped

    pub = node.create_publisher(PoseStamped, "/goal_pose", qos.LATCHED)
    pub.publish(pose_stamped(95.0, 40.0, 0.0, node.get_clock().now().to_msg()))
    return pub


@pytest.mark.timeout(620)  # >= the waits below: 120 + 30 + 4 x 60 + 60 + 30 + 30 s, plus start-up
def test_sim_node_lockstep_answers_move_rover(ros_graph, test_node):
    from nerf_nav_msgs.msg import RoverStatus

    _start_sim(ros_graph, lockstep=True)
    odoms, statuses, lefts, infos = [], [], [], []
    test_node.create_subscription(Odometry, "/odom", odoms.append, qos.RELIABLE)
    test_node.create_subscription(RoverStatus, "/rover/status", statuses.append, qos.RELIABLE)
    test_node.create_subscription(Image, "/stereo/left/image_rect", lefts.append, qos.SENSOR)
    test_node.create_subscription(CameraInfo, "/stereo/right/camera_info", infos.append, qos.SENSOR)
    cmd_pub = test_node.create_publisher(TwistStamped, "/cmd_vel_stamped", qos.RELIABLE)
    wait_until(lambda: test_node.count_subscribers("/goal_pose") > 0 or (ros_graph.assert_alive() or False),
               120, test_node.spin, "sim_node up")
    wait_until(lambda: cmd_pub.get_subscription_count() > 0, 30, test_node.spin, "sim_node subscribing /cmd_vel_stamped")
    _goal_publisher(test_node)
    answered = set()
    for k in range(4):  # answer four frames: 2 m/s straight ahead
        wait_until(lambda: len(odoms) > k or (ros_graph.assert_alive() or False), 60, test_node.spin, f"frame {k}")
        frame = odoms[k]
        assert stamp_key(frame.header.stamp) not in answered, [stamp_key(o.header.stamp) for o in odoms]
        answered.add(stamp_key(frame.header.stamp))
        cmd = TwistStamped()
        cmd.header.stamp = frame.header.stamp
        cmd.twist.linear.x = 2.0
        cmd_pub.publish(cmd)
    wait_until(lambda: len(odoms) >= 5, 60, test_node.spin, "frame after four commands")
    # Straight east from (25, 40) at 2 m/s for 4 periods of 1 s: x advances ~8 m.
    x0, x4 = odoms[0].pose.pose.position.x, odoms[4].pose.pose.position.x
    # frame k at k periods + 1 ns: the clock before the start (and the prior map) reads 0, no frame's stamp
    assert [stamp_key(o.header.stamp) for o in odoms[:3]] == [(0, 1), (1, 1), (2, 1)]
    assert 6.0 < x4 - x0 < 8.5, (x0, x4)
    assert abs(odoms[4].pose.pose.position.y - 40.0) < 0.5
    wait_until(lambda: any(s.commands >= 4 for s in statuses), 30, test_node.spin, "status counting commands")
    last = statuses[-1]
    assert last.frames >= 5 and last.distance_m > 6.0 and last.state == RoverStatus.STATE_DRIVING
    wait_until(lambda: lefts and infos, 30, test_node.spin, "images and camera info")
    # images are best-effort: one may be lost, but each carries the stamp of its frame's odometry
    assert lefts[0].encoding == "rgb8"
    assert stamp_key(lefts[0].header.stamp) in {stamp_key(o.header.stamp) for o in odoms}
    p = list(infos[0].p)
    assert p[3] < 0  # right camera: P[0,3] = -fx * baseline


@pytest.mark.timeout(360)  # >= 120 + 60 + 60 s of waits, plus start-up
def test_sim_node_realtime_cmd_vel_moves_rover(ros_graph, test_node):
    _start_sim(ros_graph, lockstep=False, period_s=0.5)
    odoms = []
    test_node.create_subscription(Odometry, "/odom", odoms.append, qos.RELIABLE)
    cmd_pub = test_node.create_publisher(Twist, "/cmd_vel", qos.RELIABLE)
    wait_until(lambda: cmd_pub.get_subscription_count() > 0 or (ros_graph.assert_alive() or False),
               120, test_node.spin, "sim_node subscribing /cmd_vel")
    _goal_publisher(test_node)
    wait_until(lambda: len(odoms) >= 1, 60, test_node.spin, "first frame")
    cmd = Twist()
    cmd.linear.x, cmd.angular.z = 3.0, 0.2
    for _ in range(40):
        cmd_pub.publish(cmd)
        test_node.spin(0.1)
    wait_until(lambda: len(odoms) >= 3, 60, test_node.spin, "frames while driving")
    moved = abs(odoms[-1].pose.pose.position.x - odoms[0].pose.pose.position.x)
    assert moved > 1.0
    assert odoms[-1].twist.twist.linear.x > 0.5

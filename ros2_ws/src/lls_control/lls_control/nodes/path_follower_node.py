"""``path_follower`` node: pure pursuit of a path on ``/odom``, publishing ``/cmd_vel``.

``ros2 run lls_control path_follower --ros-args -p course:=square -p size:=2.0``

The path (in ``frame``, REP-105 ``odom``: the body frame at the robot's first
stance) is ``course``: ``square`` (side ``size``, left turns) or
``figure_eight`` (two circles of radius ``size / 2``, the left one first),
both from the origin along +x and back to it; ``waypoints`` (the parameter:
x0, y0, x1, y1, ... [m]); or ``topic``: the latest ``/path``
(nav_msgs/Path). A path with fewer than two points, a non-finite
coordinate or another frame is refused by name, and nothing is published
until a good one comes. The core, :class:`lls_control.path_follower.PurePursuit`,
gets each ``/odom`` pose; at each pose, and every ``1 / rate`` s of wall time,
the node publishes its command on ``/cmd_vel`` (geometry_msgs/TwistStamped:
twist.linear.x the speed, twist.angular.z the yaw rate), stamped with the
/odom pose it answers: in lockstep the planner waits for that answer
(its ``cmd_vel.await_answer``, lls_control.command_gate), so a course runs the
same twice. At the path's end, or when ``/odom`` has been silent for
``odom_timeout`` of the robot's time (the ROS clock: with ``use_sim_time`` the
simulation's), it commands the stop (zero yaw rate at ``slowest_speed``),
says why, and at the end stays there and publishes the /odom pose it ended
at (its closest approach to the last point) on ``~/end``
(geometry_msgs/PoseStamped, transient local; the stamp is that pose's).
"""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Bool
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from lls_control.nodes.conversions import ns_of, stamp_of, yaw_of, yaw_quaternion
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParameterError, ParamSpec, declare_parameters
from lls_control.path_follower import (PathError, PathFollowerParams, PurePursuit, check_path, figure_eight_path,
                                       square_path)

PARAMETERS = (
    ParamSpec('course', 'square', 'the path: square, figure_eight, waypoints (the parameter) or topic '
              '(nav_msgs/Path on /path)', choices=('square', 'figure_eight', 'waypoints', 'topic')),
    ParamSpec('size', 2.0, 'square: its side; figure_eight: the width of each circle [m]', 0.1, 100.0),
    ParamSpec('waypoints', [0.0, 0.0, 2.0, 0.0], 'course waypoints: x0, y0, x1, y1, ... in frame [m]'),
    ParamSpec('frame', 'odom', 'the frame of the path and of /odom (REP-105)'),
    ParamSpec('cruise_speed', PathFollowerParams.speed, 'commanded speed along the path [m/s]', 0.1, 10.0),
    ParamSpec('lookahead', PathFollowerParams.lookahead, 'pure pursuit\'s distance to its goal point [m]',
              0.05, 10.0),
    ParamSpec('goal_tolerance', PathFollowerParams.goal_tolerance, 'the end is reached this close to the path\'s last point, or at the closest approach to it [m]',
              0.01, 5.0),
    ParamSpec('max_yaw_rate', PathFollowerParams.max_yaw_rate, 'largest yaw rate commanded [rad/s] (the '
              'planner clamps to the robot\'s range as well)', 0.01, 5.0),
    ParamSpec('odom_timeout', PathFollowerParams.odom_timeout, '/odom silent this long of the robot\'s time '
              '(the ROS clock): command the stop [s]', 0.05, 60.0),
    ParamSpec('slowest_speed', PathFollowerParams.slowest_speed, 'the stop: zero yaw rate at this speed [m/s] '
              '(a running robot does not stand still)', 0.1, 10.0),
    ParamSpec('rate', 20.0, 'how often the command is published [Hz]', 1.0, 1000.0),
    ParamSpec('odom_history', True, "take the /odom publisher's transient-local history (leg_odometry offers "
              "its last 1000 poses), so a pose sent before this node's subscription matched is not lost; false "
              "for an /odom that offers volatile only"),
)


def odom_qos(history: bool) -> QoSProfile:
    """/odom as this node takes it: with ``history``, reliable and transient-local, so the poses that the
    writer sent before the match (a lockstep run's first stance ends 6 ms of wall time after arming at
    55x real time) come when it matches, and the planner waiting for their answers gets them."""
    if not history:
        return QoSProfile(depth=10)
    return QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class PathFollowerNode(Node):
    def __init__(self):
        super().__init__('path_follower')
        self.p = declare_parameters(self, PARAMETERS)
        try:
            self.params = PathFollowerParams(self.p['cruise_speed'], self.p['lookahead'], self.p['goal_tolerance'],
                                             self.p['max_yaw_rate'], self.p['odom_timeout'], self.p['slowest_speed'])
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        self.follower = None
        self.reported = ''
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.pub = self.create_publisher(TwistStamped, 'cmd_vel', 10)
        self.pub_end = self.create_publisher(PoseStamped, '~/end', QoSProfile(
            depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        # ~/ready (latched): both its ends are matched, seen from here: /odom has a publisher and /cmd_vel
        # a subscriber. An orchestrator starts the robot after it (a lockstep run is over in seconds of
        # wall time, as long as discovery can take under load).
        self.pub_ready = self.create_publisher(Bool, '~/ready', QoSProfile(
            depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.ready = False
        self.pose_stamps: list = []             # (the core's time, the /odom stamp) of its last two poses
        self.sub_odom = self.create_subscription(Odometry, 'odom', self.on_odom, odom_qos(self.p['odom_history']))
        if self.p['course'] == 'topic':
            self.create_subscription(Path, 'path', self.on_path, 10)
        else:
            self._start(self._course_points(), f"course {self.p['course']}")
        self.create_timer(1.0 / self.p['rate'], self.tick, clock=self.steady)

    def _course_points(self):
        size, course = self.p['size'], self.p['course']
        if course == 'square':
            return square_path(size)
        if course == 'figure_eight':
            return figure_eight_path(0.5 * size)
        values = self.p['waypoints']
        if len(values) % 2:
            raise ParameterError(f"parameter 'waypoints' has {len(values)} numbers: expected x, y pairs")
        try:
            return check_path(list(zip(values[::2], values[1::2])))
        except PathError as exc:
            raise ParameterError(f"parameter 'waypoints': {exc}") from None

    def _start(self, points, what: str) -> bool:
        try:
            self.follower = PurePursuit(points, self.params)
        except PathError as exc:
            self.get_logger().error(f'{what} refused: {exc}; publishing nothing')
            return False
        self.get_logger().info(f'following {what}: {len(self.follower.path)} points, {self.follower.length:.2f} m '
                               f'at {self.params.speed:g} m/s')
        return True

    def on_path(self, msg: Path) -> None:
        if msg.header.frame_id != self.p['frame']:
            self.get_logger().error(f"/path in frame {msg.header.frame_id!r} refused: the follower's frame is "
                                    f"{self.p['frame']!r}; publishing nothing")
            self.follower = None
            return
        self._start([(ps.pose.position.x, ps.pose.position.y) for ps in msg.poses], '/path')

    def now(self) -> float:
        """The robot's time [s]: the ROS clock (the simulation's with use_sim_time), as /odom is stamped."""
        return self.get_clock().now().nanoseconds * 1e-9

    def on_odom(self, msg: Odometry) -> None:
        if self.follower is None:
            return
        yaw, p = yaw_of(msg.pose.pose.orientation), msg.pose.pose.position
        t = ns_of(msg.header.stamp) * 1e-9
        self.follower.on_odometry(t, p.x, p.y, yaw)
        self.pose_stamps = (self.pose_stamps + [(t, msg.header.stamp)])[-2:]
        self.tick()                 # a new pose: its answer at once

    def tick(self) -> None:
        if not self.ready and self.sub_odom.get_publisher_count() >= 1 and self.pub.get_subscription_count() >= 1:
            self.ready = True
            self.pub_ready.publish(Bool(data=True))
        if self.follower is None:
            return
        # the command answers the latest pose: stamped with it (zero before any); the robot's clock may lag
        # the pose's stamp (/clock comes at 20 Hz), so the command's time is never before it
        pose_time, stamp = self.pose_stamps[-1] if self.pose_stamps else (0.0, stamp_of(0.0))
        cmd = self.follower.command(max(self.now(), pose_time))
        msg = TwistStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = 'base_link'
        msg.twist.linear.x, msg.twist.angular.z = float(cmd.speed), float(cmd.yaw_rate)
        self.pub.publish(msg)
        if cmd.done and cmd.reason != self.reported:
            if self.follower.done:
                self.get_logger().info(cmd.reason)
                self.pub_end.publish(self._end_message())
            else:
                self.get_logger().warning(cmd.reason)
            self.reported = cmd.reason
        elif not cmd.done:
            self.reported = ''

    def _end_message(self) -> PoseStamped:
        """The pose the follower ended at, stamped with its /odom stamp."""
        t, x, y, yaw = self.follower.end_pose
        msg = PoseStamped()
        msg.header.frame_id = self.p['frame']
        msg.header.stamp = next(stamp for when, stamp in self.pose_stamps if when == t)
        msg.pose.position.x, msg.pose.position.y = x, y
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = yaw_quaternion(yaw)
        return msg


def main(args=None) -> int:
    return run_node(PathFollowerNode, 'path_follower', args)

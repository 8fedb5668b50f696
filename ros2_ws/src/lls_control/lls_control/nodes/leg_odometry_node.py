"""``leg_odometry`` node: the robot's motion from its leg encoders, switches and gyro (REP-105 ``/odom``).

``ros2 run lls_control leg_odometry``

Subscribes to ``/gait_events`` (lls_msgs_py/GaitEvent: the hip and crank
angles and the board's gyro yaw at each touch-down and lift-off) and feeds
its pure core, :class:`lls_control.leg_odometry.LegOdometry`. At every
lift-off that closes a stance it publishes ``/odom`` (nav_msgs/Odometry):
the pose of ``base_link`` in ``odom`` (the body frame at the first stance)
and the stance's mean velocity in ``base_link``, stamped with the lift-off.
So /odom comes at the stance rate (6-8 Hz), each message a whole stance.

What the sensors cannot observe is said in the covariances: without a gyro
the yaw is a guess (variance ``unobserved_variance``) and the body's turn in
each stance is the steady gait's at the measured touch-down angle (the
robot's, measured with its gyro: lls_control.leg_odometry.LegOdometry.of_robot,
the same as the planner's own odometry, so the two agree). A stance whose switch events do not pair up gives no
/odom message and an ERROR status on ``/diagnostics`` naming the missed
switch; otherwise an OK status with the counts goes out every
``diagnostics_period``.
"""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.node import Node

from lls_control.leg_odometry import LegOdometry, StanceOdometry
from lls_control.nodes.conversions import leg_event_of, stamp_of, yaw_quaternion
from lls_control.nodes.leg_geometry_params import GEOMETRY_PARAMETERS, leg_geometry
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec, declare_parameters
from lls_control.nodes.qos import EVENT_QOS, ODOM_QOS
from lls_msgs_py.msg import GaitEvent

PARAMETERS = (
    ParamSpec('odom_frame', 'odom', 'frame_id of /odom (REP-105)'),
    ParamSpec('base_frame', 'base_link', 'child_frame_id of /odom'),
    ParamSpec('speed_std', 0.01, 'standard deviation of a stance\'s speed with the gyro, relative', 0.0, 1.0),
    ParamSpec('speed_std_no_gyro', 0.03, 'the same without the gyro, relative', 0.0, 1.0),
    ParamSpec('yaw_drift_per_stance', 1.0e-4, 'standard deviation the gyro yaw gains per stance [rad] (its '
              'bias: 5e-4 rad/s over a 0.17 s stance)', 0.0, 1.0),
    ParamSpec('unobserved_variance', 1.0e6, 'covariance of what the sensors do not observe (yaw without '
              'gyro)', 1.0, 1.0e12),
    ParamSpec('diagnostics_period', 1.0, 'period of the OK status on /diagnostics [s]', 0.05, 60.0),
) + GEOMETRY_PARAMETERS


class LegOdometryNode(Node):
    def __init__(self):
        super().__init__('leg_odometry')
        self.p = declare_parameters(self, PARAMETERS)
        self.odometry = LegOdometry.of_robot(leg_geometry(self.p))
        self.position_variance = 0.0
        self.pub = self.create_publisher(Odometry, 'odom', ODOM_QOS)   # late subscribers get the run's poses
        self.pub_diag = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.create_subscription(GaitEvent, 'gait_events', self.on_event, EVENT_QOS)
        self.create_timer(self.p['diagnostics_period'], self.publish_status)

    def on_event(self, msg: GaitEvent) -> None:
        missed = self.odometry.missed
        stance = self.odometry.on_event(leg_event_of(msg))
        if self.odometry.missed != missed:
            self.publish_status()
        if stance is not None:
            self.pub.publish(self.odom_msg(stance))

    def odom_msg(self, s: StanceOdometry) -> Odometry:
        msg = Odometry()
        msg.header.stamp = stamp_of(s.t_lo)
        msg.header.frame_id = self.p['odom_frame']
        msg.child_frame_id = self.p['base_frame']
        msg.pose.pose.position.x, msg.pose.pose.position.y = s.x, s.y
        q = msg.pose.pose.orientation
        q.x, q.y, q.z, q.w = yaw_quaternion(s.yaw)
        rel = self.p['speed_std'] if s.gyro else self.p['speed_std_no_gyro']
        self.position_variance += (rel * s.distance) ** 2
        unobserved = self.p['unobserved_variance']
        yaw_variance = self.odometry.stances * self.p['yaw_drift_per_stance'] ** 2 if s.gyro else unobserved
        msg.pose.covariance = [0.0] * 36
        for i, var in enumerate((self.position_variance, self.position_variance, 1e-9, 1e-9, 1e-9, yaw_variance)):
            msg.pose.covariance[7 * i] = var
        vx, vy = s.body_velocity
        msg.twist.twist.linear.x, msg.twist.twist.linear.y = vx, vy
        msg.twist.twist.angular.z = s.yaw_change / s.duration
        speed_variance = (rel * s.speed) ** 2
        turn_variance = 1e-4 if s.gyro else unobserved
        msg.twist.covariance = [0.0] * 36
        for i, var in enumerate((speed_variance, speed_variance, 1e-9, 1e-9, 1e-9, turn_variance)):
            msg.twist.covariance[7 * i] = var
        return msg

    def publish_status(self) -> None:
        odo = self.odometry
        status = DiagnosticStatus(name='leg_odometry', hardware_id='leg encoders, contact switches, gyro')
        if odo.missed:
            status.level = DiagnosticStatus.ERROR
            status.message = (f'{odo.missed} stance(s) without an estimate, last: {odo.last_problem}; '
                              'the pose lacks their displacement')
        else:
            status.level = DiagnosticStatus.OK
            status.message = f'{odo.stances} stances'
        gyro = 'none yet' if odo.last is None else ('yes' if odo.last.gyro else 'no (yaw not observed)')
        status.values = [KeyValue(key='stances', value=str(odo.stances)),
                         KeyValue(key='missed', value=str(odo.missed)),
                         KeyValue(key='gyro', value=gyro)]
        if odo.last is not None:
            status.values.append(KeyValue(key='speed', value=f'{odo.last.speed:.4f}'))
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(msg)


def main(args=None) -> int:
    return run_node(LegOdometryNode, 'leg_odometry', args)


if __name__ == '__main__':
    raise SystemExit(main())

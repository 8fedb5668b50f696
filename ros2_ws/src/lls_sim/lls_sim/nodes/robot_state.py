"""``robot_state`` node: the robot's live /tf and its /robot_description, as robot_state_publisher gives.

``ros2 run lls_sim robot_state``

- publishes ``robot_description`` (std_msgs/String; reliable, transient local, depth 1: latched, as
  robot_state_publisher does): the URDF written from the tree the MuJoCo MJCF is written from, of
  the design in lls_description/robot.yaml (``robot``: another file; ``climbing_design``: its 30 mm crank
  and 100 mm rod, as run_stack.sh --climb runs), :mod:`lls_sim.mujoco_model.urdf_builder`;
- subscribes to ``odom`` (nav_msgs/Odometry: leg_odometry's, once a stance) and publishes
  odom -> base_link on ``tf`` (tf2_msgs/TFMessage) at each one's stamp;
- while something subscribes to ``tf``, subscribes to ``joint_states`` (sensor_msgs/JointState,
  the bridge's: left_hip, left_crank, right_hip, right_crank) and publishes, at most ``tf_rate``
  samples a second of their stamps, one TFMessage per sample, at its stamp: odom -> base_link
  carried on from the last /odom on its twist (at most ``odom_prediction`` s; the odom origin
  before the first) and each leg's joints, the crank-slider's rod and slider closed from the crank
  angle, the piston at rest (:mod:`lls_sim.robot_frames`). Only then: the bridge publishes
  /joint_states only while something subscribes, and a lockstep run makes ~2500 of them a second
  of wall time, which a graph with no viewer need not pay for.

Nothing goes to ``tf_static``: every joint of the tree moves (it has no fixed joint).

The names are relative (``tf``, ``robot_description``, ``odom``, ``joint_states``), as everywhere in
this graph: under the root namespace they are /tf and /robot_description, where tf2, RViz and
Foxglove look; with ``run_stack.sh --namespace NS`` they are /NS/tf and /NS/robot_description, so
two robots on one domain keep their trees apart (point the viewer at /NS/tf).

Subscriptions: ``odom`` reliable (depth 10), ``joint_states`` best effort (depth 2, as the bridge
offers it). ``tf`` is offered as tf2_ros's TransformBroadcaster offers it: reliable, volatile,
depth 100.
"""
from __future__ import annotations

from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParameterError, ParamSpec, declare_parameters
from lls_control.nodes.qos import TICK_QOS
from lls_sim.robot_frames import Decimator, PlanarOdometry, RobotFrames, odometry_transform, yaw_of

PARAMETERS = (
    ParamSpec('robot', '', "robot design YAML the URDF is written from ('': lls_description/robot.yaml, the "
              "bridge's MuJoCo robot)"),
    ParamSpec('climbing_design', False, 'the climbing design: that robot with a 30 mm crank and a 100 mm rod '
              '(run_stack.sh --climb)'),
    ParamSpec('base_frame', 'base_link', "the URDF's root link (the torso), child of odom -> base_link"),
    ParamSpec('odom_frame', 'odom', 'parent of odom -> base_link until the first /odom gives its frame_id'),
    ParamSpec('tf_rate', 50.0, 'most /tf messages a second from /joint_states, of their stamps [Hz]', 1.0, 1000.0),
    ParamSpec('odom_prediction', 0.25, 'how far odom -> base_link is carried on from the last /odom on its '
              'twist [s] (0: the last pose)', 0.0, 5.0),
    ParamSpec('subscriber_check_period', 0.5, 'how often it looks whether /tf has subscribers (then it takes '
              '/joint_states), besides when one comes or goes [s, wall]', 0.05, 10.0),
)

#: tf2_ros's DynamicBroadcasterQoS and robot_state_publisher's robot_description QoS.
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
DESCRIPTION_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)


def robot_model(p: dict):
    """(URDF text, RobotFrames) of the node's parameters (ParameterError naming them)."""
    from lls_sim.mujoco_model.mjcf_builder import robot_tree
    from lls_description.motors import load_motors
    from lls_sim.mujoco_model.robot_params import load_design
    from lls_sim.mujoco_model.urdf_builder import build_urdf
    try:
        design = load_design(p['robot'] or None)
    except (OSError, ValueError, TypeError) as exc:
        raise ParameterError(f"parameter 'robot' = {p['robot']!r}: {exc}") from None
    if p['climbing_design']:
        from lls_sim.mujoco_model.climb_identification import ClimbDesign
        design = ClimbDesign().robot(design, design.terrain.incline)
    motors = load_motors()
    frames = RobotFrames(robot_tree(design, motors), design.leg.crank_length, design.leg.rod_length,
                         p['base_frame'])
    return build_urdf(design, motors, p['base_frame']), frames


def transform_msg(t, stamp) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = t.parent
    msg.child_frame_id = t.child
    tr, q = msg.transform.translation, msg.transform.rotation
    tr.x, tr.y, tr.z = t.translation
    q.x, q.y, q.z, q.w = t.rotation
    return msg


class RobotStateNode(Node):
    def __init__(self):
        super().__init__('robot_state')
        self.p = declare_parameters(self, PARAMETERS)
        urdf, self.frames = robot_model(self.p)
        self.decimator = Decimator(self.p['tf_rate'])
        self.odom = None                 # the last /odom, as PlanarOdometry
        self.odom_frame = self.p['odom_frame']
        self.warned_child = False
        self.pub_description = self.create_publisher(String, 'robot_description', DESCRIPTION_QOS)
        self.pub_description.publish(String(data=urdf))
        self.joint_states = None         # the subscription, while /tf has subscribers
        # Looked at when a subscriber comes or goes (the publisher's matched event), and every
        # subscriber_check_period in case an event is missed.
        self.pub_tf = self.create_publisher(TFMessage, 'tf', TF_QOS, event_callbacks=PublisherEventCallbacks(
            matched=lambda _: self.check_subscribers()))
        self.create_subscription(Odometry, 'odom', self.on_odom, 10)
        self.create_timer(self.p['subscriber_check_period'], self.check_subscribers,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"{self.resolve_topic_name('robot_description')}: the URDF of {len(self.frames.links)} links, "
            f"{len(self.frames.joints)} joints (design: {self.p['robot'] or 'lls_description/robot.yaml'}"
            f"{', climbing' if self.p['climbing_design'] else ''}); {self.resolve_topic_name('tf')} from "
            f"{self.resolve_topic_name('odom')} and, while it has subscribers, "
            f"{self.resolve_topic_name('joint_states')}")

    def check_subscribers(self) -> None:
        """Take /joint_states while /tf has subscribers, and only then."""
        count = self.pub_tf.get_subscription_count()
        if count and self.joint_states is None:
            self.joint_states = self.create_subscription(JointState, 'joint_states', self.on_joint_state,
                                                         TICK_QOS)
            self.get_logger().info(f"{self.resolve_topic_name('tf')} has {count} subscriber(s): taking "
                                   f"{self.resolve_topic_name('joint_states')}")
        elif not count and self.joint_states is not None:
            self.destroy_subscription(self.joint_states)
            self.joint_states = None
            self.get_logger().info(f"{self.resolve_topic_name('tf')} has no subscriber: "
                                   f"{self.resolve_topic_name('joint_states')} left alone")

    def on_odom(self, msg: Odometry) -> None:
        pose, twist = msg.pose.pose, msg.twist.twist
        q = pose.orientation
        stamp = msg.header.stamp
        self.odom = PlanarOdometry(stamp.sec + 1e-9 * stamp.nanosec, pose.position.x, pose.position.y,
                                   yaw_of(q.x, q.y, q.z, q.w), twist.linear.x, twist.linear.y, twist.angular.z)
        self.odom_frame = msg.header.frame_id or self.odom_frame
        if msg.child_frame_id and msg.child_frame_id != self.frames.base_frame and not self.warned_child:
            self.warned_child = True
            self.get_logger().warning(f"/odom's child_frame_id is {msg.child_frame_id!r}, the URDF's root "
                                      f"{self.frames.base_frame!r}: odom -> {self.frames.base_frame} from it "
                                      "anyway (set base_frame to match)")
        if self.pub_tf.get_subscription_count() > 0:
            self.pub_tf.publish(TFMessage(transforms=[transform_msg(self.base_transform(self.odom.stamp), stamp)]))

    def base_transform(self, t: float):
        return odometry_transform(self.odom, t, self.p['odom_prediction'], self.odom_frame, self.frames.base_frame)

    def on_joint_state(self, msg: JointState) -> None:
        stamp = msg.header.stamp
        t = stamp.sec + 1e-9 * stamp.nanosec
        if not self.decimator.take(t):
            return
        try:
            legs = self.frames.transforms(msg.name, msg.position)
        except ValueError as exc:
            self.get_logger().warning(f'joint state not used: {exc}', throttle_duration_sec=5.0)
            return
        transforms = [self.base_transform(t)] + legs
        self.pub_tf.publish(TFMessage(transforms=[transform_msg(x, stamp) for x in transforms]))


def main(args=None) -> int:
    return run_node(RobotStateNode, 'robot_state', args)


if __name__ == '__main__':
    raise SystemExit(main())

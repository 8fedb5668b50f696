"""A ``/tf`` channel derived from odometry, for a graph that publishes no /tf of its own.

run_stack.sh's graph has one (the robot_state node: odom -> base_link and the legs' frames), and
the recorder records it as it records any topic. For a graph without one, the recorder turns each
``nav_msgs/Odometry`` of its odometry source (``/ground_truth/odom`` in the
simulation, ``/odom`` on hardware when a node publishes one) into a
``tf2_msgs/msg/TFMessage`` with one transform, ``header.frame_id`` ->
``child_frame_id`` (odom -> base_link), stamped with the odometry's stamp.

The message is written here as CDR (:class:`.cdr.CdrWriter`), and its
``ros2msg`` schema is the installed ``tf2_msgs`` definition (a system
Jazzy's, or the workspace's ros2_ws/src/tf2_msgs where ROS comes from PyPI,
which has no tf2_msgs); without one, tf2_msgs' one-line ``TFMessage.msg``
(below) followed by the installed ``geometry_msgs`` definitions it uses.
"""
from __future__ import annotations

from lls_sim.recording.cdr import CdrWriter
from lls_sim.recording.msg_definitions import MessageDefinitionError, message_definition

TF_TOPIC = '/tf'
TF_TYPE = 'tf2_msgs/msg/TFMessage'
# tf2_msgs/msg/TFMessage.msg (ros2/geometry2, jazzy), the whole file.
TF_MESSAGE_MSG = 'geometry_msgs/TransformStamped[] transforms\n'
# Odometry topics the transform is taken from, the preferred first.
ODOMETRY_SOURCES = ('/ground_truth/odom', '/odom')
ODOMETRY_TYPE = 'nav_msgs/msg/Odometry'
# What a tf2_ros TransformBroadcaster (DynamicBroadcasterQoS) offers: reliable, volatile.
TF_RELIABILITY, TF_DURABILITY = 'reliable', 'volatile'


def tf_message_definition(prefixes=None) -> str:
    """The full ros2msg schema text of tf2_msgs/msg/TFMessage."""
    try:
        return message_definition(TF_TYPE, prefixes)
    except MessageDefinitionError:
        return message_definition(TF_TYPE, prefixes, root_text=TF_MESSAGE_MSG)


def tf_cdr_from_odometry(odom) -> bytes:
    """A TFMessage (one TransformStamped: odom's frames, stamp and pose) as CDR."""
    stamp, pose = odom.header.stamp, odom.pose.pose
    writer = CdrWriter().uint32(1)                          # transforms: one element
    writer.int32(stamp.sec).uint32(stamp.nanosec)           # header.stamp
    writer.string(odom.header.frame_id).string(odom.child_frame_id)
    for value in (pose.position.x, pose.position.y, pose.position.z,          # translation
                  pose.orientation.x, pose.orientation.y, pose.orientation.z,  # rotation
                  pose.orientation.w):
        writer.float64(value)
    return bytes(writer)

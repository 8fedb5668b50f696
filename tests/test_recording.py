"""MCAP recording core: schema text and raw-CDR writing, checked with an
independent decoder (mcap_ros2's own CDR reader) on real rclpy-serialised
messages."""
import pytest

from lls_sim.recording.mcap_recorder import McapRecorder
from lls_sim.recording.msg_definitions import (SEPARATOR, MessageDefinitionError,
                                               field_types, message_definition)

rclpy_serialization = pytest.importorskip('rclpy.serialization')


def test_definition_lists_each_nested_type_once():
    text = message_definition('lls_msgs_py/msg/GaitEvent')
    assert text.startswith('# A foot-contact event')
    assert text.count(f'{SEPARATOR}\nMSG: std_msgs/Header\n') == 1
    assert text.count(f'{SEPARATOR}\nMSG: builtin_interfaces/Time\n') == 1
    assert 'MSG: lls_msgs_py' not in text


def test_field_types_skip_builtins_constants_and_arrays():
    msg = 'uint8 LEFT=0\nfloat64[] x\nstring<=5 s\nHeader h\ngeometry_msgs/Vector3[3] v # c\n'
    assert field_types(msg, 'pkg') == ['pkg/msg/Header', 'geometry_msgs/msg/Vector3']


def test_unknown_type_is_a_clear_error():
    with pytest.raises(MessageDefinitionError, match='no_such_pkg/msg/Nope'):
        message_definition('no_such_pkg/msg/Nope')


def test_recorded_messages_decode_to_what_was_published(tmp_path):
    from lls_msgs_py.msg import GaitEvent
    from mcap_ros2.reader import read_ros2_messages
    from sensor_msgs.msg import JointState

    js = JointState(name=['left_hip', 'left_crank'], position=[0.5, -1.25],
                    velocity=[2.0, 3.0], effort=[0.1, -0.2])
    js.header.stamp.sec, js.header.stamp.nanosec = 3, 250
    ev = GaitEvent(leg=GaitEvent.RIGHT, event=GaitEvent.LIFTOFF, hip_angle=-2.1,
                   beta=1.04, step_index=17)
    path = tmp_path / 'run.mcap'
    rec = McapRecorder(str(path))
    rec.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
    rec.add_topic('/gait_events', 'lls_msgs_py/msg/GaitEvent')
    rec.write('/joint_states', rclpy_serialization.serialize_message(js), 1_000)
    rec.write('/gait_events', rclpy_serialization.serialize_message(ev), 2_000)
    rec.close()

    got = {m.channel.topic: m for m in read_ros2_messages(str(path))}
    j = got['/joint_states'].ros_msg
    assert list(j.name) == ['left_hip', 'left_crank']
    assert list(j.position) == [0.5, -1.25] and list(j.effort) == [0.1, -0.2]
    assert (j.header.stamp.sec, j.header.stamp.nanosec) == (3, 250)
    e = got['/gait_events'].ros_msg
    assert (e.leg, e.event, e.step_index) == (1, 1, 17)
    assert e.hip_angle == -2.1 and e.beta == 1.04
    assert got['/gait_events'].log_time_ns == 2_000


def test_recording_reads_back_into_the_runner_log(tmp_path):
    """Odometry twist (base_link frame) is rotated back to the world frame; forces summed."""
    import math

    from lls_msgs_py.msg import GaitEvent, LegForces
    from nav_msgs.msg import Odometry

    from lls_sim.recording.recording_log import load_recording

    path = tmp_path / 'r.mcap'
    rec = McapRecorder(str(path))
    rec.add_topic('/ground_truth/odom', 'nav_msgs/msg/Odometry')
    rec.add_topic('/ground_truth/leg_forces', 'lls_msgs_py/msg/LegForces')
    rec.add_topic('/gait_events', 'lls_msgs_py/msg/GaitEvent')
    yaw = 0.3
    for k in range(3):
        o = Odometry()
        o.header.stamp.sec, o.header.stamp.nanosec = 1, k * 5_000_000
        o.pose.pose.position.x = 0.01 * k
        o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        o.twist.twist.linear.x = 1.0          # forward in base_link
        rec.write('/ground_truth/odom', rclpy_serialization.serialize_message(o), k)
        f = LegForces(left_stance=True)
        f.header.stamp = o.header.stamp
        f.left_force.x, f.right_force.y = 2.0, -3.0
        rec.write('/ground_truth/leg_forces', rclpy_serialization.serialize_message(f), k)
    ev = GaitEvent(leg=GaitEvent.RIGHT, event=GaitEvent.TOUCHDOWN, hip_angle=-1.0, step_index=4)
    ev.header.stamp.sec = 1
    rec.write('/gait_events', rclpy_serialization.serialize_message(ev), 9)
    rec.close()

    run = load_recording(str(path))
    assert run.log['t'].tolist() == pytest.approx([1.0, 1.005, 1.01])
    assert run.log['vx'][0] == pytest.approx(math.cos(yaw)) and run.log['vy'][0] == pytest.approx(math.sin(yaw))
    assert run.log['yaw'][2] == pytest.approx(yaw)
    assert run.log['fx'][1] == 2.0 and run.log['fy'][1] == -3.0
    (e,) = run.events
    assert (e.side, e.kind.value, e.step_index, e.hip_angle) == ('right', 'touchdown', 4, -1.0)

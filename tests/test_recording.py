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

"""Unit tests of scripts/ros2cli/lls_ros2cli/yaml_io.py (message <-> YAML).

Round trips cover every field type of our messages and of
sensor_msgs/JointState; expected YAML text is written out by hand.
"""
import math

import pytest
import yaml


@pytest.fixture(scope='module')
def yaml_io(ros_imports):
    from lls_ros2cli import yaml_io
    return yaml_io


@pytest.fixture(scope='module')
def msgs(ros_imports):
    """The message classes used here."""
    from types import SimpleNamespace

    from lls_msgs_py.msg import FootContact, GaitEvent, ImpedanceCommand, TouchdownTarget
    from sensor_msgs.msg import JointState, NavSatFix
    return SimpleNamespace(FootContact=FootContact, GaitEvent=GaitEvent,
                           ImpedanceCommand=ImpedanceCommand, TouchdownTarget=TouchdownTarget,
                           JointState=JointState, NavSatFix=NavSatFix)


def stamp(header, sec, nanosec, frame_id):
    header.stamp.sec = sec
    header.stamp.nanosec = nanosec
    header.frame_id = frame_id


def sample_messages(msgs):
    """One message of each type with every field away from its default."""
    gait = msgs.GaitEvent(leg=msgs.GaitEvent.RIGHT, event=msgs.GaitEvent.LIFTOFF,
                          hip_angle=-0.1 - 0.2, beta=1e-300, step_index=4294967295)
    stamp(gait.header, -2147483648, 999999999, 'base_link')
    contact = msgs.FootContact(leg=1, left=True, right=True, hip_angle=-1.25, step_index=7, crank_angle=-3.0,
                               yaw=0.5)
    stamp(contact.header, 17, 5, 'base_link')
    target = msgs.TouchdownTarget(leg=msgs.TouchdownTarget.LEFT, step_index=255)
    for index, name in enumerate(('beta_target', 'hip_target', 'beta_des_td',
                                  'beta_des_lo', 'c1', 'c2', 'c3')):
        setattr(target, name, (index + 1) * math.pi / 7)
    command = msgs.ImpedanceCommand(
        name=['left_hip', 'left_crank', 'right_hip', 'right_crank'],
        position=[0.5, -0.5, 1.25, math.e], velocity=[0.0, 1.0, -2.0, 3.5],
        effort=[-0.0, 1e-9, 2e9, 3.0], kp=[10.0, 20.0, 30.0, 40.0], kd=[0.1, 0.2, 0.3, 0.4])
    stamp(command.header, 3, 7, 'impedance')
    joints = msgs.JointState(name=['left_hip', 'ünïcode'], position=[1.5, -1.5],
                             velocity=[], effort=[0.25])
    stamp(joints.header, 1, 2, '')
    return [gait, contact, target, command, joints]


def test_round_trip_keeps_every_field(yaml_io, msgs):
    for original in sample_messages(msgs):
        text = yaml_io.message_to_yaml(original)
        rebuilt = type(original)()
        yaml_io.set_message_fields(rebuilt, yaml.safe_load(text))
        assert rebuilt == original, text


def test_small_message_yaml_is_the_hand_written_text(yaml_io, msgs):
    contact = msgs.FootContact(leg=1, left=True, right=True, hip_angle=-1.25, step_index=7, crank_angle=4.5,
                               yaw=float('nan'))
    stamp(contact.header, 3, 500, 'base_link')
    assert yaml_io.message_to_yaml(contact) == (
        'header:\n'
        '  stamp:\n'
        '    sec: 3\n'
        '    nanosec: 500\n'
        '  frame_id: base_link\n'
        'leg: 1\n'
        'left: true\n'
        'right: true\n'
        'hip_angle: -1.25\n'
        'step_index: 7\n'
        'crank_angle: 4.5\n'
        'yaw: .nan\n')          # as PyYAML and ros2cli write a NaN (a board without gyro)


def test_arrays_are_block_lists_and_empty_ones_are_brackets(yaml_io, msgs):
    joints = msgs.JointState(name=['a', 'b'], position=[1.0, 2.5], velocity=[], effort=[0.1])
    assert yaml_io.message_to_yaml(joints) == (
        'header:\n'
        '  stamp:\n'
        '    sec: 0\n'
        '    nanosec: 0\n'
        "  frame_id: ''\n"
        'name:\n'
        '- a\n'
        '- b\n'
        'position:\n'
        '- 1.0\n'
        '- 2.5\n'
        'velocity: []\n'
        'effort:\n'
        '- 0.1\n')


def test_fixed_size_numeric_array_is_a_plain_list(yaml_io, msgs):
    fix = msgs.NavSatFix()
    fix.position_covariance = [float(i) for i in range(9)]
    data = yaml.safe_load(yaml_io.message_to_yaml(fix))
    assert data['position_covariance'] == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
    assert data['status'] == {'status': -2, 'service': 0}


def test_truncation_of_long_arrays_and_strings(yaml_io, msgs):
    joints = msgs.JointState(name=['x' * 5], position=[float(i) for i in range(6)])
    data = yaml.safe_load(yaml_io.message_to_yaml(joints, truncate_length=3))
    assert data['position'] == [0.0, 1.0, 2.0, '...']
    assert data['name'] == ['xxx...']


@pytest.mark.parametrize('values, path, words', [
    ({'no_such_field': 1}, 'no_such_field', 'has no field'),
    ({'leg': 'left'}, 'leg', 'integer'),
    ({'leg': 256}, 'leg', 'out of range'),
    ({'leg': 1.5}, 'leg', 'integer'),
    ({'hip_angle': 'fast'}, 'hip_angle', 'number'),
    ({'hip_angle': True}, 'hip_angle', 'number'),
    ({'header': 5}, 'header', 'mapping'),
    ({'header': {'stamp': {'nanosec': -1}}}, 'header.stamp.nanosec', 'out of range'),
    ({'header': {'frame_id': ['a']}}, 'header.frame_id', 'string'),
])
def test_values_that_do_not_fit_name_the_field(yaml_io, msgs, values, path, words):
    msg = msgs.GaitEvent()
    with pytest.raises(yaml_io.FieldError) as caught:
        yaml_io.set_message_fields(msg, values)
    assert caught.value.path == path
    assert words in str(caught.value)
    assert '\n' not in str(caught.value)


@pytest.mark.parametrize('values, path', [
    ({'name': 'left_hip'}, 'name'),
    ({'position': [1.0, 'x']}, 'position[1]'),
    ({'kp': {'a': 1}}, 'kp'),
])
def test_sequence_errors_name_the_element(yaml_io, msgs, values, path):
    with pytest.raises(yaml_io.FieldError) as caught:
        yaml_io.set_message_fields(msgs.ImpedanceCommand(), values)
    assert caught.value.path == path


def test_fixed_size_array_length_is_checked(yaml_io, msgs):
    with pytest.raises(yaml_io.FieldError) as caught:
        yaml_io.set_message_fields(msgs.NavSatFix(), {'position_covariance': [1.0, 2.0]})
    assert 'exactly 9' in str(caught.value)


def test_integers_fill_float_fields_and_sequences(yaml_io, msgs):
    command = msgs.ImpedanceCommand()
    yaml_io.set_message_fields(command, {'position': [1, 2], 'kp': [3]})
    assert list(command.position) == [1.0, 2.0]
    assert list(command.kp) == [3.0]


def test_header_auto_is_stamped_by_the_returned_setter(yaml_io, msgs, ros_imports):
    from builtin_interfaces.msg import Time
    msg = msgs.GaitEvent()
    setters = yaml_io.set_message_fields(msg, {'header': 'auto', 'leg': 1},
                                         expand_header_auto=True)
    assert len(setters) == 1
    setters[0](Time(sec=12, nanosec=34))
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.leg) == (12, 34, 1)


def test_header_auto_without_expansion_is_an_error(yaml_io, msgs):
    with pytest.raises(yaml_io.FieldError):
        yaml_io.set_message_fields(msgs.GaitEvent(), {'header': 'auto'})


@pytest.mark.parametrize('text, expected', [
    ('{leg: 1}', {'leg': 1}),
    ('', {}),
    ('leg: 1\nbeta: 0.5', {'leg': 1, 'beta': 0.5}),
])
def test_parse_yaml_values(yaml_io, text, expected):
    assert yaml_io.parse_yaml_values(text) == expected


@pytest.mark.parametrize('text', ['{leg: [1', '[1, 2]', 'just text'])
def test_parse_yaml_values_rejects_non_mappings_in_one_line(yaml_io, text):
    with pytest.raises(ValueError) as caught:
        yaml_io.parse_yaml_values(text)
    assert '\n' not in str(caught.value)


def test_csv_line_flattens_nested_fields_and_arrays(ros_imports, msgs):
    from lls_ros2cli.csv_text import message_to_csv
    command = msgs.ImpedanceCommand(name=['left_hip', 'right_hip'], position=[0.5, -1.0],
                                    kp=[10.0, 20.0])
    stamp(command.header, 3, 7, 'base_link')
    assert message_to_csv(command) == '3,7,base_link,left_hip,right_hip,0.5,-1.0,,,10.0,20.0,'
    assert message_to_csv(command, truncate_length=1) == (
        '3,7,b...,l...,...,0.5,...,,,10.0,...,')


def test_csv_line_adds_no_column_for_an_empty_first_field(ros_imports):
    # rosidl_runtime_py.message_to_csv writes ',' only after a non-empty text ("if result:"): the
    # layout's empty dim gives nothing, so data_offset is the first column and the data follow.
    from lls_ros2cli.csv_text import message_to_csv
    from std_msgs.msg import Float64MultiArray
    assert message_to_csv(Float64MultiArray(data=[1.5, -2.0])) == '0,1.5,-2.0'
    # An empty string first in a sequence shifts the same way.
    from sensor_msgs.msg import JointState
    assert message_to_csv(JointState(name=['', 'hip'])) == '0,0,,hip,,,'

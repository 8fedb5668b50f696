"""MCAP recording: schema text and raw-CDR writing, checked with an
independent decoder (mcap_ros2's own CDR reader) on real rclpy-serialised
messages; and a recording of the running graph read back: log times at the
messages' stamps, the graph's live /tf and /robot_description (the
robot_state node's), rosbag2's QoS metadata on every channel; and, for a
graph without a /tf, the /tf the recorder derives from the odometry."""
import math
import xml.etree.ElementTree as ET
from types import SimpleNamespace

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


def test_a_bag_folder_gets_its_mcap_file_and_rosbag2s_metadata_yaml(tmp_path):
    # ros2 bag record -s mcap -o NAME: NAME/NAME_0.mcap and NAME/metadata.yaml, the same BagMetadata as
    # the file's 'rosbag2' record under the key rosbag2_bagfile_information.
    import yaml
    from lls_msgs_py.msg import GaitEvent

    from lls_sim.recording.mcap_recorder import recording_path
    assert recording_path(str(tmp_path / 'run.mcap')) == (str(tmp_path / 'run.mcap'), None)
    path, folder = recording_path(str(tmp_path / 'bag'))
    assert (path, folder) == (str(tmp_path / 'bag' / 'bag_0.mcap'), str(tmp_path / 'bag'))
    rec = McapRecorder(path, bag_folder=folder)
    rec.add_topic('/gait_events', 'lls_msgs_py/msg/GaitEvent',
                  metadata={'offered_qos_profiles': '- depth: 100\n', 'topic_type_hash': 'RIHS01_ab'})
    for t in (5_000, 9_000, 7_000):
        rec.write('/gait_events', rclpy_serialization.serialize_message(GaitEvent()), t)
    rec.close()
    _, [record] = rosbag2_records(path)
    inner = yaml.safe_load(record)
    outer = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    assert outer == {'rosbag2_bagfile_information': inner}
    assert inner['duration'] == {'nanoseconds': 4_000} and inner['starting_time'] == {'nanoseconds_since_epoch': 5_000}
    assert inner['message_count'] == 3 and inner['relative_file_paths'] == ['bag_0.mcap']
    assert inner['topics_with_message_count'] == [{'topic_metadata': {
        'name': '/gait_events', 'type': 'lls_msgs_py/msg/GaitEvent', 'serialization_format': 'cdr',
        'offered_qos_profiles': [{'depth': 100}], 'type_description_hash': 'RIHS01_ab'}, 'message_count': 3}]
    assert inner['custom_data'] is None and inner['compression_format'] == ''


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


# ------------------------------------------------------------------ log times, /tf, QoS metadata

def read_back(path, log_time_order=True):
    """Every message of an MCAP file, decoded by mcap's reader with mcap_ros2's decoder:
    [(topic, log_time, publish_time, decoded message)] in log-time order (else in the file's
    order: as written), and the channels."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = {c.topic: (c, summary.schemas[c.schema_id]) for c in summary.channels.values()}
        messages = [(channel.topic, message.log_time, message.publish_time, decoded)
                    for _, channel, message, decoded in reader.iter_decoded_messages(
                        log_time_order=log_time_order)]
    return messages, channels


def rosbag2_records(path):
    """(the header's profile, [values of the 'rosbag2' metadata records' serialized_metadata]),
    read with mcap's own reader."""
    from mcap.reader import make_reader
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        profile = reader.get_header().profile
        records = [m.metadata['serialized_metadata'] for m in reader.iter_metadata() if m.name == 'rosbag2']
    return profile, records


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def test_the_leading_stamp_is_read_from_the_cdr():
    import struct

    from geometry_msgs.msg import Twist
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from lls_sim.recording.cdr import has_leading_stamp, leading_stamp_ns

    js = JointState(name=['left_hip'], position=[0.5])
    js.header.stamp.sec, js.header.stamp.nanosec = 3, 250
    assert has_leading_stamp(JointState)
    assert leading_stamp_ns(rclpy_serialization.serialize_message(js)) == 3_000_000_250
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = 12, 999_999_999
    assert has_leading_stamp(Clock)
    assert leading_stamp_ns(rclpy_serialization.serialize_message(clock)) == 12_999_999_999
    assert not has_leading_stamp(Twist)
    assert leading_stamp_ns(rclpy_serialization.serialize_message(JointState())) is None  # unset
    # Big-endian CDR (representation 0x0000) and bytes that are not CDR.
    assert leading_stamp_ns(b'\x00\x00\x00\x00' + struct.pack('>iI', 2, 9)) == 2_000_000_009
    assert leading_stamp_ns(b'\x00\x07\x00\x00' + bytes(8)) is None
    assert leading_stamp_ns(b'\x00\x01') is None


def test_tf_written_from_odometry_decodes_with_an_independent_reader(tmp_path):
    from nav_msgs.msg import Odometry

    from lls_sim.recording.tf import TF_TYPE, tf_cdr_from_odometry, tf_message_definition

    odom = Odometry()
    odom.header.stamp.sec, odom.header.stamp.nanosec = 7, 5
    odom.header.frame_id, odom.child_frame_id = 'odom', 'base_link'
    odom.pose.pose.position.x, odom.pose.pose.position.y = 1.5, -2.25
    odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = 0.6, 0.8
    path = tmp_path / 'tf.mcap'
    rec = McapRecorder(str(path))
    rec.add_topic('/tf', TF_TYPE, definition=tf_message_definition())
    rec.write('/tf', tf_cdr_from_odometry(odom), 7_000_000_005)
    rec.close()

    messages, channels = read_back(path)
    _, schema = channels['/tf']
    assert (schema.name, schema.encoding) == ('tf2_msgs/msg/TFMessage', 'ros2msg')
    assert schema.data.decode().startswith('geometry_msgs/TransformStamped[] transforms\n' + SEPARATOR)
    [(topic, log_time, _, tf)] = messages
    assert (topic, log_time) == ('/tf', 7_000_000_005)
    [t] = tf.transforms
    assert (t.header.frame_id, t.child_frame_id) == ('odom', 'base_link')
    assert (t.header.stamp.sec, t.header.stamp.nanosec) == (7, 5)
    tr, rot = t.transform.translation, t.transform.rotation
    assert (tr.x, tr.y, tr.z) == (1.5, -2.25, 0.0)
    assert (rot.x, rot.y, rot.z, rot.w) == (0.0, 0.0, 0.6, 0.8)


def test_offered_qos_profiles_are_rosbag2s_yaml():
    import yaml
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from lls_sim.recording.qos_metadata import offered_qos_profiles_yaml

    profile = QoSProfile(depth=7, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         deadline=Duration(seconds=1, nanoseconds=500_000_000))
    text = offered_qos_profiles_yaml([profile])
    # rosbag2_storage::serialize_rclcpp_qos_vector, metadata version 9 (Jazzy).
    assert text.startswith('- history: keep_last\n  depth: 7\n  reliability: best_effort\n')
    assert yaml.safe_load(text) == [{
        'history': 'keep_last', 'depth': 7, 'reliability': 'best_effort',
        'durability': 'transient_local', 'deadline': {'sec': 1, 'nsec': 500_000_000},
        'lifespan': {'sec': 0, 'nsec': 0}, 'liveliness': 'system_default',
        'liveliness_lease_duration': {'sec': 0, 'nsec': 0},
        'avoid_ros_namespace_conventions': False}]
    assert offered_qos_profiles_yaml([]) == ''


ROSBAG2_QOS_KEYS = ['history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
                    'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions']
JOINT_NAMES = ['left_hip', 'left_crank', 'right_hip', 'right_crank']   # README, /joint_states


@pytest.fixture(scope='module')
def graph_recording(ros_env_factory, tmp_path_factory):
    """A 3 s lockstep run of the whole graph recorded by the recorder node, read back in the file's
    order, with the wall-clock span of the run [ns]."""
    import time
    from pathlib import Path

    from ros_processes import ProcessGroup
    env = ros_env_factory.acquire()
    log_dir = tmp_path_factory.mktemp('recorded_run')
    group = ProcessGroup(log_dir / 'outer')
    path = log_dir / 'run.mcap'
    run_stack = Path(__file__).resolve().parent.parent / 'scripts' / 'run_stack.sh'
    wall = [time.time_ns()]
    try:
        run = group.start('run_stack', [run_stack, '--log-dir', log_dir, '--duration', '3',
                                        '--record', path], env)
        assert run.wait(timeout=300) == 0, (log_dir / 'outer' / 'run_stack.log').read_text()
    finally:
        group.stop_all()
        ros_env_factory.release(env)
    wall.append(time.time_ns())
    messages, channels = read_back(path, log_time_order=False)
    return SimpleNamespace(messages=messages, channels=channels, path=path, wall=tuple(wall))


def by_topic(messages, topic):
    return [(log_time, publish_time, msg) for t, log_time, publish_time, msg in messages
            if t == topic]


@pytest.mark.ros
def test_log_times_are_reception_times_in_arrival_order_and_publish_times_the_source_stamps(graph_recording):
    """rosbag2's times: log time = when the recorder took the message (its use_sim_time clock: robot
    time, as rosbag2's recorder takes it then), publish time = the message's own stamp."""
    messages = graph_recording.messages
    log_times = [log for _, log, _, _ in messages]
    assert len(log_times) > 500 and log_times == sorted(log_times)      # as written: arrival order
    assert 0 <= log_times[0] and log_times[-1] < 60 * 10**9             # robot time, from /clock
    for topic in ('/joint_states', '/ground_truth/odom', '/ground_truth/leg_forces', '/gait_events',
                  '/foot_contact'):
        entries = by_topic(messages, topic)
        assert entries and all(publish == ns(m.header.stamp) > 0 for _, publish, m in entries), topic
    clock = by_topic(messages, '/clock')
    assert clock and all(publish == ns(m.clock) for _, publish, m in clock)
    # Reception is not the stamp: many samples are taken at one /clock reading (20 Hz of robot time).
    js = by_topic(messages, '/joint_states')
    assert len(js) >= 100 and all(list(m.name) == JOINT_NAMES and len(m.position) == 4 for _, _, m in js)
    assert len({log for log, _, _ in js}) < len({publish for _, publish, _ in js}) == len(js)


@pytest.mark.ros
def test_the_recording_has_rosbag2s_metadata_record(graph_recording):
    """Read with mcap's own reader and checked as rosbag2's mcap_storage writes it (version 9): the
    counts and the log-time span are those of the file's messages."""
    import yaml
    from collections import Counter
    profile, records = rosbag2_records(graph_recording.path)
    assert profile == 'ros2' and len(records) == 1
    meta = yaml.safe_load(records[0])
    assert list(meta) == ['version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
                          'topics_with_message_count', 'compression_format', 'compression_mode',
                          'relative_file_paths', 'files', 'custom_data', 'ros_distro']
    messages = graph_recording.messages
    log_times = [log for _, log, _, _ in messages]
    assert (meta['version'], meta['storage_identifier']) == (9, 'mcap')
    assert meta['message_count'] == len(messages)
    assert meta['starting_time'] == {'nanoseconds_since_epoch': min(log_times)}
    assert meta['duration'] == {'nanoseconds': max(log_times) - min(log_times)}
    counts = Counter(topic for topic, _, _, _ in messages)
    listed = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    # every channel is listed, with its count (0 for a topic discovered but silent till the end)
    assert {name: t['message_count'] for name, t in listed.items()} == {
        name: counts.get(name, 0) for name in graph_recording.channels}
    for name, t in listed.items():
        channel, schema = graph_recording.channels[name]
        topic = t['topic_metadata']
        assert list(topic) == ['name', 'type', 'serialization_format', 'offered_qos_profiles',
                               'type_description_hash']
        assert (topic['type'], topic['serialization_format']) == (schema.name, channel.message_encoding)
        assert topic['offered_qos_profiles'] == yaml.safe_load(channel.metadata['offered_qos_profiles'])
        assert topic['type_description_hash'] == channel.metadata['topic_type_hash']
    assert meta['relative_file_paths'] == ['run.mcap']
    assert meta['files'] == [{'path': 'run.mcap', 'starting_time': meta['starting_time'],
                              'duration': meta['duration'], 'message_count': len(messages)}]


def angle_error(a, b):
    """a - b wrapped into [-pi, pi)."""
    return (a - b + math.pi) % (2 * math.pi) - math.pi


@pytest.mark.ros
def test_the_recording_has_the_graphs_live_tf_and_robot_description(graph_recording):
    """The graph's own /tf (the robot_state node's) is recorded, not one derived from the ground truth:
    odom -> base_link at each /odom with its pose, and at the /joint_states stamps (50 Hz of them) the
    legs' frames turned by the recorded joint angles. A derived message could only come before the
    graph's /tf was discovered (the recorder then switches to it), and the supervisor arms only once
    the recorder takes /tf, so none is from the run."""
    import yaml
    messages, channels = graph_recording.messages, graph_recording.channels
    _, schema = channels['/tf']
    assert (schema.name, schema.encoding) == ('tf2_msgs/msg/TFMessage', 'ros2msg')
    odom = {ns(m.header.stamp): m for _, _, m in by_topic(messages, '/odom')}
    joints = {ns(m.header.stamp): dict(zip(m.name, m.position)) for _, _, m in by_topic(messages, '/joint_states')}
    tf = [m for _, _, m in by_topic(messages, '/tf')]
    legs = [m for m in tf if len(m.transforms) > 1]
    alone = {ns(m.transforms[0].header.stamp): m.transforms[0] for m in tf if len(m.transforms) == 1}
    assert len(odom) >= 5 and len(legs) >= 50, (len(odom), len(legs))
    # The graph is stopped at the run's end (the bridge first, then the rest at once): the /odom of the
    # last stances can be recorded with robot_state's /tf of them still in flight. Every /odom up to
    # the last /tf recorded must have its own.
    last_tf = max(alone)
    in_run = {stamp: o for stamp, o in odom.items() if stamp <= last_tf}
    assert len(in_run) >= 5 and len(odom) - len(in_run) <= 3, (len(in_run), len(odom))
    for stamp, o in in_run.items():                # odom -> base_link: the odometry's pose at its stamp
        t = alone[stamp]
        assert (t.header.frame_id, t.child_frame_id) == ('odom', 'base_link')
        pose = o.pose.pose
        assert (t.transform.translation.x, t.transform.translation.y) == (pose.position.x, pose.position.y)
        assert t.transform.rotation.z == pytest.approx(pose.orientation.z, abs=1e-12)
        assert t.transform.rotation.w == pytest.approx(pose.orientation.w, abs=1e-12)
    first_leg_stamp = min(ns(m.transforms[0].header.stamp) for m in legs)
    assert all(stamp in odom or stamp < first_leg_stamp for stamp in alone)
    stamps = sorted(ns(m.transforms[0].header.stamp) for m in legs)
    assert min(b - a for a, b in zip(stamps, stamps[1:])) >= 19_999_000           # tf_rate 50 Hz
    matched = 0
    for m in legs:
        frames = {t.child_frame_id: t for t in m.transforms}
        stamp = ns(m.transforms[0].header.stamp)
        assert {ns(t.header.stamp) for t in m.transforms} == {stamp}
        assert frames['base_link'].header.frame_id == 'odom'
        if stamp not in joints:                     # /joint_states is best effort: the recorder may miss one
            continue
        matched += 1
        for side, sign in (('left', 1.0), ('right', -1.0)):     # the right crank turns about -z (the MJCF's)
            for joint, child in (('hip', f'{side}_leg'), ('crank', f'{side}_crank_link')):
                q = frames[child].transform.rotation
                axis_sign = 1.0 if joint == 'hip' else sign
                assert (q.x, q.y) == (0.0, 0.0)
                assert angle_error(2 * math.atan2(q.z, q.w), axis_sign * joints[stamp][f'{side}_{joint}']) == \
                    pytest.approx(0.0, abs=1e-9), (side, joint)
    assert matched >= len(legs) // 2, (matched, len(legs))
    [(_, _, description)] = by_topic(messages, '/robot_description')        # latched: recorded once
    urdf_joints = {j.get('name') for j in ET.fromstring(description.data).findall('joint')}
    assert set(JOINT_NAMES) <= urdf_joints
    profiles = yaml.safe_load(channels['/robot_description'][0].metadata['offered_qos_profiles'])
    assert [(p['reliability'], p['durability']) for p in profiles] == [('reliable', 'transient_local')]


@pytest.mark.ros
def test_a_graph_without_tf_gets_one_derived_from_its_odometry_until_its_own_appears(processes, ros_env,
                                                                                   tmp_path):
    """The recorder alone with an /odom publisher: a /tf channel odom -> base_link with each odometry's
    pose; once a /tf publisher appears, its messages instead (none derived after)."""
    import time
    from ros_processes import wait_for_line
    path = tmp_path / 'derived.mcap'
    processes.start('odom', ['ros2', 'topic', 'pub', '-r', '20', '/odom', 'nav_msgs/msg/Odometry',
                             '{header: {frame_id: odom}, child_frame_id: base_link, pose: {pose: {position: '
                             '{x: 1.5, y: -0.5}, orientation: {z: 0.6, w: 0.8}}}}'], ros_env)
    recorder = processes.start('recorder', ['ros2', 'run', 'lls_sim', 'recorder', '--ros-args', '-p',
                                            f'output:={path}', '-p', 'discovery_period:=0.2'], ros_env)
    wait_for_line(recorder.log_path, r'/tf \(odom -> base_link\) derived from /odom', timeout=60, process=recorder)
    time.sleep(1.0)
    processes.start('tf', ['ros2', 'topic', 'pub', '-r', '20', '/tf', 'tf2_msgs/msg/TFMessage',
                           '{transforms: [{header: {frame_id: odom}, child_frame_id: graphs_own}]}'], ros_env)
    wait_for_line(recorder.log_path, r"recording the graph's /tf from now on \(/tf was derived from /odom until now\)",
                  timeout=60, process=recorder)
    time.sleep(1.0)
    assert processes.stop(recorder) == 0
    messages, _ = read_back(path, log_time_order=False)
    transforms = [m.transforms for topic, _, _, m in messages if topic == '/tf']
    children = [t[0].child_frame_id for t in transforms]
    own = children.index('graphs_own')
    assert own >= 5 and set(children[:own]) == {'base_link'} and set(children[own:]) == {'graphs_own'}, children
    [derived] = transforms[0]
    assert derived.header.frame_id == 'odom'
    assert (derived.transform.translation.x, derived.transform.translation.y) == (1.5, -0.5)
    assert (derived.transform.rotation.z, derived.transform.rotation.w) == (0.6, 0.8)


@pytest.mark.ros
def test_every_channel_carries_its_offered_qos(graph_recording):
    import yaml
    channels = graph_recording.channels
    assert {'/joint_states', '/gait_events', '/tf', '/clock'} <= set(channels)
    for topic, (channel, _) in channels.items():
        profiles = yaml.safe_load(channel.metadata['offered_qos_profiles'])
        assert profiles and all(list(p) == ROSBAG2_QOS_KEYS for p in profiles), topic
        for p in profiles:
            assert p['reliability'] in ('reliable', 'best_effort'), topic
            assert p['durability'] in ('volatile', 'transient_local'), topic
            assert set(p['deadline']) == {'sec', 'nsec'}, topic
        if topic != '/tf':
            assert channel.metadata['topic_type_hash'].startswith('RIHS01_'), topic
    tf_profiles = yaml.safe_load(channels['/tf'][0].metadata['offered_qos_profiles'])
    assert [(p['reliability'], p['durability']) for p in tf_profiles] == [('reliable', 'volatile')]


def test_missing_folders_of_the_recording_are_made_and_unwritable_paths_named(tmp_path):
    from lls_sim.recording.mcap_recorder import RecordingError
    path = tmp_path / 'new' / 'folder' / 'run.mcap'
    McapRecorder(str(path)).close()
    assert path.is_file()
    (tmp_path / 'a_file').write_text('')
    with pytest.raises(RecordingError) as error:
        McapRecorder(str(tmp_path / 'a_file' / 'run.mcap'))
    assert str(error.value) == (f"cannot write the recording '{tmp_path / 'a_file' / 'run.mcap'}'"
                                ': Not a directory')


@pytest.mark.ros
@pytest.mark.parametrize('where,reason', [('a_file/run.mcap', 'Not a directory'),
                                          ('', 'the bag folder exists (rosbag2 does not overwrite one)')])
def test_a_recording_path_that_cannot_be_written_is_one_line(ros_env, tmp_path, where, reason):
    import subprocess
    (tmp_path / 'a_file').write_text('')
    path = tmp_path / where if where else tmp_path
    result = subprocess.run(['ros2', 'run', 'lls_sim', 'recorder', '--ros-args', '-p',
                             f'output:={path}'], env=ros_env, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines == [f"recorder: cannot write the recording '{path}': {reason}"], result.stderr

"""The project's ``ros2`` command against real running nodes and our own messages.

Runs whatever ``ros2`` the sourced environment provides: the fallback
(scripts/ros2cli) here, the real ros2cli on a Jazzy install (the few
fallback-only checks are skipped there). Expected values are written out
in this file, never produced by the code under test.
"""
import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from ros_processes import ProcessGroup, read_text, wait_for_line, wait_for_node

pytestmark = pytest.mark.ros

REPO_ROOT = Path(__file__).resolve().parent.parent
INSTALLED_GAIT_EVENT_MSG = (
    REPO_ROOT / 'ros2_ws' / 'install' / 'lls_msgs_py' / 'share' / 'lls_msgs_py' / 'msg'
    / 'GaitEvent.msg')
TALKER_RATE_HZ = 20.0
GAIT_TOPIC = '/gait_events'
CLI_TIMEOUT = 60
# No ros2 daemon in the fallback: listings wait long enough to be complete.
LISTING_SPIN = ('--spin-time', '3.2')

# What the talker below publishes, written out independently.
EXPECTED_GAIT_EVENT = {
    'header': {'stamp': {'sec': 1234, 'nanosec': 5678}, 'frame_id': 'base_link'},
    'leg': 1,
    'event': 1,
    'hip_angle': -0.375,
    'beta': 0.6125,
    'step_index': 42,
    'crank_angle': 1.5,
    'yaw': -0.25,
}
GAIT_EVENT_FIELD_ORDER = ['header', 'leg', 'event', 'hip_angle', 'beta', 'step_index', 'crank_angle', 'yaw']

TALKER_SCRIPT = '''\
import os
import sys
import time

import rclpy
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from lls_msgs_py.msg import GaitEvent


def main():
    rclpy.init(args=sys.argv)
    node = rclpy.create_node('gait_talker')
    topic = node.declare_parameter('topic', '/gait_events').value
    rate_hz = node.declare_parameter('rate_hz', 20.0, ParameterDescriptor(
        description='publishing rate [Hz]',
        floating_point_range=[FloatingPointRange(from_value=1.0, to_value=100.0)])).value
    node.declare_parameter('frame', 'base_link', ParameterDescriptor(read_only=True))
    node.declare_parameter('frames', ['odom', 'base_link'])
    node.declare_parameter('gains', [1.5, 2.0])
    node.declare_parameter('ids', [3, 4])
    node.declare_parameter('flags', [True, False])
    node.declare_parameter('limits.max_speed', 2.5)
    publisher = node.create_publisher(GaitEvent, topic, 10)
    msg = GaitEvent()
    msg.header.stamp.sec = 1234
    msg.header.stamp.nanosec = 5678
    msg.header.frame_id = 'base_link'
    msg.leg = GaitEvent.RIGHT
    msg.event = GaitEvent.LIFTOFF
    msg.hip_angle = -0.375
    msg.beta = 0.6125
    msg.step_index = 42
    msg.crank_angle = 1.5
    msg.yaw = -0.25
    published = [0]

    def publish():
        publisher.publish(msg)
        published[0] += 1

    node.create_timer(1.0 / rate_hz, publish)
    # The rate actually achieved (a loaded machine can make the timer skip periods).
    node.create_timer(1.0, lambda: print(f'PUBLISHED {published[0]} {time.monotonic():.4f}',
                                          flush=True))
    print(f'READY pid={os.getpid()} node={node.get_fully_qualified_name()} '
          f'args={sys.argv[1:]}', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    print('STOPPED', flush=True)
    rclpy.try_shutdown()


main()
'''

LISTENER_SCRIPT = '''\
import array
import importlib
import json
import sys

import rclpy
from rclpy.executors import ExternalShutdownException


def plain(value):
    if hasattr(value, 'get_fields_and_field_types'):
        return {name: plain(getattr(value, name))
                for name in value.get_fields_and_field_types()}
    if isinstance(value, (list, tuple, array.array)):
        return [plain(v) for v in value]
    if hasattr(value, 'tolist'):
        return value.tolist()
    return value


def main():
    package, _, name = sys.argv[2].split('/')
    message_class = getattr(importlib.import_module(package + '.msg'), name)
    rclpy.init()
    node = rclpy.create_node('test_listener')
    node.create_subscription(
        message_class, sys.argv[1],
        lambda msg: print('RECEIVED ' + json.dumps(plain(msg)), flush=True), 10)
    print('READY', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()


main()
'''


# ------------------------------------------------------------------ helpers

def ros2(env, *args, timeout=CLI_TIMEOUT):
    """Run ``ros2 <args>`` with ``env``; the CompletedProcess (text)."""
    executable = shutil.which('ros2', path=env['PATH'])
    assert executable, 'no ros2 on the PATH of the sourced environment'
    return subprocess.run([executable, *args], env=env, capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=timeout)


def is_fallback(env):
    return env.get('LLS_ROS2_CLI') == 'fallback'


def python_of(env):
    return str(Path(env['VIRTUAL_ENV']) / 'bin' / 'python')


def write_script(directory, name, text, executable=True, shebang=None):
    path = Path(directory) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text((f'#!{shebang}\n' if shebang else '') + text)
    path.chmod(0o755 if executable else 0o644)
    return path


def single_error_line(result):
    """The one stderr line of a failed command (fails if there are more or none)."""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, f'expected one error line, got:\n{result.stderr}'
    assert 'Traceback' not in result.stderr
    return lines[0]


def yaml_documents(text):
    """The YAML documents of echo's output (each ended by a '---' line)."""
    assert text.rstrip().endswith('---'), text
    chunks = re.split(r'^---$', text, flags=re.MULTILINE)
    return [yaml.safe_load(chunk) for chunk in chunks if chunk.strip()]


def received_messages(log_path):
    """The JSON payloads the listener printed."""
    return [json.loads(line.split(' ', 1)[1]) for line in read_text(log_path).splitlines()
            if line.startswith('RECEIVED ')]


def wait_for_received(process, count, timeout=10.0):
    deadline = time.monotonic() + timeout
    while len(received_messages(process.log_path)) < count:
        assert time.monotonic() < deadline, read_text(process.log_path)
        time.sleep(0.05)
    return received_messages(process.log_path)


def start_listener(group, env, directory, topic, type_name):
    script = write_script(directory, 'listener.py', LISTENER_SCRIPT)
    listener = group.start(f'listener{topic.replace("/", "_")}',
                           [python_of(env), script, topic, type_name], env)
    wait_for_line(listener.log_path, r'^READY', 30, listener)
    return listener


@pytest.fixture(scope='module')
def gait_graph(ros_env_factory, tmp_path_factory):
    """A domain with a GaitEvent talker at 20 Hz on /gait_events (node /gait_talker)."""
    env = ros_env_factory.acquire()
    directory = tmp_path_factory.mktemp('gait_graph')
    group = ProcessGroup(directory)
    try:
        script = write_script(directory, 'gait_talker.py', TALKER_SCRIPT)
        talker = group.start('gait_talker', [
            python_of(env), script, '--ros-args', '-p', f'rate_hz:={TALKER_RATE_HZ}'], env)
        wait_for_line(talker.log_path, r'^READY', 30, talker)
        wait_for_node(env, '/gait_talker', timeout=20)
        yield SimpleNamespace(env=env, talker=talker, group=group, directory=directory)
    finally:
        group.stop_all()
        ros_env_factory.release(env)


@pytest.fixture
def demo_prefix(tmp_path, ros_env):
    """A temporary ament prefix with package demo_pkg, prepended to AMENT_PREFIX_PATH."""
    prefix = tmp_path / 'demo_prefix'
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'demo_pkg'
    marker.parent.mkdir(parents=True)
    marker.write_text('')
    lib = prefix / 'lib' / 'demo_pkg'
    write_script(lib, 'gait_talker', TALKER_SCRIPT, shebang=python_of(ros_env))
    write_script(lib, 'hello', 'echo "hello from demo_pkg: $*"\n', shebang='/bin/sh')
    write_script(lib, 'not_executable', 'echo never\n', executable=False, shebang='/bin/sh')
    env = dict(ros_env)
    env['AMENT_PREFIX_PATH'] = f'{prefix}{os.pathsep}{env["AMENT_PREFIX_PATH"]}'
    return SimpleNamespace(prefix=prefix, env=env)


# ------------------------------------------------------------------ command line

def test_unknown_verb_exits_2_and_lists_verbs(ros_env):
    result = ros2(ros_env, 'no_such_verb')
    assert result.returncode == 2
    for verb in ('run', 'topic', 'node', 'interface'):
        assert verb in result.stderr


def test_help_lists_verbs_and_topic_sub_verbs(ros_env):
    top = ros2(ros_env, '--help')
    assert top.returncode == 0
    for verb in ('run', 'topic', 'node', 'interface'):
        assert verb in top.stdout
    topic = ros2(ros_env, 'topic', '--help')
    assert topic.returncode == 0
    for sub_verb in ('list', 'echo', 'hz', 'pub'):
        assert sub_verb in topic.stdout


# ------------------------------------------------------------------ ros2 run

def test_run_unknown_package_is_one_line_error(ros_env):
    result = ros2(ros_env, 'run', 'no_such_pkg', 'talker')
    assert result.returncode != 0
    assert single_error_line(result) == "Package 'no_such_pkg' not found"


@pytest.mark.parametrize('executable', ['no_such_exe', 'not_executable'])
def test_run_unknown_executable_is_one_line_error(demo_prefix, executable):
    result = ros2(demo_prefix.env, 'run', 'demo_pkg', executable)
    assert result.returncode != 0
    assert single_error_line(result) == 'No executable found'


def test_run_passes_arguments_and_does_not_need_rclpy(demo_prefix, tmp_path):
    env = dict(demo_prefix.env)
    if is_fallback(env):  # an rclpy that cannot be imported: `ros2 run` must not need it
        write_script(tmp_path / 'broken' / 'rclpy', '__init__.py',
                     'raise ImportError("ros2 run imported rclpy")\n', executable=False)
        env['PYTHONPATH'] = f'{tmp_path / "broken"}{os.pathsep}{env["PYTHONPATH"]}'
    result = ros2(env, 'run', 'demo_pkg', 'hello', 'a b', '--flag', '--ros-args', '-r', 'x:=y')
    assert result.returncode == 0, result.stderr
    assert result.stdout == 'hello from demo_pkg: a b --flag --ros-args -r x:=y\n'


def test_run_prefix_goes_before_the_executable(demo_prefix):
    result = ros2(demo_prefix.env, 'run', '--prefix', 'echo PREFIXED', 'demo_pkg', 'hello', 'x')
    assert result.returncode == 0, result.stderr
    executable = demo_prefix.prefix / 'lib' / 'demo_pkg' / 'hello'
    assert result.stdout == f'PREFIXED {executable} x\n'


def test_run_with_two_executables_of_that_name_lists_both(demo_prefix):
    duplicate = write_script(demo_prefix.prefix / 'lib' / 'demo_pkg' / 'tools', 'hello',
                             'echo other\n', shebang='/bin/sh')
    result = ros2(demo_prefix.env, 'run', 'demo_pkg', 'hello')
    assert result.returncode != 0
    assert result.stderr.splitlines() == [
        'Multiple executables found:',
        f'- {demo_prefix.prefix / "lib" / "demo_pkg" / "hello"}',
        f'- {duplicate}']


def test_run_execs_node_found_through_ament_index_and_ctrl_c_stops_it(demo_prefix,
                                                                       processes):
    run = processes.start('ros2_run', [
        shutil.which('ros2', path=demo_prefix.env['PATH']), 'run', 'demo_pkg', 'gait_talker',
        '--ros-args', '-r', '__node:=demo_talker'], demo_prefix.env)
    ready = wait_for_line(run.log_path, r'^READY pid=(\d+) node=(\S+)', 30, run)
    assert ready.group(2) == '/demo_talker'
    if is_fallback(demo_prefix.env):  # exec'd in place, as the brief requires
        assert int(ready.group(1)) == run.pid
    nodes = ros2(demo_prefix.env, 'node', 'list', *LISTING_SPIN)
    assert '/demo_talker' in nodes.stdout.splitlines()
    os.killpg(run.pid, 2)  # Ctrl-C
    assert run.wait(timeout=10) == 0
    assert 'STOPPED' in read_text(run.log_path)


# ------------------------------------------------------------------ graph

def test_node_list_shows_the_talker_and_hides_the_cli_node(gait_graph):
    result = ros2(gait_graph.env, 'node', 'list', *LISTING_SPIN)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert '/gait_talker' in lines
    assert lines == sorted(lines)
    assert not any(line.split('/')[-1].startswith('_') for line in lines)


def test_topic_list_with_types(gait_graph):
    result = ros2(gait_graph.env, 'topic', 'list', '-t', *LISTING_SPIN)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert f'{GAIT_TOPIC} [lls_msgs_py/msg/GaitEvent]' in lines
    assert '/rosout [rcl_interfaces/msg/Log]' in lines
    assert lines == sorted(lines)
    plain = ros2(gait_graph.env, 'topic', 'list', *LISTING_SPIN)
    assert GAIT_TOPIC in plain.stdout.splitlines()
    assert '[' not in plain.stdout


def test_topic_list_verbose_counts_publishers_and_subscribers(gait_graph):
    # ros2topic's show_topic_info: '\nPublished topics:', ' * name [types] N publisher(s)', the same for
    # subscribers; topics without any are not listed in that section.
    result = ros2(gait_graph.env, 'topic', 'list', '-v', *LISTING_SPIN)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[:2] == ['', 'Published topics:']
    subscribed = lines.index('Subscribed topics:')
    assert lines[subscribed - 1] == ''
    assert f' * {GAIT_TOPIC} [lls_msgs_py/msg/GaitEvent] 1 publisher' in lines[2:subscribed]
    assert not any(line.startswith(f' * {GAIT_TOPIC} ') for line in lines[subscribed:])
    assert all(re.fullmatch(r' \* /\S+ \[[^]]+\] [1-9]\d* (publisher|subscriber)s?', line)
               for line in lines[2:subscribed - 1] + lines[subscribed + 1:])


def test_topic_info(gait_graph):
    result = ros2(gait_graph.env, 'topic', 'info', GAIT_TOPIC)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        'Type: lls_msgs_py/msg/GaitEvent', 'Publisher count: 1', 'Subscription count: 0']


# ------------------------------------------------------------------ echo

def test_echo_raw_prints_the_serialized_message(gait_graph, ros_imports):
    # ros2topic echo --raw subscribes with raw=True and prints the bytes as Python prints them.
    import ast
    from lls_msgs_py.msg import GaitEvent
    from rclpy.serialization import deserialize_message
    result = ros2(gait_graph.env, 'topic', 'echo', '--once', '--raw', GAIT_TOPIC)
    assert result.returncode == 0, result.stderr
    text, end = result.stdout.rsplit('\n---\n', 1)
    assert end == '' and text.startswith("b'")
    msg = deserialize_message(ast.literal_eval(text), GaitEvent)
    assert (msg.step_index, msg.hip_angle, msg.header.frame_id) == (42, -0.375, 'base_link')


def test_echo_once_prints_the_published_message_as_yaml(gait_graph):
    result = ros2(gait_graph.env, 'topic', 'echo', '--once', GAIT_TOPIC)
    assert result.returncode == 0, result.stderr
    documents = yaml_documents(result.stdout)
    assert documents == [EXPECTED_GAIT_EVENT]
    assert list(documents[0]) == GAIT_EVENT_FIELD_ORDER
    # Block style, nested mappings indented by two spaces.
    assert result.stdout.startswith(
        'header:\n  stamp:\n    sec: 1234\n    nanosec: 5678\n  frame_id: base_link\nleg: 1\n')


def test_echo_with_explicit_type_and_nested_field(gait_graph):
    result = ros2(gait_graph.env, 'topic', 'echo', '--once', '--field', 'header.stamp',
                  GAIT_TOPIC, 'lls_msgs_py/msg/GaitEvent')
    assert result.returncode == 0, result.stderr
    assert yaml_documents(result.stdout) == [{'sec': 1234, 'nanosec': 5678}]


def test_echo_primitive_field(gait_graph):
    result = ros2(gait_graph.env, 'topic', 'echo', '--once', '--field', 'beta', GAIT_TOPIC)
    assert result.returncode == 0, result.stderr
    assert result.stdout == '0.6125\n---\n'


def test_echo_of_a_topic_that_does_not_exist_fails_with_one_line(gait_graph):
    extra = ['--discovery-timeout', '1'] if is_fallback(gait_graph.env) else []
    # It must give up by itself: one that waits on raises TimeoutExpired after 20 s.
    result = ros2(gait_graph.env, 'topic', 'echo', *extra, '/no_such_topic', timeout=20)
    assert result.returncode != 0
    assert '/no_such_topic' in single_error_line(result) or not is_fallback(gait_graph.env)


# ------------------------------------------------------------------ hz

def test_hz_measures_the_talker_rate(gait_graph):
    hz = gait_graph.group.start(
        'topic_hz', [shutil.which('ros2', path=gait_graph.env['PATH']), 'topic', 'hz',
                     GAIT_TOPIC, '--window', '40'], gait_graph.env)
    report = re.compile(r'^average rate: (\d+\.\d{3})\n'
                        r'\tmin: \d+\.\d{3}s max: \d+\.\d{3}s std dev: \d+\.\d{5}s '
                        r'window: (\d+)$', re.MULTILINE)
    deadline = time.monotonic() + 30
    try:
        while len(report.findall(read_text(hz.log_path))) < 2:
            assert hz.poll() is None, read_text(hz.log_path)
            assert time.monotonic() < deadline, read_text(hz.log_path)
            time.sleep(0.1)
    finally:
        gait_graph.group.stop(hz)
    rate, window = report.findall(read_text(hz.log_path))[-1]
    assert 1 < int(window) <= 40
    # Compare with the rate the talker achieved over the last ~2 s (the hz window),
    # which is TALKER_RATE_HZ unless the machine is overloaded.
    counts = [(int(n), float(t)) for n, t in re.findall(
        r'^PUBLISHED (\d+) ([\d.]+)$', read_text(gait_graph.talker.log_path), re.MULTILINE)]
    (n0, t0), (n1, t1) = counts[-3], counts[-1]
    achieved = (n1 - n0) / (t1 - t0)
    assert abs(float(rate) - achieved) <= 0.1 * achieved, (rate, achieved)
    assert abs(achieved - TALKER_RATE_HZ) <= 0.5 * TALKER_RATE_HZ, 'talker starved'


# ------------------------------------------------------------------ pub

def test_pub_once_is_received_by_a_running_subscriber(gait_graph):
    listener = start_listener(gait_graph.group, gait_graph.env, gait_graph.directory,
                              '/impedance_test', 'lls_msgs_py/msg/ImpedanceCommand')
    result = ros2(gait_graph.env, 'topic', 'pub', '--once', '/impedance_test',
                  'lls_msgs_py/msg/ImpedanceCommand',
                  '{header: {frame_id: base_link}, name: [left_hip, right_crank], '
                  'position: [0.25, -1], kp: [12.5, 3]}')
    assert result.returncode == 0, result.stderr
    [received] = wait_for_received(listener, 1)
    assert received == {
        'header': {'stamp': {'sec': 0, 'nanosec': 0}, 'frame_id': 'base_link'},
        'name': ['left_hip', 'right_crank'], 'position': [0.25, -1.0],
        'velocity': [], 'effort': [], 'kp': [12.5, 3.0], 'kd': []}


def test_pub_times_publishes_that_many_messages(gait_graph):
    listener = start_listener(gait_graph.group, gait_graph.env, gait_graph.directory,
                              '/times_test', 'lls_msgs_py/msg/GaitEvent')
    result = ros2(gait_graph.env, 'topic', 'pub', '-t', '3', '-r', '10', '/times_test',
                  'lls_msgs_py/msg/GaitEvent', '{leg: 1, step_index: 5}')
    assert result.returncode == 0, result.stderr
    assert re.findall(r'^publishing #(\d+): ', result.stdout, re.MULTILINE) == ['1', '2', '3']
    wait_for_received(listener, 3)
    time.sleep(0.3)
    received = received_messages(listener.log_path)
    assert [(m['leg'], m['step_index']) for m in received] == [(1, 5)] * 3


BAD_VALUES = [
    ('{leg: 1, no_such_field: 2}', 'no_such_field'),
    ('{hip_angle: fast}', 'hip_angle'),
    ('{header: {stamp: {sec: [1]}}}', 'header.stamp.sec'),
    ('{leg: 300}', 'leg'),
    ('{leg: [1', 'YAML'),
]


def test_pub_with_values_that_do_not_fit_fails_and_publishes_nothing(gait_graph):
    listener = start_listener(gait_graph.group, gait_graph.env, gait_graph.directory,
                              '/bad_pub_test', 'lls_msgs_py/msg/GaitEvent')
    for values, named in BAD_VALUES:
        result = ros2(gait_graph.env, 'topic', 'pub', '--once', '/bad_pub_test',
                      'lls_msgs_py/msg/GaitEvent', values)
        assert result.returncode != 0, values
        line = single_error_line(result)
        if is_fallback(gait_graph.env):
            assert named in line, (values, line)
        assert 'publishing #' not in result.stdout
    good = ros2(gait_graph.env, 'topic', 'pub', '--once', '/bad_pub_test',
                'lls_msgs_py/msg/GaitEvent', '{step_index: 7}')
    assert good.returncode == 0, good.stderr
    received = wait_for_received(listener, 1)
    time.sleep(0.3)
    received = received_messages(listener.log_path)
    assert [m['step_index'] for m in received] == [7]


def test_pub_unknown_type_fails(ros_env):
    result = ros2(ros_env, 'topic', 'pub', '--once', '/x', 'lls_msgs_py/msg/NoSuchType', '{}')
    assert result.returncode != 0
    assert single_error_line(result) == 'The passed message type is invalid'


# ------------------------------------------------------------------ interface

def test_interface_show_prints_the_msg_file_and_expands_the_header(ros_env):
    result = ros2(ros_env, 'interface', 'show', 'lls_msgs_py/msg/GaitEvent')
    assert result.returncode == 0, result.stderr
    source = INSTALLED_GAIT_EVENT_MSG.read_text().rstrip('\n').split('\n')
    source = [line.rstrip() for line in source]
    header_at = source.index('std_msgs/Header header')
    expanded_header = [
        '\tbuiltin_interfaces/Time stamp',
        '\t\tint32 sec',
        '\t\tuint32 nanosec',
        '\tstring frame_id',
    ]
    expected = source[:header_at + 1] + expanded_header + source[header_at + 1:]
    assert result.stdout.rstrip('\n').split('\n') == expected
    assert 'uint8 LIFTOFF=1' in result.stdout


def test_interface_show_unknown_type_fails(ros_env):
    result = ros2(ros_env, 'interface', 'show', 'lls_msgs_py/msg/NoSuchType')
    assert result.returncode != 0
    assert 'NoSuchType' in single_error_line(result)


def test_interface_show_of_a_two_part_name_gives_the_real_tools_line(ros_env):
    # ros2interface's _get_interface_lines checks the parts before it looks anything up.
    result = ros2(ros_env, 'interface', 'show', 'std_msgs/Header')
    assert result.returncode == 1
    assert single_error_line(result) == "Invalid name 'std_msgs/Header'. Expected three parts separated by '/'"


# ------------------------------------------------------------------ param (bonus)

def test_param_get_and_set_on_the_talker(gait_graph):
    got = ros2(gait_graph.env, 'param', 'get', '/gait_talker', 'rate_hz')
    assert got.returncode == 0, got.stderr
    assert got.stdout.strip() == 'Double value is: 20.0'
    put = ros2(gait_graph.env, 'param', 'set', '/gait_talker', 'topic', '/renamed')
    assert put.returncode == 0, put.stderr
    assert put.stdout.strip() == 'Set parameter successful'


def test_param_get_labels_arrays_as_ros2param_does(gait_graph):
    # ros2param/verb/get.py: print(label, value), value a Python list for arrays.
    expected = {
        'frames': "String values are: ['odom', 'base_link']",
        'gains': 'Double values are: [1.5, 2.0]',
        'ids': 'Integer values are: [3, 4]',
        'flags': 'Boolean values are: [True, False]',
        'frame': 'String value is: base_link',
    }
    for name, line in expected.items():
        got = ros2(gait_graph.env, 'param', 'get', '/gait_talker', name)
        assert got.returncode == 0, got.stderr
        assert got.stdout == line + '\n', name
    hidden = ros2(gait_graph.env, 'param', 'get', '--hide-type', '/gait_talker', 'ids')
    assert hidden.stdout == '[3, 4]\n'


def test_param_get_of_an_unknown_node_fails_with_one_line(gait_graph):
    result = ros2(gait_graph.env, 'param', 'get', '/no_such_node', 'x')
    assert result.returncode != 0
    assert single_error_line(result) == 'Node not found'


def test_param_describe(gait_graph):
    result = ros2(gait_graph.env, 'param', 'describe', '/gait_talker', 'rate_hz', 'frame')
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        'Parameter name: rate_hz',
        '  Type: double',
        '  Description: publishing rate [Hz]',
        '  Constraints:',
        '    Min value: 1.0',
        '    Max value: 100.0',
        'Parameter name: frame',
        '  Type: string',
        '  Constraints:',
        '    Read only: true',
    ]


def test_param_dump_is_the_nodes_parameters_file(gait_graph):
    result = ros2(gait_graph.env, 'param', 'dump', '/gait_talker')
    assert result.returncode == 0, result.stderr
    # yaml.dump of {node: {ros__parameters: {...}}}, keys sorted, '.' names nested, then print().
    assert result.stdout.startswith('/gait_talker:\n  ros__parameters:\n    flags:\n    - true\n')
    assert result.stdout.endswith('\n\n')
    parameters = yaml.safe_load(result.stdout)['/gait_talker']['ros__parameters']
    assert parameters.pop('topic') in ('/gait_events', '/renamed')   # the set test renames it
    assert parameters == {
        'flags': [True, False], 'frame': 'base_link', 'frames': ['odom', 'base_link'],
        'gains': [1.5, 2.0], 'ids': [3, 4], 'limits': {'max_speed': 2.5}, 'rate_hz': 20.0,
        'start_type_description_service': True, 'use_sim_time': False}


# ------------------------------------------------------------------ node / topic info

def info_sections(text):
    """``{title: [entry lines]}`` of ``ros2 node info`` output, and the title order."""
    sections, order, current = {}, [], None
    for line in text.splitlines()[1:]:
        if re.match(r'^  \S.*:$', line):
            current = line.strip()[:-1]
            order.append(current)
            sections[current] = []
        else:
            sections[current].append(line)
    return sections, order


def test_node_info_layout(gait_graph):
    result = ros2(gait_graph.env, 'node', 'info', '/gait_talker')
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[0] == '/gait_talker'
    sections, order = info_sections(result.stdout)
    assert order == ['Subscribers', 'Publishers', 'Service Servers', 'Service Clients',
                     'Action Servers', 'Action Clients']
    # ros2node prints an empty section as one empty line (print(*[], sep='\n')).
    for empty in ('Service Clients', 'Action Servers', 'Action Clients'):
        assert sections[empty] == [''], empty
    assert '    /gait_events: lls_msgs_py/msg/GaitEvent' in sections['Publishers']
    assert '    /gait_talker/get_parameters: rcl_interfaces/srv/GetParameters' in \
        sections['Service Servers']
    # The CLI's own hidden node never shows up, nor its services.
    assert '_ros2cli' not in result.stdout


def test_node_info_of_an_unknown_node(gait_graph):
    result = ros2(gait_graph.env, 'node', 'info', '/no_such_node')
    assert result.returncode != 0
    assert single_error_line(result) == "Unable to find node '/no_such_node'"


def test_node_info_wants_the_full_name(gait_graph):
    # ros2node counts args.node_name among the full names as given: 'gait_talker' is not '/gait_talker'.
    result = ros2(gait_graph.env, 'node', 'info', 'gait_talker')
    assert result.returncode != 0
    assert single_error_line(result) == "Unable to find node 'gait_talker'"


def test_topic_info_verbose_layout(gait_graph):
    result = ros2(gait_graph.env, 'topic', 'info', '-v', GAIT_TOPIC)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.split('\n')
    gid = lines.pop(9)
    type_hash = lines.pop(7)
    assert re.fullmatch(r'GID: ([0-9a-f]{2}\.){15}[0-9a-f]{2}', gid), gid
    assert re.fullmatch(r'Topic type hash: RIHS01_[0-9a-f]{64}', type_hash), type_hash
    # rclpy's TopicEndpointInfo.__str__ (the talker: depth 10, reliable, volatile).
    assert lines == [
        'Type: lls_msgs_py/msg/GaitEvent', '',
        'Publisher count: 1', '',
        'Node name: gait_talker',
        'Node namespace: /',
        'Topic type: lls_msgs_py/msg/GaitEvent',
        'Endpoint type: PUBLISHER',
        'QoS profile:',
        '  Reliability: RELIABLE',
        '  History (Depth): UNKNOWN',
        '  Durability: VOLATILE',
        '  Lifespan: Infinite',
        '  Deadline: Infinite',
        '  Liveliness: AUTOMATIC',
        '  Liveliness lease duration: Infinite', '',
        'Subscription count: 0', '', '']


# ------------------------------------------------------------------ daemon and sim-time flags

NO_DAEMON_COMMANDS = [
    ('node', 'list', *LISTING_SPIN),
    ('topic', 'list', *LISTING_SPIN),
    ('service', 'list', *LISTING_SPIN),
    ('node', 'info', '/gait_talker'),
    ('topic', 'info', GAIT_TOPIC),
    ('topic', 'type', GAIT_TOPIC),
    ('topic', 'echo', '--once', GAIT_TOPIC),
    ('param', 'get', '/gait_talker', 'rate_hz'),
]


@pytest.mark.parametrize('command', NO_DAEMON_COMMANDS)
def test_no_daemon_and_use_sim_time_parse_for_every_graph_verb(ros_imports, command):
    """ros2cli's NodeStrategy options: each of these verbs takes ``--no-daemon`` and ``-s``."""
    from lls_ros2cli.main import build_parser
    args = build_parser(command[0]).parse_args([*command, '--no-daemon', '-s'])
    assert (args.no_daemon, args.use_sim_time) == (True, True)


@pytest.mark.parametrize('command', [NO_DAEMON_COMMANDS[1], NO_DAEMON_COMMANDS[3], NO_DAEMON_COMMANDS[7]])
def test_no_daemon_and_use_sim_time_change_no_output(gait_graph, command):
    """A listing, an info and a parameter: the same output with the options as without."""
    plain = ros2(gait_graph.env, *command)
    flagged = ros2(gait_graph.env, *command, '--no-daemon', '-s')
    assert plain.returncode == 0, plain.stderr
    assert flagged.returncode == 0, flagged.stderr
    # With -s the CLI's own node subscribes to /clock (as ros2cli's does): a topic of its own.
    own_clock = '/clock\n' if command[:2] == ('topic', 'list') else ''
    assert flagged.stdout.replace(own_clock, '') == plain.stdout


def test_hz_accepts_use_sim_time_and_refuses_no_daemon(gait_graph):
    # ros2topic's hz takes the DirectNode options (-s), not --no-daemon.
    result = ros2(gait_graph.env, 'topic', 'hz', '--no-daemon', GAIT_TOPIC)
    assert result.returncode == 2
    assert 'unrecognized arguments: --no-daemon' in result.stderr
    helped = ros2(gait_graph.env, 'topic', 'hz', '--help')
    assert '--use-sim-time' in helped.stdout


# ------------------------------------------------------------------ service

def test_service_list_with_types(gait_graph):
    result = ros2(gait_graph.env, 'service', 'list', '-t', *LISTING_SPIN)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert '/gait_talker/get_parameters [rcl_interfaces/srv/GetParameters]' in lines
    assert '/gait_talker/set_parameters [rcl_interfaces/srv/SetParameters]' in lines
    assert lines == sorted(lines)
    assert not any('/_' in line for line in lines)
    plain = ros2(gait_graph.env, 'service', 'list', *LISTING_SPIN).stdout.splitlines()
    assert '/gait_talker/get_parameters' in plain and '[' not in ''.join(plain)
    count = ros2(gait_graph.env, 'service', 'list', '-c', *LISTING_SPIN)
    assert int(count.stdout) >= 7


def test_service_type(gait_graph):
    result = ros2(gait_graph.env, 'service', 'type', '/gait_talker/get_parameters')
    assert result.returncode == 0, result.stderr
    assert result.stdout == 'rcl_interfaces/srv/GetParameters\n'
    unknown = ros2(gait_graph.env, 'service', 'type', '/no_such_service')
    assert unknown.returncode == 1
    assert unknown.stdout == ''


def test_service_call_prints_request_and_response(gait_graph):
    result = ros2(gait_graph.env, 'service', 'call', '/gait_talker/get_parameters',
                  'rcl_interfaces/srv/GetParameters', '{names: [rate_hz]}')
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.split('\n')
             if line != 'waiting for service to become available...']
    # ros2service: print('requester: making request: %r\n' % request),
    # then print('response:\n%r\n' % response).
    assert lines[:3] == [
        "requester: making request: rcl_interfaces.srv.GetParameters_Request(names=['rate_hz'])",
        '', 'response:']
    assert lines[3].startswith('rcl_interfaces.srv.GetParameters_Response(values=['
                               'rcl_interfaces.msg.ParameterValue(type=3, ')
    assert 'double_value=20.0' in lines[3]
    assert lines[4:] == ['', '']


BAD_SERVICE_CALLS = [
    # (type, values, what the one line says: exact, or (fallback-only) a part of it)
    ('rcl_interfaces/srv/NoSuchService', '{}', 'The passed service type is invalid'),
    ('nonsense', '{}', 'The passed service type is invalid'),
    ('lls_msgs_py/msg/GaitEvent', '{}', 'The passed type is not a service'),
    ('rcl_interfaces/srv/GetParameters', '{names: [rate_hz', ('YAML',)),
    ('rcl_interfaces/srv/GetParameters', '{nmes: [rate_hz]}', ('nmes',)),
    ('rcl_interfaces/srv/GetParameters', '{names: 3}', ('names',)),
    ('std_srvs/srv/Trigger', '{}', ('/gait_talker/get_parameters',
                                    'rcl_interfaces/srv/GetParameters', 'std_srvs/srv/Trigger')),
]


@pytest.mark.parametrize('service_type,values,says', BAD_SERVICE_CALLS)
def test_service_call_with_bad_input_fails_with_one_line(gait_graph, service_type, values, says):
    if isinstance(says, tuple) and not is_fallback(gait_graph.env):
        pytest.skip('the real ros2service raises a traceback or waits here')
    result = ros2(gait_graph.env, 'service', 'call', '/gait_talker/get_parameters',
                  service_type, values, timeout=30)
    assert result.returncode == 1
    line = single_error_line(result)
    if isinstance(says, tuple):
        assert all(part in line for part in says), line
    else:
        assert line == says
    assert 'requester:' not in result.stdout


# ------------------------------------------------------------------ the robot's graph

GRAPH_NODES = {'/bridge', '/contact_detector', '/leg_angle_planner', '/crank_controller',
               '/swing_controller', '/leg_odometry', '/supervisor'}


@pytest.fixture(scope='module')
def robot_graph(ros_env_factory, tmp_path_factory):
    """The seven-node graph (scripts/run_stack.sh) running, the bridge armed: in real time, one process per
    node, so that it runs for as long as the module's tests take (a lockstep run of 600 s of robot time is
    over in 11 s at 55x real time) and leaves the CLI a core (a lockstep graph keeps both busy)."""
    env = ros_env_factory.acquire()
    log_dir = tmp_path_factory.mktemp('robot_graph')
    group = ProcessGroup(log_dir / 'outer')
    try:
        run = group.start('run_stack', [REPO_ROOT / 'scripts' / 'run_stack.sh', '--log-dir',
                                        log_dir, '--mode', 'realtime', '--duration', '600'], env)
        wait_for_line(log_dir / 'supervisor.log', r'bridge armed', 120, run)
        yield SimpleNamespace(env=env, run=run)
    finally:
        group.stop_all()
        ros_env_factory.release(env)


def test_node_list_lists_the_whole_graph_five_times_in_a_row(robot_graph):
    """Default options, as a user types it: every call lists all seven nodes."""
    listings = []
    for _ in range(5):
        result = ros2(robot_graph.env, 'node', 'list')
        assert result.returncode == 0, result.stderr
        listings.append(set(result.stdout.splitlines()))
    assert robot_graph.run.poll() is None, 'the graph stopped during the test'
    missing = [sorted(GRAPH_NODES - listing) for listing in listings]
    assert missing == [[]] * 5


def test_service_call_arms_the_bridge(robot_graph):
    """docs/hardware.md's re-arm command, on the running graph (already armed: stays armed)."""
    result = ros2(robot_graph.env, 'service', 'call', '/bridge/arm', 'std_srvs/srv/Trigger')
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.split('\n')
             if line != 'waiting for service to become available...']
    assert re.fullmatch(r'requester: making request: std_srvs\.srv\.Trigger_Request\(.*\)',
                        lines[0]), lines
    assert lines[1:3] == ['', 'response:']
    assert re.fullmatch(r"std_srvs\.srv\.Trigger_Response\(success=True, message='.*'\)",
                        lines[3]), lines


def test_node_info_and_service_type_of_the_bridge(robot_graph):
    info = ros2(robot_graph.env, 'node', 'info', '/bridge')
    assert info.returncode == 0, info.stderr
    sections, _ = info_sections(info.stdout)
    assert '    /bridge/arm: std_srvs/srv/Trigger' in sections['Service Servers']
    assert '    /bridge/disarm: std_srvs/srv/Trigger' in sections['Service Servers']
    assert '    /joint_states: sensor_msgs/msg/JointState' in sections['Publishers']
    assert '    /imu: sensor_msgs/msg/Imu' in sections['Publishers']
    kind = ros2(robot_graph.env, 'service', 'type', '/bridge/arm')
    assert kind.stdout == 'std_srvs/srv/Trigger\n'


def test_imu_gives_the_gyros_yaw_rate_and_says_what_it_does_not_measure(robot_graph):
    result = ros2(robot_graph.env, 'topic', 'echo', '--once', '/imu')
    assert result.returncode == 0, result.stderr
    imu = yaml_documents(result.stdout)[0]
    assert imu['header']['frame_id'] == 'base_link'
    assert imu['orientation_covariance'][0] == -1.0 and imu['linear_acceleration_covariance'][0] == -1.0
    rate = imu['angular_velocity']['z']
    # The running robot's body swings at about +-1 rad/s (Fig. 7's theta_dot), never still.
    assert 0.0 < abs(rate) < 5.0
    assert imu['angular_velocity_covariance'][8] < 1e-3 < imu['angular_velocity_covariance'][0]


# ------------------------------------------------------------------ discovery helpers

def test_local_participants_are_counted_from_the_rtps_discovery_ports(ros_imports, tmp_path):
    from lls_ros2cli import graph
    domain = 5
    base = 7400 + 250 * domain   # RTPS: PB + DG * domain; + 10 + 2 * id: metatraffic unicast
    ports = [base + 10, base + 11, base + 12, base + 13, base + 16,   # ids 0, 1, 3 (+ user ports)
             base, 7400 + 250 * 6 + 10, 22]                           # multicast, domain 6, ssh
    table = tmp_path / 'udp'
    table.write_text('  sl  local_address rem_address   st\n' + ''.join(
        f'  {k}: 0100007F:{port:04X} 00000000:0000 07\n' for k, port in enumerate(ports)))
    assert graph.local_participant_ids(domain, proc_files=[str(table)]) == {0, 1, 3}
    assert graph.local_participant_ids(domain, proc_files=[str(tmp_path / 'missing')]) == set()


def test_settle_waits_for_a_participant_bound_here_past_the_announcement_period(ros_imports):
    """A loaded machine: the last participant comes after over 3 s. While one whose discovery port is
    bound here is unknown, the wait goes on (to DISCOVERY_LIMIT); then it stops as soon as all are known."""
    from lls_ros2cli import graph
    past = graph.ANNOUNCEMENT_PERIOD + 1.0
    assert past < graph.DISCOVERY_LIMIT
    assert not graph.settle_done(past, 5.0, lambda: False, lambda: True)
    assert graph.settle_done(past, 5.0, lambda: True, lambda: True)
    assert graph.settle_done(graph.DISCOVERY_LIMIT, 5.0, lambda: False, lambda: True)


def test_settle_stops_once_all_are_known_and_the_graph_is_quiet_or_at_its_time_limit(ros_imports):
    from lls_ros2cli import graph
    spin, quiet = graph.DEFAULT_SPIN_TIME, graph.QUIET_PERIOD
    known, others = (lambda: True), (lambda: True)
    assert not graph.settle_done(spin / 2, 5.0, known, others)                 # the spin time first
    assert not graph.settle_done(spin, quiet / 2, known, others)               # the graph still changing
    assert graph.settle_done(spin, quiet, known, others)
    limit = max(4 * spin, graph.ANNOUNCEMENT_PERIOD)
    assert graph.settle_done(limit, 0.0, known, others)                        # changing, but all known
    # participants that cannot be counted: another node seen, or the announcement period passed
    assert graph.settle_done(spin, quiet, lambda: None, others)
    assert not graph.settle_done(spin, quiet, lambda: None, lambda: False)
    assert graph.settle_done(graph.ANNOUNCEMENT_PERIOD, quiet, lambda: None, lambda: False)


class _GraphOfThreeNodes:
    """A graph as rclpy reports it while one node's endpoints are still being discovered."""

    SERVICES = {
        ('whole', '/'): ['/whole/' + s for s in (
            'describe_parameters', 'get_parameter_types', 'get_parameters', 'list_parameters',
            'set_parameters', 'set_parameters_atomically', 'arm')],
        ('half', '/robot'): ['/robot/half/get_parameters', '/robot/half/list_parameters'],
        ('_ros2cli_1', '/'): [],       # the CLI node: no parameter services at all
    }

    def get_node_names_and_namespaces(self):
        return list(self.SERVICES)

    def get_service_names_and_types_by_node(self, name, namespace):
        return [(service, ['some/srv/Type']) for service in self.SERVICES[(name, namespace)]]


def test_a_node_seen_with_only_some_of_its_parameter_services_is_partly_discovered(ros_imports):
    from lls_ros2cli import graph
    assert graph.partly_discovered_nodes(_GraphOfThreeNodes()) == ['/robot/half']

"""The foxglove_bridge node as the Foxglove app sees it, and its pure core.

A talker publishes sensor_msgs/JointState on /joint_states and one latched
std_msgs/String; ``ros2 run lls_sim foxglove_bridge`` serves them. The client
here is the ``websockets`` package speaking the Foxglove WebSocket protocol
itself (not the sdk): it reads the ``advertise``, sends ``subscribe`` and
takes the binary MessageData frames apart (opcode 0x01, subscription id u32,
log time u64, payload), then decodes the payload with rclpy. Expected values
are written out in this file.
"""
import contextlib
import json
import socket
import struct
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from lls_sim.live_view.foxglove_channels import Demand, describe_channel, plan_channels
from ros_processes import ProcessGroup, wait_for_line

SUBPROTOCOL = 'foxglove.sdk.v1'        # what the sdk's server accepts (the app offers it)
MESSAGE_DATA_OPCODE = 0x01
JOINT_NAMES = ['left_hip', 'left_crank', 'right_hip', 'right_crank']
LATCHED_TOPIC = '/bridge_test/latched'
LATCHED_TEXT = 'latched note 42'

TALKER_SCRIPT = f'''\
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

rclpy.init(args=sys.argv)
node = rclpy.create_node('bridge_test_talker')
joints = node.create_publisher(JointState, '/joint_states', 10)
latched = node.create_publisher(String, '{LATCHED_TOPIC}', QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL))
msg = JointState()
msg.header.stamp.sec = 1234
msg.header.stamp.nanosec = 5678
msg.header.frame_id = 'base_link'
msg.name = {JOINT_NAMES!r}
msg.position = [0.5, -1.25, 2.0, 0.125]
msg.velocity = [1.5, -0.75, 0.0, 3.25]
msg.effort = [0.25, -0.5, 1.0, -2.0]
latched.publish(String(data='{LATCHED_TEXT}'))
node.create_timer(0.05, lambda: joints.publish(msg))
print('READY', flush=True)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
rclpy.try_shutdown()
'''


def expected_joint_state():
    from sensor_msgs.msg import JointState
    msg = JointState(name=JOINT_NAMES, position=[0.5, -1.25, 2.0, 0.125],
                     velocity=[1.5, -0.75, 0.0, 3.25], effort=[0.25, -0.5, 1.0, -2.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1234, 5678
    msg.header.frame_id = 'base_link'
    return msg


def free_port():
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def foxglove_client(url):
    """A connected :class:`FoxgloveClient` (closed at the end of the with block)."""
    from websockets.sync.client import connect
    with connect(url, subprotocols=[SUBPROTOCOL], open_timeout=10) as ws:
        yield FoxgloveClient(ws)


class FoxgloveClient:
    """A Foxglove WebSocket client written from the protocol, with a deadline on every read."""

    def __init__(self, ws):
        self.ws = ws
        self.channels = {}      # topic -> the advertised channel (JSON)
        self.texts = []         # every JSON message received

    def _receive(self, deadline):
        frame = self.ws.recv(timeout=max(0.01, deadline - time.monotonic()))
        if isinstance(frame, str):
            message = json.loads(frame)
            self.texts.append(message)
            if message['op'] == 'advertise':
                self.channels.update({c['topic']: c for c in message['channels']})
        return frame

    def channel(self, topic, timeout=20.0):
        deadline = time.monotonic() + timeout
        while topic not in self.channels:
            self._receive(deadline)
        return self.channels[topic]

    def subscribe(self, subscription_id, channel_id):
        self.ws.send(json.dumps({'op': 'subscribe',
                                 'subscriptions': [{'id': subscription_id, 'channelId': channel_id}]}))

    def message(self, subscription_id, timeout=10.0):
        """(log time [ns], payload) of the next MessageData frame of this subscription."""
        deadline = time.monotonic() + timeout
        while True:
            frame = self._receive(deadline)
            if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA_OPCODE:
                got_id, log_time = struct.unpack_from('<IQ', frame, 1)
                if got_id == subscription_id:
                    return log_time, frame[13:]


@pytest.fixture(scope='module')
def bridge(ros_env_factory, tmp_path_factory):
    """A talker and the bridge on a free port of 127.0.0.1, in a domain of their own."""
    env = ros_env_factory.acquire()
    directory = tmp_path_factory.mktemp('foxglove_bridge')
    group = ProcessGroup(directory)
    started_ns = time.time_ns()
    try:
        script = directory / 'talker.py'
        script.write_text(TALKER_SCRIPT)
        talker = group.start('talker', [Path(env['VIRTUAL_ENV']) / 'bin' / 'python', script], env)
        wait_for_line(talker.log_path, r'^READY', 30, talker)
        port = free_port()
        node = group.start('foxglove_bridge', ['ros2', 'run', 'lls_sim', 'foxglove_bridge', '--ros-args',
                                               '-p', f'port:={port}', '-p', 'discovery_period:=0.2'], env)
        wait_for_line(node.log_path, rf'serving the graph to Foxglove on ws://127\.0\.0\.1:{port}$', 30, node)
        yield SimpleNamespace(url=f'ws://127.0.0.1:{port}', node=node, group=group, started_ns=started_ns)
    finally:
        group.stop_all()
        ros_env_factory.release(env)


def logs(bridge):
    return '\n'.join(f'----- {name} -----\n{text[-3000:]}' for name, text in bridge.group.logs().items())


@pytest.mark.ros
def test_joint_states_arrive_as_the_cdr_the_talker_published(bridge, ros_imports):
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    with foxglove_client(bridge.url) as client:
        assert client.ws.subprotocol == SUBPROTOCOL
        channel = client.channel('/joint_states')
        assert (channel['encoding'], channel['schemaEncoding'], channel['schemaName']) == (
            'cdr', 'ros2msg', 'sensor_msgs/msg/JointState'), channel
        schema = channel['schema']
        assert 'string[] name' in schema and 'float64[] effort' in schema, schema
        assert f'{"=" * 80}\nMSG: std_msgs/Header\n' in schema
        assert f'{"=" * 80}\nMSG: builtin_interfaces/Time\n' in schema
        client.subscribe(7, channel['id'])
        log_time, payload = client.message(7)
    assert deserialize_message(payload, JointState) == expected_joint_state(), logs(bridge)
    # The reception time on the bridge's clock (wall time here), not the message's stamp.
    assert bridge.started_ns < log_time < time.time_ns()


@pytest.mark.ros
def test_a_latched_topic_reaches_a_second_viewer_too(bridge, ros_imports):
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import String
    with foxglove_client(bridge.url) as first, foxglove_client(bridge.url) as second:
        first.subscribe(1, first.channel(LATCHED_TOPIC)['id'])
        assert deserialize_message(first.message(1)[1], String).data == LATCHED_TEXT, logs(bridge)
        # The bridge is subscribed already: the talker's latched message is not delivered again by
        # DDS, the bridge sends it on.
        second.subscribe(2, second.channel(LATCHED_TOPIC)['id'])
        assert deserialize_message(second.message(2)[1], String).data == LATCHED_TEXT, logs(bridge)


@pytest.mark.ros
def test_garbage_from_one_client_does_not_stop_the_bridge_serving_another(bridge, ros_imports):
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    from websockets.exceptions import ConnectionClosed
    host, port = bridge.url.removeprefix('ws://').split(':')
    with socket.create_connection((host, int(port)), timeout=5) as raw:   # not even HTTP
        raw.sendall(b'\x16\x03\x01\x00\xffnot a websocket handshake\r\n\r\n')
    replies_or_closed = False
    with foxglove_client(bridge.url) as bad:
        bad.ws.send('{"op": "subscribe", "subscriptions": [')          # invalid JSON
        bad.ws.send(b'\x07\x00junk')                                     # unknown binary opcode
        bad.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': 'all of them'}))
        bad.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [{'id': 1, 'channelId': 99999}]}))
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and not replies_or_closed:
            try:
                bad._receive(deadline)
            except TimeoutError:
                break
            except ConnectionClosed:
                replies_or_closed = True       # dropped: as good as ignored
            replies_or_closed = replies_or_closed or any(
                m['op'] == 'status' and m['level'] == 2 for m in bad.texts)
        assert replies_or_closed, f'no error status and still connected: {bad.texts}'

        with foxglove_client(bridge.url) as good:
            good.subscribe(3, good.channel('/joint_states')['id'])
            _, payload = good.message(3)
    assert deserialize_message(payload, JointState) == expected_joint_state()
    assert bridge.node.poll() is None, logs(bridge)


@pytest.mark.ros
def test_a_port_in_use_stops_the_bridge_with_one_line(ros_env):
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = subprocess.run(
            ['ros2', 'run', 'lls_sim', 'foxglove_bridge', '--ros-args', '-p', f'port:={port}'],
            env=ros_env, capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=60)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 1, result.stderr
    assert len(lines) == 1, lines
    assert lines[0].startswith(f'foxglove_bridge: cannot serve ws://127.0.0.1:{port}: '), lines
    assert 'Address already in use' in lines[0]


# ------------------------------------------------------------------ the pure core

def test_channels_open_for_new_topics_and_close_for_gone_or_retyped_ones():
    published = {'/new': ['pkg/msg/A'], '/kept': ['pkg/msg/B'], '/retyped': ['pkg/msg/C2', 'pkg/msg/C'],
                 '/refused': ['pkg/msg/D'], '/no_type': []}
    served = {'/kept': 'pkg/msg/B', '/retyped': 'pkg/msg/C', '/gone': 'pkg/msg/E'}
    plan = plan_channels(published, served, refused={('/refused', 'pkg/msg/D')})
    assert plan.close == ('/gone', '/retyped')
    assert plan.open == (('/new', 'pkg/msg/A'), ('/retyped', 'pkg/msg/C2'))
    assert plan_channels({'/kept': ['pkg/msg/B']}, {'/kept': 'pkg/msg/B'}) == plan_channels({}, {})


def test_a_channel_is_wanted_while_any_client_is_subscribed():
    demand = Demand()
    assert demand.take() is None
    demand.subscribe(client_id=1, channel_id=5)
    demand.subscribe(client_id=2, channel_id=5)
    demand.subscribe(client_id=2, channel_id=6)
    change = demand.take()
    assert (change.wanted, change.joined) == ({5, 6}, {5, 6})
    assert demand.take() is None                   # nothing new
    demand.unsubscribe(client_id=1, channel_id=5)
    demand.unsubscribe(client_id=1, channel_id=6)  # never subscribed there: no change
    change = demand.take()
    assert (change.wanted, change.joined) == ({5, 6}, set())
    demand.unsubscribe(client_id=2, channel_id=5)
    demand.subscribe(client_id=3, channel_id=6)
    change = demand.take()
    assert (change.wanted, change.joined) == ({6}, {6})
    demand.forget(6)
    demand.unsubscribe(client_id=2, channel_id=6)
    assert demand.take() is None


def test_a_channel_carries_the_full_ros2msg_definition():
    description = describe_channel('/joint_states', 'sensor_msgs/JointState')
    assert (description.schema_name, description.schema_encoding, description.message_encoding) == (
        'sensor_msgs/msg/JointState', 'ros2msg', 'cdr')
    assert description.schema.count('\nMSG: ') == 2          # std_msgs/Header, builtin_interfaces/Time
    assert description.schema.index('MSG: std_msgs/Header') < description.schema.index(
        'MSG: builtin_interfaces/Time')


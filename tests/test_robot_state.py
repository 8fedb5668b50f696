"""The live /tf and /robot_description of the running graph (the robot_state node), through the CLI.

One lockstep run of scripts/run_stack.sh serves every check: the topics and their types in
``ros2 topic list -t``, the URDF that ``ros2 topic echo /robot_description`` prints (latched: it was
published long before the echo started), and a /tf message with the legs' frames, whose hips sit
where that URDF puts them and whose body has run forward on the odometry. The run is long in robot
time and stopped once the checks are done (a lockstep second takes a fraction of a wall second).
The transforms' kinematics are checked without ROS in ros2_ws/src/lls_sim/test/test_robot_description.py.
"""
import math
import re
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from ros_processes import wait_for_line

REPO = Path(__file__).resolve().parent.parent
RUN_STACK = str(REPO / 'scripts' / 'run_stack.sh')
JOINT_NAMES = ['left_hip', 'left_crank', 'right_hip', 'right_crank']     # README, /joint_states

pytestmark = pytest.mark.ros


def first_message(echo):
    """The first message ``ros2 topic echo`` printed, as YAML."""
    assert echo.returncode == 0, echo
    return yaml.safe_load(echo.stdout.split('\n---', 1)[0])


def xyz(text):
    return [float(x) for x in text.split()]


def test_the_running_graph_has_a_live_tf_and_the_robots_urdf(processes, ros_env, tmp_path):
    proc = processes.start('run_stack', [RUN_STACK, '--log-dir', str(tmp_path), '--duration', '3000'], ros_env)
    wait_for_line(tmp_path / 'supervisor.log', r'bridge armed', timeout=90, process=proc)

    def ros2(*args):
        return subprocess.run(['ros2', *args], env=ros_env, capture_output=True, text=True, timeout=60)

    listed = ros2('topic', 'list', '-t').stdout.splitlines()
    assert '/tf [tf2_msgs/msg/TFMessage]' in listed, listed
    assert '/robot_description [std_msgs/msg/String]' in listed, listed
    # Nothing takes /tf yet: the node does not take the bridge's 200 Hz /joint_states either.
    info = ros2('topic', 'info', '/joint_states', '-v').stdout
    assert 'Node name: robot_state' not in info, info

    urdf = ET.fromstring(first_message(ros2('topic', 'echo', '/robot_description', '--once', '--full-length'))['data'])
    assert urdf.tag == 'robot'
    joints = {j.get('name'): j for j in urdf.findall('joint')}
    assert set(JOINT_NAMES) <= set(joints)
    assert joints['left_hip'].find('parent').get('link') == 'base_link'

    tf = first_message(ros2('topic', 'echo', '/tf', '--once', '--filter', 'len(m.transforms) > 1'))
    frames = {t['child_frame_id']: t for t in tf['transforms']}
    assert len({(t['header']['stamp']['sec'], t['header']['stamp']['nanosec']) for t in tf['transforms']}) == 1
    base = frames['base_link']
    assert base['header']['frame_id'] == 'odom'
    assert base['transform']['translation']['x'] > 0.5, base     # the robot has run forward on its odometry
    for side in ('left', 'right'):
        for joint, child in (('hip', f'{side}_leg'), ('crank', f'{side}_crank_link')):
            t, urdf_joint = frames[child], joints[f'{side}_{joint}']
            assert t['header']['frame_id'] == urdf_joint.find('parent').get('link')
            translation = [t['transform']['translation'][k] for k in 'xyz']
            assert translation == pytest.approx(xyz(urdf_joint.find('origin').get('xyz')), abs=1e-8)
            q = t['transform']['rotation']                # a turn about the joint's axis (z, or -z)
            assert (q['x'], q['y']) == (0.0, 0.0) and math.hypot(q['z'], q['w']) == pytest.approx(1.0)
        assert {f'{side}_rod', f'{side}_slider', f'{side}_foot'} <= set(frames)
    assert proc.poll() is None, 'the run ended during the checks'
    processes.stop(proc)
    assert re.search(r'robot_description: the URDF of 11 links, 10 joints', (tmp_path / 'robot_state.log').read_text())


@pytest.mark.parametrize('args,needle', [
    (['-p', 'tf_rate:=0.0'], r"^robot_state: parameter 'tf_rate' = 0\.0 is out of range: allowed \[1, 1000\]$"),
    (['-p', 'odom_prediction:=-1.0'], r"'odom_prediction' = -1\.0 is out of range: allowed \[0, 5\]"),
    (['-p', 'robot:=/no/such/robot.yaml'], r"parameter 'robot' = '/no/such/robot\.yaml': .*No such file"),
])
def test_bad_parameters_stop_the_node_at_start(ros_env, args, needle):
    result = subprocess.run(['ros2', 'run', 'lls_sim', 'robot_state', '--ros-args', *args], env=ros_env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and re.search(needle, lines[0]), result.stderr

"""The bridge as a lifecycle node, driven with ``ros2 lifecycle`` (the real CLI's verbs and output) and ~/arm.

configure builds the backend, activate arms (refused without plans), deactivate disarms, cleanup closes; a
transition out of order is refused by name; the supervisor configures a bridge that waits unconfigured.
"""
import json
import subprocess
from pathlib import Path

import pytest

from ros_processes import node_log, wait_for_line

pytestmark = pytest.mark.ros


def ros2(env, *args):
    return subprocess.run(['ros2', *args], env=env, capture_output=True, text=True, timeout=60)


def test_the_bridges_lifecycle_by_hand(processes, ros_env):
    bridge = processes.start('bridge', ['ros2', 'run', 'lls_sim', 'bridge', '--ros-args', '-p',
                                        'configure_on_start:=false'], ros_env)
    for _ in range(20):                  # it logs nothing while unconfigured: wait until it is in the graph
        if '/bridge' in ros2(ros_env, 'node', 'list').stdout.split():
            break
    assert ros2(ros_env, 'lifecycle', 'nodes').stdout.splitlines() == ['/bridge']
    assert ros2(ros_env, 'lifecycle', 'get', '/bridge').stdout == 'unconfigured [1]\n'
    # Out of order: activate from unconfigured is refused by name, with the transitions there are.
    early = ros2(ros_env, 'lifecycle', 'set', '/bridge', 'activate')
    assert early.returncode == 1
    assert early.stderr.strip() == ('Unknown transition requested, available ones are:\n- configure [1]\n'
                                    '- shutdown [5]')
    configured = ros2(ros_env, 'lifecycle', 'set', '/bridge', 'configure')
    assert (configured.returncode, configured.stdout) == (0, 'Transitioning successful\n')
    wait_for_line(bridge.log_path, r'disarmed \(call ~/arm\)', 30, bridge)
    assert ros2(ros_env, 'lifecycle', 'get', 'bridge').stdout == 'inactive [2]\n'   # the '/' is added
    # Activate without plans: refused, the node stays inactive, the reason in its log.
    refused = ros2(ros_env, 'lifecycle', 'set', '/bridge', 'activate')
    assert (refused.returncode, refused.stderr) == (0, 'Transitioning failed\n')     # ros2lifecycle's exit 0
    wait_for_line(bridge.log_path, 'activate refused: not ready: no plans for both legs yet from '
                  'crank_controller, swing_controller', 10, bridge)
    assert ros2(ros_env, 'lifecycle', 'get', '/bridge').stdout == 'inactive [2]\n'
    listed = ros2(ros_env, 'lifecycle', 'list', '/bridge').stdout
    assert '- activate [3]\n\tStart: inactive\n\tGoal: activating\n' in listed
    cleaned = ros2(ros_env, 'lifecycle', 'set', '/bridge', '2')                    # by id: cleanup
    assert cleaned.stdout == 'Transitioning successful\n'
    assert ros2(ros_env, 'lifecycle', 'get', '/bridge').stdout == 'unconfigured [1]\n'


def test_the_supervisor_configures_and_arms_a_bridge_that_waits(processes, ros_env, tmp_path):
    """The orchestrator drives the transitions: the graph runs with the bridge started unconfigured."""
    run_stack = Path(__file__).resolve().parent.parent / 'scripts' / 'run_stack.sh'
    proc = processes.start('run_stack', [run_stack, '--log-dir', tmp_path, '--duration', '4',
                                         '--bridge-arg', 'configure_on_start:=false'], ros_env)
    assert proc.wait(timeout=300) == 0, processes.logs()['run_stack'][-2000:]
    assert 'configuring /bridge (ros2 lifecycle: configure)' in (tmp_path / 'supervisor.log').read_text()
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['strides'] >= 8, summary
    bridge_log = node_log(tmp_path, 'bridge')
    assert bridge_log.index('disarmed (call ~/arm)') < bridge_log.index('armed: the servo drives the motors')

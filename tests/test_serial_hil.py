"""The serial backend against the board emulator on a pty: bad inputs, faults, the whole graph.

Every process is started through the ``processes`` fixture (stopped at
teardown). The emulator runs with SCHED_FIFO priority where allowed (it
stands in for a board with its own processor). Timing checks are made with
the test's own wall clock against the processes' log timestamps; speeds and
strides of the HIL run come from the emulator's ground-truth log, not from
the graph.
"""
import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lls_sim.board.emulator import TruthLog
from lls_sim.realtime_priority import chrt_prefix   # chrt_prefix(): the host side at HOST_PRIORITY
from ros_processes import read_text, wait_for_line

REPO = Path(__file__).resolve().parent.parent
EMULATOR = REPO / 'scripts' / 'board_emulator.py'
RUN_STACK = REPO / 'scripts' / 'run_stack.sh'
PROBE = REPO / 'tests' / 'board_host_probe.py'
WATCHDOG = 0.2     # the board's host watchdog [s of board time] (SessionParams.watchdog)
ROS_STAMP = re.compile(r'^\[(\w+)\] \[(\d+\.\d+)\] \[bridge\]: (.*)$', re.MULTILINE)

pytestmark = pytest.mark.ros


def start_emulator(processes, env, tmp_path, *args, name='emulator'):
    link = tmp_path / 'board'
    proc = processes.start(name, [sys.executable, EMULATOR, '--link', link, *args], env)
    wait_for_line(proc.log_path, 'serving on', 30, proc)
    return proc, link


def start_bridge(processes, env, port, name='bridge'):
    argv = [*chrt_prefix(), 'ros2', 'run', 'lls_sim', 'bridge', '--ros-args', '-p', 'backend:=serial',
            '-p', 'stepping:=realtime', '-p', f'port:={port}']
    return processes.start(name, argv, env)


def bridge_lines(proc, needle):
    """(level, wall time, text) of the bridge's log lines containing ``needle``."""
    return [(lvl, float(t), text) for lvl, t, text in ROS_STAMP.findall(read_text(proc.log_path))
            if needle in text]


def last_diagnostics(out_dir):
    rows = [json.loads(line) for line in read_text(out_dir / 'diagnostics.jsonl').splitlines() if line]
    return rows[-1] if rows else {}


def wait_diagnostics(out_dir, predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        d = last_diagnostics(out_dir)
        if d and predicate(d):
            return d
        time.sleep(0.1)
    raise AssertionError(f'/diagnostics never showed {what} within {timeout} s; last: {last_diagnostics(out_dir)}')


def request_arm(out_dir):
    (out_dir / 'arm.request').touch()


def armed_rig(processes, ros_env, tmp_path, *emulator_args):
    """Emulator + bridge + probe, armed; returns (emulator, link, bridge, out_dir)."""
    emulator, link = start_emulator(processes, ros_env, tmp_path, *emulator_args)
    bridge = start_bridge(processes, ros_env, link)
    out = tmp_path / 'probe'
    out.mkdir()
    processes.start('probe', [*chrt_prefix(), sys.executable, PROBE, out], ros_env)
    wait_for_line(bridge.log_path, 'disarmed \\(call ~/arm\\)', 30, bridge)
    deadline = time.monotonic() + 30
    while 'ARMED at' not in read_text(emulator.log_path):
        assert time.monotonic() < deadline, f'never armed; arm answers: {read_text(out / "arm.jsonl")}'
        if not (out / 'arm.request').exists():
            request_arm(out)
        time.sleep(0.3)
    return emulator, link, bridge, out


def received_counts(log_text):
    """The emulator's 'received ...' summary as {type: count}."""
    match = re.search(r'board emulator: received (.*)$', log_text, re.MULTILINE)
    assert match, f'no received summary in the emulator log:\n{log_text[-2000:]}'
    if match.group(1) == 'nothing':
        return {}
    return {k: int(v) for k, v in (item.rsplit(' ', 1) for item in match.group(1).split(', '))}


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize('case, emulator_args, needle', [
    ('missing', None, r'serial port \S+ does not exist'),
    ('garbage', ('--garbage',), r'answers but is not the board .*garbage'),
    ('version', ('--protocol-version', '1'), r'speaks protocol version 1, expected 4'),
])
def test_bad_port_gives_a_one_line_error_and_drives_nothing(processes, ros_env, tmp_path, case,
                                                            emulator_args, needle):
    emulator = None
    port = tmp_path / 'no_such_port'
    if emulator_args is not None:
        emulator, port = start_emulator(processes, ros_env, tmp_path, *emulator_args)
    bridge = start_bridge(processes, ros_env, port)
    assert bridge.wait(timeout=60) == 1
    errors = [ln for ln in read_text(bridge.log_path).splitlines() if ln.startswith('bridge:')]
    assert len(errors) == 1 and re.search(needle, errors[0]), read_text(bridge.log_path)
    if emulator is not None:
        processes.stop(emulator)
        text = read_text(emulator.log_path)
        assert 'ARMED at' not in text
        assert not {'Arm', 'StancePlanMsg', 'SwingPlanMsg', 'Impedance', 'Current'} & set(received_counts(text))


def test_run_stack_with_a_missing_port_exits_1_naming_the_bridge(ros_env, tmp_path):
    result = subprocess.run([str(RUN_STACK), '--backend', 'serial', '--port', str(tmp_path / 'ttyNONE'),
                             '--duration', '5', '--log-dir', str(tmp_path / 'logs')], env=ros_env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert "node 'bridge' died" in result.stderr and 'does not exist' in result.stderr


# --------------------------------------------------------------------------- faults
#: When the scheduled faults strike [board seconds from the emulator's start]: after the rig is armed.
FAULT_AT = 4.0


def test_one_percent_corruption_both_ways_keeps_running_and_is_counted(processes, ros_env, tmp_path):
    """1 % of the bytes damaged in each direction: about half the frames each way are lost, and the
    board's host watchdog must still never trip (heartbeats every 20 ms, 0.2 s watchdog)."""
    emulator, _, bridge, out = armed_rig(processes, ros_env, tmp_path, '--corrupt', '0.01', '--corrupt-rx', '0.01')
    time.sleep(10.0)
    d = wait_diagnostics(out, lambda d: float(d.get('wall', 0)) > time.time() - 1.5, 5, 'a fresh status')
    assert d['state'] == 'armed' and d['link'] == 'up', d
    host_bad = int(d['bad_crc']) + int(d['bad_cobs']) + int(d['bad_short']) + int(d['bad_length'])
    assert host_bad > 100, d                                # counted on /diagnostics, both sides
    assert int(d['board_rx_bad_frames']) > 50, d
    assert not bridge_lines(bridge, 'safe stop')
    processes.stop(emulator)
    assert 'DISARMED at' not in read_text(emulator.log_path).split('stopped after')[0]


def emulator_walls(proc, event):
    """Wall times of the emulator's '<event> at t=... (wall W' lines (ARMED, DISARMED, disconnected, ...)."""
    return [float(w) for w in re.findall(rf'^board emulator: {event} at t=\S+ s \(wall (\d+\.\d+)',
                                         read_text(proc.log_path), re.MULTILINE)]


def rearm_only_on_request(processes, emulator, out):
    """Still in safe stop a second later; armed again (a second ARMED) only after ~/arm is called."""
    time.sleep(1.0)
    assert last_diagnostics(out)['state'] == 'safe_stop'
    assert len(emulator_walls(emulator, 'ARMED')) == 1, read_text(emulator.log_path)
    requested_at = time.time()
    request_arm(out)
    wait_diagnostics(out, lambda d: d['state'] == 'armed' and d.get('board_armed') == 'True'
                     and float(d['wall']) > requested_at, 10, 'the bridge and the board armed again')
    processes.stop(emulator)
    armed = emulator_walls(emulator, 'ARMED')
    assert len(armed) == 2 and armed[1] > requested_at, armed
    return read_text(emulator.log_path)


def test_emulator_killed_is_a_safe_stop_back_after_restart_rearm_only_on_request(processes, ros_env, tmp_path):
    emulator, link, bridge, out = armed_rig(processes, ros_env, tmp_path)
    time.sleep(0.5)
    assert not bridge_lines(bridge, 'safe stop')
    killed_at = time.time()
    emulator.send_signal(signal.SIGKILL)
    emulator.wait()
    wait_for_line(bridge.log_path, 'link to the board lost', 10, bridge)
    (_, t_stop, _), = bridge_lines(bridge, 'link to the board lost')
    assert t_stop > killed_at
    wait_diagnostics(out, lambda d: d['link'] in ('down', 'disconnected') and d['state'] == 'safe_stop',
                     10, 'link down and a safe stop')
    # A new board on the same port: the link comes back, the board stays disarmed.
    emulator2, _ = start_emulator(processes, ros_env, tmp_path, name='emulator2')
    wait_diagnostics(out, lambda d: d['link'] == 'up' and int(d['reconnects']) >= 1, 15, 'the link back up')
    time.sleep(1.0)
    assert 'ARMED at' not in read_text(emulator2.log_path)
    assert last_diagnostics(out)['state'] == 'safe_stop'
    requested_at = time.time()
    request_arm(out)
    wait_for_line(emulator2.log_path, 'ARMED at', 10, emulator2)
    processes.stop(emulator2)
    text = read_text(emulator2.log_path)
    armed_wall = float(re.search(r'ARMED at t=\S+ s \(wall (\d+\.\d+)', text).group(1))
    assert armed_wall > requested_at
    counts = received_counts(text)
    assert counts.get('Arm', 0) == 1 and counts.get('Config', 0) >= 1
    assert counts.get('StancePlanMsg', 0) >= 2 and counts.get('SwingPlanMsg', 0) >= 2, counts


def test_unplugged_for_half_a_second_is_a_safe_stop_back_up_rearm_only_on_request(processes, ros_env, tmp_path):
    emulator, _, bridge, out = armed_rig(processes, ros_env, tmp_path, '--disconnect-at', str(FAULT_AT),
                                         '--disconnect-for', '0.5')
    assert not emulator_walls(emulator, 'disconnected'), 'the rig armed after the scheduled unplug'
    unplugged = float(wait_for_line(emulator.log_path, r'disconnected at t=\S+ s \(wall (\d+\.\d+)\)',
                                    FAULT_AT + 20, emulator).group(1))
    wait_for_line(bridge.log_path, 'link to the board lost', 10, bridge)
    (_, t_stop, _), = bridge_lines(bridge, 'link to the board lost')
    assert t_stop > unplugged
    replugged = float(wait_for_line(emulator.log_path, r'reconnected at t=\S+ s \(wall (\d+\.\d+)\)',
                                    10, emulator).group(1))
    d = wait_diagnostics(out, lambda d: d['link'] == 'up' and int(d['reconnects']) >= 1
                         and float(d['wall']) > replugged, 15, 'the link back up')
    assert d['state'] == 'safe_stop' and d['board_armed'] == 'False', d
    text = rearm_only_on_request(processes, emulator, out)
    assert 'WATCHDOG' in re.search(r'DISARMED at .*faults (\S+);', text).group(1)   # its own watchdog


def test_board_reset_disarms_it_the_bridge_stops_driving_and_rearms_only_on_request(processes, ros_env, tmp_path):
    emulator, _, bridge, out = armed_rig(processes, ros_env, tmp_path, '--reset-at', str(FAULT_AT))
    assert 'board reset' not in read_text(emulator.log_path), 'the rig armed after the scheduled reset'
    reset_at = float(wait_for_line(emulator.log_path, r'board reset at t=\S+ s \(wall (\d+\.\d+)\)',
                                   FAULT_AT + 20, emulator).group(1))
    d = wait_diagnostics(out, lambda d: d['state'] == 'safe_stop' and d.get('board_boot_count') == '2', 10,
                         'a safe stop after the board reset')
    assert d['link'] == 'up' and d['board_armed'] == 'False' and 'RESET' in d['board_faults'], d
    (_, t_stop, text), = bridge_lines(bridge, 'safe stop')
    assert 'reset' in text or 'RESET' in text, text
    assert t_stop > reset_at
    log = rearm_only_on_request(processes, emulator, out)
    assert received_counts(log).get('Config', 0) >= 2      # configured again after the reboot


def test_host_killed_the_board_disarms_within_its_watchdog_time(processes, ros_env, tmp_path):
    """kill -9 of the bridge: no more heartbeats; the board disarms one watchdog time (board clock)
    after the last one, in the first period past it."""
    emulator, _, bridge, _ = armed_rig(processes, ros_env, tmp_path)
    time.sleep(1.0)
    bridge.send_signal(signal.SIGKILL)
    line = wait_for_line(emulator.log_path, r'DISARMED at t=(\S+) s \(wall (\S+); faults (\S+); '
                                            r'last heartbeat at t=(\S+) s\)', 10, emulator)
    t_off, faults, t_last = float(line.group(1)), line.group(3), float(line.group(4))
    assert 'WATCHDOG' in faults
    assert WATCHDOG - 0.0011 <= t_off - t_last <= WATCHDOG + 0.0011


# --------------------------------------------------------------------------- the whole graph
HIL_ROBOT_TIME = 22.5      # run_stack --duration: robot time (the board's clock), ~64 strides


def test_whole_graph_on_the_emulator_at_full_speed_runs_60_strides_at_the_gait_of_the_sim(
        processes, ros_env, tmp_path):
    """The README's hardware swap, one process per node, normal priority, emulator at time scale 1.0:
    the gait of the MuJoCo closed loop without ROS (the same servo and gait controller), within 3 %.
    The board's clock reads 1000 s at start and runs 100 ppm fast (issue 30's bar): the host's estimate
    maps the board's instants to the host's clock within 2 ms of the emulator's own record (its drift
    is printed: the emulator's own clock pauses under load count in it; test_board_clock holds the drift)."""
    truth = tmp_path / 'truth.csv'
    clock_log = tmp_path / 'clock.csv'
    emulator, link = start_emulator(processes, ros_env, tmp_path, '--truth-log', truth, '--clock-offset', '1000',
                                    '--clock-drift', '100', '--clock-log', clock_log)
    logs = tmp_path / 'stack'
    stack = processes.start('run_stack', [RUN_STACK, '--backend', 'serial', '--port', link,
                                          '--duration', str(HIL_ROBOT_TIME), '--log-dir', logs,
                                          '--rt-priority', 'off'], ros_env)
    rc = stack.wait(timeout=HIL_ROBOT_TIME + 120)
    processes.stop(emulator)
    strides, speed, _ = TruthLog.gait(truth)
    summary = json.loads((logs / 'summary.json').read_text())
    bridge = summary['bridge']
    from lls_sim.mujoco_model.metrics import steady_gait
    from lls_sim.mujoco_model.runner import RunConfig, run
    reference = steady_gait(run(RunConfig(speed=1.0, duration=HIL_ROBOT_TIME)), n_steps=40).mean_speed
    print(f'\nHIL graph at full speed: {strides} strides, mean speed {speed:.3f} m/s (truth log) against '
          f'{reference:.3f} m/s without ROS; plans late {summary["plans_late"]}, bad frames {bridge["bad_frames"]}')
    assert rc == 0, f'run_stack exit {rc}: {strides} strides, {speed:.3f} m/s; {read_text(stack.log_path)[-1500:]}'
    assert bridge['link'] == 'up' and bridge['state'] == 'armed', bridge
    assert strides >= 60, f'{strides} strides'
    assert abs(speed / reference - 1.0) <= 0.03, f'mean speed {speed:.3f} m/s, without ROS {reference:.3f}'
    # The board clock's estimate in the last /diagnostics, against the emulator's record of when (host
    # monotonic clock) each board instant was due, over the 5 s of board time before that message.
    offset, drift = float(bridge['clock_offset_s']), float(bridge['clock_drift'])
    ref, wire = float(bridge['clock_board_ref_s']), float(bridge['clock_link_latency_ms']) * 1e-3
    rows = [tuple(map(float, line.split(','))) for line in read_text(clock_log).splitlines()]
    end = float(bridge['board_time'])
    # The emulator's board clock pauses when the emulator is descheduled (a board never is): its record
    # jumps by the pause. A pause under the estimate's 5 ms jump is taken for a late host (the line holds,
    # as it must for a busy host), so the stamps after it are early by it: allowed on top of the 2 ms.
    last = [(b, h) for b, h in rows if end - 5.0 <= b <= end]
    steps = [(b1 - b0, (h1 - h0) - (b1 - b0)) for (b0, h0), (b1, h1) in zip(rows, rows[1:])
             if end - 30.0 <= b0 and b1 <= end]
    # a pause: a 0.1 s step of the board clock that took longer on the host's (not the step out of the
    # hold before the first ARM, where the clock stood still for part of the step)
    pauses = [excess for step, excess in steps if step >= 0.0999 and excess > 0.0002]
    errors = [b + offset + drift * (b - ref) - wire - h for b, h in last]
    print(f'board clock (1000 s ahead, 100 ppm fast): estimated {bridge["clock_board_fast_ppm"]} ppm fast; '
          f'its instants on the host clock off by {1e3 * min(errors):+.3f} to {1e3 * max(errors):+.3f} ms '
          f'over the last 5 s ({len(last)} points; the emulator\'s clock paused {1e3 * sum(pauses):.3f} ms in 30 s)')
    assert len(last) >= 40 and max(abs(e) for e in errors) <= 0.002 + sum(pauses), (min(errors), max(errors), pauses)

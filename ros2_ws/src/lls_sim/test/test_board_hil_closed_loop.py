"""Hardware in the loop without ROS, in real time: the host's gait controller over the serial link (v2).

The emulator (its own process: MuJoCo robot, the v2 firmware with the leg
servo at 1 kHz) runs on a pty at time scale 1.0; the host loop
(lls_sim.bridge.host_loop: GaitController, plans at stride rate, heartbeats
every 20 ms) runs here. The gait no longer depends on the host's timing, so
this runs at full speed. Strides and speed come from the emulator's
ground-truth log and are compared with the command and with the MuJoCo
closed loop run directly (the same servo, no board, no link). The run
length is in the board's clock (the emulator pauses its clock when it is
descheduled on a busy machine), so nothing here asserts a wall-clock time.
"""
import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lls_sim.board.emulator import TruthLog
from lls_sim.realtime_priority import chrt_prefix
from lls_sim.mujoco_model.robot_sim import RobotSim
from lls_sim.mujoco_model.sim_loop import SimLoop
from lls_control.gait_table import GaitTable

# The host loop and the board emulator in real time over a pty: scripts/test.sh runs these alone.
pytestmark = pytest.mark.wall_clock

REPO = Path(__file__).resolve().parents[4]
EMULATOR = REPO / 'scripts' / 'board_emulator.py'
TIME_SCALE = 1.0
BOARD_SECONDS = 22.5       # of robot time: ~64 strides (>= 60 in 20 s after the first strides)
#: of board time, each fault case's host loop
FAULT_BOARD_SECONDS = 4.0
WALL_LIMIT = 60.0          # the host stops here whatever the board clock says (a stuck emulator)


def direct_speed(seconds):
    """Mean speed of the MuJoCo closed loop (no board) over the same robot time, after 2 strides."""
    sim = RobotSim()
    loop = SimLoop(sim, GaitTable.default().lookup(1.0))
    x0 = None
    for k in range(int(seconds * 1000)):
        loop.tick()
        if k == 700:
            x0, t0 = sim.ground_truth().position.copy(), sim.time
    g = sim.ground_truth()
    return float(np.linalg.norm(g.position - x0) / (sim.time - t0))


@pytest.fixture
def emulator(tmp_path):
    truth = tmp_path / 'truth.csv'
    link, proc = start_emulator(tmp_path, '--truth-log', str(truth), '--time-scale', str(TIME_SCALE))
    yield link, truth, proc
    stop(proc)


def test_host_loop_over_the_pty_in_real_time_runs_60_strides_at_the_commanded_speed(emulator, tmp_path):
    link, truth, proc = emulator
    host = subprocess.run([*chrt_prefix(), sys.executable, '-m', 'lls_sim.bridge.host_loop', str(link),
                           '--duration', str(WALL_LIMIT), '--board-duration', str(BOARD_SECONDS)],
                          capture_output=True, text=True, timeout=WALL_LIMIT + 60)
    assert host.returncode == 0, host.stdout + host.stderr
    diag = json.loads(host.stdout.splitlines()[-1])
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=10)
    strides, speed, robot_time = TruthLog.gait(truth)
    print(f'\nHIL host loop at time scale {TIME_SCALE}: {strides} strides in {robot_time:.1f} s of robot time at '
          f'{speed:.3f} m/s (truth log); {diag["events"]} events, {diag["plans"]} plans, board plans late '
          f'{diag["board_plans_late"]}, {diag["plans_resent"]} re-sent')
    assert diag['refusals'] == [] and diag['fault'] == '', diag
    assert strides >= 60, f'{strides} strides in {robot_time:.1f} s at {speed:.3f} m/s; host: {diag}'
    assert math.isclose(speed, 1.0, rel_tol=0.10), f'mean speed {speed:.3f} m/s'
    assert math.isclose(speed, direct_speed(robot_time), rel_tol=0.03)
    assert int(diag['frames_dropped']) + int(diag['bad_frames']) <= 0.001 * int(diag['frames_rx']), diag


def start_emulator(tmp_path, *args):
    link = tmp_path / 'board'
    proc = subprocess.Popen([sys.executable, str(EMULATOR), '--link', str(link), *args],
                            stdout=open(tmp_path / 'emulator.log', 'wb'), stderr=subprocess.STDOUT,
                            start_new_session=True)
    deadline = time.monotonic() + 30
    while not link.exists():
        assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / 'emulator.log').read_text()
        time.sleep(0.05)
    return link, proc


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def host_loop(link, board_seconds):
    out = subprocess.run([*chrt_prefix(), sys.executable, '-m', 'lls_sim.bridge.host_loop', str(link), '--duration', '40',
                          '--board-duration', str(board_seconds)], capture_output=True, text=True, timeout=120)
    return out.returncode, out.stdout.splitlines()[-1] if out.stdout else out.stderr


@pytest.mark.parametrize('case', ['corrupt', 'reset', 'unplug', 'version'])
def test_emulator_faults_against_the_host_loop(tmp_path, case):
    args = {'corrupt': ['--corrupt', '0.01', '--corrupt-rx', '0.01'], 'reset': ['--reset-at', '2'],
            'unplug': ['--disconnect-at', '2', '--disconnect-for', '1'], 'version': ['--protocol-version', '1']}[case]
    link, proc = start_emulator(tmp_path, *args)
    try:
        rc, line = host_loop(link, FAULT_BOARD_SECONDS)
    finally:
        stop(proc)
    if case == 'version':
        assert (rc, line) == (1, f'host_loop: the board on {link} speaks protocol version 1, expected 4')
        return
    diag = json.loads(line)
    if case == 'corrupt':
        # 1 % of the bytes damaged both ways: frames lost and counted on both ends, the gait goes on.
        why = {k: diag.get(k) for k in ('fault', 'armed', 'link_up', 'board_seconds', 'events', 'bad_frames',
                                          'board_rx_bad_frames', 'refusals')}
        assert rc == 0 and diag['fault'] == '' and diag['armed'] is True, why   # the keys that say why first
        assert int(diag['bad_frames']) > 0 and int(diag['board_rx_bad_frames']) > 0
        # The gait goes on: its contact events keep coming (4 per stride of two steps). Here 39-43 of the
        # 50 of 4 s arrive (the first stance's, and the ones whose frame and repeats were all lost, miss),
        # so at least 60 % of them; a stalled gait gives a handful.
        gait_events = 4 * FAULT_BOARD_SECONDS / (2 * GaitTable.default().lookup(1.0).step_period)
        assert diag['events'] >= 0.6 * gait_events and int(diag['event_repeats']) > 0, (diag['events'], gait_events)
    elif case == 'reset':
        assert rc == 1 and diag['fault'].startswith('the board reset'), diag
    else:
        assert rc == 1 and 'vanished' in diag['fault'], diag

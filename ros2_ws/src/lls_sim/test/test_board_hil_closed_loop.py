"""Hardware in the loop without ROS: the controllers over the serial link against the emulator, in real time.

The emulator (its own process, MuJoCo robot, 1 kHz board loop) runs on a pty;
the standalone closed loop's controllers run here through SerialBackend
(lls_sim.board.host_loop). Strides and speed come from the emulator's
ground-truth log and are compared with the command and with the MuJoCo
closed loop run directly (no board, no link).
"""
import csv
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lls_sim.board.host_loop import run_closed_loop
from lls_sim.bridge.serial_backend import SerialBackend
from lls_sim.mujoco_model.robot_sim import RobotSim
from lls_sim.mujoco_model.runner import ClosedLoop
from lls_control.gait_table import GaitTable

REPO = Path(__file__).resolve().parents[4]
EMULATOR = REPO / 'scripts' / 'board_emulator.py'
DURATION = 24.0


def truth_gait(path):
    rows = [r for r in csv.DictReader(open(path)) if r['armed'] == '1']
    t = np.array([float(r['sim_time']) for r in rows])
    xy = np.array([[float(r['x']), float(r['y'])] for r in rows])
    stance = [r['stance'] for r in rows]
    changes = [i for i in range(1, len(stance)) if stance[i] != stance[i - 1]]
    i0, i1 = changes[4], changes[-1]
    return len(changes) // 2, float(np.hypot(*(xy[i1] - xy[i0])) / (t[i1] - t[i0])), t[-1] - t[0]


def direct_speed(seconds):
    """Mean speed of the MuJoCo closed loop (no board) over the same robot time, after 2 strides."""
    sim = RobotSim()
    loop = ClosedLoop(sim, GaitTable.default().lookup(1.0))
    x0 = None
    for k in range(int(seconds * 1000)):
        loop.tick()
        if k == 700:
            x0, t0 = sim.ground_truth().position.copy(), sim.time
    g = sim.ground_truth()
    return float(np.linalg.norm(g.position - x0) / (sim.time - t0))


@pytest.fixture
def emulator(tmp_path):
    link, truth = tmp_path / 'board', tmp_path / 'truth.csv'
    proc = subprocess.Popen([sys.executable, str(EMULATOR), '--link', str(link), '--truth-log', str(truth)],
                            stdout=open(tmp_path / 'emulator.log', 'wb'), stderr=subprocess.STDOUT,
                            start_new_session=True)
    deadline = time.monotonic() + 30
    while not link.exists():
        assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / 'emulator.log').read_text()
        time.sleep(0.05)
    yield link, truth, proc
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture
def realtime_priority():
    """SCHED_FIFO 10 for this process while the 1 kHz host loop runs (as a robot's control computer)."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
    except (PermissionError, OSError):
        pass
    yield
    os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def test_controllers_over_the_pty_run_60_strides_at_the_commanded_speed(emulator, realtime_priority):
    link, truth, proc = emulator
    backend = SerialBackend(str(link))
    try:
        run_closed_loop(backend, speed=1.0, duration=DURATION)
        assert backend.armed and backend.link_up, backend.board_fault
        diag = backend.diagnostics()
    finally:
        backend.close()
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=10)
    strides, speed, robot_time = truth_gait(truth)
    assert strides >= 60, f'{strides} strides in {robot_time:.1f} s'
    assert math.isclose(speed, 1.0, rel_tol=0.10), f'mean speed {speed:.3f} m/s'
    assert math.isclose(speed, direct_speed(robot_time), rel_tol=0.03)
    assert int(diag['frames_dropped']) + int(diag['bad_frames']) <= 0.001 * int(diag['frames_rx']), diag

"""Hardware in the loop without ROS: the controllers over the serial link against the emulator.

The emulator (its own process, MuJoCo robot, 1 kHz board loop) runs on a pty;
the standalone closed loop's controllers run here through SerialBackend
(lls_sim.board.host_loop). Strides and speed come from the emulator's
ground-truth log and are compared with the command and with the MuJoCo
closed loop run directly (no board, no link).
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
from lls_sim.board.emulator_cli import chrt_prefix
from lls_sim.mujoco_model.robot_sim import RobotSim
from lls_sim.mujoco_model.runner import ClosedLoop
from lls_control.gait_table import GaitTable

REPO = Path(__file__).resolve().parents[4]
EMULATOR = REPO / 'scripts' / 'board_emulator.py'
#: Board seconds per wall second. Real time passes on a quiet machine (the benchmark runs at 1.0);
#: half speed keeps the 20 ms board watchdog clear of scheduling stalls on the shared 2-core host.
TIME_SCALE = 0.5
DURATION = 46.0            # wall seconds: 23 s of robot time, ~65 strides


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
    proc = subprocess.Popen([sys.executable, str(EMULATOR), '--link', str(link), '--truth-log', str(truth),
                             '--time-scale', str(TIME_SCALE)],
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


def test_controllers_over_the_pty_run_60_strides_at_the_commanded_speed(emulator):
    link, truth, proc = emulator
    # 0.2 s of board silence (0.4 s of wall time) before the link is down, not 50 ms: this VM now and
    # then stalls every process, the emulator at FIFO 20 included, for 100-350 ms.
    host = subprocess.run([*chrt_prefix(), sys.executable, '-m', 'lls_sim.board.host_loop', str(link),
                           '--duration', str(DURATION), '--link-timeout', '0.2'],
                          capture_output=True, text=True, timeout=DURATION + 60)
    assert host.returncode == 0, host.stdout + host.stderr
    diag = json.loads(host.stdout.splitlines()[-1])
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=10)
    strides, speed, robot_time = TruthLog.gait(truth)
    print(f'\nHIL closed loop at time scale {TIME_SCALE}: {strides} strides in {robot_time:.1f} s at '
          f'{speed:.3f} m/s (truth log); round trip p50 / p99 {diag["rtt_ms"][0]:.2f} / {diag["rtt_ms"][1]:.2f} ms, '
          f'{diag["periods_skipped"]} board periods skipped by a late host')
    assert strides >= 60, f'{strides} strides in {robot_time:.1f} s at {speed:.3f} m/s; host: {diag}'
    assert math.isclose(speed, 1.0, rel_tol=0.10), f'mean speed {speed:.3f} m/s'
    assert math.isclose(speed, direct_speed(robot_time), rel_tol=0.03)
    assert int(diag['frames_dropped']) + int(diag['bad_frames']) <= 0.001 * int(diag['frames_rx']), diag

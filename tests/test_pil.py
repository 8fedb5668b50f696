"""Processor in the loop: the board's binary under QEMU (lls_mps2_an500_pil.elf) as the board of the graph.

* the plant link, on each channel: every SENSOR frame is one board period answered by one ACTUATOR frame
  (its seq echoed), a damaged frame is refused and counted, the board's clock is the frames' (its STATE
  frames carry the frame's clock and counts), and the host link on UART0 answers HELLO, also when more
  bytes come between two ticks than the UART's ring holds;
* the plain firmware (lls_mps2_an500.elf, SysTick ticks) is a board on its UART0 too;
* the whole graph (``run_stack.sh --backend serial``) runs the gait on the PIL board: strides, and the
  speed of the MuJoCo closed loop without ROS within 3 %.

QEMU or the firmware missing is a failure (naming the fix), not a skip: this is the board's own test.
"""
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path

import pytest

from lls_sim.board.emulator import TruthLog
from lls_board.framing import FrameDecoder, encode_frame
from lls_sim.board.pil import CHANNELS, QemuBoard, decode_actuator, default_elf, encode_sensor
from lls_board.protocol import BoardInfo, Hello, State
from lls_sim.board.pty_port import open_host_end, read_available
from ros_processes import read_text, wait_for_line

REPO = Path(__file__).resolve().parent.parent
PIL = REPO / 'scripts' / 'board_pil.py'
RUN_STACK = REPO / 'scripts' / 'run_stack.sh'
PLAIN_ELF = default_elf().with_name('lls_mps2_an500.elf')
#: The graph run: robot time [s] and the time scale. Full speed holds on this 2-core machine
#: (benchmarks/bench_pil.py); the test runs at half speed to keep its margin while other work shares it.
PIL_ROBOT_TIME = 9.0
PIL_TIME_SCALE = 0.5


@pytest.fixture(scope='module', autouse=True)
def qemu_and_firmware():
    if shutil.which('qemu-system-arm') is None:
        pytest.fail('qemu-system-arm not found: apt-get install -y qemu-system-arm '
                    '(docs/firmware.md), then scripts/build_firmware.sh', pytrace=False)
    for elf in (default_elf(), PLAIN_ELF):
        if not elf.exists():
            pytest.fail(f'{elf} not found: run scripts/build_firmware.sh (needs gcc-arm-none-eabi)', pytrace=False)


def meet(board) -> int:
    """Send frames until the board answers (QEMU takes a moment to start); drop the late answers.
    Returns the next free seq."""
    seq = 1000
    deadline = time.monotonic() + 30
    while True:
        seq += 1
        board.send(encode_sensor(seq, 0, [0, 0, 0, 0], False, False, None))
        if board.receive(0.05) is not None:
            break
        assert time.monotonic() < deadline, board.qemu_output()
    while board.receive(0.3) is not None:
        pass
    return seq + 1


def period(board, seq, clock, counts=(0, 0, 0, 0)):
    board.send(encode_sensor(seq, clock, list(counts), True, False, 0.25))
    chunk = board.receive(2.0)
    assert chunk is not None, f'no ACTUATOR frame for seq {seq}: {board.qemu_output()[-500:]}'
    reply = decode_actuator(chunk)
    assert reply is not None, chunk
    return reply


@pytest.mark.parametrize('channel', CHANNELS)
def test_each_sensor_frame_is_one_period_answered_by_its_actuator_frame(channel):
    board = QemuBoard(channel=channel)
    board.start()
    try:
        seq = meet(board)
        host = open_host_end(board.pty_path)
        read_available(host)                                            # BOARD_INFO of the boot, early STATEs
        counts = (123, -4567, 89, 1 << 20)
        replies = [period(board, seq + k, 500 + k, counts) for k in range(20)]
        assert [r.seq for r in replies] == [seq + k for k in range(20)]
        assert not any(r.enabled for r in replies) and all(r.current == (0.0,) * 4 for r in replies)
        bad_before = replies[-1].bad_frames
        # A damaged frame (one byte changed: the CRC fails) is no period: no answer, counted.
        frame = bytearray(encode_sensor(seq + 20, 520, list(counts), True, False, 0.25))
        frame[10] ^= 0x01 if frame[10] != 0x01 else 0x03
        board.send(bytes(frame))
        assert board.receive(0.3) is None
        assert period(board, seq + 21, 521, counts).bad_frames == bad_before + 1
        # The board's time is the frames' clock: the STATEs of those periods carry it, and the counts.
        decoder = FrameDecoder()
        states = [p.message for p in decoder.feed(read_available(host)) if isinstance(p.message, State)]
        assert states, 'no STATE on UART0'
        assert {s.board_time_us for s in states} <= {1000 * (500 + k) for k in range(22)}
        assert all(tuple(s.counts) == counts for s in states)
        # HELLO on UART0 -> BOARD_INFO, the host's bytes taken at a period (QEMU passes a UART byte in
        # tens of us: the frame needs a few 1 ms periods).
        os.write(host, encode_frame(Hello(7), 1))
        infos, k = [], 0
        while not infos and k < 50:
            time.sleep(0.001)
            period(board, seq + 22 + k, 522 + k, counts)
            k += 1
            infos = [p.message for p in decoder.feed(read_available(host)) if isinstance(p.message, BoardInfo)]
        assert len(infos) == 1 and infos[0].boot_count == 1, infos
        seq, clock = seq + 22 + k, 522 + k
        # More host bytes between two ticks than UART0's 256-byte ring: held back, none lost.
        hellos = b''.join(encode_frame(Hello(k), 10 + k) for k in range(60))
        assert len(hellos) > 600
        os.write(host, hellos)
        out = b''
        for k in range(60):
            time.sleep(0.02)                                        # a slow tick: 20 ms
            period(board, seq + k, clock + k, counts)
            out += read_available(host)
        infos = [p.message for p in decoder.feed(out) if isinstance(p.message, BoardInfo)]
        assert len(infos) == 60, f'{len(infos)} BOARD_INFOs for 60 HELLOs'
        os.close(host)
    finally:
        board.stop()
    assert board.proc.poll() is not None


def test_the_plain_firmware_is_a_board_on_its_uart0():
    """lls_mps2_an500.elf: SysTick ticks, sensors stubbed; the host link answers HELLO all the same."""
    board = QemuBoard(elf=PLAIN_ELF, channel='uart1-pty')       # UART1 unused by this build
    board.start()
    try:
        host = open_host_end(board.pty_path)
        decoder = FrameDecoder()
        deadline = time.monotonic() + 20
        infos = []
        while not infos and time.monotonic() < deadline:
            os.write(host, encode_frame(Hello(1), 1))
            time.sleep(0.2)
            infos = [p.message for p in decoder.feed(read_available(host)) if isinstance(p.message, BoardInfo)]
        assert infos, board.qemu_output()
        time.sleep(0.5)
        states = [p.message for p in decoder.feed(read_available(host)) if isinstance(p.message, State)]
        assert len(states) > 20, f'{len(states)} STATEs in 0.5 s (one every 5 ms expected)'
        times = [s.board_time_us for s in states]
        assert times == sorted(times) and times[-1] > times[0]
        os.close(host)
    finally:
        board.stop()


@pytest.mark.ros
def test_whole_graph_on_the_pil_board_runs_the_gait_of_the_sim(processes, ros_env, tmp_path):
    truth, stats = tmp_path / 'truth.csv', tmp_path / 'stats.json'
    link = tmp_path / 'board'
    pil = processes.start('board_pil', [sys.executable, PIL, '--link', link, '--truth-log', truth,
                                        '--stats-json', stats, '--time-scale', str(PIL_TIME_SCALE)], ros_env)
    wait_for_line(pil.log_path, 'serving on', 60, pil)
    logs = tmp_path / 'stack'
    stack = processes.start('run_stack', [RUN_STACK, '--backend', 'serial', '--port', link,
                                          # the run's duration is on the host's ROS clock, which the board's
                                          # stamps are mapped to: at time scale 0.5, twice the board's time
                                          '--duration', str(PIL_ROBOT_TIME / PIL_TIME_SCALE), '--log-dir', logs,
                                          '--rt-priority', 'off'], ros_env)
    rc = stack.wait(timeout=PIL_ROBOT_TIME / PIL_TIME_SCALE + 150)
    processes.stop(pil)
    text = read_text(pil.log_path)
    strides, speed, robot_time = TruthLog.gait(truth)
    summary = json.loads((logs / 'summary.json').read_text())
    bridge = summary['bridge']
    from lls_sim.mujoco_model.metrics import steady_gait
    from lls_sim.mujoco_model.runner import RunConfig, run
    reference = steady_gait(run(RunConfig(speed=1.0, duration=PIL_ROBOT_TIME)), n_steps=20).mean_speed
    s = json.loads(stats.read_text())
    print(f'\nPIL graph at time scale {PIL_TIME_SCALE}: {strides} strides in {robot_time:.1f} s, {speed:.3f} m/s '
          f'(truth log) against {reference:.3f} m/s without ROS; round trip {s["round_trip"]["mean_us"]:.0f} us '
          f'mean, physics {s["physics"]["mean_us"]:.0f} us, {s["pauses"]} pauses; plans late {summary["plans_late"]}')
    assert rc == 0, f'run_stack exit {rc}: {read_text(stack.log_path)[-1500:]}'
    assert bridge['link'] == 'up' and bridge['state'] == 'armed', bridge
    assert 'ARMED at' in text and s['bad_replies'] == 0, text[-2000:]
    assert strides >= 3.0 * PIL_ROBOT_TIME - 4, f'{strides} strides'
    assert math.isfinite(speed) and abs(speed / reference - 1.0) <= 0.03, f'{speed:.3f} m/s, without ROS {reference:.3f}'
    pid = int(text.split('QEMU (pid ')[1].split(')')[0])
    assert not Path(f'/proc/{pid}').exists() or 'zombie' in Path(f'/proc/{pid}/status').read_text(), \
        'QEMU still running after the harness stopped'

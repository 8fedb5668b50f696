"""SerialBackend against the board firmware on a pty (no physics): what the host puts on the wire.

The board here is the real firmware state machine (BoardFirmware) answering at
1 kHz with zero encoder counts; the test reads back the IMPEDANCE frames it
received, to check that every setpoint names the board time of the sample it
answers (the board executes it as meant for that time: test_board_firmware.py).
"""
import threading
import time

import pytest

from lls_control.impedance import JointImpedance
from lls_sim.board.board_firmware import BoardFirmware
from lls_sim.board.framing import FrameDecoder, encode_frame
from lls_sim.board.protocol import Impedance, Status
from lls_sim.board.pty_port import PtyPort
from lls_sim.bridge.serial_backend import SerialBackend


class StubBoard:
    """The firmware on a pty at 1 kHz (a thread), keeping every valid IMPEDANCE frame it gets."""

    def __init__(self):
        self.port = PtyPort()
        self.port.open()
        self.firmware = BoardFirmware()
        self.decoder = FrameDecoder()
        self.impedance = []
        self.seq = 0
        self.reset_requested = False
        self.silent = False                           # True: the board sends no STATE (a stalled board)
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _send(self, msg):
        self.seq += 1
        self.port.write(encode_frame(msg, self.seq))

    def _run(self):
        k = 0
        start = time.monotonic()
        while self._running:
            now = k * 0.001
            if self.reset_requested:                  # as the emulator's --reset-at: reboot, announce it
                self.reset_requested = False
                self._send(self.firmware.boot(now))
            for packet in self.decoder.feed(self.port.read()):
                if isinstance(packet.message, Impedance):
                    self.impedance.append(packet.message)
                for reply in self.firmware.receive(packet, now):
                    self._send(reply)
            state = self.firmware.control(now, (0, 0, 0, 0), (True, False)).state
            if not self.silent:
                self._send(state)
            k += 1
            time.sleep(max(0.0, start + k * 0.001 - time.monotonic()))

    def close(self):
        self._running = False
        self._thread.join(timeout=1.0)
        self.port.close()


def wait_for(predicate, timeout=3.0):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, 'timed out'
        time.sleep(0.002)


@pytest.fixture
def rig():
    board = StubBoard()
    backend = SerialBackend(board.port.slave_path)
    try:
        wait_for(lambda: backend.link_up)        # the constructor's full GC pass also stalls the board thread
        backend.arm()
        assert backend.armed, backend.board_fault
        yield board, backend
    finally:
        backend.close()
        board.close()


def test_each_command_carries_the_board_time_of_the_sample_it_answers(rig):
    board, backend = rig
    sample = backend.read()
    earlier = sample.time - 0.003                     # a command that answers a sample 3 ms old
    n0 = len(board.impedance)
    backend.apply([JointImpedance('left_crank', position=1.0, velocity=23.0, kp=6.0)], stamp=earlier)
    backend.apply([JointImpedance('right_hip', position=-1.0, kp=1.6)])    # no stamp: the latest sample
    wait_for(lambda: len(board.impedance) >= n0 + 2)
    crank, hip = board.impedance[n0:n0 + 2]
    assert crank.mask == 0b0010 and crank.position[1] == 1.0 and crank.velocity[1] == 23.0
    assert crank.sample_time_us == pytest.approx(sample.time * 1e6 - 3000, abs=1)
    assert hip.mask == 0b0100 and hip.sample_time_us >= crank.sample_time_us + 3000 - 1


def test_a_period_without_a_command_resends_the_setpoints_with_their_own_sample_times(rig):
    board, backend = rig
    t = backend.read().time
    n_applied = len(board.impedance) + 2
    backend.apply([JointImpedance('left_crank', position=1.0, velocity=23.0, kp=6.0),
                   JointImpedance('right_crank', position=2.0, velocity=23.0, kp=6.0)], stamp=t)
    backend.apply([JointImpedance('left_hip', position=0.5, kp=1.6),
                   JointImpedance('right_hip', position=-0.5, kp=1.6)], stamp=t - 0.001)
    wait_for(lambda: len(board.impedance) >= n_applied)
    backend.advance()                                  # this period's commands went out: nothing re-sent
    n0 = len(board.impedance)
    backend.advance()                                  # a period without: re-sent, grouped by sample time
    wait_for(lambda: len(board.impedance) >= n0 + 2)
    frames = {m.mask: m for m in board.impedance[n0:n0 + 2]}
    assert set(frames) == {0b1010, 0b0101}
    assert frames[0b1010].sample_time_us == pytest.approx(t * 1e6, abs=1)
    assert frames[0b0101].sample_time_us == pytest.approx(t * 1e6 - 1000, abs=1)
    assert frames[0b1010].position[1] == 1.0 and frames[0b1010].position[3] == 2.0
    assert backend.resent >= 1


def test_after_a_board_reset_sample_times_are_on_the_new_board_clock(rig):
    board, backend = rig
    time.sleep(0.3)
    before = backend.read().time
    board.reset_requested = True                           # the board reboots: its clock restarts at 0
    wait_for(lambda: backend.board_fault != '')            # the host sees the reset (armed: a fault)
    backend.disarm()                                       # the bridge's safe stop
    wait_for(lambda: backend.latest.board_time_us < 300_000 and backend.latest.status & Status.CONFIGURED)
    backend.arm()
    assert backend.armed, backend.board_fault
    t = backend.read().time                                # host time: monotonic across the reset
    n0 = len(board.impedance)
    backend.apply([JointImpedance('left_hip', position=0.1, kp=1.0)], stamp=t)
    wait_for(lambda: len(board.impedance) > n0)
    board_now_us = backend.latest.board_time_us
    assert t > before and 0 <= board_now_us - board.impedance[n0].sample_time_us < 5000


def test_drive_periods_runs_the_tick_in_the_reader_at_each_state_and_through_silence(rig):
    board, backend = rig
    calls = []
    lock = threading.Lock()

    def on_period():
        with lock:
            calls.append((threading.current_thread().name, backend.time, time.monotonic()))

    states0 = backend.states
    assert backend.drive_periods(on_period) is True
    time.sleep(0.3)
    with lock:
        fresh = list(calls)
        states = backend.states - states0
    names = {name for name, _, _ in fresh}
    new_sample = [b[1] > a[1] for a, b in zip(fresh, fresh[1:])]
    assert names == {'board-reader'}
    # One tick per STATE (two STATEs in one read make one tick); a silent tick only
    # where the stub board's thread stalled for 1.5 periods.
    assert states >= 200 and 0.8 * states <= sum(new_sample) <= states, f'{sum(new_sample)} ticks for {states} STATEs'

    board.silent = True                               # no STATE: the tick still runs, every 1.5 periods
    time.sleep(0.005)
    with lock:
        last_sample, n0, resent0 = backend.time, len(calls), backend.resent
    time.sleep(0.03)                                  # (less than the 50 ms after which the link is down)
    board.silent = False
    with lock:
        silent = [c for c in calls[n0:] if c[1] == last_sample]
    gaps = [b[2] - a[2] for a, b in zip(silent, silent[1:])]
    assert len(silent) >= 8, f'{len(silent)} ticks in 30 ms of silence'
    assert min(gaps) >= 0.0014 and max(gaps) < 0.012, gaps
    assert backend.resent - resent0 >= len(silent) - 1   # armed: each silent period re-sends the setpoints

    backend.drive_periods(None)
    n_stop = len(calls)
    time.sleep(0.02)
    assert len(calls) == n_stop, 'a tick after drive_periods(None) returned'

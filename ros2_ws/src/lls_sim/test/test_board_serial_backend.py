"""SerialBackend (the thin transport around HostSession) against the board's C firmware on a pty (no physics).

The board is the firmware's state machine (lls_board.board.BoardFirmware)
answering at 1 kHz in a thread, the pty's bytes in and its TX bytes out,
with fixed encoder counts and settable foot switches. The tests check
behaviour (what arrives, what the board does, which error line), never how
long anything took: every wait is a poll for a condition with a generous
limit.
"""
import fcntl
import gc
import os
import sys
import threading
import time

import pytest
import serial

from lls_control.contact_events import EventKind
from lls_control.leg_plans import PlanReject, StancePlan
from lls_control.leg_servo import ServoConfig, initial_plans
from lls_board.board import BoardFirmware
from lls_board.protocol import Fault
from lls_sim.board.pty_port import PtyPort
from lls_sim.bridge.backend import BackendError
from lls_sim.bridge.serial_backend import SerialBackend, open_port

# A reader thread on a pty against a board thread, with wall-clock waits: scripts/test.sh runs these alone.
pytestmark = pytest.mark.wall_clock

SERVO = ServoConfig(step_period=0.16)
HIP_TD = {'left': 1.04, 'right': -1.04}


class StubBoard:
    """The firmware on a pty at 1 kHz (a thread)."""

    def __init__(self):
        self.port = PtyPort()
        self.port.open()
        self.firmware = BoardFirmware()           # booted at 0: its BOARD_INFO queued
        self.contacts = (True, False)
        self.lock = threading.Lock()
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        k = 0
        start = time.monotonic()
        while self._running:
            now = k * 0.001
            with self.lock:
                self.firmware.receive_bytes(self.port.read(), now)
                self.firmware.control(now, (0, 0, 0, 0), self.contacts)
                self.port.write(self.firmware.tx_take())
            k += 1
            time.sleep(max(0.0, start + k * 0.001 - time.monotonic()))

    def close(self):
        self._running = False
        self._thread.join(timeout=1.0)
        self.port.close()


def wait_for(predicate, timeout=5.0, what='condition'):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, f'timed out waiting for {what}'
        time.sleep(0.002)


def load_initial(backend):
    for stance, swing in initial_plans('left', 23.0, 0.0, HIP_TD, SERVO).values():
        backend.load_plan(stance)
        backend.load_plan(swing)


@pytest.fixture
def board():
    b = StubBoard()
    yield b
    b.close()


@pytest.fixture
def backend(board):
    be = SerialBackend(board.port.slave_path, SERVO)
    yield be
    be.close()


def feed_watchdog(backend, stop):
    while not stop.is_set():
        backend.keepalive()
        time.sleep(0.02)


def test_the_constructor_changes_no_process_wide_state(board):
    switch, frozen = sys.getswitchinterval(), gc.get_freeze_count()
    be = SerialBackend(board.port.slave_path, SERVO)
    try:
        assert (sys.getswitchinterval(), gc.get_freeze_count()) == (switch, frozen)
        assert be.link_up and be.latest() is not None
    finally:
        be.close()


def test_arm_without_plans_raises_the_boards_reason_then_arms_with_them(board, backend):
    with pytest.raises(BackendError, match='NO_PLAN') as err:
        backend.arm()
    assert '\n' not in str(err.value)
    assert not backend.armed
    load_initial(backend)
    backend.arm()
    assert backend.armed and board.firmware.armed
    assert board.firmware.servo_running


def test_plans_events_and_refusals_through_poll(board, backend):
    load_initial(backend)
    backend.arm()
    stop = threading.Event()
    threading.Thread(target=feed_watchdog, args=(backend, stop), daemon=True).start()
    try:
        backend.poll()
        bad = StancePlan('right', 4, 1e4)
        backend.load_plan(bad)
        with board.lock:
            board.contacts = (True, True)          # the right foot lands on the board
        events, refusals, samples = [], [], []

        def collect():
            u = backend.poll()
            events.extend(u.events)
            refusals.extend(u.refusals)
            samples.extend(u.samples)
            return events and refusals and len(samples) >= 10
        wait_for(collect, what='an event, a refusal and samples')
        assert [(e.kind, e.side, e.step_index) for e in events] == [(EventKind.TOUCHDOWN, 'right', 1)]
        assert [(r.plan, r.reason) for r in refusals] == [(bad, PlanReject.OMEGA_RANGE)]
        assert samples[-1].contacts == {'left': True, 'right': True} and samples[-1].step_index == 1
        assert all(b.time > a.time for a, b in zip(samples, samples[1:]))
        assert backend.armed
    finally:
        stop.set()


def test_when_keepalive_stops_the_boards_watchdog_disarms_and_the_backend_says_so(board, backend):
    load_initial(backend)
    backend.arm()
    wait_for(lambda: not board.firmware.armed, what='the board watchdog')
    assert board.firmware.faults & Fault.WATCHDOG
    wait_for(lambda: backend.fault != '', what='the backend to see the disarm')
    assert backend.fault.startswith('the board disarmed itself (faults: WATCHDOG') and not backend.armed


def test_a_device_that_vanishes_mid_run_is_one_fault_line_and_the_link_goes_down(board, backend):
    load_initial(backend)
    backend.arm()
    board._running = False
    board._thread.join(timeout=1.0)
    board.port.close()                              # unplugged
    wait_for(lambda: not backend.link_up, what='link down')
    assert 'vanished' in backend.fault and '\n' not in backend.fault
    assert backend.health()['link'] == 'disconnected'


def test_a_port_that_does_not_exist_is_one_line():
    with pytest.raises(BackendError, match='does not exist') as err:
        SerialBackend('/dev/lls_no_such_port', SERVO)
    assert '\n' not in str(err.value)


def test_a_port_held_by_another_process_is_busy(board):
    fd = os.open(board.port.slave_path, os.O_RDWR | os.O_NOCTTY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)     # what pyserial's exclusive=True takes
        with pytest.raises(BackendError, match='is busy: another process has it open'):
            SerialBackend(board.port.slave_path, SERVO)
    finally:
        os.close(fd)


def test_permission_denied_names_the_dialout_group(monkeypatch, tmp_path):
    path = tmp_path / 'ttyUSB9'
    path.touch()

    def denied(*args, **kwargs):
        raise serial.SerialException(13, f'could not open port {path}: [Errno 13] Permission denied')
    monkeypatch.setattr(serial, 'Serial', denied)
    with pytest.raises(BackendError, match='dialout group'):
        open_port(str(path), 3_000_000)


def test_low_latency_is_asked_for_and_a_pty_that_refuses_it_still_opens(board):
    port = open_port(board.port.slave_path, 3_000_000)
    try:
        assert port.is_open and port.low_latency.startswith('not supported by this port')
    finally:
        port.close()


def test_the_board_time_and_fault_wait_for_the_reader_that_feeds_the_board_clock(backend):
    """Read from the node's thread while the reader thread updates the board clock: each read takes the
    lock the reader holds (a PIL run once died on 'deque mutated during iteration' without it)."""
    import threading

    got = {}
    with backend.lock:                                   # as the reader holds it while it takes in frames
        readers = [threading.Thread(target=lambda name=name: got.setdefault(name, getattr(backend, name)))
                   for name in ('time', 'fault')]
        for reader in readers:
            reader.start()
        for reader in readers:
            reader.join(timeout=0.2)
        assert got == {}                                 # both wait for the lock
    for reader in readers:
        reader.join(timeout=5.0)
    assert set(got) == {'time', 'fault'} and got['time'] > 0.0

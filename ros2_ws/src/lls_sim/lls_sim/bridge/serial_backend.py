"""The real motor boards as a bridge backend, over a serial port (docs/serial_protocol.md, v2).

The 1 kHz loop runs on the board (its leg servo); the host sends plans at
stride rate and heartbeats. This module is the thin transport around the pure
protocol session :class:`lls_sim.bridge.host_session.HostSession`:

* :func:`open_port` opens the port like a driver: exclusively (a second
  process gets "busy"), in low-latency mode where the port supports it, with
  one clear line for a missing device, a permission problem (the ``dialout``
  group) and a port held by another process;
* a **reader thread** waits on the port with poll(), hands the bytes to the
  session, lets it act on time (handshake, arming, plan re-sends), writes what
  it queued, and reopens the port after an unplug;
* the caller's thread writes too (:meth:`SerialBackend.load_plan`,
  :meth:`SerialBackend.keepalive`, :meth:`SerialBackend.arm`); one lock keeps
  the session and the port consistent.

The constructor changes no process-wide state; a real-time host process may
call :func:`prepare_realtime_process` itself.
"""
from __future__ import annotations

import dataclasses
import errno
import gc
import os
import select
import sys
import threading
import time
from typing import Dict, Optional

import serial

from lls_control.leg_plans import Plan
from lls_control.leg_servo import ServoConfig
from lls_sim.bridge.board_clock import BoardClock, BoardClockParams
from lls_board.framing import encode_frame
from lls_sim.bridge.host_session import HostSession, SessionParams, board_config
from lls_board.protocol import NUM_MOTORS, State
from lls_sim.bridge.link import DISCONNECTED
from lls_sim.bridge.backend import Backend, BackendError, BackendUpdate, SensorSample

def state_wire_time(baudrate: int) -> float:
    """Seconds a STATE frame takes on the wire at ``baudrate`` (10 bits a byte): the least latency of
    the board's stamps, which the board clock's estimate subtracts."""
    frame = encode_frame(State(0, 0, 0, 0, 0, 0, 0, (0,) * NUM_MOTORS, (0.0,) * NUM_MOTORS, (0.0,) * NUM_MOTORS), 0)
    return 10.0 * len(frame) / baudrate


def on_ros_clock(update: BackendUpdate, offset: float) -> BackendUpdate:
    """``update`` with its samples' and events' times moved by ``offset`` [s] (monotonic -> ROS time)."""
    return dataclasses.replace(
        update, samples=tuple(dataclasses.replace(s, time=s.time + offset) for s in update.samples),
        events=tuple(dataclasses.replace(e, time=e.time + offset) for e in update.events))


#: Largest read from the port at once [bytes].
READ_SIZE = 65536
#: The reader's longest wait for bytes [s] (it acts on time at least this often).
READ_TIMEOUT = 0.005


def prepare_realtime_process(switch_interval: float = 0.0002) -> None:
    """Optional, for a host process with a real-time thread: freeze the objects alive now out of the
    garbage collector (a full collection then stays short) and shorten the GIL switch interval.
    Process-wide: the caller decides (the backend never does this itself)."""
    gc.collect()
    gc.freeze()
    sys.setswitchinterval(min(sys.getswitchinterval(), switch_interval))


def set_low_latency(port: serial.Serial) -> str:
    """ASYNC_LOW_LATENCY on a Linux serial driver (USB-serial: no 16 ms batching); what was done."""
    setter = getattr(port, 'set_low_latency_mode', None)
    if setter is None:
        return 'not available on this platform'
    try:
        setter(True)
    except (ValueError, OSError) as err:      # a pty or a driver without TIOCSSERIAL: ENOTTY, EINVAL
        return f'not supported by this port ({err})'
    return 'on'


def open_port(name: str, baudrate: int, read_timeout: float = READ_TIMEOUT) -> serial.Serial:
    """Open ``name`` exclusively, low latency where supported; BackendError with one clear line if not."""
    if not os.path.exists(name):
        raise BackendError(f'serial port {name} does not exist (is the board plugged in? '
                           'a udev rule can name it /dev/lls_board: docs/hardware.md)')
    try:
        port = serial.Serial(name, baudrate, timeout=read_timeout, write_timeout=0.1, exclusive=True)
    except (serial.SerialException, OSError, ValueError) as err:
        code = err.args[0] if err.args and isinstance(err.args[0], int) else getattr(err, 'errno', None)
        if code == errno.EACCES:
            raise BackendError(f'permission denied on serial port {name}: add this user to the dialout group '
                               f'(sudo usermod -aG dialout $USER, then log in again) or install the udev rule '
                               f'of docs/hardware.md') from err
        if code in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EBUSY):
            raise BackendError(f'serial port {name} is busy: another process has it open '
                               f'(find it with: fuser -v {name})') from err
        raise BackendError(f'cannot open serial port {name}: {err}') from err
    port.low_latency = set_low_latency(port)
    return port


class SerialBackend(Backend):
    """Backend over the board's serial protocol v2 (see the module docstring)."""

    simulated = False

    def __init__(self, port: str, servo: ServoConfig, baudrate: int = 3_000_000, logger=None,
                 params: SessionParams = SessionParams(), first_state_timeout: float = 0.5,
                 encoder=None, motors=None):
        self.port_name = port
        self.baudrate = baudrate
        self.logger = logger
        #: ROS time (the system clock, without use_sim_time) minus the monotonic clock the session runs on.
        self.ros_offset = time.time() - time.monotonic()
        self.params = params
        clock = BoardClock(BoardClockParams(link_latency=state_wire_time(baudrate)))
        self.session = HostSession(port, board_config(servo, params, encoder, motors), params, clock)
        self.lock = threading.Lock()
        self.cond = threading.Condition(self.lock)
        self.write_errors = 0
        self._running = True
        self._serial: Optional[serial.Serial] = open_port(port, baudrate)
        self._log('info', f'serial port {port}: low latency {self._serial.low_latency}')
        try:
            self._handshake()
        except BackendError:
            self._close_port()
            raise
        self._thread = threading.Thread(target=self._reader, name='board-reader', daemon=True)
        self._thread.start()
        with self.cond:
            if not self.cond.wait_for(lambda: self.session.latest_state is not None, first_state_timeout):
                self._running = False
                self._close_port()
                raise BackendError(f'the board on {port} answered HELLO but sends no STATE frames')

    # ------------------------------------------------------------ start-up
    def _handshake(self) -> None:
        """HELLO until BOARD_INFO (in the constructor's thread); BackendError naming why not."""
        ser = self._serial
        ser.reset_input_buffer()
        session = self.session
        session.start(time.monotonic())
        while True:
            now = time.monotonic()
            session.tick(now)
            self._write(session.take_output())
            if session.failure:
                raise BackendError(session.failure)
            if session.handshake_done:
                info = session.board_info
                self._log('info', f'board on {self.port_name}: firmware {info.firmware_version}, '
                                  f'{info.motor_count} motors, boot {info.boot_count}')
                return
            data = ser.read(ser.in_waiting or 1)
            session.receive(data, time.monotonic())

    # ------------------------------------------------------------ transport
    def _write(self, data: bytes) -> None:
        """Write queued bytes (lock held, or the constructor's thread)."""
        if not data or self._serial is None:
            return
        try:
            self._serial.write(data)
        except (serial.SerialException, OSError):
            self.write_errors += 1

    def _flush(self) -> None:
        self._write(self.session.take_output())

    def _reader(self) -> None:
        polled, poller = None, None
        while self._running:
            ser = self._serial
            if ser is None:
                self._try_reopen()
                continue
            try:
                if ser is not polled:
                    poller = select.poll()
                    poller.register(ser.fileno(), select.POLLIN | select.POLLERR | select.POLLHUP)
                    polled = ser
                ready = poller.poll(READ_TIMEOUT * 1e3)
                data = self._read_ready(ser.fileno()) if ready else b''
            except (OSError, ValueError, serial.SerialException):
                self._port_lost()
                continue
            with self.cond:
                now = time.monotonic()
                self.session.listened(now)
                if data:
                    self.session.receive(data, now)
                self.session.tick(now)
                self._flush()
                self.cond.notify_all()

    @staticmethod
    def _read_ready(fd: int) -> bytes:
        """The bytes waiting on a port that poll() said is ready; OSError if it is gone."""
        try:
            data = os.read(fd, READ_SIZE)
        except BlockingIOError:
            return b''
        if not data:
            raise OSError('end of file: the device is gone')
        return data

    def _port_lost(self) -> None:
        with self.cond:
            self.session.on_port_lost(time.monotonic())
            self._close_port()
            self.cond.notify_all()
        self._log('error', self.session.fault or f'serial port {self.port_name} vanished (unplugged?): link down; '
                                                 f'retrying every {self.params.link.reopen_period * 1e3:.0f} ms')

    def _try_reopen(self) -> None:
        now = time.monotonic()
        if not self.session.link.should_try_open(now):
            time.sleep(0.005)
            return
        try:
            ser = open_port(self.port_name, self.baudrate)
        except BackendError:
            self.session.link.on_open_failed(now)
            return
        with self.cond:
            self._serial = ser
            self.session.on_port_open(time.monotonic())
            self._flush()
        self._log('info', f'serial port {self.port_name} reopened: HELLO + CONFIG + plans (the board stays '
                          'disarmed until arm)')

    def _close_port(self) -> None:
        if self._serial is not None:
            try:
                self._serial.close()
            except Exception:  # closing a vanished device may fail in many ways; it is gone either way
                pass
            self._serial = None

    def _log(self, level: str, text: str) -> None:
        # One call site per severity: rclpy's logger refuses a new severity at the same site.
        if self.logger is None:
            return
        if level == 'error':
            self.logger.error(text)
        else:
            self.logger.info(text)

    # ------------------------------------------------------------ Backend
    @property
    def time(self) -> float:
        """ROS time [s] of the board's latest STATE (under the lock: the reader thread feeds the board
        clock, whose estimate iterates the frames it holds; a PIL run once died on 'deque mutated during
        iteration' reading it without)."""
        with self.lock:
            return self.session.time + self.ros_offset

    def load_plan(self, plan: Plan) -> None:
        with self.lock:
            self.session.load_plan(plan, time.monotonic())
            self._flush()

    def poll(self) -> BackendUpdate:
        """What came from the board, stamped in ROS time (the session's host monotonic time plus
        :attr:`ros_offset`)."""
        with self.lock:
            update = self.session.poll()
        return on_ros_clock(update, self.ros_offset)

    def latest(self) -> Optional[SensorSample]:
        with self.lock:
            sample = self.session.latest()
        return None if sample is None else dataclasses.replace(sample, time=sample.time + self.ros_offset)

    def keepalive(self) -> None:
        with self.lock:
            self.session.heartbeat(time.monotonic())
            self._flush()

    def arm(self) -> None:
        """ARM the board and wait for a STATE showing ARMED; BackendError with the board's reason if not."""
        with self.cond:
            self.session.request_arm(time.monotonic())
            self.session.heartbeat(time.monotonic())     # the watchdog starts at ARM: feed it at once
            self._flush()
            self.cond.wait_for(lambda: self.session.arm_result is not None,
                               self.params.arm_timeout + 0.5)
            result = self.session.arm_result
        if result is None:
            raise BackendError(f'the board on {self.port_name} did not answer the ARM (reader stalled?)')
        if result:
            raise BackendError(result)

    def disarm(self) -> None:
        with self.lock:
            self.session.disarm()
            self._flush()

    @property
    def armed(self) -> bool:
        with self.lock:
            return self.session.armed and not self.session.fault

    @property
    def link_up(self) -> bool:
        with self.lock:
            return self.session.link_up(time.monotonic())

    @property
    def fault(self) -> str:
        with self.lock:
            return self.session.fault

    def health(self) -> Dict[str, str]:
        with self.lock:
            out = self.session.health(time.monotonic())
        out['write_errors'] = str(self.write_errors)
        out['low_latency'] = getattr(self._serial, 'low_latency', 'port closed')
        return out

    def close(self) -> None:
        """Disarm, stop the reader, close the port."""
        with self.lock:
            if self._serial is not None and self.session.link.state(time.monotonic()) != DISCONNECTED:
                self.session.disarm()
                self._flush()
        self._running = False
        thread = getattr(self, '_thread', None)
        if thread is not None:
            thread.join(timeout=0.5)
        with self.lock:
            self._close_port()

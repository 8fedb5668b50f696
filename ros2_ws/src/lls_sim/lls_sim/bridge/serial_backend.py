"""The real motor boards as a bridge backend, over a serial port (docs/serial_protocol.md).

:class:`SerialBackend` opens the port with pyserial, checks it is the board
(handshake: HELLO -> BOARD_INFO, protocol version), configures it (encoder
counts per turn, gear ratios, current limits from config/motors.yaml) and then

* a **reader thread** decodes the 1 kHz STATE frames (:class:`FrameDecoder`),
  supervises the link (:class:`LinkSupervisor`: down after 50 ms of silence),
  measures the round trip command -> STATE that applied it, and reopens the
  port when it comes back after an unplug (HELLO + CONFIG again); given a
  period handler (:meth:`SerialBackend.drive_periods`, the bridge's tick) it
  runs it as each STATE arrives, in the same thread: a second thread woken
  per period cost 0.2 ms median of hand-over (GIL and scheduler) at 1 kHz;
* the **writer** (:class:`FrameWriter`) sends the impedance setpoints of the
  joints a command names as it is applied, from the caller's thread, each
  frame stamped with the board time of the sample the command answers (the
  board advances the setpoint along its velocity to the period it executes
  it in: docs/serial_protocol.md, IMPEDANCE); it re-sends the current
  setpoints in a period without a new one, and a heartbeat thread keeps the
  board's ``last_rx_seq`` moving while no command flows.

Commands reach the board only while armed with the link up: a disarmed board
gets nothing but HELLO / CONFIG / ARM / HEARTBEAT. ``link_up`` goes False when
the link is down; ``board_fault`` is non-empty when the board disarmed itself
(watchdog, reset) or refused to arm: the bridge makes a safe stop on either.
"""
from __future__ import annotations

import gc
import os
import select
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, Optional

import numpy as np
import serial

from lls_control.impedance import ImpedanceBatch, JointImpedance
from lls_sim.board.framing import CAUSES, FrameDecoder, encode_frame
from lls_sim.board.link import DISCONNECTED, LinkParams, LinkSupervisor
from lls_sim.board.protocol import (ALL_MOTORS, MOTOR_NAMES, NUM_MOTORS, PROTOCOL_VERSION, TIME_US_MASK, Arm,
                                    ArmAction, BoardInfo, Config, Fault, Heartbeat, Hello, Impedance, Message,
                                    MotorConfig, State, Status)
from lls_sim.bridge.backend import JOINT_NAMES, Backend, BackendError
from lls_sim.bridge.command_supervision import LatencyStats
from lls_sim.mujoco_model.motors import DriveLimits, load_motors
from lls_sim.mujoco_model.sensors import EncoderParams, SensorReading


@dataclass(frozen=True)
class SerialParams:
    """Timing of the host side [s] and the configuration sent to the board."""

    handshake_timeout: float = 1.0
    hello_period: float = 0.1
    read_timeout: float = 0.005
    control_dt: float = 0.001
    advance_timeout_periods: float = 1.5
    heartbeat_period: float = 0.02
    arm_timeout: float = 0.05
    first_state_timeout: float = 0.5
    watchdog: float = 0.02
    gil_switch_interval: float = 0.0002
    link: LinkParams = field(default_factory=LinkParams)


#: Largest read from the port at once [bytes] (a STATE frame is 77).
READ_SIZE = 65536


def board_config(watchdog: float, encoder: EncoderParams = EncoderParams(), motors=None,
                 drive: DriveLimits = DriveLimits()) -> Config:
    """The CONFIG message for the robot's motors (channel order MOTOR_NAMES)."""
    motors = motors if motors is not None else load_motors()
    cpr = encoder.counts_per_turn * encoder.quadrature
    channels = tuple(MotorConfig(cpr, motors.for_joint(n).ratio, drive.current, motors.for_joint(n).torque_gain)
                     for n in MOTOR_NAMES)
    return Config(int(round(watchdog * 1000)), channels)


def fault_names(faults: int) -> str:
    return ','.join(f.name for f in Fault if f and faults & f) or 'none'


class FrameWriter:
    """Numbers and sends frames on the port (thread-safe); remembers when each command left."""

    def __init__(self):
        self.lock = threading.Lock()
        self.port: Optional[serial.Serial] = None
        self.seq = 0
        self.frames = 0
        self.errors = 0
        self.last_sent = 0.0
        self.sent_at: Dict[int, float] = {}

    def send(self, message: Message, command: bool = False) -> Optional[int]:
        """Send ``message``; its sequence number, or None when the port is closed or failed."""
        with self.lock:
            if self.port is None:
                return None
            self.seq = (self.seq + 1) & 0xFFFF
            frame = encode_frame(message, self.seq)
            try:
                self.port.write(frame)
            except (serial.SerialException, OSError):
                self.errors += 1
                return None
            now = time.monotonic()
            self.frames += 1
            self.last_sent = now
            if command:
                self.sent_at[self.seq] = now
                self.sent_at.pop((self.seq - 2000) & 0xFFFF, None)
            return self.seq


class SerialBackend(Backend):
    """Backend over the board's serial protocol (see the module docstring)."""

    simulated = False

    def __init__(self, port: str, baudrate: int = 3_000_000, logger=None,
                 params: SerialParams = SerialParams(), encoder: EncoderParams = EncoderParams(), motors=None):
        self.port_name = port
        self.baudrate = baudrate
        self.logger = logger
        self.params = params
        self.config = board_config(params.watchdog, encoder, motors)
        self.rad_per_count = np.array([m.rad_per_count for m in self.config.motors])
        self.decoder = FrameDecoder()
        self.link = LinkSupervisor(params.link)      # also measures the board period (link.period)
        self.writer = FrameWriter()
        self.rtt = LatencyStats()
        self.rtt_window = LatencyStats(window=2000)
        self.cond = threading.Condition()
        self.latest: Optional[State] = None
        self.states = 0
        self._consumed = 0
        self.skipped = 0
        self._time_offset = 0.0
        self._last_time = 0.0
        self._last_applied_seq: Optional[int] = None
        self.setpoints = ImpedanceBatch(JOINT_NAMES)
        self.sample_time_us = np.zeros(NUM_MOTORS, np.int64)   # board time each setpoint answers [us]
        self._sent_this_period = False
        self.resent = 0
        self._config_sent_at = 0.0
        self.board_info: Optional[BoardInfo] = None
        self.board_fault = ''
        self._armed = False
        self._running = True
        self._listened_at: Optional[float] = None    # the reader's last look at the port (monotonic)
        self._period_lock = threading.Lock()         # one period's end at a time (reader, advance)
        self._on_period: Optional[Callable[[], None]] = None
        self._period_at = time.monotonic()           # when the last period ended
        self._link_was_up = False
        self._serial = self._open_checked()
        self._handshake()
        self._threads = [threading.Thread(target=self._reader, name='board-reader', daemon=True),
                         threading.Thread(target=self._heartbeat, name='board-heartbeat', daemon=True)]
        for t in self._threads:
            t.start()
        self._wait_first_state()
        # Objects alive now (the node, rclpy, numpy, MuJoCo tables) never become
        # garbage: keep them out of the collector, so a full collection does not
        # stall the 1 kHz loop past the board's 20 ms watchdog.
        gc.collect()
        gc.freeze()
        # The reader thread must get the GIL within a fraction of the 1 ms period
        # (default switch interval: 5 ms, which showed as a 5 ms round-trip p99).
        sys.setswitchinterval(min(sys.getswitchinterval(), self.params.gil_switch_interval))

    # ------------------------------------------------------------ start-up
    def _open(self) -> serial.Serial:
        return serial.Serial(self.port_name, self.baudrate, timeout=self.params.read_timeout, write_timeout=0.1)

    def _open_checked(self) -> serial.Serial:
        if not os.path.exists(self.port_name):
            raise BackendError(f'serial port {self.port_name} does not exist (is the board plugged in?)')
        try:
            return self._open()
        except (serial.SerialException, OSError, ValueError) as err:
            raise BackendError(f'cannot open serial port {self.port_name}: {err}') from err

    def _handshake(self) -> None:
        """HELLO until BOARD_INFO; one-line BackendError when this is not our board."""
        ser = self._serial
        self.writer.port = ser
        ser.reset_input_buffer()
        deadline = time.monotonic() + self.params.handshake_timeout
        next_hello = 0.0
        received = 0
        while time.monotonic() < deadline:
            if time.monotonic() >= next_hello:
                self.writer.send(Hello(int(time.monotonic() * 1e6)))
                next_hello = time.monotonic() + self.params.hello_period
            data = ser.read(ser.in_waiting or 1)
            received += len(data)
            for packet in self.decoder.feed(data):
                if isinstance(packet.message, BoardInfo):
                    self.board_info = packet.message
                    self.link.on_open(time.monotonic())
                    self.writer.send(self.config)
                    self._log('info', f'board on {self.port_name}: firmware {packet.message.firmware_version}, '
                                      f'{packet.message.motor_count} motors, boot {packet.message.boot_count}')
                    return
        self._fail_handshake(received)

    def _fail_handshake(self, received: int) -> None:
        stats = self.decoder.stats
        self._serial.close()
        self.writer.port = None
        if stats.bad.get('version'):
            raise BackendError(f'the board on {self.port_name} speaks protocol version {stats.last_bad_version}, '
                               f'expected {PROTOCOL_VERSION}')
        if received and not stats.frames:
            raise BackendError(f'{self.port_name} answers but is not the board ({received} bytes, no valid '
                               f'frame: garbage)')
        if received:
            raise BackendError(f'the board on {self.port_name} sent frames but no BOARD_INFO within '
                               f'{self.params.handshake_timeout:g} s')
        raise BackendError(f'no answer from the board on {self.port_name} within '
                           f'{self.params.handshake_timeout:g} s')

    def _wait_first_state(self) -> None:
        with self.cond:
            if not self.cond.wait_for(lambda: self.latest is not None, self.params.first_state_timeout):
                self.close()
                raise BackendError(f'the board on {self.port_name} answered HELLO but sends no STATE frames')
        # The last verdict until the reader looks again (link_up): a STATE just came, so up. Left
        # False, the start-up GC pass below (the reader cannot run) read as 'link down' to an ARM
        # right after construction.
        self._link_was_up = True

    # ------------------------------------------------------------ threads
    def _reader(self) -> None:
        """Wait for the port with poll(), then take all it holds with one read (a frame per wake-up)."""
        polled, poller = None, None
        while self._running:
            if self._on_period is not None and self._silence_left() <= 0.0:
                self._run_period(fresh=False)        # no STATE for 1.5 periods: the tick still runs
            ser = self._serial
            if ser is None:
                self._try_reopen()
                continue
            try:
                if ser is not polled:
                    poller = select.poll()
                    poller.register(ser.fileno(), select.POLLIN | select.POLLERR | select.POLLHUP)
                    polled = ser
                timeout = self.params.read_timeout
                if self._on_period is not None:
                    timeout = min(timeout, max(0.0, self._silence_left()))
                ready = poller.poll(timeout * 1e3)
                data = self._read_ready(ser.fileno()) if ready else b''
            except (OSError, ValueError, serial.SerialException):
                self._port_lost()
                continue
            now = time.monotonic()
            self._listened_at = now
            if data:
                self._handle(self.decoder.feed(data), now)
                if self._on_period is not None and self.states > self._consumed:
                    self._run_period(fresh=True)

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

    def _handle(self, packets, now: float) -> None:
        for packet in packets:
            msg = packet.message
            if isinstance(msg, State):
                self.link.on_frame(packet.seq, now)
                self._on_state(msg, now)
            elif isinstance(msg, BoardInfo):
                self._on_board_info(msg)

    def _on_state(self, msg: State, now: float) -> None:
        seq = msg.last_command_seq
        if seq != self._last_applied_seq:
            self._last_applied_seq = seq
            sent = self.writer.sent_at.pop(seq, None)
            if sent is not None:
                self.rtt.add(now - sent)
                self.rtt_window.add(now - sent)
        if not msg.status & Status.CONFIGURED and now - self._config_sent_at > self.params.hello_period:
            self._config_sent_at = now                # lost on the wire, or the board rebooted
            self.writer.send(self.config)
        if self._armed and not msg.armed and not self.board_fault:
            self.board_fault = f'the board disarmed itself (faults: {fault_names(msg.faults)})'
        t = msg.board_time_us * 1e-6 + self._time_offset
        if t < self._last_time and self.latest is not None:      # the board rebooted: keep time monotonic
            self._time_offset += self._last_time - t + self.params.control_dt
            t = self._last_time + self.params.control_dt
        with self.cond:
            self._last_time = t
            self.latest = msg
            self.states += 1
            self.cond.notify_all()

    def _on_board_info(self, msg: BoardInfo) -> None:
        previous = self.board_info
        self.board_info = msg
        if previous is not None and msg.boot_count != previous.boot_count:
            self._log('error', f'board reset (boot {previous.boot_count} -> {msg.boot_count})')
            if self._armed and not self.board_fault:
                self.board_fault = 'the board reset'
        self.writer.send(self.config)             # a booted board is unconfigured

    def _heartbeat(self) -> None:
        period = self.params.heartbeat_period
        while self._running:
            time.sleep(period / 2)
            if time.monotonic() - self.writer.last_sent >= period:
                self.writer.send(Heartbeat(int(time.monotonic() * 1e6)))

    def _port_lost(self) -> None:
        now = time.monotonic()
        self._log('error', f'serial port {self.port_name} lost: link down, retrying every '
                           f'{self.params.link.reopen_period * 1e3:.0f} ms')
        with self.writer.lock:
            self.writer.port = None
        try:
            self._serial.close()
        except Exception:   # closing a vanished device may fail in many ways; it is gone either way
            pass
        self._serial = None
        self.link.on_close(now)

    def _try_reopen(self) -> None:
        now = time.monotonic()
        if not self.link.should_try_open(now):
            time.sleep(0.005)
            return
        if not os.path.exists(self.port_name):
            self.link.on_open_failed(now)
            return
        try:
            ser = self._open()
        except (serial.SerialException, OSError):
            self.link.on_open_failed(now)
            return
        self.decoder.reset()
        self._serial = ser
        with self.writer.lock:
            self.writer.port = ser
        self.link.on_open(now)
        self._log('info', f'serial port {self.port_name} reopened: HELLO + CONFIG (the board stays disarmed '
                          'until ~/arm)')
        self.writer.send(Hello(int(now * 1e6)))
        self.writer.send(self.config)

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
    def link_up(self) -> bool:
        """Valid frames within the silence limit, as far as this host was listening.

        If the reader thread has not run for a while (this process was stalled, e.g. by the
        scheduler), the board's frames may be waiting unread: the link is judged by the last
        verdict until the reader has looked again.
        """
        now = time.monotonic()
        if self._listened_at is not None and now - self._listened_at > self.params.read_timeout + 0.01:
            return self._link_was_up
        self._link_was_up = self.link.is_up(now)
        return self._link_was_up

    @property
    def time(self) -> float:
        return self._last_time

    def advance(self) -> None:
        """Until the board's next STATE frame (at most advance_timeout_periods board periods).

        The board period is the smoothed interval of its frames (1 ms on the
        robot; longer when the emulator runs slower than real time).
        """
        with self.cond:
            fresh = self.cond.wait_for(lambda: self.states > self._consumed, self._silence_timeout())
        with self._period_lock:
            self._end_period(fresh)

    def drive_periods(self, on_period: Optional[Callable[[], None]]) -> bool:
        """Run ``on_period()`` in the reader thread at each STATE (or 1.5 silent periods); None: stop."""
        with self._period_lock:
            self._period_at = time.monotonic()
            self._on_period = on_period
        return True

    def _silence_timeout(self) -> float:
        return self.params.advance_timeout_periods * max(self.params.control_dt, self.link.period)

    def _silence_left(self) -> float:
        """Time [s] until the current period counts as one without a STATE."""
        return self._period_at + self._silence_timeout() - time.monotonic()

    def _run_period(self, fresh: bool) -> None:
        with self._period_lock:
            handler = self._on_period
            if handler is None:
                return
            self._end_period(fresh)
            handler()

    def _end_period(self, fresh: bool) -> None:
        """A period ends (its STATE came, or ``fresh`` False: it did not; period lock held).

        While armed, a period in which no new setpoint went out re-sends the
        current one: the board's watchdog then watches this host (the bridge
        alive and the link up), the bridge's own command supervision watches
        the controllers. So does a period whose STATE frame did not come (lost
        on the wire): the host's frames are lost as often, and the watchdog
        needs some of them to arrive every 20 ms.
        """
        with self.cond:
            self.skipped += max(0, self.states - self._consumed - 1)    # periods this host was too late for
            self._consumed = self.states
        self._period_at = time.monotonic()
        if (not fresh or not self._sent_this_period) and self._may_command():
            self._send_setpoints(ALL_MOTORS)
            self.resent += 1
        self._sent_this_period = False

    def read(self) -> SensorReading:
        with self.cond:
            msg, t = self.latest, self._last_time
        counts = np.asarray(msg.counts, float)
        return SensorReading(t, JOINT_NAMES, counts * self.rad_per_count,
                             np.asarray(msg.rate) * self.rad_per_count,
                             {'left': bool(msg.contacts & 1), 'right': bool(msg.contacts & 2)})

    def _may_command(self) -> bool:
        return self._armed and not self.board_fault and self.link_up

    def apply(self, commands: Iterable[JointImpedance], stamp: Optional[float] = None) -> None:
        """Set and send the named joints' setpoints (armed, link up only), computed for time ``stamp``.

        ``stamp`` [s, this backend's time] is the sample the commands answer
        (the /joint_states stamp); None: the latest sample.
        """
        if not self._may_command():
            return
        commands = list(commands)
        self.setpoints.update(commands)
        with self.cond:
            t = self._last_time if stamp is None else stamp
            sample_us = int(round((t - self._time_offset) * 1e6))
        mask = 0
        for c in commands:
            i = self.setpoints.index(c.name)
            mask |= 1 << i
            self.sample_time_us[i] = sample_us
        self._send_setpoints(mask)

    def _send_setpoints(self, mask: int) -> None:
        """IMPEDANCE frames for the channels in ``mask``, one per distinct sample time."""
        sp = self.setpoints
        channels = [i for i in range(NUM_MOTORS) if mask & (1 << i)]
        for sample_us in sorted({int(self.sample_time_us[i]) for i in channels}):
            sub = sum(1 << i for i in channels if self.sample_time_us[i] == sample_us)
            msg = Impedance(sub, sample_us & TIME_US_MASK, tuple(sp.position), tuple(sp.velocity),
                            tuple(sp.effort), tuple(sp.kp), tuple(sp.kd))
            self.writer.send(msg, command=True)
        self._sent_this_period = True

    def zero_torque(self, joints=None) -> None:
        names = JOINT_NAMES if joints is None else tuple(joints)
        self.apply(JointImpedance.free(n) for n in names)

    def arm(self) -> None:
        """ARM the board and wait for a STATE with ARMED (else ``board_fault`` says why)."""
        self.board_fault = ''
        if not self.link_up:
            self.board_fault = 'cannot arm: the link to the board is down'
            return
        self.setpoints.clear()
        deadline = time.monotonic() + self.params.arm_timeout
        ok = False
        while not ok and time.monotonic() < deadline:     # re-sent: a frame may be lost on the wire
            if self.latest is not None and not self.latest.status & Status.CONFIGURED:
                self.writer.send(self.config)             # its CONFIG was lost too: ARM alone is refused
            self.writer.send(Arm(ArmAction.ARM))
            with self.cond:
                ok = self.cond.wait_for(lambda: self.latest is not None and self.latest.armed,
                                        min(0.01, max(0.0, deadline - time.monotonic())))
        if ok:
            self._armed = True
        else:
            faults = fault_names(self.latest.faults) if self.latest is not None else 'no state'
            self.board_fault = f'the board did not arm within {self.params.arm_timeout * 1e3:.0f} ms ({faults})'

    def disarm(self) -> None:
        self._armed = False
        self.setpoints.clear()
        self.writer.send(Arm(ArmAction.DISARM))

    @property
    def armed(self) -> bool:
        return self._armed and not self.board_fault

    def diagnostics(self) -> dict:
        now = time.monotonic()
        stats = self.decoder.stats
        last = self.latest
        out = {
            'backend': 'serial', 'port': self.port_name, 'link': self.link.state(now),
            'board_frame_interval_ms': f'{self.link.period * 1e3:.3f}',
            'board_frame_rate_hz': f'{self.link.frame_rate(now):.1f}',
            'frames_rx': str(self.link.frames), 'frames_tx': str(self.writer.frames),
            'frames_dropped': str(self.link.dropped), 'bad_frames': str(stats.bad_total),
            **{f'bad_{c}': str(stats.bad.get(c, 0)) for c in CAUSES},
            'link_downs': str(self.link.downs), 'reconnects': str(self.link.reconnects),
            'rtt_p50_ms': f'{self.rtt_window.percentile(50) * 1e3:.3f}',
            'rtt_p99_ms': f'{self.rtt_window.percentile(99) * 1e3:.3f}',
            'rtt_all_p50_ms': f'{self.rtt.percentile(50) * 1e3:.3f}',
            'rtt_all_p99_ms': f'{self.rtt.percentile(99) * 1e3:.3f}',
            'rtt_samples': str(self.rtt.count), 'setpoints_resent': str(self.resent),
            'periods_skipped': str(self.skipped),
            'board_fault': self.board_fault or 'none',
        }
        if last is not None:
            out.update(board_armed=str(last.armed), board_faults=fault_names(last.faults),
                       board_rx_bad_frames=str(last.rx_bad_frames), board_time=f'{last.board_time_us * 1e-6:.3f}')
        if self.board_info is not None:
            out['board_boot_count'] = str(self.board_info.boot_count)
        self.rtt_window = LatencyStats(window=2000)
        return out

    def close(self) -> None:
        """Disarm, stop the threads, close the port."""
        if self._serial is not None and self.link.state(time.monotonic()) != DISCONNECTED:
            self.disarm()
        self._running = False
        for t in getattr(self, '_threads', []):
            t.join(timeout=0.5)
        with self.writer.lock:
            self.writer.port = None
        if self._serial is not None:
            try:
                self._serial.close()
            except Exception:  # the device may already be gone
                pass
            self._serial = None

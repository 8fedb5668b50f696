"""The board emulator: the board's C firmware on a pty, driving the MuJoCo robot in real time.

Every 1 ms of wall time :class:`BoardEmulator` reads what the host wrote and
feeds those bytes to the board (:class:`lls_board.board.BoardFirmware`: the
firmware's own state machine, ``firmware/src/board.c``, through ctypes; its
frame decoder, HELLO / CONFIG / plans / ARM / heartbeats), samples the
robot's encoders and foot switches (:class:`RobotSim`), runs the board's
control period (the leg servo and the impedance law), applies its torques to
the robot for the next period (zero-order hold, as the board's current loop
does), steps the physics one period and puts on the wire the bytes the board
queued (CONTACT_EVENTs at once, a STATE every ``state_decimation`` periods,
PLAN_ACKs, BOARD_INFO), frame by frame. The board is the firmware's: nothing
of it is written again here. Faults (:class:`FaultSpec`) are the emulator's:
on the wire's bytes (:class:`WireFaults`: corruption both ways, drops,
latency), on the port (unplug), on the board (a reset is a reboot of the
firmware, ``lls_board_boot``) and around it (another protocol version,
:class:`VersionSwap`; garbage instead of a board).

``time_scale`` < 1 runs the board clock (and so the physics, the 1 kHz loop
and the watchdog) slower than the wall clock, for a host that cannot keep a
1 ms loop: the wire carries the same frames, ``time_scale`` times as often.
With the 1 kHz loop on the board (v2) the host works at stride rate and the
HIL runs at time scale 1.

The robot starts on the gait table's periodic gait (a left touch-down) and,
with ``hold_until_armed`` (default), is held there until the first ARM, like
the MuJoCo backend, which does not step while disarmed: the run starts at
speed instead of from rest. While held, the board clock stands still too
(STATE frames keep coming, with the same board time), as the MuJoCo
backend's sim time does, so the controllers start in step with the robot.
Times of scheduled faults count from the emulator's start (wall time x
``time_scale``), held or not.

``physics`` False is the board on the bench with its motors unplugged: the
firmware, watchdog and wire as usual, the encoders and foot switches frozen
at the start pose and no MuJoCo step. It costs the emulator's processor a
fraction of the physics run, for link benchmarks where the board should not
take the host's cores (on the robot it has its own processor).

What the host sent is also read by a wire monitor (the host's decoder,
:class:`.framing.FrameDecoder`, on the same bytes the board gets) for the exit
summary's counts by message type; it decides nothing.
"""
from __future__ import annotations

import csv
import gc
import time
from collections import Counter
from dataclasses import dataclass
from typing import Callable, List, Optional

import numpy as np
from cobs import cobs

from lls_board.board import BoardFirmware
from lls_control.gait_table import GaitTable
from lls_control.impedance import JointImpedance
from lls_sim.mujoco_model.robot_sim import InitialState, RobotSim

from lls_board.framing import CRC, DELIMITER, MAX_ENCODED, FrameDecoder, crc32
from lls_board.protocol import HEADER, MOTOR_NAMES, PROTOCOL_VERSION, Fault
from .pty_port import PtyPort


#: Periods the emulator may fall behind the wall clock and catch up; beyond, the board clock pauses.
MAX_LAG_PERIODS = 2
#: Pauses longer than this [s] are logged.
LOG_LAG = 0.02


@dataclass(frozen=True)
class FaultSpec:
    """What goes wrong. Times in seconds of board time from the emulator's start."""

    corrupt_rate: float = 0.0            # probability that a board -> host byte is damaged
    corrupt_rx_rate: float = 0.0         # probability that a host -> board byte is damaged
    drop_rate: float = 0.0               # fraction of board -> host frames not sent
    latency: float = 0.0                 # added delay of board -> host frames [s]
    disconnect_at: Optional[float] = None
    disconnect_for: float = 1.0          # unplugged for this long [s]
    reset_at: Optional[float] = None     # the board reboots at this time
    version: int = PROTOCOL_VERSION      # protocol version the board speaks (VersionSwap)
    garbage: bool = False                # not the board: random bytes, ignores input

    def __post_init__(self) -> None:
        for name in ('corrupt_rate', 'corrupt_rx_rate', 'drop_rate'):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f'FaultSpec.{name} = {getattr(self, name)} must be in [0, 1]')
        if self.latency < 0 or self.disconnect_for < 0:
            raise ValueError('FaultSpec.latency and disconnect_for must be >= 0 s')
        if not 0 <= self.version <= 255:
            raise ValueError(f'FaultSpec.version = {self.version} must be a byte')


@dataclass(frozen=True)
class EmulatorConfig:
    """The emulated robot and the program's outputs."""

    speed: float = 1.0                   # start on the gait table's gait at this speed [m/s]
    seed: int = 0
    link: Optional[str] = None           # stable symlink to the pty slave
    truth_log: Optional[str] = None      # CSV of the ground truth
    truth_period: float = 0.005          # [s]
    duration: Optional[float] = None     # stop after this wall time [s] (None: until stopped)
    hold_until_armed: bool = True
    control_dt: float = 0.001
    watchdog: float = 0.2                # the board's default host watchdog [s] (CONFIG may change it)
    time_scale: float = 1.0              # board seconds per wall second (< 1: slow-motion HIL)
    physics: bool = True                 # False: motors unplugged (sensors frozen, no MuJoCo step)
    clock_offset: float = 0.0            # the board's clock reads this much at its first period [s]
    clock_drift: float = 0.0             # its crystal's error: board seconds per host second - 1
    clock_log: Optional[str] = None      # CSV of (board time, host monotonic time of that period) every 0.1 s

    def __post_init__(self) -> None:
        if not 0.01 <= self.time_scale <= 1.0:
            raise ValueError(f'EmulatorConfig.time_scale = {self.time_scale} must be in [0.01, 1]')
        if not (0.0 <= self.clock_offset <= 1e6 and abs(self.clock_drift) <= 1e-3):
            raise ValueError(f'EmulatorConfig: clock_offset = {self.clock_offset} must be in [0, 1e6] s and '
                             f'clock_drift = {self.clock_drift} in [-1e-3, 1e-3]')


class WireFaults:
    """Drops, corruption and latency of the bytes on the wire."""

    def __init__(self, spec: FaultSpec, rng: np.random.Generator):
        self.spec = spec
        self.rng = rng
        self.queue: List[tuple] = []     # (due time, bytes)
        self.frames_dropped = 0
        self.bytes_corrupted = 0

    def corrupt(self, data: bytes, rate: float) -> bytes:
        """``data`` with each byte damaged (XOR with a random nonzero byte) with probability ``rate``."""
        if rate <= 0.0 or not data:
            return data
        hit = self.rng.random(len(data)) < rate
        if not hit.any():
            return data
        arr = np.frombuffer(data, np.uint8).copy()
        arr[hit] ^= self.rng.integers(1, 256, int(hit.sum()), dtype=np.uint8)
        self.bytes_corrupted += int(hit.sum())
        return arr.tobytes()

    def outgoing(self, frame: bytes, now: float) -> None:
        """Queue a board -> host frame (maybe dropped, corrupted, delayed)."""
        if self.spec.drop_rate > 0.0 and self.rng.random() < self.spec.drop_rate:
            self.frames_dropped += 1
            return
        self.queue.append((now + self.spec.latency, self.corrupt(frame, self.spec.corrupt_rate)))

    def due(self, now: float) -> bytes:
        """The bytes to write now."""
        if not self.queue:
            return b''
        n = 0
        while n < len(self.queue) and self.queue[n][0] <= now + 1e-9:
            n += 1
        out = b''.join(data for _, data in self.queue[:n])
        del self.queue[:n]
        return out


def board_frames(data: bytes) -> List[bytes]:
    """The frames (0x00, COBS, 0x00) in the board's TX bytes, which are whole frames back to back."""
    return [DELIMITER + chunk + DELIMITER for chunk in data.split(DELIMITER) if chunk]


class VersionSwap:
    """A board of protocol ``version``, made of the C board, which speaks only :data:`PROTOCOL_VERSION`.

    The firmware's frame decoder expects, and its encoder writes, LLS_PROTOCOL_VERSION (a constant of
    firmware/src/board.c). Between it and the wire this swaps the version byte ``version`` <->
    PROTOCOL_VERSION in every intact frame (COBS decodes, CRC matches; the CRC is recomputed):
    every frame the board sends carries ``version``, a host frame of ``version`` reaches the board as
    its own, and a host frame of PROTOCOL_VERSION reaches it as a foreign version (refused and counted
    by the board under 'version', as a board of another version does). A damaged frame, or one of a
    third version, passes unchanged. Host bytes are held only while their frame is incomplete.
    """

    def __init__(self, version: int):
        self.version = version
        self._partial = bytearray()     # the host's frame under way, until its delimiter
        self._passing = False           # an over-long run: passed on as it comes, to the next delimiter

    def swap(self, chunk: bytes) -> bytes:
        """One encoded frame (between delimiters) with its version byte swapped, if it is intact."""
        if len(chunk) > MAX_ENCODED:
            return chunk
        try:
            raw = cobs.decode(chunk)
        except cobs.DecodeError:
            return chunk
        if len(raw) < HEADER.size + CRC.size:
            return chunk
        body, (crc_value,) = raw[:-CRC.size], CRC.unpack(raw[-CRC.size:])
        if crc32(body) != crc_value or body[0] not in (self.version, PROTOCOL_VERSION):
            return chunk
        body = bytes([PROTOCOL_VERSION if body[0] == self.version else self.version]) + body[1:]
        return cobs.encode(body + CRC.pack(crc32(body)))

    def from_board(self, frames: bytes) -> bytes:
        """Whole frames the board sends, in ``version``."""
        return DELIMITER.join(self.swap(chunk) for chunk in frames.split(DELIMITER))

    def to_board(self, data: bytes) -> bytes:
        """What the host sent, as the board gets it (the tail of an unfinished frame held back)."""
        out = bytearray()
        chunks = bytes(data).split(DELIMITER)
        tail = chunks.pop()
        for chunk in chunks:
            if self._passing:
                self._passing = False
                out += chunk
            else:
                out += self.swap(bytes(self._partial) + chunk)
                self._partial.clear()
            out += DELIMITER
        if self._passing:
            out += tail
        else:
            self._partial += tail
            if len(self._partial) > MAX_ENCODED:        # no frame: the board's decoder skips it
                out += self._partial
                self._partial.clear()
                self._passing = True
        return bytes(out)

    def reset(self) -> None:
        """Drop a held partial frame (the port was closed)."""
        self._partial.clear()
        self._passing = False


class TruthLog:
    """Ground truth of the emulated robot as CSV (the HIL test's speed reference).

    Rows are formatted as they come and written a block at a time (one
    ``write`` per ``block`` rows, about a second: a copy into the page cache,
    not a write per 1 ms period), so a long soak keeps its memory flat.
    """

    COLUMNS = ('board_time', 'sim_time', 'x', 'y', 'yaw', 'vx', 'vy', 'armed', 'stance')

    def __init__(self, path: Optional[str], period: float, block: int = 200):
        self.period = period
        self.block = block
        self.next_t = 0.0
        self._pending: List[str] = []
        self._file = None
        if path is not None:
            self._file = open(path, 'w', newline='')
            self._file.write(','.join(self.COLUMNS) + '\n')

    def maybe_write(self, board_time: float, sim: RobotSim, armed: bool) -> None:
        if self._file is None or board_time + 1e-9 < self.next_t:
            return
        self.next_t = board_time + self.period
        g = sim.ground_truth()
        self._pending.append(f'{board_time:.4f},{g.time:.4f},{g.position[0]:.5f},{g.position[1]:.5f},'
                             f'{g.yaw:.5f},{g.velocity[0]:.5f},{g.velocity[1]:.5f},{int(armed)},'
                             f'{g.stance or ""}\n')
        if len(self._pending) >= self.block:
            self._flush()

    def _flush(self) -> None:
        self._file.write(''.join(self._pending))
        self._pending.clear()

    @staticmethod
    def gait(path) -> tuple:
        """(strides, mean speed [m/s], robot time [s]) of the armed part of a written log.

        The speed is over whole steps after the first two strides (nan with fewer than 8 steps).
        """
        with open(path, newline='') as fh:
            rows = [r for r in csv.DictReader(fh) if r['armed'] == '1']
        t = np.array([float(r['sim_time']) for r in rows])
        xy = np.array([[float(r['x']), float(r['y'])] for r in rows])
        stance = [r['stance'] for r in rows]
        changes = [i for i in range(1, len(stance)) if stance[i] != stance[i - 1]]
        robot_time = float(t[-1] - t[0]) if len(t) else 0.0
        if len(changes) < 8:
            return len(changes) // 2, float('nan'), robot_time
        i0, i1 = changes[4], changes[-1]
        return len(changes) // 2, float(np.hypot(*(xy[i1] - xy[i0])) / (t[i1] - t[i0])), robot_time

    def close(self) -> None:
        if self._file is None:
            return
        self._flush()
        self._file.close()
        self._file = None


class BoardEmulator:
    """The emulated board on a pty (see the module docstring)."""

    def __init__(self, config: EmulatorConfig = EmulatorConfig(), faults: FaultSpec = FaultSpec(),
                 log: Callable[[str], None] = print):
        self.config = config
        self.faults = faults
        self.log = log
        self.rng = np.random.default_rng(config.seed)
        self.wire = WireFaults(faults, self.rng)
        self.port = PtyPort(config.link)
        # The board, booted at board time 0 (its BOARD_INFO queued); ValueError for parameters it refuses.
        self.firmware = BoardFirmware(watchdog=config.watchdog, control_dt=config.control_dt)
        self.version = VersionSwap(faults.version) if faults.version != PROTOCOL_VERSION else None
        self.monitor = FrameDecoder(version=faults.version)   # the summary's counts of what the host sent
        self.sim = RobotSim(seed=config.seed)
        gait = GaitTable.default().lookup(config.speed)
        self.sim.reset(config.seed, InitialState.from_gait(gait, stance='left'))
        self.resolution = self.sim.encoders.resolution
        self._frozen = None if config.physics else self.sim.sensors()
        self.truth = TruthLog(config.truth_log, config.truth_period)
        self.held = config.hold_until_armed
        self.ticks = 0
        self.overruns = 0
        self.received = Counter()            # valid host frames by message type (the wire monitor's)
        self._was_armed = False
        self._reconnect_at: Optional[float] = None
        self._reset_done = False
        self._disconnect_done = False
        self.disarmed_commands_wall: List[float] = []     # first and last wall time a command found it disarmed
        self._running = True
        self.wire_time = 0.0

    # ------------------------------------------------------------ program
    def run(self) -> None:
        """Open the pty and serve at 1 kHz until :meth:`stop` or the duration."""
        gc.collect()
        gc.freeze()        # the model, tables and modules are never garbage: keep collections short
        self.port.open()
        where = f'{self.port.slave_path}' + (f' (link {self.config.link})' if self.config.link else '')
        self.log(f'board emulator: serving on {where}')
        dt = self.config.control_dt
        wall_dt = dt / self.config.time_scale / (1.0 + self.config.clock_drift)   # a fast crystal: shorter periods
        clock_log = open(self.config.clock_log, 'w') if self.config.clock_log else None
        start = time.monotonic()
        k = 0
        held_ticks = 0
        try:
            while self._running:
                if self.config.duration is not None and k * dt >= self.config.duration:
                    break
                if clock_log is not None and k % 100 == 0:
                    # the board instant of this period and the host time it was due at (the truth the
                    # host's board clock estimate is tested against)
                    clock_log.write(f'{self.config.clock_offset + (k - held_ticks) * dt:.6f},'
                                    f'{start + k * wall_dt:.6f}\n')
                self.tick((k - held_ticks) * dt)
                held_ticks += int(self.held)
                k += 1
                delay = start + k * wall_dt - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                elif delay < -MAX_LAG_PERIODS * wall_dt:
                    # The emulator was descheduled (a board never is: it has its own processor):
                    # the board's clock (and the physics) pause rather than catch up. Catching up
                    # runs the missed periods back to back, faster than any host can answer, and
                    # 20 of them look like a silent host to the watchdog (a 40 ms stall at time
                    # scale 0.5 tripped it).
                    self.overruns += 1
                    if delay < -LOG_LAG:
                        self.log(f'board emulator: {-delay * 1e3:.0f} ms late at t={k * dt:.3f} s: '
                                 f'the board clock pauses for that long')
                    start -= delay
        finally:
            if clock_log is not None:
                clock_log.close()
            self.close()

    def stop(self) -> None:
        self._running = False

    def close(self) -> None:
        self.port.close()
        self.truth.close()
        stats = self.monitor.stats
        self.log(f'board emulator: stopped after {self.ticks} ticks ({self.overruns} pauses of the board clock), '
                 f'{stats.frames} frames received, {stats.bad_total} bad, '
                 f'{self.wire.frames_dropped} sent frames dropped, {self.wire.bytes_corrupted} bytes corrupted')
        self.log('board emulator: board counters since boot: '
                 + ', '.join(f'{k} {v}' for k, v in self.firmware.health().items()))
        self.log('board emulator: received ' + (', '.join(f'{k} {v}' for k, v in sorted(self.received.items()))
                                                 or 'nothing'))
        if self.disarmed_commands_wall:
            w, n = self.disarmed_commands_wall, sum(v for k, v in self.received.items() if '(disarmed)' in k)
            self.log(f'board emulator: {n} commands arrived while disarmed, wall {w[0]:.4f} to {w[-1]:.4f}')

    # ------------------------------------------------------------ one period
    def tick(self, now: float) -> None:
        """One 1 ms period at board clock ``now`` [s]."""
        self.ticks += 1
        self.wire_time = self.ticks * self.config.control_dt     # emulator time, held or not
        self.scheduled_faults(now)
        if self.faults.garbage:
            self.port.write(self.rng.bytes(64))
            self.port.read()
            return
        self.receive(now)
        reading = self._frozen if self._frozen is not None else self.sim.sensors()
        counts = np.rint(reading.position / self.resolution).astype(np.int64).tolist()
        _, torque = self.firmware.control(now + self.config.clock_offset, counts,
                                          (reading.contacts['left'], reading.contacts['right']), reading.yaw_rate)
        status = self.firmware.status()
        armed = bool(status.armed)
        if armed != self._was_armed:
            self.log_arming(now, status)
        if armed:
            self.held = False
        self.sim.motors_enabled = armed
        if self.config.physics:
            self.sim.apply_impedance(JointImpedance(n, effort=t) for n, t in zip(MOTOR_NAMES, torque))
        self.send(self.firmware.tx_take())
        self.port.write(self.wire.due(self.wire_time))
        if self.config.physics and not self.held:
            self.sim.step(1)
        self.truth.maybe_write(now, self.sim, armed)

    def receive(self, now: float) -> None:
        """The host's bytes since the last period, through the wire's damage, to the board."""
        data = self.port.read()
        if not data:
            return
        data = self.wire.corrupt(data, self.faults.corrupt_rx_rate)
        packets = self.monitor.feed(data)
        if packets:
            armed = self.firmware.armed
            for packet in packets:
                name = type(packet.message).__name__
                self.received[name] += 1
                if name in ('Impedance', 'Current') and not armed:
                    self.received[f'{name}(disarmed)'] += 1
                    self.disarmed_commands_wall[1:] = [time.time()]
        if self.version is not None:
            data = self.version.to_board(data)
        self.firmware.receive_bytes(data, now + self.config.clock_offset)

    def log_arming(self, now: float, status) -> None:
        """Say when the motors go on or off (board time, and wall time for the tests)."""
        self._was_armed = bool(status.armed)
        names = ','.join(f.name for f in Fault if f and status.faults & f) or 'none'
        self.log(f'board emulator: {"ARMED" if self._was_armed else "DISARMED"} at t={now:.4f} s '
                 f'(wall {time.time():.4f}; faults {names}; last heartbeat at t={status.last_heartbeat_at:.4f} s)')

    def send(self, data: bytes) -> None:
        """The board's TX bytes onto the wire, frame by frame (each may be dropped, damaged, delayed)."""
        for frame in board_frames(data):
            if self.version is not None:
                frame = self.version.from_board(frame)
            self.wire.outgoing(frame, self.wire_time)

    def scheduled_faults(self, now: float) -> None:
        """Reset and disconnect at their emulator times; ``now`` is the board clock."""
        f, t = self.faults, self.wire_time
        if f.reset_at is not None and not self._reset_done and t >= f.reset_at:
            self._reset_done = True
            self.log(f'board emulator: board reset at t={now:.3f} s (wall {time.time():.4f})')
            self.firmware.boot(now)          # the firmware reboots: its state gone, a BOARD_INFO queued
        if f.disconnect_at is not None and not self._disconnect_done and t >= f.disconnect_at:
            self._disconnect_done = True
            self._reconnect_at = t + f.disconnect_for
            self.log(f'board emulator: disconnected at t={t:.3f} s (wall {time.time():.4f}) for {f.disconnect_for:g} s')
            self.port.close()
            self.monitor.reset()
            if self.version is not None:
                self.version.reset()
        if self._reconnect_at is not None and t >= self._reconnect_at:
            self._reconnect_at = None
            self.port.open()
            self.log(f'board emulator: reconnected at t={t:.3f} s (wall {time.time():.4f}) on {self.port.slave_path}')

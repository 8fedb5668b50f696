"""Processor in the loop (PIL): the board's own binary under QEMU is the board, MuJoCo its robot.

:class:`QemuBoard` starts ``qemu-system-arm -machine mps2-an500`` with the
firmware's PIL build (``lls_mps2_an500_pil.elf``, firmware/port/mps2_an500):
its UART0, the host link, on a pty behind a stable symlink (``--link``, like
the emulator's: ``scripts/run_stack.sh --backend serial --port LINK``), and
the plant link, on which the sensors come in and the motor currents go out,
on one of :data:`CHANNELS`:

* ``eth`` (default): the board's LAN9118 Ethernet controller on a Unix
  datagram socket (QEMU ``-netdev dgram``), one frame per packet;
* ``uart1-socket`` / ``uart1-pty``: its UART1 on a Unix stream socket or a pty.

Both carry the same frames. UART1 is the obvious channel and does not hold
1 kHz here: QEMU hands the CMSDK UART one received byte per round trip
between its main loop and the vCPU thread (the UART holds one byte and QEMU
offers the next only after the guest has read it), 24 us per received byte
and 6 us per sent one on this machine, so a period's 40 + 48 bytes take
1.3-1.7 ms. A packet costs one such round trip: the period's round trip over
Ethernet is 110-120 us (docs/hardware.md, "Processor in the loop").

:class:`PilHarness` is the plant: each period it samples the robot's sensors
(:class:`RobotSim`: encoder counts from the quantised joint angles, the foot
switches, the gyro), sends them as one SENSOR frame, waits for the board's
ACTUATOR frame (the four winding currents), applies ``current x torque_gain``
as the joint torques for the next period (a zero-order hold, as the board's
current loop does; the gain is the float32 the host's CONFIG gives the board,
so the torque is the board's own) and steps the physics one period. The
frame *is* the board's 1 kHz tick and its clock the board's time
(pil_frames.h): board and plant run in lockstep, period for period (the board
never waits for the host, only for the plant), and the harness paces the
frames to the wall clock at ``time_scale`` (1.0: real time; lower for a
machine that cannot hold 1 kHz: the board clock then runs that much slower,
and so does the host's whole view of time, as with the emulator's
``--time-scale``).

As the emulator does, the robot starts on the gait table's gait and is held
there (physics and board clock stopped, frames still flowing) until the
board first drives its outputs (the first ARM); a frame more than two
periods late pauses the board clock rather than catching up.

Frame format (little-endian; COBS(body + CRC-32) + 0x00; the C side is
``firmware/port/mps2_an500/pil_frames.h``; on Ethernet each frame is the
payload of one packet of ethertype 0x88B5):

    SENSOR   'S', flags (bit 0/1 left/right switch closed, bit 2 gyro valid), u32 seq,
             u32 clock [periods], i32 counts[4], f64 yaw rate [rad/s]      -> 40 bytes
    ACTUATOR 'A', flags (bit 0 outputs enabled), u32 seq (answered), u32 bad sensor frames,
             f64 currents[4] [A]                                           -> 48 bytes
"""
from __future__ import annotations

import ctypes
import gc
import json
import os
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
import tty
import zlib
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, List, Optional, Sequence

import numpy as np
from cobs import cobs

#: Periods the harness may fall behind the wall clock and catch up; beyond, the board clock pauses.
MAX_LAG_PERIODS = 2
#: Pauses longer than this [s] are logged.
LOG_LAG = 0.02
CONTROL_DT = 0.001

KIND_SENSOR, KIND_ACTUATOR = 0x53, 0x41
SENSOR_LEFT, SENSOR_RIGHT, SENSOR_GYRO = 1, 2, 4
ACTUATOR_ENABLED = 1
SENSOR = struct.Struct('<BBII4id')          # kind, flags, seq, clock, counts[4], yaw rate
ACTUATOR = struct.Struct('<BBII4d')         # kind, flags, seq, bad sensor frames, currents[4]
CRC = struct.Struct('<I')
#: Bytes of a frame: COBS adds one byte to a run shorter than 254, the delimiter one more.
SENSOR_WIRE = SENSOR.size + CRC.size + 2
ACTUATOR_WIRE = ACTUATOR.size + CRC.size + 2
ELF_NAME = 'lls_mps2_an500_pil.elf'
#: QEMU's poll period of a hung-up pty (char-pty.c) [s], and a margin.
PTY_POLL = 1.1
QEMU = 'qemu-system-arm'
#: The plant link (see the module docstring).
CHANNELS = ('eth', 'uart1-socket', 'uart1-pty')
ETHERTYPE = 0x88B5
#: The Ethernet header of the frames to the board: to anyone (the board's MAC is promiscuous), from a
#: locally administered address.
ETH_HEADER = bytes.fromhex('ffffffffffff' '020000000002') + ETHERTYPE.to_bytes(2, 'big')


def encode_sensor(seq: int, clock: int, counts: Sequence[int], left: bool, right: bool,
                  yaw_rate: Optional[float]) -> bytes:
    """One SENSOR frame (ends with its 0x00)."""
    flags = (SENSOR_LEFT if left else 0) | (SENSOR_RIGHT if right else 0) | (SENSOR_GYRO if yaw_rate is not None else 0)
    body = SENSOR.pack(KIND_SENSOR, flags, seq & 0xFFFFFFFF, clock & 0xFFFFFFFF, *counts,
                       0.0 if yaw_rate is None else float(yaw_rate))
    return cobs.encode(body + CRC.pack(zlib.crc32(body))) + b'\x00'


@dataclass(frozen=True)
class Actuator:
    """One ACTUATOR frame: the board's outputs for the period answering SENSOR ``seq``."""

    seq: int
    enabled: bool
    bad_frames: int
    current: tuple


def decode_actuator(chunk: bytes) -> Optional[Actuator]:
    """The ACTUATOR frame of ``chunk`` (the bytes before its 0x00), or None if it is not a valid one."""
    try:
        raw = cobs.decode(chunk)
    except cobs.DecodeError:
        return None
    if len(raw) != ACTUATOR.size + CRC.size or raw[0] != KIND_ACTUATOR:
        return None
    body = raw[:ACTUATOR.size]
    if CRC.unpack_from(raw, ACTUATOR.size)[0] != zlib.crc32(body):
        return None
    _, flags, seq, bad, *current = ACTUATOR.unpack(body)
    return Actuator(seq, bool(flags & ACTUATOR_ENABLED), bad, tuple(current))


def default_elf() -> Path:
    """``$LLS_PIL_ELF``, else ros2_ws/build_firmware/mps2_an500/lls_mps2_an500_pil.elf of the repository
    (``$LLS_ROOT``, set by scripts/env.sh, or the tree this file is in)."""
    if os.environ.get('LLS_PIL_ELF'):
        return Path(os.environ['LLS_PIL_ELF'])
    rel = Path('ros2_ws') / 'build_firmware' / 'mps2_an500' / ELF_NAME
    roots = [Path(os.environ['LLS_ROOT'])] if os.environ.get('LLS_ROOT') else []
    roots += list(Path(__file__).resolve().parents)
    for root in roots:
        if (root / rel).exists():
            return root / rel
    return roots[0] / rel


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM when the harness dies (even by SIGKILL), so no QEMU is left behind."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


PR_SET_PDEATHSIG = 1


def thread_cpu(pid: int) -> dict:
    """CPU seconds of each thread of process ``pid`` by thread name (QEMU's, with debug-threads=on:
    'qemu-system-arm' the main loop, 'CPU 0/TCG' the vCPU; {} if it is gone)."""
    out = {}
    tick = os.sysconf('SC_CLK_TCK')
    try:
        tids = os.listdir(f'/proc/{pid}/task')
    except OSError:
        return out
    for tid in tids:
        try:
            fields = Path(f'/proc/{pid}/task/{tid}/stat').read_text().rsplit(')', 1)[1].split()
            name = Path(f'/proc/{pid}/task/{tid}/comm').read_text().strip()
        except OSError:
            continue
        out[name] = out.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / tick
    return out


class BoardGone(RuntimeError):
    """QEMU exited, or the board stopped answering (a fault halts it)."""


class QemuBoard:
    """qemu-system-arm running the PIL firmware: UART0 on a pty (the host's), the plant link ours.

    ``link``: a stable symlink to the host's pty. We keep the pty's slave open ourselves (never reading
    it), so QEMU sees the line connected from the start, as a board's UART always is (QEMU polls a
    hung-up pty only once a second). ``prefix``: put before the QEMU command (e.g. ``chrt -f 20``).
    """

    def __init__(self, elf: Optional[os.PathLike] = None, link: Optional[str] = None, channel: str = 'eth',
                 qemu: str = QEMU, prefix: Sequence[str] = (), extra_args: Sequence[str] = ()):
        if channel not in CHANNELS:
            raise ValueError(f'channel must be one of {CHANNELS}, not {channel!r}')
        self.channel = channel
        self.elf = Path(elf) if elf is not None else default_elf()
        self.link = link
        self.qemu = qemu
        self.prefix = list(prefix)
        self.extra_args = list(extra_args)
        self.proc: Optional[subprocess.Popen] = None
        self.pty_path = ''
        self._slave: Optional[int] = None         # our hold on the host pty
        self._plant_fd: Optional[int] = None      # uart1-pty
        self.plant: Optional[socket.socket] = None
        self._board_addr = ''                     # eth: QEMU's datagram socket
        self._tmp: Optional[str] = None
        self._log = None
        self._rx = bytearray()

    @property
    def pid(self) -> Optional[int]:
        return self.proc.pid if self.proc is not None else None

    @property
    def host_port(self) -> str:
        """What the host opens: the symlink if there is one, else the pty."""
        return self.link or self.pty_path

    def command(self) -> List[str]:
        return [*self.prefix, self.qemu, '-machine', 'mps2-an500', '-nographic', '-monitor', 'none',
                '-name', 'lls_board_pil,debug-threads=on',
                '-kernel', str(self.elf), '-chardev', 'pty,id=host', '-serial', 'chardev:host']

    def start(self, timeout: float = 20.0) -> None:
        if shutil.which(self.qemu) is None:
            raise FileNotFoundError(f'{self.qemu} not found (apt-get install -y qemu-system-arm)')
        if not self.elf.exists():
            raise FileNotFoundError(f'{self.elf} not found: build it with scripts/build_firmware.sh')
        self._tmp = tempfile.mkdtemp(prefix='lls_pil_')
        cmd = self.command()
        listener = None
        if self.channel == 'eth':
            ours, self._board_addr = os.path.join(self._tmp, 'plant.harness'), os.path.join(self._tmp, 'plant.board')
            self.plant = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
            self.plant.bind(ours)
            cmd += ['-netdev', f'dgram,id=plant,local.type=unix,local.path={self._board_addr},'
                               f'remote.type=unix,remote.path={ours}',
                    '-net', 'nic,netdev=plant,model=lan9118']
        elif self.channel == 'uart1-socket':
            path = os.path.join(self._tmp, 'plant.sock')
            listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            listener.bind(path)
            listener.listen(1)
            listener.settimeout(timeout)
            cmd += ['-chardev', f'socket,id=plant,path={path}', '-serial', 'chardev:plant']
        else:
            cmd += ['-chardev', 'pty,id=plant', '-serial', 'chardev:plant']
        cmd += self.extra_args
        self._log = open(os.path.join(self._tmp, 'qemu.log'), 'w+')
        self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log,
                                     preexec_fn=_die_with_parent)
        try:
            if listener is not None:
                listener.settimeout(timeout)
                try:
                    self.plant, _ = listener.accept()
                except socket.timeout:
                    raise BoardGone(f'QEMU did not connect its UART1 within {timeout:g} s: '
                                    f'{self.qemu_output()!r}') from None
            self.pty_path = self._pty('host', timeout)
            self._slave = self._open_pty(self.pty_path)
            opened = time.monotonic()
            if self.channel == 'uart1-pty':
                self._plant_fd = self._open_pty(self._pty('plant', timeout))
            if self.channel == 'eth':
                self._wait(lambda: os.path.exists(self._board_addr), timeout, 'its Ethernet socket')
            # QEMU reads a pty only once it has seen it connected, and looks at a hung-up one (as its
            # ptys are until we open them) once a second: until then the host's bytes would wait.
            time.sleep(max(0.0, opened + PTY_POLL - time.monotonic()))
        except BaseException:
            self.stop()
            raise
        finally:
            if listener is not None:
                listener.close()
        if self.link:
            tmp = f'{self.link}.tmp{os.getpid()}'
            if os.path.lexists(tmp):
                os.unlink(tmp)
            os.symlink(self.pty_path, tmp)
            os.replace(tmp, self.link)

    def _wait(self, ready: Callable[[], object], timeout: float, what: str):
        deadline = time.monotonic() + timeout
        while True:
            value = ready()
            if value:
                return value
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise BoardGone(f'QEMU gave no {what}: {self.qemu_output()!r}')
            time.sleep(0.01)

    def _pty(self, label: str, timeout: float) -> str:
        """The pty QEMU made for chardev ``label`` (it prints 'char device redirected to PATH (label L)')."""
        pattern = re.compile(rf'char device redirected to (\S+) \(label {label}\)')
        return self._wait(lambda: (pattern.search(self.qemu_output()) or [None, None])[1], timeout,
                          f'pty for chardev {label}')

    @staticmethod
    def _open_pty(path: str) -> int:
        fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(fd)
        return fd

    def qemu_output(self) -> str:
        if self._log is None:
            return ''
        self._log.flush()
        with open(self._log.name) as fh:
            return fh.read()

    def send(self, frame: bytes) -> None:
        """One frame to the board."""
        if self.channel == 'eth':
            try:
                self.plant.sendto(ETH_HEADER + frame, self._board_addr)
            except OSError as err:                    # QEMU's socket is gone
                raise BoardGone(f'the board\'s Ethernet socket: {err}') from None
        elif self._plant_fd is not None:
            os.write(self._plant_fd, frame)
        else:
            self.plant.sendall(frame)

    def _read(self, timeout: float) -> Optional[bytes]:
        if self.channel == 'eth':
            self.plant.settimeout(timeout)
            while True:
                try:
                    packet = self.plant.recv(2048)
                except socket.timeout:
                    return None
                if len(packet) > len(ETH_HEADER) and packet[12:14] == ETH_HEADER[12:14]:
                    return packet[len(ETH_HEADER):]
        if self._plant_fd is not None:
            if not select.select([self._plant_fd], [], [], timeout)[0]:
                return None
            return os.read(self._plant_fd, 4096)
        self.plant.settimeout(timeout)
        try:
            return self.plant.recv(4096)
        except socket.timeout:
            return None

    def receive(self, timeout: float) -> Optional[bytes]:
        """The next frame's bytes from the board (without its 0x00), or None after ``timeout`` [s]."""
        while True:
            end = self._rx.find(0)
            if end >= 0:
                chunk = bytes(self._rx[:end])
                del self._rx[:end + 1]
                if chunk:
                    return chunk
                continue
            data = self._read(timeout)
            if data is None:
                return None
            if not data:
                raise BoardGone(f'QEMU closed UART1 (exit status {self.proc.poll()}): {self.qemu_output()[-500:]!r}')
            self._rx += data

    def stop(self) -> None:
        """Stop QEMU by its PID (SIGTERM, then SIGKILL); remove the symlink, the sockets, the ptys' fds."""
        if self.link and os.path.islink(self.link) and os.readlink(self.link) == self.pty_path:
            os.unlink(self.link)
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)
        for fd in (self._slave, self._plant_fd):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._slave = self._plant_fd = None
        if self.plant is not None:
            self.plant.close()
            self.plant = None
        if self._log is not None:
            self._log.close()
            self._log = None
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None


class Samples:
    """The last ``capacity`` values of a per-period cost [s] (a ring), with the count, sum and max of all."""

    def __init__(self, capacity: int = 120_000):
        self.values = np.zeros(capacity)
        self.n = 0
        self.total = 0.0
        self.max = 0.0

    def add(self, v: float) -> None:
        self.values[self.n % len(self.values)] = v
        self.n += 1
        self.total += v
        if v > self.max:
            self.max = v

    def summary(self) -> dict:
        """Mean, median, p99, max [us] (median and p99 over the last ``capacity``)."""
        if self.n == 0:
            return {}
        kept = self.values[:min(self.n, len(self.values))]
        return {'mean_us': 1e6 * self.total / self.n, 'median_us': 1e6 * float(np.median(kept)),
                'p99_us': 1e6 * float(np.percentile(kept, 99)), 'max_us': 1e6 * self.max, 'periods': self.n}

    def text(self) -> str:
        s = self.summary()
        return ('none' if not s else f'mean {s["mean_us"]:.0f} us, median {s["median_us"]:.0f}, '
                f'p99 {s["p99_us"]:.0f}, max {s["max_us"]:.0f}')


@dataclass(frozen=True)
class PilConfig:
    """The robot, the pace and the outputs of a PIL run."""

    speed: float = 1.0                   # start on the gait table's gait at this speed [m/s]
    seed: int = 0
    link: Optional[str] = None           # stable symlink to the host's pty
    elf: Optional[str] = None            # the PIL firmware (default: default_elf())
    channel: str = 'eth'                 # the plant link (CHANNELS)
    truth_log: Optional[str] = None      # CSV of the ground truth (emulator.TruthLog's columns)
    truth_period: float = 0.005          # [s]
    stats_json: Optional[str] = None     # the per-period costs, written at the end
    duration: Optional[float] = None     # stop after this many periods x 1 ms, held or not [s] (None: until stopped)
    hold_until_armed: bool = True
    time_scale: float = 1.0              # board seconds per wall second
    physics: bool = True                 # False: no MuJoCo step (sensors frozen: the link's cost alone)
    reply_timeout: float = 1.0           # [s of wall time] without an ACTUATOR frame: the board is gone
    qemu_prefix: tuple = ()              # before the QEMU command (e.g. ('chrt', '-f', '20'))

    def __post_init__(self) -> None:
        if not 0.01 <= self.time_scale <= 1.0:
            raise ValueError(f'PilConfig.time_scale = {self.time_scale} must be in [0.01, 1]')
        if self.channel not in CHANNELS:
            raise ValueError(f'PilConfig.channel = {self.channel!r} must be one of {CHANNELS}')


class PilHarness:
    """The plant of the processor-in-the-loop run (see the module docstring)."""

    def __init__(self, config: PilConfig = PilConfig(), log: Callable[[str], None] = print):
        from lls_control.gait_table import GaitTable
        from lls_description.motors import load_motors
        from lls_sim.mujoco_model.robot_sim import InitialState, RobotSim

        from .emulator import TruthLog
        from lls_board.protocol import MOTOR_NAMES

        self.config = config
        self.log = log
        self.board = QemuBoard(config.elf, config.link, config.channel, prefix=config.qemu_prefix)
        self.sim = RobotSim(seed=config.seed)
        self.sim.reset(config.seed, InitialState.from_gait(GaitTable.default().lookup(config.speed), stance='left'))
        self.resolution = self.sim.encoders.resolution
        motors = load_motors()
        self.torque_gain = np.array([float(np.float32(motors.for_joint(n).torque_gain)) for n in MOTOR_NAMES])
        self.truth = TruthLog(config.truth_log, config.truth_period)
        self.held = config.hold_until_armed
        self.enabled = False
        self.seq = 0
        self.clock = 0                   # board periods (stands still while held)
        self.periods = 0                 # periods run (held or not)
        self.overruns = 0                # pauses of the board clock
        self.pauses: list = []           # (board time [s], how late [ms]) of the first 1000
        self.stale_replies = 0           # ACTUATOR frames of an earlier period (the start's handshake)
        self.bad_replies = 0             # frames that were not a valid ACTUATOR
        self.round_trip = Samples()      # SENSOR sent -> ACTUATOR decoded
        self.physics = Samples()         # sensors + torques + one MuJoCo period
        self.busy = Samples()            # the period's whole work (before the sleep)
        self.lateness = Samples()        # how late each period started against its wall time
        self.wall_run = 0.0
        self.cpu_run = 0.0
        self.qemu_cpu: dict = {}          # CPU seconds of QEMU's threads over the run, by thread name
        self._last_reply: Optional[Actuator] = None
        self._running = True
        self._frozen = None if config.physics else self.sim.servo_inputs()

    def stop(self) -> None:
        self._running = False

    @property
    def last_reply(self) -> Optional[Actuator]:
        """The board's latest ACTUATOR frame of a period (None before the first): its outputs now."""
        return self._last_reply

    # ------------------------------------------------------------ program
    def run(self) -> None:
        """Start QEMU, meet the board, serve until :meth:`stop` or the duration; QEMU is stopped at the end."""
        self.board.start()
        try:
            self._handshake()
            self.log(f'board PIL: QEMU pid {self.board.pid} runs {self.board.elf.name}; plant link '
                     f'{self.config.channel}; host link {self.board.pty_path}'
                     + (f' (link {self.config.link})' if self.config.link else '')
                     + f'; time scale {self.config.time_scale:g}')
            self.log(f'board PIL: serving on {self.board.host_port}')
            self._loop()
        except BoardGone as err:
            self.log(f'board PIL: {err}')
            raise
        finally:
            self.close()

    def _handshake(self, timeout: float = 30.0) -> None:
        """Until the board answers: a SENSOR frame every 50 ms (QEMU takes a moment to start its guest,
        and a frame that comes before the plant link is up is lost). Each one the board takes is a
        period at clock 0 with the robot held: the answers to all but the last are dropped later."""
        deadline = time.monotonic() + timeout
        while True:
            self._send_sensors()
            chunk = self.board.receive(0.05)
            if chunk is not None and decode_actuator(chunk) is not None:
                break
            if self.board.proc.poll() is not None or time.monotonic() > deadline:
                raise BoardGone(f'the board never answered ({self.board.qemu_output()[-500:]!r})')
        while (chunk := self.board.receive(0.2)) is not None:   # the late answers to the earlier frames
            self.stale_replies += 1

    def _loop(self) -> None:
        gc.collect()
        gc.freeze()        # the model, tables and modules are never garbage: keep collections short
        wall_dt = CONTROL_DT / self.config.time_scale
        start = began = time.monotonic()
        cpu0 = time.process_time()
        qemu0 = thread_cpu(self.board.pid)
        k = 0
        while self._running:
            if self.config.duration is not None and k * CONTROL_DT >= self.config.duration:
                break
            self.lateness.add(max(0.0, time.monotonic() - (start + k * wall_dt)))
            self.period()
            k += 1
            delay = start + k * wall_dt - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -MAX_LAG_PERIODS * wall_dt:
                # The plant was descheduled: the board's clock (the frames) and the physics pause rather
                # than catch up (back-to-back periods would look like a silent host to the watchdog).
                self.overruns += 1
                if len(self.pauses) < 1000:
                    self.pauses.append((round(self.clock * CONTROL_DT, 4), round(-delay * 1e3, 2)))
                if delay < -LOG_LAG:
                    self.log(f'board PIL: {-delay * 1e3:.0f} ms late at t={self.clock * CONTROL_DT:.3f} s: '
                             f'the board clock pauses for that long')
                start -= delay
        self.wall_run = time.monotonic() - began
        self.cpu_run = time.process_time() - cpu0
        qemu1 = thread_cpu(self.board.pid)
        self.qemu_cpu = {name: qemu1[name] - qemu0.get(name, 0.0) for name in qemu1}

    # ------------------------------------------------------------ one period
    def _send_sensors(self) -> None:
        _, position, contacts, yaw = self._frozen if self._frozen is not None else self.sim.servo_inputs()
        counts = np.rint(np.asarray(position) / self.resolution).astype(np.int64).tolist()
        self.seq += 1
        self.board.send(encode_sensor(self.seq, self.clock, counts, contacts['left'], contacts['right'], yaw))

    def period(self) -> None:
        """One control period: sensors -> board -> currents -> torques -> physics."""
        sim = self.sim
        t0 = time.perf_counter()
        self._send_sensors()
        t1 = time.perf_counter()
        reply = self._reply()
        t2 = time.perf_counter()
        self.periods += 1
        if reply.enabled != self.enabled:
            self.enabled = reply.enabled
            self.log(f'board PIL: {"ARMED" if reply.enabled else "DISARMED"} at t={self.clock * CONTROL_DT:.4f} s '
                     f'(wall {time.time():.4f}; period {self.seq})')
        if reply.enabled:
            self.held = False
        if self.config.physics:
            sim.motors_enabled = reply.enabled
            sim.setpoints.effort[:] = np.asarray(reply.current) * self.torque_gain
            sim.apply_batch(sim.setpoints)
            if not self.held:
                sim.step(1)
        t3 = time.perf_counter()
        self.truth.maybe_write(self.clock * CONTROL_DT, sim, reply.enabled)
        if not self.held:
            self.clock += 1
        self.round_trip.add(t2 - t1)
        self.physics.add((t1 - t0) + (t3 - t2))
        self.busy.add(time.perf_counter() - t0)

    def _reply(self) -> Actuator:
        while True:
            chunk = self.board.receive(self.config.reply_timeout)
            if chunk is None:
                status = self.board.proc.poll()
                raise BoardGone(f'no ACTUATOR frame for period {self.seq} within {self.config.reply_timeout:g} s '
                                f'(QEMU {"exited " + str(status) if status is not None else "running: the board halted?"})')
            reply = decode_actuator(chunk)
            if reply is None:
                self.bad_replies += 1
            elif reply.seq == self.seq:
                self._last_reply = reply
                return reply
            else:
                self.stale_replies += 1

    # ------------------------------------------------------------ end
    def stats(self) -> dict:
        cfg = self.config
        return {
            'config': {k: v for k, v in asdict(cfg).items() if k != 'qemu_prefix'},
            'periods': self.periods, 'stepped': self.clock, 'pauses': self.overruns, 'pauses_at': self.pauses,
            'bad_replies': self.bad_replies, 'stale_replies': self.stale_replies,
            'board_bad_sensor_frames': self._last_reply.bad_frames if self._last_reply else None,
            'round_trip': self.round_trip.summary(), 'physics': self.physics.summary(),
            'busy': self.busy.summary(), 'lateness': self.lateness.summary(),
            'wall': self.wall_run, 'harness_cpu': self.cpu_run, 'qemu_cpu': self.qemu_cpu,
            # the board clock's pace against the wall clock's at the time scale (1: it never paused)
            'pace': (self.periods * CONTROL_DT / (self.wall_run * cfg.time_scale)) if self.wall_run > 0 else None,
        }

    def close(self) -> None:
        self.board.stop()
        self.truth.close()
        self.log(f'board PIL: stopped after {self.periods} periods ({self.clock} stepped, {self.overruns} pauses '
                 f'of the board clock), {self.bad_replies} bad and {self.stale_replies} stale ACTUATOR frames; '
                 f'QEMU (pid {self.board.pid}) stopped')
        budget = CONTROL_DT / self.config.time_scale * 1e6
        self.log(f'board PIL: round trip per period (SENSOR out -> ACTUATOR back): {self.round_trip.text()}')
        self.log(f'board PIL: physics per period (sensors, torques, MuJoCo): {self.physics.text()}')
        self.log(f'board PIL: busy per period: {self.busy.text()} (the period is {budget:.0f} us)')
        if self.wall_run > 0:
            qemu = ', '.join(f'{name} {100 * t / self.wall_run:.0f} %' for name, t in sorted(self.qemu_cpu.items())
                             if t > 0.005 * self.wall_run)
            self.log(f'board PIL: CPU (of one core): harness {100 * self.cpu_run / self.wall_run:.0f} %; '
                     f'QEMU threads: {qemu or "?"}')
        if self.config.stats_json:
            Path(self.config.stats_json).write_text(json.dumps(self.stats(), indent=1))

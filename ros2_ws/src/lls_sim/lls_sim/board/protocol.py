"""Messages of the board's serial protocol (docs/serial_protocol.md) and their byte layouts.

A frame body is a 4-byte header (version, type, sequence number) followed by
the fixed little-endian payload of its type. :func:`pack_body` builds a body
from a message and a sequence number, :func:`parse_body` is its inverse and
names what is wrong with a body instead of raising. CRC and COBS framing are
in :mod:`.framing`.

Units on the wire: angles as encoder counts at the motor shaft (quadrature),
rates in counts/s, setpoints at the joint (gearhead output) in rad, rad/s,
N m, N m/rad, N m s/rad; currents in A; times in microseconds.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from enum import IntEnum, IntFlag
from typing import ClassVar, Optional, Tuple, Union

PROTOCOL_VERSION = 1
NUM_MOTORS = 4
#: Motor channel order on the link (one board per leg: channels 0-1 left, 2-3 right).
MOTOR_NAMES = ('left_hip', 'left_crank', 'right_hip', 'right_crank')
ALL_MOTORS = (1 << NUM_MOTORS) - 1

HEADER = struct.Struct('<BBH')           # version, type, sequence number
SEQ_MODULO = 1 << 16
TIME_US_MASK = (1 << 32) - 1     # 32-bit board times (command sample times) wrap after 71 min


class MsgType(IntEnum):
    """Message type byte; host -> board below 0x80, board -> host from 0x80."""

    HELLO = 0x01
    HEARTBEAT = 0x02
    ARM = 0x03
    CONFIG = 0x04
    IMPEDANCE = 0x05
    CURRENT = 0x06
    STATE = 0x81
    BOARD_INFO = 0x82


class Fault(IntFlag):
    """Fault flags in every state frame (sticky until the next accepted ARM, except where noted)."""

    NONE = 0
    WATCHDOG = 0x0001         # armed and no valid command for the watchdog time: motors off
    RESET = 0x0002            # the board (re)booted: must be configured and armed
    CURRENT_LIMIT = 0x0004    # a setpoint was clipped to the current limit (last period only)
    RX_ERROR = 0x0008         # a bad frame was received (last period only)
    NOT_CONFIGURED = 0x0010   # ARM refused: no CONFIG since boot
    HOST_DISARM = 0x0020      # disarmed by the host's ARM(disarm) (informational)


class Status(IntFlag):
    """Status bits of a state frame."""

    NONE = 0
    ARMED = 0x01
    CONFIGURED = 0x02
    CURRENT_MODE = 0x04       # the last command was a CURRENT command


class ArmAction(IntEnum):
    DISARM = 0
    ARM = 1


def _floats(values, n: int = NUM_MOTORS) -> Tuple[float, ...]:
    values = tuple(float(v) for v in values)
    if len(values) != n:
        raise ValueError(f'expected {n} values (one per motor), got {len(values)}')
    return values


@dataclass(frozen=True)
class Hello:
    """Host -> board: start of a session; the board answers BOARD_INFO."""

    TYPE: ClassVar[MsgType] = MsgType.HELLO
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<I')
    host_time_us: int = 0

    def payload(self) -> bytes:
        return self.LAYOUT.pack(self.host_time_us & 0xFFFFFFFF)

    @classmethod
    def from_payload(cls, data: bytes) -> 'Hello':
        return cls(*cls.LAYOUT.unpack(data))


@dataclass(frozen=True)
class Heartbeat:
    """Host -> board: the host is alive (does not feed the motor watchdog)."""

    TYPE: ClassVar[MsgType] = MsgType.HEARTBEAT
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<I')
    host_time_us: int = 0

    def payload(self) -> bytes:
        return self.LAYOUT.pack(self.host_time_us & 0xFFFFFFFF)

    @classmethod
    def from_payload(cls, data: bytes) -> 'Heartbeat':
        return cls(*cls.LAYOUT.unpack(data))


@dataclass(frozen=True)
class Arm:
    """Host -> board: arm (clears the faults, starts the watchdog) or disarm (motors off)."""

    TYPE: ClassVar[MsgType] = MsgType.ARM
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<B')
    action: int = ArmAction.DISARM

    def payload(self) -> bytes:
        return self.LAYOUT.pack(int(self.action))

    @classmethod
    def from_payload(cls, data: bytes) -> 'Arm':
        return cls(*cls.LAYOUT.unpack(data))


@dataclass(frozen=True)
class MotorConfig:
    """One motor channel: quadrature counts per motor turn, gear ratio, current limit [A],
    joint torque per winding current N eta k_t [N m/A]."""

    counts_per_rev: int
    gear_ratio: float
    current_limit: float
    torque_gain: float

    @property
    def rad_per_count(self) -> float:
        """Joint angle of one encoder count [rad]."""
        return 2.0 * 3.141592653589793 / (self.counts_per_rev * self.gear_ratio)


@dataclass(frozen=True)
class Config:
    """Host -> board: watchdog time [ms] and the motor channels' parameters."""

    TYPE: ClassVar[MsgType] = MsgType.CONFIG
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<H' + 'Ifff' * NUM_MOTORS)
    watchdog_ms: int
    motors: Tuple[MotorConfig, ...]

    def payload(self) -> bytes:
        flat = []
        for m in self.motors:
            flat += [int(m.counts_per_rev), m.gear_ratio, m.current_limit, m.torque_gain]
        return self.LAYOUT.pack(int(self.watchdog_ms), *flat)

    @classmethod
    def from_payload(cls, data: bytes) -> 'Config':
        v = cls.LAYOUT.unpack(data)
        motors = tuple(MotorConfig(*v[1 + 4 * i:5 + 4 * i]) for i in range(NUM_MOTORS))
        return cls(v[0], motors)


@dataclass(frozen=True)
class Impedance:
    """Host -> board: impedance setpoints of the channels in ``mask`` (bit i = channel i).

    The board runs tau = kp (q_des(t) - q) + kd (qd_des - qd) + tau_ff at 1 kHz
    on the latest setpoint of each channel; channels not in the mask keep theirs.
    ``sample_time_us`` is the board time [us, modulo 2^32] of the STATE sample
    the setpoints were computed from: the board advances the position along the
    velocity to its own sample time, q_des(t) = q_des + qd_des (t - sample time)
    (at most the watchdog time), so a setpoint that spent one or more periods in
    flight is executed as it was meant for that time.
    """

    TYPE: ClassVar[MsgType] = MsgType.IMPEDANCE
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<BI' + 'fffff' * NUM_MOTORS)
    mask: int
    sample_time_us: int
    position: Tuple[float, ...]
    velocity: Tuple[float, ...]
    effort: Tuple[float, ...]
    kp: Tuple[float, ...]
    kd: Tuple[float, ...]

    def payload(self) -> bytes:
        flat = []
        for i in range(NUM_MOTORS):
            flat += [self.position[i], self.velocity[i], self.effort[i], self.kp[i], self.kd[i]]
        return self.LAYOUT.pack(self.mask & ALL_MOTORS, self.sample_time_us & TIME_US_MASK, *flat)

    @classmethod
    def from_payload(cls, data: bytes) -> 'Impedance':
        v = cls.LAYOUT.unpack(data)
        cols = [tuple(v[2 + k::5][:NUM_MOTORS]) for k in range(5)]
        return cls(v[0], v[1], *cols)


def age_us(now_us: int, sample_time_us: int) -> int:
    """How long before ``now_us`` the (32-bit, wrapping) ``sample_time_us`` was [us]; 0 if it is ahead."""
    age = (now_us - sample_time_us) & TIME_US_MASK
    return 0 if age >= 1 << 31 else age


@dataclass(frozen=True)
class Current:
    """Host -> board: winding current setpoints [A] of the channels in ``mask`` (no feedback law)."""

    TYPE: ClassVar[MsgType] = MsgType.CURRENT
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<B' + 'f' * NUM_MOTORS)
    mask: int
    current: Tuple[float, ...]

    def payload(self) -> bytes:
        return self.LAYOUT.pack(self.mask & ALL_MOTORS, *self.current)

    @classmethod
    def from_payload(cls, data: bytes) -> 'Current':
        v = cls.LAYOUT.unpack(data)
        return cls(v[0], tuple(v[1:]))


@dataclass(frozen=True)
class State:
    """Board -> host, every 1 ms: the board's sensors and status."""

    TYPE: ClassVar[MsgType] = MsgType.STATE
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<QHHHBBH' + 'iff' * NUM_MOTORS)
    board_time_us: int
    last_command_seq: int          # sequence number of the last command applied (0xFFFF... see doc)
    last_rx_seq: int               # sequence number of the last valid host frame of any type
    faults: int
    status: int
    contacts: int                  # bit 0 left foot, bit 1 right foot
    rx_bad_frames: int             # bad frames received by the board (wraps at 2^16)
    counts: Tuple[int, ...]
    rate: Tuple[float, ...]        # counts/s
    current: Tuple[float, ...]     # A

    def payload(self) -> bytes:
        flat = []
        for i in range(NUM_MOTORS):
            flat += [int(self.counts[i]), self.rate[i], self.current[i]]
        return self.LAYOUT.pack(self.board_time_us, self.last_command_seq & 0xFFFF,
                                self.last_rx_seq & 0xFFFF, self.faults & 0xFFFF, self.status & 0xFF,
                                self.contacts & 0xFF, self.rx_bad_frames & 0xFFFF, *flat)

    @classmethod
    def from_payload(cls, data: bytes) -> 'State':
        v = cls.LAYOUT.unpack(data)
        motors = v[7:]
        return cls(*v[:7], tuple(motors[0::3]), tuple(motors[1::3]), tuple(motors[2::3]))

    @property
    def armed(self) -> bool:
        return bool(self.status & Status.ARMED)


@dataclass(frozen=True)
class BoardInfo:
    """Board -> host: answer to HELLO, and sent once after every boot."""

    TYPE: ClassVar[MsgType] = MsgType.BOARD_INFO
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<HBBHI')
    firmware_version: int
    motor_count: int
    board_id: int
    watchdog_ms: int
    boot_count: int

    def payload(self) -> bytes:
        return self.LAYOUT.pack(self.firmware_version, self.motor_count, self.board_id,
                                self.watchdog_ms, self.boot_count)

    @classmethod
    def from_payload(cls, data: bytes) -> 'BoardInfo':
        return cls(*cls.LAYOUT.unpack(data))


Message = Union[Hello, Heartbeat, Arm, Config, Impedance, Current, State, BoardInfo]
MESSAGE_CLASSES = {cls.TYPE: cls for cls in (Hello, Heartbeat, Arm, Config, Impedance, Current,
                                             State, BoardInfo)}
HOST_TO_BOARD = frozenset(t for t in MsgType if t < 0x80)
BOARD_TO_HOST = frozenset(t for t in MsgType if t >= 0x80)


@dataclass(frozen=True)
class Packet:
    """A decoded frame: its sequence number and message."""

    seq: int
    message: Message
    version: int = PROTOCOL_VERSION


@dataclass(frozen=True)
class ParseResult:
    """:func:`parse_body`'s answer: a packet, or the cause of the rejection."""

    packet: Optional[Packet] = None
    cause: str = ''                 # '' when valid; else 'short', 'version', 'type', 'length'
    version: Optional[int] = field(default=None)   # the version byte seen (for 'version')


def pack_body(message: Message, seq: int, version: int = PROTOCOL_VERSION) -> bytes:
    """Header + payload of ``message`` (no CRC, no COBS)."""
    return HEADER.pack(version & 0xFF, int(message.TYPE), seq % SEQ_MODULO) + message.payload()


def parse_body(body: bytes) -> ParseResult:
    """Header + payload -> packet, or the rejection cause; never raises."""
    if len(body) < HEADER.size:
        return ParseResult(cause='short')
    version, type_byte, seq = HEADER.unpack_from(body)
    if version != PROTOCOL_VERSION:
        return ParseResult(cause='version', version=version)
    cls = MESSAGE_CLASSES.get(type_byte)
    if cls is None:
        return ParseResult(cause='type')
    payload = body[HEADER.size:]
    if len(payload) != cls.LAYOUT.size:
        return ParseResult(cause='length')
    return ParseResult(packet=Packet(seq, cls.from_payload(payload), version))


def seq_delta(new: int, old: int) -> int:
    """Frames from ``old`` to ``new`` modulo 2^16 (1 = consecutive)."""
    return (new - old) % SEQ_MODULO

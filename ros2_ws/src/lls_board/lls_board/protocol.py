"""Messages of the board's serial protocol (docs/serial_protocol.md) and their byte layouts.

A frame body is a 4-byte header (version, type, sequence number) followed by
the fixed little-endian payload of its type. :func:`pack_body` builds a body
from a message and a sequence number, :func:`parse_body` is its inverse and
names what is wrong with a body instead of raising. CRC and COBS framing are
in :mod:`.framing`.

Units on the wire: angles as encoder counts at the motor shaft (quadrature),
rates in counts/s, setpoints at the joint (gearhead output) in rad, rad/s,
N m, N m/rad, N m s/rad; currents in A; times in microseconds. Version 2
carries the leg servo's plans (:class:`StancePlanMsg`, :class:`SwingPlanMsg`,
float64 fields in SI units and radians, exactly the host's values), its
configuration (:class:`Config`), its contact events (:class:`ContactEvent`)
and its verdict on each plan (:class:`PlanAck`).
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from enum import IntEnum, IntFlag
from typing import ClassVar, Optional, Tuple, Union

from lls_control.contact_events import DebounceParams, EventKind, LegEvent
from lls_control.crank_servo import CrankGains
from lls_control.leg_plans import Plan, PlanReject, StancePlan, SwingPlan
from lls_control.leg_servo import ServoConfig
from lls_control.hip_servo import SwingGains

PROTOCOL_VERSION = 4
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
    STANCE_PLAN = 0x07
    SWING_PLAN = 0x08
    STATE = 0x81
    BOARD_INFO = 0x82
    CONTACT_EVENT = 0x83
    PLAN_ACK = 0x84


class Fault(IntFlag):
    """Fault flags in every state frame (sticky until the next accepted ARM, except where noted)."""

    NONE = 0
    WATCHDOG = 0x0001         # armed and no HEARTBEAT for the watchdog time: motors off, disarmed
    RESET = 0x0002            # the board (re)booted: must be configured, given plans and armed
    CURRENT_LIMIT = 0x0004    # a setpoint was clipped to the current limit (last period only)
    RX_ERROR = 0x0008         # a bad frame was received (last period only)
    NOT_CONFIGURED = 0x0010   # ARM refused: no CONFIG since boot
    HOST_DISARM = 0x0020      # disarmed by the host's ARM(disarm) (informational)
    NO_PLAN = 0x0040          # ARM refused: a leg lacks its stance or its swing plan
    PLAN_REJECTED = 0x0080    # a plan was refused in this period (last period only; PLAN_ACK says why)


class Status(IntFlag):
    """Status bits of a state frame."""

    NONE = 0
    ARMED = 0x01
    CONFIGURED = 0x02
    CURRENT_MODE = 0x04       # a channel is under CURRENT streaming (bench)
    SERVO = 0x08              # the leg servo is running (built at the first ARM after CONFIG)
    STREAMING = 0x10          # a channel is under IMPEDANCE/CURRENT streaming (bench), not the servo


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
    """Host -> board: the host is healthy; feeds the board's host watchdog (v2)."""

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


#: CONFIG flag bits (the servo's boolean and enumerated options).
CRANK_ADAPT_STANCE_TIME = 0x01
SWING_ADAPT_STANCE_TIME = 0x02
CRANK_RESET_HERMITE = 0x04       # crank reset profile 'hermite' (clear: 'ramp_hold')


@dataclass(frozen=True)
class Config:
    """Host -> board, once per boot: watchdog, STATE decimation, motor channels, the leg servo.

    watchdog_ms: the host watchdog [ms] (0 = keep the board's default);
    state_decimation: a STATE frame every N control periods (>= 1);
    motors: the four channels; servo: :class:`lls_control.leg_servo.ServoConfig`
    minus what each plan brings (the crank and swing PD gains and fractions
    travel in the plans; those of ``servo`` are not sent, the board uses the
    gains classes' defaults until the plans replace them).
    """

    TYPE: ClassVar[MsgType] = MsgType.CONFIG
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<HH' + 'Ifff' * NUM_MOTORS + '7dBB')
    watchdog_ms: int
    motors: Tuple[MotorConfig, ...]
    servo: ServoConfig = field(default_factory=ServoConfig)
    state_decimation: int = 5

    def payload(self) -> bytes:
        flat = []
        for m in self.motors:
            flat += [int(m.counts_per_rev), m.gear_ratio, m.current_limit, m.torque_gain]
        sv, c, w = self.servo, self.servo.crank, self.servo.swing
        flags = ((CRANK_ADAPT_STANCE_TIME if c.adapt_stance_time else 0)
                 | (SWING_ADAPT_STANCE_TIME if w.adapt_stance_time else 0)
                 | (CRANK_RESET_HERMITE if c.reset_profile == 'hermite' else 0))
        return self.LAYOUT.pack(int(self.watchdog_ms), int(self.state_decimation), *flat,
                                sv.l0, sv.l_dev, sv.step_period, c.min_reset_time, c.stance_time_weight,
                                w.min_recirculation_time, w.stance_time_weight,
                                min(int(sv.debounce.samples), 0xFF), flags)

    @classmethod
    def from_payload(cls, data: bytes) -> 'Config':
        """Decode (never raises on a payload of the right size: a servo configuration that is not
        valid decodes with ``servo`` None, for the board to refuse)."""
        v = cls.LAYOUT.unpack(data)
        motors = tuple(MotorConfig(*v[2 + 4 * i:6 + 4 * i]) for i in range(NUM_MOTORS))
        l0, l_dev, step_period, min_reset, crank_w, min_recirc, swing_w, debounce, flags = v[2 + 4 * NUM_MOTORS:]
        try:
            servo = ServoConfig(
                l0, l_dev, step_period,
                CrankGains(min_reset_time=min_reset, stance_time_weight=crank_w,
                           adapt_stance_time=bool(flags & CRANK_ADAPT_STANCE_TIME),
                           reset_profile='hermite' if flags & CRANK_RESET_HERMITE else 'ramp_hold'),
                SwingGains(min_recirculation_time=min_recirc, stance_time_weight=swing_w,
                           adapt_stance_time=bool(flags & SWING_ADAPT_STANCE_TIME)),
                DebounceParams(debounce))
        except (ValueError, TypeError):
            servo = None
        return cls(v[0], motors, servo, v[1])


SIDE_CODES = {'left': 0, 'right': 1}
SIDE_NAMES = {0: 'left', 1: 'right'}


def side_code(side: str) -> int:
    """Leg byte on the wire: 0 left, 1 right (ValueError otherwise)."""
    try:
        return SIDE_CODES[side]
    except KeyError:
        raise ValueError(f'leg must be left or right, got {side!r}') from None


def side_name(code: int) -> str:
    """The leg a byte names; an unknown byte decodes to a name the plan validator refuses (BAD_SIDE)."""
    return SIDE_NAMES.get(code, f'leg{code}')


@dataclass(frozen=True)
class StancePlanMsg:
    """Host -> board: a :class:`lls_control.leg_plans.StancePlan` (eq. 1's crank motion of stance n).

    leg 0 left / 1 right; step_index n (u32); omega [rad/s], crank_phase_td [rad],
    kp [N m/rad], kd [N m s/rad], reset_fraction [1], then the stance hip's yaw hold: yaw_kp [N m/rad],
    yaw_kd [N m s/rad], yaw_td [rad], yaw_rate_td [rad/s], stance_time [s], course [rad]; float64 (the
    host's values exactly).
    """

    TYPE: ClassVar[MsgType] = MsgType.STANCE_PLAN
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<BI11d')
    plan: StancePlan

    def payload(self) -> bytes:
        p = self.plan
        return self.LAYOUT.pack(side_code(p.side), int(p.step_index), p.omega, p.crank_phase_td, p.kp, p.kd,
                                p.reset_fraction, p.yaw_kp, p.yaw_kd, p.yaw_td, p.yaw_rate_td, p.stance_time,
                                p.course)

    @classmethod
    def from_payload(cls, data: bytes) -> 'StancePlanMsg':
        leg, step, *values = cls.LAYOUT.unpack(data)
        return cls(StancePlan(side_name(leg), step, *values))


@dataclass(frozen=True)
class SwingPlanMsg:
    """Host -> board: a :class:`lls_control.leg_plans.SwingPlan` (the hip recirculation before stance n).

    leg, step_index as STANCE_PLAN; hip_target [rad] (joint angle at touch-down, + left, - right),
    kp [N m/rad], kd [N m s/rad], inertia_feedforward [kg m^2], recirculation_fraction [1], float64.
    """

    TYPE: ClassVar[MsgType] = MsgType.SWING_PLAN
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<BI5d')
    plan: SwingPlan

    def payload(self) -> bytes:
        p = self.plan
        return self.LAYOUT.pack(side_code(p.side), int(p.step_index), p.hip_target, p.kp, p.kd,
                                p.inertia_feedforward, p.recirculation_fraction)

    @classmethod
    def from_payload(cls, data: bytes) -> 'SwingPlanMsg':
        leg, step, *values = cls.LAYOUT.unpack(data)
        return cls(SwingPlan(side_name(leg), step, *values))


def plan_message(plan: Plan):
    """The message that carries ``plan``."""
    return StancePlanMsg(plan) if isinstance(plan, StancePlan) else SwingPlanMsg(plan)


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
    """Board -> host, every ``state_decimation`` periods: the board's sensors, status and servo counters."""

    TYPE: ClassVar[MsgType] = MsgType.STATE
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<QHHHBBH' + 'iff' * NUM_MOTORS + 'IHHHf')
    board_time_us: int
    last_command_seq: int          # sequence number of the last bench command (IMPEDANCE/CURRENT) applied
    last_rx_seq: int               # sequence number of the last valid host frame of any type
    faults: int
    status: int
    contacts: int                  # debounced by the servo (raw before it runs): bit 0 left, bit 1 right
    rx_bad_frames: int             # bad frames received by the board (wraps at 2^16)
    counts: Tuple[int, ...]
    rate: Tuple[float, ...]        # counts/s
    current: Tuple[float, ...]     # A
    step_index: int = 0            # the stance under way (n of eqs. 2-4)
    plans_loaded: int = 0          # plans accepted since boot (mod 2^16; re-sends of a held plan not counted)
    plans_rejected: int = 0        # plans refused since boot (mod 2^16)
    plans_late: int = 0            # touch-downs run on an older plan (stance + swing, mod 2^16)
    yaw_rate: float = math.nan     # the gyro's last sample [rad/s] (float32); NaN: the board has none

    def payload(self) -> bytes:
        flat = []
        for i in range(NUM_MOTORS):
            flat += [int(self.counts[i]), self.rate[i], self.current[i]]
        return self.LAYOUT.pack(self.board_time_us, self.last_command_seq & 0xFFFF,
                                self.last_rx_seq & 0xFFFF, self.faults & 0xFFFF, self.status & 0xFF,
                                self.contacts & 0xFF, self.rx_bad_frames & 0xFFFF, *flat,
                                self.step_index & 0xFFFFFFFF, self.plans_loaded & 0xFFFF,
                                self.plans_rejected & 0xFFFF, self.plans_late & 0xFFFF, self.yaw_rate)

    @classmethod
    def from_payload(cls, data: bytes) -> 'State':
        v = cls.LAYOUT.unpack(data)
        motors = v[7:7 + 3 * NUM_MOTORS]
        return cls(*v[:7], tuple(motors[0::3]), tuple(motors[1::3]), tuple(motors[2::3]),
                   *v[7 + 3 * NUM_MOTORS:])

    @property
    def armed(self) -> bool:
        return bool(self.status & Status.ARMED)


EVENT_KIND_CODES = {EventKind.TOUCHDOWN: 0, EventKind.LIFTOFF: 1}
EVENT_KINDS = {0: EventKind.TOUCHDOWN, 1: EventKind.LIFTOFF}


@dataclass(frozen=True)
class ContactEvent:
    """Board -> host, at once: a debounced contact change (the servo's LegEvent).

    board_time_us: board time [us since boot] of the event's first sample (LegEvent.time);
    leg 0 left / 1 right; kind 0 touch-down / 1 lift-off; hip_angle, crank_angle [rad] of that
    leg and yaw [rad] (the gyro's integral, NaN without a gyro) at that sample (float64);
    step_index: the stance started (touch-down) or ended (lift-off).
    """

    TYPE: ClassVar[MsgType] = MsgType.CONTACT_EVENT
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<QBBdddI')
    board_time_us: int
    leg: int
    kind: int
    hip_angle: float
    crank_angle: float
    yaw: float
    step_index: int

    def payload(self) -> bytes:
        return self.LAYOUT.pack(self.board_time_us, self.leg & 0xFF, self.kind & 0xFF, self.hip_angle,
                                self.crank_angle, self.yaw, self.step_index & 0xFFFFFFFF)

    @classmethod
    def from_payload(cls, data: bytes) -> 'ContactEvent':
        return cls(*cls.LAYOUT.unpack(data))

    @classmethod
    def of(cls, event: LegEvent, boot_time: float) -> 'ContactEvent':
        return cls(int(round((event.time - boot_time) * 1e6)), side_code(event.side),
                   EVENT_KIND_CODES[EventKind(event.kind)], float(event.hip_angle),
                   math.nan if event.crank_angle is None else float(event.crank_angle),
                   math.nan if event.yaw is None else float(event.yaw), int(event.step_index))

    def leg_event(self, time: float) -> Optional[LegEvent]:
        """The LegEvent at host time ``time`` [s]; None for a leg or kind byte that names none."""
        if self.leg not in SIDE_NAMES or self.kind not in EVENT_KINDS:
            return None
        return LegEvent(EVENT_KINDS[self.kind], SIDE_NAMES[self.leg], time, self.hip_angle, self.step_index,
                        None if math.isnan(self.crank_angle) else self.crank_angle,
                        None if math.isnan(self.yaw) else self.yaw)


class PlanResult(IntEnum):
    """PLAN_ACK result byte: loaded, a re-send of the plan held (no-op), or the validator's reason."""

    LOADED = 0
    REPEATED = 1
    NOT_FINITE = 2
    BAD_SIDE = 3
    OMEGA_RANGE = 4
    PHASE_RANGE = 5
    ANGLE_RANGE = 6
    GAIN_RANGE = 7
    FRACTION_RANGE = 8
    STEP_PAST = 9
    YAW_RANGE = 10

    @classmethod
    def of(cls, reason: Optional[PlanReject]) -> 'PlanResult':
        return cls.LOADED if reason is None else cls[reason.name]

    @property
    def reason(self) -> Optional[PlanReject]:
        """The refusal reason (None for LOADED and REPEATED)."""
        return None if self <= PlanResult.REPEATED else PlanReject[self.name]


PLAN_KIND_STANCE, PLAN_KIND_SWING = 0, 1


@dataclass(frozen=True)
class PlanAck:
    """Board -> host: the verdict on one plan frame (sent for every STANCE_PLAN / SWING_PLAN received).

    seq: the plan frame's sequence number; kind 0 stance / 1 swing; leg; step_index;
    result: :class:`PlanResult` (a refused plan changes nothing: the leg keeps its last plan).
    """

    TYPE: ClassVar[MsgType] = MsgType.PLAN_ACK
    LAYOUT: ClassVar[struct.Struct] = struct.Struct('<HBBIB')
    seq: int
    kind: int
    leg: int
    step_index: int
    result: int

    def payload(self) -> bytes:
        return self.LAYOUT.pack(self.seq & 0xFFFF, self.kind & 0xFF, self.leg & 0xFF,
                                self.step_index & 0xFFFFFFFF, self.result & 0xFF)

    @classmethod
    def from_payload(cls, data: bytes) -> 'PlanAck':
        return cls(*cls.LAYOUT.unpack(data))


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


Message = Union[Hello, Heartbeat, Arm, Config, Impedance, Current, StancePlanMsg, SwingPlanMsg, State,
                BoardInfo, ContactEvent, PlanAck]
MESSAGE_CLASSES = {cls.TYPE: cls for cls in (Hello, Heartbeat, Arm, Config, Impedance, Current, StancePlanMsg,
                                             SwingPlanMsg, State, BoardInfo, ContactEvent, PlanAck)}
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


def parse_body(body: bytes, expected_version: int = PROTOCOL_VERSION) -> ParseResult:
    """Header + payload -> packet, or the rejection cause; never raises.

    ``expected_version``: the version this end speaks (another one is the cause 'version';
    the tests use 1 to stand for a version-1 peer).
    """
    if len(body) < HEADER.size:
        return ParseResult(cause='short')
    version, type_byte, seq = HEADER.unpack_from(body)
    if version != expected_version:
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

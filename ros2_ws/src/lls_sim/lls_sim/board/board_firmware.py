"""What the motor board does, independent of the transport (docs/serial_protocol.md, section 4).

:class:`BoardFirmware` receives decoded packets (:meth:`BoardFirmware.receive`)
and, once per 1 ms period, samples its encoders and contact switches, runs the
leg servo on them and the impedance law of :mod:`lls_control.impedance` on its
setpoints, clips the currents and says what to send (:meth:`BoardFirmware.control`).

The 1 kHz loop is the board's (paper V-D: the boards "implement the feedback
control laws" at "a 1 kHz update rate"): a :class:`lls_control.leg_servo.GaitServo`
(the C firmware's servo, lls_board.leg_servo) built from the CONFIG and the plans the
host loaded, at the first ARM. Each
period: encoder counts -> joint angles q [rad] and rates qd [rad/s], raw
switches -> ``GaitServo.sense`` and ``command_into`` -> four impedance setpoints ->
``impedance_torque`` -> winding currents, clipped to the limits. The host only
sends plans (STANCE_PLAN, SWING_PLAN: one per stance and leg, at stride rate),
each validated by ``lls_control.leg_plans.plan_problem`` (through
``GaitServo.load``): a refused plan is counted by its reason and answered by a
PLAN_ACK naming it, and the leg keeps its last plan; a re-send of the plan a
leg holds is a no-op (REPEATED); one older than it is refused (STEP_PAST).

The board sends a CONTACT_EVENT at once at every debounced contact change,
stamped with the board time of the event's first sample, and a STATE every
``state_decimation`` periods (and in any period whose arming changed).

Bench use: IMPEDANCE and CURRENT frames stream setpoints to single channels;
such a channel follows them instead of the servo (advanced along the setpoint
velocity from its sample time, as in protocol v1) until disarmed, and goes free
(zero torque) when its stream stops for ``stream_timeout``.

Safety: the motors are driven only while armed; arming needs a CONFIG since
boot and a stance and a swing plan for each leg; while armed, no HEARTBEAT for
the watchdog time (default 0.2 s) turns the motors off, disarms and sets the
WATCHDOG fault until the next ARM.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from lls_board.leg_servo import GaitServo
from lls_control.contact_events import LegEvent
from lls_control.impedance import ImpedanceBatch, impedance_torque
from lls_control.leg_plans import Plan, StancePlan, plan_problem, PlanReject
from lls_control.leg_servo import SIDES, ServoConfig

from .protocol import (MOTOR_NAMES, NUM_MOTORS, PLAN_KIND_STANCE, PLAN_KIND_SWING, SIDE_CODES, Arm, ArmAction,
                       BoardInfo, Config, ContactEvent, Current, Fault, Heartbeat, Hello, Impedance, Message,
                       Packet, PlanAck, PlanResult, StancePlanMsg, State, Status, SwingPlanMsg, age_us)


@dataclass(frozen=True)
class FirmwareParams:
    """Board constants: default host watchdog [s], control period [s], default STATE decimation,
    bench stream timeout [s], how often each CONTACT_EVENT is repeated (with the next STATEs: a
    frame lost on the wire does not lose the event; the host counts it once), identity."""

    watchdog: float = 0.2
    control_dt: float = 0.001
    state_decimation: int = 5
    stream_timeout: float = 0.02
    event_repeats: int = 2
    firmware_version: int = 4
    board_id: int = 0

    def __post_init__(self) -> None:
        if not (self.watchdog > 0 and self.control_dt > 0 and self.stream_timeout > 0):
            raise ValueError(f'FirmwareParams: watchdog = {self.watchdog} s, control_dt = {self.control_dt} s and '
                             f'stream_timeout = {self.stream_timeout} s must be > 0')
        if not (isinstance(self.state_decimation, int) and self.state_decimation >= 1):
            raise ValueError(f'FirmwareParams.state_decimation must be an integer >= 1, got {self.state_decimation!r}')


@dataclass(frozen=True)
class ControlOutput:
    """One period's result: joint torques to apply [N m], winding currents [A], the servo's events,
    the frames to send (CONTACT_EVENTs, then the STATE if one is due) and that STATE (or None)."""

    torque: np.ndarray
    current: np.ndarray
    events: Tuple[LegEvent, ...]
    messages: Tuple[Message, ...]
    state: Optional[State]


def _kind(plan: Plan) -> str:
    return 'stance' if isinstance(plan, StancePlan) else 'swing'


class BoardFirmware:
    """The board's state machine and 1 kHz loop."""

    def __init__(self, params: FirmwareParams = FirmwareParams()):
        self.params = params
        self.boot_count = 0
        self.setpoints = ImpedanceBatch(MOTOR_NAMES)     # the servo's, this period
        self.streamed = ImpedanceBatch(MOTOR_NAMES)      # bench IMPEDANCE streaming
        self.boot(0.0)

    # ------------------------------------------------------------ lifecycle
    def boot(self, now: float) -> BoardInfo:
        """Power-up / reset: disarmed, unconfigured, no plans, RESET fault; returns the BOARD_INFO to announce."""
        self.boot_count += 1
        self.boot_time = now
        self.armed = False
        self.config: Optional[Config] = None
        self.servo_config: Optional[ServoConfig] = None
        self.servo: Optional[GaitServo] = None
        self.pending: Dict[Tuple[str, str], Plan] = {}   # (kind, side) -> plan, until the servo runs
        self.watchdog = self.params.watchdog
        self.decimation = self.params.state_decimation
        self.faults = Fault.RESET
        self.transient = Fault.NONE
        self.last_heartbeat_at = now
        self.last_command_seq = 0
        self.last_rx_seq = 0
        self.rx_bad_frames = 0
        self.plans_loaded = 0
        self.plans_repeated = 0
        self.plans_rejected: Counter = Counter()
        self.periods = 0
        self.yaw_rate = math.nan        # the gyro's last sample [rad/s] (NaN: none), for the STATE
        self._repeats: List[list] = []                   # [CONTACT_EVENT, copies left]
        self._status_sent: Optional[int] = None
        self.setpoints.clear()
        self._clear_streams()
        self._last_counts: Optional[np.ndarray] = None
        self._rad_per_count = np.zeros(NUM_MOTORS)
        return self.info()

    def _clear_streams(self) -> None:
        self.streamed.clear()
        self.streaming = np.zeros(NUM_MOTORS, bool)       # channel follows the bench stream, not the servo
        self.stream_sample_time = np.zeros(NUM_MOTORS)    # board time of each streamed setpoint's sample [s]
        self.stream_at = np.zeros(NUM_MOTORS)             # when each channel's last bench frame came [s]
        self.current_mode = np.zeros(NUM_MOTORS, bool)
        self.current_setpoint = np.zeros(NUM_MOTORS)

    def info(self) -> BoardInfo:
        return BoardInfo(self.params.firmware_version, NUM_MOTORS, self.params.board_id,
                         int(round(self.watchdog * 1000)), self.boot_count)

    # ------------------------------------------------------------ host frames
    def rx_error(self) -> None:
        """A bad frame arrived (counted, flagged for one period)."""
        self.rx_bad_frames += 1
        self.transient |= Fault.RX_ERROR

    def receive(self, packet: Packet, now: float) -> List[Message]:
        """Handle one valid host frame; returns the messages to send back (BOARD_INFO, PLAN_ACK)."""
        msg = packet.message
        if not isinstance(msg, (Hello, Heartbeat, Arm, Config, Impedance, Current, StancePlanMsg, SwingPlanMsg)):
            self.rx_error()                        # a board -> host type sent to the board
            return []
        self.last_rx_seq = packet.seq
        if isinstance(msg, Hello):
            return [self.info()]
        if isinstance(msg, Heartbeat):
            self.last_heartbeat_at = now
        elif isinstance(msg, (StancePlanMsg, SwingPlanMsg)):
            return [self._plan(msg.plan, packet.seq, now)]
        elif isinstance(msg, Arm):
            self._arm(now) if msg.action == ArmAction.ARM else self.disarm(Fault.HOST_DISARM)
        elif isinstance(msg, Config):
            self._configure(msg)
        elif isinstance(msg, Impedance):
            self._impedance(msg, packet.seq, now)
        elif isinstance(msg, Current):
            self._current(msg, packet.seq, now)
        return []

    # ------------------------------------------------------------ plans
    def held_plan(self, kind: str, side: str) -> Optional[Plan]:
        """The plan a leg holds (``kind`` 'stance' or 'swing'), None if none yet."""
        if self.servo is not None:
            return (self.servo.stance_plan if kind == 'stance' else self.servo.swing_plan).get(side)
        return self.pending.get((kind, side))

    def has_all_plans(self) -> bool:
        return all(self.held_plan(k, s) is not None for k in ('stance', 'swing') for s in SIDES)

    def _plan(self, plan: Plan, seq: int, now: float) -> PlanAck:
        result = self.offer_plan(plan, now)
        kind = PLAN_KIND_STANCE if isinstance(plan, StancePlan) else PLAN_KIND_SWING
        return PlanAck(seq, kind, SIDE_CODES.get(plan.side, 0xFF), plan.step_index & 0xFFFFFFFF, int(result))

    def offer_plan(self, plan: Plan, now: float) -> PlanResult:
        """Validate and hold a plan (the servo's rules, also before the servo runs); the verdict."""
        held = self.held_plan(_kind(plan), plan.side)
        if held is not None and plan == held:
            self.plans_repeated += 1
            return PlanResult.REPEATED
        if self.servo is not None:
            reason = self.servo.load(plan, now)
        else:
            reason = plan_problem(plan, 0)
            if reason is None and held is not None and plan.step_index < held.step_index:
                reason = PlanReject.STEP_PAST
            if reason is None:
                self.pending[(_kind(plan), plan.side)] = plan
        if reason is not None:
            self.plans_rejected[reason] += 1
            self.transient |= Fault.PLAN_REJECTED
        else:
            self.plans_loaded += 1
        return PlanResult.of(reason)

    # ------------------------------------------------------------ arming, configuration
    def _arm(self, now: float) -> None:
        if self.armed:
            return                                 # a repeated ARM changes nothing
        if self.config is None:
            self.faults |= Fault.NOT_CONFIGURED
            return
        if not self.has_all_plans():
            self.faults |= Fault.NO_PLAN
            return
        self.faults = Fault.NONE
        self._clear_streams()
        self.armed = True
        self.last_heartbeat_at = now

    def disarm(self, reason: Fault = Fault.NONE) -> None:
        """Motors off at once, bench streams ended (the servo keeps sensing)."""
        self.armed = False
        self.faults |= reason
        self._clear_streams()

    def _configure(self, msg: Config) -> None:
        if self.armed:
            return
        if msg.servo is None or not 1 <= msg.state_decimation <= 1000 or not all(
                m.counts_per_rev > 0 and m.gear_ratio > 0 and m.torque_gain > 0 and m.current_limit >= 0
                and math.isfinite(m.gear_ratio + m.torque_gain + m.current_limit) for m in msg.motors):
            self.rx_error()
            return
        if msg == self.config:
            return                                 # a re-send: nothing changes
        if self.servo is not None:                 # a new configuration: a new servo at the next ARM
            for kind in ('stance', 'swing'):
                for side in SIDES:
                    self.pending[(kind, side)] = self.held_plan(kind, side)
            self.servo = None
        self.config = msg
        self.servo_config = msg.servo
        self.decimation = msg.state_decimation
        if msg.watchdog_ms:
            self.watchdog = msg.watchdog_ms / 1000.0
        self._rad_per_count = np.array([m.rad_per_count for m in msg.motors])
        self._gain = np.array([m.torque_gain for m in msg.motors])
        self._limit = np.array([m.current_limit for m in msg.motors])

    # ------------------------------------------------------------ bench streaming
    def _impedance(self, msg: Impedance, seq: int, now: float) -> None:
        values = msg.position + msg.velocity + msg.effort + msg.kp + msg.kd
        if not all(math.isfinite(v) for v in values) or min(msg.kp + msg.kd) < 0.0:
            self.rx_error()
            return
        if not self.armed:
            return
        sample_time = now - 1e-6 * age_us(self._board_time_us(now), msg.sample_time_us)
        for i in range(NUM_MOTORS):
            if msg.mask & (1 << i):
                for name in ('position', 'velocity', 'effort', 'kp', 'kd'):
                    getattr(self.streamed, name)[i] = getattr(msg, name)[i]
                self.stream_sample_time[i] = sample_time
                self._stream(i, now, current=False)
        self.last_command_seq = seq

    def _current(self, msg: Current, seq: int, now: float) -> None:
        if not all(math.isfinite(v) for v in msg.current):
            self.rx_error()
            return
        if not self.armed:
            return
        for i in range(NUM_MOTORS):
            if msg.mask & (1 << i):
                self.current_setpoint[i] = msg.current[i]
                self._stream(i, now, current=True)
        self.last_command_seq = seq

    def _stream(self, i: int, now: float, current: bool) -> None:
        self.streaming[i] = True
        self.stream_at[i] = now
        self.current_mode[i] = current

    # ------------------------------------------------------------ 1 kHz loop
    def control(self, now: float, counts: Sequence[int], contacts: Sequence[bool],
                yaw_rate: Optional[float] = None) -> ControlOutput:
        """One period: watchdog, encoders, servo, impedance law, current limit, the frames to send.

        ``yaw_rate`` [rad/s]: the gyro's sample on a board that has one (its integral goes with the events).
        """
        counts = np.asarray(counts, dtype=np.int64)
        rate = self._rates(counts)
        q = counts * self._rad_per_count
        qd = rate * self._rad_per_count
        switches = {'left': bool(contacts[0]), 'right': bool(contacts[1])}
        self.yaw_rate = math.nan if yaw_rate is None else float(yaw_rate)
        if self.armed and now - self.last_heartbeat_at > self.watchdog + 1e-9:
            self.disarm(Fault.WATCHDOG)
        if self.armed and self.servo is None:
            plans = {s: (self.pending[('stance', s)], self.pending[('swing', s)]) for s in SIDES}
            self.servo = GaitServo(self.servo_config, now, q, switches, plans)
            self.pending.clear()
        events: Tuple[LegEvent, ...] = ()
        if self.servo is not None:
            events = self.servo.sense(now, q, switches, yaw_rate)
            self.servo.command_into(now, self.setpoints)
        current = np.zeros(NUM_MOTORS)
        torque = np.zeros(NUM_MOTORS)
        if self.armed:
            current, torque = self._law(now, q, qd)
        fresh = [ContactEvent.of(e, self.boot_time) for e in events]
        messages: List[Message] = list(fresh)
        status = int(self._status())
        state = None
        if self.periods % self.decimation == 0 or status != self._status_sent:
            for repeat in self._repeats:
                messages.append(repeat[0])
                repeat[1] -= 1
            self._repeats = [r for r in self._repeats if r[1] > 0]
            state = self._state(now, counts, rate, current, switches, status)
            messages.append(state)
            self._status_sent = status
            self.transient = Fault.NONE
        if self.params.event_repeats:
            self._repeats += [[m, self.params.event_repeats] for m in fresh]
        self.periods += 1
        return ControlOutput(torque, current, tuple(events), tuple(messages), state)

    def _state(self, now, counts, rate, current, switches, status) -> State:
        servo = self.servo
        contacts = {s: servo.contact(s) for s in SIDES} if servo is not None else switches
        late = servo.stance_plans_late + servo.swing_plans_late if servo is not None else 0
        return State(
            board_time_us=self._board_time_us(now),
            last_command_seq=self.last_command_seq, last_rx_seq=self.last_rx_seq,
            faults=int(self.faults | self.transient), status=status,
            contacts=int(contacts['left']) | (int(contacts['right']) << 1),
            rx_bad_frames=self.rx_bad_frames & 0xFFFF,
            counts=tuple(int(c) for c in counts), rate=tuple(float(r) for r in rate),
            current=tuple(float(i) for i in current),
            step_index=servo.step_index if servo is not None else 0,
            plans_loaded=self.plans_loaded & 0xFFFF,
            plans_rejected=sum(self.plans_rejected.values()) & 0xFFFF, plans_late=late & 0xFFFF,
            yaw_rate=self.yaw_rate)

    def _board_time_us(self, now: float) -> int:
        return int(round((now - self.boot_time) * 1e6))

    def _rates(self, counts: np.ndarray) -> np.ndarray:
        """Counts per second by differencing over the period (zero on the first sample)."""
        last = self._last_counts if self._last_counts is not None else counts
        self._last_counts = counts
        return (counts - last) / self.params.control_dt

    def _law(self, now: float, q: np.ndarray, qd: np.ndarray):
        """Currents [A] and torques [N m]: the servo's setpoints, or a channel's bench stream."""
        tau = impedance_torque(self.setpoints, q, qd)
        if self.streaming.any():
            # A streamed setpoint advanced along its velocity to now (as in protocol v1);
            # a stream silent for stream_timeout leaves its channel free.
            age = np.clip(now - self.stream_sample_time, 0.0, self.params.stream_timeout)
            streamed = impedance_torque(self.streamed, q, qd, age)
            fresh = now - self.stream_at <= self.params.stream_timeout + 1e-9
            tau = np.where(self.streaming, np.where(fresh, streamed, 0.0), tau)
            current = np.where(self.streaming & self.current_mode & fresh, self.current_setpoint, tau / self._gain)
        else:
            current = tau / self._gain
        clipped = np.clip(current, -self._limit, self._limit)
        if np.any(clipped != current):
            self.transient |= Fault.CURRENT_LIMIT
        return clipped, clipped * self._gain

    def _status(self) -> Status:
        status = Status.NONE
        if self.armed:
            status |= Status.ARMED
        if self.config is not None:
            status |= Status.CONFIGURED
        if self.servo is not None:
            status |= Status.SERVO
        if self.streaming.any():
            status |= Status.STREAMING
        if (self.streaming & self.current_mode).any():
            status |= Status.CURRENT_MODE
        return status

    def health(self) -> Dict[str, int]:
        """Counters: plans loaded / repeated / refused by reason, late plans, bad frames."""
        out = {'plans_loaded': self.plans_loaded, 'plans_repeated': self.plans_repeated,
               'plans_rejected': sum(self.plans_rejected.values()), 'rx_bad_frames': self.rx_bad_frames}
        out.update({f'rejected_{r.value}': n for r, n in sorted(self.plans_rejected.items())})
        if self.servo is not None:
            out.update(stance_plans_late=self.servo.stance_plans_late, swing_plans_late=self.servo.swing_plans_late)
        return out

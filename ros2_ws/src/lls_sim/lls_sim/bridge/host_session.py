"""The host's end of the board protocol v2 as a pure state machine (docs/serial_protocol.md, section 4).

:class:`HostSession` is to the host what the firmware's state machine
(``lls_board/firmware/src/board.c``) is to the board: no port, no thread, no
clock of its own. The transport
(:class:`lls_sim.bridge.serial_backend.SerialBackend`) feeds it what it read
(:meth:`HostSession.receive`, with ``now`` [s, monotonic]), tells it about the
port (:meth:`on_port_open`, :meth:`on_port_lost`), lets it act on time
(:meth:`tick`) and writes what it queued (:meth:`take_output`). It does:

* the handshake: HELLO every ``hello_period`` until a BOARD_INFO, then CONFIG;
  a handshake that fails says why in one line (:attr:`failure`): another
  protocol version, garbage, silence;
* link supervision (:class:`.link.LinkSupervisor`) on every board frame;
* the board's STATE as :class:`SensorSample` s (joint angles from the counts),
  its CONTACT_EVENTs as LegEvents (each sent up to three times by the board:
  counted once), its PLAN_ACKs: refused plans come back as
  :class:`PlanRefusal` s naming the board's reason;
* plans: the latest stance and swing plan of each leg, sent at once and
  re-sent every ``plan_resend_period`` until the board acknowledged that very
  plan (again after a reconnect or a board reset, which lose them);
* arming: ARM (and CONFIG, while the board is unconfigured, and the plans
  not yet acknowledged) every ``arm_resend_period`` until a STATE shows
  ARMED, at most ``arm_timeout``;
  then :attr:`arm_result` says '' (armed) or why not, with the board's
  faults (NO_PLAN: a leg lacks a plan; NOT_CONFIGURED);
* faults while armed: the board disarming itself (WATCHDOG), a board reset,
  the port lost: :attr:`fault` says which, in one line;
* HEARTBEAT frames when :meth:`heartbeat` is called (the bridge's keepalive:
  the board's host watchdog runs on them), and counters (:meth:`health`);
* the board's clock on the host's (:class:`.board_clock.BoardClock`): every
  STATE's stamp against its arrival, and the round trip of each host frame a
  STATE reports received (``last_rx_seq``), so that samples and events carry
  the host's time of their board instant (the clock of ``now``), and
  :meth:`health` the offset, drift, latency and uncertainty.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field
from typing import Deque, Dict, List, Optional, Tuple

import numpy as np

from lls_control.contact_events import LegEvent
from lls_control.leg_plans import Plan, StancePlan
from lls_control.leg_servo import ServoConfig
from lls_sim.bridge.backend import BackendUpdate, PlanRefusal, SensorSample

from .board_clock import BoardClock
from lls_board.framing import CAUSES, FrameDecoder, encode_frame
from .link import DISCONNECTED, LinkParams, LinkSupervisor
from lls_board.protocol import (PROTOCOL_VERSION, Arm, ArmAction, BoardInfo, Config, ContactEvent, Fault, Heartbeat, Hello,
                       Message, PlanAck, PlanResult, State, Status, plan_message)

#: Board frames of the v2 default decimation: one STATE per 5 ms; the link is down after 0.25 s of
#: silence, longer than the board's 0.2 s host watchdog (a host stalled for 100 ms keeps running).
DEFAULT_LINK = LinkParams(silence_timeout=0.25, nominal_period=0.005)


@dataclass(frozen=True)
class SessionParams:
    """Timing of the host side [s]; what CONFIG asks of the board (watchdog [s], STATE decimation)."""

    handshake_timeout: float = 1.0
    hello_period: float = 0.1
    config_period: float = 0.1        # CONFIG re-sent at most this often while a STATE says unconfigured
    arm_timeout: float = 1.0          # 1 % corruption loses 75 % of the 137-byte CONFIGs; 0.25 s failed a CI run
    arm_resend_period: float = 0.01
    plan_resend_period: float = 0.05  # an unacknowledged plan is re-sent this often
    listen_grace: float = 0.02        # the reader not having looked for longer: the link as it last saw it
    watchdog: float = 0.2
    state_decimation: int = 5
    control_dt: float = 0.001
    version: int = PROTOCOL_VERSION   # the protocol this host speaks (tests: 1 stands for a v1 host)
    link: LinkParams = field(default_factory=lambda: DEFAULT_LINK)

    def __post_init__(self) -> None:
        for name in ('handshake_timeout', 'hello_period', 'config_period', 'arm_timeout', 'arm_resend_period',
                     'plan_resend_period', 'listen_grace', 'watchdog', 'control_dt'):
            if not getattr(self, name) > 0:
                raise ValueError(f'SessionParams.{name} = {getattr(self, name)!r} must be > 0 s')
        if not (isinstance(self.state_decimation, int) and 1 <= self.state_decimation <= 1000):
            raise ValueError(f'SessionParams.state_decimation = {self.state_decimation!r} must be in 1..1000')


def fault_names(faults: int) -> str:
    return ','.join(f.name for f in Fault if f and faults & f) or 'none'


#: What a refused ARM's fault means, for the one-line error.
ARM_FAULT_TEXT = {Fault.NO_PLAN: 'a leg has no stance or no swing plan (load_plan both legs first)',
                  Fault.NOT_CONFIGURED: 'the board has no CONFIG'}


@dataclass
class _PlanSlot:
    plan: Plan
    seq: Optional[int] = None         # the frame that last carried it
    sent_at: float = -1e9
    acked: bool = False


class HostSession:
    """The host side of one board connection (see the module docstring)."""

    def __init__(self, port_name: str, config: Config, params: SessionParams = SessionParams(),
                 clock: Optional[BoardClock] = None):
        self.port_name = port_name
        self.params = params
        # As the board decodes it (float32 motor fields): both ends then turn counts into the same angles.
        self.config = Config.from_payload(config.payload())
        self.rad_per_count = np.array([m.rad_per_count for m in config.motors])
        self.torque_gain = np.array([m.torque_gain for m in config.motors])
        self.decoder = FrameDecoder(version=params.version)
        self.link = LinkSupervisor(params.link)
        self.seq = 0
        self.frames_tx = 0
        self._out: List[bytes] = []
        self.clock = clock if clock is not None else BoardClock()
        self._sent_at: Dict[int, float] = {}    # host frame sequence number -> host time it was queued
        self._last_rx_seq: Optional[int] = None
        self.handshake_done = False
        self.failure = ''                 # the handshake failed: why (one line)
        self._handshake_deadline: Optional[float] = None
        self._next_hello = 0.0
        self.bytes_rx = 0
        self.board_info: Optional[BoardInfo] = None
        self.latest_state: Optional[State] = None
        self.states = 0
        self._latest_sample: Optional[SensorSample] = None
        self._samples: Deque = collections.deque(maxlen=2000)
        self._events: List[LegEvent] = []
        self._refusals: List = []
        self._seen_events: Deque[Tuple[int, int, int]] = collections.deque(maxlen=16)
        self.events_rx = 0
        self.event_repeats_dropped = 0
        self.plans: Dict[Tuple[str, str], _PlanSlot] = {}
        self._sent_plans: Dict[int, Plan] = {}
        self.plans_sent = 0
        self.plans_resent = 0
        self.plan_results: collections.Counter = collections.Counter()
        self.heartbeats = 0
        self._config_sent_at = -1e9
        self._time_offset = 0.0
        self._last_time = 0.0
        self.armed = False                # armed by this host and not disarmed since
        self.fault = ''                   # why the board stopped driving (one line); cleared by arm
        self.arm_result: Optional[str] = None   # None: pending or not asked; '': armed; else why not
        self._arm_deadline: Optional[float] = None
        self._next_arm = 0.0
        self._listened_at: Optional[float] = None

    # ------------------------------------------------------------ output
    def send(self, message: Message, now: Optional[float] = None) -> int:
        """Queue ``message`` for the wire; its sequence number. ``now``: the host time it leaves (the
        written bytes go out at once), for the round trip of the board clock's estimate."""
        self.seq = (self.seq + 1) & 0xFFFF
        self._out.append(encode_frame(message, self.seq, version=self.params.version))
        self.frames_tx += 1
        if now is not None:
            self._sent_at[self.seq] = now
            if len(self._sent_at) > 64:
                self._sent_at.pop(next(iter(self._sent_at)))
        return self.seq

    def take_output(self) -> bytes:
        """The bytes to write now (and forget them)."""
        out, self._out = b''.join(self._out), []
        return out

    # ------------------------------------------------------------ port
    def start(self, now: float) -> None:
        """The port was opened for the first time: begin the handshake."""
        self.link.on_open(now)
        self._handshake_deadline = now + self.params.handshake_timeout
        self._next_hello = now

    def on_port_open(self, now: float) -> None:
        """Reopened after a loss: HELLO + CONFIG again; plans re-sent (the board comes back disarmed)."""
        self.decoder.reset()
        self.link.on_open(now)
        self.send(Hello(int(now * 1e6)))
        self._send_config(now)
        self._unack_plans()

    def on_port_lost(self, now: float) -> None:
        self.link.on_close(now)
        if self.armed and not self.fault:
            self.fault = (f'serial port {self.port_name} vanished (unplugged?): link down, the board\'s watchdog '
                          f'stops the motors; retrying every {self.params.link.reopen_period * 1e3:.0f} ms')
        self._out.clear()

    def listened(self, now: float) -> None:
        """The reader looked at the port at ``now`` (whether or not bytes came)."""
        self._listened_at = now

    # ------------------------------------------------------------ input
    def receive(self, data: bytes, now: float) -> None:
        """Bytes read from the port at ``now``."""
        self.bytes_rx += len(data)
        for packet in self.decoder.feed(data):
            msg = packet.message
            if isinstance(msg, BoardInfo):
                self.link.on_frame(packet.seq, now)
                self._on_board_info(msg, now)
            elif not self.handshake_done:
                continue                  # before BOARD_INFO: nothing else counts
            elif isinstance(msg, State):
                self.link.on_frame(packet.seq, now)
                self._on_state(msg, now)
            elif isinstance(msg, ContactEvent):
                self.link.on_frame(packet.seq, now)
                self._on_event(msg, now)
            elif isinstance(msg, PlanAck):
                self.link.on_frame(packet.seq, now)
                self._on_ack(msg)

    def _on_board_info(self, msg: BoardInfo, now: float) -> None:
        previous = self.board_info
        self.board_info = msg
        if not self.handshake_done:
            self.handshake_done = True
            self._send_config(now)
            return
        if previous is not None and msg.boot_count != previous.boot_count:
            if self.armed and not self.fault:
                self.fault = f'the board reset (boot {previous.boot_count} -> {msg.boot_count})'
            self._unack_plans()
        self._send_config(now)               # a booted board is unconfigured

    def _board_time(self, board_time_us: int) -> float:
        """The board's time since its first boot [s] (kept monotonic across reboots)."""
        return board_time_us * 1e-6 + self._time_offset

    def _on_state(self, msg: State, now: float) -> None:
        b = self._board_time(msg.board_time_us)
        if b < self._last_time and self.latest_state is not None:     # the board rebooted: keep time monotonic
            self._time_offset += self._last_time - b + self.params.control_dt
            b = self._board_time(msg.board_time_us)
            self._unack_plans()
        self._last_time = b
        self.clock.observe(b, now)
        if msg.last_rx_seq != self._last_rx_seq:
            self._last_rx_seq = msg.last_rx_seq
            sent = self._sent_at.pop(msg.last_rx_seq, None)
            if sent is not None:
                self.clock.observe_round_trip(sent, b)
        t = self.clock.to_host(b)
        if not msg.status & Status.CONFIGURED and now - self._config_sent_at >= self.params.config_period:
            self._send_config(now)           # lost on the wire, or the board rebooted
        if self.armed and not msg.armed and not self.fault:
            self.fault = f'the board disarmed itself (faults: {fault_names(msg.faults)})'
        if self.armed and msg.faults & Fault.RESET and not self.fault:
            self.fault = 'the board reset'
        if self._arm_deadline is not None and msg.armed:
            self._arm_deadline = None
            self.arm_result = ''
            self.armed = True
        self.latest_state = msg
        self.states += 1
        rad = self.rad_per_count
        sample = SensorSample(t, np.asarray(msg.counts, float) * rad, np.asarray(msg.rate) * rad,
                              np.asarray(msg.current) * self.torque_gain,
                              {'left': bool(msg.contacts & 1), 'right': bool(msg.contacts & 2)}, msg.step_index,
                              None if math.isnan(msg.yaw_rate) else float(msg.yaw_rate))
        self._latest_sample = sample
        self._samples.append(sample)

    def _on_event(self, msg: ContactEvent, now: float) -> None:
        key = (msg.leg, msg.kind, msg.step_index)
        if key in self._seen_events:
            self.event_repeats_dropped += 1
            return
        b = self._board_time(msg.board_time_us)
        self.clock.observe(b, now)               # sent at once: as good a reading as a STATE
        event = msg.leg_event(self.clock.to_host(b))
        if event is None:
            return
        self._seen_events.append(key)
        self.events_rx += 1
        self._events.append(event)

    def _on_ack(self, msg: PlanAck) -> None:
        plan = self._sent_plans.pop(msg.seq, None)
        if plan is None:
            return
        try:
            result = PlanResult(msg.result)
        except ValueError:
            return
        self.plan_results[result.name.lower()] += 1
        slot = self.plans.get(_key(plan))
        if slot is not None and slot.plan == plan:
            slot.acked = True
        if result.reason is not None:
            self._refusals.append(PlanRefusal(plan, result.reason))

    # ------------------------------------------------------------ plans, heartbeat, arming
    def load_plan(self, plan: Plan, now: float) -> None:
        """Hold ``plan`` as its leg's latest and send it (re-sent until acknowledged)."""
        slot = self.plans.get(_key(plan))
        if slot is not None and slot.plan == plan:
            if not slot.acked:
                self._send_plan(slot, now)
            return
        slot = _PlanSlot(plan)
        self.plans[_key(plan)] = slot
        self._send_plan(slot, now)

    def _send_plan(self, slot: _PlanSlot, now: float) -> None:
        if slot.seq is not None:
            self.plans_resent += 1
        slot.seq = self.send(plan_message(slot.plan))
        slot.sent_at = now
        self.plans_sent += 1
        self._sent_plans[slot.seq] = slot.plan
        if len(self._sent_plans) > 256:
            self._sent_plans.pop(next(iter(self._sent_plans)))

    def _unack_plans(self) -> None:
        for slot in self.plans.values():
            slot.acked = False
            slot.sent_at = -1e9

    def heartbeat(self, now: float) -> None:
        """The host is healthy: a HEARTBEAT (feeds the board's host watchdog)."""
        self.send(Heartbeat(int(now * 1e6) & 0xFFFFFFFF), now)
        self.heartbeats += 1

    def request_arm(self, now: float) -> None:
        """Start arming (see :attr:`arm_result`)."""
        self.fault = ''
        self.arm_result = None
        if not self.link_up(now):
            self.arm_result = f'cannot arm: the link to the board on {self.port_name} is down'
            return
        self._arm_deadline = now + self.params.arm_timeout
        self._next_arm = now
        self._arm_step(now)

    def _arm_step(self, now: float) -> None:
        if now < self._next_arm:
            return
        self._next_arm = now + self.params.arm_resend_period
        state = self.latest_state
        if state is not None and not state.status & Status.CONFIGURED:
            self._send_config(now)             # its CONFIG was lost too: ARM alone is refused
        self.send(Arm(ArmAction.ARM))

    def disarm(self) -> None:
        self.armed = False
        self._arm_deadline = None
        self.send(Arm(ArmAction.DISARM))

    def _send_config(self, now: float) -> None:
        self._config_sent_at = now
        self.send(self.config)

    # ------------------------------------------------------------ time
    def tick(self, now: float) -> None:
        """Act on time: HELLO during the handshake, its timeout, arming, plan re-sends."""
        if not self.handshake_done:
            if self.failure or self._handshake_deadline is None:
                return
            if now >= self._handshake_deadline:
                self.failure = self._handshake_failure()
                return
            if now >= self._next_hello:
                self.send(Hello(int(now * 1e6) & 0xFFFFFFFF))
                self._next_hello = now + self.params.hello_period
            return
        if self._arm_deadline is not None:
            if now >= self._arm_deadline:
                self._arm_deadline = None
                self.arm_result = self._arm_refusal()
            else:
                self._arm_step(now)
        if self.link.port_open:
            # While arming, as often as the ARM: the board refuses it until it holds every plan.
            resend = self.params.arm_resend_period if self._arm_deadline is not None else self.params.plan_resend_period
            for slot in self.plans.values():
                if not slot.acked and now - slot.sent_at >= resend:
                    self._send_plan(slot, now)

    def _handshake_failure(self) -> str:
        stats, port = self.decoder.stats, self.port_name
        if stats.bad.get('version'):
            return f'the board on {port} speaks protocol version {stats.last_bad_version}, expected {self.params.version}'
        if self.bytes_rx and not stats.frames:
            return f'{port} answers but is not the board ({self.bytes_rx} bytes, no valid frame: garbage)'
        if self.bytes_rx:
            return f'the board on {port} sent frames but no BOARD_INFO within {self.params.handshake_timeout:g} s'
        return f'no answer from the board on {port} within {self.params.handshake_timeout:g} s'

    def _arm_refusal(self) -> str:
        state = self.latest_state
        if state is None:
            return f'the board on {self.port_name} did not arm: no STATE from it'
        reasons = [text for flag, text in ARM_FAULT_TEXT.items() if state.faults & flag]
        why = f': {"; ".join(reasons)}' if reasons else ''
        return (f'the board refused to arm within {self.params.arm_timeout * 1e3:.0f} ms '
                f'(faults {fault_names(state.faults)}){why}')

    # ------------------------------------------------------------ queries
    @property
    def time(self) -> float:
        """The host time [s] of the latest STATE's board instant (on the clock of ``now``)."""
        return self.clock.to_host(self._last_time) if self.latest_state is not None else 0.0

    def link_up(self, now: float) -> bool:
        """Valid frames within the silence limit, as far as the reader was listening: while it has not
        looked for ``listen_grace`` (its process was stalled, frames may wait unread), the link as it
        was when the reader last looked. A closed port is down at once: the reader stops listening
        when the port is gone."""
        if not self.link.port_open:
            return False
        if self._listened_at is not None and now - self._listened_at > self.params.listen_grace:
            now = self._listened_at
        return self.link.is_up(now)

    def driving(self, now: float) -> bool:
        """Armed by this host, no fault since, the link up."""
        return self.armed and not self.fault and self.link_up(now)

    def latest(self) -> Optional[SensorSample]:
        return self._latest_sample

    def poll(self) -> BackendUpdate:
        """Samples, events and refusals since the previous call, oldest first."""
        update = BackendUpdate(tuple(self._samples), tuple(self._events), tuple(self._refusals))
        self._samples.clear()
        self._events.clear()
        self._refusals.clear()
        return update

    def health(self, now: float) -> Dict[str, str]:
        """Counters for /diagnostics (docs/serial_protocol.md, section 6)."""
        stats = self.decoder.stats
        link = self.link
        out = {
            'backend': 'serial', 'port': self.port_name, 'link': link.state(now) if self.link.port_open else DISCONNECTED,
            'board_frame_interval_ms': f'{link.period * 1e3:.3f}',
            'board_frame_rate_hz': f'{link.frame_rate(now):.1f}',
            'frames_rx': str(link.frames), 'frames_tx': str(self.frames_tx),
            'frames_dropped': str(link.dropped), 'bad_frames': str(stats.bad_total),
            **{f'bad_{c}': str(stats.bad.get(c, 0)) for c in CAUSES},
            'link_downs': str(link.downs), 'reconnects': str(link.reconnects),
            'events_rx': str(self.events_rx), 'event_repeats': str(self.event_repeats_dropped),
            'plans_sent': str(self.plans_sent), 'plans_resent': str(self.plans_resent),
            'plans_unacked': str(sum(not s.acked for s in self.plans.values())),
            'heartbeats': str(self.heartbeats),
            **{f'plan_{k}': str(v) for k, v in sorted(self.plan_results.items())},
            'armed': str(self.armed and not self.fault), 'fault': self.fault or 'none',
            # host time of board instant b = b + offset + drift (b - board_ref) - link_latency (BoardClock)
            'clock_offset_s': f'{self.clock.offset:.6f}', 'clock_drift': f'{self.clock.drift:.4e}',
            'clock_board_ref_s': f'{self.clock.b_ref:.6f}', 'clock_board_fast_ppm': f'{-self.clock.drift * 1e6:.2f}',
            'clock_link_latency_ms': f'{self.clock.params.link_latency * 1e3:.3f}',
            'clock_round_trip_ms': f'{self.clock.round_trip * 1e3:.3f}',
            'clock_uncertainty_ms': f'{self.clock.uncertainty * 1e3:.3f}', 'clock_resets': str(self.clock.resets),
        }
        s = self.latest_state
        if s is not None:
            out.update(board_armed=str(s.armed), board_faults=fault_names(s.faults),
                       board_rx_bad_frames=str(s.rx_bad_frames), board_time=f'{s.board_time_us * 1e-6:.3f}',
                       board_step_index=str(s.step_index), board_plans_loaded=str(s.plans_loaded),
                       board_plans_rejected=str(s.plans_rejected), board_plans_late=str(s.plans_late))
        if self.board_info is not None:
            out['board_boot_count'] = str(self.board_info.boot_count)
            out['board_firmware'] = str(self.board_info.firmware_version)
        return out


def _key(plan: Plan) -> Tuple[str, str]:
    return ('stance' if isinstance(plan, StancePlan) else 'swing', plan.side)


def board_config(servo: ServoConfig, params: SessionParams = SessionParams(), encoder=None, motors=None,
                 drive=None) -> Config:
    """The CONFIG message for the robot's motors (channel order MOTOR_NAMES) and its leg servo."""
    from lls_description.encoders import EncoderParams
    from lls_description.motors import DriveLimits, load_motors

    from lls_board.protocol import MOTOR_NAMES, MotorConfig
    encoder = encoder if encoder is not None else EncoderParams.of_robot()
    motors = motors if motors is not None else load_motors()
    drive = drive if drive is not None else DriveLimits()
    cpr = encoder.counts_per_motor_turn
    channels = tuple(MotorConfig(cpr, motors.for_joint(n).ratio, drive.current, motors.for_joint(n).torque_gain)
                     for n in MOTOR_NAMES)
    return Config(int(round(params.watchdog * 1000)), channels, servo, params.state_decimation)


"""The board's state machine in C (firmware/src/board.c, through lls_board.board) on the wire.

Host frames are made by the Python host side (lls_board.framing.encode_frame and the protocol's
message classes) and fed to the board as bytes; what the board sends is decoded with
lls_board.framing.FrameDecoder. Two kinds of checks:

* against the Python model it replaced (lls_sim/board/board_firmware.py, removed: the emulator and the
  host tests run this board now): over a scripted session, random byte streams and edge times, the
  bytes out, the bits of the currents and torques and the counters are the model's, through the
  digests of its output recorded while both ran side by side (MODEL_DIGESTS);
* behaviours with their expectations written out here (the model's own tests, ported, and more):
  arming rules, the watchdog, plan rules, bench streams, the current limit, time stamps.
"""
import hashlib
import math
import random
import struct
from typing import List, NamedTuple, Optional, Tuple

import pytest

from lls_board.board import BoardFirmware
from lls_board.leg_servo import GaitServo
from lls_control.contact_events import DebounceParams
from lls_control.conventions import CRANK_ANGLE_AT_TD
from lls_control.leg_plans import StancePlan, SwingPlan
from lls_control.leg_servo import ServoConfig
from lls_board import protocol as p
from lls_board.framing import FrameDecoder, encode_frame, frame_body

DT = 0.001
CPR = 2048
RATIOS = (20.0, 50.0, 20.0, 50.0)
GAINS = (0.5, 1.2, 0.5, 1.2)          # N m / A (float32 on the wire)
LIMIT = 12.0
SERVO = ServoConfig(step_period=0.16)
OMEGA = 23.0
HIP_TD = {'left': 1.04, 'right': -1.04}
RAD = tuple(2 * math.pi / (CPR * r) for r in RATIOS)
#: Left in stance at its touch-down crank angle, right swinging from its lift-off angle.
Q0 = (1.04, CRANK_ANGLE_AT_TD, -2.1, CRANK_ANGLE_AT_TD)
COUNTS0 = tuple(int(round(q / r)) for q, r in zip(Q0, RAD))
TX_CAPACITY = 2048                    # LLS_BOARD_TX_CAPACITY (board.h)
MAX_REPEATS = 16                      # LLS_BOARD_MAX_REPEATS


def f32(x: float) -> float:
    """x as the wire's float32 carries it."""
    return struct.unpack('<f', struct.pack('<f', x))[0]


GAINS32 = tuple(f32(g) for g in GAINS)


def config(watchdog_ms=200, decimation=5, servo=SERVO, limit=LIMIT):
    return p.Config(watchdog_ms, tuple(p.MotorConfig(CPR, r, limit, g) for r, g in zip(RATIOS, GAINS)), servo,
                    decimation)


def plans():
    """Both legs' step-0 plans (the plans' default gains), left in stance."""
    return {side: (StancePlan(side, 0, OMEGA, 0.0), SwingPlan(side, 0, HIP_TD[side])) for side in ('left', 'right')}


def impedance(q, qd=(0.0,) * 4, tau=(0.0,) * 4, kp=(0.0,) * 4, kd=(0.0,) * 4, mask=p.ALL_MOTORS, sample_us=0):
    return p.Impedance(mask, sample_us, tuple(q), tuple(qd), tuple(tau), tuple(kp), tuple(kd))


def raw_frame(msg_type: int, seq: int, payload: bytes, version: int = p.PROTOCOL_VERSION) -> bytes:
    """A frame of any body, for what the message classes refuse to pack (a bad leg byte, a bad CONFIG)."""
    return frame_body(p.HEADER.pack(version, msg_type, seq) + payload)


def bad_side_stance_payload(leg: int, step: int) -> bytes:
    return p.StancePlanMsg.LAYOUT.pack(leg, step, OMEGA, 0.0, 6.0, 0.12, 0.95, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0)


def config_payload_with(offset: int, fmt: str, value, **kw) -> bytes:
    """A CONFIG payload with one field overwritten (offsets of docs/serial_protocol.md's table)."""
    payload = bytearray(config(**kw).payload())
    struct.pack_into('<' + fmt, payload, offset, value)
    return bytes(payload)


class Out(NamedTuple):
    current: Tuple[float, ...]
    torque: Tuple[float, ...]
    messages: List[object]
    fresh_events: List[p.ContactEvent]       # the events not sent before (not repeats)

    @property
    def state(self) -> Optional[p.State]:
        states = [m for m in self.messages if isinstance(m, p.State)]
        return states[-1] if states else None

    @property
    def events(self) -> List[p.ContactEvent]:
        return [m for m in self.messages if isinstance(m, p.ContactEvent)]


class Board:
    """The C board, a host's sequence numbers and its decoder of the board's frames, and a board clock."""

    def __init__(self, **params):
        self.fw = BoardFirmware(**params)
        self.decoder = FrameDecoder()
        self.seq = 0
        self.t = 0.0
        self.packets: List[p.Packet] = []
        self.event_payloads = set()

    def drain(self) -> List[object]:
        packets = self.decoder.feed(self.fw.tx_take())
        self.packets += packets
        return [pk.message for pk in packets]

    def raw(self, data: bytes) -> List[object]:
        self.fw.receive_bytes(data, self.t)
        return self.drain()

    def send(self, msg, version=p.PROTOCOL_VERSION) -> List[object]:
        self.seq += 1
        return self.raw(encode_frame(msg, self.seq, version))

    def load(self, plan) -> p.PlanAck:
        (ack,) = self.send(p.plan_message(plan))
        return ack

    def load_initial(self) -> None:
        for stance, swing in plans().values():
            assert self.load(stance).result == p.PlanResult.LOADED
            assert self.load(swing).result == p.PlanResult.LOADED

    def step(self, counts=COUNTS0, contacts=(True, False), yaw_rate=None) -> Out:
        current, torque = self.fw.control(self.t, counts, contacts, yaw_rate)
        self.t = round(self.t + DT, 9)
        messages = self.drain()
        fresh = [m for m in messages if isinstance(m, p.ContactEvent) and m.payload() not in self.event_payloads]
        self.event_payloads.update(m.payload() for m in fresh)
        return Out(current, torque, messages, fresh)

    def state(self, **kw) -> p.State:
        """Step until a STATE comes (at most 1000 periods)."""
        for _ in range(1000):
            out = self.step(**kw)
            if out.state is not None:
                return out.state
        raise AssertionError('no STATE in 1000 periods')


def armed_board(**kw) -> Board:
    b = Board(**kw)
    b.drain()
    b.send(config())
    b.load_initial()
    b.send(p.Arm(p.ArmAction.ARM))
    return b


# ============================================================== the Python model's output, recorded

#: What the Python model the C board replaced (lls_sim/board/board_firmware.py, removed after commit ea6bb2e)
#: gave on each scripted run below: SHA-256 over every byte it sent, the bits of every period's currents
#: and torques, and its counters. The C board was checked frame for frame and bit for bit against the
#: model itself on these runs (the Twin of that commit); the digests keep that proof now the model is
#: gone. A digest that changes means the board's behaviour changed: if that was meant, say so and record
#: the new one; to see what changed, run the same script against the model at that commit.
MODEL_DIGESTS = {
    'session': '5c016d20a40b443313e37f7da7b35baadf8fbb6a6c636dde777596a65d311dc9',
    'random_1': '04e249d8cbd22c69742c20ca0b0b49402e60deb1484af7112f2bba9b414fd7f4',
    'random_2': '917b56445a664d8f75e2e2941d4168edcfa3280b377c476e9528b7df47ece4bb',
    'edges_1': '2ef3636e256bf1e0cb50dfcb15b237d8eb5d896f0af991c211d4a34483313902',
    'edges_3': '1ea2816a5cadde12b4245ca3ae65679d35f8d4e7e2e5a0310ca85a0f581e2f26',
}
#: The counters the model kept (its health()), folded into the digests.
MODEL_COUNTERS = ('plans_loaded', 'plans_repeated', 'plans_rejected', 'rx_bad_frames', 'stance_plans_late',
                  'swing_plans_late')


def crc_corrupted(frame: bytes) -> bytes:
    """``frame`` with one bit flipped where the reference decoder then finds a CRC mismatch."""
    for k in range(2, len(frame) - 1):
        bad = bytearray(frame)
        bad[k] ^= 0x10
        decoder = FrameDecoder()
        decoder.feed(bytes(bad))
        if decoder.stats.bad == {'crc': 1}:
            return bytes(bad)
    raise AssertionError('no flip gives a CRC error')


def bits(values) -> bytes:
    return struct.pack(f'<{len(values)}d', *values)


class Recorded:
    """The C board fed a script of bytes and samples, its whole output folded into a SHA-256 as the
    model's was (:data:`MODEL_DIGESTS`)."""

    def __init__(self, **params):
        self.c = BoardFirmware(**params)
        self.hash = hashlib.sha256()
        self.decoder = FrameDecoder()
        self.seq = 0
        self.messages: List[object] = []
        self.periods = 0
        self.take()

    def take(self) -> List[object]:
        sent = self.c.tx_take()
        self.hash.update(sent)
        messages = [pk.message for pk in self.decoder.feed(sent)]
        self.messages += messages
        return messages

    def raw(self, data: bytes, now: float) -> List[object]:
        self.c.receive_bytes(data, now)
        return self.take()

    def send(self, msg, now: float, version=p.PROTOCOL_VERSION) -> List[object]:
        self.seq += 1
        return self.raw(encode_frame(msg, self.seq, version), now)

    def step(self, now, counts, contacts, yaw_rate=None) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
        out = self.c.control(now, counts, contacts, yaw_rate)
        self.hash.update(bits(out[0]) + bits(out[1]))
        self.take()
        self.periods += 1
        return out

    def boot(self, now: float) -> None:
        self.c.boot(now)
        self.take()

    def fold_counters(self) -> None:
        health = self.c.health()
        kept = sorted((k, v) for k, v in health.items() if k in MODEL_COUNTERS or k.startswith('rejected_'))
        self.hash.update(repr(kept).encode())

    def check(self, name: str) -> None:
        digest = self.hash.hexdigest()
        assert digest == MODEL_DIGESTS[name], (
            f'{name}: the C board\'s output digest is {digest}, the Python model\'s was {MODEL_DIGESTS[name]}: '
            'the board does something else now (see MODEL_DIGESTS)')


def session_counts(k: int) -> Tuple[int, ...]:
    """Encoder counts of period k: the start pose, a ramp and a wobble."""
    return tuple(c0 + int(round(s * k + 40 * math.sin(k / (17.0 + 3 * i))))
                 for i, (c0, s) in enumerate(zip(COUNTS0, (3, 20, -2, 21))))


def right_contact(k: int) -> bool:
    """Right: swing until 40, stance 40..280, swing 280..360, stance 360..600, swing 600..680, ..."""
    if k < 40:
        return False
    phase = (k - 40) % 320
    return phase < 240


def left_contact(k: int) -> bool:
    """Left: stance until 120 (a bounce at 150 in the swing), swing 120..200, stance 200..440, ..."""
    phase = (k - 120) % 320 if k >= 120 else -1
    if phase < 0:
        return True
    if phase == 30:
        return True                    # a one-sample bounce: no event
    return phase >= 80


def test_a_session_gives_the_frames_currents_and_torques_of_the_python_model():
    tw = Recorded()
    t = 0.0
    k = 0

    def period(yaw=None, counts=None, contacts=None):
        nonlocal k, t
        out = tw.step(t, counts or session_counts(k), contacts or (left_contact(k), right_contact(k)), yaw)
        k += 1
        t = round(k * DT, 9)
        return out

    def host(msg, version=p.PROTOCOL_VERSION):
        return tw.send(msg, t - 0.0004, version)    # between two periods

    period()
    host(p.Hello(1))
    host(p.Arm(p.ArmAction.ARM))                    # no CONFIG: NOT_CONFIGURED
    period()
    host(config())
    host(config())                                  # a re-send: nothing changes
    period()
    left_stance, left_swing = plans()['left']
    right_stance, right_swing = plans()['right']
    for plan in (left_stance, left_swing, right_stance):
        host(p.plan_message(plan))
    host(p.plan_message(StancePlan('right', 0, math.nan)))                        # NOT_FINITE
    tw.seq += 1
    tw.raw(raw_frame(p.MsgType.STANCE_PLAN, tw.seq, bad_side_stance_payload(5, 0)), t - 0.0003)   # BAD_SIDE
    host(p.Arm(p.ArmAction.ARM))                    # the right swing plan is missing: NO_PLAN
    for _ in range(3):
        period()
    host(p.plan_message(right_swing))
    host(p.plan_message(left_stance))               # REPEATED
    host(p.plan_message(SwingPlan('right', 2, -1.0)))
    host(p.plan_message(SwingPlan('right', 1, -1.0)))   # older than the one held: STEP_PAST
    host(p.Heartbeat(0))
    host(p.Arm(p.ArmAction.ARM))
    start = k
    yaw_hold = dict(yaw_kp=0.4, yaw_kd=0.01, yaw_td=0.02, yaw_rate_td=-0.1, stance_time=0.2, course=0.05)
    while k < start + 700:
        j = k - start
        if j % 20 == 0 and j < 400:
            host(p.Heartbeat(j))                    # then silence: the watchdog trips at ~600
        if j in (45, 205, 365):                     # plans for the next stances, as a host sends them
            n = {45: 2, 205: 3, 365: 4}[j]
            host(p.plan_message(StancePlan('left' if n % 2 == 0 else 'right', n, OMEGA + n * 0.5, 0.1,
                                           **yaw_hold)))
            host(p.plan_message(SwingPlan('left' if n % 2 == 0 else 'right', n,
                                          0.9 if n % 2 == 0 else -0.95, kp=2.0)))
        if j == 60:
            host(p.plan_message(StancePlan('left', 0, OMEGA)))               # for a stance already past
        if j == 250:
            tw.seq += 1
            tw.raw(crc_corrupted(encode_frame(p.Heartbeat(1), tw.seq)), t - 0.0004)   # a corrupted frame
        if j == 255:
            host(p.Arm(p.ArmAction.DISARM), version=3)                       # a v3 frame: counted, not acted on
        if j == 260:
            host(p.State(0, 0, 0, 0, 0, 0, 0, (0,) * 4, (0.0,) * 4, (0.0,) * 4))   # a board -> host type
        if j == 265:
            tw.raw(bytes(range(1, 200)) + b'\x00' + b'\x13\x37\x00', t - 0.0004)   # an over-long run, garbage
        if j == 300:
            state_time = [m for m in tw.messages if isinstance(m, p.State)][-1].board_time_us
            host(impedance((0.4, 0.0, 0.0, 0.0), qd=(1.5,) * 4, kp=(2.0,) * 4, kd=(0.05,) * 4, mask=0b0001,
                           sample_us=state_time))
        if j == 304:
            host(impedance((math.nan,) * 4))                                  # refused: RX_ERROR
        if j == 310:
            host(p.Current(0b0010, (0.0, 20.0, 0.0, 0.0)))                    # clipped to 12 A
        if j == 312:
            host(p.Current(0b0010, (0.0, -3.0, 0.0, 0.0)))
        if j == 318:
            host(p.Current(0b1000, (0.0, 0.0, 0.0, -15.0)))
        period(yaw=0.3 * math.sin(j / 40.0) if j >= 100 else None)
    assert not tw.c.armed and tw.c.faults & p.Fault.WATCHDOG
    host(p.Heartbeat(1))
    host(p.Arm(p.ArmAction.ARM))
    for j in range(30):
        if j % 20 == 0:
            host(p.Heartbeat(j))
        period(yaw=0.1)
    host(p.Arm(p.ArmAction.DISARM))
    period(yaw=0.1)
    host(config(watchdog_ms=100, decimation=3))     # a new CONFIG: a new servo at the next ARM
    period(yaw=0.1)
    host(p.Arm(p.ArmAction.ARM))
    for j in range(60):
        if j % 20 == 0:
            host(p.Heartbeat(j))
        period(yaw=0.1)
    tw.fold_counters()
    counters = tw.c.counters()
    assert (counters.rx_bad_cause[2], counters.rx_bad_cause[3], counters.rx_bad_cause[6]) == (1, 1, 1)
    tw.boot(t - 0.0002)                              # a reset
    host(p.Hello(9))
    for _ in range(10):
        period()

    # What the session went through (so the digest covers it).
    acks = {m.result for m in tw.messages if isinstance(m, p.PlanAck)}
    assert acks >= {p.PlanResult.LOADED, p.PlanResult.REPEATED, p.PlanResult.NOT_FINITE, p.PlanResult.BAD_SIDE,
                    p.PlanResult.STEP_PAST}
    states = [m for m in tw.messages if isinstance(m, p.State)]
    faults = 0
    status = 0
    for s in states:
        faults |= s.faults
        status |= s.status
    assert faults == 0xFF                            # every fault flag, at some point
    assert status == 0x1F                            # every status bit
    events = [m for m in tw.messages if isinstance(m, p.ContactEvent)]
    assert len({(e.leg, e.kind, e.step_index) for e in events}) >= 8
    assert any(not math.isnan(e.yaw) for e in events) and any(math.isnan(e.yaw) for e in events)
    assert sum(isinstance(m, p.BoardInfo) for m in tw.messages) == 4
    assert max(s.plans_late for s in states) > 0
    tw.check('session')


@pytest.mark.parametrize('seed', [1, 2])
def test_random_byte_streams_give_the_frames_of_the_python_model(seed):
    """Valid frames of every host type, cut, corrupted, concatenated with garbage, at random times."""
    rng = random.Random(seed)
    tw = Recorded(state_decimation=rng.choice([1, 3, 5]), event_repeats=rng.choice([0, 1, 2]))
    left, right = plans()['left'], plans()['right']
    pool = [p.Hello(7), p.Heartbeat(3), p.Heartbeat(4), p.Arm(p.ArmAction.ARM), p.Arm(p.ArmAction.ARM),
            p.Arm(p.ArmAction.DISARM), config(), config(decimation=2), config(watchdog_ms=30, limit=0.5),
            p.plan_message(left[0]), p.plan_message(left[1]), p.plan_message(right[0]), p.plan_message(right[1]),
            p.plan_message(StancePlan('left', 3, 24.0)), p.plan_message(SwingPlan('right', 1, -0.8)),
            p.plan_message(StancePlan('right', 2, 400.0)),
            impedance((0.1,) * 4, qd=(0.5,) * 4, kp=(1.0,) * 4, mask=0b0101, sample_us=1000),
            p.Current(0b0010, (0.0, 2.0, 0.0, 0.0)), p.Current(0b1111, (1.0, -30.0, 0.5, 0.0))]
    pending = b''
    contacts = [True, False]
    for k in range(400):
        t = round(k * DT, 9)
        if rng.random() < 0.6:
            for _ in range(rng.randint(1, 3)):
                tw.seq += 1
                frame = bytearray(encode_frame(rng.choice(pool), tw.seq))
                if rng.random() < 0.1:
                    frame[rng.randrange(1, len(frame) - 1)] ^= rng.randrange(1, 256)
                pending += bytes(frame)
            if rng.random() < 0.05:
                pending += bytes(rng.randrange(256) for _ in range(rng.randint(1, 200)))
            cut = rng.randint(0, len(pending))
            tw.raw(pending[:cut], t - 0.0005)
            pending = pending[cut:]
        if rng.random() < 0.03:
            contacts[rng.randrange(2)] ^= True
        tw.step(t, session_counts(k), tuple(contacts), rng.choice([None, rng.uniform(-1, 1)]))
    tw.fold_counters()
    tw.check(f'random_{seed}')


@pytest.mark.parametrize('event_repeats', [1, 3])
def test_edge_times_and_values_give_the_frames_of_the_python_model(event_repeats):
    """Ties of the microsecond rounding, the watchdog and the stream timeout at their boundaries,
    a zero current limit (the sign of a clipped zero), a NaN gyro sample, several event repeats."""
    tw = Recorded(state_decimation=1, event_repeats=event_repeats, watchdog=0.05)
    zero_limit = p.Config(50, tuple(p.MotorConfig(CPR, r, limit, g)          # the hips: a zero limit
                                    for r, g, limit in zip(RATIOS, GAINS, (0.0, LIMIT, 0.0, LIMIT))), SERVO, 1)
    for now in (2.5e-6, 3.5e-6, 1001.5e-6):                        # STATE times on exact ties
        tw.step(now, COUNTS0, (True, False))
    tw.send(zero_limit, 0.002)
    tw.send(zero_limit, 0.002)
    for side in ('left', 'right'):
        tw.send(p.plan_message(plans()[side][0]), 0.002)
        tw.send(p.plan_message(plans()[side][1]), 0.002)
    tw.send(p.Arm(p.ArmAction.ARM), 0.0025)
    beat = 0.003
    tw.send(p.Heartbeat(1), beat)
    tw.send(p.Current(0b0011, (1.0, -1.0, 0.0, 0.0)), beat)      # stream_timeout 20 ms
    for k, now in enumerate((beat + 0.0015, 0.0045, 0.0055, beat + 0.02, beat + 0.02 + 5e-10, beat + 0.02 + 2e-9,
                             0.0235, 0.0240, 0.0245, beat + 0.05, beat + 0.05 + 5e-10)):
        counts = tuple(c + 7 * k * (i - 1) for i, c in enumerate(COUNTS0))
        current, _ = tw.step(now, counts, (True, k >= 5), math.nan if k % 3 == 0 else 0.01 * k)
        assert current[0] == current[2] == 0.0
        if k == 4:
            assert current[1] == -1.0                              # the stream, exactly its timeout after
        if k == 5:
            assert current[1] != -1.0                              # past it (and the 1 ns slack): lapsed
    assert tw.c.armed                                               # exactly the watchdog time: still armed
    tw.step(beat + 0.05 + 2e-9, COUNTS0, (True, True), 0.1)
    assert not tw.c.armed                                           # past it (and its 1 ns slack): off
    tw.step(0.3, COUNTS0, (False, True), 0.1)
    tw.fold_counters()
    events = [m for m in tw.messages if isinstance(m, p.ContactEvent)]
    assert len(events) == 1 + event_repeats                         # the right touch-down and its repeats
    tw.check(f'edges_{event_repeats}')


# ============================================================== behaviours (the model's tests, ported)

def test_boot_state_and_hello():
    b = Board()
    assert b.drain() == [p.BoardInfo(4, 4, 0, 200, 1)]             # announced at boot
    out = b.step()
    assert out.state.faults & p.Fault.RESET
    assert not out.state.armed
    assert b.send(p.Hello(1)) == [p.BoardInfo(4, 4, 0, 200, 1)]    # firmware 4: the stance yaw hold
    assert [pk.seq for pk in b.packets] == [1, 2, 3]                # numbered per frame
    b.fw.boot(1.0)
    assert b.drain() == [p.BoardInfo(4, 4, 0, 200, 2)] and b.packets[-1].seq == 1   # numbering restarts
    assert b.send(p.Hello(2))[0].boot_count == 2


def test_arm_needs_a_config_and_a_stance_and_a_swing_plan_for_each_leg():
    b = Board()
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.step().state
    assert not state.armed and state.faults & p.Fault.NOT_CONFIGURED
    b.send(config())
    all_plans = [plan for pair in plans().values() for plan in pair]
    for plan in all_plans[:3]:                      # the right leg's swing plan is missing
        assert b.load(plan).result == p.PlanResult.LOADED
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.state()
    assert not state.armed and state.faults & p.Fault.NO_PLAN
    assert not state.status & p.Status.SERVO
    b.load(all_plans[3])
    b.send(p.Arm(p.ArmAction.ARM))
    out = b.step()                                  # arming changed: a STATE in this very period
    assert out.state.armed and out.state.faults == 0
    assert out.state.status == p.Status.ARMED | p.Status.CONFIGURED | p.Status.SERVO


def test_watchdog_disarms_after_the_watchdog_time_without_a_heartbeat_until_rearmed():
    b = armed_board()
    for k in range(1000):                           # a heartbeat every 20 ms: armed for 1 s
        if k % 20 == 0:
            b.send(p.Heartbeat(k))
        assert b.fw.armed
        b.step()
    # Silence from here (last heartbeat at 0.98 s): plans and bench frames do not feed the watchdog.
    silent = 0
    while b.fw.armed:
        b.step()
        b.load(StancePlan('left', 2, OMEGA + silent * 1e-3))
        b.send(p.Current(0, (0.0,) * 4))
        silent += 1
        assert silent < 1000
    # Armed through t = 0.98 + 0.2 s; off in the first period after (t = 1.181 s).
    assert b.t == pytest.approx(1.182)
    state = b.state()
    assert state.faults & p.Fault.WATCHDOG and not state.armed
    out = b.step()
    assert out.torque == (0.0,) * 4 and out.current == (0.0,) * 4
    b.send(p.Heartbeat(0))                          # a heartbeat does not re-arm
    assert not b.state().armed and b.state().faults & p.Fault.WATCHDOG     # latched
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.step().state
    assert state.armed and not state.faults & p.Fault.WATCHDOG


def test_configured_watchdog_time():
    b = Board()
    b.send(config(watchdog_ms=5))
    b.load_initial()
    b.send(p.Arm(p.ArmAction.ARM))
    armed = []
    for _ in range(8):
        b.step()
        armed.append(b.fw.armed)
    assert armed == [True] * 6 + [False] * 2        # armed at t = 0: periods 0..5 ms, off at 6 ms
    assert b.send(p.Hello(0))[0].watchdog_ms == 5
    assert b.fw.watchdog == 0.005


def test_each_period_is_the_servo_on_the_encoders_and_switches_through_the_one_impedance_law():
    """Against an independent GaitServo fed the same samples (joint angles from the counts)."""
    b = armed_board()
    step = (3, 20, -2, 21)
    counts = [c + s for c, s in zip(COUNTS0, step)]
    # The board builds its servo in its first armed period, from that period's sample.
    servo = GaitServo(SERVO, 0.0, [c * r for c, r in zip(counts, RAD)], {'left': True, 'right': False}, plans())
    last = counts                                   # the first period's rate is zero
    contacts = (True, False)
    for k in range(300):
        if k == 40:
            contacts = (True, True)                 # the right foot lands
        if k == 120:
            contacts = (False, True)                # the left lifts off
        if k % 20 == 0:
            b.send(p.Heartbeat(k))
        t = b.t
        counts = [c + (k + 1) * s for c, s in zip(COUNTS0, step)]
        out = b.step(counts=tuple(counts), contacts=contacts)
        q = [c * r for c, r in zip(counts, RAD)]
        qd = [(c - c0) / DT * r for c, c0, r in zip(counts, last, RAD)]
        last = counts
        expected = servo.period(t, q, {'left': contacts[0], 'right': contacts[1]})
        # The impedance law written out: tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff.
        torque = [cmd.kp * (cmd.position - q[i]) + cmd.kd * (cmd.velocity - qd[i]) + cmd.effort
                  for i, cmd in enumerate(expected.commands)]
        current = [min(max(tau / GAINS32[i], -LIMIT), LIMIT) for i, tau in enumerate(torque)]
        assert out.current == pytest.approx(current, rel=1e-12, abs=1e-15)
        assert out.torque == pytest.approx([c * g for c, g in zip(current, GAINS32)], rel=1e-12, abs=1e-15)
        assert [(e.leg, e.kind, e.step_index) for e in out.fresh_events] == [
            (p.SIDE_CODES[e.side], p.EVENT_KIND_CODES[e.kind], e.step_index) for e in expected.events]
    assert b.fw.step_index == servo.step_index == 1


def test_encoder_rates_are_count_differences_over_the_control_period():
    for control_dt, rate in ((0.001, 3000.0), (0.002, 1500.0)):
        b = Board(control_dt=control_dt, state_decimation=1)
        assert b.state(counts=(10, -4, 0, 7)).rate == (0.0,) * 4        # the first sample: zero
        b.step(counts=(10, -4, 0, 7))
        state = b.state(counts=(13, -7, 0, 10))
        assert state.rate == (rate, -rate, 0.0, rate) and state.counts == (13, -7, 0, 10)


def test_contact_events_go_out_at_once_stamped_with_their_first_sample_and_state_is_decimated():
    b = armed_board()
    states = []
    sent = []
    for k in range(40):
        out = b.step(contacts=(True, k >= 10))    # the right foot closes at t = 10 ms
        sent += [(k, m) for m in out.messages]
        states += [k for m in out.messages if isinstance(m, p.State)]
    assert states == [0] + list(range(5, 40, 5))   # the arming STATE, then one per 5 periods
    events = [(k, m) for k, m in sent if isinstance(m, p.ContactEvent)]
    # Sent in the period it was debounced in (2 samples), repeated with the next two STATEs.
    assert [k for k, _ in events] == [11, 15, 20] and len({m.payload() for _, m in events}) == 1
    k, ev = events[0]
    assert ev.board_time_us == 10_000 and ev.leg == 1 and ev.kind == 0 and ev.step_index == 1
    assert ev.hip_angle == pytest.approx(COUNTS0[2] * RAD[2], rel=1e-12)
    assert math.isnan(ev.yaw)                       # no gyro
    # Each copy goes before the STATE it is repeated with; the fresh one before its period's STATE (if any).
    kinds = [type(m).__name__ for k, m in sent if k in (15, 20)]
    assert kinds == ['ContactEvent', 'State', 'ContactEvent', 'State']
    state = [m for _, m in sent if isinstance(m, p.State)][-1]
    assert state.contacts == 0b11 and state.step_index == 1


def test_board_times_are_microseconds_since_boot_rounded_half_to_even():
    b = Board(state_decimation=1)
    b.fw.boot(0.0)
    b.drain()
    for now, expected_us in ((2.5e-6, 2), (3.5e-6, 4), (1001.5e-6, 1002)):     # exact ties
        b.t = now
        assert b.step().state.board_time_us == expected_us
    b = Board(state_decimation=1)
    b.fw.boot(10.0)
    b.t = 10.25
    assert b.step().state.board_time_us == 250_000


def test_a_bad_plan_is_refused_by_its_named_reason_and_the_leg_keeps_its_last_plan():
    b = armed_board()
    b.step()
    held = {k: bytes(b.fw.held_plan(k, 'right')) for k in ('stance', 'swing')}
    bad = [(StancePlan('right', 2, math.nan), p.PlanResult.NOT_FINITE),
           (StancePlan('right', 2, 500.0), p.PlanResult.OMEGA_RANGE),
           (StancePlan('right', 2, OMEGA, crank_phase_td=4.0), p.PlanResult.PHASE_RANGE),
           (StancePlan('right', 2, OMEGA, yaw_td=2.0), p.PlanResult.YAW_RANGE),
           (SwingPlan('right', 2, 1.0), p.PlanResult.ANGLE_RANGE),        # a right foot on the left
           (SwingPlan('right', 2, -1.0, kp=-1.0), p.PlanResult.GAIN_RANGE),
           (SwingPlan('right', 2, -1.0, recirculation_fraction=0.0), p.PlanResult.FRACTION_RANGE)]
    for plan, reason in bad:
        ack = b.load(plan)
        assert (ack.result, ack.leg, ack.step_index, ack.seq) == (reason, 1, 2, b.seq)
    b.seq += 1
    (ack,) = b.raw(raw_frame(p.MsgType.STANCE_PLAN, b.seq, bad_side_stance_payload(7, 2)))
    assert (ack.result, ack.leg, ack.kind, ack.step_index) == (p.PlanResult.BAD_SIDE, 0xFF, 0, 2)
    assert {k: bytes(b.fw.held_plan(k, 'right')) for k in ('stance', 'swing')} == held
    state = b.state()
    assert state.plans_rejected == len(bad) + 1 and state.faults & p.Fault.PLAN_REJECTED
    health = b.fw.health()
    assert health['rejected_not_finite'] == 1 and health['rejected_angle_range'] == 1
    assert health['rejected_bad_side'] == 1 and health['plans_rejected'] == len(bad) + 1
    assert not b.state().faults & p.Fault.PLAN_REJECTED    # one STATE's flag
    # A step from the past: once the servo is at stance 1, a plan for stance 0.
    for _ in range(5):
        b.step(contacts=(True, True))
    assert b.fw.step_index == 1
    ack = b.load(SwingPlan('left', 0, 1.0))
    assert ack.result == p.PlanResult.STEP_PAST
    assert b.fw.held_plan('swing', 'left').hip_target == HIP_TD['left']


def test_a_resent_plan_is_a_no_op_and_an_older_one_is_step_past_before_and_after_the_servo_runs():
    for armed in (False, True):
        b = armed_board() if armed else Board()
        if armed:
            b.step()
            assert b.fw.servo_running
        else:
            b.send(config())
        assert b.load(StancePlan('left', 3, 25.0)).result == p.PlanResult.LOADED
        loaded = b.fw.health()['plans_loaded']
        assert b.load(StancePlan('left', 3, 25.0)).result == p.PlanResult.REPEATED
        assert b.load(StancePlan('left', 2, 24.0)).result == p.PlanResult.STEP_PAST
        held = b.fw.held_plan('stance', 'left')
        assert (held.step_index, held.omega) == (3, 25.0)
        assert b.fw.health()['plans_loaded'] == loaded and b.fw.health()['plans_repeated'] == 1
        assert b.load(StancePlan('left', 3, 26.0)).result == p.PlanResult.LOADED   # a correction, same stance


def test_plans_held_before_arming_start_the_servo_and_a_new_config_rebuilds_it_with_the_plans_held():
    b = Board()
    b.send(config())
    b.load_initial()
    assert b.load(SwingPlan('right', 1, -0.9)).result == p.PlanResult.LOADED
    assert not b.fw.servo_running
    b.send(p.Arm(p.ArmAction.ARM))
    b.step()
    assert b.fw.servo_running
    for _ in range(5):
        b.step(contacts=(True, True))               # stance 1
    assert b.fw.step_index == 1
    b.send(config())                                # the same CONFIG while armed: ignored anyway
    b.send(p.Arm(p.ArmAction.DISARM))
    b.send(config())                                # a re-send: nothing changes
    assert b.fw.servo_running
    b.send(config(decimation=4))                    # a new one: the servo goes, its plans are held
    assert not b.fw.servo_running and b.fw.decimation == 4
    assert b.fw.held_plan('swing', 'right').hip_target == -0.9
    assert b.fw.held_plan('stance', 'left').omega == OMEGA
    assert not b.step().state.status & p.Status.SERVO
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.step(contacts=(False, True)).state
    assert state.armed and state.status & p.Status.SERVO
    assert state.step_index == 0 and state.contacts == 0b10    # a new servo, from this period's sample


def test_a_bench_stream_overrides_the_servo_for_its_channel_only_and_lapses_to_free():
    b = armed_board()
    reference = armed_board()
    kp, q_des = 2.0, 0.5
    b.send(impedance((q_des,) * 4, kp=(kp,) * 4, mask=0b0001))
    out, ref = b.step(), reference.step()
    q0 = COUNTS0[0] * RAD[0]
    assert out.torque[0] == pytest.approx(kp * (q_des - q0), rel=1e-9)
    assert out.torque[1:] == ref.torque[1:]                      # the servo's
    assert out.state.status & p.Status.STREAMING
    for _ in range(20):                              # the stream stops: still held for 20 ms
        out = b.step()
        reference.step()
    assert out.torque[0] != 0.0
    out, ref = b.step(), reference.step()
    assert out.torque[0] == 0.0 and out.torque[1:] == ref.torque[1:]
    b.send(p.Current(0b0010, (0.0, 1.5, 0.0, 0.0)))
    out = b.step()
    assert out.current[1] == 1.5 and b.fw.status().current_mode == 0b0010
    b.send(p.Arm(p.ArmAction.DISARM))
    out = b.step()
    assert not out.state.armed and out.state.faults & p.Fault.HOST_DISARM
    assert out.torque == (0.0,) * 4 and not out.state.status & p.Status.STREAMING


def test_a_late_bench_setpoint_is_executed_as_meant_for_its_sample():
    """q_des + qd_des (now - sample time), as in protocol v1, at most the stream timeout."""
    def torque(sample_us, late):
        b = armed_board()
        for _ in range(5 + late):
            b.step()
        b.send(impedance((COUNTS0[0] * RAD[0],) * 4, qd=(3.0,) * 4, kp=(2.0,) * 4, mask=0b0001,
                         sample_us=sample_us))
        return b.step().torque[0]
    q0 = COUNTS0[0] * RAD[0]
    offset = 2.0 * (f32(q0) - q0)                   # q_des travels as a float32
    assert torque(5000, 0) == pytest.approx(offset, rel=1e-6, abs=1e-15)
    for late in (1, 2, 5):
        assert torque(5000, late) == pytest.approx(offset + 2.0 * 3.0 * late * DT, rel=1e-6)
    assert torque(5000 - 200_000, 0) == pytest.approx(offset + 2.0 * 3.0 * 0.02, rel=1e-6)
    assert torque(5000 + 3000, 0) == pytest.approx(offset, rel=1e-6, abs=1e-15)   # from the future: age 0


def test_the_current_is_clipped_to_the_limit_and_flagged_for_one_state():
    b = armed_board()
    b.send(p.Current(0b1010, (0.0, 20.0, 0.0, -15.0)))
    out = b.step()
    assert out.current[1] == 12.0 and out.current[3] == -12.0
    assert out.torque[1] == 12.0 * GAINS32[1] and out.torque[3] == -12.0 * GAINS32[3]
    assert out.state.current[1] == 12.0 and out.state.current[3] == -12.0
    assert out.state.faults & p.Fault.CURRENT_LIMIT
    b.send(p.Current(0b1010, (0.0, 1.0, 0.0, -1.0)))
    assert b.step().current[1] == 1.0
    assert not b.state().faults & p.Fault.CURRENT_LIMIT
    c = Board()                                     # a 2.5 A limit
    c.send(config(limit=2.5))
    c.load_initial()
    c.send(p.Arm(p.ArmAction.ARM))
    c.send(p.Current(0b0001, (2.6, 0.0, 0.0, 0.0)))
    out = c.step()
    assert out.current[0] == 2.5 and out.state.faults & p.Fault.CURRENT_LIMIT


def test_bench_commands_while_disarmed_and_bad_values_are_not_applied():
    b = Board()
    b.send(config())
    b.send(impedance((0.0,) * 4, tau=(0.1,) * 4))
    out = b.step()
    assert out.torque == (0.0,) * 4 and out.state.last_command_seq == 0
    b.load_initial()
    b.send(p.Arm(p.ArmAction.ARM))
    b.send(impedance((float('nan'),) * 4))
    b.send(impedance((0.0,) * 4, kp=(-1.0,) * 4))
    b.send(p.Current(0b0001, (math.inf, 0.0, 0.0, 0.0)))
    state = b.step().state
    assert state.rx_bad_frames == 3 and state.faults & p.Fault.RX_ERROR
    assert b.fw.status().streaming == 0
    b.send(p.Current(0b0001, (0.5, 0.0, 0.0, 0.0)))
    assert b.step().state.last_command_seq == b.seq


def test_config_is_ignored_while_armed_and_a_bad_one_is_refused():
    b = armed_board()
    b.send(config(watchdog_ms=5))
    assert b.fw.watchdog == 0.2
    c = Board()
    c.seq += 1
    c.raw(raw_frame(p.MsgType.CONFIG, c.seq, config_payload_with(68, 'd', -1.0)))    # l0 < 0: the servo's
    c.seq += 1
    c.raw(raw_frame(p.MsgType.CONFIG, c.seq, config_payload_with(124, 'B', 0)))      # debounce 0
    c.seq += 1
    c.raw(raw_frame(p.MsgType.CONFIG, c.seq, config_payload_with(8, 'f', math.nan))) # a gear ratio
    c.send(config(decimation=0))
    c.send(config(decimation=1001))
    assert c.fw.config() is None and c.fw.health()['rx_bad_frames'] == 5
    assert c.step().state.faults & p.Fault.RX_ERROR
    c.send(config(decimation=2))
    assert c.fw.decimation == 2 and c.fw.config().servo.step_period == SERVO.step_period
    assert c.fw.config().motors[1].gear_ratio == 50.0


def test_bad_frames_are_counted_by_cause_and_not_acted_on():
    b = Board()
    b.send(config())
    b.load_initial()
    b.drain()
    b.raw(crc_corrupted(encode_frame(p.Arm(p.ArmAction.ARM), 99)))     # CRC
    b.send(p.Arm(p.ArmAction.ARM), version=3)                         # another version
    b.send(p.BoardInfo(4, 4, 0, 200, 1))                              # a board -> host type
    b.raw(b'\x00' + b'\x55' * 300 + b'\x00')                          # over-long
    b.raw(b'\x00\x00\x00')                                            # idle: not counted
    state = b.step().state
    assert not state.armed and state.rx_bad_frames == 4 and state.faults & p.Fault.RX_ERROR
    assert state.last_rx_seq == 5                                     # the last valid host frame: a plan
    counters = b.fw.counters()
    assert (counters.rx_bad_cause[2], counters.rx_bad_cause[3], counters.rx_bad_cause[6]) == (1, 1, 1)
    assert not b.state().faults & p.Fault.RX_ERROR                    # one STATE's flag
    b.send(p.Arm(p.ArmAction.ARM))
    assert b.step().state.armed


def test_the_tx_ring_drops_whole_frames_when_full_and_numbers_them_all():
    b = Board()
    frame_size = len(encode_frame(p.BoardInfo(4, 4, 0, 200, 1), 1))  # 21 bytes on the wire
    for k in range(200):
        b.fw.receive_bytes(encode_frame(p.Hello(k), k + 1), 0.0)   # not drained
    fits = TX_CAPACITY // frame_size
    assert b.fw.tx_pending == fits * frame_size
    counters = b.fw.counters()
    assert counters.tx_frames == fits and counters.tx_dropped_frames == 201 - fits
    messages = b.drain()
    assert len(messages) == fits and b.decoder.stats.bad_total == 0
    assert [pk.seq for pk in b.packets] == list(range(1, fits + 1))
    b.send(p.Hello(0))
    assert b.packets[-1].seq == 202                                   # the host sees the dropped ones


def test_event_repeats_beyond_the_queue_drop_the_oldest():
    b = Board()
    b.send(config(decimation=1000, servo=ServoConfig(step_period=0.16, debounce=DebounceParams(1))))
    b.load_initial()
    b.send(p.Arm(p.ArmAction.ARM))
    assert b.step().state is not None                                # the arming STATE
    fresh = []
    for k in range(20):                                              # the right switch flips every period
        out = b.step(contacts=(True, k % 2 == 0))
        assert out.state is None and len(out.events) == 1
        fresh += out.fresh_events
    assert b.fw.counters().event_repeats_dropped == 20 - MAX_REPEATS
    b.send(p.Arm(p.ArmAction.DISARM))                                # a status change: a STATE now
    out = b.step(contacts=(True, False))
    assert [e.payload() for e in out.events] == [e.payload() for e in fresh[20 - MAX_REPEATS:]]
    assert len(out.messages) == MAX_REPEATS + 1 and isinstance(out.messages[-1], p.State)


def test_a_gyro_sample_goes_in_the_state_and_its_integral_with_the_events():
    b = armed_board()
    assert math.isnan(b.step().state.yaw_rate)      # t = 0: no gyro sample
    for _ in range(12):
        b.step(yaw_rate=0.25)                        # from t = 1 ms: the integral is 0 there
    events, states = [], []
    for _ in range(10):
        out = b.step(contacts=(True, True), yaw_rate=0.25)    # the right foot lands at 13 ms
        events += out.fresh_events
        states += [out.state] if out.state is not None else []
    (touchdown,) = events
    assert touchdown.board_time_us == 13_000 and touchdown.step_index == 1
    assert touchdown.yaw == pytest.approx(0.25 * 0.012, rel=1e-9)     # at its first sample
    assert states and all(s.yaw_rate == 0.25 for s in states)


def test_bad_params_are_refused():
    for params in ({'watchdog': 0.0}, {'watchdog': math.nan}, {'watchdog': 70.0}, {'control_dt': -1.0},
                   {'stream_timeout': math.inf}, {'state_decimation': 0}):
        with pytest.raises(ValueError):
            BoardFirmware(**params)

"""The board firmware v2 without a transport: plans, arming, host watchdog, the servo's 1 kHz loop, bench streams."""
import math

import numpy as np
import pytest

from lls_board.leg_servo import GaitServo
from lls_control.conventions import CRANK_ANGLE_AT_TD
from lls_control.impedance import ImpedanceBatch, impedance_torque
from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan
from lls_control.leg_servo import ServoConfig, initial_plans
from lls_sim.board import protocol as p
from lls_sim.board.board_firmware import BoardFirmware, FirmwareParams

DT = 0.001
CPR = 2048
RATIOS = (20.0, 50.0, 20.0, 50.0)
GAINS = (0.5, 1.2, 0.5, 1.2)          # N m / A
LIMIT = 12.0
SERVO = ServoConfig(step_period=0.16)
OMEGA = 23.0
HIP_TD = {'left': 1.04, 'right': -1.04}
RAD = np.array([2 * math.pi / (CPR * r) for r in RATIOS])
#: Left in stance at its touch-down crank angle, right swinging from its lift-off angle (as test_leg_servo).
Q0 = (1.04, CRANK_ANGLE_AT_TD, -2.1, CRANK_ANGLE_AT_TD)
COUNTS0 = tuple(int(round(q / r)) for q, r in zip(Q0, RAD))


def config(watchdog_ms=200, decimation=5, servo=SERVO):
    return p.Config(watchdog_ms, tuple(p.MotorConfig(CPR, r, LIMIT, g) for r, g in zip(RATIOS, GAINS)), servo,
                    decimation)


def plans():
    return initial_plans('left', OMEGA, 0.0, HIP_TD, SERVO)


def impedance(q, qd=(0.0,) * 4, tau=(0.0,) * 4, kp=(0.0,) * 4, kd=(0.0,) * 4, mask=p.ALL_MOTORS, sample_us=0):
    return p.Impedance(mask, sample_us, tuple(q), tuple(qd), tuple(tau), tuple(kp), tuple(kd))


class Board:
    """A firmware plus a counter of host sequence numbers and a board clock."""

    def __init__(self, **params):
        self.fw = BoardFirmware(FirmwareParams(**params))
        self.seq = 0
        self.t = 0.0

    def send(self, msg):
        self.seq += 1
        return self.fw.receive(p.Packet(self.seq, msg), self.t)

    def load(self, plan):
        (ack,) = self.send(p.plan_message(plan))
        return ack

    def load_initial(self):
        for stance, swing in plans().values():
            self.load(stance)
            self.load(swing)

    def step(self, counts=COUNTS0, contacts=(True, False)):
        out = self.fw.control(self.t, counts, contacts)
        self.t = round(self.t + DT, 9)
        return out

    def state(self, **kw):
        """Step until a STATE comes (at most one decimation period)."""
        for _ in range(1000):
            out = self.step(**kw)
            if out.state is not None:
                return out.state
        raise AssertionError('no STATE in 1000 periods')


def armed_board(**kw):
    b = Board(**kw)
    b.send(config())
    b.load_initial()
    b.send(p.Arm(p.ArmAction.ARM))
    return b


def test_boot_state_and_hello():
    b = Board()
    out = b.step()
    assert out.state.faults & p.Fault.RESET
    assert not out.state.armed
    assert b.send(p.Hello(1)) == [p.BoardInfo(4, 4, 0, 200, 1)]      # firmware 4: the stance yaw hold
    b.fw.boot(1.0)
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
    b.load(all_plans[3])
    b.send(p.Arm(p.ArmAction.ARM))
    out = b.step()                                  # arming changed: a STATE in this very period
    assert out.state.armed and out.state.faults == 0
    assert out.state.status & p.Status.CONFIGURED and out.state.status & p.Status.SERVO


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
        silent += 1
        assert silent < 1000
    # Armed through t = 0.98 + 0.2 s; off in the first period after (t = 1.181 s).
    assert b.t == pytest.approx(1.182)
    state = b.state()
    assert state.faults & p.Fault.WATCHDOG and not state.armed
    out = b.step()
    assert np.all(out.torque == 0.0) and np.all(out.current == 0.0)
    b.send(p.Heartbeat(0))                          # a heartbeat does not re-arm
    assert not b.state().armed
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


def test_each_period_is_the_servo_on_the_encoders_and_switches_through_the_one_impedance_law():
    """The board's wiring of its servo: against a second one (the same C servo, lls_board.leg_servo) fed the
    samples the board should give it (joint angles from the counts), through the one impedance law."""
    b = armed_board()
    step = np.array([3, 20, -2, 21])
    counts = np.array(COUNTS0) + step
    # The board builds its servo in its first armed period, from that period's sample.
    servo = GaitServo(SERVO, 0.0, counts * RAD, {'left': True, 'right': False}, plans())
    batch = ImpedanceBatch(p.MOTOR_NAMES)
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
        counts = np.array(COUNTS0) + (k + 1) * step
        out = b.step(counts=tuple(counts), contacts=contacts)
        q, qd = counts * RAD, (counts - last) * RAD / DT
        last = counts
        expected = servo.period(t, q, {'left': contacts[0], 'right': contacts[1]})
        batch.update(expected.commands)
        current = np.clip(impedance_torque(batch, q, qd) / np.array(GAINS), -LIMIT, LIMIT)
        assert out.current == pytest.approx(current, rel=1e-9, abs=1e-12)
        assert out.torque == pytest.approx(current * np.array(GAINS), rel=1e-9, abs=1e-12)
        assert out.events == expected.events
    assert b.fw.servo.step_index == servo.step_index == 1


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
    assert [k for k, _ in events] == [11, 15, 20] and len({m for _, m in events}) == 1
    k, ev = events[0]
    assert ev.board_time_us == 10_000 and ev.leg == 1 and ev.kind == 0 and ev.step_index == 1
    assert ev.hip_angle == pytest.approx(COUNTS0[2] * RAD[2], rel=1e-12)
    state = [m for _, m in sent if isinstance(m, p.State)][-1]
    assert state.contacts == 0b11 and state.step_index == 1


def test_a_bad_plan_is_refused_by_its_named_reason_and_the_leg_keeps_its_last_plan():
    b = armed_board()
    b.step()
    held = {k: b.fw.held_plan(k, 'right') for k in ('stance', 'swing')}
    bad = [(StancePlan('right', 2, math.nan), p.PlanResult.NOT_FINITE),
           (StancePlan('right', 2, 500.0), p.PlanResult.OMEGA_RANGE),
           (StancePlan('right', 2, OMEGA, crank_phase_td=4.0), p.PlanResult.PHASE_RANGE),
           (SwingPlan('right', 2, 1.0), p.PlanResult.ANGLE_RANGE),        # a right foot on the left
           (SwingPlan('right', 2, -1.0, kp=-1.0), p.PlanResult.GAIN_RANGE),
           (SwingPlan('right', 2, -1.0, recirculation_fraction=0.0), p.PlanResult.FRACTION_RANGE)]
    for plan, reason in bad:
        ack = b.load(plan)
        assert (ack.result, ack.leg, ack.step_index, ack.seq) == (reason, 1, 2, b.seq)
    assert {k: b.fw.held_plan(k, 'right') for k in ('stance', 'swing')} == held
    state = b.state()
    assert state.plans_rejected == len(bad) and state.faults & p.Fault.PLAN_REJECTED
    health = b.fw.health()
    assert health['rejected_not_finite'] == 1 and health['rejected_angle_range'] == 1
    assert health['plans_rejected'] == len(bad)
    assert not b.state().faults & p.Fault.PLAN_REJECTED    # one period's flag
    # A step from the past: once the servo is at stance 1, a plan for stance 0.
    for _ in range(5):
        b.step(contacts=(True, True))
    assert b.fw.servo.step_index == 1
    ack = b.load(SwingPlan('left', 0, 1.0))
    assert ack.result == p.PlanResult.STEP_PAST and b.fw.held_plan('swing', 'left') == plans()['left'][1]


def test_a_resent_plan_is_a_no_op_and_an_older_one_is_step_past_before_and_after_the_servo_runs():
    for armed in (False, True):
        b = armed_board() if armed else Board()
        if armed:
            b.step()
        else:
            b.send(config())
        newer = StancePlan('left', 3, 25.0)
        assert b.load(newer).result == p.PlanResult.LOADED
        loaded = b.fw.plans_loaded
        assert b.load(StancePlan('left', 3, 25.0)).result == p.PlanResult.REPEATED
        assert b.load(StancePlan('left', 2, 24.0)).result == p.PlanResult.STEP_PAST
        assert b.fw.held_plan('stance', 'left') == newer
        assert b.fw.plans_loaded == loaded and b.fw.plans_repeated == 1
        assert b.load(StancePlan('left', 3, 26.0)).result == p.PlanResult.LOADED   # a correction, same stance


def test_a_bench_stream_overrides_the_servo_for_its_channel_only_and_lapses_to_free():
    b = armed_board()
    reference = armed_board()
    kp, q_des = 2.0, 0.5
    b.send(impedance((q_des,) * 4, kp=(kp,) * 4, mask=0b0001))
    out, ref = b.step(), reference.step()
    q0 = COUNTS0[0] * RAD[0]
    assert out.torque[0] == pytest.approx(kp * (q_des - q0), rel=1e-9)
    assert out.torque[1:] == pytest.approx(ref.torque[1:], rel=1e-12)        # the servo's
    assert out.state.status & p.Status.STREAMING
    for _ in range(20):                              # the stream stops: still held for 20 ms
        out = b.step()
        reference.step()
    assert out.torque[0] != 0.0
    out, ref = b.step(), reference.step()
    assert out.torque[0] == 0.0 and out.torque[1:] == pytest.approx(ref.torque[1:], rel=1e-12)
    b.send(p.Current(0b0010, (0.0, 1.5, 0.0, 0.0)))
    out = b.step()
    assert out.current[1] == 1.5 and b.fw.current_mode[1]
    b.send(p.Arm(p.ArmAction.DISARM))
    out = b.step()
    assert not out.state.armed and out.state.faults & p.Fault.HOST_DISARM
    assert np.all(out.torque == 0.0) and not out.state.status & p.Status.STREAMING


def test_a_late_bench_setpoint_is_executed_as_meant_for_its_sample():
    """q_des + qd_des (now - sample time), as in protocol v1, at most the stream timeout."""
    def torque(sample_us, late):
        b = armed_board()
        for _ in range(5 + late):
            b.step()
        b.send(impedance((COUNTS0[0] * RAD[0],) * 4, qd=(3.0,) * 4, kp=(2.0,) * 4, mask=0b0001,
                         sample_us=sample_us))
        return b.step().torque[0]
    assert torque(5000, 0) == pytest.approx(0.0, abs=1e-9)
    for late in (1, 2, 5):
        assert torque(5000, late) == pytest.approx(2.0 * 3.0 * late * DT, rel=1e-6)
    assert torque(5000 - 200_000, 0) == pytest.approx(2.0 * 3.0 * 0.02, rel=1e-6)
    assert torque(5000 + 3000, 0) == pytest.approx(0.0, abs=1e-9)


def test_bench_commands_while_disarmed_and_bad_values_are_not_applied():
    b = Board()
    b.send(config())
    b.send(impedance((0.0,) * 4, tau=(0.1,) * 4))
    out = b.step()
    assert np.all(out.torque == 0.0) and out.state.last_command_seq == 0
    b.load_initial()
    b.send(p.Arm(p.ArmAction.ARM))
    b.send(impedance((float('nan'),) * 4))
    b.send(impedance((0.0,) * 4, kp=(-1.0,) * 4))
    state = b.step().state
    assert state.rx_bad_frames == 2 and state.faults & p.Fault.RX_ERROR
    assert not b.fw.streaming.any()


def test_config_is_ignored_while_armed_and_a_bad_one_is_refused():
    b = armed_board()
    b.send(config(watchdog_ms=5))
    assert b.fw.watchdog == 0.2
    c = Board()
    c.send(p.Config(5, config().motors, None))          # a servo configuration that did not decode
    c.send(config(decimation=0))
    assert c.fw.config is None and c.fw.rx_bad_frames == 2
    c.send(config(decimation=2))
    assert c.fw.decimation == 2 and c.fw.config.servo == SERVO

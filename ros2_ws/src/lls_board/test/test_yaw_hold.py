"""The stance hip's yaw hold through the C servo (docs/slopes.md): the body's yaw held on the gait's stance.

In a stance whose plan has yaw gains (kp, kd not both 0), on a board with a gyro,
the stance hip's torque on its leg is

    tau = s (kp (s (yaw - course) - theta_ref(t)) + kd (s rate - theta_dot_ref(t))),

s = +1 for the left leg, -1 for the right; yaw is the gyro's integral, rate its
last finite sample, t the time since the touch-down; the reference is the cubic
Hermite from (theta_td, theta_dot_td) to (-theta_td, -theta_dot_td) over the
plan's stance time, held at its ends. Otherwise the stance hip is free.
"""
import math
import sys
from pathlib import Path

import pytest

from lls_control.contact_events import EventKind
from lls_control.impedance import ImpedanceBatch
from lls_control.leg_plans import StancePlan
from lls_control.leg_servo import JOINT_NAMES
from lls_control.stance_yaw_hold import StanceYawReference

sys.path.insert(0, str(Path(__file__).resolve().parent))   # servo_rig.py, next to this file
from servo_rig import DT, OMEGA, TD_CRANK, Rig  # noqa: E402

HOLD = dict(yaw_kp=1.0, yaw_kd=0.4, yaw_td=-0.056, yaw_rate_td=-0.95, stance_time=0.196, course=0.05)
SIGN = {'left': 1.0, 'right': -1.0}
HIP = {'left': 0, 'right': 2}
TOUCHDOWN_K = 50                  # the held leg's foot closes at sample 50 (t = 0.05 s)


def cubic(theta_td, rate_td, stance_time, t):
    """The reference (theta, theta_dot) t after the touch-down, in the Hermite basis."""
    if t <= 0.0:
        return theta_td, rate_td
    if t >= stance_time:
        return -theta_td, -rate_td
    T, s = stance_time, t / stance_time
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    p0, m0, p1, m1 = theta_td, T * rate_td, -theta_td, -T * rate_td
    return h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1, (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / T


def plan_reference(t):
    """HOLD's reference at time t [s] (the touch-down at sample TOUCHDOWN_K)."""
    return cubic(HOLD['yaw_td'], HOLD['yaw_rate_td'], HOLD['stance_time'], t - TOUCHDOWN_K * DT)


def law(side, hold, reference, t, yaw, rate):
    s = SIGN[side]
    theta_ref, rate_ref = reference
    return s * (hold['yaw_kp'] * (s * (yaw - hold['course']) - theta_ref)
                + hold['yaw_kd'] * (s * rate - rate_ref))


def trapezoid(rates, k):
    """The gyro's yaw at sample k (rates[i] at i * DT, from 0 at the first)."""
    return sum(0.5 * (rates[i] + rates[i - 1]) * DT for i in range(1, k + 1))


def held_stance(side, hold, rates, samples=120):
    """The ``side`` leg swings, then lands at 0.05 s on a stance plan with ``hold``; the gyro gives ``rates``
    (one per sample, None: no gyro). Returns the rig, the touch-down and [(k, t, hip effort)] from it on."""
    start = (side == 'right', side == 'left')                    # the other leg in stance, this one in the air
    q = (1.04, TD_CRANK, -1.04, TD_CRANK)
    rig = Rig(start, q)
    rig.run(TOUCHDOWN_K, rates=None if rates is None else (lambda t: rates[int(round(t / DT))]))
    assert rig.servo.load(StancePlan(side, 1, OMEGA, **hold), rig.t) is None
    touchdown, efforts = None, []
    for k in range(TOUCHDOWN_K, samples):
        t = rig.t
        events = rig.sample(contacts=(True, True), rate=None if rates is None else rates[k])
        touchdown = next((e for e in events if e.kind == EventKind.TOUCHDOWN), touchdown)
        if touchdown is not None:
            efforts.append((k, t, rig.servo.command(t)[HIP[side]].effort))
    assert (touchdown.side, touchdown.time) == (side, pytest.approx(TOUCHDOWN_K * DT))   # the first sample's time
    return rig, touchdown, efforts


def wavy(k):
    return 0.3 * math.sin(7.0 * k * DT) - 0.1


@pytest.mark.parametrize('side', ['left', 'right'])
def test_a_stance_hip_with_a_yaw_hold_turns_the_body_on_the_gyro(side):
    rates = [wavy(k) for k in range(120)]
    rig, touchdown, efforts = held_stance(side, HOLD, rates)
    assert len(efforts) > 60
    expected = [law(side, HOLD, plan_reference(t), t, trapezoid(rates, k), rates[k]) for k, t, _ in efforts]
    assert [e for _, _, e in efforts] == pytest.approx(expected, abs=1e-12)
    assert max(abs(e) for e in expected) > 0.01
    # The reference runs on past the last sample: the torque is a function of the command's time.
    t_late = TOUCHDOWN_K * DT + 0.25                             # past the stance time: the reference's end
    assert rig.servo.command(t_late)[HIP[side]].effort == pytest.approx(
        law(side, HOLD, (-HOLD['yaw_td'], -HOLD['yaw_rate_td']), t_late, trapezoid(rates, 119), rates[119]),
        abs=1e-12)


@pytest.mark.parametrize('side', ['left', 'right'])
@pytest.mark.parametrize('tau', [0.0, 0.07, 0.196, 0.3])
def test_on_the_reference_there_is_no_torque_and_off_it_the_reaction_restores(side, tau):
    """The body on the (mirrored) reference: no torque; a yaw error e: kp e; a rate error d: kd d (the body
    takes -tau: against its error, on either leg)."""
    s, error, last = SIGN[side], 0.05, 51                        # the touch-down is reported in sample 51
    theta_ref, rate_ref = cubic(HOLD['yaw_td'], HOLD['yaw_rate_td'], HOLD['stance_time'], tau)
    t = TOUCHDOWN_K * DT + tau

    def effort(rate, pulse, course_rate):
        """Constant gyro rate (plus a one-sample pulse adding ``pulse`` to the yaw), and the course that puts
        a body turning at ``course_rate`` on the reference at t."""
        rates = [rate] * 60
        rates[10] += pulse / DT
        course = course_rate * last * DT - s * theta_ref
        rig, _, _ = held_stance(side, dict(HOLD, course=course), rates, samples=last + 1)
        return rig.servo.command(t)[HIP[side]].effort

    on = s * rate_ref
    assert effort(on, 0.0, on) == pytest.approx(0.0, abs=1e-12)
    for e in (-error, error):
        assert effort(on, e, on) == pytest.approx(HOLD['yaw_kp'] * e, abs=1e-12)
        assert effort(on + 10 * e, 0.0, on + 10 * e) == pytest.approx(HOLD['yaw_kd'] * 10 * e, abs=1e-12)


def test_the_two_legs_hold_mirror_images():
    rates = [wavy(k) for k in range(120)]
    hold = dict(HOLD, yaw_kp=0.8, yaw_kd=0.3, course=0.1)
    _, _, left = held_stance('left', hold, rates)
    _, _, right = held_stance('right', dict(hold, course=-0.1), [-r for r in rates])
    assert [e for _, _, e in right] == pytest.approx([-e for _, _, e in left], abs=1e-12)
    assert max(abs(e) for _, _, e in left) > 0.01


def test_the_torque_follows_the_hosts_stance_yaw_reference():
    """The C hold against the host's description of it, lls_control.stance_yaw_hold.StanceYawReference."""
    rates = [wavy(k) for k in range(400)]
    reference = StanceYawReference(HOLD['yaw_td'], HOLD['yaw_rate_td'], HOLD['stance_time'])
    _, touchdown, efforts = held_stance('right', HOLD, rates, samples=400)
    assert efforts[-1][1] - touchdown.time > reference.stance_time        # past its end too
    expected = [law('right', HOLD, reference.at(t - touchdown.time), t, trapezoid(rates, k), rates[k])
                for k, t, _ in efforts]
    assert [e for _, _, e in efforts] == pytest.approx(expected, abs=1e-12)


def test_without_a_gyro_or_without_gains_the_stance_hip_stays_free():
    _, _, efforts = held_stance('right', HOLD, None)
    assert len(efforts) > 60 and [e for _, _, e in efforts] == [0.0] * len(efforts)
    _, _, efforts = held_stance('right', dict(HOLD, yaw_kp=0.0, yaw_kd=0.0), [0.3] * 120)
    assert len(efforts) > 60 and [e for _, _, e in efforts] == [0.0] * len(efforts)


def test_only_kd_is_a_hold_too():
    rates = [0.3] * 120
    _, _, efforts = held_stance('left', dict(HOLD, yaw_kp=0.0), rates)
    k, t, effort = efforts[10]
    theta_ref, rate_ref = plan_reference(t)
    assert effort == pytest.approx(HOLD['yaw_kd'] * (0.3 - rate_ref), abs=1e-12) and effort != 0.0


def test_a_non_finite_gyro_sample_leaves_the_last_rate_in_the_hold():
    rates = [wavy(k) for k in range(120)]
    rates[80] = math.nan
    _, _, efforts = held_stance('left', HOLD, rates)
    held = list(rates)
    held[80] = rates[79]                                          # what the gyro's integral and the hold use
    expected = [law('left', HOLD, plan_reference(t), t, trapezoid(held, k), held[k]) for k, t, _ in efforts]
    assert [e for _, _, e in efforts] == pytest.approx(expected, abs=1e-12)
    assert all(math.isfinite(e) for _, _, e in efforts)


def test_the_hold_is_fixed_at_the_touchdown_and_ends_at_the_liftoff():
    rates = [wavy(k) for k in range(200)]
    rig, touchdown, efforts = held_stance('left', HOLD, rates, samples=100)
    t = rig.t
    before = rig.servo.command(t)[0].effort
    # The plan of the leg's next stance, with other gains, comes mid-stance: this stance keeps its hold.
    assert rig.servo.load(StancePlan('left', 3, OMEGA, **dict(HOLD, yaw_kp=5.0, course=1.0)), t) is None
    assert before != 0.0
    assert rig.servo.command(t)[0].effort == before
    events = rig.run(2, contacts=(False, True), rates=0.0)
    assert [(e.kind, e.side) for e in events] == [(EventKind.LIFTOFF, 'left')]
    hip = rig.servo.command(rig.t)[0]
    assert not rig.servo.in_stance('left') and hip.kp == 1.6      # the swing PD, not the hold
    assert rig.servo.command(events[0].time)[0].effort == 0.0     # the quintic starts at rest


def test_the_fast_path_writes_the_yaw_holds_torque_too():
    rig = Rig((True, False))
    assert rig.servo.load(StancePlan('right', 1, OMEGA, **HOLD), 0.0) is None
    batch = ImpedanceBatch(JOINT_NAMES)
    for k in range(110):
        t = rig.t
        rig.sample(contacts=(True, k >= 30), rate=0.2)
        rig.servo.command_into(t, batch)
        for command in rig.servo.command(t):
            assert batch.get(command.name) == command
    assert batch.get('right_hip').effort != 0.0

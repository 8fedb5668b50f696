"""The hip through the C servo (paper III-B): free in stance, a minimum-jerk PD recirculation in swing.

In swing the hip's reference moves from the lift-off hip angle q0 to the swing
plan's touch-down angle q1 on the minimum-jerk quintic

    q(s) = q0 + (q1 - q0) (10 s^3 - 15 s^4 + 6 s^5),   s = (t - t_lo) / D,

in D = max(recirculation_fraction * predicted stance, min_recirculation_time),
then holds q1; the predicted stance is the configured step period, averaged
(weight 0.5) with each measured stance longer than 20 ms. The PD is the
plan's, and the feed-forward torque is inertia_feedforward * qdd.
"""
import sys
from pathlib import Path

import pytest

from lls_control.contact_events import EventKind
from lls_control.leg_plans import SwingPlan
from lls_control.leg_servo import ServoConfig
from lls_control.hip_servo import SwingGains

sys.path.insert(0, str(Path(__file__).resolve().parent))   # servo_rig.py, next to this file
from servo_rig import DT, T, TD_CRANK, Rig, step0_plans  # noqa: E402

KP, KD = 1.6, 0.03


def quintic(q0, q1, duration, u):
    """(q, qd, qdd) of the minimum-jerk move, u in [0, duration]."""
    s, d = u / duration, q1 - q0
    return (q0 + d * (10 * s**3 - 15 * s**4 + 6 * s**5),
            d * (30 * s**2 - 60 * s**3 + 30 * s**4) / duration,
            d * (60 * s - 180 * s**2 + 120 * s**3) / duration**2)


def linspace(a, b, n):
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def right_in_stance_then_lifting_off(stance_time, feedforward=1.0e-4, period=T, adapt=True, fraction=0.7):
    """The right leg in stance from t = 0 (left in the air), lifting off after ``stance_time`` at the hip
    angle -2.14 (the next samples move on: the event keeps the first one's)."""
    config = ServoConfig(step_period=period, swing=SwingGains(adapt_stance_time=adapt))
    plans = step0_plans(swing=dict(kp=KP, kd=KD, inertia_feedforward=feedforward, recirculation_fraction=fraction))
    rig = Rig((False, True), (2.1, TD_CRANK, -1.04, TD_CRANK), config, plans)
    rig.run(int(round(stance_time / DT)))
    events = rig.sample(contacts=(False, False), q=(2.1, TD_CRANK, -2.14, TD_CRANK))
    events += rig.sample(q=(2.1, TD_CRANK, -2.13, TD_CRANK))
    (lo,) = events
    assert (lo.kind, lo.side, lo.hip_angle) == (EventKind.LIFTOFF, 'right', -2.14)
    assert lo.time == pytest.approx(stance_time)
    return rig, lo


def test_a_stance_hip_is_free():
    rig = Rig()
    rig.run(50)
    hip = rig.servo.command(0.05)[0]
    assert rig.servo.in_stance('left')
    assert hip.name == 'left_hip'
    assert (hip.position, hip.velocity, hip.effort, hip.kp, hip.kd) == (0.0, 0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize('stance_time, adapt, period, duration', [
    (0.12, True, T, 0.7 * (0.5 * 0.12 + 0.5 * T)),        # the prediction averages the measured stance in
    (0.12, False, T, 0.7 * T),                             # not adapting: the step period
    (0.015, True, T, 0.7 * T),                             # 15 ms is no measurement of a stance
    (0.05, True, 0.05, 0.04),                              # 0.7 * 0.05 s is shorter than the 40 ms minimum
])
def test_the_swing_hip_follows_the_minimum_jerk_quintic_to_the_target_and_holds_it(stance_time, adapt, period,
                                                                                   duration):
    ff = 2.0e-4
    rig, lo = right_in_stance_then_lifting_off(stance_time, ff, period, adapt)
    q0, q1 = -2.14, -1.04
    assert not rig.servo.in_stance('right')
    previous = None
    for u in linspace(0.0, duration, 101):
        hip = rig.servo.command(lo.time + u)[2]
        q, qd, qdd = quintic(q0, q1, duration, min(u, duration))
        assert (hip.position, hip.velocity, hip.effort) == pytest.approx((q, qd, ff * qdd), abs=1e-9)
        assert (hip.kp, hip.kd) == (KP, KD)
        if previous is not None:
            assert hip.position >= previous - 1e-12           # monotone: no overshoot in the reference
        previous = hip.position
    start = rig.servo.command(lo.time)[2]
    assert (start.position, start.velocity) == pytest.approx((q0, 0.0), abs=1e-12)
    for late in (0.0, 0.001, 0.05):                           # reached at rest, then held until the touch-down
        end = rig.servo.command(lo.time + duration + late)[2]
        assert (end.position, end.velocity, end.effort) == pytest.approx((q1, 0.0, 0.0), abs=1e-12)
    before = rig.servo.command(lo.time + duration - 0.002)[2]
    assert before.position < q1 - 1e-9                        # and not earlier


def test_the_recirculations_velocity_and_feedforward_are_the_derivatives_of_its_position():
    rig, lo = right_in_stance_then_lifting_off(0.16, feedforward=1.0)   # effort = 1 kg m^2 * qdd
    duration, h = 0.7 * 0.16, 1e-5
    q = lambda t: rig.servo.command(t)[2].position                      # noqa: E731
    v = lambda t: rig.servo.command(t)[2].velocity                      # noqa: E731
    for u in linspace(0.01, duration - 0.01, 9):
        t = lo.time + u
        hip = rig.servo.command(t)[2]
        assert hip.velocity == pytest.approx((q(t + h) - q(t - h)) / (2 * h), rel=1e-6)
        assert hip.effort == pytest.approx((v(t + h) - v(t - h)) / (2 * h), rel=1e-5, abs=1e-3)
    assert q(lo.time + duration / 2) == pytest.approx((-2.14 - 1.04) / 2, abs=1e-12)
    end = rig.servo.command(lo.time + duration)[2]
    assert (end.velocity, end.effort) == (0.0, 0.0)


def test_a_new_target_mid_swing_restarts_the_move_from_the_current_reference():
    rig, lo = right_in_stance_then_lifting_off(0.16)
    duration, elapsed = 0.7 * 0.16, 0.03
    t = lo.time + elapsed
    rig.run(int(round(t / DT)) - rig.k, contacts=(False, False))
    before = rig.servo.command(t)[2].position
    assert before == pytest.approx(quintic(-2.14, -1.04, duration, elapsed)[0], abs=1e-12)
    assert rig.servo.load(SwingPlan('right', 1, -0.8, kp=KP, kd=KD), t) is None
    assert rig.servo.command(t)[2].position == pytest.approx(before, abs=1e-12)     # no jump
    rest = duration - elapsed                                   # the move keeps its end time
    for u in linspace(0.0, rest, 11):
        assert rig.servo.command(t + u)[2].position == pytest.approx(quintic(before, -0.8, rest, u)[0], abs=1e-9)
    assert rig.servo.command(t + 1.0)[2].position == pytest.approx(-0.8, abs=1e-12)

"""The board's heading through the C servo: the trapezoidal integral of its yaw-rate gyro.

yaw(t_k) = yaw(t_{k-1}) + (r_k + r_{k-1}) / 2 (t_k - t_{k-1}), from 0 at the
gyro's first sample; a non-finite sample is replaced by the last finite rate.
Every contact event carries the yaw of its own first sample.
"""
import math
import sys
from pathlib import Path

import pytest

from lls_board.leg_servo import GaitServo
from lls_control.contact_events import EventKind
from lls_control.leg_servo import ServoConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))   # servo_rig.py, next to this file
from servo_rig import DT, Q0, T, Rig, step0_plans, switches  # noqa: E402


def yaw_at_touchdown(samples, touchdown_time):
    """Feed (time, rate) samples, the right foot closing from ``touchdown_time`` on; the touch-down's yaw."""
    servo = GaitServo(ServoConfig(step_period=T), samples[0][0], Q0, switches(True, False), step0_plans())
    events = []
    for t, rate in samples:
        events += servo.sense(t, Q0, switches(True, t >= touchdown_time), rate)
    (touchdown,) = events
    assert touchdown.kind == EventKind.TOUCHDOWN and touchdown.time == touchdown_time
    return touchdown.yaw


def test_a_constant_rate_integrates_to_rate_times_time():
    samples = [(k * DT, 0.5) for k in range(1003)]
    assert yaw_at_touchdown(samples, samples[1000][0]) == pytest.approx(0.5, abs=1e-12)


def test_a_linear_rate_is_integrated_exactly_by_the_trapezoid():
    samples = [(0.01 * k, 3.0 * 0.01 * k) for k in range(103)]     # integral of 3 t: 1.5 t^2
    assert yaw_at_touchdown(samples, samples[100][0]) == pytest.approx(1.5, abs=1e-12)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_a_non_finite_sample_holds_the_last_rate(bad):
    samples = [(0.0, 1.0), (0.5, bad), (1.0, 1.0), (1.5, 1.0), (2.0, 1.0)]
    assert yaw_at_touchdown(samples, 1.0) == pytest.approx(1.0, abs=1e-15)


def test_an_event_carries_the_yaw_of_its_first_sample():
    rig = Rig((True, False), config=ServoConfig(step_period=T))
    rig.run(100, rates=2.0)
    events = rig.run(3, contacts=(True, True), rates=2.0)        # reported in the 2nd sample, at 0.101 s
    (touchdown,) = events
    assert touchdown.time == pytest.approx(0.1)
    assert touchdown.yaw == pytest.approx(2.0 * 0.1, abs=1e-12)


def test_the_integral_starts_at_the_gyros_first_sample():
    rig = Rig((True, False), config=ServoConfig(step_period=T))
    rig.run(50)                                                  # no gyro sample for 50 ms
    rig.run(150, rates=lambda t: 1.0 + t)
    (touchdown,) = rig.run(2, contacts=(True, True), rates=lambda t: 1.0 + t)
    # from 0.05 s to 0.2 s: the integral of 1 + t, exact for the trapezoid
    assert touchdown.time == pytest.approx(0.2)
    assert touchdown.yaw == pytest.approx((0.2 - 0.05) + (0.2**2 - 0.05**2) / 2, abs=1e-12)

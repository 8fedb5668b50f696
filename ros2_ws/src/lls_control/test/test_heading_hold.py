"""Heading hold: steering from the gyro yaw at touch-downs, applied antisymmetrically to eq. (2)'s targets."""
import math

import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.heading_hold import HeadingHold, HeadingHoldParams
from lls_control.leg_angle_planner import LegAnglePlanner, PlannerParams

B_TD, B_LO = 1.04, 0.997


def test_no_steering_before_both_legs_have_touched_down():
    hold = HeadingHold(HeadingHoldParams(gain=0.2, limit=0.05))
    assert hold.on_touchdown("left", 0.3) == 0.0
    assert hold.heading() is None and hold.reference is None


def test_offset_is_gain_times_the_stride_heading_error_and_clipped():
    hold = HeadingHold(HeadingHoldParams(gain=0.2, limit=0.05))
    hold.on_touchdown("left", 0.02)
    assert hold.on_touchdown("right", -0.04) == 0.0          # the first stride sets the reference: -0.01
    assert hold.reference == pytest.approx(-0.01)
    # left touches down at 0.10: the stride's heading is (0.10 - 0.04) / 2 = 0.03, 0.04 off the reference
    assert hold.on_touchdown("left", 0.10) == pytest.approx(0.2 * 0.04)
    # a large turn saturates at the limit, in both directions
    assert hold.on_touchdown("right", 1.0) == pytest.approx(0.05)
    hold.on_touchdown("left", -2.0)
    assert hold.on_touchdown("right", -2.0) == pytest.approx(-0.05)


def test_zero_gain_never_steers():
    hold = HeadingHold(HeadingHoldParams(gain=0.0))
    for side, yaw in (("left", 0.0), ("right", 0.0), ("left", 1.0), ("right", 1.0)):
        assert hold.on_touchdown(side, yaw) == 0.0


def test_the_feedforward_steers_from_the_first_touch_down_and_adds_to_the_feedback():
    hold = HeadingHold(HeadingHoldParams(gain=0.2, limit=0.05, feedforward=0.04))
    assert hold.on_touchdown("left", 0.02) == pytest.approx(0.04)
    assert hold.on_touchdown("right", -0.04) == pytest.approx(0.04)      # reference -0.01, no error yet
    assert hold.on_touchdown("left", 0.10) == pytest.approx(0.04 + 0.2 * 0.04)


def test_the_integral_sums_the_stride_errors_and_is_clipped_on_its_own():
    hold = HeadingHold(HeadingHoldParams(gain=0.2, limit=0.05, integral_gain=0.1, integral_limit=0.012))
    hold.on_touchdown("left", 0.0)
    hold.on_touchdown("right", 0.0)                                     # reference 0
    # both legs turned to 0.04 rad: the stride heading (the mean of the last two) is 0.02, then 0.04
    # P = 0.2 e (at most 0.05); I += 0.1 e per touch-down, at most 0.012
    expected = ((0.02, 0.002), (0.04, 0.006), (0.04, 0.010), (0.04, 0.012))
    for k, (error, integral) in enumerate(expected):
        side = ("left", "right")[k % 2]
        assert hold.on_touchdown(side, 0.04) == pytest.approx(0.2 * error + integral)
    assert hold.integral == pytest.approx(0.012)
    # and the error reversed unwinds it: heading 0 (I stays), then -0.04 (I -= 0.004)
    assert hold.on_touchdown("left", -0.04) == pytest.approx(0.012)
    assert hold.on_touchdown("right", -0.04) == pytest.approx(-0.008 + 0.008)


def test_without_a_gyro_or_with_the_hold_off_there_is_no_feedforward_either():
    """The planner calls the hold only for events that carry a yaw; with gain 0 the hold is off, its
    feed-forward and integral too."""
    off = HeadingHold(HeadingHoldParams(gain=0.0, integral_gain=0.1, feedforward=-0.03))
    assert [off.on_touchdown(s, 0.3 * k) for k, s in enumerate(("left", "right", "left"))] == [0.0, 0.0, 0.0]
    table = GaitTable.default()
    planner = GaitPlanner.at_speed(table, 1.0, heading=HeadingHoldParams(feedforward=0.05))
    planner.on_event(LegEvent(EventKind.TOUCHDOWN, "right", 0.16, leg_angle_to_hip_angle(1.03, "right", "td"), 1))
    assert planner.law.steering == 0.0


@pytest.mark.parametrize("kwargs, name", [({"integral_gain": -0.1}, "integral_gain"),
                                          ({"integral_gain": 1.5}, "integral_gain"),
                                          ({"integral_limit": 0.0}, "integral_limit"),
                                          ({"integral_limit": math.inf}, "integral_limit"),
                                          ({"feedforward": 0.6}, "feedforward"),
                                          ({"feedforward": math.nan}, "feedforward")])
def test_bad_integral_and_feedforward_are_refused_by_name(kwargs, name):
    with pytest.raises(ValueError, match=f"HeadingHoldParams.{name} must be in"):
        HeadingHoldParams(**kwargs)


@pytest.mark.parametrize("kwargs, name", [({"gain": -0.1}, "gain"), ({"gain": math.nan}, "gain"),
                                          ({"limit": 0.0}, "limit"), ({"limit": 0.5}, "limit")])
def test_bad_parameters_are_refused_by_name(kwargs, name):
    with pytest.raises(ValueError, match=f"HeadingHoldParams.{name}"):
        HeadingHoldParams(**kwargs)


def test_steering_adds_to_the_left_target_and_takes_from_the_right():
    plain = LegAnglePlanner(B_TD, B_LO, PlannerParams())
    steered = LegAnglePlanner(B_TD, B_LO, PlannerParams())
    steered.steering = 0.02
    for p in (plain, steered):
        p.start("left", 1.05)
    events = [LegEvent(EventKind.LIFTOFF, "left", 0.16, leg_angle_to_hip_angle(0.99, "left", "lo"), 0),
              LegEvent(EventKind.TOUCHDOWN, "right", 0.16, leg_angle_to_hip_angle(1.03, "right", "td"), 1),
              LegEvent(EventKind.LIFTOFF, "right", 0.32, leg_angle_to_hip_angle(1.0, "right", "lo"), 1),
              LegEvent(EventKind.TOUCHDOWN, "left", 0.32, leg_angle_to_hip_angle(1.02, "left", "td"), 2)]
    for e in events:
        a, b = plain.on_event(e), steered.on_event(e)
        if a is not None:
            sign = 1.0 if a.side == "left" else -1.0
            assert b.beta == pytest.approx(a.beta + sign * 0.02, abs=1e-12)
            assert b.hip_angle == pytest.approx(leg_angle_to_hip_angle(b.beta, b.side, "td"))


def _stride_events(planner, yaw_left, yaw_right, step, t):
    """One stride of the periodic gait's events, the touch-downs carrying the given gyro yaws."""
    out = []
    for side, other, yaw, k in (("left", "right", yaw_right, step), ("right", "left", yaw_left, step + 1)):
        out.append(planner.on_event(LegEvent(EventKind.LIFTOFF, side, t, leg_angle_to_hip_angle(B_LO, side, "lo"),
                                             k - 1, crank_angle=None, yaw=yaw)))
        out.append(planner.on_event(LegEvent(EventKind.TOUCHDOWN, other, t, leg_angle_to_hip_angle(B_TD, other, "td"),
                                             k, crank_angle=None, yaw=yaw)))
        t += 0.16
    return [p for p in out if p is not None]


def test_gait_planner_steers_only_with_a_gyro():
    table = GaitTable.default()
    with_gyro = GaitPlanner.at_speed(table, 1.0, heading=HeadingHoldParams(gain=0.2, limit=0.05))
    without = GaitPlanner.at_speed(table, 1.0, heading=HeadingHoldParams(gain=0.2, limit=0.05))
    _stride_events(with_gyro, 0.0, 0.0, 1, 0.16)
    _stride_events(without, None, None, 1, 0.16)
    turned = _stride_events(with_gyro, 0.1, 0.1, 3, 0.48)     # the robot has turned 0.1 rad to the left
    straight = _stride_events(without, None, None, 3, 0.48)
    assert with_gyro.law.steering == pytest.approx(0.2 * 0.1)
    assert without.law.steering == 0.0
    # the stride's first touch-down sees half the turn (0.05 rad), its second all of it
    for (a, b), turn in zip(zip(turned, straight), (0.05, 0.1)):
        sign = 1.0 if a.side == "left" else -1.0
        assert a.beta - b.beta == pytest.approx(sign * 0.2 * turn, abs=1e-9)


def test_a_yaw_rate_moves_the_reference_from_the_next_touch_down_at_the_stride_headings_time():
    hold = HeadingHold(HeadingHoldParams(gain=0.2, limit=0.05))
    hold.on_touchdown("left", 0.0, time=0.0)
    hold.on_touchdown("right", 0.0, time=0.2)                 # reference 0 at t = 0.1 (the mean time)
    hold.command_yaw_rate(0.5)
    # heading 0.05 at t = 0.3 (touch-downs at 0.4 and 0.2): the reference starts moving there, from 0
    assert hold.on_touchdown("left", 0.1, time=0.4) == pytest.approx(0.2 * 0.05)
    assert (hold.reference, hold.reference_time, hold.yaw_rate) == pytest.approx((0.0, 0.3, 0.5))
    # heading (0.1 + 0.3) / 2 = 0.2 at t = 0.5; the reference there: 0.5 * (0.5 - 0.3) = 0.1
    assert hold.on_touchdown("right", 0.3, time=0.6) == pytest.approx(0.2 * (0.2 - 0.1))
    assert hold.reference_at(0.5) == pytest.approx(0.1)


def test_the_turns_feedforward_adds_to_the_steer_and_steers_alone_with_the_hold_off():
    hold = HeadingHold(HeadingHoldParams(gain=0.2, limit=0.05, feedforward=0.01))
    assert hold.on_touchdown("left", 0.0, 0.0, turn=-0.03) == pytest.approx(0.01 - 0.03)
    hold.on_touchdown("right", 0.0, 0.2, turn=-0.03)
    assert hold.on_touchdown("left", 0.04, 0.4, turn=-0.03) == pytest.approx(0.01 - 0.03 + 0.2 * 0.02)
    off = HeadingHold(HeadingHoldParams(gain=0.0, feedforward=0.01))
    assert off.on_touchdown("left", 1.0, 0.0, turn=-0.03) == pytest.approx(-0.03)     # open loop: the turn only


def test_a_non_finite_yaw_rate_is_refused_by_the_hold():
    with pytest.raises(ValueError, match="yaw rate"):
        HeadingHold().command_yaw_rate(math.nan)

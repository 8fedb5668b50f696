"""The yaw-rate command: clamped per speed, NaN refused and counted, followed at a bounded yaw acceleration,
its feed-forward the rigid model's slope; and the planner steering with it (the gyro's hold or open loop)."""
import math

import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.heading_hold import HeadingHoldParams
from lls_control.speed_regulator import CommandOutcome
from lls_control.turning_feedforward import TurningFeedforward
from lls_control.yaw_rate_command import YawRateCommand, YawRateLimits

LIMITS = YawRateLimits([(0.6, 0.4), (1.4, 1.2)])
FF = TurningFeedforward([(0.5, -0.4), (1.5, -0.1)])


def test_the_command_is_clamped_to_the_range_at_the_commanded_speed_and_nan_is_refused():
    cmd = YawRateCommand(LIMITS, FF)
    assert cmd.command(0.5, 1.0) == CommandOutcome.ACCEPTED and cmd.value == 0.5      # limit 0.8 at 1.0 m/s
    assert cmd.command(-2.0, 1.0) == CommandOutcome.CLAMPED and cmd.value == pytest.approx(-0.8)
    assert cmd.command(math.nan, 1.0) == CommandOutcome.REJECTED and cmd.value == pytest.approx(-0.8)
    assert cmd.command(math.inf, 0.2) == CommandOutcome.REJECTED and (cmd.rejected, cmd.clamped) == (2, 1)
    assert cmd.command(1.0, 0.2) == CommandOutcome.CLAMPED and cmd.value == pytest.approx(0.4)   # held below


def test_the_followed_rate_moves_at_most_max_yaw_acceleration_between_touch_downs():
    cmd = YawRateCommand(LIMITS, FF, max_yaw_acceleration=0.5)
    cmd.command(0.3, 1.0)
    assert cmd.on_touchdown(1.0) == 0.0                      # the first touch-down: no interval yet
    assert cmd.on_touchdown(1.2) == pytest.approx(0.1)       # 0.5 rad/s^2 * 0.2 s
    assert cmd.on_touchdown(1.4) == pytest.approx(0.2)
    assert cmd.on_touchdown(2.4) == pytest.approx(0.3)       # reached, not passed
    cmd.command(-0.3, 1.0)
    assert cmd.on_touchdown(2.6) == pytest.approx(0.2)


def test_the_feedforward_is_the_slope_at_the_gait_speed_times_the_followed_rate():
    assert FF.slope(1.0) == pytest.approx(-0.25) and FF.slope(3.0) == pytest.approx(-0.1)
    assert FF.steer(1.0, 0.5) == pytest.approx(-0.125)
    cmd = YawRateCommand(LIMITS, FF, max_yaw_acceleration=10.0)
    cmd.command(0.5, 1.0)
    cmd.on_touchdown(0.0)
    cmd.on_touchdown(0.2)
    assert cmd.steer(1.0) == pytest.approx(-0.125)
    with pytest.raises(ValueError, match="finite"):
        FF.steer(1.0, math.nan)


def test_the_shipped_feedforward_matches_the_rigid_models_slope_at_1_mps():
    """-0.19 rad per rad/s at 1.0 m/s (docs/turning.md; lls_sim.rigid_body.turning computes it)."""
    assert TurningFeedforward.default().slope(1.0) == pytest.approx(-0.193, abs=0.01)
    assert YawRateLimits.default().max_yaw_rate(1.0) > 0.5


def _stance_change(side, t, yaw, step):
    """The other leg's lift-off and ``side``'s touch-down at ``t``."""
    other = "right" if side == "left" else "left"
    return (LegEvent(EventKind.LIFTOFF, other, t, leg_angle_to_hip_angle(0.99, other, "lo"), step - 1, yaw=yaw),
            LegEvent(EventKind.TOUCHDOWN, side, t, leg_angle_to_hip_angle(1.03, side, "td"), step, yaw=yaw))


@pytest.mark.parametrize("yaw", [0.0, None])
def test_the_planner_steers_the_turn_with_the_gyro_or_open_loop_without(yaw):
    table = GaitTable.default()
    cmd = YawRateCommand(LIMITS, FF, max_yaw_acceleration=100.0)
    planner = GaitPlanner.at_speed(table, 1.0, heading=HeadingHoldParams(gain=0.2, limit=0.05))
    planner.yaw_rate = cmd
    assert planner.command_yaw_rate(0.4) == CommandOutcome.ACCEPTED
    for k, (side, t) in enumerate((("right", 0.16), ("left", 0.32), ("right", 0.48))):
        for event in _stance_change(side, t, yaw, k + 1):
            planner.on_event(event)
    steer = FF.steer(planner.gait.speed, 0.4)
    # with the gyro at yaw 0: the reference, 0 at the first stride's heading time 0.24, moves at 0.4 rad/s
    # from there; at the last stride's heading time, 0.40, the heading 0 lags it by 0.4 * 0.16 rad
    expected = steer if yaw is None else steer + 0.2 * (0.0 - 0.4 * (0.40 - 0.24))
    assert planner.law.steering == pytest.approx(expected)

"""The gait's speed ramp (lls_control.speed_ramp): limits by robot speed, exact arrival, bad parameters."""
import math

import pytest

from lls_control.speed_ramp import SpeedRamp

RAMP = SpeedRamp(accel_slow=0.01, accel_fast=0.03, slow_speed=0.8, fast_speed=1.0, decel=0.005)


@pytest.mark.parametrize("robot_speed, accel", [(0.5, 0.01), (0.8, 0.01), (0.9, 0.02), (0.95, 0.025), (1.0, 0.03),
                                                (1.6, 0.03)])
def test_the_increase_per_stance_is_held_at_the_ends_and_linear_between(robot_speed, accel):
    assert RAMP.accel_at(robot_speed) == pytest.approx(accel)
    assert RAMP.next_speed(1.0, 2.0, robot_speed) == pytest.approx(1.0 + accel)


@pytest.mark.parametrize("robot_speed", [0.5, 0.9, 1.4])
def test_the_decrease_per_stance_is_the_same_at_every_speed(robot_speed):
    assert RAMP.next_speed(1.0, 0.5, robot_speed) == pytest.approx(0.995)


@pytest.mark.parametrize("target", [0.998, 1.0, 1.004])
def test_a_target_within_one_stance_is_reached_exactly(target):
    assert RAMP.next_speed(1.0, target, 1.0) == target


def test_a_step_is_followed_in_the_number_of_stances_the_limits_give():
    """0.3 m/s up at 0.03 per stance (robot speed held above fast_speed): 10 stances; down at 0.005: 60."""
    up, n = 1.0, 0
    while abs(up - 1.3) > 1e-9:
        up, n = RAMP.next_speed(up, 1.3, 1.2), n + 1
    down, m = 1.3, 0
    while abs(down - 1.0) > 1e-9:
        down, m = RAMP.next_speed(down, 1.0, 1.2), m + 1
    assert (n, m) == (10, 60)


@pytest.mark.parametrize("field", ["accel_slow", "accel_fast", "decel"])
@pytest.mark.parametrize("value", [0.0, -0.01, math.nan, math.inf])
def test_a_limit_that_is_not_positive_and_finite_is_refused_with_its_name(field, value):
    with pytest.raises(ValueError, match=field):
        SpeedRamp(**{field: value})


@pytest.mark.parametrize("slow, fast", [(1.0, 1.0), (1.0, 0.9), (0.0, 1.0), (math.nan, 1.0)])
def test_the_blend_speeds_must_be_positive_and_increasing(slow, fast):
    with pytest.raises(ValueError, match="slow_speed < fast_speed"):
        SpeedRamp(slow_speed=slow, fast_speed=fast)

"""The host's side of the board's leg servo: its configuration and the step-0 plans.

The servo itself is the firmware's (lls_board.leg_servo.GaitServo); its tests are
ros2_ws/src/lls_board/test/.
"""
import math

import pytest

from lls_control.crank_servo import CrankGains
from lls_control.leg_plans import StancePlan, SwingPlan, plan_problem
from lls_control.leg_servo import JOINT_NAMES, SIDES, ServoConfig, initial_plans
from lls_control.hip_servo import SwingGains


@pytest.mark.parametrize("kwargs, name", [({"step_period": 0.0}, "step_period"),
                                          ({"step_period": math.nan}, "step_period"),
                                          ({"l0": -1.0}, "l0"),
                                          ({"l_dev": 0.2}, "l_dev"),
                                          ({"l_dev": -0.01}, "l_dev")])
def test_the_configuration_is_validated(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ServoConfig(**kwargs)


def test_the_step0_plans_carry_the_configured_gains_for_both_legs():
    config = ServoConfig(crank=CrankGains(kp=5.0, kd=0.1, reset_fraction=0.9),
                         swing=SwingGains(kp=1.2, kd=0.02, inertia_feedforward=2e-4, recirculation_fraction=0.6))
    plans = initial_plans("left", 23.0, 0.1, {"left": 1.0, "right": -1.1}, config)
    assert set(plans) == set(SIDES) == {"left", "right"}
    assert plans["left"] == (StancePlan("left", 0, 23.0, 0.1, 5.0, 0.1, 0.9),
                             SwingPlan("left", 0, 1.0, 1.2, 0.02, 2e-4, 0.6))
    assert plans["right"][1].hip_target == -1.1 and plans["right"][0].side == "right"
    assert all(plan_problem(plan) is None for pair in plans.values() for plan in pair)


def test_the_joint_order_is_the_boards_motor_channels():
    assert JOINT_NAMES == ("left_hip", "left_crank", "right_hip", "right_crank")

"""The host's plan validator (lls_control.leg_plans.plan_problem): each bad field is named.

The board's own validator gives the same verdicts (ros2_ws/src/lls_board/test/test_plan_check.py).
"""
import math

import pytest

from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan, plan_problem, require_valid

OMEGA = 23.0


def test_valid_plans_pass_and_each_bad_field_is_named():
    assert plan_problem(StancePlan("left", 3, OMEGA)) is None
    assert plan_problem(SwingPlan("right", 3, -1.0)) is None
    assert plan_problem(StancePlan("left", 3, math.nan)) == PlanReject.NOT_FINITE
    assert plan_problem(SwingPlan("left", 3, math.inf)) == PlanReject.NOT_FINITE
    assert plan_problem(StancePlan("left", 3, -1.0)) == PlanReject.OMEGA_RANGE
    assert plan_problem(StancePlan("left", 3, 500.0)) == PlanReject.OMEGA_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, crank_phase_td=4.0)) == PlanReject.PHASE_RANGE
    assert plan_problem(SwingPlan("left", 3, -1.0)) == PlanReject.ANGLE_RANGE    # a left foot on the right
    assert plan_problem(SwingPlan("right", 3, -1.7)) == PlanReject.ANGLE_RANGE
    assert plan_problem(SwingPlan("right", 3, -1.0, kp=0.0)) == PlanReject.GAIN_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, reset_fraction=1.5)) == PlanReject.FRACTION_RANGE
    assert plan_problem(StancePlan("middle", 3, OMEGA)) == PlanReject.BAD_SIDE
    assert plan_problem(StancePlan("left", 3, OMEGA), current_step=4) == PlanReject.STEP_PAST


def test_the_yaw_holds_plan_fields_are_checked():
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_kp=1.0, yaw_kd=0.4, yaw_td=-0.06, yaw_rate_td=-0.9,
                                   stance_time=0.2, course=12.0)) is None
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_kp=-1.0)) == PlanReject.GAIN_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_kd=500.0)) == PlanReject.GAIN_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_td=2.0)) == PlanReject.YAW_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_rate_td=-60.0)) == PlanReject.YAW_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, stance_time=0.0)) == PlanReject.YAW_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, course=math.nan)) == PlanReject.NOT_FINITE


def test_require_valid_names_the_reason():
    plan = SwingPlan("right", 3, -1.0)
    assert require_valid(plan) is plan
    with pytest.raises(ValueError, match="angle_range"):
        require_valid(SwingPlan("right", 3, 1.0))

"""StancePlan / SwingPlan <-> their messages: every field crosses, the side as the leg constant."""
import pytest


@pytest.fixture
def conversions(ros_imports):
    from lls_control.nodes import conversions
    return conversions


def test_a_stance_plan_message_carries_every_field_and_comes_back_equal(conversions):
    from lls_control.leg_plans import StancePlan
    from lls_msgs_py.msg import StancePlan as StancePlanMsg
    plan = StancePlan('right', 41, 23.5, -0.25, kp=5.5, kd=0.11, reset_fraction=0.9)
    msg = conversions.plan_to_msg(plan, conversions.stamp_of(1.5))
    assert isinstance(msg, StancePlanMsg)
    assert (msg.leg, msg.step_index, msg.omega, msg.crank_phase_td, msg.kp, msg.kd, msg.reset_fraction) == (
        StancePlanMsg.RIGHT, 41, 23.5, -0.25, 5.5, 0.11, 0.9)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (1, 500_000_000, 'base_link')
    assert conversions.msg_to_plan(msg) == plan


def test_a_swing_plan_message_carries_every_field_and_comes_back_equal(conversions):
    from lls_control.leg_plans import SwingPlan
    from lls_msgs_py.msg import SwingPlan as SwingPlanMsg
    plan = SwingPlan('left', 7, 1.04, kp=1.5, kd=0.02, inertia_feedforward=2e-4, recirculation_fraction=0.6)
    msg = conversions.plan_to_msg(plan, conversions.stamp_of(0.0))
    assert isinstance(msg, SwingPlanMsg)
    assert (msg.leg, msg.step_index, msg.hip_target, msg.kp, msg.kd, msg.inertia_feedforward,
            msg.recirculation_fraction) == (SwingPlanMsg.LEFT, 7, 1.04, 1.5, 0.02, 2e-4, 0.6)
    assert conversions.msg_to_plan(msg) == plan


def test_the_arm_reply_carries_the_robot_time_the_bridge_armed_at(conversions):
    """The supervisor counts the run from this time, whatever the ground truth says when the reply comes."""
    assert conversions.armed_reply(2.5, 'lockstep') == 'armed at t=2.500000 s, stepping lockstep'
    assert conversions.armed_time('armed at t=2.500000 s') == 2.5
    assert conversions.armed_time(conversions.armed_reply(1234.000123, 'realtime')) == pytest.approx(1234.000123, abs=1e-9)
    # a refusal, or another bridge's plain reply: no time (the supervisor then reads its own clock)
    assert conversions.armed_time('not ready: nothing subscribes to /foot_contact yet') is None
    assert conversions.armed_time('armed') is None
    # and the bridge's stepping, which the summary reports (an older reply without it: unknown)
    assert conversions.armed_stepping('armed at t=2.500000 s, stepping realtime') == 'realtime'
    assert conversions.armed_stepping('armed at t=2.500000 s') is None
    assert conversions.armed_stepping('not ready: nothing subscribes to /foot_contact yet') is None

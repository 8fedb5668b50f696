"""Speed transitions (lls_control.speed_transition) and the planner's use of them (lls_control.gait_planner)."""
import math
from dataclasses import replace

import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.speed_regulator import SpeedLoopParams
from lls_control.speed_transition import HANDOVER, SpeedTransition, TransitionParams, TransitionStance

PARAMS = TransitionParams(enter=0.03, leave=0.02, lead_up=0.2, lead_down_slow=0.05, lead_down_fast=0.2,
                          slow_speed=0.8, fast_speed=1.1, min_down_command=0.9, down_gain=0.75,
                          legs_ahead_gain=0.3, legs_ahead_max=0.1, legs_ahead_below=0.9)


def test_no_transition_while_the_command_is_the_one_it_started_with():
    t = SpeedTransition(1.0, PARAMS)
    assert [t.next_stance(1.0, v) for v in (0.5, 1.0, 1.5)] == [None, None, None]
    assert t.started == 0


def test_a_step_up_leads_the_crank_by_the_error_up_to_lead_up():
    t = SpeedTransition(1.0, PARAMS)
    assert t.next_stance(1.3, 1.0) == TransitionStance(1.0, 1.2)          # the error 0.3, led by 0.2
    assert t.next_stance(1.3, 1.2) == TransitionStance(1.2, pytest.approx(1.3))  # the error itself below
    assert t.started == 1 and t.active


@pytest.mark.parametrize("robot_speed, lead", [(0.7, 0.05), (0.8, 0.05), (0.95, 0.125), (1.1, 0.2), (1.4, 0.2)])
def test_the_lead_when_slowing_is_held_at_the_ends_and_linear_between(robot_speed, lead):
    assert PARAMS.lead_down(robot_speed) == pytest.approx(lead)


@pytest.mark.parametrize("robot_speed, command, crank_speed", [(1.0, 0.6, 0.85), (1.1, 0.6, 0.9), (1.4, 0.6, 1.2),
                                                                (1.0, 0.9, 0.925)])
def test_a_step_down_leads_the_crank_by_down_gain_times_the_error_up_to_the_lead_at_the_robots_speed(
        robot_speed, command, crank_speed):
    t = SpeedTransition(2.0, replace(PARAMS, min_down_command=0.6, legs_ahead_gain=0.0))
    assert t.next_stance(command, robot_speed) == TransitionStance(robot_speed, pytest.approx(crank_speed))


@pytest.mark.parametrize("robot_speed, command, legs_speed", [
    (0.8, 0.6, 0.86),      # 0.3 x the error 0.2
    (1.0, 0.6, 1.1),       # 0.3 x 0.4 = 0.12, held at legs_ahead_max
    (0.75, 0.7, 0.765),    # 0.3 x 0.05
    (1.2, 0.9, 1.2),       # a command at legs_ahead_below: the legs at the robot's speed
])
def test_slowing_into_the_slow_gaits_the_legs_run_ahead_of_the_robot_by_a_fraction_of_the_error(
        robot_speed, command, legs_speed):
    t = SpeedTransition(2.0, replace(PARAMS, min_down_command=0.6))
    stance = t.next_stance(command, robot_speed)
    assert stance.legs_speed == pytest.approx(legs_speed)
    assert stance.crank_speed < robot_speed                         # the crank still brakes


def test_the_legs_never_run_ahead_when_speeding_up():
    assert PARAMS.legs_ahead(0.8, 0.6) == 0.0
    assert SpeedTransition(0.6, PARAMS).next_stance(0.8, 0.6).legs_speed == 0.6


def test_by_default_every_step_down_is_a_transition_and_the_slow_ones_run_the_legs_ahead():
    """The defaults (docs/speed_range.md): no step down within the speed range is left to the ramp."""
    defaults = TransitionParams()
    for command in (0.6, 0.7, 0.85, 1.0):
        t = SpeedTransition(1.3, defaults)
        stance = t.next_stance(command, 1.3)
        assert isinstance(stance, TransitionStance) and stance.crank_speed < 1.3
        assert (stance.legs_speed > 1.3) == (command < defaults.legs_ahead_below)


def test_the_transition_hands_over_once_within_leave_and_then_stays_out():
    t = SpeedTransition(1.0, PARAMS)
    assert isinstance(t.next_stance(1.3, 1.0), TransitionStance)
    assert t.next_stance(1.3, 1.29) == HANDOVER
    assert not t.active
    assert t.next_stance(1.3, 1.0) is None             # the same command: no new transition
    assert isinstance(t.next_stance(1.0, 1.3), TransitionStance)
    assert t.started == 2


@pytest.mark.parametrize("command, robot_speed", [(1.02, 1.0), (0.98, 1.0)])
def test_a_change_smaller_than_enter_is_left_to_the_ramp(command, robot_speed):
    t = SpeedTransition(1.0, PARAMS)
    assert t.next_stance(command, robot_speed) is None and not t.active


@pytest.mark.parametrize("command", [0.6, 0.7, 0.85])
def test_a_step_down_into_the_slow_gaits_is_left_to_the_ramp(command):
    t = SpeedTransition(1.0, PARAMS)
    assert t.next_stance(command, 1.0) is None and not t.active


def test_a_step_down_to_min_down_command_is_a_transition():
    t = SpeedTransition(1.2, PARAMS)
    assert t.next_stance(0.9, 1.2) == TransitionStance(1.2, pytest.approx(1.0))


def test_without_a_stride_speed_there_is_no_transition_stance_but_the_transition_goes_on():
    t = SpeedTransition(1.0, PARAMS)
    assert isinstance(t.next_stance(1.3, 1.0), TransitionStance)
    assert t.next_stance(1.3, None) is None and t.active
    assert t.next_stance(1.3, 1.1) == TransitionStance(1.1, pytest.approx(1.3))


def test_a_command_given_while_the_speed_is_unknown_starts_no_transition():
    t = SpeedTransition(1.0, PARAMS)
    assert t.next_stance(1.3, None) is None
    assert t.next_stance(1.3, 1.0) is None and t.started == 0


def test_disabled_never_starts_one():
    t = SpeedTransition(1.0, TransitionParams(enabled=False))
    assert t.next_stance(1.3, 1.0) is None and t.started == 0


@pytest.mark.parametrize("field", ["enter", "leave", "lead_up", "lead_down_slow", "lead_down_fast",
                                   "min_down_command", "legs_ahead_max", "legs_ahead_below"])
@pytest.mark.parametrize("value", [0.0, -0.1, math.nan, math.inf])
def test_a_parameter_that_is_not_positive_and_finite_is_refused_with_its_name(field, value):
    kwargs = {field: value}
    if field == "enter":
        kwargs["leave"] = 0.001
    with pytest.raises(ValueError, match=field):
        TransitionParams(**kwargs)


@pytest.mark.parametrize("value", [0.0, 1.5, math.nan])
def test_a_down_gain_outside_0_1_is_refused(value):
    with pytest.raises(ValueError, match="down_gain"):
        TransitionParams(down_gain=value)


@pytest.mark.parametrize("value", [-0.1, 1.5, math.nan])
def test_a_legs_ahead_gain_outside_0_1_is_refused(value):
    with pytest.raises(ValueError, match="legs_ahead_gain"):
        TransitionParams(legs_ahead_gain=value)


def test_leave_above_enter_and_unordered_blend_speeds_are_refused():
    with pytest.raises(ValueError, match="leave <= enter"):
        TransitionParams(enter=0.02, leave=0.03)
    with pytest.raises(ValueError, match="slow_speed < fast_speed"):
        TransitionParams(slow_speed=1.1, fast_speed=0.8)


# --- the planner: which gait a transition stance runs -------------------------------------------------

def _event(kind, side, step, t, beta, crank=0.0):
    phase = "td" if kind == EventKind.TOUCHDOWN else "lo"
    return LegEvent(kind, side, t, leg_angle_to_hip_angle(beta, side, phase), step, crank, 0.0)


def _planner_after_a_step(start, command):
    """A planner run 4 stances at ``start``'s gait, then commanded ``command``: its plan at the next touch-down,
    the robot's stride speed it planned from, and the planner."""
    planner = GaitPlanner.at_speed(GaitTable.default(), start, speed_loop=SpeedLoopParams())
    g = planner.gait
    t, step = 0.0, 0
    planner.on_event(_event(EventKind.LIFTOFF, "right", 0, t, g.beta_des_lo))
    for _ in range(4):                                     # stances at the gait, for a stride speed
        step += 1
        planner.on_event(_event(EventKind.TOUCHDOWN, "left" if step % 2 else "right", step, t, g.beta_des_td))
        t += g.step_period
        planner.on_event(_event(EventKind.LIFTOFF, "left" if step % 2 else "right", step, t, g.beta_des_lo,
                                crank=g.omega * g.step_period))
    v = planner.regulator.stride_speed()
    assert v is not None and 0.5 < v < 1.5
    planner.command_speed(command)
    step += 1
    plan = planner.on_event(_event(EventKind.TOUCHDOWN, "left" if step % 2 else "right", step, t, g.beta_des_td))
    return plan, v, planner


def test_a_transition_stance_runs_the_leg_angles_of_the_robots_speed_and_the_crank_of_the_lead():
    """After a step 1.0 -> 1.3 m/s, the planned stance has beta_des of the table's gait for the robot's
    stride speed and omega of the gait for that speed + 0.2 m/s (each through the speed loop's ratio)."""
    plan, v, planner = _planner_after_a_step(1.0, 1.3)
    table, reg = planner.policy.table, planner.regulator
    legs = table.lookup(reg.table_speed_for(v))
    crank = table.lookup(reg.table_speed_for(min(v + 0.2, 1.3)))
    assert plan.beta_des_td == pytest.approx(legs.beta_des_td)
    assert plan.beta_des_lo == pytest.approx(legs.beta_des_lo)
    assert plan.omega == pytest.approx(crank.omega)
    assert plan.omega > legs.omega


def test_slowing_into_a_slow_gait_the_stance_runs_the_leg_angles_of_a_gait_ahead_of_the_robot():
    """After a step 1.0 -> 0.7 m/s (defaults): beta_des of the gait 0.3 x the error (at most 0.1 m/s) above
    the robot's stride speed, omega of the gait below it by down_gain x the error, at most the lead there."""
    plan, v, planner = _planner_after_a_step(1.0, 0.7)
    table, reg, p = planner.policy.table, planner.regulator, TransitionParams()
    ahead = min(0.3 * (v - 0.7), 0.1)
    legs = table.lookup(reg.table_speed_for(v + ahead))
    crank = table.lookup(reg.table_speed_for(v - min(p.down_gain * (v - 0.7), p.lead_down(v))))
    at_robot = table.lookup(reg.table_speed_for(v))
    assert plan.beta_des_td == pytest.approx(legs.beta_des_td)
    assert plan.beta_des_td < at_robot.beta_des_td               # the faster gait's smaller touch-down angle
    assert plan.omega == pytest.approx(crank.omega)
    assert plan.omega < at_robot.omega

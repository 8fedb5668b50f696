"""The leg_angle_planner's one nested config: its ROS names, its defaults and its checks."""
import pytest

from lls_control.brake_plan import BrakeParams
from lls_control.heading_hold import HeadingHoldParams
from lls_control.leg_angle_law import LegAngleGains
from lls_control.leg_angle_planner import GainSchedule
from lls_control.nodes.nested_parameters import build, parameter_specs
from lls_control.nodes.parameters import ParameterError
from lls_control.planner_config import TUNABLE, TUNING_GROUPS, PlannerConfig
from lls_control.speed_ramp import SpeedRamp
from lls_control.speed_regulator import SpeedLoopParams
from lls_control.speed_transition import TransitionParams


def specs():
    return {s.name: s for s in parameter_specs(PlannerConfig(), TUNABLE)}


def defaults():
    return {name: spec.default for name, spec in specs().items()}


def test_the_groups_are_the_cores_parameter_sets_named_by_path():
    names = set(specs())
    for group, cls, fields in (('transition', TransitionParams, 13), ('ramp', SpeedRamp, 5), ('brake', BrakeParams, 3),
                               ('heading', HeadingHoldParams, 5)):
        assert len([n for n in names if n.startswith(group + '.')]) == fields, group
        assert specs()[f'{group}.{next(iter(cls.__dataclass_fields__))}'].default == getattr(
            cls(), next(iter(cls.__dataclass_fields__)))
    # the speed loop's measured feed-forward and settling are no parameters
    assert {n for n in names if n.startswith('speed_loop.')} == {'speed_loop.low', 'speed_loop.high', 'speed_loop.ki'}
    # the lockstep command gate (lls_control.command_gate): off unless a course asks for it
    assert {n for n in names if n.startswith('cmd_vel.')} == {'cmd_vel.await_answer', 'cmd_vel.timeout'}
    assert specs()['cmd_vel.await_answer'].default is False
    assert len(names) == 50 and not [n for n in names if n.startswith('transition_')]


def test_the_defaults_are_the_robots_measured_ones_not_the_classes():
    s = specs()
    # the paper's fixed gains (0.18, -0.02), and the schedule measured on the MuJoCo robot (docs/speed_range.md)
    assert (s['gains.c1'].default, s['gains.c2'].default) == (0.18, -0.02)
    assert (s['schedule.slow.c1'].default, s['schedule.slow.c2'].default) == (0.6, 0.3)
    assert (s['schedule.fast.c1'].default, s['schedule.fast.c2'].default) == (0.5, 0.1)
    assert (s['transition.lead_up'].default, s['transition.lead_down_slow'].default) == (0.2, 0.06)


def test_built_from_the_flat_defaults_it_is_the_default_config():
    config = build(PlannerConfig(), defaults())
    assert config == PlannerConfig()
    params = config.planner_params()
    assert params.schedule == GainSchedule() and params.gains == LegAngleGains(0.18, -0.02)
    assert build(PlannerConfig(), {**defaults(), 'gain_schedule': False}).planner_params().schedule is None


def test_a_flat_value_lands_in_its_group():
    config = build(PlannerConfig(), {**defaults(), 'transition.lead_up': 0.25, 'schedule.fast.c2': 0.0,
                                     'speed_loop.ki': 0.1})
    assert config.transition.lead_up == 0.25 and config.schedule.fast == LegAngleGains(0.5, 0.0)
    assert config.speed_loop.ki == 0.1 and config.speed_loop.max_lead == SpeedLoopParams().max_lead


@pytest.mark.parametrize('changes,message', [
    ({'gains.c1': 0.9, 'gains.c2': 0.5}, r"^parameters: 'gains\.c1' \+ 'gains\.c2' = 1\.4 is out of range: "
                                         r"allowed \[-0\.99, 0\.99\]"),
    ({'schedule.slow.c1': 0.8}, r"'schedule\.slow\.c1' \+ 'schedule\.slow\.c2' = 1\.1 is out of range"),
    ({'beta_min': 1.5}, r"'beta_min' = 1\.5 must be below 'beta_max' = 1\.45"),
    ({'speed': 1.5}, r"'speed' = 1\.5 m/s is out of range: allowed \[0\.6, 1\.4\] \(speed_loop\.low, speed_loop\.high\)"),
    ({'ramp.slow_speed': 1.2}, r'^parameters ramp\.\*: SpeedRamp needs 0 < slow_speed < fast_speed, got 1\.2, 1\.0'),
    ({'schedule.slow_speed': 1.2}, r'^parameters schedule\.\*: GainSchedule needs 0 < slow_speed < fast_speed'),
])
def test_a_refused_combination_stops_with_the_names(changes, message):
    with pytest.raises(ParameterError, match=message):
        build(PlannerConfig(), {**defaults(), **changes})


def test_only_the_applied_gains_are_tunable_and_the_profile_holds_the_measured_groups():
    tunable = {name for name, spec in specs().items() if not spec.read_only}
    assert tunable == {'gains.c1', 'gains.c2', 'speed_loop.ki', 'heading.gain', 'heading.integral_gain'}
    assert set(TUNING_GROUPS) == {'schedule', 'speed_loop', 'ramp', 'transition', 'brake'}

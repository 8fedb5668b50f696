"""Live tuning: the review of ``ros2 param set`` (lls_control.nodes.parameters.LiveTuning) and the
planner's retune (GaitPlanner.retune), without ROS."""
import pytest

from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.leg_angle_law import LegAngleGains
from lls_control.leg_angle_planner import GainSchedule, PlannerParams
from lls_control.nodes.parameters import LiveTuning, ParameterError, ParamSpec

SPECS = (
    ParamSpec('kp', 5.0, 'stiffness', 0.001, 1000.0, read_only=False),
    ParamSpec('kd', 0.1, 'damping', 0.0, 100.0, read_only=False),
    ParamSpec('port', '', 'serial device'),
)


def tuning(check_together=None):
    applied = []
    values = {'kp': 5.0, 'kd': 0.1, 'port': ''}
    return LiveTuning(SPECS, values, applied.append, check_together), values, applied


def test_a_value_in_range_is_taken_and_applied_once():
    live, values, applied = tuning()
    live.commit(live.review({'kp': 7}))          # an integer from the command line is a float gain
    assert values['kp'] == 7.0 and isinstance(values['kp'], float)
    assert applied == [{'kp'}]


def test_a_value_out_of_range_is_refused_with_the_range_and_nothing_changes():
    live, values, applied = tuning()
    with pytest.raises(ParameterError, match=r"'kp' = 5000.0 is out of range: allowed \[0.001, 1000\]"):
        live.review({'kp': 5000.0, 'kd': 0.2})
    assert values == {'kp': 5.0, 'kd': 0.1, 'port': ''} and applied == []


def test_a_read_only_parameter_is_refused_by_name_with_the_tunables():
    live, values, _ = tuning()
    with pytest.raises(ParameterError, match=r"'port' is read-only: it is set at start \(tunable: kd, kp\)"):
        live.review({'port': '/dev/ttyUSB0'})
    assert values['port'] == ''


def test_parameters_not_declared_from_specs_pass_unchecked():
    live, values, applied = tuning()
    assert live.review({'use_sim_time': True}) == {}
    live.commit({})
    assert applied == []


def test_the_nodes_check_of_values_together_sees_the_new_ones():
    def at_most_ten(p):
        if p['kp'] + p['kd'] > 10.0:
            raise ParameterError(f"kp + kd = {p['kp'] + p['kd']:g} is above 10")
    live, values, _ = tuning(at_most_ten)
    with pytest.raises(ParameterError, match='kp \\+ kd = 10.1 is above 10'):
        live.review({'kp': 10.0})
    assert live.review({'kp': 9.0}) == {'kp': 9.0}


def test_descriptions_say_whether_a_parameter_can_change_while_running():
    assert SPECS[0].descriptor().description.endswith('(allowed: [0.001, 1000]; tunable while running)')
    assert SPECS[2].descriptor().description.endswith('(allowed: a str; read-only: set at start)')
    assert SPECS[0].descriptor().read_only is False and SPECS[2].descriptor().read_only is True


# ------------------------------------------------------------------ the planner's retune

def fixed_gain_planner():
    return GaitPlanner.at_speed(GaitTable.default(), 1.0, PlannerParams(schedule=None))


def test_retuned_fixed_gains_give_eq_4s_c3():
    planner = fixed_gain_planner()
    planner.retune(gains=LegAngleGains(0.2, -0.1))
    g = planner.gait
    # eq. (4): c3 = 1 - c1 - (beta_des^LO / beta_des^TD) c2
    assert planner.c3() == pytest.approx(1.0 - 0.2 - (g.beta_des_lo / g.beta_des_td) * (-0.1), rel=1e-12)
    assert planner.law.params.gains == LegAngleGains(0.2, -0.1)


def test_with_a_gain_schedule_the_schedule_keeps_choosing_c1_c2():
    planner = GaitPlanner.at_speed(GaitTable.default(), 1.0, PlannerParams(schedule=GainSchedule()))
    before = planner.params.gains
    planner.retune(gains=LegAngleGains(0.2, -0.1))
    assert planner.params.gains == before


def test_retune_of_the_speed_loop_and_heading_gains():
    planner = fixed_gain_planner()
    planner.retune(speed_loop_gain=0.2, heading_gain=0.4, heading_integral_gain=0.01)
    assert planner.regulator.params.ki == 0.2
    assert (planner.heading.params.gain, planner.heading.params.integral_gain) == (0.4, 0.01)


def test_a_retune_its_parameter_sets_refuse_changes_nothing():
    planner = fixed_gain_planner()
    gains, ki, heading = planner.params.gains, planner.regulator.params.ki, planner.heading.params
    with pytest.raises(ValueError):
        planner.retune(gains=LegAngleGains(0.2, -0.1), speed_loop_gain=0.2, heading_gain=-1.0)
    assert (planner.params.gains, planner.regulator.params.ki, planner.heading.params) == (gains, ki, heading)

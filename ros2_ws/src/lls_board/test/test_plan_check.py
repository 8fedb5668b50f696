"""The board's plan validator (C, lls_board.leg_servo.plan_check) and the host's
(lls_control.leg_plans.plan_problem) give the same verdict on any plan.

Each field of a plan is mostly a valid value and sometimes anything else (NaN,
inf, a bound or the double next to it, any float); the side is sometimes no
leg; the step index sometimes negative, past 2^32 - 1, past int64 or no
integer at all; the servo's stance counter is small or at the uint32 edge.
"""
import collections
import math

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from lls_board.leg_servo import plan_check
from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan, plan_problem

PI, HALF_PI = math.pi, math.pi / 2


def up(x):
    return math.nextafter(x, math.inf)


def down(x):
    return math.nextafter(x, -math.inf)


def around(*bounds):
    """Each bound and the doubles either side of it."""
    return [v for b in bounds for v in (down(b), b, up(b))]


NON_FINITE = [math.nan, math.inf, -math.inf]
#: field: (a strategy of valid values, values at and past its bounds)
STANCE_FIELDS = {
    'omega': (st.floats(1e-3, 200.0), around(0.0, 200.0) + [-23.0, 1e300]),
    'crank_phase_td': (st.floats(-PI, PI), around(-PI, PI) + [4.0, -7.0]),
    'kp': (st.floats(1e-6, 1000.0), around(0.0, 1000.0) + [-1.0]),
    'kd': (st.floats(0.0, 100.0), around(0.0, 100.0) + [-0.0, 1e6]),
    'reset_fraction': (st.floats(1e-6, 1.0), around(0.0, 1.0) + [1.5]),
    'yaw_kp': (st.floats(0.0, 1000.0), around(0.0, 1000.0) + [-0.0]),
    'yaw_kd': (st.floats(0.0, 100.0), around(0.0, 100.0) + [500.0]),
    'yaw_td': (st.floats(-HALF_PI, HALF_PI), around(-HALF_PI, HALF_PI) + [2.0]),
    'yaw_rate_td': (st.floats(-50.0, 50.0), around(-50.0, 50.0) + [-60.0]),
    'stance_time': (st.floats(1e-6, 2.0), around(0.0, 2.0) + [-0.2]),
    'course': (st.floats(-100.0, 100.0), [1e300, -1e300, 0.0]),
}
SWING_FIELDS = {
    'hip_target': (st.floats(1e-6, HALF_PI, exclude_max=True),          # the left leg's: signed by the side
                   around(0.0, HALF_PI, -HALF_PI) + [-1.7, 1.7, -1.0, 1.0]),
    'kp': STANCE_FIELDS['kp'],
    'kd': STANCE_FIELDS['kd'],
    'inertia_feedforward': (st.floats(0.0, 1.0), around(0.0, 1.0) + [2.0]),
    'recirculation_fraction': STANCE_FIELDS['reset_fraction'],
}
SIDES = st.sampled_from(['left', 'right'] * 6 + ['middle', '', 'Left', None])
ODD_STEPS = st.sampled_from([-1, -2**31, 2**32 - 1, 2**32, 2**63 - 1, 2**63, -2**63, -2**63 - 1, 2**80,
                             True, 1.0, 2.5, None])
CURRENT = st.one_of(st.integers(0, 10), st.sampled_from([2**32 - 1, 2**32, 2**33]))
FAST = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])


def value(draw, valid, edges):
    """Mostly a valid value; one in eight an edge or a non-finite one, one in sixteen any float."""
    pick = draw(st.integers(0, 15))
    if pick < 2:
        return draw(st.sampled_from(edges + NON_FINITE))
    if pick == 2:
        return draw(st.floats())
    return draw(valid)


def step(draw):
    pick = draw(st.integers(0, 9))
    if pick < 7:
        return draw(st.integers(0, 40))
    return draw(ODD_STEPS if pick == 7 else st.integers(-2**70, 2**70))


@st.composite
def stance_plans(draw):
    values = {name: value(draw, *spec) for name, spec in STANCE_FIELDS.items()}
    return StancePlan(draw(SIDES), step(draw), **values)


@st.composite
def swing_plans(draw):
    side = draw(SIDES)
    values = {name: value(draw, *spec) for name, spec in SWING_FIELDS.items()}
    if side == 'right' or (side != 'left' and draw(st.booleans())):
        values['hip_target'] = -values['hip_target']     # a valid target is on the leg's own side
    return SwingPlan(side, step(draw), **values)


PLANS = st.tuples(st.one_of(stance_plans(), swing_plans()), CURRENT)


def test_the_board_and_the_host_give_the_same_verdict():
    verdicts = collections.Counter()

    @settings(max_examples=3000, **FAST)
    @given(PLANS)
    def same_verdict(case):
        plan, current_step = case
        verdict = plan_problem(plan, current_step)
        assert plan_check(plan, current_step) == verdict
        verdicts[verdict] += 1

    same_verdict()
    # No vacuous property: the plans come to every verdict.
    assert set(verdicts) == {None, *PlanReject}, verdicts


OMEGA = 23.0


@pytest.mark.parametrize('plan, current_step, verdict', [
    (StancePlan('left', 3, OMEGA), 0, None),
    (SwingPlan('right', 3, -1.0), 3, None),
    (StancePlan('left', 3, math.nan), 0, PlanReject.NOT_FINITE),
    (SwingPlan('left', 3, math.inf), 0, PlanReject.NOT_FINITE),
    (StancePlan('left', 3, OMEGA, course=math.nan), 0, PlanReject.NOT_FINITE),
    (StancePlan('left', 3, -1.0), 0, PlanReject.OMEGA_RANGE),
    (StancePlan('left', 3, 500.0), 0, PlanReject.OMEGA_RANGE),
    (StancePlan('left', 3, OMEGA, crank_phase_td=4.0), 0, PlanReject.PHASE_RANGE),
    (SwingPlan('left', 3, -1.0), 0, PlanReject.ANGLE_RANGE),          # a left foot on the right
    (SwingPlan('right', 3, -1.7), 0, PlanReject.ANGLE_RANGE),
    (SwingPlan('right', 3, -1.0, kp=0.0), 0, PlanReject.GAIN_RANGE),
    (StancePlan('left', 3, OMEGA, yaw_kp=-1.0), 0, PlanReject.GAIN_RANGE),
    (StancePlan('left', 3, OMEGA, yaw_kd=500.0), 0, PlanReject.GAIN_RANGE),
    (SwingPlan('right', 3, -1.0, inertia_feedforward=2.0), 0, PlanReject.GAIN_RANGE),
    (StancePlan('left', 3, OMEGA, reset_fraction=1.5), 0, PlanReject.FRACTION_RANGE),
    (SwingPlan('right', 3, -1.0, recirculation_fraction=0.0), 0, PlanReject.FRACTION_RANGE),
    (StancePlan('left', 3, OMEGA, yaw_td=2.0), 0, PlanReject.YAW_RANGE),
    (StancePlan('left', 3, OMEGA, yaw_rate_td=-60.0), 0, PlanReject.YAW_RANGE),
    (StancePlan('left', 3, OMEGA, stance_time=0.0), 0, PlanReject.YAW_RANGE),
    (StancePlan('middle', 3, OMEGA), 0, PlanReject.BAD_SIDE),
    (StancePlan('middle', 3, math.nan), 0, PlanReject.BAD_SIDE),      # the side is checked first
    (StancePlan('left', 3, OMEGA), 4, PlanReject.STEP_PAST),
    (StancePlan('left', -1, OMEGA), 0, PlanReject.STEP_PAST),
    (SwingPlan('left', 2**32, 1.0), 0, PlanReject.STEP_PAST),          # past the wire's uint32
    (SwingPlan('left', 2**32 - 1, 1.0), 0, None),
    (SwingPlan('left', 2**32 - 1, math.nan), 0, PlanReject.NOT_FINITE),  # finiteness before the step
])
def test_each_bad_field_is_named_by_the_board(plan, current_step, verdict):
    assert plan_check(plan, current_step) == verdict

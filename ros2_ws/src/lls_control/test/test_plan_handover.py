"""The deterministic plan hand-over: an event's plans reach the servo a fixed number of periods later."""
import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.leg_plans import StancePlan, SwingPlan
from lls_control.plan_handover import PlanHandover

TD_RIGHT_1 = LegEvent(EventKind.TOUCHDOWN, 'right', 0.1, -1.0, 1)
LO_LEFT_0 = LegEvent(EventKind.LIFTOFF, 'left', 0.1, 2.1, 0)


def test_a_touchdown_asks_for_the_other_legs_plans_of_the_next_stance_due_after_the_delay():
    h = PlanHandover(3)
    h.expect(100, [LO_LEFT_0, TD_RIGHT_1])
    stance, swing = StancePlan('left', 2, 20.0), SwingPlan('left', 2, 1.0)
    assert h.offer(stance) is None and h.offer(swing) is None      # held
    assert h.release(102) == ([], [])
    assert h.release(103) == ([stance, swing], [])
    assert h.release(104) == ([], [])


def test_a_plan_not_there_when_due_is_missing_until_it_comes():
    h = PlanHandover(0)
    h.expect(7, [TD_RIGHT_1])
    h.offer(StancePlan('left', 2, 20.0))
    plans, missing = h.release(7)
    assert [p.step_index for p in plans] == [2] and missing == [('swing', 'left', 2)]
    swing = SwingPlan('left', 2, 1.0)
    assert h.offer(swing) is None
    assert h.release(9) == ([swing], [])


def test_plans_nobody_waits_for_pass_at_once_and_the_newest_held_version_counts():
    h = PlanHandover(5)
    initial = StancePlan('right', 0, 20.0)
    assert h.offer(initial) is initial
    h.expect(0, [TD_RIGHT_1])
    h.offer(StancePlan('left', 2, 20.0))
    newer = StancePlan('left', 2, 21.0)
    h.offer(newer)
    h.offer(SwingPlan('left', 2, 1.0))
    assert h.release(5)[0][0] is newer
    resent = StancePlan('left', 2, 21.0)
    assert h.offer(resent) is resent          # already handed over: a re-send passes (the servo ignores it)


def test_the_delay_must_be_a_whole_number_of_periods():
    with pytest.raises(ValueError, match='delay_periods'):
        PlanHandover(-1)

"""The leg-angle planner: eq. (2)+(4) applied causally at the stance transitions."""
import math

import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.leg_angle_law import LegAngleGains
from lls_control.leg_angle_planner import LegAnglePlanner, LoSource, PlannerParams

B_TD, B_LO = 1.04, 0.997


def transition(t, lifted, beta_lo, planted, beta_td, step):
    return [LegEvent(EventKind.LIFTOFF, lifted, t, leg_angle_to_hip_angle(beta_lo, lifted, "lo"), step - 1),
            LegEvent(EventKind.TOUCHDOWN, planted, t, leg_angle_to_hip_angle(beta_td, planted, "td"), step)]


def eq2(bt, bl, c1=0.18, c2=-0.02):
    c3 = 1 - c1 - (B_LO / B_TD) * c2      # eq. (4), written out independently
    return c1 * bt + c2 * bl + c3 * B_TD


@pytest.mark.parametrize("source", list(LoSource))
def test_periodic_gait_is_a_fixed_point(source):
    p = LegAnglePlanner(B_TD, B_LO, PlannerParams(lo_source=source))
    p.start("left", B_TD)
    side = "left"
    for step in range(1, 9):
        other = "right" if side == "left" else "left"
        for e in transition(0.16 * step, side, B_LO, other, B_TD, step):
            p.on_event(e)
        side = other
    for s in ("left", "right"):
        assert p.target(s).beta == pytest.approx(B_TD, abs=1e-12)
        assert p.target(s).hip_angle == pytest.approx(leg_angle_to_hip_angle(B_TD, s, "td"))


def test_previous_stance_uses_the_new_touchdown_and_the_lift_off_just_measured():
    p = LegAnglePlanner(B_TD, B_LO, PlannerParams(gains=LegAngleGains(0.18, -0.02)))
    p.start("left", 1.10)
    new = None
    for e in transition(0.16, "left", 0.90, "right", 1.00, 1):
        new = p.on_event(e) or new
    # Leg A = left lifts off (beta^LO = 0.90); leg B = right touches down (beta^TD = 1.00);
    # the left leg's next touch-down uses (1.00, 0.90).
    assert new.side == "left"
    assert new.beta == pytest.approx(eq2(1.00, 0.90))
    assert new.step_index == 2


def test_same_leg_uses_its_own_stance():
    p = LegAnglePlanner(B_TD, B_LO, PlannerParams(gains=LegAngleGains(0.18, -0.02), lo_source=LoSource.SAME_LEG))
    p.start("left", 1.10)
    new = None
    for e in transition(0.16, "left", 0.90, "right", 1.00, 1):
        new = p.on_event(e) or new
    assert new.side == "left" and new.beta == pytest.approx(eq2(1.10, 0.90)) and new.step_index == 2


def test_targets_are_clipped_to_the_reachable_range():
    p = LegAnglePlanner(B_TD, B_LO, PlannerParams(gains=LegAngleGains(2.0, 0.0), beta_max=1.3))
    p.start("left", 1.0)
    for e in transition(0.16, "left", 1.0, "right", 1.45, 1):
        p.on_event(e)
    assert p.target("left").beta == 1.3


def test_planner_params_are_validated():
    with pytest.raises(ValueError, match="beta_min"):
        PlannerParams(beta_min=1.2, beta_max=1.0)
    with pytest.raises(ValueError):
        PlannerParams(lo_source="whatever")
    assert math.isfinite(PlannerParams().beta_max)

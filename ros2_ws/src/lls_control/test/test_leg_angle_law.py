"""Eqs. (2)-(4): checked against hand arithmetic and the law's fixed-point property."""
import math

import pytest
from hypothesis import given, strategies as st

from lls_control.conventions import (
    hip_angle_to_leg_angle,
    leg_angle_to_hip_angle,
    leg_direction_inertial,
    mirror_state,
)
from lls_control.leg_angle_law import LegAngleGains, c3_coefficient, next_touchdown_angle


def test_paper_defaults():
    g = LegAngleGains()
    assert (g.c1, g.c2) == (0.18, -0.02)


def test_c3_reduces_to_eq3_for_symmetric_gait():
    g = LegAngleGains(0.3, 0.1)
    assert c3_coefficient(g, 1.0, 1.0) == pytest.approx(1 - 0.3 - 0.1)


def test_c3_paper_value_fig8():
    # Fig. 8 caption: c3 = 0.84 with (c1, c2) = (0.18, -0.02) -> beta_lo/beta_td ~ 1 (two digits)
    c3 = c3_coefficient(LegAngleGains(), 1.04, 1.04 * 1.0)
    assert round(c3, 2) == 0.84


def test_hand_arithmetic():
    g = LegAngleGains(0.5, 0.25)
    # c3 = 1 - 0.5 - (0.9/1.2)*0.25 = 0.3125
    assert c3_coefficient(g, 1.2, 0.9) == pytest.approx(0.3125)
    assert next_touchdown_angle(1.0, 1.1, 1.2, 0.9, g) == pytest.approx(0.5 + 0.275 + 0.3125 * 1.2)


@given(
    c1=st.floats(-2, 2), c2=st.floats(-2, 2),
    td=st.floats(0.1, 1.5), lo=st.floats(0.1, 1.5),
)
def test_periodic_gait_is_fixed_point(c1, c2, td, lo):
    g = LegAngleGains(c1, c2)
    assert next_touchdown_angle(td, lo, td, lo, g) == pytest.approx(td, abs=1e-12, rel=1e-12)


@pytest.mark.parametrize("field,value", [("c1", float("nan")), ("c2", "x"), ("c1", float("inf"))])
def test_gains_validation_names_field(field, value):
    with pytest.raises(ValueError, match=field):
        LegAngleGains(**{field: value})


@pytest.mark.parametrize("bad", [0.0, -0.1, math.pi / 2, 2.0])
def test_desired_angle_outside_range(bad):
    with pytest.raises(ValueError, match="beta_des_td"):
        next_touchdown_angle(1.0, 1.0, bad, 1.0)
    with pytest.raises(ValueError, match="beta_des_lo"):
        c3_coefficient(LegAngleGains(), 1.0, bad)


def test_conventions_hip_angle_roundtrip_and_geometry():
    for side in ("left", "right"):
        for ev in ("td", "lo"):
            q = leg_angle_to_hip_angle(0.9, side, ev)
            assert hip_angle_to_leg_angle(q, side, ev) == pytest.approx(0.9)
    # left foot at touch-down: ahead (+y) and to the left (-x) of the hip
    d = leg_direction_inertial(1.0, "left", 0.0, "td")
    assert d[0] == pytest.approx(-math.sin(1.0)) and d[1] == pytest.approx(math.cos(1.0))
    # left foot at lift-off: behind and to the left
    d = leg_direction_inertial(1.0, "left", 0.0, "lo")
    assert d[0] == pytest.approx(-math.sin(1.0)) and d[1] == pytest.approx(-math.cos(1.0))
    # right leg is the mirror image x -> -x
    dr = leg_direction_inertial(1.0, "right", 0.0, "td")
    assert dr[0] == pytest.approx(math.sin(1.0))
    assert mirror_state(1.0, 0.1, 0.2, 0.3) == (1.0, -0.1, -0.2, -0.3)

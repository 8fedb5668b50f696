"""Crank control: eq. (1) in stance (constant omega from the touch-down angle), forward reset in swing."""
import math

import numpy as np
import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import CRANK_ANGLE_AT_TD
from lls_control.crank_controller import CrankController, CrankGains, next_touchdown_crank_angle
from lls_control.crank_trajectory import CrankProfile, rest_length

PROFILE = CrankProfile(l0=0.14, l_dev=0.015, omega=23.0, phase_td=0.0)
T = 0.16


def ev(kind, t, side="left"):
    return LegEvent(kind, side, t, 0.0, 0)


@pytest.mark.parametrize("profile_name", ["hermite", "ramp_hold"])
def test_stance_is_eq1_and_swing_resets_forwards_to_the_touchdown_angle(profile_name):
    c = CrankController("left", PROFILE, T, CrankGains(reset_profile=profile_name), in_stance=True,
                        crank_angle_now=CRANK_ANGLE_AT_TD)
    ts = np.linspace(0, T, 50)
    q = np.array([c.command(t).position for t in ts])
    # The slider of a crank at angle alpha sits at l0 + l_dev cos(alpha) (infinite rod):
    # that must be eq. (1) with the adopted phase.
    assert np.allclose(0.14 + 0.015 * np.cos(q), rest_length(ts, PROFILE), atol=1e-12)
    assert all(c.command(t).velocity == PROFILE.omega for t in ts)
    alpha_lo = c.reference(T)[0]
    c.on_event(ev(EventKind.LIFTOFF, T), alpha_lo)
    swing = np.array([c.reference(T + t)[0] for t in np.linspace(0, 0.95 * T, 200)])
    assert np.all(np.diff(swing) >= -1e-12)                          # never turns backwards
    target = swing[-1]
    assert math.isclose(math.remainder(target - CRANK_ANGLE_AT_TD, 2 * math.pi), 0.0, abs_tol=1e-9)
    assert target >= alpha_lo
    c.on_event(ev(EventKind.TOUCHDOWN, T + 0.16), 0.0)
    assert c.reference(T + 0.16)[0] == pytest.approx(target)         # stance starts at the reset angle


def test_next_touchdown_angle():
    assert next_touchdown_crank_angle(CRANK_ANGLE_AT_TD + 0.1, tolerance=0.0) == pytest.approx(CRANK_ANGLE_AT_TD + 2 * math.pi)
    assert next_touchdown_crank_angle(CRANK_ANGLE_AT_TD - 0.01, tolerance=0.05) == pytest.approx(CRANK_ANGLE_AT_TD)


def test_other_legs_events_are_ignored():
    c = CrankController("left", PROFILE, T, in_stance=True)
    c.on_event(ev(EventKind.LIFTOFF, 0.1, side="right"), 0.0)
    assert c.in_stance


@pytest.mark.parametrize("kwargs, name", [({"kp": 0.0}, "kp"), ({"kd": -1.0}, "kd"),
                                          ({"reset_fraction": 1.5}, "reset_fraction"),
                                          ({"reset_profile": "jump"}, "reset_profile"),
                                          ({"stance_time_weight": 0.0}, "stance_time_weight")])
def test_gains_are_validated(kwargs, name):
    with pytest.raises(ValueError, match=name):
        CrankGains(**kwargs)

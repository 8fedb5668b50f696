"""Eq. (1): rest length, its rate (checked by finite differences) and validation."""
import math

import numpy as np
import pytest

from lls_control.crank_trajectory import CrankProfile, crank_angle, rest_length, rest_length_rate


def test_literal_phase_touches_down_short():
    p = CrankProfile(l0=0.14, l_dev=0.015, omega=20.0, phase_td=math.pi / 2)
    assert rest_length(0.0, p) == pytest.approx(0.14 - 0.015)


def test_adopted_phase_touches_down_at_l0_and_brakes_first():
    p = CrankProfile(l0=0.14, l_dev=0.015, omega=20.0)
    assert rest_length(0.0, p) == pytest.approx(0.14)
    assert rest_length_rate(0.0, p) < 0  # leg shortens first: the actuator absorbs energy
    assert rest_length(math.pi / 2 / 20.0, p) == pytest.approx(0.14 - 0.015)
    assert rest_length_rate(math.pi / 20.0, p) > 0


def test_rate_is_derivative_and_vectorised():
    p = CrankProfile(l0=0.14, l_dev=0.015, omega=23.0, phase_td=0.3)
    t = np.linspace(0, 0.2, 41)
    h = 1e-6
    fd = (rest_length(t + h, p) - rest_length(t - h, p)) / (2 * h)
    assert np.allclose(rest_length_rate(t, p), fd, atol=1e-7)
    assert rest_length(t, p).shape == t.shape
    assert crank_angle(0.1, p) == pytest.approx(2.3 + 0.3)


@pytest.mark.parametrize(
    "kw,field",
    [
        (dict(l0=-0.1, l_dev=0.0, omega=1.0), "l0"),
        (dict(l0=0.1, l_dev=0.2, omega=1.0), "l_dev"),
        (dict(l0=0.1, l_dev=0.01, omega=-1.0), "omega"),
        (dict(l0=0.1, l_dev=0.01, omega=1.0, phase_td=float("nan")), "phase_td"),
    ],
)
def test_validation_names_field(kw, field):
    with pytest.raises(ValueError, match=field):
        CrankProfile(**kw)

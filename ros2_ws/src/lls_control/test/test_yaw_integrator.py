"""The board's heading from its gyro: the integral of the rate."""
import math

import pytest

from lls_control.yaw_integrator import YawIntegrator


def test_a_constant_rate_integrates_to_rate_times_time():
    yaw = YawIntegrator()
    for k in range(1001):
        value = yaw.update(k * 0.001, 0.5)
    assert value == pytest.approx(0.5, abs=1e-12)


def test_a_linear_rate_is_integrated_exactly_by_the_trapezoid():
    yaw = YawIntegrator(0.2)
    for k in range(101):
        t = 0.01 * k
        value = yaw.update(t, 3.0 * t)                # integral: 1.5 t^2
    assert value == pytest.approx(0.2 + 1.5, abs=1e-12)


def test_a_non_finite_sample_holds_the_last_rate():
    yaw = YawIntegrator()
    yaw.update(0.0, 1.0)
    yaw.update(0.5, math.nan)
    assert yaw.update(1.0, 1.0) == pytest.approx(1.0)

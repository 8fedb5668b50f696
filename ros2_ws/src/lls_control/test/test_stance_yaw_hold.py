"""The stance hip's yaw hold: the gait's stance yaw as a cubic, and a torque whose reaction turns the body back."""
import math

import numpy as np
import pytest

from lls_control.stance_yaw_hold import StanceYawHold, StanceYawReference, YawHoldGains, yaw_hold_torque

REF = StanceYawReference(theta_td=-0.056, theta_dot_td=-0.95, stance_time=0.196)


def test_the_reference_runs_from_the_touchdown_yaw_to_its_mirror_image():
    assert REF.at(0.0) == pytest.approx((REF.theta_td, REF.theta_dot_td), abs=1e-15)
    assert REF.at(REF.stance_time) == pytest.approx((-REF.theta_td, -REF.theta_dot_td), abs=1e-15)
    # held at the ends
    assert REF.at(-0.1) == REF.at(0.0) and REF.at(1.0) == REF.at(REF.stance_time)


def test_the_reference_rate_is_the_derivative_of_its_yaw():
    t = np.linspace(0.0, REF.stance_time, 2001)
    theta = np.array([REF.at(x)[0] for x in t])
    rate = np.array([REF.at(x)[1] for x in t])
    assert np.gradient(theta, t)[1:-1] == pytest.approx(rate[1:-1], abs=1e-4)


@pytest.mark.parametrize("side", ["left", "right"])
def test_on_the_reference_there_is_no_torque_and_off_it_the_reaction_restores(side):
    s = 1.0 if side == "left" else -1.0
    gains, course, t = YawHoldGains(kp=1.0, kd=0.4), 0.3, 0.07
    theta_ref, rate_ref = REF.at(t)
    yaw_on, rate_on = course + s * theta_ref, s * rate_ref          # the body on the mirrored reference
    assert yaw_hold_torque(side, gains, REF, t, yaw_on, rate_on, course) == pytest.approx(0.0, abs=1e-15)
    for error in (-0.05, 0.05):
        tau = yaw_hold_torque(side, gains, REF, t, yaw_on + error, rate_on, course)
        assert tau == pytest.approx(gains.kp * error)   # the body takes -tau: against its yaw error
        tau = yaw_hold_torque(side, gains, REF, t, yaw_on, rate_on + 10 * error, course)
        assert tau == pytest.approx(gains.kd * 10 * error)


def test_the_two_legs_hold_mirror_images():
    gains, t = YawHoldGains(kp=0.8, kd=0.3), 0.05
    left = yaw_hold_torque("left", gains, REF, t, 0.02, 0.4, 0.0)
    assert yaw_hold_torque("right", gains, REF, t, -0.02, -0.4, 0.0) == pytest.approx(-left)


def test_zero_gains_are_the_free_hip_and_bad_values_are_named():
    assert not YawHoldGains().enabled and YawHoldGains(kd=0.1).enabled
    assert yaw_hold_torque("left", YawHoldGains(), REF, 0.05, 1.0, 3.0, 0.0) == 0.0
    with pytest.raises(ValueError, match="YawHoldGains.kp"):
        YawHoldGains(kp=-1.0)
    with pytest.raises(ValueError, match="YawHoldGains.kd"):
        YawHoldGains(kd=math.nan)
    with pytest.raises(ValueError, match="stance_time"):
        StanceYawReference(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        StanceYawReference(math.inf, 0.0, 0.2)


def test_a_stance_hold_counts_time_from_its_touchdown():
    gains = YawHoldGains(kp=1.0, kd=0.4)
    hold = StanceYawHold("left", gains, REF, course=0.1, touchdown_time=2.0)
    assert hold.torque(2.05, 0.3, 0.5) == pytest.approx(yaw_hold_torque("left", gains, REF, 0.05, 0.3, 0.5, 0.1),
                                                        rel=1e-12)

"""The stance hip's yaw hold, the host's side: its gains and the gait's stance yaw as a cubic.

The torque the board computes from them is tested on the board's servo
(ros2_ws/src/lls_board/test/test_yaw_hold.py, which also checks it against
StanceYawReference.at).
"""
import math

import numpy as np
import pytest

from lls_control.stance_yaw_hold import StanceYawReference, YawHoldGains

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


def test_zero_gains_are_the_free_hip_and_bad_values_are_named():
    assert not YawHoldGains().enabled and YawHoldGains(kd=0.1).enabled and YawHoldGains(kp=0.1).enabled
    with pytest.raises(ValueError, match="YawHoldGains.kp"):
        YawHoldGains(kp=-1.0)
    with pytest.raises(ValueError, match="YawHoldGains.kd"):
        YawHoldGains(kd=math.nan)
    with pytest.raises(ValueError, match="stance_time"):
        StanceYawReference(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        StanceYawReference(math.inf, 0.0, 0.2)

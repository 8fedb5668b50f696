"""The crank's gains and reset timing.

The law itself is the board's: ros2_ws/src/lls_board/test/test_crank_servo.py.
"""
import pytest

from lls_control.crank_servo import CrankGains


@pytest.mark.parametrize("kwargs, name", [({"kp": 0.0}, "kp"), ({"kd": -1.0}, "kd"),
                                          ({"reset_fraction": 1.5}, "reset_fraction"),
                                          ({"reset_profile": "jump"}, "reset_profile"),
                                          ({"stance_time_weight": 0.0}, "stance_time_weight"),
                                          ({"min_reset_time": 0.0}, "min_reset_time")])
def test_gains_are_validated(kwargs, name):
    with pytest.raises(ValueError, match=name):
        CrankGains(**kwargs)

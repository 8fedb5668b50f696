"""The hip's gains and recirculation timing.

The law itself is the board's: ros2_ws/src/lls_board/test/test_hip_servo.py.
"""
import pytest

from lls_control.hip_servo import SwingGains


@pytest.mark.parametrize("kwargs, name", [({"kp": 0.0}, "kp"), ({"kd": -1.0}, "kd"),
                                          ({"recirculation_fraction": 0.0}, "recirculation_fraction"),
                                          ({"inertia_feedforward": float("nan")}, "inertia_feedforward"),
                                          ({"min_recirculation_time": 0.0}, "min_recirculation_time"),
                                          ({"stance_time_weight": 1.5}, "stance_time_weight")])
def test_gains_are_validated(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SwingGains(**kwargs)

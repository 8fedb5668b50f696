"""Hip control: free in stance, minimum-jerk PD recirculation to the planned angle in swing."""
import numpy as np
import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.swing_controller import SwingController, SwingGains, minimum_jerk

T = 0.16


def test_stance_hip_is_free():
    c = SwingController("left", 1.04, T, in_stance=True)
    cmd = c.command(0.05)
    assert (cmd.kp, cmd.kd, cmd.effort) == (0.0, 0.0, 0.0) and cmd.name == "left_hip"


def test_swing_reaches_the_target_at_rest_before_the_next_touchdown():
    g = SwingGains(recirculation_fraction=0.7)
    c = SwingController("right", -1.04, T, g, in_stance=True)
    c.on_event(LegEvent(EventKind.TOUCHDOWN, "right", 0.0, -1.04, 1))
    c.on_event(LegEvent(EventKind.LIFTOFF, "right", T, -2.14, 1))
    start = c.command(T)
    assert start.position == pytest.approx(-2.14) and start.velocity == pytest.approx(0.0)
    end = c.command(T + 0.7 * T)
    assert end.position == pytest.approx(-1.04) and end.velocity == pytest.approx(0.0, abs=1e-12)
    qs = [c.command(T + t).position for t in np.linspace(0, 0.7 * T, 100)]
    assert np.all(np.diff(qs) >= -1e-12)                     # monotone: no overshoot in the reference
    assert c.command(T + 0.1).kp == g.kp


def test_minimum_jerk_is_the_quintic_with_zero_end_velocity_and_acceleration():
    q0, q1, D = 0.3, 1.2, 0.2
    h = 1e-4
    for t in np.linspace(0.01, 0.19, 7):
        q, v, a = minimum_jerk(q0, q1, D, t)
        qp, vp, _ = minimum_jerk(q0, q1, D, t + h)
        qm, vm, _ = minimum_jerk(q0, q1, D, t - h)
        assert v == pytest.approx((qp - qm) / (2 * h), rel=1e-3)
        assert a == pytest.approx((vp - vm) / (2 * h), rel=1e-3, abs=1e-2)
    assert minimum_jerk(q0, q1, D, D / 2)[0] == pytest.approx((q0 + q1) / 2)
    assert minimum_jerk(q0, q1, D, D)[1:] == (0.0, 0.0)


def test_new_target_mid_swing_is_continuous():
    c = SwingController("left", 1.0, T, in_stance=False, hip_angle_now=2.1)
    before = c.reference(0.05)[0]
    c.set_target(1.1, 0.05)
    assert c.reference(0.05)[0] == pytest.approx(before)
    assert c.reference(1.0)[0] == pytest.approx(1.1)


@pytest.mark.parametrize("kwargs, name", [({"kp": 0.0}, "kp"), ({"kd": -1.0}, "kd"),
                                          ({"recirculation_fraction": 0.0}, "recirculation_fraction"),
                                          ({"inertia_feedforward": float("nan")}, "inertia_feedforward")])
def test_gains_are_validated(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SwingGains(**kwargs)

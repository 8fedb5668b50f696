"""The joint impedance law tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff."""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from lls_control.impedance import ImpedanceBatch, JointImpedance, impedance_torque

finite = st.floats(-100, 100, allow_nan=False)
gain = st.floats(0, 100, allow_nan=False)


def test_hand_computed_value():
    cmd = JointImpedance("left_hip", position=1.0, velocity=2.0, effort=0.5, kp=10.0, kd=0.2)
    # 10 (1 - 0.8) + 0.2 (2 - 3) + 0.5 = 2 - 0.2 + 0.5
    assert impedance_torque(cmd, 0.8, 3.0) == pytest.approx(2.3)


def test_free_joint_gives_zero_torque():
    assert impedance_torque(JointImpedance.free("right_crank"), 1.7, -4.0) == 0.0


@given(finite, finite, finite, gain, gain, finite, finite)
def test_law_is_linear_spring_damper_plus_feedforward(q_des, qd_des, ff, kp, kd, q, qd):
    cmd = JointImpedance("j", q_des, qd_des, ff, kp, kd)
    tau = impedance_torque(cmd, q, qd)
    # At the setpoint only the feed-forward is left; the stiffness is the slope in q.
    # (to the rounding of the affine form kp q_des - kp q, which cancels only to ~1e-16 of kp |q_des|)
    scale = 1.0 + abs(ff) + kp * abs(q_des) + kd * abs(qd_des)
    assert impedance_torque(cmd, q_des, qd_des) == pytest.approx(ff, abs=1e-12 * scale)
    assert impedance_torque(cmd, q + 1.0, qd) == pytest.approx(tau - kp, abs=1e-9 * (1 + abs(tau) + kp))
    assert impedance_torque(cmd, q, qd + 1.0) == pytest.approx(tau - kd, abs=1e-9 * (1 + abs(tau) + kd))


def test_batch_equals_per_joint_evaluation_and_keeps_unnamed_setpoints():
    names = ("left_hip", "left_crank", "right_hip", "right_crank")
    batch = ImpedanceBatch(names)
    cmds = [JointImpedance(n, 0.1 * i, -0.2 * i, 0.01 * i, 2.0 + i, 0.1 * i) for i, n in enumerate(names)]
    batch.update(cmds)
    batch.update([JointImpedance("left_hip", 0.5, 0.0, 0.0, 1.0, 0.0)])     # only one joint changes
    q, qd = np.array([0.3, -0.1, 0.2, 1.0]), np.array([1.0, 0.0, -1.0, 2.0])
    expected = [impedance_torque(c, q[i], qd[i]) for i, c in
                enumerate([JointImpedance("left_hip", 0.5, 0.0, 0.0, 1.0, 0.0)] + cmds[1:])]
    assert np.allclose(impedance_torque(batch, q, qd), expected)
    with pytest.raises(ValueError, match="unknown joint 'knee'"):
        batch.update([JointImpedance("knee")])


@pytest.mark.parametrize("field, value", [("kp", -1.0), ("kd", -0.1), ("position", math.nan), ("effort", math.inf)])
def test_invalid_setpoints_are_rejected_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        JointImpedance("left_hip", **{field: value})


def test_age_moves_the_desired_position_along_the_desired_velocity():
    cmd = JointImpedance("left_crank", position=0.4, velocity=20.0, effort=0.01, kp=0.5, kd=0.02)
    q, qd = 0.3, 18.0
    # Written out independently: kp (q_des + qd_des age - q) + kd (qd_des - qd) + tau_ff.
    expected = 0.5 * (0.4 + 20.0 * 0.003 - 0.3) + 0.02 * (20.0 - 18.0) + 0.01
    assert impedance_torque(cmd, q, qd, age=0.003) == pytest.approx(expected)
    assert impedance_torque(cmd, q, qd, age=0.0) == impedance_torque(cmd, q, qd)
    # The same as executing the fresh setpoint at the state shifted back by qd_des age.
    assert impedance_torque(cmd, q, qd, age=0.003) == pytest.approx(impedance_torque(cmd, q - 20.0 * 0.003, qd))


def test_the_flat_buffer_is_the_arrays_field_major():
    batch = ImpedanceBatch(("a", "b", "c"))
    batch.buffer[2 * 3 + 1] = 0.25            # field 2 (effort) of joint 1 ("b")
    batch.buffer[4 * 3 + 2] = 0.5             # field 4 (kd) of joint 2 ("c")
    assert batch.get("b") == JointImpedance("b", effort=0.25)
    assert batch.get("c") == JointImpedance("c", kd=0.5)
    batch.kp[0] = 3.0                         # and the other way round
    assert batch.buffer[3 * 3 + 0] == 3.0
    batch.clear()
    assert list(batch.buffer) == [0.0] * 15

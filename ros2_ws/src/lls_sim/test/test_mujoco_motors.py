"""Motor + gearhead + drive model against the DC-motor equations and the datasheet file."""
import math

import numpy as np
import pytest

from lls_sim.mujoco_model.mjcf_builder import rotor_split
from lls_description.motors import DCMotor, DriveLimits, GearedMotor, Gearhead, load_motors


@pytest.fixture(scope="module")
def motors():
    return load_motors()


def test_datasheet_file_is_self_consistent(motors):
    m = motors.crank.motor
    # Stall current = U / R and stall torque = k_t * I_stall (datasheet identities, +-3 %).
    assert m.stall_current == pytest.approx(m.nominal_voltage / m.terminal_resistance, rel=0.03)
    assert m.stall_torque == pytest.approx(m.torque_constant * m.stall_current, rel=0.03)
    # k_n [rpm/V] and k_t [N m/A] are one constant: k_t = 60 / (2 pi k_n).
    assert m.torque_constant == pytest.approx(60.0 / (2 * math.pi * m.speed_constant_rpm_per_v), rel=0.01)
    assert motors.crank.drive == DriveLimits(40.0, 12.0)


def test_torque_limits_at_stall_and_at_no_load(motors):
    gm = motors.crank
    m, n, eta = gm.motor, gm.ratio, gm.gearhead.efficiency
    lo, hi = gm.torque_limits(0.0)
    i_stall = min(12.0, 40.0 / m.terminal_resistance)       # 12 A: the drive limit binds
    assert hi == pytest.approx(n * eta * m.torque_constant * i_stall)
    assert lo == pytest.approx(-hi)
    w0 = 40.0 / m.torque_constant / n                        # joint speed where back-EMF = 40 V
    assert gm.torque_limits(w0)[1] == pytest.approx(0.0, abs=1e-9)
    assert gm.torque_limits(w0)[0] < 0.0                     # it can still brake


def test_torque_limit_falls_linearly_with_speed_once_voltage_limited(motors):
    gm = motors.crank
    m = gm.motor
    w = np.linspace(0.6, 0.95, 5) * 40.0 / m.torque_constant / gm.ratio
    _, hi = gm.torque_limits(w)
    expected = gm.ratio * gm.gearhead.efficiency * m.torque_constant * (40.0 - m.torque_constant * gm.ratio * w) / m.terminal_resistance
    assert np.allclose(hi, expected)


def test_saturate_clips_and_passes(motors):
    gm = motors.hip
    assert gm.saturate(0.01, 0.0) == pytest.approx(0.01)
    assert gm.saturate(100.0, 0.0) == pytest.approx(gm.torque_limits(0.0)[1])


def test_rotor_inertia_split_keeps_the_joint_inertia_and_the_stator_reaction(motors):
    """armature + extra = J N^2 (what the joint feels); extra = J N (what the stator feels)."""
    for gm in (motors.crank, motors.hip):
        arm, extra = rotor_split(gm)
        j = gm.motor.rotor_inertia + gm.gearhead.inertia
        assert arm + extra == pytest.approx(j * gm.ratio ** 2) == pytest.approx(gm.reflected_inertia)
        assert extra == pytest.approx(j * gm.ratio)


def test_bad_datasheet_value_is_rejected_by_name():
    good = load_motors().crank.motor
    with pytest.raises(ValueError, match="terminal_resistance"):
        DCMotor(**{**good.__dict__, "terminal_resistance": -1.0})
    g = load_motors().crank.gearhead
    with pytest.raises(ValueError, match="efficiency"):
        Gearhead(**{**g.__dict__, "efficiency": 1.5})


def test_continuous_region(motors):
    gm = motors.crank
    assert gm.continuous_torque() == pytest.approx(min(gm.motor.nominal_torque,
                                                       gm.gearhead.max_continuous_torque / (gm.ratio * gm.gearhead.efficiency)))
    assert gm.continuous_speed_rpm() == min(gm.gearhead.max_input_speed_rpm, gm.motor.max_speed_rpm)
    assert isinstance(gm, GearedMotor)

"""Hypothesis strategies for the board protocol's messages and the servo's plans (shared by the board tests
and benchmarks/fuzz_protocol_v2.py)."""
import math

from hypothesis import strategies as st

from lls_control.contact_events import DebounceParams
from lls_control.crank_servo import CrankGains
from lls_control.leg_plans import (FEEDFORWARD_MAX, GAIN_KD_MAX, GAIN_KP_MAX, HIP_TARGET_MAX, OMEGA_MAX,
                                   STEP_INDEX_MAX, STANCE_TIME_MAX, YAW_RATE_TD_MAX, YAW_TD_MAX,
                                   StancePlan, SwingPlan)
from lls_control.leg_servo import ServoConfig
from lls_control.hip_servo import SwingGains
from lls_board import protocol as p

f32 = st.floats(width=32, allow_nan=False, allow_infinity=False)
f64 = st.floats(allow_nan=False, allow_infinity=False)
u8 = st.integers(0, 0xFF)
u16 = st.integers(0, 0xFFFF)
u32 = st.integers(0, 0xFFFFFFFF)
i32 = st.integers(-2**31, 2**31 - 1)
sides = st.sampled_from(['left', 'right'])


def per_motor(strategy):
    return st.tuples(*([strategy] * p.NUM_MOTORS))


def open_closed(lo, hi):
    """Floats in (lo, hi]."""
    return st.floats(lo, hi, exclude_min=True)


motor_configs = st.builds(p.MotorConfig, u32, f32, f32, f32)
#: Servo configurations as CONFIG carries them (the plans bring the PD gains and fractions).
servo_configs = st.builds(
    lambda l0, frac, step, mr, cw, adapt_c, hermite, mrc, sw, adapt_s, debounce: ServoConfig(
        l0, l0 * frac, step,
        CrankGains(min_reset_time=mr, stance_time_weight=cw, adapt_stance_time=adapt_c,
                   reset_profile='hermite' if hermite else 'ramp_hold'),
        SwingGains(min_recirculation_time=mrc, stance_time_weight=sw, adapt_stance_time=adapt_s),
        DebounceParams(debounce)),
    st.floats(0.01, 1.0), st.floats(0.0, 0.99), st.floats(0.01, 2.0), st.floats(0.001, 1.0),
    open_closed(0.0, 1.0), st.booleans(), st.booleans(), st.floats(0.001, 1.0), open_closed(0.0, 1.0),
    st.booleans(), st.integers(1, 255))

#: Plans the board must accept (at its stance 0, holding nothing newer).
valid_stance_plans = st.builds(StancePlan, sides, st.integers(0, STEP_INDEX_MAX), open_closed(0.0, OMEGA_MAX),
                               st.floats(-math.pi, math.pi), open_closed(0.0, GAIN_KP_MAX),
                               st.floats(0.0, GAIN_KD_MAX), open_closed(0.0, 1.0),
                               st.floats(0.0, GAIN_KP_MAX), st.floats(0.0, GAIN_KD_MAX),
                               st.floats(-YAW_TD_MAX, YAW_TD_MAX), st.floats(-YAW_RATE_TD_MAX, YAW_RATE_TD_MAX),
                               open_closed(0.0, STANCE_TIME_MAX), st.floats(-1e3, 1e3))


@st.composite
def valid_swing_plans(draw):
    side = draw(sides)
    magnitude = draw(st.floats(0.0, HIP_TARGET_MAX, exclude_min=True, exclude_max=True))
    return SwingPlan(side, draw(st.integers(0, STEP_INDEX_MAX)), magnitude if side == 'left' else -magnitude,
                     draw(open_closed(0.0, GAIN_KP_MAX)), draw(st.floats(0.0, GAIN_KD_MAX)),
                     draw(st.floats(0.0, FEEDFORWARD_MAX)), draw(open_closed(0.0, 1.0)))


valid_plans = st.one_of(valid_stance_plans, valid_swing_plans())
#: Any plan a wire frame can carry (any float64, NaN included; either leg).
any_f64 = st.floats(allow_nan=True, allow_infinity=True)
wire_plans = st.one_of(st.builds(StancePlan, sides, u32, *[any_f64] * 11),
                       st.builds(SwingPlan, sides, u32, any_f64, any_f64, any_f64, any_f64, any_f64))

plan_messages = st.one_of(st.builds(p.StancePlanMsg, st.builds(StancePlan, sides, u32, *[f64] * 11)),
                          st.builds(p.SwingPlanMsg, st.builds(SwingPlan, sides, u32, f64, f64, f64, f64, f64)))

messages = st.one_of(
    st.builds(p.Hello, u32),
    st.builds(p.Heartbeat, u32),
    st.builds(p.Arm, st.sampled_from([0, 1])),
    st.builds(p.Config, u16, per_motor(motor_configs), servo_configs, u16),
    st.builds(p.Impedance, st.integers(0, p.ALL_MOTORS), u32, per_motor(f32), per_motor(f32),
              per_motor(f32), per_motor(f32), per_motor(f32)),
    st.builds(p.Current, st.integers(0, p.ALL_MOTORS), per_motor(f32)),
    plan_messages,
    st.builds(p.State, st.integers(0, 2**64 - 1), u16, u16, u16, u8, u8, u16, per_motor(i32),
              per_motor(f32), per_motor(f32), u32, u16, u16, u16, f32),
    st.builds(p.BoardInfo, u16, u8, u8, u16, u32),
    st.builds(p.ContactEvent, st.integers(0, 2**64 - 1), u8, u8, f64, f64, f64, u32),
    st.builds(p.PlanAck, u16, u8, u8, u32, u8),
)

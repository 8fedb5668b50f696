"""Hypothesis strategies for the board protocol's messages (shared by the board tests)."""
from hypothesis import strategies as st

from lls_sim.board import protocol as p

f32 = st.floats(width=32, allow_nan=False, allow_infinity=False)
u8 = st.integers(0, 0xFF)
u16 = st.integers(0, 0xFFFF)
u32 = st.integers(0, 0xFFFFFFFF)
i32 = st.integers(-2**31, 2**31 - 1)


def per_motor(strategy):
    return st.tuples(*([strategy] * p.NUM_MOTORS))


motor_configs = st.builds(p.MotorConfig, u32, f32, f32, f32)

messages = st.one_of(
    st.builds(p.Hello, u32),
    st.builds(p.Heartbeat, u32),
    st.builds(p.Arm, st.sampled_from([0, 1])),
    st.builds(p.Config, u16, per_motor(motor_configs)),
    st.builds(p.Impedance, st.integers(0, p.ALL_MOTORS), u32, per_motor(f32), per_motor(f32),
              per_motor(f32), per_motor(f32), per_motor(f32)),
    st.builds(p.Current, st.integers(0, p.ALL_MOTORS), per_motor(f32)),
    st.builds(p.State, st.integers(0, 2**64 - 1), u16, u16, u16, u8, u8, u16, per_motor(i32),
              per_motor(f32), per_motor(f32)),
    st.builds(p.BoardInfo, u16, u8, u8, u16, u32),
)

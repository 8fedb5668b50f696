"""The board emulator's periods, driven directly (no host): physics on, and the motors unplugged."""
import pytest

from lls_sim.board.emulator import BoardEmulator, EmulatorConfig
from lls_sim.board.protocol import State


def states_of_ticks(physics: bool, ticks: int = 20):
    """(STATE messages of ``ticks`` periods, robot time advanced [s]) of a free-running emulator."""
    emulator = BoardEmulator(EmulatorConfig(physics=physics, hold_until_armed=False), log=lambda _text: None)
    sent = []
    emulator.send = sent.append                    # what the board puts on the wire, before framing
    emulator.port.open()
    try:
        t0 = emulator.sim.time
        for k in range(ticks):
            emulator.tick(k * emulator.config.control_dt)
        return [m for m in sent if isinstance(m, State)], emulator.sim.time - t0
    finally:
        emulator.port.close()


def test_with_physics_the_robot_moves_and_the_encoders_follow():
    states, advanced = states_of_ticks(physics=True)
    assert len(states) == 4                         # a STATE every 5 periods (the v2 default decimation)
    assert advanced == pytest.approx(0.020, abs=1e-9)
    assert len({m.counts for m in states}) > 1      # the cranks turn at ~23 rad/s on the gait


def test_motors_unplugged_freezes_the_sensors_and_never_steps_the_physics():
    states, advanced = states_of_ticks(physics=False)
    assert advanced == 0.0
    assert len({m.counts for m in states}) == 1
    assert [m.board_time_us for m in states] == [0, 5000, 10000, 15000]   # still a STATE every 5 periods

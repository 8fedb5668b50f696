"""The board emulator's periods, driven directly (no host): physics on, and the motors unplugged;
the version fault's frame rewriting."""
import pytest

from lls_board import protocol as p
from lls_sim.board.emulator import BoardEmulator, EmulatorConfig, VersionSwap, board_frames
from lls_board.framing import FrameDecoder, encode_frame
from lls_board.protocol import State


def states_of_ticks(physics: bool, ticks: int = 20):
    """(STATE messages of ``ticks`` periods, robot time advanced [s]) of a free-running emulator."""
    emulator = BoardEmulator(EmulatorConfig(physics=physics, hold_until_armed=False), log=lambda _text: None)
    sent = []
    emulator.send = sent.append                    # the board's TX bytes, before the wire
    emulator.port.open()
    try:
        t0 = emulator.sim.time
        for k in range(ticks):
            emulator.tick(k * emulator.config.control_dt)
        messages = [pk.message for pk in FrameDecoder().feed(b''.join(sent))]
        assert isinstance(messages[0], p.BoardInfo)  # announced at boot
        return [m for m in messages if isinstance(m, State)], emulator.sim.time - t0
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


def test_the_boards_tx_bytes_split_into_its_frames():
    frames = [encode_frame(p.Heartbeat(k), k) for k in range(1, 4)]
    assert board_frames(b''.join(frames)) == frames and board_frames(b'') == []


def test_a_board_of_another_version_swaps_the_version_byte_of_intact_frames_both_ways():
    swap = VersionSwap(1)
    out = swap.from_board(encode_frame(p.Heartbeat(5), 9))
    assert out == encode_frame(p.Heartbeat(5), 9, version=1)             # the board's frames in version 1
    # The host's: version 1 reaches the board as its own, version 4 as a foreign one, a third unchanged.
    v1, v4, v3 = (encode_frame(p.Hello(1), 2, version=v) for v in (1, p.PROTOCOL_VERSION, 3))
    assert swap.to_board(v1 + v4 + v3) == encode_frame(p.Hello(1), 2) + encode_frame(p.Hello(1), 2, version=1) + v3
    damaged = bytearray(v1)
    damaged[5] ^= 0x40
    assert swap.to_board(bytes(damaged)) == bytes(damaged)               # a damaged frame passes as it is


def test_the_version_swap_holds_only_an_unfinished_frame_and_passes_an_over_long_run():
    swap = VersionSwap(1)
    frame = encode_frame(p.Hello(1), 2, version=1)
    assert swap.to_board(frame[:7]) == frame[:1]                          # the delimiter before it goes on
    assert swap.to_board(frame[7:]) == encode_frame(p.Hello(1), 2)[1:]    # the rest once it is whole
    run = bytes(range(1, 200))
    assert swap.to_board(run[:100]) == b''
    assert swap.to_board(run[100:]) == run                                # past MAX_ENCODED: as it came
    assert swap.to_board(b'\x05\x00' + frame) == b'\x05\x00' + encode_frame(p.Hello(1), 2)

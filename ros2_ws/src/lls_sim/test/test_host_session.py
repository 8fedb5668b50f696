"""The host's protocol session against the board's C firmware, byte for byte, on a simulated clock (no port, no thread).

Each test wires a HostSession to the board (lls_board.board.BoardFirmware:
firmware/src/board.c) through bytes: what the host writes goes into the
board's frame decoder, what the board queues is what the host reads. It
steps the board's 1 ms periods and the host's ticks on one fake clock, and
damages or drops bytes where a test says so. Nothing here depends on
wall-clock time.
"""
import math
import struct

import numpy as np
import pytest

from lls_control.contact_events import EventKind
from lls_control.conventions import CRANK_ANGLE_AT_TD
from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan
from lls_control.leg_servo import ServoConfig, initial_plans
from lls_board.board import BoardFirmware
from lls_board.leg_servo import stance_plan_of, swing_plan_of
from lls_board import protocol as p
from lls_sim.bridge.board_clock import BoardClock, BoardClockParams
from lls_sim.board.emulator import VersionSwap
from lls_sim.bridge.host_session import HostSession, SessionParams, board_config

SERVO = ServoConfig(step_period=0.16)
HIP_TD = {'left': 1.04, 'right': -1.04}
DT = 0.001


def f32(x):
    return struct.unpack('<f', struct.pack('<f', x))[0]


def held_plan(board, kind, side):
    """The plan a leg of the board holds, as the host's plan (None if none)."""
    held = board.held_plan(kind, side)
    if held is None:
        return None
    return stance_plan_of(held) if kind == 'stance' else swing_plan_of(held)


def has_all_plans(board):
    return all(board.held_plan(k, s) is not None for k in ('stance', 'swing') for s in ('left', 'right'))


def configured_as(board, config):
    """The board's CONFIG in force is ``config`` (its float32 fields as the wire carries them)."""
    c = board.config()
    return c is not None and (c.watchdog_ms, c.state_decimation, c.servo.step_period) == (
        config.watchdog_ms, config.state_decimation, config.servo.step_period) and all(
        (mc.counts_per_rev, mc.gear_ratio, mc.current_limit, mc.torque_gain)
        == (m.counts_per_rev, f32(m.gear_ratio), f32(m.current_limit), f32(m.torque_gain))
        for mc, m in zip(c.motors, config.motors))


class Rig:
    """Host session <-> bytes <-> the board, one fake clock [s]."""

    def __init__(self, session_params=SessionParams(), board_version=p.PROTOCOL_VERSION, damage=None):
        # The board's bytes reach the host one period later: a link of DT latency, which the session's
        # board clock is told (as the serial backend tells it the wire time), so that the host time of a
        # board instant is that instant (the rig's two clocks are one).
        self.session = HostSession('/dev/fake', board_config(SERVO, session_params), session_params,
                                   BoardClock(BoardClockParams(link_latency=DT)))
        self.board = BoardFirmware()                 # booted at 0: its BOARD_INFO queued
        # A board of another version: the emulator's, the C board behind a swap of the version byte.
        self.version = VersionSwap(board_version) if board_version != p.PROTOCOL_VERSION else None
        self.t = 0.0
        self.damage = damage or (lambda data, direction: data)
        rad = np.array([m.rad_per_count for m in self.session.config.motors])
        self.q = np.array([1.04, CRANK_ANGLE_AT_TD, -2.1, CRANK_ANGLE_AT_TD])
        self.counts = np.rint(self.q / rad).astype(int).tolist()
        self.contacts = (True, False)
        self.session.start(self.t)

    def period(self):
        """One board period, then the host reads and ticks."""
        data = self.damage(self.session.take_output(), 'to_board')
        if self.version is not None:
            data = self.version.to_board(data)
        self.board.receive_bytes(data, self.t)
        self.board.control(self.t, self.counts, self.contacts)
        sent = self.board.tx_take()
        if self.version is not None:
            sent = self.version.from_board(sent)
        data = self.damage(sent, 'to_host')
        self.t = round(self.t + DT, 9)
        self.session.listened(self.t)
        self.session.receive(data, self.t)
        self.session.tick(self.t)

    def run(self, seconds, heartbeat=True, until=None):
        for k in range(int(round(seconds / DT))):
            if heartbeat and k % 20 == 0:
                self.session.heartbeat(self.t)
            self.period()
            if until is not None and until():
                return True
        return False

    def load_initial(self):
        for stance, swing in initial_plans('left', 23.0, 0.0, HIP_TD, SERVO).values():
            self.session.load_plan(stance, self.t)
            self.session.load_plan(swing, self.t)

    def arm(self):
        self.session.request_arm(self.t)
        # Past the session's own arm timeout: the arm ends armed or refused, never undecided.
        self.run(self.session.params.arm_timeout + 0.1, until=lambda: self.session.arm_result is not None)
        return self.session.arm_result


def armed_rig(**kw):
    rig = Rig(**kw)
    rig.run(0.02)
    rig.load_initial()
    assert rig.arm() == ''
    return rig


def test_handshake_configures_the_board_and_samples_arrive_decimated_with_joint_angles():
    rig = Rig()
    rig.run(0.1)
    assert rig.session.handshake_done and not rig.session.failure
    assert configured_as(rig.board, rig.session.config) and rig.board.decimation == 5
    update = rig.session.poll()
    assert 15 <= len(update.samples) <= 21                     # 100 periods, one STATE per 5
    s = update.samples[-1]
    assert s.position == pytest.approx(rig.counts * rig.session.rad_per_count)
    assert s.contacts == {'left': True, 'right': False}
    assert rig.session.poll().samples == ()                   # taken once


def test_arm_without_plans_is_refused_naming_no_plan_and_arms_once_the_plans_are_held():
    rig = Rig()
    rig.run(0.02)
    result = rig.arm()
    assert 'NO_PLAN' in result and 'no stance or no swing plan' in result and '\n' not in result
    assert not rig.board.armed
    rig.load_initial()
    assert rig.arm() == ''
    assert rig.board.armed and rig.session.armed


def test_a_refused_plan_comes_back_with_the_boards_reason_and_the_leg_keeps_its_plan():
    rig = armed_rig()
    held = held_plan(rig.board, 'stance', 'right')
    bad = StancePlan('right', 5, math.nan)
    rig.session.load_plan(bad, rig.t)
    rig.run(0.01)
    update = rig.session.poll()
    assert [(r.plan, r.reason) for r in update.refusals] == [(bad, PlanReject.NOT_FINITE)]
    assert held_plan(rig.board, 'stance', 'right') == held
    assert rig.session.health(rig.t)['plan_not_finite'] == '1'


def test_contact_events_arrive_once_on_the_board_clock_though_the_board_repeats_them():
    rig = armed_rig()
    rig.session.poll()
    t_close = rig.t
    rig.contacts = (True, True)                               # the right foot lands
    rig.run(0.05)
    events = rig.session.poll().events
    assert [(e.kind, e.side, e.step_index) for e in events] == [(EventKind.TOUCHDOWN, 'right', 1)]
    board_clock_of_close = t_close                            # the board period that first saw it
    assert events[0].time == pytest.approx(board_clock_of_close, abs=1e-9)
    assert rig.session.event_repeats_dropped == 2


def test_events_survive_lost_frames_through_the_repeats():
    """Every board -> host frame whose bytes include the first copy of an event is destroyed."""
    state = {'killed': 0}

    def damage(data, direction):
        if direction == 'to_host' and data and state['killed'] == 0 and b'\x83' in data:
            state['killed'] += 1
            return bytes(len(data))                            # zeros: delimiters only, nothing decodes
        return data
    rig = armed_rig(damage=damage)
    rig.session.poll()
    rig.contacts = (True, True)
    rig.run(0.05)
    assert state['killed'] == 1
    assert [(e.kind, e.side) for e in rig.session.poll().events] == [(EventKind.TOUCHDOWN, 'right')]


def test_without_heartbeats_the_board_disarms_on_its_watchdog_and_the_host_names_it():
    rig = armed_rig()
    rig.run(0.5)                                              # heartbeats every 20 ms: armed
    assert rig.board.armed and not rig.session.fault
    rig.run(0.15, heartbeat=False)                            # less than the 0.2 s watchdog
    assert rig.board.armed
    rig.run(0.1, heartbeat=False)
    assert not rig.board.armed and rig.board.faults & p.Fault.WATCHDOG
    assert rig.session.fault.startswith('the board disarmed itself (faults: WATCHDOG')
    assert not rig.session.driving(rig.t)


def test_corrupt_frames_both_ways_are_counted_and_dropped_and_the_session_carries_on():
    rng = np.random.default_rng(3)

    def damage(data, direction):
        if not data:
            return data
        arr = np.frombuffer(data, np.uint8).copy()
        hit = rng.random(len(arr)) < 0.01
        arr[hit] ^= rng.integers(1, 256, int(hit.sum()), dtype=np.uint8)
        return arr.tobytes()
    rig = armed_rig(damage=damage)
    rig.run(2.0)
    h = rig.session.health(rig.t)
    assert int(h['bad_frames']) > 0 and rig.board.counters().rx_bad_frames > 0
    assert rig.board.armed and rig.session.driving(rig.t)
    # 1 % of the bytes damaged loses about half the 85-byte STATE frames: the rest still come.
    assert int(h['frames_rx']) > 100 and int(h['frames_dropped']) > 0


def test_a_lost_plan_frame_is_re_sent_until_the_board_acknowledges_it():
    state = {'drop': True}

    def damage(data, direction):
        if direction == 'to_board' and state['drop'] and bytes([p.PROTOCOL_VERSION, 0x08]) in _bodies(data):
            state['drop'] = False
            return b''
        return data
    rig = armed_rig(damage=damage)
    plan = SwingPlan('left', 3, 0.95)
    rig.session.load_plan(plan, rig.t)
    rig.run(0.2)
    assert not state['drop']                                  # the first frame was lost
    assert held_plan(rig.board, 'swing', 'left') == plan
    assert rig.session.health(rig.t)['plans_unacked'] == '0'
    assert int(rig.session.health(rig.t)['plans_resent']) >= 1


def _bodies(data):
    """The header bytes (version, type) of each frame in ``data`` (COBS-decoded)."""
    from cobs import cobs
    out = b''
    for chunk in data.split(b'\x00'):
        if chunk:
            try:
                out += cobs.decode(chunk)[:2] + b'|'
            except cobs.DecodeError:
                pass
    return out


def test_a_board_of_version_1_gets_one_line_naming_both_versions():
    rig = Rig(board_version=1)
    rig.run(1.2)
    assert rig.session.failure == 'the board on /dev/fake speaks protocol version 1, expected 4'
    assert rig.board.counters().rx_bad_cause[3] > 0            # and the board refuses the host's frames (version)


def test_a_host_of_version_1_gets_one_line_naming_both_versions():
    rig = Rig(session_params=SessionParams(version=1))
    rig.run(1.2)
    assert rig.session.failure == 'the board on /dev/fake speaks protocol version 4, expected 1'
    assert rig.board.config() is None and rig.board.counters().rx_bad_cause[3] > 0


def test_a_board_reset_while_armed_is_a_fault_and_the_plans_go_again():
    rig = armed_rig()
    rig.run(0.05)
    rig.board.boot(rig.t)                                     # the board reboots and announces it
    rig.run(0.3)
    assert rig.session.fault.startswith('the board reset')
    assert configured_as(rig.board, rig.session.config)       # CONFIG sent again
    assert has_all_plans(rig.board)                           # and every plan, re-sent
    assert not rig.board.armed                                # re-armed only on request
    rig.session.disarm()
    assert rig.arm() == '' and rig.board.armed


def test_a_lost_port_while_armed_is_a_fault_and_the_link_is_disconnected():
    rig = armed_rig()
    rig.session.on_port_lost(rig.t)
    assert 'vanished' in rig.session.fault and '\n' not in rig.session.fault
    assert rig.session.health(rig.t)['link'] == 'disconnected'
    assert not rig.session.driving(rig.t)


def test_a_lost_port_is_link_down_at_once_though_the_reader_stopped_listening_before_it():
    """The reader stops looking when the port is gone: that is no stall, the link is down."""
    rig = armed_rig()
    assert rig.session.link_up(rig.t)
    rig.session.on_port_lost(rig.t)
    later = rig.t + 2 * SessionParams().listen_grace      # the reader has not listened since
    assert not rig.session.link_up(later)


def test_a_reader_that_has_not_looked_since_the_first_state_reports_the_link_as_it_saw_it():
    """The serial backend's constructor returns at the first STATE; on a loaded machine the reader
    may not look again before the caller asks. The link is up as the reader last saw it."""
    rig = Rig()
    rig.run(0.02)                                          # handshake, the first STATEs
    assert rig.session.latest_state is not None
    stalled = rig.t + 5 * SessionParams().listen_grace     # never asked before, the reader stalled since
    assert rig.session.link_up(stalled)


def test_a_reader_that_stopped_looking_keeps_the_link_it_saw_and_a_listening_one_sees_silence():
    rig = Rig()
    rig.run(0.02)
    silence = SessionParams().link.silence_timeout
    late = rig.t + 2 * silence
    assert rig.session.link_up(late)                       # frames may wait unread: not silence
    rig.session.listened(late)                             # it looked, and nothing had come
    assert not rig.session.link_up(late)

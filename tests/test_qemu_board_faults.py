"""The board's binary under QEMU against a faulty host: corrupted bytes, a silent host, bad plans, a v1 host.

Each test starts the processor-in-the-loop board (lls_sim.board.pil: the firmware's PIL build
``lls_mps2_an500_pil.elf`` under ``qemu-system-arm -machine mps2-an500``, its ticks and sensors from
:class:`PilHarness`) with the plant frozen (``physics=False``: the sensors held at the gait's start
pose, the board clock running from the start, at half the wall clock's pace) and talks to its UART0
pty as a host does: a :class:`HostSession` (the bridge's handshake, CONFIG, plans, ARM, heartbeats)
plus a tap decoding every board frame, and raw frames where a test damages them.

* 1 % of the host's bytes corrupted (a fixed-seed RNG, XOR with a nonzero byte) over a stream of
  heartbeats and re-sent plans: the board counts exactly the bad frames the host's own decoder finds
  in the same bytes, acts on the intact ones (a PLAN_ACK for each intact plan, the heartbeats keep it
  armed through about four watchdog times) and keeps running;
* a host that stops its heartbeats: the board disarms with WATCHDOG one period after the configured
  watchdog time (its own clock, the STATEs' board_time_us), currents zero from then on;
* a bad plan (omega NaN, a hip target on the wrong side), disarmed and armed: PLAN_ACK NOT_FINITE /
  ANGLE_RANGE, and the leg keeps its plan (the held plan re-sent is REPEATED, nothing loaded);
* a host of protocol version 1: one line, 'the board on PORT speaks protocol version 4, expected 1';
  the board counts each of its frames as bad (the version byte) and acts on none.

No assertion is on wall-clock time: durations are the board's; wall time only paces the host and
bounds a wait. QEMU or the firmware missing is a failure naming the fix, not a skip (as tests/test_pil.py).
"""
import dataclasses
import math
import os
import select
import shutil
import threading
import time

import numpy as np
import pytest

from lls_control.gait_controller import GaitController
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitTable
from lls_control.leg_plans import PlanReject
from lls_control.leg_servo import ServoConfig
from lls_board.framing import FrameDecoder, encode_frame
from lls_sim.bridge.host_session import HostSession, SessionParams, board_config
from lls_sim.board.pil import PilConfig, PilHarness, default_elf
from lls_board.protocol import (BoardInfo, Fault, Heartbeat, PlanAck, PlanResult, State, Status,
                                    SEQ_MODULO, plan_message, seq_delta)
from lls_sim.board.pty_port import open_host_end, read_available

#: Board seconds per wall second: the margin a host on a shared 2-core machine needs (the board's
#: watchdog counts board time; a host stalled in wall time looks half as long to it).
TIME_SCALE = 0.5
PERIOD = 0.001                      # the board's control period [s]
SERVO = ServoConfig(step_period=0.16)
#: The bridge's host, with room for a loaded machine in its wall-clock timeouts (never asserted), and
#: no re-send of a plan whose PLAN_ACK is only slow (the tests count the board's answers exactly).
PARAMS = SessionParams(handshake_timeout=5.0, arm_timeout=3.0, plan_resend_period=30.0)
HEARTBEAT_PERIOD = 0.01             # [s of wall time]: every 5 board periods
WAIT = 20.0                         # [s of wall time]: a wait that passes this failed (liveness only)
#: The gait's step-0 plans (crank_controller's and swing_controller's first ones at 1 m/s).
PLANS = GaitController(GaitPlanner(GaitTable.default().lookup(1.0))).initial_plans()


@pytest.fixture(scope='module', autouse=True)
def qemu_and_firmware():
    if shutil.which('qemu-system-arm') is None:
        pytest.fail('qemu-system-arm not found: apt-get install -y qemu-system-arm '
                    '(docs/firmware.md), then scripts/build_firmware.sh', pytrace=False)
    if not default_elf().exists():
        pytest.fail(f'{default_elf()} not found: run scripts/build_firmware.sh (needs gcc-arm-none-eabi)',
                    pytrace=False)


# ---------------------------------------------------------------- the board
@pytest.fixture
def board(tmp_path):
    """The PIL board, plant frozen, served by its harness on a thread; QEMU stopped by its PID at the end."""
    lines = []
    serving = threading.Event()
    failed = []

    def log(text):
        lines.append(text)
        if 'serving on' in text:
            serving.set()

    config = PilConfig(link=str(tmp_path / 'board'), physics=False, hold_until_armed=False,
                       time_scale=TIME_SCALE, reply_timeout=5.0)
    harness = PilHarness(config, log=log)
    harness.lines, harness.failed = lines, failed      # for the tests' messages

    def serve():
        try:
            harness.run()
        except BaseException as err:      # noqa: BLE001 (reported by the test)
            failed.append(err)
            serving.set()

    thread = threading.Thread(target=serve, name='pil-harness', daemon=True)
    thread.start()
    serving.wait(60)
    try:
        assert serving.is_set() and not failed, f'the PIL board did not start: {failed} {lines[-5:]}'
        yield harness
    finally:
        harness.stop()
        thread.join(timeout=30)
        pid = harness.board.pid
        harness.board.stop()              # by its PID (SIGTERM, then SIGKILL); a no-op if the harness did
        assert pid is None or harness.board.proc.poll() is not None, f'QEMU (pid {pid}) still running'
    assert not failed, f'the PIL harness stopped: {failed[0]} ({lines[-3:]})'


def write_all(fd, data: bytes) -> None:
    while data:
        try:
            data = data[os.write(fd, data):]
        except BlockingIOError:
            select.select([], [fd], [], 0.05)


# ---------------------------------------------------------------- the host
class Host:
    """The test's host on the board's UART0: a HostSession, and a tap decoding every board frame."""

    def __init__(self, harness, params=PARAMS):
        self.harness = harness
        self.port = harness.board.host_port
        self.fd = open_host_end(self.port)
        read_available(self.fd)                         # the boot's BOARD_INFO and STATEs: before this host
        self.session = HostSession(self.port, board_config(SERVO, params), params)
        self.tap = FrameDecoder()
        self.states, self.acks, self.infos = [], [], []
        self.written = bytearray()                # every byte this host sent
        self.heartbeating = False
        self._next_heartbeat = 0.0

    def close(self):
        os.close(self.fd)

    @property
    def state(self):
        return self.states[-1] if self.states else None

    @property
    def board_time(self) -> float:
        """The board's clock [s] (the latest STATE's)."""
        return self.state.board_time_us * 1e-6

    def write(self, data: bytes) -> None:
        self.written += data
        write_all(self.fd, data)

    def pump(self, tick=True) -> None:
        """Read what the board sent; then (``tick``) let the session act: heartbeats, re-sends; write its output."""
        now = time.monotonic()
        data = read_available(self.fd)
        if data:
            self.session.receive(data, now)
            for packet in self.tap.feed(data):
                msg = packet.message
                {State: self.states, PlanAck: self.acks, BoardInfo: self.infos}.get(type(msg), []).append(msg)
        self.session.listened(now)
        if tick:
            if self.heartbeating and now >= self._next_heartbeat:
                self.session.heartbeat(now)
                self._next_heartbeat = now + HEARTBEAT_PERIOD
            self.session.tick(now)
        out = self.session.take_output()
        if out:
            assert tick, 'the session wrote while the test keeps the host silent'
            self.write(out)

    def until(self, predicate, what, tick=True):
        """Pump until ``predicate()``; a wall-clock bound only catches a board that never gets there."""
        deadline = time.monotonic() + WAIT
        while not predicate():
            if self.harness.failed:
                pytest.fail(f'the PIL harness stopped ({what}): {self.harness.failed[0]}')
            if time.monotonic() > deadline:
                pytest.fail(f'{what}: not within {WAIT:g} s of wall time; last STATE {self.state}; '
                            f'harness {self.harness.lines[-3:]}')
            self.pump(tick)
            time.sleep(0.001)

    def run_board(self, seconds, tick=True):
        """Pump for ``seconds`` of board time."""
        self.until(lambda: self.state is not None, 'a STATE', tick)
        end = self.board_time + seconds
        self.until(lambda: self.board_time >= end - 1e-9, f'board time {end:.3f} s', tick)

    def consumed(self, seq) -> State:
        """The first STATE after the board took host frame ``seq`` (its last valid one is ``seq`` or later)."""
        def taken(s):
            return seq_delta(s.last_rx_seq, seq) < SEQ_MODULO // 2
        self.until(lambda: any(taken(s) for s in self.states), f'the board taking frame {seq}')
        return next(s for s in self.states if taken(s))

    def ack(self, seq) -> PlanAck:
        self.until(lambda: any(a.seq == seq for a in self.acks), f'a PLAN_ACK for frame {seq}')
        return next(a for a in self.acks if a.seq == seq)

    # the bridge's steps
    def connect(self):
        """HELLO -> BOARD_INFO -> CONFIG; until a STATE shows CONFIGURED."""
        self.session.start(time.monotonic())
        self.until(lambda: self.session.handshake_done and self.state is not None
                   and self.state.status & Status.CONFIGURED, 'the handshake and CONFIG')
        assert not self.session.failure

    def load_plans(self):
        for stance, swing in PLANS.values():
            self.session.load_plan(stance, time.monotonic())
            self.session.load_plan(swing, time.monotonic())
        self.until(lambda: all(s.acked for s in self.session.plans.values()), 'the four plans acknowledged')
        assert self.session.plan_results == {'loaded': 4}, self.session.plan_results
        assert self.consumed(self.session.seq).plans_loaded == 4

    def arm(self):
        self.heartbeating = True
        self.session.request_arm(time.monotonic())
        self.until(lambda: self.session.arm_result is not None, 'the ARM verdict')
        assert self.session.arm_result == '', self.session.arm_result
        assert self.state.armed

    def send_plan(self, plan) -> PlanAck:
        """``plan`` through the session (as the bridge's load_plan); the board's PLAN_ACK of that frame."""
        self.session.load_plan(plan, time.monotonic())
        seq = self.session.seq                    # load_plan sent it at once: the session's last frame
        self.pump()
        return self.ack(seq)


@pytest.fixture
def make_host(board):
    """``make_host(params)``: a Host on the board's UART0 (its pty closed at the end)."""
    made = []

    def make(params=PARAMS):
        made.append(Host(board, params))
        return made[-1]
    yield make
    for h in made:
        h.close()


# ---------------------------------------------------------------- 1. corrupted bytes
#: A seed whose stream has both exceptions to 'one damaged frame, one bad frame' (see the test).
CORRUPT_SEED = 357
CORRUPT_RATE = 0.01
STREAM_FRAMES = 480          # 3 heartbeats and 1 re-sent plan in every 4
STREAM_BASE = 30000          # their sequence numbers: apart from the session's
FRAMES_PER_WRITE = 6         # written every 5 ms of board time: the stream spans 0.4 s of it
WRITE_PERIOD = 0.005         # [s of board time]


def corrupted_stream(held):
    """(frames: [(seq, is_plan, start, end)], clean bytes, damaged bytes, XOR mask)."""
    frames, parts, at = [], [], 0
    for i in range(STREAM_FRAMES):
        seq = STREAM_BASE + i
        if i % 4 == 3:
            wire = encode_frame(plan_message(held[(i // 4) % len(held)]), seq)
        else:
            wire = encode_frame(Heartbeat(i), seq)
        frames.append((seq, i % 4 == 3, at, at + len(wire)))
        parts.append(wire)
        at += len(wire)
    clean = np.frombuffer(b''.join(parts), np.uint8)
    rng = np.random.default_rng(CORRUPT_SEED)
    mask = np.zeros(len(clean), np.uint8)
    hit = rng.random(len(clean)) < CORRUPT_RATE
    mask[hit] = rng.integers(1, 256, int(hit.sum()), dtype=np.uint8)
    return frames, clean.tobytes(), (clean ^ mask).tobytes(), mask


def test_corrupted_bytes_are_dropped_and_counted_exactly_and_the_intact_frames_keep_the_board_armed(make_host):
    watchdog = 0.1                                          # CONFIG's: the stream spans four of it
    host = make_host(dataclasses.replace(PARAMS, watchdog=watchdog))
    host.connect()
    host.load_plans()
    host.arm()
    held = [plan for pair in PLANS.values() for plan in pair]
    frames, clean, damaged, mask = corrupted_stream(held)
    tail_seq = STREAM_BASE + STREAM_FRAMES
    tail = encode_frame(Heartbeat(0), tail_seq)        # clean: its leading 0x00 ends any damaged tail

    # What the host's own decoder (the board's is its port, framing.c) makes of the same bytes.
    decoder = FrameDecoder()
    intact = {p.seq for p in decoder.feed(damaged + tail)} - {tail_seq}
    expected_bad = decoder.stats.bad_total
    hit = mask != 0
    damaged_frames = {seq for seq, _, a, b in frames if hit[a:b].any()}
    # A frame is damaged when any of its bytes is, its two delimiters included. Each damaged frame is one
    # bad frame, except: two frames whose delimiters between them are both destroyed make one chunk (merged),
    # and a byte turned into 0x00 cuts a frame in two (at most one more bad frame each).
    merged = sum(hit[frames[k][3] - 1] and hit[frames[k + 1][2]] for k in range(len(frames) - 1))
    zeros = int(np.count_nonzero(hit & (np.frombuffer(damaged, np.uint8) == 0)))
    print(f'\n{len(clean)} bytes, {int(hit.sum())} corrupted: {len(damaged_frames)} of {STREAM_FRAMES} frames '
          f'damaged, {merged} merged pairs, {zeros} new delimiters -> {expected_bad} bad frames '
          f'({dict(decoder.stats.bad)})')
    assert intact == {seq for seq, *_ in frames} - damaged_frames     # no damaged frame passes the CRC
    assert len(damaged_frames) - merged <= expected_bad <= len(damaged_frames) + zeros
    assert merged >= 1 and zeros >= 1 and expected_bad != len(damaged_frames)   # the seed covers both cases
    assert 0.05 * STREAM_FRAMES < len(damaged_frames) < 0.5 * STREAM_FRAMES

    # The link quiet (the board took the session's last frame), then the stream, paced on the board's clock,
    # with no clean heartbeat of the session's in it: only the stream's intact ones feed the watchdog.
    before = host.consumed(host.session.seq)
    host.heartbeating = False
    assert host.session.seq < STREAM_BASE
    first, start = len(host.states), host.board_time
    for g, k in enumerate(range(0, len(frames), FRAMES_PER_WRITE)):
        host.until(lambda: host.board_time >= start + g * WRITE_PERIOD - 1e-9, f'board time for group {g}',
                   tick=False)
        group = frames[k:k + FRAMES_PER_WRITE]
        host.write(damaged[group[0][2]:group[-1][3]])
    host.write(tail)
    after = host.consumed(tail_seq)
    during = host.states[first:host.states.index(after) + 1]
    host.heartbeating = True
    host.run_board(0.05)

    assert (after.rx_bad_frames - before.rx_bad_frames) % (1 << 16) == expected_bad, \
        f'the board counted {after.rx_bad_frames - before.rx_bad_frames} bad frames, its host\'s decoder {expected_bad}'
    # The intact frames were acted on: each intact plan answered (REPEATED: the plan held), no damaged one,
    assert sorted(a.seq for a in host.acks if STREAM_BASE <= a.seq < tail_seq) == \
        sorted(seq for seq, is_plan, *_ in frames if is_plan and seq in intact)
    assert {a.result for a in host.acks if STREAM_BASE <= a.seq < tail_seq} == {PlanResult.REPEATED}
    assert {s.last_rx_seq for s in during if s.last_rx_seq >= STREAM_BASE} <= intact | {tail_seq}
    # and the heartbeats among them kept it armed through the stream (about four watchdog times), no fault.
    span = (during[-1].board_time_us - during[0].board_time_us) * 1e-6
    print(f'the stream: {span * 1e3:.0f} ms of board time, {len(during)} STATEs')
    assert span >= 3 * watchdog
    assert all(s.armed and not s.faults & Fault.WATCHDOG for s in during)
    assert any(s.faults & Fault.RX_ERROR for s in during)
    # The board keeps running: its clock goes on, still armed, the session's view healthy.
    assert host.state.armed and host.state.board_time_us > after.board_time_us
    assert host.session.driving(time.monotonic()) and not host.session.fault


# ---------------------------------------------------------------- 2. a silent host
def test_a_host_silent_for_the_watchdog_time_disarms_the_board_with_watchdog_and_zero_currents(make_host):
    watchdog = 0.15                                         # CONFIG's (the board's default is 0.2 s)
    host = make_host(dataclasses.replace(PARAMS, watchdog=watchdog))
    host.connect()
    host.load_plans()
    host.arm()
    armed_at = host.board_time
    host.run_board(2 * watchdog)                            # heartbeats every 5 board periods: armed
    assert all(s.armed for s in host.states if s.board_time_us >= armed_at * 1e6)
    assert any(any(c != 0.0 for c in s.current) for s in host.states if s.armed), 'the servo drove nothing'

    # The host goes silent: its last heartbeat, then nothing at all.
    host.heartbeating = False
    host.session.heartbeat(time.monotonic())
    last = host.session.seq
    host.write(host.session.take_output())
    n = len(host.states)
    host.until(lambda: not host.state.armed, 'the board disarming', tick=False)
    disarm = next(s for s in host.states[n:] if not s.armed)
    taken = next(k for k, s in enumerate(host.states) if s.last_rx_seq == last)
    t0, t1 = host.states[taken - 1].board_time_us, host.states[taken].board_time_us
    t_disarm = disarm.board_time_us
    # The board took the last heartbeat in a period of (t0, t1]; it disarms in the first period more
    # than the watchdog time after it: (t0 + watchdog, t1 + watchdog + one period].
    print(f'\nlast heartbeat taken in ({t0 * 1e-3:.0f}, {t1 * 1e-3:.0f}] ms, disarmed at {t_disarm * 1e-3:.0f} ms '
          f'of board time (watchdog {watchdog * 1e3:.0f} ms)')
    assert t0 + watchdog * 1e6 < t_disarm <= t1 + (watchdog + PERIOD) * 1e6
    assert all(s.armed for s in host.states[taken:] if s.board_time_us < t_disarm)
    assert disarm.faults & Fault.WATCHDOG and not disarm.status & Status.ARMED
    # Currents zero from that period on, in the board's STATEs and in its outputs (the ACTUATOR frames).
    host.run_board(0.05, tick=False)
    after = [s for s in host.states if s.board_time_us >= t_disarm]
    assert len(after) >= 10 and all(s.current == (0.0,) * 4 and not s.armed for s in after)
    assert all(s.faults & Fault.WATCHDOG for s in after)
    reply = host.harness.last_reply
    assert not reply.enabled and reply.current == (0.0,) * 4, reply
    assert host.session.fault.startswith('the board disarmed itself (faults: WATCHDOG'), host.session.fault
    assert not host.session.driving(time.monotonic())


# ---------------------------------------------------------------- 3. bad plans
def test_a_bad_plan_is_refused_with_its_reason_and_the_leg_keeps_its_last_plan(make_host):
    host = make_host()
    host.connect()
    host.load_plans()

    def refuse_and_keep(side, armed):
        stance, swing = PLANS[side]
        # A plan for the next stance, but not finite / the hip target on the other leg's side.
        bad_stance = dataclasses.replace(stance, step_index=stance.step_index + 1, omega=math.nan)
        bad_swing = dataclasses.replace(swing, step_index=swing.step_index + 1, hip_target=-swing.hip_target)
        rejected = host.consumed(host.session.seq).plans_rejected
        assert host.send_plan(bad_stance).result == PlanResult.NOT_FINITE
        assert host.send_plan(bad_swing).result == PlanResult.ANGLE_RANGE
        refusals = host.session.poll().refusals
        assert [(r.plan, r.reason) for r in refusals] == [(bad_stance, PlanReject.NOT_FINITE),
                                                          (bad_swing, PlanReject.ANGLE_RANGE)]
        # The leg kept its plans: re-sent, each is the plan held (REPEATED), not loaded anew.
        for plan in (stance, swing):
            ack = host.send_plan(plan)
            assert (ack.result, ack.leg, ack.step_index) == (PlanResult.REPEATED, 0 if side == 'left' else 1,
                                                             plan.step_index)
        state = host.consumed(host.session.seq)
        assert (state.plans_loaded, state.plans_rejected) == (4, rejected + 2)
        assert state.armed == armed

    refuse_and_keep('left', armed=False)                    # plans held for the servo to come
    host.arm()
    refuse_and_keep('right', armed=True)                    # plans the running servo holds
    refuse_and_keep('left', armed=True)
    assert host.session.plan_results == {'loaded': 4, 'repeated': 6, 'not_finite': 3, 'angle_range': 3}
    assert any(s.faults & Fault.PLAN_REJECTED for s in host.states)
    assert host.state.armed and not host.session.fault


# ---------------------------------------------------------------- 4. a version-1 host
def test_a_version_1_host_gets_one_version_error_line_and_the_board_acts_on_none_of_its_frames(make_host):
    host = make_host(dataclasses.replace(PARAMS, handshake_timeout=1.0, version=1))
    host.until(lambda: host.state is not None, 'a STATE before the host speaks', tick=False)
    before = host.state
    host.session.start(time.monotonic())
    host.until(lambda: bool(host.session.failure), 'the v1 handshake failing')
    sent = host.session.frames_tx
    host.run_board(0.04)                                # the session stays silent; the board takes the rest
    assert host.session.frames_tx == sent

    assert host.session.failure == f'the board on {host.port} speaks protocol version 4, expected 1'
    assert '\n' not in host.session.failure
    # The host decoded nothing of the board's (every frame of it is version 4) ...
    stats = host.session.decoder.stats
    assert not host.session.handshake_done and stats.frames == 0 and stats.bad['version'] == stats.bad_total > 0
    # ... and the board acted on none of the host's: its frames are intact but for their version byte,
    v1 = FrameDecoder()
    assert v1.feed(bytes(host.written)) == [] and dict(v1.stats.bad) == {'version': sent} and sent >= 1
    # each counted bad, none taken (no BOARD_INFO answered, no CONFIG, no valid frame since boot).
    after = host.state
    assert (after.rx_bad_frames - before.rx_bad_frames) % (1 << 16) == sent
    assert host.infos == [] and not after.status & Status.CONFIGURED
    assert after.last_rx_seq == before.last_rx_seq

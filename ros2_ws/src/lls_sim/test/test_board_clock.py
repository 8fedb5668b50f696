"""The board clock's estimate (lls_sim.bridge.board_clock) against a simulated link whose truth is known.

The board's clock starts 1000 s ahead of the host's and runs 100 ppm fast; each STATE (every 5 ms of
board time) reaches the host after a jittered latency (0.3 ms + exponential 0.4 ms, 1 % of the frames
10-30 ms late, as a loaded host reads them); a HEARTBEAT every 20 ms of host time goes up the same way,
and the next STATE reports it (its last_rx_seq). Issue 30's bar: every stamp within 1 ms of the true
host time of its board instant, over 10 minutes.
"""
import math

import numpy as np
import pytest

from lls_sim.bridge.board_clock import BoardClock, BoardClockParams

H0, B0, DRIFT = 5000.0, 1000.0, 100e-6
STATE_PERIOD, HEARTBEAT_PERIOD = 0.005, 0.020
WIRE = 0.0003              # the least latency: a frame's wire time, what the host knows from the baud rate


def true_host(b, pause_at=None, pause=0.0):
    """Host time of board instant b: b = B0 + (h - H0)(1 + DRIFT), the board frozen ``pause`` s at ``pause_at``."""
    h = H0 + (b - B0) / (1.0 + DRIFT)
    return h + pause if pause_at is not None and b >= pause_at else h


def latency(rng, n):
    late = rng.random(n) < 0.01
    return WIRE + rng.exponential(0.0004, n) + late * rng.uniform(0.010, 0.030, n)


def simulate(seconds, pause_at=None, pause=0.0, seed=1):
    """Feed a BoardClock the link's traffic; the errors (estimate - truth) [s] of each STATE's stamp as it
    arrives, with the board time of each."""
    rng = np.random.default_rng(seed)
    boards = B0 + STATE_PERIOD * np.arange(int(seconds / STATE_PERIOD))
    hosts = np.array([true_host(b, pause_at, pause) for b in boards])
    arrivals = hosts + latency(rng, len(boards))
    sent = H0 + HEARTBEAT_PERIOD * np.arange(1, int(seconds / HEARTBEAT_PERIOD))
    reached = sent + latency(rng, len(sent))               # host time the board had each heartbeat
    reporter = np.searchsorted(hosts, reached)             # the first STATE made after it
    trips = {}
    for s, k in zip(sent, reporter):
        trips.setdefault(int(k), s)                        # last_rx_seq names the latest; keep one
    clock = BoardClock(BoardClockParams(link_latency=WIRE))
    order = np.argsort(arrivals, kind='stable')
    errors = np.empty(len(boards))
    for k in order:
        clock.observe(boards[k], arrivals[k])
        if k in trips:
            clock.observe_round_trip(trips[k], boards[k])
        errors[k] = clock.to_host(boards[k]) - hosts[k]
    return boards, errors, clock


def test_ten_minutes_with_offset_drift_and_jitter_stay_within_a_millisecond():
    boards, errors, clock = simulate(600.0)
    settled = boards >= B0 + 5.0
    assert np.max(np.abs(errors[settled])) < 1e-3, np.max(np.abs(errors[settled]))


def test_the_drift_is_learnt_and_the_round_trip_bounds_both_legs():
    _, _, clock = simulate(120.0)
    # host = H0 + (b - B0)/(1 + DRIFT): the host-minus-board gap falls by DRIFT/(1 + DRIFT) per board second.
    assert clock.drift == pytest.approx(-DRIFT / (1.0 + DRIFT), abs=3e-6)
    # Both legs' least latency is 2 WIRE; the heartbeats stay near one phase of the 5 ms STATEs, so the
    # least round trip is up to a STATE period above it (why it corrects nothing).
    assert 2 * WIRE <= clock.round_trip <= 2 * WIRE + STATE_PERIOD + 0.001
    assert clock.uncertainty < 1e-3 and clock.resets == 0


def test_a_board_that_pauses_is_followed_within_a_few_frames():
    pause_at = B0 + 60.0
    boards, errors, clock = simulate(90.0, pause_at=pause_at, pause=0.040)
    after = boards >= pause_at + 0.1
    settled = (boards >= B0 + 5.0) & ((boards < pause_at) | after)
    assert np.max(np.abs(errors[settled])) < 1e-3
    assert clock.resets == 1


def test_before_any_frame_there_is_no_estimate():
    clock = BoardClock()
    assert math.isnan(clock.to_host(1.0)) and math.isnan(clock.round_trip)
    with pytest.raises(ValueError):
        BoardClockParams(bucket=40.0, window=30.0)


def test_a_board_clock_that_stands_still_then_runs_is_followed():
    """The emulator's board clock stands still until the first ARM (its physics held): the stamps
    must follow the host's clock then, and the board's once it runs, not a line through both."""
    clock = BoardClock(BoardClockParams(link_latency=WIRE))
    h = H0
    for _ in range(400):                          # 2 s with the board's clock at 1000 s
        h += STATE_PERIOD
        clock.observe(B0, h + WIRE)
    assert clock.to_host(B0) == pytest.approx(h, abs=0.060)   # followed within the recent frames
    errors = []
    for k in range(1, 2000):                      # then 10 s running, from host time h
        b = B0 + k * STATE_PERIOD
        clock.observe(b, h + k * STATE_PERIOD + WIRE)
        errors.append(clock.to_host(b) - (h + k * STATE_PERIOD))
    assert max(abs(e) for e in errors[20:]) < 1e-3     # within 20 frames (0.1 s) of starting


def test_a_slow_motion_board_is_a_drift_of_one_half():
    """The processor-in-the-loop board runs at half the host's speed (QEMU): a drift of -1/2 of the
    host-minus-board gap per board second, learnt like 100 ppm."""
    clock = BoardClock(BoardClockParams(link_latency=WIRE))
    errors = []
    for k in range(4000):                         # 20 s of board time, 40 s of host time
        b = B0 + k * STATE_PERIOD
        h = H0 + 2.0 * k * STATE_PERIOD
        clock.observe(b, h + WIRE)
        errors.append(clock.to_host(b) - h)
    assert clock.drift == pytest.approx(1.0, abs=1e-6)     # the gap grows by 1 s per board second
    assert max(abs(e) for e in errors[1000:]) < 1e-3 and clock.resets == 0


def test_a_host_busy_for_seconds_does_not_tilt_the_drift():
    """A host that reads every frame 2 ms late for its last 10 s raises those buckets' minima only: the drift
    stays within 5 ppm (a least-squares line through the minima read 100 ppm as tens of ppm off)."""
    clock = BoardClock(BoardClockParams(link_latency=WIRE))
    rng = np.random.default_rng(3)
    for k in range(6000):                          # 30 s
        b = B0 + k * STATE_PERIOD
        late = 0.002 if k * STATE_PERIOD >= 20.0 else 0.0        # the last third: a least-squares line tilts
        clock.observe(b, true_host(b) + WIRE + late + rng.exponential(0.0002))
    assert clock.drift == pytest.approx(-DRIFT / (1.0 + DRIFT), abs=5e-6)
    assert abs(clock.to_host(b) - true_host(b)) < 2e-4

"""Link supervision on the host: is the board there, how well does the link work.

:class:`LinkSupervisor` is a pure state machine driven by the caller's clock
(``now`` arguments, seconds, monotonic), so it is tested with a fake clock:

* ``disconnected``: the port is closed (never opened, unplugged, error);
  :meth:`LinkSupervisor.should_try_open` says when to retry opening it;
* ``up``: valid frames arrive;
* ``down``: the port is open but no valid frame for ``silence_timeout``, counted
  in board periods: 50 ms on the robot (1 kHz), longer against an emulator
  running slower than real time (``--time-scale``) or paused by a stall of
  its own, whose board period is longer than 1 ms of wall time.

The board period is measured from the frames (smoothed wall time per board
period, a sequence gap of k counting k periods, so lost frames do not make it
look longer).

It also counts dropped frames (gaps in the board's sequence numbers), link
downs, reconnects, and the received frame rate per diagnostics period.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from lls_board.protocol import seq_delta

UP, DOWN, DISCONNECTED = 'up', 'down', 'disconnected'


@dataclass(frozen=True)
class LinkParams:
    """Silence after which the link is down [s at the nominal board period], the port re-open
    period [s], and the board's nominal period [s]."""

    silence_timeout: float = 0.05
    reopen_period: float = 0.1
    nominal_period: float = 0.001

    def __post_init__(self) -> None:
        if not (self.silence_timeout > 0 and self.reopen_period > 0 and self.nominal_period > 0):
            raise ValueError(f'LinkParams: silence_timeout = {self.silence_timeout} s, reopen_period = '
                             f'{self.reopen_period} s and nominal_period = {self.nominal_period} s must be > 0')


class LinkSupervisor:
    """Link state from frame arrivals and port events."""

    def __init__(self, params: LinkParams = LinkParams()):
        self.params = params
        self.port_open = False
        self.last_frame_at: Optional[float] = None
        self.last_seq: Optional[int] = None
        self.frames = 0
        self.dropped = 0
        self.downs = 0
        self.reconnects = 0
        self.opens = 0
        self._last_open_attempt: Optional[float] = None
        self._was_up = False
        self._rate_frames = 0
        self._rate_since: Optional[float] = None
        self.period = params.nominal_period      # measured board period [s of wall time]
        self._periods_seen = 0

    # ------------------------------------------------------------ events
    def on_open(self, now: float) -> None:
        """The port was (re)opened."""
        self.port_open = True
        self.opens += 1
        if self.opens > 1:
            self.reconnects += 1
        self.last_frame_at = None
        self.last_seq = None

    def on_open_failed(self, now: float) -> None:
        self._last_open_attempt = now

    def on_close(self, now: float) -> None:
        """The port errored or disappeared (it is closed now)."""
        self.state(now)
        self.port_open = False
        self._last_open_attempt = now
        self._note(False)

    def on_frame(self, seq: int, now: float) -> None:
        """A valid frame from the board with sequence number ``seq``."""
        if self.last_seq is not None:
            gap = seq_delta(seq, self.last_seq)
            if 1 < gap < 0x8000:
                self.dropped += gap - 1
            if 0 < gap < 0x8000 and self.last_frame_at is not None:
                self._measure_period((now - self.last_frame_at) / gap)
        self.last_seq = seq
        self.last_frame_at = now
        self.frames += 1
        self._rate_frames += 1
        self._note(True)

    def _measure_period(self, interval: float) -> None:
        """Smooth the board period: a plain mean of the first intervals, then an exponential one."""
        self._periods_seen += 1
        weight = max(1.0 / self._periods_seen, 0.02)
        self.period += weight * (min(interval, 0.1) - self.period)

    # ------------------------------------------------------------ queries
    def silence_limit(self) -> float:
        """Silence [s] after which the link is down: silence_timeout in board periods."""
        return self.params.silence_timeout * max(1.0, self.period / self.params.nominal_period)

    def state(self, now: float) -> str:
        if not self.port_open:
            return DISCONNECTED
        if self.last_frame_at is None or now - self.last_frame_at > self.silence_limit():
            self._note(False)
            return DOWN
        return UP

    def is_up(self, now: float) -> bool:
        return self.state(now) == UP

    def should_try_open(self, now: float) -> bool:
        """Port closed and the re-open period has passed since the last attempt."""
        if self.port_open:
            return False
        last = self._last_open_attempt
        return last is None or now - last >= self.params.reopen_period

    def frame_rate(self, now: float) -> float:
        """Frames per second since the previous call (0 on the first)."""
        since, frames = self._rate_since, self._rate_frames
        self._rate_since, self._rate_frames = now, 0
        if since is None or now <= since:
            return 0.0
        return frames / (now - since)

    def _note(self, up: bool) -> None:
        """Count up -> down transitions."""
        if self._was_up and not up:
            self.downs += 1
        self._was_up = up

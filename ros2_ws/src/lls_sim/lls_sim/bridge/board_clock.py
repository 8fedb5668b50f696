"""The board's clock on the host's: offset, drift and link latency estimated from the traffic (pure).

The board stamps its STATE frames and CONTACT_EVENTs with its own clock, time
since boot (protocol ``board_time_us``). The host turns those stamps into its
own time so that every message it publishes is on the host's ROS clock.

Model: host time of board instant ``b`` = ``b + offset + drift * (b - b_ref)``.

* **Lower envelope of one-way observations.** Each STATE received at host
  time ``r`` gives ``r - b`` = offset + latency, latency >= its minimum. The
  minimum of ``r - b`` over each ``bucket`` (0.5 s) is close to offset + the
  minimum latency; the line under the bucket minima of the last ``window``
  seconds (an edge of their lower convex hull) gives the offset and the
  drift (100 ppm is 0.1 ms/s).
* **The link's latency.** The envelope is late by the least down-link
  latency, which one-way traffic cannot see; it is subtracted as
  ``link_latency``, the wire time of a frame at the link's baud rate (the
  serial backend sets it). Round trips are measured too, for the
  diagnostics: a host frame sent at ``s`` that a STATE stamped ``b``
  reports received (``last_rx_seq``) gives ``envelope(b) - s`` >= both
  legs. They do not correct the stamps: the board answers only with its
  next STATE (every 5 ms), and a host whose heartbeat period is a multiple
  of that stays at one phase of it, so the least round trip can stay up to
  5 ms above the links' (measured in the tests).
* **Jumps.** A board that pauses or reboots moves the offset at once. When
  even the least of the last ``recent`` frames' gaps lies more than ``jump``
  from the line (a host stall does not do that: its late frames arrive in a
  burst, the last ones on time), that least gap stands in for the line, so
  the stamps follow within ``recent`` frames; when two closed buckets in a
  row are off the line, the history before them is dropped and the
  estimate starts again.

``uncertainty`` [s]: the envelope's RMS residual about its line.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from typing import Deque, Optional, Tuple


@dataclass(frozen=True)
class BoardClockParams:
    """bucket [s] of board time per envelope point; window [s] of history; jump [s] that resets it;
    min_buckets: the line needs this many points (before, the offset alone); recent: frames whose
    least gap tells a jump (10 STATEs: 50 ms); link_latency [s]: the least down-link latency (a frame's
    wire time)."""

    bucket: float = 0.5
    window: float = 30.0
    jump: float = 0.005
    min_buckets: int = 4
    recent: int = 10
    link_latency: float = 0.0

    def __post_init__(self) -> None:
        if not (0 < self.bucket < self.window and self.jump > 0 and self.min_buckets >= 2
                and self.link_latency >= 0):
            raise ValueError(f'BoardClockParams: need 0 < bucket < window, jump > 0, min_buckets >= 2, '
                             f'link_latency >= 0: {self}')


class BoardClock:
    """Board time -> host time, learnt from (board stamp, host reception) pairs and round trips."""

    def __init__(self, params: BoardClockParams = BoardClockParams()):
        self.params = params
        self._points: Deque[Tuple[float, float]] = collections.deque()   # (board time, min(r - b))
        self._bucket: Optional[Tuple[int, float, float]] = None          # (index, b of the min, min(r - b))
        self._trips: Deque[Tuple[float, float]] = collections.deque()    # (board time, envelope(b) - s)
        self._outliers = 0
        self._recent: Deque[Tuple[float, float]] = collections.deque(maxlen=params.recent)  # last frames' (b, r - b)
        self.offset = math.nan          # host - board at b_ref [s]
        self.drift = 0.0                # [s/s]
        self.b_ref = 0.0
        self.residual = 0.0             # RMS of the envelope about the line [s]
        self.resets = 0

    # ------------------------------------------------------------ observations
    def observe(self, board_time: float, host_time: float) -> None:
        """A board frame stamped ``board_time`` arrived at ``host_time`` [s]."""
        index = math.floor(board_time / self.params.bucket)
        gap = host_time - board_time
        self._recent.append((board_time, gap))
        if self._bucket is None or index != self._bucket[0]:
            if self._bucket is not None:
                self._close_bucket()
            self._bucket = (index, board_time, gap)
        elif gap < self._bucket[2]:
            self._bucket = (index, board_time, gap)
        if math.isnan(self.offset):          # the first frame: a first guess at once
            self.offset, self.b_ref = gap, board_time

    def observe_round_trip(self, sent_at: float, board_time: float) -> None:
        """A STATE stamped ``board_time`` says the board had the host frame sent at ``sent_at``."""
        if not math.isnan(self.offset):
            self._trips.append((board_time, self.envelope(board_time) - sent_at))

    # ------------------------------------------------------------ the estimate
    def line(self, board_time: float) -> float:
        """The line through the bucket minima at ``board_time``: its host time plus the least down-link
        latency."""
        return board_time + self.offset + self.drift * (board_time - self.b_ref)

    def _expected_gap(self, board_time: float) -> float:
        """Host minus board time expected at ``board_time``: the line's; with too few points for one, the
        last two points' extrapolated (a slow-motion board drifts by half); after one point, that
        point's; before any, the bucket under way's."""
        if len(self._points) >= self.params.min_buckets:
            return self.line(board_time) - board_time
        if len(self._points) >= 2:
            (b0, g0), (b1, g1) = self._points[-2], self._points[-1]
            return g1 + (g1 - g0) / (b1 - b0) * (board_time - b1) if b1 > b0 else g1
        if self._points:
            return self._points[-1][1]
        return self._bucket[2] if self._bucket is not None else self.offset

    def _recent_offset(self) -> float:
        """The least of the last frames' gaps less what is expected at each (0: none off)."""
        return min(g - self._expected_gap(b) for b, g in self._recent)

    @property
    def diverged(self) -> bool:
        """The last ``recent`` frames all lie more than ``jump`` off what is expected (the board paused,
        rebooted, or its clock stood still)."""
        return len(self._recent) == self.params.recent and abs(self._recent_offset()) > self.params.jump

    def envelope(self, board_time: float) -> float:
        """Host time of ``board_time`` plus the least down-link latency: what is expected, or while the
        last frames are all off it (:attr:`diverged`) that shifted by the least of their offsets."""
        if len(self._points) < self.params.min_buckets or self.diverged:
            shift = self._recent_offset() if self.diverged else 0.0
            return board_time + self._expected_gap(board_time) + shift
        return self.line(board_time)

    @property
    def round_trip(self) -> float:
        """The least round trip in the window [s] (nan before any): both link legs and the board's wait
        for its next STATE."""
        return min(t for _, t in self._trips) if self._trips else math.nan

    def to_host(self, board_time: float) -> float:
        """The host time [s] the board's instant ``board_time`` was."""
        return self.envelope(board_time) - self.params.link_latency

    @property
    def uncertainty(self) -> float:
        return self.residual

    # ------------------------------------------------------------ fitting
    def _close_bucket(self) -> None:
        _, b, gap = self._bucket
        p = self.params
        if len(self._points) >= 2 and abs(gap - self._expected_gap(b)) > p.jump:
            self._outliers += 1
            if self._outliers < 2 and len(self._points) >= p.min_buckets:
                return                       # one odd bucket (a stalled host): not yet a jump
            self._points.clear()
            self._trips.clear()
            self.resets += 1
        self._outliers = 0
        self._points.append((b, gap))
        while self._points and b - self._points[0][0] > p.window:
            self._points.popleft()
        while self._trips and b - self._trips[0][0] > p.window:
            self._trips.popleft()
        self._fit()

    def _fit(self) -> None:
        """The line under every bucket minimum that lies closest to them: an edge of their lower convex
        hull, the one over the minima's mean board time (the linear programme of minimising the summed
        gap above a line that stays below all points; its optimum is such an edge). A host too busy to
        read promptly for a whole bucket only raises that minimum: it cannot tilt the line, as it
        tilts a least-squares fit (-56 ppm read for 100 ppm in a loaded 22 s run)."""
        n = len(self._points)
        b_mean = sum(b for b, _ in self._points) / n
        if n < self.params.min_buckets:
            self.offset, self.drift, self.b_ref = min(g for _, g in self._points), 0.0, b_mean
            return
        hull = lower_hull(sorted(self._points))
        (b0, g0), (b1, g1) = next(((p, q) for p, q in zip(hull, hull[1:]) if p[0] <= b_mean <= q[0]),
                                  (hull[0], hull[-1]))
        drift = (g1 - g0) / (b1 - b0) if b1 > b0 else 0.0
        self.offset, self.drift, self.b_ref = g0 + drift * (b_mean - b0), drift, b_mean
        self.residual = math.sqrt(sum((g - self.line(b) + b) ** 2 for b, g in self._points) / n)


def lower_hull(points: list) -> list:
    """The lower convex hull of ``points`` sorted by their first coordinate (Andrew's monotone chain)."""
    hull: list = []
    for p in points:
        while len(hull) >= 2 and ((hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                                  - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])) <= 0:
            hull.pop()
        hull.append(p)
    return hull

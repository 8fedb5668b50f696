"""Which control periods are due on the wall clock: the simulated board's real-time pacing.

:class:`RealtimePacer` is told the wall time [s] each time its caller wakes
and answers how many 1 ms periods to step now: those whose time has come
since the start, at most ``max_catch_up`` at once (beyond that the sim falls
behind the wall clock; the periods passed over are counted as skipped).
Every period stepped after its deadline is counted late: when a wake-up
finds more than one period due, all but the newest are late.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class RealtimePacer:
    period: float = 0.001
    max_catch_up: int = 20
    start: float = 0.0
    done: int = 0
    stepped: int = 0
    late: int = 0
    skipped: int = 0

    def __post_init__(self) -> None:
        if not self.period > 0.0:
            raise ValueError(f'RealtimePacer.period must be > 0 s, got {self.period!r}')
        if self.max_catch_up < 1:
            raise ValueError(f'RealtimePacer.max_catch_up must be >= 1, got {self.max_catch_up!r}')

    def restart(self, now: float) -> None:
        """Count periods from ``now`` (at arming)."""
        self.start, self.done = now, 0

    def due(self, now: float) -> int:
        """Periods to step at wall time ``now`` (and count them as stepped)."""
        due = int((now - self.start) / self.period + 1e-6) - self.done
        if due <= 0:
            return 0
        if due > self.max_catch_up:
            self.skipped += due - self.max_catch_up
            self.done += due - self.max_catch_up
            due = self.max_catch_up
        self.late += due - 1
        self.done += due
        self.stepped += due
        return due

    def next_wake(self) -> float:
        """Wall time of the next period's start."""
        return self.start + (self.done + 1) * self.period

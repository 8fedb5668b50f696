"""Which of a simulated backend's observer samples somebody wants.

A stepped backend offers a sample every ``sample_decimation`` control periods
(200 Hz for the bridge's ``joint_state_rate``): sample k is taken after
period k * sample_decimation. Each observer stream wants every n-th of them:
``/joint_states`` and ``/imu`` every one while somebody subscribes,
``/clock`` every ``clock_decimation``-th, the ground truth every
``ground_truth_decimation``-th. The lockstep bridge hands the backend this
schedule, and the backend takes only the samples it names: in a lockstep
run nobody watches the joints, and the 140 samples a robot second nobody
wanted cost the stepping a fifth of its time (docs/node_graph.md). The gait
does not read them: the servo senses every period on its own.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple


@dataclass(frozen=True)
class SampleSchedule:
    """Sample k is wanted if one of ``every`` divides it (k >= 0); ``every`` empty: none is."""

    every: Tuple[int, ...] = (1,)

    def __post_init__(self):
        if any(int(n) != n or n < 1 for n in self.every):
            raise ValueError(f'SampleSchedule.every must hold integers >= 1, got {self.every!r}')

    @classmethod
    def of_streams(cls, *streams: Optional[int]) -> 'SampleSchedule':
        """The schedule of the streams that run: each an ``every`` (None: that stream is off)."""
        every = sorted({int(n) for n in streams if n is not None})
        return cls(tuple(every[:1]) if every and every[0] == 1 else tuple(every))

    def wanted(self, k: int) -> bool:
        return any(k % n == 0 for n in self.every)

    def next_wanted(self, k: int) -> Optional[int]:
        """The first wanted sample at or after k; None if no sample is wanted."""
        if not self.every:
            return None
        return min(-(-k // n) * n for n in self.every)


class ClockTicks:
    """The samples ``/clock`` goes out at: every ``decimation``-th tick of the sample grid.

    A tick is a sample's index on the grid of ``sample_period``, found from its time, so a
    backend that skipped samples (a :class:`SampleSchedule` without 1) gives the same ticks
    as one that took them all. A tick that was skipped makes the next sample due.
    """

    def __init__(self, sample_period: float, decimation: int):
        if not sample_period > 0 or int(decimation) != decimation or decimation < 1:
            raise ValueError(f'ClockTicks needs sample_period > 0 and an integer decimation >= 1, '
                             f'got {sample_period!r}, {decimation!r}')
        self.sample_period = sample_period
        self.decimation = int(decimation)
        self._next_tick: Optional[int] = None

    def due(self, sample_time: float) -> bool:
        """Is ``/clock`` due at this sample (time [s], non-decreasing from call to call)?"""
        tick = round(sample_time / self.sample_period)
        if self._next_tick is not None and tick < self._next_tick:
            return False
        self._next_tick = (tick // self.decimation + 1) * self.decimation
        return True

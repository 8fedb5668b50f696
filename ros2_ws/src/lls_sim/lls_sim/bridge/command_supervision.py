"""Supervision of the controllers' commands: who answered which tick, who is silent.

Each controller publishes its impedance commands on its own topic
(``/<controller>/joint_commands``, as ros2_controllers do), stamped with the
``/joint_states`` sample they answer. :class:`CommandSupervisor` keeps, per
source, the joints it drives, the stamp of its last answer and when it
arrived (wall clock), so the bridge can

- in **lockstep**, advance only when every source has answered the current
  tick (:meth:`CommandSupervisor.missing` names the late ones);
- in **real time**, give zero torque to the joints of a source that has been
  silent for longer than the command timeout (:meth:`CommandSupervisor.expired`).

:class:`LatencyStats` keeps the sample-to-command latencies for /diagnostics
and the benchmark. Times are seconds (floats) from any monotonic clock.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Set

import numpy as np


@dataclass
class SourceState:
    """What the bridge knows of one command source."""

    name: str
    joints: Set[str] = field(default_factory=set)
    last_stamp_ns: Optional[int] = None
    last_arrival: Optional[float] = None
    silent: bool = False


class CommandSupervisor:
    """Per-source bookkeeping of command arrivals against ticks and a timeout."""

    def __init__(self, sources: Iterable[str], timeout: float):
        if timeout <= 0.0:
            raise ValueError(f'command timeout = {timeout!r} s must be > 0')
        self.timeout = float(timeout)
        self.sources: Dict[str, SourceState] = {s: SourceState(s) for s in sources}
        if not self.sources:
            raise ValueError('at least one command source is needed')

    def record(self, source: str, stamp_ns: int, joints: Iterable[str], now: float) -> bool:
        """Note a command from source; returns True if it had been silent (it is back)."""
        st = self.sources[source]
        st.joints.update(joints)
        st.last_stamp_ns = int(stamp_ns)
        st.last_arrival = now
        back, st.silent = st.silent, False
        return back

    def missing(self, tick_stamp_ns: int) -> List[str]:
        """Sources that have not yet answered the tick stamped tick_stamp_ns."""
        return [s.name for s in self.sources.values() if s.last_stamp_ns != tick_stamp_ns]

    def answered_all(self, tick_stamp_ns: int) -> bool:
        return not self.missing(tick_stamp_ns)

    def ever_heard_all(self) -> bool:
        """Every source has sent at least one command (the graph is up)."""
        return all(s.last_arrival is not None for s in self.sources.values())

    def expired(self, now: float, since: float) -> List[SourceState]:
        """Sources newly silent for longer than the timeout (each reported once).

        ``since`` is when supervision started (arming): a source never heard
        counts from then.
        """
        newly = []
        for st in self.sources.values():
            last = st.last_arrival if st.last_arrival is not None else since
            if not st.silent and now - last > self.timeout:
                st.silent = True
                newly.append(st)
        return newly

    def silent_sources(self) -> List[str]:
        return [s.name for s in self.sources.values() if s.silent]


class LatencyStats:
    """A window of latency samples [s] with percentiles."""

    def __init__(self, window: int = 20000):
        self._buf = np.zeros(int(window))
        self._n = 0

    def add(self, latency: float) -> None:
        self._buf[self._n % len(self._buf)] = latency
        self._n += 1

    @property
    def count(self) -> int:
        return self._n

    def percentile(self, q: float) -> float:
        """The q-th percentile [s] of the window (nan when empty)."""
        n = min(self._n, len(self._buf))
        return float(np.percentile(self._buf[:n], q)) if n else float('nan')

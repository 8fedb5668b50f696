"""Pairing the bridge's per-tick messages by their stamp.

Every control tick the bridge publishes a ``/joint_states`` sample and a
``/foot_contact`` sample with the same stamp. They travel on two topics, so
either may arrive first; a node that needs both (the controllers, the
contact detector) feeds each into :class:`TickSynchronizer` and acts when the
pair for one stamp is complete. Older unpaired samples are dropped (they
belong to ticks that are gone). Stamps are integer nanoseconds.
"""
from __future__ import annotations

from typing import Any, Dict, Optional, Tuple


class TickSynchronizer:
    """Collects samples of several named kinds and yields complete sets by stamp."""

    def __init__(self, kinds=('joint_states', 'foot_contact')):
        self.kinds = tuple(kinds)
        self._pending: Dict[int, Dict[str, Any]] = {}
        self.last_complete_ns: Optional[int] = None
        self.dropped = 0

    def add(self, kind: str, stamp_ns: int, sample: Any) -> Optional[Tuple[int, Dict[str, Any]]]:
        """Add one sample; return (stamp_ns, {kind: sample}) when its set is complete.

        A sample at or before the last completed stamp is a repeat or stale:
        it completes nothing (the caller may re-send its last answer).
        """
        if kind not in self.kinds:
            raise ValueError(f"unknown sample kind {kind!r}; expected one of {self.kinds}")
        if self.last_complete_ns is not None and stamp_ns <= self.last_complete_ns:
            return None
        slot = self._pending.setdefault(int(stamp_ns), {})
        slot[kind] = sample
        if len(slot) < len(self.kinds):
            return None
        for old in [s for s in self._pending if s < stamp_ns]:
            del self._pending[old]
            self.dropped += 1
        del self._pending[stamp_ns]
        self.last_complete_ns = int(stamp_ns)
        return int(stamp_ns), slot

"""Touch-down / lift-off events from the raw foot contact switches.

:class:`ContactEventDetector` debounces each foot's switch (a new state is
accepted after ``samples`` consecutive samples agree) and reports
:class:`LegEvent` s stamped with the time and the hip angle of the *first*
sample of the new state, so the debounce delay does not bias the leg angles
the leg-angle law uses.  Steps are numbered: every touch-down starts stance
``step_index + 1``; a lift-off carries the index of the stance it ends.
Within one sample, lift-offs are reported before touch-downs (in the LLS the
next leg touches down the instant the last one lifts off).
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Mapping, Optional

SIDES = ("left", "right")


class EventKind(str, Enum):
    TOUCHDOWN = "touchdown"
    LIFTOFF = "liftoff"


@dataclass(frozen=True)
class LegEvent:
    """A debounced contact change of one foot.

    ``time`` [s] and ``hip_angle`` [rad] (joint angle q, lls_control.conventions)
    at the first sample of the new state; ``step_index`` the stance started
    (touch-down) or ended (lift-off).
    """

    kind: EventKind
    side: str
    time: float
    hip_angle: float
    step_index: int


@dataclass(frozen=True)
class DebounceParams:
    """Consecutive samples (at the 1 kHz control rate) a new switch state must persist, >= 1."""

    samples: int = 2

    def __post_init__(self) -> None:
        if not isinstance(self.samples, int) or self.samples < 1:
            raise ValueError(f"DebounceParams.samples must be an integer >= 1, got {self.samples!r}")


class _Debouncer:
    def __init__(self, state: bool):
        self.state = state
        self.count = 0
        self.first_time = 0.0
        self.first_angle = 0.0

    def update(self, raw: bool, time: float, angle: float, needed: int) -> Optional[tuple[float, float]]:
        if raw == self.state:
            self.count = 0
            return None
        if self.count == 0:
            self.first_time, self.first_angle = time, angle
        self.count += 1
        if self.count < needed:
            return None
        self.state = raw
        self.count = 0
        return self.first_time, self.first_angle


class ContactEventDetector:
    """Debounced contacts -> TOUCHDOWN / LIFTOFF events, per leg, with a step counter."""

    def __init__(self, initial_contacts: Mapping[str, bool], params: DebounceParams = DebounceParams(),
                 step_index: int = 0):
        self.params = params
        self._legs = {side: _Debouncer(bool(initial_contacts[side])) for side in SIDES}
        self.step_index = int(step_index)

    def contact(self, side: str) -> bool:
        """The debounced state of a foot."""
        return self._legs[side].state

    def update(self, time: float, contacts: Mapping[str, bool], hip_angles: Mapping[str, float]) -> list[LegEvent]:
        """Feed one sample; returns the events it completes (lift-offs first)."""
        changes = []
        for side, leg in self._legs.items():
            raw = bool(contacts[side])
            if raw == leg.state and leg.count == 0:      # no change under way (almost every sample)
                continue
            accepted = leg.update(raw, time, float(hip_angles[side]), self.params.samples)
            if accepted is not None:
                kind = EventKind.TOUCHDOWN if leg.state else EventKind.LIFTOFF
                changes.append((accepted[0], kind != EventKind.LIFTOFF, side, kind, accepted[1]))
        if not changes:
            return []
        changes.sort(key=lambda c: (c[0], c[1]))
        events = []
        for t, _, side, kind, angle in changes:
            if kind == EventKind.TOUCHDOWN:
                self.step_index += 1
            events.append(LegEvent(kind, side, t, angle, self.step_index))
        return events

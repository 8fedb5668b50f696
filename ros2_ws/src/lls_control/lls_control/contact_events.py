"""Touch-down / lift-off events from the raw foot contact switches.

:class:`ContactEventDetector` debounces each foot's switch (a new state is
accepted after ``samples`` consecutive samples agree) and reports
:class:`LegEvent` s stamped with the time and the hip angle of the *first*
sample of the new state, so the debounce delay does not bias the leg angles
the leg-angle law uses; the crank angle and the gyro's yaw of that sample go
with them (the leg odometry's inputs, lls_control.leg_odometry).  Steps are numbered: every touch-down starts stance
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

    ``time`` [s], ``hip_angle`` and ``crank_angle`` [rad] (joint angles q of that
    leg, lls_control.conventions) and ``yaw`` [rad] (the board's integral of its
    yaw-rate gyro) at the first sample of the new state, None where not measured;
    ``step_index`` the stance started (touch-down) or ended (lift-off).
    """

    kind: EventKind
    side: str
    time: float
    hip_angle: float
    step_index: int
    crank_angle: Optional[float] = None
    yaw: Optional[float] = None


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
        self.first = (0.0, 0.0, None, None)

    def update(self, raw: bool, sample: tuple, needed: int) -> Optional[tuple]:
        """The (time, hip, crank, yaw) of the new state's first sample once it is accepted, else None."""
        if raw == self.state:
            self.count = 0
            return None
        if self.count == 0:
            self.first = sample
        self.count += 1
        if self.count < needed:
            return None
        self.state = raw
        self.count = 0
        return self.first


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

    def idle(self, contacts: Mapping[str, bool]) -> bool:
        """True if this sample of the switches can complete no event (no change, none under way)."""
        left, right = self._legs["left"], self._legs["right"]      # two legs: no generator on the 1 kHz path
        return (left.count == 0 and right.count == 0 and bool(contacts["left"]) == left.state
                and bool(contacts["right"]) == right.state)

    def update(self, time: float, contacts: Mapping[str, bool], hip_angles: Mapping[str, float],
               crank_angles: Optional[Mapping[str, float]] = None, yaw: Optional[float] = None) -> list[LegEvent]:
        """Feed one sample; returns the events it completes (lift-offs first).

        ``crank_angles`` (per side) and ``yaw`` (the gyro's integral) of this sample, if given, are
        carried by the events whose first sample it is.
        """
        changes = []
        for side, leg in self._legs.items():
            raw = bool(contacts[side])
            if raw == leg.state and leg.count == 0:      # no change under way (almost every sample)
                continue
            crank = None if crank_angles is None else float(crank_angles[side])
            accepted = leg.update(raw, (time, float(hip_angles[side]), crank, yaw), self.params.samples)
            if accepted is not None:
                kind = EventKind.TOUCHDOWN if leg.state else EventKind.LIFTOFF
                changes.append((accepted[0], kind != EventKind.LIFTOFF, side, kind, accepted))
        if not changes:
            return []
        changes.sort(key=lambda c: (c[0], c[1]))
        events = []
        for t, _, side, kind, (_, hip, crank, yaw_first) in changes:
            if kind == EventKind.TOUCHDOWN:
                self.step_index += 1
            events.append(LegEvent(kind, side, t, hip, self.step_index, crank, yaw_first))
        return events

"""Lockstep with a command source that answers the odometry: each touch-down waits for the answer.

A path follower answers every ``/odom`` (published by leg_odometry at the
lift-off that closes a stance, stamped with it) with a ``/cmd_vel`` stamped
with that same time. In a running gait the lift-off of stance n and the
touch-down of stance n+1 fall in one servo period, so the planner plans from
that touch-down either before or after the answer to stance n arrives: two
lockstep runs of one course drift apart, and a loaded machine steers the
robot later than a quiet one.

:class:`CommandGate` removes that race. With ``await_answer`` set, a
touch-down that comes after a closed stance (a lift-off paired with its
touch-down, as leg_odometry pairs them) is held, and every event after it in
order, until a command stamped at or after that lift-off has come. The
planner then plans it with the answer, whatever the message timing. In
lockstep the bridge waits for the plans meanwhile, so the robot does not move
on; a wait longer than ``timeout`` (wall time, checked by the caller, and
counted only while a command source is matched) lets the events go with the
last command.

Only for lockstep simulation: on the robot nothing the gait needs may wait
for DDS, so the planner plans at once (``await_answer`` false, the default).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any, Deque, Dict, List, Optional, Tuple

from lls_control.contact_events import EventKind, LegEvent
from lls_control.knobs import knob

#: a command stamped this little before the awaited lift-off still answers it [s]: the stamps pass through
#: float seconds and (sec, nanosec) on the way
STAMP_TOLERANCE = 1e-6


@dataclass(frozen=True)
class CommandGateParams:
    """await_answer: hold each touch-down until the command answering the stance closed before it has come;
    timeout [s wall]: then plan with the last command."""

    await_answer: bool = knob(False, 'lockstep with a path follower only: plan each touch-down once the '
                              '/cmd_vel answering the stance closed before it (stamped with that stance\'s '
                              '/odom) has come')
    timeout: float = knob(2.0, 'a touch-down held this long (wall time) is planned with the last /cmd_vel [s]',
                          0.01, 600.0)


class CommandGate:
    """Gait events in, the events to plan now out, in their order (see the module)."""

    def __init__(self, params: CommandGateParams = CommandGateParams()):
        self.params = params
        self._held: Deque[Tuple[LegEvent, Any, float]] = deque()   # (event, the caller's payload, wall time it came)
        self._open: Dict[str, int] = {}                  # side -> step index of its stance under way
        self._awaited: Optional[float] = None            # lift-off time whose answer the next touch-down needs
        self._answered = float('-inf')                   # the newest command's stamp [s]
        self._head_counted = False                       # the held touch-down at the head is in ``holds``
        self.holds = 0                                   # touch-downs held for their answer
        self.timeouts = 0                                # holds let go without it

    @property
    def awaited(self) -> Optional[float]:
        """The lift-off time a held touch-down waits for an answer to, or None when nothing is held."""
        return self._awaited if self._held else None

    def offer(self, event: LegEvent, payload: Any, now: float) -> List[Any]:
        """A gait event (with ``payload``, returned when it may be planned) at wall time ``now`` [s]: the
        payloads to plan now, in order."""
        self._held.append((event, payload, now))
        return self._drain()

    def on_command(self, stamp: float) -> List[Any]:
        """A command stamped ``stamp`` [s] has come: the payloads it lets go, in order."""
        self._answered = max(self._answered, stamp)
        return self._drain()

    def expire(self, now: float, answerable: bool = True) -> List[Any]:
        """At wall time ``now`` [s]: the held payloads, if the touch-down at their head has waited ``timeout``
        while ``answerable``; else none.

        ``answerable``: a command source is matched to the caller now. While none is, the hold's clock
        does not run: no answer can have been lost, it comes once the source's writer is matched (a
        source that re-sends its last answer, as the path follower does, then answers at once). On a
        loaded machine that match can come seconds after the source itself saw the planner.
        """
        if not self._held:
            return []
        if not answerable:
            event, payload, _ = self._held[0]
            self._held[0] = (event, payload, now)
            return []
        if now - self._held[0][2] < self.params.timeout:
            return []
        self.timeouts += 1
        self._answered = max(self._answered, self._awaited)
        return self._drain()

    def _drain(self) -> List[Any]:
        out = []
        while self._held:
            event, payload, _ = self._held[0]
            touchdown = event.kind == EventKind.TOUCHDOWN
            if touchdown and self._waiting():
                if not self._head_counted:
                    self.holds += 1
                    self._head_counted = True
                break
            self._held.popleft()
            self._head_counted = False
            self._note(event, touchdown)
            out.append(payload)
        return out

    def _waiting(self) -> bool:
        return (self.params.await_answer and self._awaited is not None
                and self._answered < self._awaited - STAMP_TOLERANCE)

    def _note(self, event: LegEvent, touchdown: bool) -> None:
        if touchdown:
            self._open[event.side] = event.step_index
        elif self._open.get(event.side) == event.step_index:
            del self._open[event.side]
            self._awaited = event.time

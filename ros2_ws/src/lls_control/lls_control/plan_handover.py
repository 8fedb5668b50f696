"""When a host's plans reach the servo: a fixed delay after the event they answer (deterministic hand-over).

At the touch-down of stance n the host makes the stance and swing plans of
stance n+1 for the other leg (eqs. 2-4). On the robot they reach the board a
few milliseconds later, whatever the middleware does. A host that steps the
robot itself (the lockstep bridge, the standalone loop) fixes that delay to
``delay_periods`` control periods, so the gait does not depend on how fast
the messages travel: :class:`PlanHandover` holds each expected plan until
its period and says which are still missing then (the lockstep bridge
waits for those; the standalone loop has them at once).

Only the plans an event asks for are held; any other plan (the initial
ones, a re-send of a plan already handed over) passes at once: the servo
ignores an identical re-send and refuses an old one.
"""
from __future__ import annotations

from typing import Dict, Iterable, List, Optional, Tuple

from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import other_side
from lls_control.leg_plans import Plan, StancePlan

#: Default hand-over delay [control periods, 1 ms]: about what the robot's host takes from a touch-down
#: to the plans at the board (four rclpy hops and the serial link, 5-15 ms measured here), so lockstep
#: runs see the latency a real run does; short against the ~110 ms swing a swing plan re-targets.
#: (20 ms slowed the recovery from a lateral push: 8 % off the steady heading 10 strides after it.)
DEFAULT_DELAY_PERIODS = 10

Key = Tuple[str, str, int]      # ('stance' | 'swing', side, step index)


def plan_key(plan: Plan) -> Key:
    return ('stance' if isinstance(plan, StancePlan) else 'swing', plan.side, plan.step_index)


class PlanHandover:
    """Expected plans by key, each due ``delay_periods`` after the period of its event."""

    def __init__(self, delay_periods: int = DEFAULT_DELAY_PERIODS):
        if not (isinstance(delay_periods, int) and delay_periods >= 0):
            raise ValueError(f'delay_periods must be an integer >= 0, got {delay_periods!r}')
        self.delay = delay_periods
        self.due: Dict[Key, int] = {}              # expected key -> period it is due in
        self.held: Dict[Key, Plan] = {}            # arrived, not handed over yet

    def expect(self, period: int, events: Iterable[LegEvent]) -> None:
        """The events of ``period``: each touch-down of stance n asks for the other leg's plans of n+1."""
        for e in events:
            if e.kind == EventKind.TOUCHDOWN:
                side, step = other_side(e.side), e.step_index + 1
                for kind in ('stance', 'swing'):
                    self.due.setdefault((kind, side, step), period + self.delay)

    def offer(self, plan: Plan) -> Optional[Plan]:
        """A plan from the host: None if it is held for its period, else the plan to hand over now."""
        key = plan_key(plan)
        if key in self.due:
            self.held[key] = plan                  # the newest version counts
            return None
        return plan

    def release(self, period: int) -> Tuple[List[Plan], List[Key]]:
        """(plans to hand over in ``period``, keys due by then that have not arrived)."""
        plans, missing = [], []
        if not self.due:
            return plans, missing
        for key, due in sorted(self.due.items(), key=lambda kv: kv[1]):
            if due > period:
                continue
            if key in self.held:
                plans.append(self.held.pop(key))
                del self.due[key]
            else:
                missing.append(key)
        return plans, missing

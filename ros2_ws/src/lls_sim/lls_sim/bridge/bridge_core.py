"""The bridge without ROS: arming, safe stop, plan hand-over and stepping over a Backend.

The 1 kHz servo runs in the backend (the board, or GaitServo beside the
physics). :class:`BridgeCore` is the host side of it, with the time passed in:

* **Plans.** :meth:`on_plan` hands each plan from a source (the
  crank_controller's stance plans, the swing_controller's swing plans) to the
  backend and notes that the source is alive.
* **Arming.** :meth:`arm` drives the motors once every source has sent plans
  for both legs; :meth:`disarm` stops them; a safe stop is a disarm that
  says why and waits for a new arm.
* **Supervision (real time).** :meth:`supervise`, called every few tens of
  ms: a source silent for ``source_timeout`` of the robot's clock, a lost
  link or a board fault is a safe stop that names the cause; while all is
  well it feeds the board's host watchdog (:meth:`Backend.keepalive`), so a
  dead bridge stops the motors within the board's watchdog time.
* **Lockstep (simulation).** :meth:`step_lockstep` steps the physics and
  the servo period after period and stops only where the graph's answer is
  needed: the other leg's stance and swing plans of stance n+1, which the
  planner makes from the touch-down of stance n, are handed to the servo
  ``plan_delay`` periods after that touch-down (lls_control.plan_handover),
  and the stepping waits there if they have not come yet. A plan thus takes
  effect a fixed time after the event it answers, whatever the message
  timing: two runs give the same gait, and the standalone loop (the same
  hand-over) too. A wait longer than ``lockstep_timeout`` names the late
  source.
* **Real time.** The backend paces itself: the board, or the simulated
  board in a process of its own (lls_sim.mujoco_model.simulated_board); the core
  only hands plans over and supervises.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, Optional, Set, Tuple

from lls_control.leg_plans import Plan, StancePlan
from lls_control.plan_handover import DEFAULT_DELAY_PERIODS, PlanHandover
from lls_sim.bridge.backend import Backend, BackendError, SteppedBackend

SIDES = ('left', 'right')


@dataclass(frozen=True)
class BridgeParams:
    """lockstep: step the sim only as the graph answers (else real time); the plan sources' names;
    source_timeout [s of robot time]: real-time silence of a source that is a safe stop;
    lockstep_timeout [s wall]: a lockstep wait after which the late source is named;
    control_period [s]; plan_delay: lockstep hand-over delay of an event's plans [periods]."""

    lockstep: bool = True
    stance_source: str = 'crank_controller'
    swing_source: str = 'swing_controller'
    source_timeout: float = 0.5
    lockstep_timeout: float = 2.0
    control_period: float = 0.001
    plan_delay: int = DEFAULT_DELAY_PERIODS

    def __post_init__(self) -> None:
        for name in ('source_timeout', 'lockstep_timeout', 'control_period'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'BridgeParams.{name} must be > 0 s, got {value!r}')
        if self.stance_source == self.swing_source:
            raise ValueError('BridgeParams: the stance and swing plan sources must be two nodes')

    @property
    def sources(self) -> Tuple[str, str]:
        return (self.stance_source, self.swing_source)


class BridgeCore:
    """Host-side orchestration of one backend; ``log(level, text)`` reports what happens."""

    def __init__(self, backend: Backend, params: BridgeParams = BridgeParams(),
                 log: Callable[[str, str], None] = lambda level, text: None):
        if params.lockstep and not isinstance(backend, SteppedBackend):
            raise BackendError('lockstep needs a backend the host steps: this one runs in real time')
        self.backend = backend
        self.params = params
        self.log = log
        self.state = 'disarmed'                 # disarmed | armed | safe_stop
        self.stop_reason = ''
        self.heard_at: Dict[str, Optional[float]] = {s: None for s in params.sources}   # robot time
        self.plan_legs: Dict[str, Set[str]] = {s: set() for s in params.sources}
        self.plans_received: Dict[str, int] = {s: 0 for s in params.sources}
        self.handover = PlanHandover(params.plan_delay)
        self.period = 0                         # lockstep: index of the period under way
        self.period_begun = False
        self.waiting: Optional[Set[Tuple[str, str, int]]] = None
        self.wait_started = 0.0
        self.wait_reported = 0.0
        self.waits = 0
        self.waited = 0.0                       # wall time spent waiting for plans [s]
        self.periods = 0
        self.armed_wall: Optional[float] = None
        self.armed_robot = 0.0

    # ------------------------------------------------------------------ plans
    def source_of(self, plan: Plan) -> str:
        return self.params.stance_source if isinstance(plan, StancePlan) else self.params.swing_source

    def on_plan(self, plan: Plan) -> None:
        """A plan from its source: to the backend; the source is alive."""
        source = self.source_of(plan)
        self.heard_at[source] = self.backend.time
        self.plans_received[source] += 1
        self.plan_legs[source].add(plan.side)
        if self.params.lockstep:
            plan = self.handover.offer(plan)        # held until its period
        if plan is not None:
            self.backend.load_plan(plan)

    def missing_sources(self) -> list:
        """Sources that have not sent plans for both legs yet."""
        return [s for s in self.params.sources if self.plan_legs[s] != set(SIDES)]

    # ------------------------------------------------------------------ arming
    def arm(self, now: float) -> None:
        """Drive the motors (BackendError: not ready, or the board refused, with the reason)."""
        missing = self.missing_sources()
        if missing:
            raise BackendError(f'not ready: no plans for both legs yet from {", ".join(missing)}')
        self.backend.arm()
        self.state = 'armed'
        self.stop_reason = ''
        self.armed_wall = now
        self.armed_robot = self.backend.time
        for s in self.params.sources:
            self.heard_at[s] = self.backend.time     # silence is counted from the arming
        self.log('info', 'armed: the servo drives the motors on the controllers\' plans')

    def disarm(self, reason: str, safe_stop: bool = False) -> None:
        """Motors at zero torque; a safe stop says why and waits for a new arm."""
        was = self.state
        self.backend.disarm()
        self.state = 'safe_stop' if safe_stop else 'disarmed'
        self.stop_reason = reason
        self.waiting = None
        if safe_stop or was == 'armed':
            self.log('error' if safe_stop else 'info', f'motors at zero torque ({reason})')

    # ------------------------------------------------------------------ supervision
    def silent_sources(self) -> list:
        now = self.backend.time
        return [s for s, t in self.heard_at.items() if t is not None and now - t > self.params.source_timeout]

    def supervise(self, now: float) -> None:
        """Real time: safe stop on a silent source, a lost link or a board fault; else feed the watchdog."""
        if self.state == 'armed':
            if not self.backend.link_up:
                self.disarm('link to the board lost: safe stop, call ~/arm once it is back', safe_stop=True)
            elif self.backend.fault:
                self.disarm(f'{self.backend.fault}: safe stop, call ~/arm to re-arm', safe_stop=True)
            elif not self.params.lockstep:
                silent = self.silent_sources()
                if silent:
                    self.disarm(f'no plans from {", ".join(silent)} for '
                                f'{self.params.source_timeout:g} s: safe stop, call ~/arm to re-arm',
                                safe_stop=True)
        self.backend.keepalive()      # the bridge is alive: the board's host watchdog is fed

    # ------------------------------------------------------------------ lockstep
    def _source_of_kind(self, kind: str) -> str:
        return self.params.stance_source if kind == 'stance' else self.params.swing_source

    def step_lockstep(self, now: float, max_periods: int = 20) -> int:
        """Step up to ``max_periods`` periods; periods stepped.

        Stops early to wait for plans that are due, and after a period with events, so that the
        caller publishes them at once: the graph makes their plans while the next periods, up to
        the hand-over, are stepped. The periods before the next hand-over run in the backend
        (:meth:`SteppedBackend.run_periods`: in C for MuJoCo); the hand-over's period and an event's are
        finished here.
        """
        stepped = 0
        events = ()
        while stepped < max_periods and self.state == 'armed' and not events:
            if not self.period_begun:
                free = self._periods_before_handover(max_periods - stepped)
                if free > 0:
                    ran, events = self.backend.run_periods(free)
                    self._count_periods(ran)
                    stepped += ran
                    if not events:
                        continue        # at the hand-over's period or at max_periods
                else:
                    events = self.backend.begin_period()
                self.handover.expect(self.period, events)
                self.period_begun = True
            if not self._hand_over(now):
                return stepped
            self.backend.end_period()
            self.period_begun = False
            self._count_periods(1)
            stepped += 1
        return stepped

    def _periods_before_handover(self, limit: int) -> int:
        """How many of the next ``limit`` periods can run before the period a hand-over is due in."""
        if not self.handover.due:
            return limit
        return max(0, min(limit, min(self.handover.due.values()) - self.period))

    def _count_periods(self, n: int) -> None:
        self.period += n
        self.periods += n

    def _hand_over(self, now: float) -> bool:
        """The plans due in the period begun to the backend; False (waiting) if some have not come."""
        plans, missing = self.handover.release(self.period) if self.handover.due else ((), ())
        for plan in plans:
            self.backend.load_plan(plan)
        if missing:
            waiting = {(self._source_of_kind(kind), side, step) for kind, side, step in missing}
            if self.waiting is None:
                self.waiting, self.wait_started, self.wait_reported = waiting, now, now
                self.waits += 1
            self.waiting = waiting
            self._report_wait(now)
            return False
        if self.waiting is not None:
            self.waited += now - self.wait_started
            self.waiting = None
        return True

    def _report_wait(self, now: float) -> None:
        if now - self.wait_reported < self.params.lockstep_timeout:
            return
        self.wait_reported = now
        late = sorted({source for source, _, _ in self.waiting})
        what = ', '.join(f'{side} stance {step}' for _, side, step in sorted(self.waiting))
        self.log('error', f'lockstep: late node(s) {", ".join(late)}: no plan for {what} after '
                          f'{now - self.wait_started:.1f} s (t={self.backend.time:.3f} s)')

    def late_sources(self) -> list:
        return sorted({source for source, _, _ in self.waiting}) if self.waiting else []

    # ------------------------------------------------------------------ health
    def health(self, now: float) -> Dict[str, str]:
        wall = now - self.armed_wall if self.armed_wall is not None else 0.0
        rtf = (self.backend.time - self.armed_robot) / wall if wall > 0 else 0.0
        out = {'state': self.state, 'stepping': 'lockstep' if self.params.lockstep else 'realtime',
               'stop_reason': self.stop_reason, 'periods': str(self.periods), 'periods_late': '0',
               'real_time_factor': f'{rtf:.3f}', 'time': f'{self.backend.time:.4f}',
               'lockstep_waits': str(self.waits), 'lockstep_waited_s': f'{self.waited:.3f}',
               'silent_sources': ','.join(self.silent_sources()),
               'late_sources': ','.join(self.late_sources())}
        out.update({f'plans_from_{s}': str(n) for s, n in self.plans_received.items()})
        out.update(self.backend.health())
        return out

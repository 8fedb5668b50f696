"""The host's gait control over the serial board without ROS: the GaitController at stride rate.

The 1 kHz loop runs on the board (its leg servo). The host does what the node
graph does, on the same objects:

    backend.poll() --contact events--> GaitController (GaitPlanner + plan making) --plans--> backend.load_plan()
    every 20 ms, while healthy: backend.keepalive()  (HEARTBEAT: the board's host watchdog)

:class:`HostLoop` is that exchange as a pure step (the time passed in);
:func:`run_host_loop` drives it from the wall clock; ``main`` is the
command-line hardware-in-the-loop check (board or emulator) and the
benchmark's host.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional

from lls_control.contact_events import LegEvent
from lls_control.controller_config import ControllerConfig
from lls_control.gait_controller import GaitController
from lls_control.gait_table import GaitTable
from lls_control.leg_plans import Plan
from lls_description.leg_geometry import LegGeometry
from lls_sim.bridge.backend import Backend, PlanRefusal


@dataclass(frozen=True)
class HostLoopParams:
    """keepalive_period [s]: HEARTBEAT period (the board's watchdog is 10x longer); step_period [s]:
    how often the loop polls the backend (plans go out at most this late after their event)."""

    keepalive_period: float = 0.02
    step_period: float = 0.002

    def __post_init__(self) -> None:
        if not (self.keepalive_period > 0 and self.step_period > 0):
            raise ValueError(f'HostLoopParams: keepalive_period = {self.keepalive_period} s and step_period = '
                             f'{self.step_period} s must be > 0')


@dataclass
class HostLoop:
    """Events in, plans out, keepalive on time: one :meth:`step` per wake-up."""

    backend: Backend
    controller: GaitController
    params: HostLoopParams = field(default_factory=HostLoopParams)

    def __post_init__(self) -> None:
        self.events: List[LegEvent] = []
        self.plans: List[Plan] = []
        self.refusals: List[PlanRefusal] = []
        self.samples = 0
        self._next_keepalive = None

    def start(self, now: float) -> None:
        """Load both legs' step-0 plans and feed the watchdog (then the caller arms)."""
        for stance, swing in self.controller.initial_plans().values():
            self._load(stance)
            self._load(swing)
        self.backend.keepalive()
        self._next_keepalive = now + self.params.keepalive_period

    def _load(self, plan: Plan) -> None:
        self.plans.append(plan)
        self.backend.load_plan(plan)

    def step(self, now: float) -> None:
        update = self.backend.poll()
        self.samples += len(update.samples)
        self.refusals.extend(update.refusals)
        for event in update.events:
            self.events.append(event)
            for plan in self.controller.on_event(event):
                self._load(plan)
        if self._next_keepalive is None or now >= self._next_keepalive:
            self.backend.keepalive()
            self._next_keepalive = now + self.params.keepalive_period


def run_host_loop(backend: Backend, controller: GaitController, duration: float,
                  params: HostLoopParams = HostLoopParams(), clock: Callable[[], float] = time.monotonic,
                  sleep: Callable[[float], None] = time.sleep, board_duration: Optional[float] = None) -> HostLoop:
    """Load the plans, arm, and run for ``duration`` [s of ``clock``] (or ``board_duration`` [s of the
    board's clock], whichever ends first) or until disarmed or the link is down."""
    loop = HostLoop(backend, controller, params)
    start = clock()
    loop.start(start)
    backend.arm()
    board_start = backend.time
    while (clock() - start < duration and backend.armed and backend.link_up
           and (board_duration is None or backend.time - board_start < board_duration)):
        loop.step(clock())
        sleep(params.step_period)
    loop.step(clock())
    return loop


def main(argv=None) -> int:
    """``python -m lls_sim.bridge.host_loop PORT [--speed V] [--duration S]``: run, print the result as JSON."""
    import argparse
    import json

    from lls_sim.bridge.host_session import SessionParams
    from lls_sim.bridge.backend import BackendError
    from lls_sim.bridge.serial_backend import SerialBackend

    ap = argparse.ArgumentParser(prog='host_loop', description=main.__doc__)
    ap.add_argument('port')
    ap.add_argument('--speed', type=float, default=1.0)
    ap.add_argument('--duration', type=float, default=20.0, help='wall seconds')
    ap.add_argument('--board-duration', type=float, help='stop after this many seconds of the board\'s clock')
    ap.add_argument('--watchdog', type=float, default=SessionParams().watchdog,
                    help='the board\'s host watchdog [s] (CONFIG)')
    args = ap.parse_args(argv)
    gait = GaitTable.default().lookup(args.speed)
    config = ControllerConfig()
    try:
        backend = SerialBackend(args.port, config.servo_config(LegGeometry.of_robot(), gait),
                                params=SessionParams(watchdog=args.watchdog))
    except BackendError as err:
        print(f'host_loop: {err}')
        return 1
    try:
        try:
            loop = run_host_loop(backend, config.gait_controller(gait), args.duration,
                                 board_duration=args.board_duration)
        except BackendError as err:
            print(f'host_loop: {err}')
            return 1
        result = {**backend.health(), 'armed': backend.armed, 'board_seconds': backend.time, 'link_up': backend.link_up, 'fault': backend.fault,
                  'events': len(loop.events), 'plans': len(loop.plans), 'samples': loop.samples,
                  'refusals': [f'{type(r.plan).__name__} {r.plan.side} {r.plan.step_index}: {r.reason.value}'
                               for r in loop.refusals]}
    finally:
        backend.close()
    print(json.dumps(result))
    return 0 if result['armed'] else 1


if __name__ == '__main__':
    raise SystemExit(main())

"""The standalone closed loop: the lockstep bridge's wiring, without ROS.

:class:`SimLoop` is the same three pieces the node graph runs in lockstep,
wired the same way, in one process::

    MujocoBackend (RobotSim + the board firmware's C servo, 1 kHz, periods in C)
        --events--> GaitController (the host's planner: the nodes' pure cores)
        --plans--> BridgeCore (lockstep hand-over, plan_delay periods after the event)
        --> MujocoBackend

The host answers each event at once, so the bridge core never waits; the
plans still take effect ``plan_delay`` periods after their event
(lls_control.plan_handover), as in a lockstep run of the graph, so the
standalone runner, the trials and the graph give the same gait. The loop
returns to Python only for events, hand-overs and the caller's stops (a
period count, a robot time, fall checks).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from lls_control.brake_plan import BrakePlanTable
from lls_control.contact_events import LegEvent
from lls_control.controller_config import ControllerConfig
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.plan_handover import DEFAULT_DELAY_PERIODS
from lls_sim.bridge.bridge_core import BridgeCore, BridgeParams

from .mujoco_backend import BackendSnapshot, MujocoBackend
from .robot_sim import RobotSim

#: a period count no run reaches (no fall checks, no period limit)
NEVER = 2**62
#: why :meth:`SimLoop.advance` returned
STOP, EVENTS, CHECK = "stop", "events", "check"


class SimLoop:
    """RobotSim + the board's servo (MujocoBackend) + the host's GaitController, joined by BridgeCore in
    lockstep; ``sim`` starts on ``gait`` with ``stance`` planted, the host's step-0 plans loaded."""

    def __init__(self, sim: RobotSim, gait: GaitPoint, config: ControllerConfig = ControllerConfig(),
                 stance: str = "left", plan_delay: int = DEFAULT_DELAY_PERIODS,
                 table: Optional[GaitTable] = None, commanded: Optional[float] = None,
                 brake_plans: Optional[BrakePlanTable] = None):
        self.gait = gait
        self.config = config
        self.host = config.gait_controller(gait, table, sim.design.leg_geometry(), commanded, brake_plans)
        plans = self.host.initial_plans()
        self.backend = MujocoBackend(gait.speed, seed=None, sim=sim, controllers=config, sample_decimation=None,
                                     gait=gait, stance=stance, initial_plans=plans)
        self.core = BridgeCore(self.backend, BridgeParams(lockstep=True, plan_delay=plan_delay))
        for stance_plan, swing_plan in plans.values():      # as the plan sources send them at start
            self.core.on_plan(stance_plan)
            self.core.on_plan(swing_plan)
        self.core.arm(0.0)
        self.events: List[LegEvent] = []

    @property
    def sim(self) -> RobotSim:
        return self.backend.sim

    @property
    def servo(self):
        """The board's servo (lls_board.leg_servo.GaitServo)."""
        return self.backend.servo

    @property
    def period(self) -> int:
        """Control periods finished."""
        return self.backend.period

    def tick(self) -> List[LegEvent]:
        """One 1 ms control period; the events it sensed, answered by the host."""
        self._step(1)
        return self._answer()

    def advance(self, stop_period: int, stop_time: float = math.inf, check_every: int = NEVER,
                check_phase: int = 0) -> str:
        """Periods until the caller is needed: STOP (period ``stop_period`` finished, or the robot's time
        reached ``stop_time``: no period begun at or after it), EVENTS (a period with events finished,
        the host has answered them) or CHECK (a period finished after which
        period % check_every == check_phase, for the caller's fall checks)."""
        dt = self.sim.design.numerics.control_dt
        while self.period < stop_period and self.sim.time < stop_time:
            to_check = (check_phase - self.period) % check_every or check_every
            limit = min(stop_period - self.period, to_check)
            if stop_time < math.inf:        # in bulk to a period before stop_time, then one at a time
                limit = min(limit, max(1, int((stop_time - self.sim.time) / dt) - 1))
            self._step(limit)
            if self._answer():
                return EVENTS
            if self.period % check_every == check_phase % check_every:
                return CHECK
        return STOP

    def run_until(self, stop_period: int) -> None:
        """Periods until ``stop_period`` is finished, the host answering (no fall checks)."""
        while self.advance(stop_period) != STOP:
            pass

    def _step(self, periods: int) -> None:
        if self.core.step_lockstep(0.0, max_periods=periods) == 0:
            raise RuntimeError(f"the loop stalled at period {self.period}: no plan for "
                               f"{sorted(self.core.waiting or ())} from the host")

    def _answer(self) -> List[LegEvent]:
        """The host's plans for the events that came, to the bridge core (held to their period)."""
        events = self.backend.poll().events
        for event in events:
            for plan in self.host.on_event(event):
                self.core.on_plan(plan)
        self.events.extend(events)
        return list(events)

    def references(self) -> np.ndarray:
        return np.array(self.servo.references(self.sim.time))

    def snapshot(self) -> "LoopSnapshot":
        """The whole loop's state now, between periods (the backend, the host's planner, the core's
        hand-over): :meth:`restore` makes this loop go on from here as it would have, to the bit. Sweeps
        that share a start run it once (lls_sim.basin.mujoco_trial)."""
        core = self.core
        host = copy.deepcopy({"host": self.host, "handover": core.handover, "events": self.events,
                              "period": core.period, "periods": core.periods})
        return LoopSnapshot(self.backend.snapshot(), host)

    def restore(self, snap: "LoopSnapshot") -> None:
        """Back to :meth:`snapshot` ``snap`` of this loop."""
        self.backend.restore(snap.backend)
        host = copy.deepcopy(snap.host)
        self.host, self.events = host["host"], host["events"]
        self.core.handover, self.core.period, self.core.periods = host["handover"], host["period"], host["periods"]


@dataclass(frozen=True)
class LoopSnapshot:
    """A SimLoop's state between two periods (:meth:`SimLoop.snapshot`); restores into that loop."""

    backend: BackendSnapshot
    host: dict               # deep copies of the host's planner, the core's hand-over and the events so far

"""One perturbation of the MuJoCo robot running at a commanded speed: recovered or not.

The robot runs ``settle`` s on the closed loop (the speed loop on its odometry, the
robot's gains), is pushed at the requested phase of the next stride, and runs
``recovery`` s more. It has recovered if it did not fall (lls_sim.mujoco_model.runner.check_physical)
and its speed over the last two strides is within ``tolerance`` of its speed over the
two strides before the push. Its heading may have changed: nothing the robot senses
without a gyro holds it, and the gait does not try to.

Every trial at one speed starts the same way: the settling run and the touch-down the push
is timed from do not depend on the push. So that start is run once per process and speed
(:func:`settled_gait`, a :meth:`SimLoop.snapshot`), and each trial restores it and runs on:
the same result, to the bit, as a trial run from t = 0 (test_basin.py), for 4 s of robot time
per trial instead of 7.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from lls_control.contact_events import EventKind
from lls_control.controller_config import ControllerConfig
from lls_control.gait_planner import initial_gait
from lls_control.gait_table import GaitTable

from ..mujoco_model.robot_sim import RobotSim
from ..mujoco_model.runner import check_physical
from ..mujoco_model.sim_loop import LoopSnapshot, SimLoop
from .perturbation import PUSH_DURATION, Perturbation

#: the fall checks' period [control periods]
CHECK_EVERY = 50
NO_PERIOD_LIMIT = 2**62


@dataclass(frozen=True)
class TrialSpec:
    speed: float
    perturbation: Perturbation
    seed: int = 0
    settle: float = 3.0
    recovery: float = 4.0
    tolerance: float = 0.05


@dataclass(frozen=True)
class TrialResult:
    recovered: bool
    reason: str             # '' if recovered; the fall, or the speed that was not regained
    speed_before: float
    speed_after: float


def _push(sim: RobotSim, p: Perturbation) -> None:
    d = sim.data
    if p.kind == "yaw":
        sim.push((0.0, 0.0), PUSH_DURATION, torque=p.size / PUSH_DURATION)
        return
    f = p.size / PUSH_DURATION
    if p.kind == "lateral":
        yaw = float(d.qpos[2])
        sim.push((-f * math.sin(yaw), f * math.cos(yaw)), PUSH_DURATION)
    else:
        vx, vy = float(d.qvel[0]), float(d.qvel[1])
        v = math.hypot(vx, vy)
        sim.push((f * vx / v, f * vy / v), PUSH_DURATION)


def _speed(marks: list) -> float:
    """Mean speed between the first and the last (t, x, y) of ``marks``."""
    (t0, x0, y0), (t1, x1, y1) = marks[0], marks[-1]
    return math.hypot(x1 - x0, y1 - y0) / (t1 - t0)


@dataclass(frozen=True)
class SettledGait:
    """The shared start of a speed's trials: the loop just after the left touch-down the push is
    timed from (the first at or after ``settle`` s with two strides before it), or the fall before."""

    loop: SimLoop
    snapshot: LoopSnapshot
    marks: tuple            # (t, x, y) at each left touch-down so far
    last_event: float       # [s] the last leg event's period
    failure: str            # '' or why the robot fell while settling

    @property
    def touchdown(self) -> float:
        return self.marks[-1][0]

    @property
    def stride(self) -> float:
        return self.marks[-1][0] - self.marks[-2][0]


def _host_turn(loop: SimLoop, stop_time: float) -> list:
    """Whole periods in C until the host has answered events, a fall check is due or ``stop_time``:
    the events (none if the loop stopped otherwise)."""
    before = len(loop.events)
    loop.advance(NO_PERIOD_LIMIT, stop_time, CHECK_EVERY, 0)
    return loop.events[before:]


def _mark_left_touchdowns(events: list, loop: SimLoop, marks: list) -> bool:
    """Add (t, x, y) of each left touch-down in ``events`` to ``marks``; whether there was one."""
    found = False
    for e in events:
        if e.kind == EventKind.TOUCHDOWN and e.side == "left":
            x, y = (float(v) for v in loop.sim.data.qpos[:2])
            marks.append((e.time, x, y))
            found = True
    return found


def _settle(speed: float, seed: int, settle: float) -> SettledGait:
    """Run the closed loop at ``speed`` until the touch-down the push is timed from."""
    table = GaitTable.default()
    config = ControllerConfig()
    loop = SimLoop(RobotSim(seed=seed), initial_gait(table, speed, config.speed_loop), config, table=table,
                   commanded=speed)
    marks, last_event = [], 0.0
    while True:
        events = _host_turn(loop, math.inf)
        if events:
            last_event = loop.sim.time
            if _mark_left_touchdowns(events, loop, marks) and marks[-1][0] >= settle and len(marks) >= 3:
                return SettledGait(loop, loop.snapshot(), tuple(marks), last_event, "")
        if loop.period % CHECK_EVERY == 0:
            failure = check_physical(loop.sim, last_event)
            if failure:
                return SettledGait(loop, loop.snapshot(), tuple(marks), last_event, failure)


@functools.lru_cache(maxsize=8)
def settled_gait(speed: float, seed: int, settle: float) -> SettledGait:
    """:func:`_settle`, once per process and arguments (a trial restores its snapshot and runs on)."""
    return _settle(speed, seed, settle)


def recover(spec: TrialSpec, start: SettledGait) -> TrialResult:
    """From ``start`` (restored), the push at its phase of the stride, and ``spec.recovery`` s more."""
    if start.failure:
        return TrialResult(False, start.failure, math.nan, math.nan)
    loop = start.loop
    loop.restore(start.snapshot)
    sim, marks, last_event = loop.sim, list(start.marks), start.last_event
    push_at = start.touchdown + spec.perturbation.phase * start.stride
    end = push_at + spec.recovery
    pushed_mark = None
    while True:
        # the rest of the period the host answered: the push when due, the fall checks
        if pushed_mark is None and sim.time >= push_at:
            _push(sim, spec.perturbation)
            pushed_mark = len(marks)
        if loop.period % CHECK_EVERY == 0:
            failure = check_physical(sim, last_event)
            if failure:
                return TrialResult(False, failure, math.nan, math.nan)
        if sim.time >= end:
            break
        events = _host_turn(loop, min(end, push_at if pushed_mark is None else math.inf))
        if events:
            last_event = sim.time
            _mark_left_touchdowns(events, loop, marks)
    before = _speed(marks[pushed_mark - 3:pushed_mark])
    after = _speed(marks[-3:])
    if abs(after / before - 1.0) > spec.tolerance:
        return TrialResult(False, f"speed {after:.3f} m/s after, {before:.3f} before", before, after)
    return TrialResult(True, "", before, after)


def run_trial(spec: TrialSpec) -> TrialResult:
    """One trial: the speed's settled start (run once per process), then :func:`recover`."""
    return recover(spec, settled_gait(spec.speed, spec.seed, spec.settle))

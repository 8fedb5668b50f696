"""One perturbation of the MuJoCo robot running at a commanded speed: recovered or not.

The robot runs ``settle`` s on the closed loop (the speed loop on its odometry, the
robot's gains), is pushed at the requested phase of the next stride, and runs
``recovery`` s more. It has recovered if it did not fall (lls_sim.mujoco_model.runner.check_physical)
and its speed over the last two strides is within ``tolerance`` of its speed over the
two strides before the push. Its heading may have changed: nothing the robot senses
without a gyro holds it, and the gait does not try to.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.contact_events import EventKind
from lls_control.gait_planner import initial_gait
from lls_control.gait_table import GaitTable
from lls_plant import plant_library as pl

from ..mujoco_model.robot_sim import RobotSim
from ..mujoco_model.runner import ClosedLoop, ControllerConfig, check_physical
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


def run_trial(spec: TrialSpec) -> TrialResult:
    table = GaitTable.default()
    config = ControllerConfig()
    sim = RobotSim(seed=spec.seed)
    loop = ClosedLoop(sim, initial_gait(table, spec.speed, config.speed_loop), config, table=table,
                      commanded=spec.speed)
    marks = []                  # (t, x, y) at each left touch-down
    push_at = end = math.inf
    pushed_mark = None
    last_event = 0.0
    while sim.time < end:
        # Whole periods in C until the host is needed (an event, a plan due) or the push or the end;
        # then what a period of this loop does in Python, in the same order.
        stop_time = min(end, push_at if pushed_mark is None else math.inf)
        status = loop.advance(NO_PERIOD_LIMIT, stop_time, CHECK_EVERY, 0)
        handover = status == pl.STOP and sim.time < stop_time
        events = loop.tick() if status == pl.EVENTS or handover else []
        if events:
            last_event = sim.time
            for e in events:
                if e.kind == EventKind.TOUCHDOWN and e.side == "left":
                    x, y = (float(v) for v in sim.data.qpos[:2])
                    marks.append((e.time, x, y))
                    if math.isinf(push_at) and e.time >= spec.settle and len(marks) >= 3:
                        stride = marks[-1][0] - marks[-2][0]
                        push_at = e.time + spec.perturbation.phase * stride
                        end = push_at + spec.recovery
        if pushed_mark is None and sim.time >= push_at:
            _push(sim, spec.perturbation)
            pushed_mark = len(marks)
        if loop.period % CHECK_EVERY == 0:
            failure = check_physical(sim, last_event)
            if failure:
                return TrialResult(False, failure, math.nan, math.nan)
    before = _speed(marks[pushed_mark - 3:pushed_mark])
    after = _speed(marks[-3:])
    if abs(after / before - 1.0) > spec.tolerance:
        return TrialResult(False, f"speed {after:.3f} m/s after, {before:.3f} before", before, after)
    return TrialResult(True, "", before, after)

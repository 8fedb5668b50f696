"""Per-step and steady-state metrics of a closed-loop run (the CSV of the runner).

A *step* is one stance (touch-down to lift-off of one leg); a *stride* is a
left and a right step.  Angles follow :mod:`lls_control.conventions`: beta^TD
and beta^LO each on their own side, the heading delta measured from the body
axis, theta the body yaw.  All from the 1 kHz ground-truth log and the
controller's contact events.
"""
from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Sequence

import numpy as np

from lls_control.contact_events import EventKind
from lls_control.conventions import hip_angle_to_leg_angle


@dataclass(frozen=True)
class StepMetrics:
    """One stance: timing, leg angles, and the body state at its touch-down."""

    step: int
    side: str
    t_td: float
    t_lo: float
    stance_time: float
    stride_period: float        # t_td(step) - t_td(step - 2); nan for the first two
    beta_td: float
    beta_lo: float
    mean_speed: float           # COM displacement over the stance / stance time
    course: float               # direction of that displacement, CCW from world +x [rad]
    speed_td: float
    delta_td: float             # heading at touch-down from the body axis [rad]
    theta_td: float             # yaw at touch-down [rad]
    theta_dot_td: float


COLUMNS = tuple(f.name for f in fields(StepMetrics))


def _at(log: dict, t: float) -> int:
    return int(min(max(np.searchsorted(log["t"], t), 0), len(log["t"]) - 1))


def step_metrics(result) -> list[StepMetrics]:
    """Steps of a :class:`.runner.RunResult` that have both a touch-down and a lift-off in the log."""
    log = result.log
    if not log or len(log["t"]) == 0:
        return []
    tds = {}
    out = []
    for e in result.events:
        if e.kind == EventKind.TOUCHDOWN:
            tds[e.step_index] = e
        elif e.step_index in tds:
            td = tds[e.step_index]
            i0, i1 = _at(log, td.time), _at(log, e.time)
            if i1 <= i0:
                continue
            dt = log["t"][i1] - log["t"][i0]
            dx, dy = log["x"][i1] - log["x"][i0], log["y"][i1] - log["y"][i0]
            vx, vy = log["vx"][i0], log["vy"][i0]
            theta = log["yaw"][i0]
            heading = math.atan2(vy, vx) - theta
            prev = tds.get(e.step_index - 2)
            out.append(StepMetrics(
                step=e.step_index, side=e.side, t_td=td.time, t_lo=e.time, stance_time=e.time - td.time,
                stride_period=(td.time - prev.time) if prev is not None else float("nan"),
                beta_td=hip_angle_to_leg_angle(td.hip_angle, e.side, "td"),
                beta_lo=hip_angle_to_leg_angle(e.hip_angle, e.side, "lo"),
                mean_speed=math.hypot(dx, dy) / dt, course=math.atan2(dy, dx),
                speed_td=math.hypot(vx, vy), delta_td=(heading + math.pi) % (2 * math.pi) - math.pi,
                theta_td=theta, theta_dot_td=log["yaw_rate"][i0],
            ))
    return out


def write_steps_csv(path, steps: Sequence[StepMetrics]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for s in steps:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in asdict(s).values()])
    return path


@dataclass(frozen=True)
class SteadyGait:
    """Averages over the last ``n_steps`` steps of a run."""

    n_steps: int
    mean_speed: float           # total COM displacement / time over those steps
    step_period: float          # mean stance time
    stride_period: float
    course: float               # direction of travel, CCW from world +x [rad]
    beta_td: float
    beta_lo: float
    theta_td_left: float        # mean yaw at left / right touch-downs (sign pattern of body rotation)
    theta_td_right: float
    theta_dot_td_left: float
    theta_dot_td_right: float
    yaw_rate: float = float("nan")     # the body's yaw change / time over those steps [rad/s], + CCW
    path_speed: float = float("nan")   # the COM's path length / time over those steps [m/s] (turning)


def steady_gait(result, n_steps: int = 20) -> SteadyGait:
    steps = step_metrics(result)[-n_steps:]
    if len(steps) < 4:
        raise ValueError(f"only {len(steps)} complete steps in the run; need >= 4")
    log = result.log
    i0, i1 = _at(log, steps[0].t_td), _at(log, steps[-1].t_lo)
    dt = log["t"][i1] - log["t"][i0]
    dx, dy = log["x"][i1] - log["x"][i0], log["y"][i1] - log["y"][i0]
    left = [s for s in steps if s.side == "left"]
    right = [s for s in steps if s.side == "right"]
    strides = [s.stride_period for s in steps if math.isfinite(s.stride_period)]
    return SteadyGait(
        n_steps=len(steps), mean_speed=math.hypot(dx, dy) / dt,
        step_period=float(np.mean([s.stance_time for s in steps])),
        stride_period=float(np.mean(strides)) if strides else float("nan"),
        course=math.atan2(dy, dx),
        beta_td=float(np.mean([s.beta_td for s in steps])), beta_lo=float(np.mean([s.beta_lo for s in steps])),
        theta_td_left=float(np.mean([s.theta_td for s in left])),
        theta_td_right=float(np.mean([s.theta_td for s in right])),
        theta_dot_td_left=float(np.mean([s.theta_dot_td for s in left])),
        theta_dot_td_right=float(np.mean([s.theta_dot_td for s in right])),
        yaw_rate=float(log["yaw"][i1] - log["yaw"][i0]) / dt,
        path_speed=float(np.sum(np.hypot(np.diff(log["x"][i0:i1 + 1]), np.diff(log["y"][i0:i1 + 1])))) / dt,
    )

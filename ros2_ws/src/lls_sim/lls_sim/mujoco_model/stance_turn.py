"""The MuJoCo robot's turn per stance against its touch-down angle, from its gyro (``lls_sim_run stance-turn``).

The leg odometry without a gyro assumes the steady gait's turn per stance at the stance's
touch-down angle (lls_control.leg_odometry.measured_stance_turn, docs/odometry.md). This is
where those numbers come from: straight runs at each speed, and for the last ``stances``
stances of each the gyro's yaw change from touch-down to lift-off (the events' yaw; magnitude:
a left stance turns left) and the touch-down angle beta^TD, averaged.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lls_control.contact_events import EventKind
from lls_control.conventions import hip_angle_to_leg_angle

from .runner import RunConfig, run


def stance_turns(result, stances: int) -> tuple:
    """(mean beta^TD [rad], mean |yaw change| [rad]) over the last ``stances`` complete stances of a run."""
    touchdowns, pairs = {}, []
    for event in result.events:
        if event.kind == EventKind.TOUCHDOWN:
            touchdowns[event.step_index] = event
        elif event.step_index in touchdowns and event.yaw is not None:
            td = touchdowns[event.step_index]
            pairs.append((hip_angle_to_leg_angle(td.hip_angle, td.side, "td"), abs(event.yaw - td.yaw)))
    if len(pairs) < stances:
        raise ValueError(f"the run gave {len(pairs)} stances with a gyro yaw, fewer than {stances}")
    beta, turn = np.mean(pairs[-stances:], axis=0)
    return float(beta), float(turn)


def measure_stance_turn(speeds: Sequence[float], duration: float = 20.0, stances: int = 40) -> list:
    """((beta^TD, turn per stance), ...) of straight runs at ``speeds`` [m/s], by increasing beta^TD."""
    points = []
    for speed in speeds:
        result = run(RunConfig(speed=float(speed), duration=duration))
        if result.failed:
            raise ValueError(f"the run at {speed:g} m/s fell ({result.failure}): no steady gait to measure")
        points.append(stance_turns(result, stances))
    return sorted(points)

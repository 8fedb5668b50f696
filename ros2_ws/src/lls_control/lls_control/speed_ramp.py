"""How fast the gait may change speed: the ramp of the gait-table speed per stance.

A step of the speed command is followed at touch-downs as a ramp of the
gait-table speed (each stance runs one gait of the table: beta_des^TD,
beta_des^LO and the eq. (1) crank speed omega): an abrupt change of omega and
beta_des makes the robot stumble. How fast the robot can follow was
measured on the MuJoCo robot (docs/speed_range.md, ``lls_sim_run steps``):

- speeding up, 0.03 m/s per stance from a robot speed of 1.0 m/s (a +0.3 m/s
  step then settles in 8-9 strides), but only 0.0125 m/s below 0.9 m/s: the
  slow gaits are the least damped, and a step from 0.6 m/s stalled at 0.03,
  and at 0.015 in one of six step times (none of six at 0.0125);
- slowing down, 0.01 m/s per stance at every speed: at 0.02 the robot lost
  its lateral bounce (the heading at touch-down fell from 0.21 to 0.01 rad)
  and stalled below 0.9 m/s; above 1.0 m/s, with the gait ramping down at
  0.02-0.03 m/s per stance, the robot slowed by at most about 0.015 m/s per
  stance, so a faster ramp there only leaves the robot behind the gait.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lls_control.knobs import knob


@dataclass(frozen=True)
class SpeedRamp:
    """The largest change of the gait-table speed per stance [m/s].

    accel_slow up to the robot speed ``slow_speed``, accel_fast from ``fast_speed`` [m/s] (linear between);
    decel at every speed.
    """

    accel_slow: float = knob(0.0125, 'largest increase of the gait\'s speed per stance up to slow_speed [m/s]: a /cmd_vel step is followed as a ramp', 0.0001, 1.0)
    accel_fast: float = knob(0.03, 'largest increase of the gait\'s speed per stance from fast_speed [m/s]', 0.0001, 1.0)
    slow_speed: float = knob(0.9, 'robot speed up to which accel_slow holds [m/s]', 0.01, 10.0)
    fast_speed: float = knob(1.0, 'robot speed from which accel_fast holds [m/s]', 0.01, 10.0)
    decel: float = knob(0.01, 'largest decrease of the gait\'s speed per stance [m/s]', 0.0001, 1.0)

    def __post_init__(self) -> None:
        for name in ("accel_slow", "accel_fast", "decel"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"SpeedRamp.{name} must be > 0 m/s per stance, got {value!r}")
        if not (math.isfinite(self.slow_speed) and math.isfinite(self.fast_speed)
                and 0.0 < self.slow_speed < self.fast_speed):
            raise ValueError(f"SpeedRamp needs 0 < slow_speed < fast_speed, got {self.slow_speed!r}, "
                             f"{self.fast_speed!r} m/s")

    def accel_at(self, robot_speed: float) -> float:
        """The largest increase per stance [m/s] at ``robot_speed`` [m/s]."""
        return float(np.interp(robot_speed, (self.slow_speed, self.fast_speed), (self.accel_slow, self.accel_fast)))

    def next_speed(self, current: float, target: float, robot_speed: float) -> float:
        """The gait-table speed of the next stance: from ``current`` towards ``target`` by at most the ramp,
        at the robot speed the current gait is for."""
        change = min(max(target - current, -self.decel), self.accel_at(robot_speed))
        return current + change

"""The commanded yaw rate (``/cmd_vel`` angular.z): checked, clamped to what the robot can turn, latched.

A yaw rate r [rad/s] (REP-103: + counter-clockwise, a left turn) is followed
from the next touch-down, like the speed: the heading hold's reference moves
at r (lls_control.heading_hold) and the legs get the turn's feed-forward steer
(lls_control.turning_feedforward) at the gait's speed. It is clamped to the
largest yaw rate the MuJoCo robot tracked without a fall at the commanded
speed (``lls_control/data/turning_limits.csv``, measured by
``lls_sim_run turn-range``; docs/turning.md), and a NaN or inf is refused and
counted, the last good command kept. The rate the planner follows moves
towards the command by at most ``max_yaw_acceleration`` [rad/s^2] over the time
between touch-downs: a step of the steer unloads the claws (a 0.5 rad/s step
at 0.8 m/s, -0.13 rad of steer at once, slipped a foot within a stride).
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from lls_control.csv_tables import packaged, read_rows
from lls_control.speed_regulator import CommandOutcome
from lls_control.turning_feedforward import TurningFeedforward

LIMIT_COLUMNS = ("speed", "max_yaw_rate")


class YawRateLimits:
    """The largest |yaw rate| [rad/s] per commanded speed [m/s], interpolated (held beyond the table)."""

    def __init__(self, rows: Sequence[Sequence[float]]):
        rows = sorted((float(v), float(r)) for v, r in rows)
        if not rows or not all(math.isfinite(v) and math.isfinite(r) and r >= 0.0 for v, r in rows):
            raise ValueError(f"YawRateLimits needs finite (speed, max_yaw_rate >= 0) rows, got {rows!r}")
        self._speeds = np.array([r[0] for r in rows])
        self._limits = np.array([r[1] for r in rows])

    @classmethod
    def default(cls) -> "YawRateLimits":
        """The limits shipped with the package, ``lls_control/data/turning_limits.csv``."""
        with packaged("turning_limits.csv") as path:
            return cls(read_rows(path, LIMIT_COLUMNS, "turning limits"))

    def max_yaw_rate(self, speed: float) -> float:
        return float(np.interp(float(speed), self._speeds, self._limits))


class YawRateCommand:
    """The yaw-rate command (``value``, after clamping), the rate followed (``followed``, moved towards it at
    each touch-down) and its feed-forward steer."""

    def __init__(self, limits: Optional[YawRateLimits] = None, feedforward: Optional[TurningFeedforward] = None,
                 max_yaw_acceleration: float = 0.5):
        if not (math.isfinite(max_yaw_acceleration) and max_yaw_acceleration > 0.0):
            raise ValueError(f"max_yaw_acceleration must be > 0 rad/s^2, got {max_yaw_acceleration!r}")
        self.limits = limits if limits is not None else YawRateLimits.default()
        self.feedforward = feedforward if feedforward is not None else TurningFeedforward.default()
        self.max_yaw_acceleration = float(max_yaw_acceleration)
        self.value = 0.0
        self.followed = 0.0
        self.rejected = 0
        self.clamped = 0
        self._last_touchdown: Optional[float] = None

    def command(self, yaw_rate: float, speed: float) -> CommandOutcome:
        """A new yaw rate [rad/s] at commanded ``speed`` [m/s]: clamped to the robot's range there, or
        refused (NaN, inf: counted, the last one kept)."""
        value = float(yaw_rate)
        if not math.isfinite(value):
            self.rejected += 1
            return CommandOutcome.REJECTED
        limit = self.limits.max_yaw_rate(speed)
        self.value = min(max(value, -limit), limit)
        if self.value != value:
            self.clamped += 1
            return CommandOutcome.CLAMPED
        return CommandOutcome.ACCEPTED

    def on_touchdown(self, time: float) -> float:
        """A touch-down at ``time`` [s]: the followed rate moves towards the command (by at most
        max_yaw_acceleration times the time since the last touch-down); the rate to follow [rad/s]."""
        if self._last_touchdown is not None and self.followed != self.value:
            step = self.max_yaw_acceleration * max(0.0, time - self._last_touchdown)
            self.followed += min(max(self.value - self.followed, -step), step)
        self._last_touchdown = float(time)
        return self.followed

    def steer(self, gait_speed: float) -> float:
        """The feed-forward steer [rad] of the followed rate at the gait's (table) speed."""
        return self.feedforward.steer(gait_speed, self.followed) if self.followed else 0.0

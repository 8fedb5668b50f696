"""Heading hold: the robot keeps the heading it started with, by steering its touch-down angles.

The LLS has no heading restoring force: on level ground a turned gait is a
gait (the step map's eigenvalue -1, lls_sim.rigid_body.stability), so the
heading wanders, and on a slope it is unstable uphill
(lls_sim.rigid_body.incline_gaits: the heading eigenvalue's modulus exceeds 1).
With the yaw-rate gyro (its integral arrives with every contact event) the
planner steers: the body yaw averaged over the last two touch-downs (one
per leg, which cancels the stride's own yaw swing) is the stride's
heading, and the touch-down angles of eq. (2) get

    beta_left += u,   beta_right -= u,   u = clip(gain * (heading - reference), +-limit)

A larger left touch-down angle turns the robot clockwise: on the MuJoCo
robot at 1.0 m/s, u = 0.01 rad turns it at -0.055 rad/s (docs/slopes.md).
The reference is the first stride's heading. Without a gyro (events carry
no yaw) nothing is steered.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional


@dataclass(frozen=True)
class HeadingHoldParams:
    """gain [rad of touch-down angle per rad of heading error] >= 0 (0: off); limit [rad] in (0, 0.2]:
    the largest steering offset."""

    gain: float = 0.15
    limit: float = 0.03

    def __post_init__(self) -> None:
        if not (isinstance(self.gain, (int, float)) and math.isfinite(self.gain) and self.gain >= 0.0):
            raise ValueError(f"HeadingHoldParams.gain must be a finite number >= 0, got {self.gain!r}")
        if not (isinstance(self.limit, (int, float)) and 0.0 < self.limit <= 0.2):
            raise ValueError(f"HeadingHoldParams.limit must be in (0, 0.2] rad, got {self.limit!r}")


class HeadingHold:
    """The steering offset u [rad] from the gyro yaw at touch-downs (see the module docstring)."""

    def __init__(self, params: HeadingHoldParams = HeadingHoldParams()):
        self.params = params
        self.reference: Optional[float] = None
        self.offset = 0.0
        self._yaw: dict = {}

    def heading(self) -> Optional[float]:
        """The last stride's heading [rad]: the mean yaw of the last left and right touch-downs."""
        if len(self._yaw) < 2:
            return None
        return 0.5 * (self._yaw["left"] + self._yaw["right"])

    def on_touchdown(self, side: str, yaw: float) -> float:
        """A touch-down with the gyro yaw [rad] (the board's integral, unwrapped); the new offset u."""
        self._yaw[side] = float(yaw)
        heading = self.heading()
        if heading is None or self.params.gain == 0.0:
            return self.offset
        if self.reference is None:
            self.reference = heading
        limit = self.params.limit
        self.offset = min(max(self.params.gain * (heading - self.reference), -limit), limit)
        return self.offset

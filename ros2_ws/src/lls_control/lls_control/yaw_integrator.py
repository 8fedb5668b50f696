"""The board's heading from its yaw-rate gyro: the integral of the rate, at the control rate.

A gyro measures the body's yaw rate, not its yaw: heading is the integral of
the rate since the servo started (the board's frame, zero at arming), so it
drifts with the gyro's bias (docs/odometry.md). The board integrates at its
1 kHz rate, so every contact event can carry the yaw of its own sample
(lls_control.contact_events), and the leg odometry gets the body's rotation
over each stance exactly where the stance begins and ends.
"""
from __future__ import annotations

import math
from typing import Optional


class YawIntegrator:
    """yaw [rad] = integral of the gyro's yaw rate [rad/s] (trapezoidal), from ``yaw0`` at the first sample."""

    def __init__(self, yaw0: float = 0.0):
        self.yaw = float(yaw0)
        self._time: Optional[float] = None
        self._rate = 0.0

    def update(self, time: float, yaw_rate: float) -> float:
        """Feed the sample at ``time`` [s]; returns the yaw at that time. A non-finite rate is held out."""
        rate = yaw_rate if math.isfinite(yaw_rate) else self._rate
        last = self._time
        if last is not None and time > last:
            self.yaw += 0.5 * (rate + self._rate) * (time - last)
        self._time, self._rate = time, rate
        return self.yaw

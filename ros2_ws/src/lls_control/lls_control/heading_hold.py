"""Heading hold: the robot keeps the heading it started with, by steering its touch-down angles.

The LLS has no heading restoring force: on level ground a turned gait is a
gait (the step map's eigenvalue -1, lls_sim.rigid_body.stability), so the
heading wanders, and on a slope it is unstable uphill
(lls_sim.rigid_body.incline_gaits: the heading eigenvalue's modulus exceeds 1).
With the yaw-rate gyro (its integral arrives with every contact event) the
planner steers: the body yaw averaged over the last two touch-downs (one
per leg, which cancels the stride's own yaw swing) is the stride's
heading, and the touch-down angles of eq. (2) get

    beta_left += u,   beta_right -= u,
    u = feedforward + I + clip(gain * e, +-limit),   e = heading - reference,
    I <- clip(I + integral_gain * e, +-integral_limit)   at every touch-down

A larger left touch-down angle turns the robot clockwise: on the MuJoCo
robot at 1.0 m/s, u = 0.01 rad turns it at -0.055 rad/s (docs/slopes.md).
The reference is the first stride's heading. Without a gyro (events carry
no yaw) nothing is steered, the feed-forward neither.

Across the fall line of a slope the legs must steer apart to hold the course
against gravity's pull (lls_sim.rigid_body.traverse: 0.032 rad at 1 deg and
1.08 m/s); that steady steer is the ``feedforward``, and the integral takes
up what the robot needs beyond the model's. Both are zero by default: on
level ground and up the fall line the proportional hold is what was measured.
With gain 0 the hold is off, the feed-forward and the integral with it.

**Turning** (a commanded yaw rate r [rad/s], + counter-clockwise, REP-103):
the reference moves, ref(t) = ref(t_0) + r (t - t_0), and the error is the
stride's heading against the reference at the stride heading's own time (the
mean of the two touch-downs' times). A new rate is taken at the next
touch-down (:meth:`HeadingHold.command_yaw_rate`), from the reference where it
then is. The planner adds the turn's feed-forward (``turn`` of
:meth:`HeadingHold.on_touchdown`: lls_control.turning_feedforward); with the
hold off that feed-forward alone steers (open loop).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from lls_control.knobs import knob


@dataclass(frozen=True)
class HeadingHoldParams:
    """gain [rad of touch-down angle per rad of heading error] >= 0 (0: the hold is off, all of it);
    limit [rad] in (0, 0.2]: the largest proportional offset; integral_gain [rad per rad of error per
    touch-down] in [0, 1] and integral_limit [rad] in (0, 0.5]: the integral term; feedforward [rad] in
    [-0.5, 0.5]: a steady steer (the traverse's, lls_sim.rigid_body.traverse). Each term is clipped on its
    own, so the offset is at most feedforward + integral_limit + limit; the planner's beta_min/beta_max
    clip the steered touch-down angle itself."""

    gain: float = knob(0.15, 'touch-down angle offset per radian of heading error, from the gyro yaw in /gait_events; 0: off [rad/rad]', 0.0, 2.0)
    limit: float = knob(0.03, 'largest touch-down angle offset [rad]', 0.001, 0.2)
    integral_gain: float = knob(0.0, 'integral term, added per touch-down per radian of heading error (across a slope: lls_analysis steer) [rad/rad]', 0.0, 1.0)
    integral_limit: float = knob(0.1, 'largest integral term [rad]', 0.001, 0.5)
    feedforward: float = knob(0.0, 'steady steer, left + and right -, the traverse stride\'s (lls_analysis steer; 0 on level ground) [rad]', -0.5, 0.5)

    def __post_init__(self) -> None:
        if not (isinstance(self.gain, (int, float)) and math.isfinite(self.gain) and self.gain >= 0.0):
            raise ValueError(f"HeadingHoldParams.gain must be a finite number >= 0, got {self.gain!r}")
        if not (isinstance(self.limit, (int, float)) and 0.0 < self.limit <= 0.2):
            raise ValueError(f"HeadingHoldParams.limit must be in (0, 0.2] rad, got {self.limit!r}")
        for name, lo, hi, closed in (("integral_gain", 0.0, 1.0, True), ("integral_limit", 0.0, 0.5, False),
                                     ("feedforward", -0.5, 0.5, True)):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and math.isfinite(value) and (lo <= value if closed else lo < value) \
                and value <= hi
            if not ok:
                raise ValueError(f"HeadingHoldParams.{name} must be in {'[' if closed else '('}{lo:g}, {hi:g}], "
                                 f"got {value!r}")


class HeadingHold:
    """The steering offset u [rad] from the gyro yaw at touch-downs (see the module docstring)."""

    def __init__(self, params: HeadingHoldParams = HeadingHoldParams()):
        self.params = params
        #: the reference heading [rad] at ``reference_time`` [s], moving at ``yaw_rate`` [rad/s]
        self.reference: Optional[float] = None
        self.reference_time = 0.0
        self.yaw_rate = 0.0
        self.offset = 0.0
        self.integral = 0.0
        self._next_yaw_rate = 0.0
        self._yaw: dict = {}
        self._time: dict = {}

    def heading(self) -> Optional[float]:
        """The last stride's heading [rad]: the mean yaw of the last left and right touch-downs."""
        if len(self._yaw) < 2:
            return None
        return 0.5 * (self._yaw["left"] + self._yaw["right"])

    def heading_time(self) -> Optional[float]:
        """The time [s] the stride's heading is of: the mean of the last left and right touch-downs'."""
        if len(self._time) < 2:
            return None
        return 0.5 * (self._time["left"] + self._time["right"])

    def command_yaw_rate(self, yaw_rate: float) -> None:
        """The reference's rate [rad/s] (+ counter-clockwise) from the next touch-down on (a finite number:
        the planner clamps and refuses)."""
        if not math.isfinite(yaw_rate):
            raise ValueError(f"HeadingHold yaw rate must be finite, got {yaw_rate!r}")
        self._next_yaw_rate = float(yaw_rate)

    def reference_at(self, time: float) -> float:
        """The reference heading [rad] at ``time`` [s] (the hold must have its reference)."""
        return self.reference + self.yaw_rate * (time - self.reference_time)

    def on_touchdown(self, side: str, yaw: float, time: float = 0.0, turn: float = 0.0) -> float:
        """A touch-down at ``time`` [s] with the gyro yaw [rad] (the board's integral, unwrapped) and the
        turn's feed-forward steer ``turn`` [rad]; the new offset u."""
        self._yaw[side], self._time[side] = float(yaw), float(time)
        p = self.params
        if p.gain == 0.0:                            # off, feed-forward and integral too: the turn open loop
            self.offset = turn
            return self.offset
        heading = self.heading()
        if heading is None:                          # the first touch-down: the steady steers only
            self.offset = p.feedforward + turn
            return self.offset
        now = self.heading_time()
        if self.reference is None:
            self.reference, self.reference_time = heading, now
        if self._next_yaw_rate != self.yaw_rate:     # the new rate from where the reference is
            self.reference, self.reference_time = self.reference_at(now), now
            self.yaw_rate = self._next_yaw_rate
        error = heading - self.reference_at(now)
        self.integral = min(max(self.integral + p.integral_gain * error, -p.integral_limit), p.integral_limit)
        self.offset = p.feedforward + turn + self.integral + min(max(p.gain * error, -p.limit), p.limit)
        return self.offset

"""The stance hip as a yaw servo: the board holds the body's yaw on the gait's stance (the climb, docs/slopes.md).

In the LLS model the stance hip is a free pin (paper II), and so it is on the
robot on level ground. Up a steep slope the gaits that climb swing the body's
yaw from stance to stance more and more (a flip, max |eigenvalue| 1.75 at
10 deg), and the stride-level inputs of eqs. (1)-(2) cannot hold it on the
MuJoCo robot. The stance leg's hip motor can: it turns the body about the
planted leg directly. So on a slope the board closes, at 1 kHz on its gyro,

    tau_hip = s * (kp (theta - theta_ref(t)) + kd (theta_dot - theta_dot_ref(t)))

the hip joint's torque on the leg (the body takes its reaction), with
``theta = s (yaw - course)`` the body's yaw in the stance's mirrored paper
frame (s = +1 left, -1 right, :func:`lls_control.conventions.side_sign`),
``yaw`` the gyro's integral and ``course`` the course's yaw in the same frame.

The reference is the gait's own stance: the cubic (Hermite) from the gait's
touch-down yaw and rate (theta_td, theta_dot_td) to their mirror image
(-theta_td, -theta_dot_td) at the end of the gait's stance time T, which is
where a periodic LLS stance ends (the next stance is its mirror). On the
rigid-body gait it stays within 0.02 rad of the model's own yaw. Past T the
reference holds its end.

kp = kd = 0 is the free hip of the LLS model (the default).

The board runs the hold (the firmware's servo, ``ros2_ws/src/lls_board/firmware/src/servo.c``;
:class:`lls_board.leg_servo.GaitServo` from Python) from the gains and the
reference of each stance's :class:`lls_control.leg_plans.StancePlan`, fixed at
the touch-down, with the time since that touch-down. Here are the host's
:class:`YawHoldGains` and :class:`StanceYawReference`, which the climb's
feedback (lls_control.climb_feedback) uses to make those plans.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class YawHoldGains:
    """The stance hip's yaw PD: kp [N m/rad] >= 0, kd [N m s/rad] >= 0 (both 0: the free LLS hip)."""

    kp: float = 0.0
    kd: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kp", "kd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"YawHoldGains.{name} must be a finite number >= 0, got {value!r}")

    @property
    def enabled(self) -> bool:
        return self.kp > 0.0 or self.kd > 0.0


@dataclass(frozen=True)
class StanceYawReference:
    """The gait's stance yaw (paper frame, left stance): theta_td [rad], theta_dot_td [rad/s] at touch-down
    and the stance time [s] > 0 over which the cubic runs to (-theta_td, -theta_dot_td)."""

    theta_td: float
    theta_dot_td: float
    stance_time: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.theta_td) and math.isfinite(self.theta_dot_td)):
            raise ValueError(f"StanceYawReference: theta_td and theta_dot_td must be finite, got "
                             f"{self.theta_td!r}, {self.theta_dot_td!r}")
        if not (math.isfinite(self.stance_time) and self.stance_time > 0.0):
            raise ValueError(f"StanceYawReference.stance_time must be > 0 s, got {self.stance_time!r}")

    def at(self, t: float) -> tuple[float, float]:
        """(theta_ref, theta_dot_ref) at ``t`` [s] after the touch-down (held at the ends)."""
        T = self.stance_time
        s = min(max(t / T, 0.0), 1.0)
        th0, w0 = self.theta_td, self.theta_dot_td
        # Hermite basis from (th0, w0) to (-th0, -w0): theta = th0 (h00 - h01) + w0 T (h10 - h11)
        h00_h01 = 1.0 - s * s * (6.0 - 4.0 * s)          # h00 - h01 = 1 - 6 s^2 + 4 s^3
        h10_h11 = s * (1.0 - s)                          # h10 - h11 = s - s^2
        theta = th0 * h00_h01 + w0 * T * h10_h11
        d_h00_h01 = -12.0 * s * (1.0 - s) / T
        d_h10_h11 = 1.0 - 2.0 * s
        return theta, th0 * d_h00_h01 + w0 * d_h10_h11

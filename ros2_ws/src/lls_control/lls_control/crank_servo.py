"""Crank motor control of one leg (paper III-A, eq. 1): the law the board runs, and its gains.

The law is the board firmware's (``ros2_ws/src/lls_board/firmware/src/servo.c``,
run from Python through :class:`lls_board.leg_servo.GaitServo`); the host
configures its timing with :class:`CrankGains` (in
:class:`lls_control.leg_servo.ServoConfig`) and sends each stance's omega,
phase and PD in a :class:`lls_control.leg_plans.StancePlan`.

Stance: the crank is held at constant angular velocity omega from the
touch-down crank angle, so the rest length follows eq. (1),
l(t) = l0 - l_dev sin(omega t + phi) (:mod:`lls_control.crank_trajectory`):
the crank angle at touch-down is the eq. (1) phase phi plus pi/2
(:data:`lls_control.conventions.CRANK_ANGLE_AT_TD`), and the reference is
alpha(t) = alpha_td + omega (t - t_td), rate omega.  "Energy addition is
controlled by applying torque to the crank to maintain a constant angular
velocity during stance": a stiff PD on that reference.  A leg that starts in
stance takes as alpha_td the first touch-down angle at most 0.05 rad behind
its measured crank angle.

Swing: the crank is reset to the touch-down angle, turning forwards only: the
target is the first angle congruent to the touch-down crank angle (mod 2 pi;
of the stance plan held at the lift-off) at least omega * T_reset / 3 ahead
of the lift-off reference (so a monotone
cubic reaches it: the crank never turns backwards).  T_reset is
``reset_fraction`` of the predicted swing (the step period, then averaged with
each measured stance, ``adapt_stance_time``), at least ``min_reset_time``.
The reset profile (``reset_profile``) is "ramp_hold": constant speed to the
target, then held until the touch-down; or "hermite": the cubic from the
lift-off angle and rate omega to the target with rate omega, then on at omega
if the touch-down is late.  At the touch-down the stance starts from the
target, so the eq. (1) phase is exact from the touch-down on.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.leg_plans import MIN_MOVE_TIME


@dataclass(frozen=True)
class CrankGains:
    """PD gains of the crank joint [N m/rad, N m s/rad] and the swing reset timing.

    ``reset_fraction`` in (0, 1]: fraction of the predicted swing duration in
    which the reset is completed; ``min_reset_time`` [s] > 0 bounds the reset speed.
    """

    kp: float = 6.0
    kd: float = 0.12
    reset_fraction: float = 0.95
    min_reset_time: float = 0.04
    #: "hermite": cubic with rate omega at both ends (continuous crank speed);
    #: "ramp_hold": constant speed to the target, then held until touch-down.
    reset_profile: str = "ramp_hold"
    #: Predict the swing from the measured stances (True) or keep the gait's step period;
    #: the prediction is an exponential average with weight ``stance_time_weight`` in (0, 1].
    adapt_stance_time: bool = True
    stance_time_weight: float = 0.5

    def __post_init__(self) -> None:
        if not (self.kp > 0.0 and math.isfinite(self.kp)):
            raise ValueError(f"CrankGains.kp must be a finite number > 0 N m/rad, got {self.kp!r}")
        if not (self.kd >= 0.0 and math.isfinite(self.kd)):
            raise ValueError(f"CrankGains.kd must be a finite number >= 0 N m s/rad, got {self.kd!r}")
        if not (0.0 < self.reset_fraction <= 1.0):
            raise ValueError(f"CrankGains.reset_fraction must be in (0, 1], got {self.reset_fraction!r}")
        if self.reset_profile not in ("hermite", "ramp_hold"):
            raise ValueError(f"CrankGains.reset_profile must be 'hermite' or 'ramp_hold', got {self.reset_profile!r}")
        if not (0.0 < self.stance_time_weight <= 1.0):
            raise ValueError(f"CrankGains.stance_time_weight must be in (0, 1], got {self.stance_time_weight!r}")
        if not (MIN_MOVE_TIME[0] <= self.min_reset_time <= MIN_MOVE_TIME[1]):
            raise ValueError(f"CrankGains.min_reset_time must be in [{MIN_MOVE_TIME[0]}, {MIN_MOVE_TIME[1]}] s "
                             f"(the board's range), got {self.min_reset_time!r}")

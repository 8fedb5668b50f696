"""Hip motor control of one leg (paper III-B): the law the board runs, and its timing parameters.

"The touch-down angle was controlled by applying a torque to the hip through
a PD controller during flight to recirculate the leg to the prescribed
touch-down angle prior to the next stance phase."

The law is the board firmware's (``ros2_ws/src/lls_board/firmware/src/servo.c``,
run from Python through :class:`lls_board.leg_servo.GaitServo`); the host
configures its timing with :class:`SwingGains` (in
:class:`lls_control.leg_servo.ServoConfig`) and sends each swing's target and
PD in a :class:`lls_control.leg_plans.SwingPlan`.

Stance: the hip is free (zero impedance): the LLS leg is a pin joint at the
hip (but for the stance yaw hold, :mod:`lls_control.stance_yaw_hold`).
Swing: from the lift-off hip angle q0 the reference moves to the target hip
angle q1 of the :class:`~lls_control.leg_angle_planner.LegAnglePlanner` on the
minimum-jerk profile q0 + (q1 - q0) (10 s^3 - 15 s^4 + 6 s^5), s = t / D, in
D = max(``recirculation_fraction`` * the predicted swing, ``min_recirculation_time``)
(the prediction: the step period, then averaged with each measured stance,
``adapt_stance_time``), then holds it; a PD tracks it, with the feed-forward
torque ``inertia_feedforward`` * qdd.  A target that changes mid-swing
re-plans the move from the current reference, to end when the old one would
have (at least ``min_recirculation_time`` on).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.leg_plans import MIN_MOVE_TIME


@dataclass(frozen=True)
class SwingGains:
    """Hip PD [N m/rad, N m s/rad], inertia feed-forward [kg m^2] and the recirculation timing.

    ``recirculation_fraction`` in (0, 1]: part of the predicted swing used to
    reach the target; ``min_recirculation_time`` [s] > 0 bounds the speed.
    """

    kp: float = 1.6
    kd: float = 0.03
    inertia_feedforward: float = 1.0e-4
    recirculation_fraction: float = 0.7
    min_recirculation_time: float = 0.04
    #: Predict the swing from the measured stances (True) or keep the gait's step period;
    #: the prediction is an exponential average with weight ``stance_time_weight`` in (0, 1].
    adapt_stance_time: bool = True
    stance_time_weight: float = 0.5

    def __post_init__(self) -> None:
        for name in ("kp", "kd", "inertia_feedforward"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"SwingGains.{name} must be a finite number >= 0, got {value!r}")
        if not (0.0 < self.stance_time_weight <= 1.0):
            raise ValueError(f"{type(self).__name__}.stance_time_weight must be in (0, 1], got {self.stance_time_weight!r}")
        if not self.kp > 0.0:
            raise ValueError(f"SwingGains.kp must be > 0 N m/rad, got {self.kp!r}")
        if not (0.0 < self.recirculation_fraction <= 1.0):
            raise ValueError(f"SwingGains.recirculation_fraction must be in (0, 1], got {self.recirculation_fraction!r}")
        if not (MIN_MOVE_TIME[0] <= self.min_recirculation_time <= MIN_MOVE_TIME[1]):
            raise ValueError(f"SwingGains.min_recirculation_time must be in [{MIN_MOVE_TIME[0]}, {MIN_MOVE_TIME[1]}] s "
                             f"(the board's range), got {self.min_recirculation_time!r}")

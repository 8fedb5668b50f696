"""What a gait mode decides at the stride level: the interface of the speed and the climb policies.

:class:`lls_control.gait_planner.GaitPlanner` runs what every mode shares:
the leg odometry, the leg-angle law of eq. (2) with c3 from eq. (4), the
gains' schedule, the steer of the heading hold and the yaw-rate command. A
:class:`GaitPolicy` decides the rest:

* which gait each stance runs (:meth:`GaitPolicy.next_gait`, at each
  touch-down);
* what of eq. (2)'s target the plan of the next stance takes, with eq. (1)'s
  omega (:meth:`GaitPolicy.plan`);
* the stance hip's hold in each plan (:meth:`GaitPolicy.stance_hold`).

Two policies exist: :class:`lls_control.speed_policy.SpeedPolicy` follows
the speed command on the gait table (transitions, planned brakes, ramps),
:class:`lls_control.climb_policy.ClimbPolicy` runs the climb's stride
feedback on one incline.
"""
from __future__ import annotations

from typing import Optional, Protocol, Tuple

from lls_control.contact_events import LegEvent
from lls_control.gait_table import GaitPoint
from lls_control.leg_angle_planner import LegAnglePlanner, TouchdownTarget
from lls_control.leg_odometry import StanceOdometry


class GaitPolicy(Protocol):
    """A gait mode: the planner calls these at each contact event, in this order."""

    def on_stance(self, stance: Optional[StanceOdometry]) -> None:
        """A stance ended (its lift-off): its leg odometry, None if it gave none."""

    def next_gait(self, gait: GaitPoint) -> GaitPoint:
        """At a touch-down: the gait of the stances planned from now (``gait``, the one in force, if
        unchanged)."""

    def plan(self, target: TouchdownTarget, event: LegEvent, law: LegAnglePlanner,
             gait: GaitPoint) -> Tuple[TouchdownTarget, Optional[float]]:
        """Eq. (2)'s ``target`` of the next stance, produced by ``event``: the target it runs and its
        crank's omega of eq. (1) (None: the gait's)."""

    def stance_hold(self, planned):
        """A stance's plan (lls_control.gait_planner.PlannedTouchdown) with its stance hip's hold."""

"""The climb's policy: both inputs of each stance from the climb's stride feedback (lls_control.climb_feedback).

On one incline, the gait is the feedback's, and each touch-down's plan of the
next stance takes its touch-down angle and eq. (1)'s omega from the
feedback on the odometry and the gyro; each plan carries the stance hip's
yaw hold (lls_control.stance_yaw_hold). The speed command, the speed loop
and the heading hold's steer are not used: a lls_control.gait_policy.GaitPolicy.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Optional, Tuple

from lls_control.climb_feedback import ClimbController, ClimbFeedback
from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import leg_angle_to_hip_angle
from lls_control.gait_table import GaitPoint
from lls_control.leg_angle_planner import LegAnglePlanner, TouchdownTarget
from lls_control.leg_odometry import StanceOdometry
from lls_control.speed_regulator import SpeedRegulator


class ClimbPolicy:
    """The climb's stride feedback in a run; ``regulator``: the planner's speed loop (it only counts the
    stances eq. (2) planned)."""

    def __init__(self, feedback: ClimbFeedback, regulator: SpeedRegulator):
        self.controller = ClimbController(feedback)
        self.regulator = regulator

    @property
    def feedback(self) -> ClimbFeedback:
        return self.controller.feedback

    def on_stance(self, stance: Optional[StanceOdometry]) -> None:
        self.controller.on_stance(stance)

    def next_gait(self, gait: GaitPoint) -> GaitPoint:
        """The feedback's gait, always."""
        return gait

    def plan(self, target: TouchdownTarget, event: LegEvent, law: LegAnglePlanner,
             gait: GaitPoint) -> Tuple[TouchdownTarget, Optional[float]]:
        """At a touch-down: the feedback's (beta^TD, omega) for the next stance."""
        if event.kind != EventKind.TOUCHDOWN:
            self.regulator.planned(target.step_index, gait.speed)
            return target, None
        beta, omega = self.controller.on_touchdown(event.side, event.yaw)
        return replace(target, beta=beta, hip_angle=leg_angle_to_hip_angle(beta, target.side, "td")), omega

    def stance_hold(self, planned):
        """``planned`` with the stance hip's yaw hold on the course (none until the course is known)."""
        course = self.controller.course
        if course is None:
            return planned
        hold, ref = self.feedback.yaw_hold, self.feedback.reference
        return replace(planned, stance_duration=ref.stance_time, yaw_kp=hold.kp, yaw_kd=hold.kd,
                       yaw_td=ref.theta_td, yaw_rate_td=ref.theta_dot_td, course=course)

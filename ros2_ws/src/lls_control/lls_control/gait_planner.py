"""The stride-level planner of the host: speed command -> gait, events -> touch-down plans (eqs. 2-4).

:class:`GaitPlanner` is the pure core of the ``leg_angle_planner`` node and
of every host loop. At each contact event it feeds the
:class:`~lls_control.leg_angle_planner.LegAnglePlanner` (eq. 2 with c3 from
eq. 4) and returns the :class:`PlannedTouchdown` it produced: the next
touch-down angle of one leg, with the crank motion of eq. (1) (omega and its
phase) from the gait table at the speed latched at that touch-down.

What a mode decides is its policy (lls_control.gait_policy): the speed
policy (lls_control.speed_policy: the speed command on the gait table, with
transitions, planned brakes and ramps; the table speed is the command times
the ratio the stride-level speed loop learns from the planner's own leg
odometry, lls_control.speed_regulator and lls_control.leg_odometry, fed by
the same contact events: the loop is causal and every layout of the graph
plans the same stances), or with a climb feedback the climb policy
(lls_control.climb_policy).

Yaw rate (lls_control.yaw_rate_command): the commanded yaw rate is latched at
each touch-down; the heading hold's reference moves at it, and the touch-down
angles get the turn's feed-forward steer (the rigid-body model's turning gaits,
lls_control.turning_feedforward). Without a gyro the feed-forward alone turns
the robot, open loop.

Climbing (a :class:`~lls_control.climb_feedback.ClimbFeedback` given): the
climb policy plans both inputs of each stance; the speed command, the speed
loop and the heading hold's steer are not used then.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

from lls_control.brake_plan import BrakeParams, BrakePlanTable
from lls_control.climb_feedback import ClimbFeedback
from lls_control.climb_policy import ClimbPolicy
from lls_control.contact_events import EventKind, LegEvent
from lls_control.gait_policy import GaitPolicy
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.heading_hold import HeadingHold, HeadingHoldParams
from lls_control.leg_angle_law import LegAngleGains, c3_coefficient
from lls_control.leg_angle_planner import LegAnglePlanner, PlannerParams
from lls_control.leg_odometry import LegOdometry, StanceOdometry
from lls_description.leg_geometry import LegGeometry
from lls_control.speed_policy import SpeedPolicy
from lls_control.speed_ramp import SpeedRamp
from lls_control.speed_regulator import CommandOutcome, SpeedLoopParams, SpeedRegulator
from lls_control.speed_transition import TransitionParams
from lls_control.yaw_rate_command import YawRateCommand

@dataclass(frozen=True)
class PlannedTouchdown:
    """The plan of one leg's stance ``step_index`` (the TouchdownTarget message's content).

    beta [rad]: the touch-down leg angle; hip_angle [rad]: the hip joint angle
    realising it; beta_des_td, beta_des_lo [rad], omega [rad/s], crank_phase_td
    [rad], stance_duration [s]: the gait at the latched speed; c1, c2, c3: the
    gains of eq. (2) used. yaw_kp [N m/rad], yaw_kd [N m s/rad], yaw_td [rad],
    yaw_rate_td [rad/s], course [rad]: the stance hip's yaw hold
    (lls_control.stance_yaw_hold, over stance_duration; gains 0: the free hip).
    """

    side: str
    step_index: int
    beta: float
    hip_angle: float
    beta_des_td: float
    beta_des_lo: float
    omega: float
    crank_phase_td: float
    stance_duration: float
    c1: float
    c2: float
    c3: float
    yaw_kp: float = 0.0
    yaw_kd: float = 0.0
    yaw_td: float = 0.0
    yaw_rate_td: float = 0.0
    course: float = 0.0


def initial_gait(table: GaitTable, speed: float, speed_loop: SpeedLoopParams = SpeedLoopParams()) -> GaitPoint:
    """The table's gait a robot commanded ``speed`` starts on: at ``speed`` times the loop's feed-forward
    ratio there (ValueError outside the table). The sim's start state and every host's first plans."""
    lo, hi = table.speed_range
    start = speed * speed_loop.feedforward_ratio(speed)
    if not lo <= start <= hi:
        raise ValueError(f"speed {speed:g} m/s needs the gait table's {start:.3f} m/s, outside "
                         f"[{lo:.3f}, {hi:.3f}] m/s")
    return table.lookup(start)


class GaitPlanner:
    """Gait table + leg-angle law: one PlannedTouchdown per touch-down, for the other leg."""

    def __init__(self, gait: GaitPoint, params: PlannerParams = PlannerParams(),
                 table: Optional[GaitTable] = None, ramp: SpeedRamp = SpeedRamp(),
                 speed_loop: SpeedLoopParams = SpeedLoopParams(), geometry: Optional[LegGeometry] = None,
                 commanded: Optional[float] = None, heading: HeadingHoldParams = HeadingHoldParams(),
                 transition: TransitionParams = TransitionParams(), brake_plans: Optional[BrakePlanTable] = None,
                 brake: BrakeParams = BrakeParams(), climb: Optional[ClimbFeedback] = None,
                 yaw_rate: Optional[YawRateCommand] = None):
        if climb is not None:
            gait = climb.gait()
        self.gait = gait
        self.params = params
        self.law = LegAnglePlanner(gait.beta_des_td, gait.beta_des_lo, params)
        self.odometry = LegOdometry.of_robot(geometry)
        self.regulator = SpeedRegulator(gait.speed if commanded is None else commanded, speed_loop)
        #: The mode's decisions (lls_control.gait_policy): the climb's feedback, or the speed command's gaits.
        self.policy: GaitPolicy = (ClimbPolicy(climb, self.regulator) if climb is not None else
                                   SpeedPolicy(table, self.regulator, ramp, transition, brake_plans, brake,
                                               params.lo_source))
        self.heading = HeadingHold(heading)
        self.yaw_rate = yaw_rate if yaw_rate is not None else YawRateCommand()
        self._schedule_gains()
        for step in (0, 1):                       # the initial plans serve stances 0 and 1
            self.regulator.planned(step, gait.speed)
        self.started = False

    @classmethod
    def at_speed(cls, table: GaitTable, speed: float, params: PlannerParams = PlannerParams(),
                 ramp: SpeedRamp = SpeedRamp(),
                 speed_loop: SpeedLoopParams = SpeedLoopParams(),
                 geometry: Optional[LegGeometry] = None,
                 heading: HeadingHoldParams = HeadingHoldParams(),
                 transition: TransitionParams = TransitionParams(), brake_plans: Optional[BrakePlanTable] = None,
                 brake: BrakeParams = BrakeParams()) -> "GaitPlanner":
        """Commanded ``speed``, started on the table's gait at ``speed`` times the loop's feed-forward
        ratio there (ValueError outside the table)."""
        return cls(initial_gait(table, speed, speed_loop), params, table, ramp, speed_loop, geometry,
                   commanded=speed, heading=heading, transition=transition, brake_plans=brake_plans, brake=brake)

    @property
    def commanded(self) -> float:
        """The speed command in force [m/s] (after clamping)."""
        return self.regulator.commanded

    def command_speed(self, speed: float) -> CommandOutcome:
        """New commanded forward speed [m/s], followed from the next touch-down.

        Clamped to the speed loop's range (CLAMPED), or REJECTED if not finite (the last one is kept).
        """
        return self.regulator.command(speed)

    def command_yaw_rate(self, yaw_rate: float) -> CommandOutcome:
        """New commanded yaw rate [rad/s] (+ counter-clockwise), followed from the next touch-down.

        Clamped to the robot's range at the commanded speed (CLAMPED), or REJECTED if not finite (the last
        one is kept)."""
        return self.yaw_rate.command(yaw_rate, self.regulator.commanded)

    def _steer(self, event: LegEvent) -> None:
        """The touch-down's steer: the heading hold on the gyro (its reference moving at the yaw rate) with
        the turn's feed-forward, or without a gyro the feed-forward alone."""
        rate = self.yaw_rate.on_touchdown(event.time)
        turn = self.yaw_rate.steer(self.gait.speed)
        if event.yaw is not None and math.isfinite(event.yaw):
            self.heading.command_yaw_rate(rate)
            self.law.steering = self.heading.on_touchdown(event.side, event.yaw, event.time, turn)
        else:
            self.law.steering = turn

    def _set_gait(self, gait: GaitPoint) -> None:
        self.gait = gait
        self.law.set_desired(gait.beta_des_td, gait.beta_des_lo)

    def _schedule_gains(self) -> None:
        """With a gain schedule: (c1, c2) for the robot speed the gait in force is for."""
        schedule = self.params.schedule
        if schedule is None:
            return
        gains = schedule.at(self.regulator.expected_speed(self.gait.speed))
        if gains != self.params.gains:
            self.params = replace(self.params, gains=gains)
            self.law.params = self.params

    def c3(self) -> float:
        return c3_coefficient(self.params.gains, self.gait.beta_des_td, self.gait.beta_des_lo)

    def retune(self, gains: Optional[LegAngleGains] = None, speed_loop_gain: Optional[float] = None,
               heading_gain: Optional[float] = None, heading_integral_gain: Optional[float] = None) -> None:
        """New values of the gains people tune while the robot runs; each counts from the next touch-down.

        ``gains``: the fixed (c1, c2) of eq. (2) (with a gain schedule the schedule keeps choosing them);
        ``speed_loop_gain``: the speed loop's ki; ``heading_*``: the heading hold's proportional and
        integral gains. ValueError (from the parameter sets' own checks) leaves everything as it was.
        """
        loop = self.regulator.params if speed_loop_gain is None else replace(self.regulator.params,
                                                                              ki=speed_loop_gain)
        heading = self.heading.params
        if heading_gain is not None:
            heading = replace(heading, gain=heading_gain)
        if heading_integral_gain is not None:
            heading = replace(heading, integral_gain=heading_integral_gain)
        if gains is not None and self.params.schedule is None:
            self.params = replace(self.params, gains=gains)
            self.law.params = self.params
        self.regulator.params = loop
        self.heading.params = heading

    def _planned(self, target, omega: Optional[float] = None) -> PlannedTouchdown:
        g = self.gait
        planned = PlannedTouchdown(target.side, target.step_index, target.beta, target.hip_angle,
                                   g.beta_des_td, g.beta_des_lo, g.omega if omega is None else omega, g.phase_td,
                                   g.step_period, self.params.gains.c1, self.params.gains.c2, self.c3())
        return self.policy.stance_hold(planned)

    def initial(self) -> tuple:
        """The step-0 plans of both legs (the initial gait)."""
        return tuple(self._planned(self.law.target(side)) for side in ("left", "right"))

    def _estimate(self, event: LegEvent) -> Optional[StanceOdometry]:
        """The leg odometry's step (events without a crank angle carry no odometry)."""
        if event.crank_angle is None:
            return None
        stance = self.odometry.on_event(event)
        if event.kind == EventKind.LIFTOFF:
            self.regulator.on_stance(event.step_index, None if stance is None else stance.speed)
        return stance

    def on_event(self, event: LegEvent) -> Optional[PlannedTouchdown]:
        """Feed one contact event; the plan it produced, if any."""
        stance = self._estimate(event)
        if event.kind == EventKind.LIFTOFF:
            self.policy.on_stance(stance)
        if event.kind == EventKind.TOUCHDOWN:
            gait = self.policy.next_gait(self.gait)
            if gait is not self.gait:
                self._set_gait(gait)
            self._schedule_gains()
            self._steer(event)
        if not self.started:
            # The first stance (step 0) began before the host did: no touch-down event for it.
            self.started = True
            if event.kind == EventKind.LIFTOFF:
                self.law.start(event.side, self.gait.beta_des_td, event.step_index)
        target = self.law.on_event(event)
        if target is None:
            return None
        target, omega = self.policy.plan(target, event, self.law, self.gait)
        return self._planned(target, omega)

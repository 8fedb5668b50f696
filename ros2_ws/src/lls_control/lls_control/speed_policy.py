"""The speed policy: the speed command followed on the gait table (a lls_control.gait_policy.GaitPolicy).

At each touch-down the gait in force moves towards the commanded speed's:
a step of the command starts a transition (lls_control.speed_transition:
the leg angles of the gait at the robot's speed, the crank of eq. (1) ahead
of it, then the command's gait); small changes, and steps down into the
slow gaits, are followed as a ramp of the gait-table speed per stance
(lls_control.speed_ramp: moving the whole gait faster makes the robot
stumble). With brake plans, a step down of at least ``brake.min_step``
starts with three stances planned through the rigid-body model, eq. (2)
tracking them (lls_control.brake_plan), before the transition. The table
speed is the command times the ratio the stride-level speed loop learns
(lls_control.speed_regulator). Without a gait table (a fixed gait) the
command is ignored.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Optional, Tuple

from lls_control.brake_plan import BrakeParams, BrakePlanTable, PlannedBrake
from lls_control.contact_events import EventKind, LegEvent
from lls_control.conventions import hip_angle_to_leg_angle, leg_angle_to_hip_angle, side_sign
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.leg_angle_planner import LegAnglePlanner, LoSource, TouchdownTarget
from lls_control.leg_odometry import StanceOdometry
from lls_control.speed_ramp import SpeedRamp
from lls_control.speed_regulator import SpeedRegulator
from lls_control.speed_transition import HANDOVER, SpeedTransition, TransitionParams


class SpeedPolicy:
    """The gait for the commanded speed: transitions, planned brakes and ramps on ``table``, with the
    planner's speed loop ``regulator`` (its command and what it learnt); ``lo_source``: the law's."""

    def __init__(self, table: Optional[GaitTable], regulator: SpeedRegulator, ramp: SpeedRamp = SpeedRamp(),
                 transition: TransitionParams = TransitionParams(), brake_plans: Optional[BrakePlanTable] = None,
                 brake: BrakeParams = BrakeParams(), lo_source: LoSource = LoSource.PREVIOUS_STANCE):
        self.table = table
        self.regulator = regulator
        self.ramp = ramp
        self.transition = SpeedTransition(regulator.commanded, transition)
        self.brake_plans = brake_plans if brake.enabled else None
        self.brake_params = brake
        #: The planned brake under way, if any; ``brakes``: those started since construction.
        self.brake: Optional[PlannedBrake] = None
        self.brakes = 0
        self._brake_end: Optional[GaitPoint] = None
        #: which stance's beta^LO feeds eq. (2) (a planned brake needs the previous stance's)
        self.lo_source = LoSource(lo_source)

    def on_stance(self, stance: Optional[StanceOdometry]) -> None:
        """Nothing: the speed loop learns from the planner's odometry itself."""

    def _in_table(self, table_speed: float) -> float:
        """``table_speed`` [m/s] clamped to the gait table's range."""
        lo, hi = self.table.speed_range
        return min(max(table_speed, lo), hi)

    def _table_gait(self, robot_speed: float) -> GaitPoint:
        """The table's gait that should give ``robot_speed`` [m/s] (clamped to the table)."""
        return self.table.lookup(self._in_table(self.regulator.table_speed_for(robot_speed)))

    def _start_brake(self, gait: GaitPoint) -> bool:
        """On a new command well below the robot's speed, with the robot on its gait: start a planned brake
        towards the gait part of the way down (lls_control.brake_plan). True if one started."""
        command, speed = self.regulator.commanded, self.regulator.stride_speed()
        if (self.brake_plans is None or self.transition.active or speed is None
                or self.lo_source != LoSource.PREVIOUS_STANCE
                or speed - command < self.brake_params.min_step
                or abs(speed - self.regulator.expected_speed(gait.speed)) > self.transition.params.enter):
            return False
        end = self._table_gait(self.brake_params.target_speed(command, speed))
        most = gait.speed - self.brake_plans.drop_range[1]     # the table's largest drop
        if end.speed < most:
            end = self.table.lookup(most)
        plan = self.brake_plans.lookup(gait.speed, end.speed)
        if plan is None:
            return False
        self.brake = PlannedBrake(plan, gait.beta_des_td, gait.beta_des_lo, end.beta_des_td, end.beta_des_lo)
        self._brake_end = end
        self.brakes += 1
        return True

    def _brake_gait(self) -> GaitPoint:
        """The next stance of the planned brake: the plan's crank; the end gait's once the plan is run."""
        if self.brake.in_plan:
            omega, duration = self.brake.crank()
            return replace(self._brake_end, omega=omega, step_period=duration)
        return self._brake_end

    def next_gait(self, gait: GaitPoint) -> GaitPoint:
        """The gait towards the command: the brake's, the transition's, the command's at the hand-over, or
        the ramp's next one."""
        if self.table is None:
            return gait
        if self.brake is None and self.transition.new_command(self.regulator.commanded) \
                and self._start_brake(gait):
            self.transition.hold(self.regulator.commanded)
        if self.brake is not None:
            return self._brake_gait()
        stance = self.transition.next_stance(self.regulator.commanded, self.regulator.stride_speed())
        if stance == HANDOVER:
            return self._table_gait(self.regulator.commanded)
        if stance is not None:
            # The leg angles of the robot's speed, the crank's omega of the speed it is led to.
            crank = self._table_gait(stance.crank_speed)
            return replace(self._table_gait(stance.legs_speed), omega=crank.omega)
        if self.regulator.lagging(gait.speed):
            return gait
        target = self._in_table(self.regulator.table_speed())
        speed = self.ramp.next_speed(gait.speed, target, self.regulator.expected_speed(gait.speed))
        return self.table.lookup(speed) if speed != gait.speed else gait

    def plan(self, target: TouchdownTarget, event: LegEvent, law: LegAnglePlanner,
             gait: GaitPoint) -> Tuple[TouchdownTarget, Optional[float]]:
        """Eq. (2)'s target (the planned brake's during a brake); the speed loop counts the stance."""
        if self.brake is not None and event.kind == EventKind.TOUCHDOWN:
            target = self._braked(target, event, law)
        self.regulator.planned(target.step_index, gait.speed)
        return target, None

    def _braked(self, target: TouchdownTarget, event: LegEvent, law: LegAnglePlanner) -> TouchdownTarget:
        """``target`` with the planned brake's touch-down angle (eq. 2 tracking the plan); the speed loop
        learns nothing from the brake's stances. Once the plan is run the transition starts again."""
        gains = law.params.gains
        beta = self.brake.touchdown_angle(hip_angle_to_leg_angle(event.hip_angle, event.side, "td"),
                                          law.last_liftoff, gains.c1, gains.c2)
        beta = law.clip(beta + side_sign(target.side) * law.steering)
        self.regulator.hold_learning(target.step_index)
        if self.brake.done:
            self.brake = None
            self.transition.restart()
        return replace(target, beta=beta, hip_angle=leg_angle_to_hip_angle(beta, target.side, "td"))

    def stance_hold(self, planned):
        """The free stance hip: ``planned`` as it is."""
        return planned

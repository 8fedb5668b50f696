"""The whole controller's parameters in one set: the host's planning and the board's servo gains.

One :class:`ControllerConfig` configures every wiring of the same controller:
the standalone MuJoCo loop, the trials, the lockstep and real-time bridges' sim
board and the hardware host loop. Each part is validated by its own dataclass.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from lls_control.brake_plan import BrakeParams, BrakePlanTable
from lls_control.climb_feedback import ClimbFeedback
from lls_control.contact_events import DebounceParams
from lls_control.crank_servo import CrankGains
from lls_control.gait_controller import GaitController
from lls_control.gait_planner import GaitPlanner
from lls_control.gait_table import GaitPoint, GaitTable
from lls_control.heading_hold import HeadingHoldParams
from lls_control.hip_servo import SwingGains
from lls_control.leg_angle_planner import GainSchedule, PlannerParams
from lls_control.leg_servo import ServoConfig
from lls_control.plan_making import StancePlanGains, SwingPlanGains
from lls_control.speed_ramp import SpeedRamp
from lls_control.speed_regulator import SpeedLoopParams
from lls_control.speed_transition import TransitionParams
from lls_control.yaw_rate_command import YawRateCommand, YawRateLimits
from lls_description.leg_geometry import LegGeometry


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of the controllers, the speed loop, the speed transitions and ramp and the heading hold (each
    validated by its own dataclass)."""

    #: The robot's gains: scheduled by speed (lls_control.leg_angle_planner.GainSchedule); the paper's
    #: fixed (0.18, -0.02) is PlannerParams() (``lls_sim_run speeds --gains paper``).
    planner: PlannerParams = field(default_factory=lambda: PlannerParams(schedule=GainSchedule()))
    crank: CrankGains = field(default_factory=CrankGains)
    swing: SwingGains = field(default_factory=SwingGains)
    debounce: DebounceParams = field(default_factory=DebounceParams)
    speed_loop: SpeedLoopParams = field(default_factory=SpeedLoopParams)
    ramp: SpeedRamp = field(default_factory=SpeedRamp)
    transition: TransitionParams = field(default_factory=TransitionParams)
    #: planned braking into a step down (lls_control.brake_plan; its plans are for the level table)
    brake: BrakeParams = field(default_factory=BrakeParams)
    heading: HeadingHoldParams = field(default_factory=HeadingHoldParams)
    #: across the fall line, give the heading hold the rigid-body traverse's steer and an integral
    #: (:func:`controllers_for`); False keeps ``heading`` as it is (the proportional hold alone)
    traverse_steer: bool = True
    #: the climb's stride feedback and stance yaw hold (lls_control.climb_feedback; None: eq. 2 and the
    #: speed loop). Its gait replaces the table's; it is identified for one incline and crank.
    climb: Optional[ClimbFeedback] = None
    #: the yaw-rate command's clamp (lls_control.yaw_rate_command; None: the robot's measured range)
    yaw_rate_limits: Optional[YawRateLimits] = None

    def servo_config(self, geometry: LegGeometry, gait: GaitPoint) -> ServoConfig:
        """The board's configuration: the robot's eq. (1) geometry, the gait's step period, these gains."""
        return ServoConfig(geometry.rest_length, geometry.crank_length, gait.step_period,
                           self.crank, self.swing, self.debounce)

    def gait_controller(self, gait: GaitPoint, table: Optional[GaitTable] = None,
                        geometry: Optional[LegGeometry] = None, commanded: Optional[float] = None,
                        brake_plans: Optional[BrakePlanTable] = None) -> GaitController:
        """The host's gait controller with these parameters, starting on ``gait``: the planner (eqs. 2-4;
        ``table`` None: the gait held, no speed changes) and the plan gains."""
        planner = GaitPlanner(gait, self.planner, table, self.ramp, self.speed_loop, geometry=geometry,
                              commanded=commanded, heading=self.heading, transition=self.transition,
                              brake_plans=brake_plans, brake=self.brake, climb=self.climb,
                              yaw_rate=YawRateCommand(self.yaw_rate_limits))
        return GaitController(planner, self.stance_plan_gains(), self.swing_plan_gains())

    def stance_plan_gains(self) -> StancePlanGains:
        return StancePlanGains(self.crank.kp, self.crank.kd, self.crank.reset_fraction)

    def swing_plan_gains(self) -> SwingPlanGains:
        return SwingPlanGains(self.swing.kp, self.swing.kd, self.swing.inertia_feedforward,
                              self.swing.recirculation_fraction)

"""From a planned touch-down to the plans the board's servo runs (the crank and swing controllers' cores).

The ``crank_controller`` node turns each :class:`PlannedTouchdown` into the
:class:`StancePlan` of that stance (eq. 1: omega and the crank phase, with
its crank PD), the ``swing_controller`` node into the :class:`SwingPlan` of
the swing before it (the hip target, with its hip PD). Both are sent before
the touch-down they are for; the board executes them (lls_control.leg_servo).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from lls_control.crank_servo import CrankGains
from lls_control.gait_planner import PlannedTouchdown
from lls_control.leg_plans import StancePlan, SwingPlan, require_valid
from lls_control.hip_servo import SwingGains


@dataclass(frozen=True)
class StancePlanGains:
    """Crank PD [N m/rad, N m s/rad], the reset fraction, and an optional fixed omega [rad/s] (0: the gait's)."""

    kp: float = CrankGains.kp
    kd: float = CrankGains.kd
    reset_fraction: float = CrankGains.reset_fraction
    omega: float = 0.0

    def __post_init__(self) -> None:
        CrankGains(kp=self.kp, kd=self.kd, reset_fraction=self.reset_fraction)   # validates
        if not (math.isfinite(self.omega) and self.omega >= 0.0):
            raise ValueError(f"StancePlanGains.omega must be >= 0 rad/s, got {self.omega!r}")


@dataclass(frozen=True)
class SwingPlanGains:
    """Hip PD [N m/rad, N m s/rad], inertia feed-forward [kg m^2] and the recirculation fraction."""

    kp: float = SwingGains.kp
    kd: float = SwingGains.kd
    inertia_feedforward: float = SwingGains.inertia_feedforward
    recirculation_fraction: float = SwingGains.recirculation_fraction

    def __post_init__(self) -> None:
        SwingGains(kp=self.kp, kd=self.kd, inertia_feedforward=self.inertia_feedforward,
                   recirculation_fraction=self.recirculation_fraction)   # validates


def stance_plan_for(target: PlannedTouchdown, gains: StancePlanGains = StancePlanGains()) -> StancePlan:
    """The crank plan of eq. (1) for the stance ``target`` is for, with the target's yaw hold for the hip."""
    omega = gains.omega if gains.omega > 0.0 else target.omega
    return require_valid(StancePlan(target.side, target.step_index, omega, target.crank_phase_td,
                                    gains.kp, gains.kd, gains.reset_fraction, target.yaw_kp, target.yaw_kd,
                                    target.yaw_td, target.yaw_rate_td, target.stance_duration, target.course))


def swing_plan_for(target: PlannedTouchdown, gains: SwingPlanGains = SwingPlanGains()) -> SwingPlan:
    """The hip recirculation plan towards the touch-down ``target``."""
    return require_valid(SwingPlan(target.side, target.step_index, target.hip_angle, gains.kp, gains.kd,
                                   gains.inertia_feedforward, gains.recirculation_fraction))

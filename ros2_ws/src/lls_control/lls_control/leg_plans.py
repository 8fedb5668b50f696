"""The plans the host sends the board's leg servo: one per stance, one per swing.

The board runs the 1 kHz loop (:mod:`lls_control.leg_servo`); the host plans
at stride rate. Each plan is for one leg and is tagged with the stance it is
for (``step_index``, the stance index n of eqs. 2-4):

* :class:`StancePlan`: the crank motion of eq. (1) from that leg's touch-down
  of stance n (omega, the crank phase phi at touch-down) and the crank PD,
  plus how fast the crank is reset in the swing after it, and the stance
  hip's yaw hold (:mod:`lls_control.stance_yaw_hold`; off: the free LLS hip);
* :class:`SwingPlan`: the hip recirculation towards the touch-down of stance
  n: the hip joint angle to reach (eqs. 2-4 through the leg-angle planner),
  the hip PD, its inertia feed-forward and the recirculation timing.

The initial plans carry ``step_index`` 0 and serve stances 0 and 1 (the
first stance started before the host did).

:func:`plan_problem` is the board's validator: it names what is wrong with a
plan (:class:`PlanReject`) instead of raising, so a bad plan is counted and
dropped and the leg keeps its last one. Host code calls :func:`require_valid`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import Enum
from typing import Optional, Union

from lls_control.conventions import side_sign

#: Bounds the board accepts (wider than any gait of the gait table, tighter than the hardware's).
OMEGA_MAX = 200.0            # crank speed [rad/s] (the gait table spans about 10-40 rad/s)
GAIN_KP_MAX = 1000.0         # [N m/rad]
GAIN_KD_MAX = 100.0          # [N m s/rad]
FEEDFORWARD_MAX = 1.0        # hip inertia feed-forward [kg m^2]
HIP_TARGET_MAX = math.pi / 2.0   # |touch-down hip angle| [rad], on the leg's own side
YAW_TD_MAX = math.pi / 2.0       # |the yaw hold's touch-down yaw| [rad] (gaits: |theta| < 0.2)
YAW_RATE_TD_MAX = 50.0           # |its touch-down yaw rate| [rad/s] (gaits: about 1 rad/s)
STANCE_TIME_MAX = 2.0            # its stance time [s] (gaits: 0.1-0.4 s)
STEP_INDEX_MAX = 2**32 - 1
#: The board's configured times [s] (servo.h: LLS_MIN_MOVE_TIME_*, LLS_STEP_PERIOD_MAX): the shortest crank
#: reset and hip recirculation, and the first prediction of a stance's duration.
MIN_MOVE_TIME = (1.0e-3, 1.0)
STEP_PERIOD_MAX = 10.0


class PlanReject(str, Enum):
    """Why the board refused a plan (counted per reason in its diagnostics)."""

    NOT_FINITE = "not_finite"            # NaN or inf in a field
    BAD_SIDE = "bad_side"                # neither left nor right
    OMEGA_RANGE = "omega_range"          # omega outside (0, OMEGA_MAX]
    PHASE_RANGE = "phase_range"          # crank phase outside [-pi, pi]
    ANGLE_RANGE = "angle_range"          # hip target not in (0, pi/2) on the leg's own side
    GAIN_RANGE = "gain_range"            # a gain or the feed-forward out of range
    FRACTION_RANGE = "fraction_range"    # a timing fraction outside (0, 1]
    YAW_RANGE = "yaw_range"              # the yaw hold's reference out of range
    STEP_PAST = "step_past"              # for a stance that has already started


@dataclass(frozen=True)
class StancePlan:
    """Crank motion of one leg's stance n (eq. 1) and the crank reset after it.

    omega [rad/s] > 0 and crank_phase_td [rad] in [-pi, pi]: eq. (1)'s
    l(t) = l0 - l_dev sin(omega t + phi) from the touch-down; kp [N m/rad] > 0,
    kd [N m s/rad] >= 0: the crank PD; reset_fraction in (0, 1]: part of the
    predicted swing in which the crank is reset to its touch-down angle.

    The stance hip's yaw hold (lls_control.stance_yaw_hold): yaw_kp [N m/rad],
    yaw_kd [N m s/rad] >= 0 (both 0: the free hip of the LLS model, the
    default); its reference, the gait's touch-down yaw yaw_td [rad] and rate
    yaw_rate_td [rad/s] (paper frame, as the gait table's theta and
    theta_dot) and stance_time [s] in (0, 2]; course [rad]: the course's yaw
    in the board's gyro frame.
    """

    side: str
    step_index: int
    omega: float
    crank_phase_td: float = 0.0
    kp: float = 6.0
    kd: float = 0.12
    reset_fraction: float = 0.95
    yaw_kp: float = 0.0
    yaw_kd: float = 0.0
    yaw_td: float = 0.0
    yaw_rate_td: float = 0.0
    stance_time: float = 0.16
    course: float = 0.0


@dataclass(frozen=True)
class SwingPlan:
    """Hip recirculation of one leg towards its touch-down of stance n.

    hip_target [rad]: the hip joint angle at touch-down (lls_control.conventions:
    positive for the left leg, negative for the right); kp [N m/rad] > 0,
    kd [N m s/rad] >= 0: the hip PD; inertia_feedforward [kg m^2] >= 0;
    recirculation_fraction in (0, 1]: part of the predicted swing used to
    reach the target.
    """

    side: str
    step_index: int
    hip_target: float
    kp: float = 1.6
    kd: float = 0.03
    inertia_feedforward: float = 1.0e-4
    recirculation_fraction: float = 0.7


Plan = Union[StancePlan, SwingPlan]


def _finite(plan: Plan) -> bool:
    for f in fields(plan):
        if f.name in ("side", "step_index"):
            continue
        try:
            if not math.isfinite(float(getattr(plan, f.name))):
                return False
        except (TypeError, ValueError):
            return False
    return True


def plan_problem(plan: Plan, current_step: int = 0) -> Optional[PlanReject]:
    """None if the board may execute ``plan`` now (its stance counter at ``current_step``), else why not."""
    if plan.side not in ("left", "right"):
        return PlanReject.BAD_SIDE
    if not _finite(plan):
        return PlanReject.NOT_FINITE
    if not (isinstance(plan.step_index, int) and 0 <= plan.step_index <= STEP_INDEX_MAX):
        return PlanReject.STEP_PAST
    if not (0.0 < plan.kp <= GAIN_KP_MAX and 0.0 <= plan.kd <= GAIN_KD_MAX):
        return PlanReject.GAIN_RANGE
    if isinstance(plan, StancePlan):
        if not 0.0 < plan.omega <= OMEGA_MAX:
            return PlanReject.OMEGA_RANGE
        if not -math.pi <= plan.crank_phase_td <= math.pi:
            return PlanReject.PHASE_RANGE
        if not 0.0 < plan.reset_fraction <= 1.0:
            return PlanReject.FRACTION_RANGE
        if not (0.0 <= plan.yaw_kp <= GAIN_KP_MAX and 0.0 <= plan.yaw_kd <= GAIN_KD_MAX):
            return PlanReject.GAIN_RANGE
        if not (abs(plan.yaw_td) <= YAW_TD_MAX and abs(plan.yaw_rate_td) <= YAW_RATE_TD_MAX
                and 0.0 < plan.stance_time <= STANCE_TIME_MAX):
            return PlanReject.YAW_RANGE
    else:
        if not 0.0 < side_sign(plan.side) * plan.hip_target < HIP_TARGET_MAX:
            return PlanReject.ANGLE_RANGE
        if not 0.0 <= plan.inertia_feedforward <= FEEDFORWARD_MAX:
            return PlanReject.GAIN_RANGE
        if not 0.0 < plan.recirculation_fraction <= 1.0:
            return PlanReject.FRACTION_RANGE
    if plan.step_index < current_step:
        return PlanReject.STEP_PAST
    return None


def require_valid(plan: Plan, current_step: int = 0) -> Plan:
    """``plan`` if valid, else ValueError naming the reason (host side)."""
    problem = plan_problem(plan, current_step)
    if problem is not None:
        raise ValueError(f"invalid {type(plan).__name__} {plan}: {problem.value}")
    return plan

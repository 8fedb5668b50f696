"""What the host knows of the board's 1 kHz leg servo: its configuration, joints and first plans.

The servo itself is the motor board's firmware, in C
(``ros2_ws/src/lls_board/firmware/src/servo.c``), and every Python caller (the
simulated board, the MuJoCo runner, the sim bridge, the emulator, the tests)
runs that one servo through :class:`lls_board.leg_servo.GaitServo`. The paper's
motor boards "implement the feedback control laws" at "a 1 kHz update rate",
with encoders and foot switches as their sensors; so does the servo, once per
control period, from nothing but those sensors and the plans it holds
(:mod:`lls_control.leg_plans`):

* it debounces each foot's contact switch (:class:`~lls_control.contact_events.DebounceParams`;
  events are :class:`~lls_control.contact_events.LegEvent` s, which also number the stances n of eqs. 2-4);
* at a touch-down it switches that leg to stance: the crank runs the eq. (1)
  trajectory of the leg's :class:`~lls_control.leg_plans.StancePlan`
  (:mod:`lls_control.crank_servo`) and the hip is free (the LLS pin
  joint), or, if the plan has a yaw hold's gains, holds the body's yaw on the
  gait's stance yaw on the gyro (:mod:`lls_control.stance_yaw_hold`; no gyro: free);
* at a lift-off it switches that leg to swing: the hip recirculates to the
  touch-down angle of its :class:`~lls_control.leg_plans.SwingPlan`
  (:mod:`lls_control.hip_servo`) and the crank is reset to its touch-down angle;
* each joint's setpoint goes to the one impedance law of
  :mod:`lls_control.impedance`, which the caller evaluates at its own rate.

It never waits for the host: a plan that has not come by its touch-down is
replaced by the last one the leg holds, and counted; a plan that fails the
board's validator (the same verdicts as :func:`lls_control.leg_plans.plan_problem`)
is refused, counted by reason, and the leg keeps its last plan.

This module holds the host's side of that contract: :class:`ServoConfig` (what
the board is configured with once, sent in the CONFIG message), the joint
order of its positions and setpoints (:data:`JOINT_NAMES`), one period's
result (:class:`ServoOutput`) and the step-0 plans (:func:`initial_plans`).
Time is in [s].
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Mapping, Tuple

from lls_control.contact_events import DebounceParams, LegEvent
from lls_control.crank_servo import CrankGains
from lls_control.crank_trajectory import CrankProfile
from lls_control.impedance import JointImpedance
from lls_control.leg_plans import STEP_PERIOD_MAX, StancePlan, SwingPlan
from lls_control.hip_servo import SwingGains
from lls_description.leg_geometry import LegGeometry

SIDES = ("left", "right")
#: Joint order of positions in and setpoints out (the board's motor channels).
JOINT_NAMES = ("left_hip", "left_crank", "right_hip", "right_crank")


@dataclass(frozen=True)
class ServoConfig:
    """What the board is configured with once (the plans bring the rest).

    l0, l_dev [m]: rest length and crank length of eq. (1); step_period [s] > 0:
    the first prediction of a stance's duration (then measured, see the gains'
    ``adapt_stance_time``); crank, swing: the timing parameters of the crank
    reset and the hip recirculation (their kp, kd and fractions are replaced
    by each plan's); debounce: the contact switch filter.
    """

    l0: float = field(default_factory=lambda: LegGeometry.of_robot().rest_length)
    l_dev: float = field(default_factory=lambda: LegGeometry.of_robot().crank_length)
    step_period: float = 0.16
    crank: CrankGains = field(default_factory=CrankGains)
    swing: SwingGains = field(default_factory=SwingGains)
    debounce: DebounceParams = field(default_factory=DebounceParams)

    def __post_init__(self) -> None:
        CrankProfile(self.l0, self.l_dev, 1.0)   # validates l0, l_dev
        if not (0.0 < self.step_period <= STEP_PERIOD_MAX):
            raise ValueError(f"ServoConfig.step_period must be in (0, {STEP_PERIOD_MAX}] s (the board's range), "
                             f"got {self.step_period!r}")


@dataclass(frozen=True)
class ServoOutput:
    """One period's result: the events it completed and the four joints' setpoints."""

    events: Tuple[LegEvent, ...]
    commands: Tuple[JointImpedance, ...]


def initial_plans(side_in_stance: str, omega: float, crank_phase_td: float, hip_target: Mapping[str, float],
                  config: ServoConfig) -> Dict[str, Tuple[StancePlan, SwingPlan]]:
    """Step-0 plans of both legs from one gait, with the configured gains (the board's defaults)."""
    c, s = config.crank, config.swing
    return {side: (StancePlan(side, 0, omega, crank_phase_td, c.kp, c.kd, c.reset_fraction),
                   SwingPlan(side, 0, hip_target[side], s.kp, s.kd, s.inertia_feedforward,
                             s.recirculation_fraction))
            for side in SIDES}

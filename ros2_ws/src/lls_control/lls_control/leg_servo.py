"""The 1 kHz leg servo that runs on the motor board (and in the sim bridge, unchanged).

The paper's motor boards "implement the feedback control laws" at "a 1 kHz
update rate", with encoders and foot switches as their sensors. So does
:class:`GaitServo`, once per control period, from nothing but those sensors
and the plans it holds (:mod:`lls_control.leg_plans`):

* it debounces each foot's contact switch (:class:`ContactEventDetector`,
  which also numbers the stances n of eqs. 2-4);
* at a touch-down it switches that leg to stance: the crank runs the eq. (1)
  trajectory of the leg's :class:`StancePlan` (:class:`CrankController`) and
  the hip is free (the LLS pin joint), or, if the plan has a yaw hold's gains,
  holds the body's yaw on the gait's stance yaw on the gyro
  (:mod:`lls_control.stance_yaw_hold`; no gyro: free);
* at a lift-off it switches that leg to swing: the hip recirculates to the
  touch-down angle of its :class:`SwingPlan` (:class:`SwingController`) and
  the crank is reset to its touch-down angle;
* each joint's setpoint goes to the one impedance law of
  :mod:`lls_control.impedance`, which the caller evaluates at its own rate.

It never waits for the host. A plan that has not come by its touch-down is
replaced by the last one the leg holds, and counted (``stance_plans_late``,
``swing_plans_late``); a swing plan that comes during the swing re-targets
the recirculation smoothly from the current reference. A plan that fails
:func:`lls_control.leg_plans.plan_problem` is refused, counted by reason in
``plans_rejected``, and the leg keeps its last plan.

One period is :meth:`GaitServo.sense` (switches and events) then
:meth:`GaitServo.command` (setpoints); :meth:`GaitServo.period` does both.
A host that answers events in the same period (the lockstep bridge, the
standalone loop) loads the plans between the two calls, so a plan made from
an event takes effect at that event's own period, deterministically.
Time is passed in [s]; joint order is :data:`JOINT_NAMES`.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field, replace
from typing import Dict, Mapping, Optional, Sequence, Tuple

from lls_control.contact_events import ContactEventDetector, DebounceParams, EventKind, LegEvent
from lls_control.crank_controller import CrankController, CrankGains
from lls_control.crank_trajectory import CrankProfile
from lls_control.impedance import ImpedanceBatch, JointImpedance
from lls_control.leg_plans import Plan, PlanReject, StancePlan, SwingPlan, plan_problem
from lls_control.stance_yaw_hold import StanceYawHold, StanceYawReference, YawHoldGains
from lls_control.swing_controller import SwingController, SwingGains
from lls_control.yaw_integrator import YawIntegrator

SIDES = ("left", "right")
#: Joint order of positions in and setpoints out (the board's motor channels).
JOINT_NAMES = ("left_hip", "left_crank", "right_hip", "right_crank")
_HIP = {"left": 0, "right": 2}
_CRANK = {"left": 1, "right": 3}


@dataclass(frozen=True)
class ServoConfig:
    """What the board is configured with once (the plans bring the rest).

    l0, l_dev [m]: rest length and crank length of eq. (1); step_period [s] > 0:
    the first prediction of a stance's duration (then measured, see the gains'
    ``adapt_stance_time``); crank, swing: the timing parameters of the crank
    reset and the hip recirculation (their kp, kd and fractions are replaced
    by each plan's); debounce: the contact switch filter.
    """

    l0: float = 0.14
    l_dev: float = 0.015
    step_period: float = 0.16
    crank: CrankGains = field(default_factory=CrankGains)
    swing: SwingGains = field(default_factory=SwingGains)
    debounce: DebounceParams = field(default_factory=DebounceParams)

    def __post_init__(self) -> None:
        CrankProfile(self.l0, self.l_dev, 1.0)   # validates l0, l_dev
        if not (math.isfinite(self.step_period) and self.step_period > 0.0):
            raise ValueError(f"ServoConfig.step_period must be > 0 s, got {self.step_period!r}")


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


class GaitServo:
    """Both legs' servo: contact switches in, joint impedance setpoints out, per 1 ms period."""

    def __init__(self, config: ServoConfig, time: float, positions: Sequence[float],
                 contacts: Mapping[str, bool], plans: Mapping[str, Tuple[StancePlan, SwingPlan]]):
        self.config = config
        self.detector = ContactEventDetector(contacts, config.debounce)
        self.stance_plan: Dict[str, StancePlan] = {}
        self.swing_plan: Dict[str, SwingPlan] = {}
        self.crank: Dict[str, CrankController] = {}
        self.swing: Dict[str, SwingController] = {}
        for side in SIDES:
            stance, swing = plans[side]
            for plan in (stance, swing):
                problem = plan_problem(plan)
                if problem is not None or plan.side != side:
                    raise ValueError(f"initial plan {plan} of the {side} leg is invalid: "
                                     f"{problem.value if problem else 'wrong side'}")
            self.stance_plan[side], self.swing_plan[side] = stance, swing
            self.crank[side] = CrankController(
                side, self._profile(stance), config.step_period, self._crank_gains(stance),
                in_stance=bool(contacts[side]), start_time=time, crank_angle_now=positions[_CRANK[side]])
            self.swing[side] = SwingController(
                side, swing.hip_target, config.step_period, self._swing_gains(swing),
                in_stance=bool(contacts[side]), start_time=time, hip_angle_now=positions[_HIP[side]])
        #: (hip channel, crank channel, hip controller, crank controller) per leg: the 1 kHz path's lookups.
        self._channels = tuple((_HIP[s], _CRANK[s], self.swing[s], self.crank[s]) for s in SIDES)
        #: The heading from the gyro (made at its first sample; None on a board without one).
        self.gyro: Optional[YawIntegrator] = None
        self._yaw_rate: Optional[float] = None
        #: Each stance leg's yaw hold, fixed at its touch-down (None: the hip is free).
        self.yaw_hold: Dict[str, Optional[StanceYawHold]] = {
            side: (self._yaw_hold(self.stance_plan[side], time) if contacts[side] else None) for side in SIDES}
        self.stance_plans_late = 0
        self.swing_plans_late = 0
        self.plans_loaded = 0
        self.plans_repeated = 0
        self.plans_rejected: collections.Counter = collections.Counter()

    # ---------------------------------------------------------------- plans
    def _profile(self, plan: StancePlan) -> CrankProfile:
        return CrankProfile(self.config.l0, self.config.l_dev, plan.omega, plan.crank_phase_td)

    def _crank_gains(self, plan: StancePlan) -> CrankGains:
        return replace(self.config.crank, kp=plan.kp, kd=plan.kd, reset_fraction=plan.reset_fraction)

    @staticmethod
    def _yaw_hold(plan: StancePlan, touchdown_time: float) -> Optional[StanceYawHold]:
        gains = YawHoldGains(plan.yaw_kp, plan.yaw_kd)
        if not gains.enabled:
            return None
        return StanceYawHold(plan.side, gains, StanceYawReference(plan.yaw_td, plan.yaw_rate_td, plan.stance_time),
                             plan.course, touchdown_time)

    def _hold_torque(self, side: str, time: float) -> float:
        hold = self.yaw_hold[side]
        if hold is None or self.gyro is None or self._yaw_rate is None:
            return 0.0
        return hold.torque(time, self.gyro.yaw, self._yaw_rate)

    def _swing_gains(self, plan: SwingPlan) -> SwingGains:
        return replace(self.config.swing, kp=plan.kp, kd=plan.kd, inertia_feedforward=plan.inertia_feedforward,
                       recirculation_fraction=plan.recirculation_fraction)

    def load(self, plan: Plan, time: float) -> Optional[PlanReject]:
        """Hold a new plan for its leg (None), or refuse it and say why (the leg keeps its last plan).

        A stance plan's crank motion takes effect at the leg's next touch-down;
        a swing plan re-targets the hip at once (mid-swing: smoothly, from the
        current reference).

        Hosts re-send their latest plans (a frame may be lost): a plan equal to
        the one the leg holds is a no-op (counted in ``plans_repeated``; it does
        not restart a recirculation), and a plan for an earlier stance than the
        one held (a re-send overtaken by a newer plan) is refused as STEP_PAST.
        """
        held = (self.stance_plan if isinstance(plan, StancePlan) else self.swing_plan).get(plan.side)
        if held is not None and plan == held:
            self.plans_repeated += 1
            return None
        problem = plan_problem(plan, self.step_index)
        if problem is None and held is not None and plan.step_index < held.step_index:
            problem = PlanReject.STEP_PAST
        if problem is not None:
            self.plans_rejected[problem] += 1
            return problem
        side = plan.side
        if isinstance(plan, StancePlan):
            self.stance_plan[side] = plan
            self.crank[side].set_profile(self._profile(plan))
            self.crank[side].gains = self._crank_gains(plan)
        else:
            self.swing_plan[side] = plan
            self.swing[side].gains = self._swing_gains(plan)
            self.swing[side].set_target(plan.hip_target, time)
        self.plans_loaded += 1
        return None

    @property
    def step_index(self) -> int:
        """The stance under way (n of eqs. 2-4): 0 at start, +1 at every touch-down."""
        return self.detector.step_index

    def contact(self, side: str) -> bool:
        """The debounced contact state of a foot."""
        return self.detector.contact(side)

    @staticmethod
    def _on_time(plan: Plan, step: int) -> bool:
        return plan.step_index == step or (plan.step_index == 0 and step <= 1)

    # ---------------------------------------------------------------- 1 kHz
    def sense(self, time: float, positions: Sequence[float], contacts: Mapping[str, bool],
              yaw_rate: Optional[float] = None) -> Tuple[LegEvent, ...]:
        """Feed one sample of the switches; switch the legs at the events it completes (lift-offs first).

        ``yaw_rate`` [rad/s]: the gyro's sample, if the board has one; its integral goes with the events.
        """
        yaw = None
        if yaw_rate is not None:
            if self.gyro is None:
                self.gyro = YawIntegrator()
            yaw = self.gyro.update(time, yaw_rate)
            self._yaw_rate = yaw_rate if math.isfinite(yaw_rate) else self._yaw_rate
        if self.detector.idle(contacts):
            return ()
        events = self.detector.update(time, contacts, {"left": positions[0], "right": positions[2]},
                                      {"left": positions[1], "right": positions[3]}, yaw)
        if not events:
            return ()
        for e in events:
            self.crank[e.side].on_event(e, positions[_CRANK[e.side]])
            self.swing[e.side].on_event(e)
            self.yaw_hold[e.side] = (self._yaw_hold(self.stance_plan[e.side], e.time)
                                     if e.kind == EventKind.TOUCHDOWN else None)
            if e.kind == EventKind.TOUCHDOWN:
                if not self._on_time(self.stance_plan[e.side], e.step_index):
                    self.stance_plans_late += 1
                if not self._on_time(self.swing_plan[e.side], e.step_index):
                    self.swing_plans_late += 1
        return tuple(events)

    def command(self, time: float) -> Tuple[JointImpedance, ...]:
        """The four joints' impedance setpoints at ``time`` (JOINT_NAMES order)."""
        def hip(side):
            command = self.swing[side].command(time)
            return replace(command, effort=self._hold_torque(side, time)) if self.swing[side].in_stance else command
        return (hip("left"), self.crank["left"].command(time), hip("right"), self.crank["right"].command(time))

    def command_into(self, time: float, batch: ImpedanceBatch) -> None:
        """The setpoints of :meth:`command`, written into ``batch`` (JOINT_NAMES order) without building
        objects: the 1 kHz path of the board and the sim.

        The floats go straight into the batch's flat :attr:`ImpedanceBatch.buffer` (field-major:
        position, velocity, effort, kp, kd rows of four joints).
        """
        if batch.names != JOINT_NAMES:
            raise ValueError(f"command_into needs a batch of {JOINT_NAMES}, got {batch.names}")
        out, n = batch.buffer, batch.size
        for (h, c, swing, crank), side in zip(self._channels, SIDES):
            if swing.in_stance:               # a stance hip is free (zero impedance) but for its yaw hold's torque
                out[h] = out[n + h] = out[3 * n + h] = out[4 * n + h] = 0.0
                out[2 * n + h] = self._hold_torque(side, time)
            else:
                g = swing.gains
                q, qd, qdd = swing.reference(time)
                out[h], out[n + h], out[2 * n + h], out[3 * n + h], out[4 * n + h] = (
                    q, qd, g.inertia_feedforward * qdd, g.kp, g.kd)
            g = crank.gains
            q, qd = crank.reference(time)
            out[c], out[n + c], out[2 * n + c], out[3 * n + c], out[4 * n + c] = q, qd, 0.0, g.kp, g.kd

    def period(self, time: float, positions: Sequence[float], contacts: Mapping[str, bool]) -> ServoOutput:
        """One control period on the board: sense, then command."""
        events = self.sense(time, positions, contacts)
        return ServoOutput(events, self.command(time))

    def references(self, time: float) -> Tuple[float, float, float, float]:
        """Reference positions [rad] (NaN for a hip in stance, which is free)."""
        def hip(side):
            return math.nan if self.swing[side].in_stance else self.swing[side].reference(time)[0]
        return (hip("left"), self.crank["left"].reference(time)[0],
                hip("right"), self.crank["right"].reference(time)[0])

    def health(self) -> Dict[str, int]:
        """Counters for diagnostics: plans loaded, repeated (no-op), late, refused by reason."""
        out = {"plans_loaded": self.plans_loaded, "plans_repeated": self.plans_repeated,
               "stance_plans_late": self.stance_plans_late,
               "swing_plans_late": self.swing_plans_late,
               "plans_rejected": sum(self.plans_rejected.values())}
        out.update({f"rejected_{r.value}": n for r, n in sorted(self.plans_rejected.items())})
        return out

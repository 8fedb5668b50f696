"""The board's 1 kHz leg servo, the C firmware's (``firmware/src/servo.c``), for Python callers.

:class:`GaitServo` is a thin binding: it converts the host's dataclasses
(:class:`lls_control.leg_servo.ServoConfig`, :class:`lls_control.leg_plans.StancePlan`
and ``SwingPlan``) into the firmware's structures, calls the C servo and turns its
events and setpoints back into :class:`lls_control.contact_events.LegEvent` and
:class:`lls_control.impedance.JointImpedance`. Every number is the firmware's:
the robot's boards, the simulated board, the emulator and the standalone loop
run this one servo.

One period is :meth:`GaitServo.sense` (switches and events) then
:meth:`GaitServo.command` (setpoints). A host that answers events in the same
period (the lockstep bridge, the standalone loop) loads plans between the two,
so a plan made from an event takes effect at that event's own period.
Time [s]; joint order :data:`lls_control.leg_servo.JOINT_NAMES`.
"""
from __future__ import annotations

import collections
import ctypes
import math
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from lls_control.contact_events import EventKind, LegEvent
from lls_control.impedance import ImpedanceBatch, JointImpedance
from lls_control.leg_plans import Plan, PlanReject, StancePlan, SwingPlan
from lls_control.leg_servo import JOINT_NAMES, SIDES, ServoConfig, ServoOutput

from . import firmware_library as fw

SIDE_CODES = {"left": 0, "right": 1}
BAD_SIDE_CODE = 0xFF
#: lls_plan_result codes (plan.h) -> the host's names; LOADED (0) and REPEATED (1) are not refusals.
LOADED, REPEATED = 0, 1
REJECT_CODES = {2: PlanReject.NOT_FINITE, 3: PlanReject.BAD_SIDE, 4: PlanReject.OMEGA_RANGE,
                5: PlanReject.PHASE_RANGE, 6: PlanReject.ANGLE_RANGE, 7: PlanReject.GAIN_RANGE,
                8: PlanReject.FRACTION_RANGE, 9: PlanReject.STEP_PAST, 10: PlanReject.YAW_RANGE}
_STEP_MAX = 2**32 - 1


def config_struct(config: ServoConfig) -> fw.ServoConfigC:
    """The firmware's lls_servo_config of a :class:`ServoConfig`."""
    c, s = config.crank, config.swing
    return fw.ServoConfigC(
        config.l0, config.l_dev, config.step_period,
        fw.CrankTiming(c.min_reset_time, 1 if c.reset_profile == "hermite" else 0, int(c.adapt_stance_time),
                       c.stance_time_weight),
        fw.SwingTiming(s.min_recirculation_time, int(s.adapt_stance_time), s.stance_time_weight),
        int(config.debounce.samples))


def _number(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan          # refused by the firmware as NOT_FINITE


def _step(value) -> int:
    """A step index as the firmware's int64 (anything outside [0, 2^32 - 1] stays outside: STEP_PAST)."""
    if not isinstance(value, int):
        return -1
    return min(max(value, -1), _STEP_MAX + 1)


def stance_struct(plan: StancePlan) -> fw.StancePlanC:
    return fw.StancePlanC(SIDE_CODES.get(plan.side, BAD_SIDE_CODE), _step(plan.step_index), *(
        _number(v) for v in (plan.omega, plan.crank_phase_td, plan.kp, plan.kd, plan.reset_fraction, plan.yaw_kp,
                             plan.yaw_kd, plan.yaw_td, plan.yaw_rate_td, plan.stance_time, plan.course)))


def swing_struct(plan: SwingPlan) -> fw.SwingPlanC:
    return fw.SwingPlanC(SIDE_CODES.get(plan.side, BAD_SIDE_CODE), _step(plan.step_index), *(
        _number(v) for v in (plan.hip_target, plan.kp, plan.kd, plan.inertia_feedforward,
                             plan.recirculation_fraction)))


def stance_plan_of(c: fw.StancePlanC) -> StancePlan:
    return StancePlan(SIDES[c.side], int(c.step_index), c.omega, c.crank_phase_td, c.kp, c.kd, c.reset_fraction,
                      c.yaw_kp, c.yaw_kd, c.yaw_td, c.yaw_rate_td, c.stance_time, c.course)


def swing_plan_of(c: fw.SwingPlanC) -> SwingPlan:
    return SwingPlan(SIDES[c.side], int(c.step_index), c.hip_target, c.kp, c.kd, c.inertia_feedforward,
                     c.recirculation_fraction)


def plan_check(plan: Plan, current_step: int = 0) -> Optional[PlanReject]:
    """The firmware's validator on a host plan: None if the board would execute it, else why not."""
    lib = fw.load()
    if isinstance(plan, StancePlan):
        code = lib.lls_stance_plan_check(ctypes.byref(stance_struct(plan)), current_step)
    else:
        code = lib.lls_swing_plan_check(ctypes.byref(swing_struct(plan)), current_step)
    return REJECT_CODES.get(code)


def leg_events(events, n: int) -> Tuple[LegEvent, ...]:
    """The first ``n`` of an array of the firmware's lls_leg_event as LegEvents."""
    if not n:
        return ()
    return tuple(LegEvent(EventKind.TOUCHDOWN if e.kind == 0 else EventKind.LIFTOFF, SIDES[e.side], e.time,
                          e.hip_angle, int(e.step_index), e.crank_angle, e.yaw if e.has_yaw else None)
                 for e in events[:n])


class _HeldPlans(Mapping):
    """The plans a leg holds, read from the firmware's state ({side: plan})."""

    def __init__(self, read):
        self._read = read

    def __getitem__(self, side: str):
        if side not in SIDE_CODES:
            raise KeyError(side)
        return self._read(SIDE_CODES[side])

    def __iter__(self):
        return iter(SIDES)

    def __len__(self) -> int:
        return len(SIDES)


class GaitServo:
    """Both legs' servo (the firmware's lls_servo): contact switches in, joint setpoints out, per 1 ms period."""

    def __init__(self, config: ServoConfig, time: float, positions: Sequence[float],
                 contacts: Mapping[str, bool], plans: Mapping[str, Tuple[StancePlan, SwingPlan]]):
        self._lib = lib = fw.load()
        self.config = config
        self._state = ctypes.create_string_buffer(fw.servo_size(lib))
        self._input = fw.ServoInputC()
        self._events = (fw.LegEventC * fw.NUM_SIDES)()
        self._setpoints = (fw.JointSetpointC * fw.NUM_JOINTS)()
        #: the setpoints as a 4 x 5 array (joint-major: position, velocity, effort, kp, kd), shared with C
        self._setpoint_rows = np.frombuffer(self._setpoints, dtype=np.float64).reshape(fw.NUM_JOINTS, 5)
        config_c = config_struct(config)
        if lib.lls_servo_config_check(ctypes.byref(config_c)) != 0:
            raise ValueError(f"servo configuration {config} is refused by the firmware "
                             f"(lls_servo_config_check: {lib.lls_servo_config_check(ctypes.byref(config_c))})")
        stance = (fw.StancePlanC * 2)(*(stance_struct(plans[s][0]) for s in SIDES))
        swing = (fw.SwingPlanC * 2)(*(swing_struct(plans[s][1]) for s in SIDES))
        self._fill_input(time, positions, contacts, None)
        code = lib.lls_servo_init(self._state, ctypes.byref(config_c), ctypes.byref(self._input), stance, swing)
        if code != LOADED:
            raise ValueError(f"initial plans {dict(plans)} are invalid: {REJECT_CODES[code].value}")
        self._counters = lib.lls_servo_get_counters(self._state).contents
        self.stance_plan = _HeldPlans(lambda i: stance_plan_of(lib.lls_servo_stance_plan(self._state, i).contents))
        self.swing_plan = _HeldPlans(lambda i: swing_plan_of(lib.lls_servo_swing_plan(self._state, i).contents))

    @property
    def state_address(self) -> int:
        """The address of the firmware's lls_servo state (for C code that runs this servo's periods)."""
        return ctypes.addressof(self._state)

    def snapshot(self) -> bytes:
        """The firmware's whole servo state now (it holds no pointers), for :meth:`restore`."""
        return self._state.raw

    def restore(self, state: bytes) -> None:
        """Back to a :meth:`snapshot` of a servo of the same configuration."""
        if len(state) != len(self._state):
            raise ValueError(f"a servo snapshot is {len(self._state)} bytes, got {len(state)}")
        ctypes.memmove(self._state, state, len(state))

    # ---------------------------------------------------------------- plans
    def offer(self, plan: Plan, time: float) -> int:
        """Load a plan; the firmware's verdict (lls_plan_result: 0 loaded, 1 a re-send, else the reason)."""
        if isinstance(plan, StancePlan):
            return self._lib.lls_servo_load_stance(self._state, ctypes.byref(stance_struct(plan)), time)
        return self._lib.lls_servo_load_swing(self._state, ctypes.byref(swing_struct(plan)), time)

    def load(self, plan: Plan, time: float) -> Optional[PlanReject]:
        """Hold a new plan for its leg (None; also for a re-send of the held one, a no-op), or refuse it
        and say why (the leg keeps its last plan). A stance plan's crank motion takes effect at the leg's
        next touch-down; a swing plan re-targets the hip at once (mid-swing: from the current reference)."""
        return REJECT_CODES.get(self.offer(plan, time))

    @property
    def step_index(self) -> int:
        """The stance under way (n of eqs. 2-4): 0 at start, +1 at every touch-down."""
        return int(self._lib.lls_servo_step_index(self._state))

    def contact(self, side: str) -> bool:
        """The debounced contact state of a foot."""
        return bool(self._lib.lls_servo_contact(self._state, SIDE_CODES[side]))

    def in_stance(self, side: str) -> bool:
        """Whether a leg's servo is in its stance phase."""
        return bool(self._lib.lls_servo_in_stance(self._state, SIDE_CODES[side]))

    # ---------------------------------------------------------------- 1 kHz
    def _fill_input(self, time, positions, contacts, yaw_rate) -> None:
        inp = self._input
        inp.time = time
        p = inp.position
        p[0], p[1], p[2], p[3] = positions[0], positions[1], positions[2], positions[3]
        inp.contact[0] = bool(contacts["left"])
        inp.contact[1] = bool(contacts["right"])
        if yaw_rate is None:
            inp.has_yaw_rate = 0
        else:
            inp.has_yaw_rate = 1
            inp.yaw_rate = yaw_rate

    def sense(self, time: float, positions: Sequence[float], contacts: Mapping[str, bool],
              yaw_rate: Optional[float] = None) -> Tuple[LegEvent, ...]:
        """Feed one sample of the switches (and the gyro's yaw rate [rad/s], if the board has one); the
        events it completes, lift-offs first."""
        self._fill_input(time, positions, contacts, yaw_rate)
        n = self._lib.lls_servo_sense(self._state, ctypes.byref(self._input), self._events)
        return leg_events(self._events, n)

    def _command(self, time: float) -> np.ndarray:
        self._lib.lls_servo_command(self._state, time, self._setpoints)
        return self._setpoint_rows

    def command(self, time: float) -> Tuple[JointImpedance, ...]:
        """The four joints' impedance setpoints at ``time`` (JOINT_NAMES order)."""
        rows = self._command(time)
        return tuple(JointImpedance(name, *(float(v) for v in row)) for name, row in zip(JOINT_NAMES, rows))

    def command_into(self, time: float, batch: ImpedanceBatch) -> None:
        """The setpoints of :meth:`command`, written into ``batch`` (JOINT_NAMES order)."""
        if batch.names != JOINT_NAMES:
            raise ValueError(f"command_into needs a batch of {JOINT_NAMES}, got {batch.names}")
        batch.values[:] = self._command(time).T

    def period(self, time: float, positions: Sequence[float], contacts: Mapping[str, bool],
               yaw_rate: Optional[float] = None) -> ServoOutput:
        """One control period on the board: sense, then command."""
        events = self.sense(time, positions, contacts, yaw_rate)
        return ServoOutput(events, self.command(time))

    def references(self, time: float) -> Tuple[float, float, float, float]:
        """Reference positions [rad] (NaN for a hip in stance, which is free)."""
        rows = self._command(time)
        left_hip = math.nan if self.in_stance("left") else float(rows[0, 0])
        right_hip = math.nan if self.in_stance("right") else float(rows[2, 0])
        return left_hip, float(rows[1, 0]), right_hip, float(rows[3, 0])

    # ---------------------------------------------------------------- counters
    @property
    def plans_loaded(self) -> int:
        return int(self._counters.plans_loaded)

    @property
    def plans_repeated(self) -> int:
        return int(self._counters.plans_repeated)

    @property
    def stance_plans_late(self) -> int:
        return int(self._counters.stance_plans_late)

    @property
    def swing_plans_late(self) -> int:
        return int(self._counters.swing_plans_late)

    @property
    def plans_rejected(self) -> collections.Counter:
        """Refused plans by reason."""
        counts = self._counters.plans_rejected
        return collections.Counter({reason: int(counts[code]) for code, reason in REJECT_CODES.items()
                                    if counts[code]})

    def health(self) -> Dict[str, int]:
        """Counters for diagnostics: plans loaded, repeated (no-op), late, refused by reason."""
        rejected = self.plans_rejected
        out = {"plans_loaded": self.plans_loaded, "plans_repeated": self.plans_repeated,
               "stance_plans_late": self.stance_plans_late, "swing_plans_late": self.swing_plans_late,
               "plans_rejected": sum(rejected.values())}
        out.update({f"rejected_{r.value}": n for r, n in sorted(rejected.items())})
        return out

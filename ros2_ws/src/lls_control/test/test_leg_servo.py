"""The board's leg servo: stance/swing on its own switches, plans by step, never waiting for the host."""
import math

import pytest

from lls_control.contact_events import EventKind
from lls_control.conventions import CRANK_ANGLE_AT_TD
from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan, plan_problem
from lls_control.leg_servo import GaitServo, ServoConfig, initial_plans

DT = 0.001
OMEGA = 23.0
HIP_TD = {"left": 1.04, "right": -1.04}


def make_servo(config=ServoConfig(step_period=0.16)):
    plans = initial_plans("left", OMEGA, 0.0, HIP_TD, config)
    # Left in stance at its touch-down crank angle, right swinging from its lift-off angle.
    q = (1.04, CRANK_ANGLE_AT_TD, -2.1, CRANK_ANGLE_AT_TD)
    return GaitServo(config, 0.0, q, {"left": True, "right": False}, plans), list(q)


def run(servo, q, t0, t1, contacts, loads=()):
    """Step the servo from t0 to t1 with fixed switches; returns (events, last commands)."""
    events, cmds = [], None
    loads = dict(loads)
    n = int(round((t1 - t0) / DT))
    for k in range(n):
        t = t0 + k * DT
        out = servo.period(t, q, contacts)
        events.extend(out.events)
        for plan in loads.pop(k, ()):
            servo.load(plan, t)
        cmds = out.commands
    return events, cmds


def test_valid_plans_pass_and_each_bad_field_is_named():
    assert plan_problem(StancePlan("left", 3, OMEGA)) is None
    assert plan_problem(SwingPlan("right", 3, -1.0)) is None
    assert plan_problem(StancePlan("left", 3, math.nan)) == PlanReject.NOT_FINITE
    assert plan_problem(SwingPlan("left", 3, math.inf)) == PlanReject.NOT_FINITE
    assert plan_problem(StancePlan("left", 3, -1.0)) == PlanReject.OMEGA_RANGE
    assert plan_problem(StancePlan("left", 3, 500.0)) == PlanReject.OMEGA_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, crank_phase_td=4.0)) == PlanReject.PHASE_RANGE
    assert plan_problem(SwingPlan("left", 3, -1.0)) == PlanReject.ANGLE_RANGE    # a left foot on the right
    assert plan_problem(SwingPlan("right", 3, -1.7)) == PlanReject.ANGLE_RANGE
    assert plan_problem(SwingPlan("right", 3, -1.0, kp=0.0)) == PlanReject.GAIN_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, reset_fraction=1.5)) == PlanReject.FRACTION_RANGE
    assert plan_problem(StancePlan("middle", 3, OMEGA)) == PlanReject.BAD_SIDE
    assert plan_problem(StancePlan("left", 3, OMEGA), current_step=4) == PlanReject.STEP_PAST


def test_touchdown_switches_the_leg_to_stance_and_the_crank_runs_eq1_at_the_planned_omega():
    servo, q = make_servo()
    run(servo, q, 0.0, 0.05, {"left": True, "right": False})
    # The right foot lands (debounce: 2 samples) -> stance 1 of the right leg, with a new plan for it.
    servo.load(StancePlan("right", 1, 30.0), 0.05)
    events, _ = run(servo, q, 0.05, 0.06, {"left": True, "right": True})
    assert [(e.kind, e.side, e.step_index) for e in events] == [(EventKind.TOUCHDOWN, "right", 1)]
    t_td = events[0].time
    assert t_td == pytest.approx(0.05)                       # stamped with the first sample of the new state
    hip, crank = servo.command(t_td + 0.03)[2:4]
    assert (hip.kp, hip.kd, hip.effort) == (0.0, 0.0, 0.0)    # the stance hip is a free pin joint
    alpha0 = servo.crank["right"].reference(t_td)[0]
    assert crank.position - alpha0 == pytest.approx(30.0 * 0.03)   # eq. (1): constant omega from touch-down
    assert crank.velocity == pytest.approx(30.0)
    assert servo.stance_plans_late == 0


def test_liftoff_recirculates_the_hip_to_the_planned_angle():
    servo, q = make_servo()
    servo.load(SwingPlan("left", 2, 0.9), 0.0)
    events, _ = run(servo, q, 0.0, 0.01, {"left": False, "right": True})
    kinds = [(e.kind, e.side) for e in events]
    assert kinds == [(EventKind.LIFTOFF, "left"), (EventKind.TOUCHDOWN, "right")]
    _, cmds = run(servo, q, 0.01, 0.3, {"left": False, "right": True})
    hip = cmds[0]
    assert hip.position == pytest.approx(0.9) and hip.kp > 0.0   # reached and held until touch-down


def test_a_plan_that_misses_its_touchdown_is_replaced_by_the_last_one_and_counted():
    servo, q = make_servo()
    run(servo, q, 0.0, 0.01, {"left": False, "right": True})    # stance 1 (right): initial plans serve it
    assert servo.stance_plans_late == 0 and servo.swing_plans_late == 0
    run(servo, q, 0.01, 0.2, {"left": True, "right": False})    # stance 2 (left): nothing came for it
    assert servo.step_index == 2
    assert servo.stance_plans_late == 1 and servo.swing_plans_late == 1
    assert servo.crank["left"].profile.omega == OMEGA           # it runs on the last plan


def test_a_bad_plan_is_refused_by_name_and_the_leg_keeps_its_last_plan():
    servo, q = make_servo()
    target_before = servo.swing["right"].target
    assert servo.load(SwingPlan("right", 1, math.nan), 0.0) == PlanReject.NOT_FINITE
    assert servo.load(StancePlan("right", 1, 1e4), 0.0) == PlanReject.OMEGA_RANGE
    assert servo.swing["right"].target == target_before
    assert servo.crank["right"].profile.omega == OMEGA
    run(servo, q, 0.0, 0.01, {"left": False, "right": True})    # now at stance 1
    assert servo.load(SwingPlan("left", 0, 1.0), 0.01) == PlanReject.STEP_PAST
    assert servo.health()["plans_rejected"] == 3
    assert servo.health()["rejected_step_past"] == 1


def test_a_swing_plan_arriving_mid_swing_retargets_without_a_jump():
    servo, q = make_servo()
    run(servo, q, 0.0, 0.01, {"left": False, "right": True})    # left lifts off: swing to 1.04
    t = 0.04
    run(servo, q, 0.01, t, {"left": False, "right": True})
    before = servo.command(t)[0].position
    servo.load(SwingPlan("left", 2, 0.8), t)
    assert servo.command(t)[0].position == pytest.approx(before, abs=1e-12)
    _, cmds = run(servo, q, t, 0.3, {"left": False, "right": True})
    assert cmds[0].position == pytest.approx(0.8)


def test_a_resent_plan_is_a_no_op_and_one_overtaken_by_a_newer_plan_is_step_past():
    servo, q = make_servo()
    run(servo, q, 0.0, 0.01, {"left": False, "right": True})    # left lifts off: recirculating
    t = 0.03
    run(servo, q, 0.01, t, {"left": False, "right": True})
    newer = SwingPlan("left", 2, 0.8)
    assert servo.load(newer, t) is None
    ref_t = 0.05
    expected = servo.command(ref_t)[0].position                # the recirculation as loaded at t
    assert servo.load(SwingPlan("left", 2, 0.8), 0.045) is None    # the same plan re-sent later
    assert servo.command(ref_t)[0].position == expected         # not restarted from 0.045
    assert servo.health()["plans_repeated"] == 1 and servo.health()["plans_loaded"] == 1
    # A re-send of an older plan arriving after the newer one: refused, the newer one stays.
    assert servo.load(SwingPlan("left", 1, 0.9), 0.046) == PlanReject.STEP_PAST
    assert servo.swing_plan["left"] == newer
    assert servo.load(StancePlan("left", 2, 25.0), 0.046) is None
    assert servo.load(StancePlan("left", 1, OMEGA), 0.046) == PlanReject.STEP_PAST
    assert servo.stance_plan["left"].omega == 25.0
    assert servo.health()["rejected_step_past"] == 2


def test_the_fast_path_writes_the_same_setpoints_as_the_commands():
    from lls_control.impedance import ImpedanceBatch
    from lls_control.leg_servo import JOINT_NAMES
    servo, q = make_servo()
    batch = ImpedanceBatch(JOINT_NAMES)
    for k, contacts in enumerate([{"left": True, "right": False}] * 30 + [{"left": False, "right": True}] * 80):
        t = k * DT
        servo.sense(t, q, contacts)
        servo.command_into(t, batch)
        for cmd in servo.command(t):
            assert batch.get(cmd.name) == cmd


def test_the_fast_path_refuses_a_batch_of_other_joints():
    from lls_control.impedance import ImpedanceBatch
    servo, _ = make_servo()
    with pytest.raises(ValueError, match="left_hip"):
        servo.command_into(0.0, ImpedanceBatch(("left_hip", "right_hip")))


def test_the_yaw_holds_plan_fields_are_checked():
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_kp=1.0, yaw_kd=0.4, yaw_td=-0.06, yaw_rate_td=-0.9,
                                   stance_time=0.2, course=12.0)) is None
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_kp=-1.0)) == PlanReject.GAIN_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_kd=500.0)) == PlanReject.GAIN_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_td=2.0)) == PlanReject.YAW_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, yaw_rate_td=-60.0)) == PlanReject.YAW_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, stance_time=0.0)) == PlanReject.YAW_RANGE
    assert plan_problem(StancePlan("left", 3, OMEGA, course=math.nan)) == PlanReject.NOT_FINITE


def _held_stance(yaw_rates, plan_kwargs):
    """The right leg lands on a plan with a yaw hold, with the gyro's rates per period (None: no gyro); the
    right hip's efforts from its touch-down on, and the torques the hold's law gives there."""
    from lls_control.stance_yaw_hold import StanceYawReference, YawHoldGains, yaw_hold_torque
    servo, q = make_servo()
    for k in range(50):
        servo.sense(k * DT, q, {"left": True, "right": False}, yaw_rates[k] if yaw_rates else None)
    servo.load(StancePlan("right", 1, OMEGA, **plan_kwargs), 50 * DT)
    ref = StanceYawReference(plan_kwargs["yaw_td"], plan_kwargs["yaw_rate_td"], plan_kwargs["stance_time"])
    gains = YawHoldGains(plan_kwargs["yaw_kp"], plan_kwargs["yaw_kd"])
    efforts, expected, touchdown = [], [], None
    for k in range(50, 120):
        t = k * DT
        events = servo.sense(t, q, {"left": True, "right": True}, yaw_rates[k] if yaw_rates else None)
        touchdown = next((e for e in events if e.kind == EventKind.TOUCHDOWN), touchdown)
        if touchdown is None:
            continue
        efforts.append(servo.command(t)[2].effort)
        if yaw_rates:
            yaw = sum(0.5 * (yaw_rates[i] + yaw_rates[i - 1]) * DT for i in range(1, k + 1))   # trapezoid
            expected.append(yaw_hold_torque("right", gains, ref, t - touchdown.time, yaw, yaw_rates[k],
                                            plan_kwargs["course"]))
    assert touchdown is not None and touchdown.side == "right"
    return efforts, expected


HOLD = dict(yaw_kp=1.0, yaw_kd=0.4, yaw_td=-0.06, yaw_rate_td=-0.9, stance_time=0.2, course=0.05)


def test_a_stance_hip_with_a_yaw_hold_turns_the_body_on_the_gyro():
    rates = [0.3 * math.sin(7.0 * k * DT) for k in range(120)]
    efforts, expected = _held_stance(rates, HOLD)
    assert len(efforts) > 60
    assert efforts == pytest.approx(expected, abs=1e-12)
    assert max(abs(e) for e in expected) > 0.01


def test_without_a_gyro_or_without_gains_the_stance_hip_stays_free():
    efforts, _ = _held_stance(None, HOLD)
    assert len(efforts) > 60 and efforts == [0.0] * len(efforts)
    efforts, _ = _held_stance([0.3] * 120, dict(HOLD, yaw_kp=0.0, yaw_kd=0.0))
    assert len(efforts) > 60 and efforts == [0.0] * len(efforts)


def test_the_fast_path_writes_the_yaw_holds_torque_too():
    from lls_control.impedance import ImpedanceBatch
    from lls_control.leg_servo import JOINT_NAMES
    servo, q = make_servo()
    servo.load(StancePlan("right", 1, OMEGA, **HOLD), 0.0)
    batch = ImpedanceBatch(JOINT_NAMES)
    for k, contacts in enumerate([{"left": True, "right": False}] * 30 + [{"left": True, "right": True}] * 80):
        t = k * DT
        servo.sense(t, q, contacts, 0.2)
        servo.command_into(t, batch)
        for cmd in servo.command(t):
            assert batch.get(cmd.name) == cmd
    assert batch.get("right_hip").effort != 0.0
